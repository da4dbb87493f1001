"""Writes the bad-input corpus tests/bad_input/*.in (run: python tests/bad_input/generate.py).

Each case is one small deck with a header line `# expect: <substring of the ERROR line>`; the
decks, not this script, are what tests/test_bad_input.py runs. Every deck is the scripted
template templates/scripted/bad_input.in.j2 (box, materials, pair style, two spheres, run); this
script only names the cases and the lines under test. A case differs from a valid deck of its
kind in one argument.
"""
from __future__ import annotations

from pathlib import Path

HERE = Path(__file__).resolve().parent

import sys

sys.path.insert(0, str(HERE.parent.parent))
from tools import scripted  # noqa: E402  (the decks are templates/scripted/bad_input.in.j2)

RUN = "fix nve all nve/sphere\nrun 5\n"
HISTORY_PAIR = "pair_style gran model hertz tangential history"


def deck(pair=HISTORY_PAIR, props=(), body="", run=RUN, atoms="two", atom_style="sphere",
         friction="0.5", pre_pair="", restart_check=None) -> str:
    """templates/scripted/bad_input.in.j2 (its header names every field)."""
    return scripted.render("bad_input", atom_style=atom_style, friction=friction, props=list(props),
                           pre_pair=pre_pair, pair=pair, atoms=atoms, body=body, run=run,
                           restart_check=restart_check)


def prop_lines(prefix: str, props: dict) -> list:
    return [(prefix, k, v) for k, v in props.items()]


PB_PROPS = {
    "pbRadiusMultiplier": "1.0", "pbNormalStiffness": "1e12", "pbShearStiffness": "4e11",
    "pbTensileStrength": "1e7", "pbTensileStrengthSD": "0", "pbShearStrength": "1.5e7",
    "pbShearStrengthSD": "0",
}


def bond_deck(fixpb="fix pb all parallel/bond seed 1", props=None, extra_props=None,
              pair="pair_style gran model hertz tangential history cohesion parallel/bond", after="",
              run=RUN, **kw) -> str:
    pb = dict(PB_PROPS, **(props or {}))
    pb.update(extra_props or {})
    return deck(pair, prop_lines("p", pb), fixpb + "\n" + after, run, **kw)


# PSC bonds (time-dependent): a valid creep/clock deck differs only in the clock line
PSC = {"pbDegradation": "1", "pbCorrosionThreshold": "5e6", "pbBeta1": "1e-3", "pbBeta2": "1e-6"}


def clock_deck(opts: str) -> str:
    return bond_deck(extra_props=PSC, after=f"fix cc all creep/clock {opts}\n")


def contact_deck(pair: str, props: dict, wall="", **kw) -> str:
    return deck(pair, prop_lines("q", props), wall, **kw)


BURGERS = {"burgersViscosityMaxwell": "1e9", "burgersViscosityKelvin": "1e8"}
ROLL = {"coefficientRollingJn": "0.8", "coefficientRotationalSliding": "0.15"}
BURGERS_PAIR = "pair_style gran model hertz tangential burgers"
ROLL_PAIR = "pair_style gran model hertz tangential history rolling_friction iwashita_oda"

MEMBRANE_OK = "radius 0.005 zlo -0.005 zhi 0.005 nseg 16"


def membrane_deck(opts: str, base=MEMBRANE_OK, head="") -> str:
    return deck(atoms="none", body=head + f"fix mem all membrane/flexible {base} {opts}\n")


SERVO_HEAD = ("fix top all mesh/surface/stress file plate.stl type 2\n"
              "fix wtop all wall/gran model hertz tangential history mesh n_meshes 1 meshes top\n")
SERVO_WALL = "wall top axis 0 0 -1 target 1e5 area 1e-4"


def servo_deck(opts: str) -> str:
    return deck(body=SERVO_HEAD + f"fix sv all servo/wall/stress {opts}\n")


CASES: dict[str, tuple[str, str]] = {}


def case(name: str, expect: str, deck: str):
    assert name not in CASES, name
    CASES[name] = (expect, deck)


# ---------------------------------------------------------------- fix parallel/bond (issue 17 items)
E = "Illegal fix parallel/bond command"
case("pb_create_at_tomorrow", "keyword create_at expects an integer step",
     bond_deck("fix pb all parallel/bond seed 1 create_at tomorrow"))
case("pb_seed_trailing_chars", "keyword seed expects a positive integer, got '12abc'",
     bond_deck("fix pb all parallel/bond seed 12abc"))
case("pb_second_fix", "only one fix parallel/bond is allowed",
     bond_deck("fix pb all parallel/bond seed 1\nfix pb2 all parallel/bond seed 2"))
case("pb_seed_zero", "keyword seed must be > 0", bond_deck("fix pb all parallel/bond seed 0"))
case("pb_seed_real", "keyword seed expects a positive integer", bond_deck("fix pb all parallel/bond seed 1e3"))
case("pb_seed_overflow", "keyword seed expects a positive integer",
     bond_deck("fix pb all parallel/bond seed 99999999999999999999999"))
case("pb_seed_missing", "keyword seed is required", bond_deck("fix pb all parallel/bond gap 0"))
case("pb_seed_no_value", "keyword seed expects a positive integer, got nothing",
     bond_deck("fix pb all parallel/bond seed"))
case("pb_gap_negative", "keyword gap must be >= 0", bond_deck("fix pb all parallel/bond seed 1 gap -1e-6"))
case("pb_gap_overflow", "keyword gap expects a distance, got '1e400'",
     bond_deck("fix pb all parallel/bond seed 1 gap 1e400"))
case("pb_gap_word", "keyword gap expects a distance", bond_deck("fix pb all parallel/bond seed 1 gap small"))
case("pb_create_at_negative", "keyword create_at must be >= 0",
     bond_deck("fix pb all parallel/bond seed 1 create_at -5"))
case("pb_create_at_real", "keyword create_at expects an integer step",
     bond_deck("fix pb all parallel/bond seed 1 create_at 1.5"))
case("pb_creep_dt_negative", "keyword creep_dt must be >= 0",
     bond_deck("fix pb all parallel/bond seed 1 creep_dt -1"))
case("pb_creep_dt_nan", "keyword creep_dt expects", bond_deck("fix pb all parallel/bond seed 1 creep_dt nan"))
case("pb_creep_dt_empty_var", "keyword creep_dt expects a variable name",
     bond_deck("fix pb all parallel/bond seed 1 creep_dt v_"))
case("pb_creep_dt_unknown_var", "variable of creep_dt does not exist",
     bond_deck("fix pb all parallel/bond seed 1 creep_dt v_nope"))
case("pb_creep_fraction_zero", "keyword creep_fraction must be in (0,1)",
     bond_deck("fix pb all parallel/bond seed 1 creep_fraction 0"))
case("pb_creep_fraction_one", "keyword creep_fraction must be in (0,1)",
     bond_deck("fix pb all parallel/bond seed 1 creep_fraction 1"))
case("pb_creep_fraction_chars", "keyword creep_fraction expects a fraction",
     bond_deck("fix pb all parallel/bond seed 1 creep_fraction 0.5x"))
case("pb_local_every_zero", "keyword local_every must be > 0",
     bond_deck("fix pb all parallel/bond seed 1 local_every 0"))
case("pb_local_every_real", "keyword local_every expects a positive integer",
     bond_deck("fix pb all parallel/bond seed 1 local_every 2.5"))
case("pb_file_no_value", "keyword file expects a file name, got nothing",
     bond_deck("fix pb all parallel/bond seed 1 file"))
case("pb_file_unwritable", "cannot open crack log file",
     bond_deck("fix pb all parallel/bond seed 1 file no_such_dir/cracks.txt"))
case("pb_unknown_keyword", "unknown keyword colour", bond_deck("fix pb all parallel/bond seed 1 colour red"))

# ---------------------------------------------------------------- cohesion parallel/bond parameters
case("coh_radius_multiplier_zero", "pbRadiusMultiplier must be > 0", bond_deck(props={"pbRadiusMultiplier": "0"}))
case("coh_normal_stiffness_negative", "pbNormalStiffness must be >= 0", bond_deck(props={"pbNormalStiffness": "-1"}))
case("coh_shear_stiffness_negative", "pbShearStiffness must be >= 0", bond_deck(props={"pbShearStiffness": "-1"}))
case("coh_tensile_strength_negative", "pbTensileStrength must be >= 0", bond_deck(props={"pbTensileStrength": "-5"}))
case("coh_tensile_sd_negative", "pbTensileStrengthSD must be >= 0", bond_deck(props={"pbTensileStrengthSD": "-1"}))
case("coh_shear_strength_negative", "pbShearStrength must be >= 0", bond_deck(props={"pbShearStrength": "-5"}))
case("coh_shear_sd_negative", "pbShearStrengthSD must be >= 0", bond_deck(props={"pbShearStrengthSD": "-1"}))
case("coh_bondable_two", "pbBondable must be 0 or 1", bond_deck(extra_props={"pbBondable": "2"}))
case("coh_degradation_three", "pbDegradation must be 0 (none), 1 (psc) or 2 (ageing)",
     bond_deck(extra_props={"pbDegradation": "3"}))
case("coh_corrosion_above_strength", "pbCorrosionThreshold must be below pbTensileStrength",
     bond_deck(extra_props=dict(PSC, pbCorrosionThreshold="2e7")))
case("coh_beta1_negative", "cohesion model parallel/bond: pbBeta1", bond_deck(extra_props=dict(PSC, pbBeta1="-1")))
KELVIN = {"pbKelvinRatio": "1.0", "pbKelvinTime": "3600"}
case("coh_kelvin_ratio_negative", "pbKelvinRatio (Kelvin creep ratio) must be >= 0",
     bond_deck(extra_props={**PSC, **KELVIN, "pbKelvinRatio": "-1"}))
case("coh_kelvin_time_zero", "pbKelvinTime (Kelvin retardation time) must be > 0 where pbKelvinRatio > 0",
     bond_deck(extra_props={**PSC, **KELVIN, "pbKelvinTime": "0"}))
case("coh_kelvin_ratio_without_time", "pbKelvinRatio is given without pbKelvinTime",
     bond_deck(extra_props=dict(PSC, pbKelvinRatio="1.0")))
case("coh_kelvin_time_without_ratio", "pbKelvinTime is given without pbKelvinRatio",
     bond_deck(extra_props=dict(PSC, pbKelvinTime="3600")))
case("coh_kelvin_without_degradation", "pbKelvinRatio > 0 needs pbDegradation 1 (psc) or 2 (ageing)",
     bond_deck(extra_props=KELVIN))
case("coh_no_bond_fix", "requires a fix parallel/bond", bond_deck(fixpb=""))
case("pb_atom_style_atomic", "Illegal fix parallel/bond command: requires atom_style sphere",
     bond_deck(atom_style="atomic", atoms="points"))

# property/global values (every model parameter): whole finite numbers (patch 0006)
PG = "Illegal fix property/global command: value 1 of"
case("prop_pb_normal_stiffness_overflow", f"{PG} pbNormalStiffness expects a finite number, got '1e400'",
     bond_deck(props={"pbNormalStiffness": "1e400"}))
case("prop_pb_tensile_strength_overflow", f"{PG} pbTensileStrength expects a finite number",
     bond_deck(props={"pbTensileStrength": "1e400"}))
case("prop_pb_radius_multiplier_trailing", f"{PG} pbRadiusMultiplier expects a finite number, got '1-2'",
     bond_deck(props={"pbRadiusMultiplier": "1-2"}))
case("prop_burgers_maxwell_overflow", f"{PG} burgersViscosityMaxwell expects a finite number",
     contact_deck(BURGERS_PAIR, dict(BURGERS, burgersViscosityMaxwell="1e400")))
case("prop_friction_overflow", f"{PG} coefficientFriction expects a finite number",
     contact_deck(BURGERS_PAIR, BURGERS, friction="1e400"))

# ---------------------------------------------------------------- non-compiled model combinations
case("combo_burgers_with_bond", "is not compiled into this build",
     bond_deck(pair="pair_style gran model hertz tangential burgers cohesion parallel/bond"))
case("combo_rolling_epsd", "is not compiled into this build",
     contact_deck("pair_style gran model hertz tangential history rolling_friction epsd", {}))
case("combo_wall_not_compiled", "Illegal fix wall/gran command: the contact model combination",
     contact_deck("pair_style gran model hertz tangential history", {},
                  wall="fix w all wall/gran model hooke tangential history rolling_friction iwashita_oda "
                       "primitive type 2 zplane -0.01\n"))

# ---------------------------------------------------------------- fix creep/clock
G = "bond pb duration 1 hours"
case("cc_duration_word", "keyword duration expects a stage length", clock_deck("bond pb duration long hours"))
case("cc_duration_negative", "keyword duration must be > 0", clock_deck("bond pb duration -3 hours"))
case("cc_duration_unit", "unit must be hours or seconds", clock_deck("bond pb duration 3 weeks"))
case("cc_duration_overflow", "keyword duration expects", clock_deck("bond pb duration 1e400 hours"))
case("cc_duration_no_unit", "keyword duration expects a unit", clock_deck("bond pb duration 1"))
case("cc_duration_missing", "keyword duration (stage length", clock_deck("bond pb"))
case("cc_fraction_above_one", "keyword fraction must be in (0,1)", clock_deck(G + " fraction 1.5"))
case("cc_fraction_chars", "keyword fraction expects", clock_deck(G + " fraction 0.01x"))
case("cc_step_negative", "keyword step must be > 0", clock_deck(G + " step -100"))
case("cc_step_with_fraction", "keyword step (fixed increment) excludes", clock_deck(G + " step 100 fraction 0.01"))
case("cc_dt_max_zero", "keyword dt_max must be > 0", clock_deck(G + " dt_max 0"))
case("cc_tol_zero", "keyword tol (unbalanced-force ratio) must be in (0,1)", clock_deck(G + " tol 0"))
case("cc_tol_chars", "keyword tol expects", clock_deck(G + " tol 1e-3abc"))
case("cc_every_zero", "keyword every must be >= 1", clock_deck(G + " every 0"))
case("cc_every_real", "keyword every expects", clock_deck(G + " every 1.5"))
case("cc_max_steps_zero", "keyword max_steps must be >= 1", clock_deck(G + " max_steps 0"))
case("cc_max_steps_below_every", "keyword max_steps must be >= every", clock_deck(G + " max_steps 5 every 10"))
case("cc_max_steps_word", "keyword max_steps expects", clock_deck(G + " max_steps lots"))
case("cc_stop_at_break_word", "keyword stop_at_break expects yes or no", clock_deck(G + " stop_at_break maybe"))
case("cc_progress_negative", "keyword progress must be >= 0", clock_deck(G + " progress -1"))
case("cc_bond_missing", "keyword bond (ID of the fix parallel/bond) is required", clock_deck("duration 1 hours"))
case("cc_bond_unknown", "keyword bond: no fix with ID nope", clock_deck("bond nope duration 1 hours"))
case("cc_bond_wrong_style", "keyword bond: fix nve is not of style parallel/bond",
     bond_deck(extra_props=PSC, after="fix nve all nve/sphere\nfix cc all creep/clock bond nve duration 1 hours\n",
               run="run 5\n"))
case("cc_value_missing", "keyword tol expects a value, got nothing", clock_deck(G + " tol"))
case("cc_second_clock", "only one fix creep/clock may be defined at a time",
     bond_deck(extra_props=PSC, after="fix cc all creep/clock bond pb duration 1 hours\n"
                                      "fix cc2 all creep/clock bond pb duration 2 hours\n"))
case("cc_unknown_keyword", "unknown keyword colour", clock_deck(G + " colour red"))
case("cc_bonds_not_time_dependent", "not time-dependent",
     bond_deck(after="fix cc all creep/clock bond pb duration 1 hours\n"))

# ---------------------------------------------------------------- fix membrane/flexible
M = "fix membrane/flexible"
case("mem_radius_missing", f"{M} (radius): the membrane radius is required",
     membrane_deck("", base="zlo -0.005 zhi 0.005 nseg 16"))
case("mem_radius_zero", f"{M} (radius): must be > 0", membrane_deck("", base="radius 0 zlo -0.005 zhi 0.005"))
case("mem_radius_word", f"{M} (radius): expects a finite number, got 'wide'",
     membrane_deck("", base="radius wide zlo -0.005 zhi 0.005"))
case("mem_young_zero", f"{M} (young)", membrane_deck("young 0"))
case("mem_young_overflow", f"{M} (young): expects a finite number, got '1e400'", membrane_deck("young 1e400"))
case("mem_poisson_half", f"{M} (poisson)", membrane_deck("poisson 0.5"))
case("mem_poisson_minus_one", f"{M} (poisson)", membrane_deck("poisson -1.0"))
case("mem_thickness_zero", f"{M} (thickness)", membrane_deck("thickness 0"))
case("mem_thickness_negative", f"{M} (thickness)", membrane_deck("thickness -1e-3"))
case("mem_density_zero", f"{M} (density): must be > 0", membrane_deck("density 0"))
case("mem_kn_negative", f"{M} (kn): must be > 0", membrane_deck("kn -5"))
case("mem_contact_damping_negative", f"{M} (contact_damping): must be >= 0", membrane_deck("contact_damping -0.1"))
case("mem_damping_one", f"{M} (damping): the local damping fraction must lie in [0, 1)", membrane_deck("damping 1"))
case("mem_nseg_two", f"{M} (nseg)", membrane_deck("nseg 2"))
case("mem_nseg_real", f"{M} (nseg): expects an integer, got '4.5'", membrane_deck("nseg 4.5"))
case("mem_nz_zero", f"{M} (nz): needs at least 1 element row", membrane_deck("nz 0"))
case("mem_ends_word", f"{M} (ends): expecting 'fixed' or 'free', got 'open'", membrane_deck("ends open"))
case("mem_wrinkling_word", f"{M} (wrinkling): expecting 'yes' or 'no'", membrane_deck("wrinkling maybe"))
case("mem_pressure_word", f"{M} (pressure): expects a finite number, got 'high'", membrane_deck("pressure high"))
case("mem_pressure_without_platens", f"{M} (pressure): a confining pressure needs", membrane_deck("pressure 1e5"))
case("mem_pressure_empty_var", f"{M} (pressure): expecting a variable name", membrane_deck("pressure v_"))
case("mem_vtk_zero", f"{M} (vtk): N must be > 0", membrane_deck("vtk 0 mem"))
case("mem_center_word", f"{M} (center): expects a finite number, got 'middle'", membrane_deck("center 0 middle"))
case("mem_zhi_below_zlo", f"{M} (zhi): the top end must lie above the bottom end",
     membrane_deck("", base="radius 0.005 zlo 0.005 zhi -0.005"))
case("mem_platens_and_zlo", f"{M} (platens): give either", membrane_deck("platens a b"))
case("mem_platens_unknown", f"{M} (platens): no fix with ID 'a'",
     membrane_deck("", base="radius 0.005 platens a b"))
case("mem_unknown_keyword", f"{M} (colour): unknown keyword", membrane_deck("colour red"))

# ---------------------------------------------------------------- pair_style gran: burgers, iwashita_oda
case("burgers_maxwell_zero", "parameter burgersViscosityMaxwell must be > 0",
     contact_deck(BURGERS_PAIR, dict(BURGERS, burgersViscosityMaxwell="0")))
case("burgers_kelvin_negative", "parameter burgersViscosityKelvin must be > 0",
     contact_deck(BURGERS_PAIR, dict(BURGERS, burgersViscosityKelvin="-1e8")))
case("burgers_stiffness_factor_zero", "parameter burgersStiffnessFactorMaxwell must be > 0",
     contact_deck(BURGERS_PAIR, dict(BURGERS, burgersStiffnessFactorMaxwell="0")))
case("burgers_kelvin_factor_zero", "parameter burgersStiffnessFactorKelvin must be > 0",
     contact_deck(BURGERS_PAIR, dict(BURGERS, burgersStiffnessFactorKelvin="0")))
case("burgers_creep_two", "parameter burgersCreep must be 0 (Hertz-Mindlin) or 1 (creep)",
     contact_deck(BURGERS_PAIR, BURGERS, pre_pair="fix cr all property/global burgersCreep scalar 2\n"))
case("combo_hooke_burgers", "'model hooke tangential burgers cohesion off rolling_friction off surface default' is not compiled",
     contact_deck("pair_style gran model hooke tangential burgers", BURGERS))
case("roll_jn_negative", "parameter coefficientRollingJn (Jn) must be >= 0",
     contact_deck(ROLL_PAIR, dict(ROLL, coefficientRollingJn="-0.8")))
case("roll_jn_overflow", "Illegal fix property/global command: value 1 of coefficientRollingJn expects a finite number, got '1e400'",
     contact_deck(ROLL_PAIR, dict(ROLL, coefficientRollingJn="1e400")))
case("roll_eta_negative", "parameter coefficientRotationalSliding (eta) must be >= 0",
     contact_deck(ROLL_PAIR, dict(ROLL, coefficientRotationalSliding="-1")))
case("roll_damping_negative", "parameter coefficientRollingDamping (beta",
     contact_deck(ROLL_PAIR + " rollingDamping on", dict(ROLL, coefficientRollingDamping="-0.1")))
case("roll_damping_overflow", "value 1 of coefficientRollingDamping expects a finite number",
     contact_deck(ROLL_PAIR + " rollingDamping on", dict(ROLL, coefficientRollingDamping="1e400")))
case("roll_damping_word", "while parsing 'rollingDamping' argument: unknown option or wrong keyword order: 'maybe'",
     contact_deck(ROLL_PAIR + " rollingDamping maybe", ROLL))
case("roll_torsion_word", "while parsing 'torsionTorque' argument",
     contact_deck(ROLL_PAIR + " torsionTorque 2", ROLL))
case("roll_damping_missing_property", "coefficientRollingDamping",
     contact_deck(ROLL_PAIR + " rollingDamping on", ROLL))

# ---------------------------------------------------------------- fix servo/wall/stress
S = "fix servo/wall/stress"
case("servo_vmax_missing", "the velocity cap 'vmax <v>' is required", servo_deck(SERVO_WALL))
case("servo_vmax_negative", "vmax", servo_deck(SERVO_WALL + " vmax -1"))
case("servo_alpha_zero", "relaxation factor must satisfy 0 < alpha <= 1", servo_deck(SERVO_WALL + " vmax 0.1 alpha 0"))
case("servo_kn_negative", "kn", servo_deck(SERVO_WALL + " vmax 0.1 kn -5"))
case("servo_damping_negative", "damping", servo_deck(SERVO_WALL + " vmax 0.1 damping -1"))
case("servo_damping_hertz_const_kn", "'damping hertz' needs 'kn hertz'",
     servo_deck(SERVO_WALL + " vmax 0.1 kn 1e5 damping hertz"))
case("servo_feedforward_word", "'off' or 'contacts', got 'maybe'",
     servo_deck(SERVO_WALL + " vmax 0.1 feedforward maybe"))
case("servo_integral_zero", "integral", servo_deck(SERVO_WALL + " vmax 0.1 integral 0"))
case("servo_target_negative", "must be > 0 (compression positive)",
     servo_deck("wall top axis 0 0 -1 target -1e5 area 1e-4 vmax 0.1"))
case("servo_target_word", "v_name, got 'high'",
     servo_deck("wall top axis 0 0 -1 target high area 1e-4 vmax 0.1"))
case("servo_area_zero", "area", servo_deck("wall top axis 0 0 -1 target 1e5 area 0 vmax 0.1"))
case("servo_axis_zero", "has zero length", servo_deck("wall top axis 0 0 0 target 1e5 area 1e-4 vmax 0.1"))
case("servo_target_missing", "needs 'target <stress|v_name>'", servo_deck("wall top axis 0 0 -1 area 1e-4 vmax 0.1"))
case("servo_wall_unknown", "no fix with ID 'nope'", servo_deck("wall nope axis 0 0 -1 target 1e5 area 1e-4 vmax 0.1"))
case("servo_wall_missing", "at least one 'wall", servo_deck("vmax 0.1"))
case("servo_unknown_keyword", "unknown keyword 'colour'", servo_deck(SERVO_WALL + " vmax 0.1 colour red"))
case("servo_alpha_word", "keyword 'alpha': expects a finite number, got 'half'", servo_deck(SERVO_WALL + " vmax 0.1 alpha half"))
case("servo_axis_word", "keyword 'axis': expects a finite number, got 'down'",
     servo_deck("wall top axis 0 0 down target 1e5 area 1e-4 vmax 0.1"))
case("servo_axis_overflow", "keyword 'axis'", servo_deck("wall top axis 0 0 1e400 target 1e5 area 1e-4 vmax 0.1"))
case("servo_target_overflow", "keyword 'target'", servo_deck("wall top axis 0 0 -1 target 1e400 area 1e-4 vmax 0.1"))
case("servo_area_overflow", "keyword 'area'", servo_deck("wall top axis 0 0 -1 target 1e5 area 1e400 vmax 0.1"))
case("servo_integral_overflow", "keyword 'integral'", servo_deck(SERVO_WALL + " vmax 0.1 integral 1e400"))
case("servo_kn_chars", "keyword 'kn': expects a finite number, got '1e5x'", servo_deck(SERVO_WALL + " vmax 0.1 kn 1e5x"))
case("servo_vmax_overflow", "vmax", servo_deck(SERVO_WALL + " vmax 1e400"))


# ---------------------------------------------------------------- template checks (issue 15)
# Decks a template renders, checked by the template's own lines (not a src_ext command): the
# restart-writer tag (templates/_restart_tag.j2) and the inertia-number WARNING. The lines under
# test are taken from the templates at generation time, so a case follows the template.
TEMPLATES = HERE.parent.parent / "templates"
WARN = {}                                   # name -> (expected WARNING substring, deck)


def restart_case(writer: str, writer_scale: str, reader: str, reader_scale: str, expect: str) -> str:
    """One deck: writes a restart tagged by `writer` at `writer_scale` (the template's tag line;
    writer None: no tag), clears, reads it back in a deck `reader` at `reader_scale` with the
    template's check lines."""
    from tools.deck import _env             # the renderer's own Jinja settings
    tmpl = _env().get_template("_restart_tag.j2")
    tag = tmpl.make_module({"case": writer, "scale": writer_scale}).restart_tag() if writer else ""
    check = tmpl.make_module({"case": reader, "scale": reader_scale}).restart_check("tagged.restart", expect)
    return deck(body=str(tag), restart_check=str(check))


R = "tagged.restart was written by"
case("restart_other_deck", f"ERROR: sand_triaxial (scale ci): {R} specimen_box (scale ci), this deck reads a restart of "
     "specimen_cylinder at scale ci", restart_case("specimen_box", "ci", "sand_triaxial", "ci", "specimen_cylinder"))
case("restart_other_scale", f"ERROR: sand_triaxial_creep (scale paper): {R} specimen_cylinder (scale ci), this deck reads "
     "a restart of specimen_cylinder at scale paper",
     restart_case("specimen_cylinder", "ci", "sand_triaxial_creep", "paper", "specimen_cylinder"))
case("restart_oedometer_scale", f"ERROR: aggregate_direct_shear (scale ci): {R} aggregate_oedometer (scale paper)",
     restart_case("aggregate_oedometer", "paper", "aggregate_direct_shear", "ci", "aggregate_oedometer"))
case("restart_specimen_for_aggregate", f"ERROR: aggregate_oedometer (scale paper): {R} specimen_cylinder (scale paper)",
     restart_case("specimen_cylinder", "paper", "aggregate_oedometer", "paper", "aggregate_oedometer"))


def cut_deck(name: str, overrides: dict) -> str:
    """The template `name` rendered (CI scale) with `overrides`, up to and including its inertia
    WARNING line (both the periodic cell and the direct shear state I before any geometry)."""
    import tempfile
    from tools.deck import render
    with tempfile.TemporaryDirectory() as tmp:
        text = render(name, "ci", overrides, outdir=Path(tmp)).read_text()
    lines = text.splitlines(keepends=True)
    end = next(i for i, ln in enumerate(lines) if ln.startswith('if "${inertia} > 1.000000001e-3"'))
    return "".join(lines[:end + 1]).replace("# overrides:", "# (rendered with)")


def warn_case(name: str, expect: str, deck: str):
    assert name not in WARN and name not in CASES, name
    WARN[name] = (expect, deck)


# periodic_triaxial at I = 4e-3 (d50 = (0.8 + 1.2)/2 mm, rho 1150, sigma3 100 kPa): I and the rate of I = 1e-3
_d50 = 0.5 * (0.0008 + 0.0012)
_rate = 4e-3 * (1e5 / 1150.0) ** 0.5 / _d50
_I = _rate * _d50 * (1150.0 / 1e5) ** 0.5
_rate_qs = 1.0e-3 * (1e5 / 1150.0) ** 0.5 / _d50
warn_case("inertia_periodic_triaxial",
          f"WARNING: periodic_triaxial: inertia number I={_I:.15g} > 1e-3 (not quasi-static): rate <= {_rate_qs:.15g} 1/s",
          cut_deck("periodic_triaxial", {"inertia_number": 4e-3}))
# direct_shear (mudstone_quick_shear, CI): shear_velocity 0.05 m/s on L = 0.1 m, d = r_min + r_max,
# rho = 2650 x 100 (mass scaling), p = sigma_n 200 kPa
_gd = 0.05 / 0.1
_isc = 2.0 * (0.5 * (0.0036 + 0.0045)) * (2650.0 * 100.0 / 2e5) ** 0.5
warn_case("inertia_direct_shear",
          f"WARNING: direct_shear: inertia number I={_gd * _isc:.15g} > 1e-3 (not quasi-static): shear_velocity <= "
          f"{1.0e-3 / _isc * 0.1:.15g} m/s",
          cut_deck("mudstone_quick_shear", {"shear_velocity": 0.05}))


def write_all(folder: Path = HERE):
    for old in folder.glob("*.in"):
        old.unlink()
    for name, (expect, deck) in sorted(CASES.items()):
        (folder / f"{name}.in").write_text(f"# expect: {expect}\n" + deck)
    for name, (expect, deck) in sorted(WARN.items()):
        (folder / f"{name}.in").write_text(f"# expect-warning: {expect}\n" + deck)
    (folder / "plate.stl").write_text(
        "solid plate\n"
        "facet normal 0 0 1\nouter loop\nvertex -0.01 -0.01 0.005\nvertex 0.01 -0.01 0.005\n"
        "vertex 0.01 0.01 0.005\nendloop\nendfacet\n"
        "facet normal 0 0 1\nouter loop\nvertex -0.01 -0.01 0.005\nvertex 0.01 0.01 0.005\n"
        "vertex -0.01 0.01 0.005\nendloop\nendfacet\nendsolid plate\n")
    return len(CASES) + len(WARN)


if __name__ == "__main__":
    print(f"{write_all()} cases written to {HERE}")
