"""Observables: the same quantity computed from a simulation's raw output as was measured.

A *test record* is what one simulated test (one dataset row) produces; its format depends on
the test kind:

``creep_stage``  single-level creep (after Chen's method, or a fresh specimen per level):
    ``{"t": s array from load application, "strain": array, "duration": s,
       "t_failure": s or inf}`` -- the record ends at failure when ``t_failure < duration``.
``quick_shear``  monotonic shear to failure: ``{"strain": array, "stress": Pa array}``.
``triaxial_shear`` drained triaxial shearing: ``{"strain": eps_a, "stress": q (Pa),
       "sigma3": Pa array}``.

Every observable has a name, the test it reads, its SI unit, a *tag* used by the residual
signatures (``time_dependent``, ``failure``, ``strength``, ``stiffness``), the space in which
residuals are taken (``linear`` or ``log``) and an absolute noise floor (SI). The real DEM
adaptor must produce the same records from LIGGGHTS output (thermo/print tables) so that
simulation and test are reduced by the same functions (tools.analysis.creep).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..analysis import creep as C


@dataclass(frozen=True)
class Observable:
    name: str
    test: str
    unit: str
    tag: str
    space: str
    floor: float
    description: str
    compute: Callable[[dict], float]
    sense: float = 1.0          # +1: a larger value means more of the tagged property; -1: less


def _metrics(rec):
    key = "_metrics"
    if key not in rec:
        rec[key] = C.stage_metrics(rec["t"], rec["strain"])
    return rec[key]


def _ttf(rec):
    tf = float(rec.get("t_failure", math.inf))
    return max(min(tf, float(rec["duration"])), TTF_FLOOR)


TTF_FLOOR = 1.0        # s: failure on loading counts as 1 s (keeps log10 finite)
REGISTRY: dict[str, Observable] = {}


def register(obs: Observable):
    REGISTRY[obs.name] = obs
    return obs


for _name, _tag, _unit, _floor, _desc, _fn in [
    ("instantaneous_strain", "stiffness", "1", 1e-6, "strain at load application",
     lambda r: _metrics(r).instantaneous_strain),
    ("creep_strain_after_decel", "time_dependent", "1", 1e-6,
     "creep strain when decelerating creep ends (stage_metrics criterion)",
     lambda r: _metrics(r).creep_strain_after_decel),
    ("creep_strain_end", "time_dependent", "1", 1e-6, "creep strain at the end of the record",
     lambda r: _metrics(r).creep_strain_end),
    ("creep_share", "time_dependent", "1", 0.02, "creep / total strain after decelerating creep",
     lambda r: _metrics(r).creep_share),
    ("decel_duration", "time_dependent", "s", 3600.0, "duration of decelerating creep",
     lambda r: _metrics(r).decel_duration),
    ("steady_rate", "time_dependent", "1/s", 1e-12, "steady-stage strain rate (tail fit)",
     lambda r: _metrics(r).steady_rate),
]:
    register(Observable(_name, "creep_stage", _unit, _tag, "linear", _floor, _desc, _fn))

register(Observable("time_to_failure", "creep_stage", "s", "failure", "log", 0.05,
                    "time to creep failure, capped at the stage duration (log10 residual; "
                    "floor in decades)", _ttf))
register(Observable("tau_peak", "quick_shear", "Pa", "strength", "linear", 1e3,
                    "peak shear stress of a quick shear test",
                    lambda r: float(np.max(r["stress"]))))


def _phi_peak(r):
    """Peak mobilised friction angle, sin(phi) = (s1 - s3)/(s1 + s3) = q/(q + 2 s3) (radians)."""
    q, s3 = np.asarray(r["stress"], float), np.asarray(r["sigma3"], float)
    return float(np.max(np.arcsin(np.clip(q / (q + 2.0 * s3), -1.0, 1.0))))


register(Observable("q_peak", "triaxial_shear", "Pa", "strength", "linear", 1e3,
                    "peak deviator stress q = s1 - s3 of a drained triaxial test",
                    lambda r: float(np.max(r["stress"]))))
register(Observable("phi_peak", "triaxial_shear", "rad", "strength", "linear", 1e-3,
                    "peak friction angle asin(q / (q + 2 s3)) of a drained triaxial test", _phi_peak))


# ---- scalars of a drained triaxial curve (the same functions reduce a measured curve and a
# simulated record: tools.analysis.triaxial). Record: {"strain": eps_a, "stress": q (Pa),
# "sigma3": Pa array, "eps_v": contraction-positive volumetric strain (needed by the eps_v ones)}.
def _tx(r):
    key = "_tx"
    if key not in r:
        from ..analysis import triaxial as TX
        ea = np.asarray(r["strain"], float)
        ev = np.asarray(r["eps_v"], float) if "eps_v" in r else np.full(ea.shape, np.nan)
        r[key] = TX.triaxial_curve({"eps_a": ea, "eps_v": ev, "q": np.asarray(r["stress"], float),
                                    "sigma3": np.asarray(r["sigma3"], float)}, q="q", sigma3="sigma3")
    return r[key]


def _need_ev(r, name):
    if "eps_v" not in r:
        raise KeyError(f"observable {name!r} needs the volumetric strain 'eps_v' in the triaxial "
                       "record (the dataset or the simulator adaptor does not provide it)")


def _eps_a_peak(r):
    from ..analysis import triaxial as TX
    return TX.peak_friction(_tx(r))["eps_a_q_peak"]


def _phi_cs(r):
    from ..analysis import triaxial as TX
    return math.radians(TX.critical_state(_tx(r))["phi_cs_deg"])


def _softening(r):
    """Post-peak drop of q relative to the peak, (q_peak - q_cs) / q_peak (0: no softening)."""
    from ..analysis import triaxial as TX
    c = _tx(r)
    qp = TX.peak_friction(c)["q_peak"]
    return float((qp - TX.critical_state(c)["q_cs"]) / qp) if qp > 0 else 0.0


def _eps_v_end(r):
    _need_ev(r, "eps_v_end")
    return float(np.asarray(r["eps_v"], float)[-1])


def _psi_max(r):
    """Maximum dilatancy angle, sin(psi) = -(d eps_v/d eps_a) / (2 - d eps_v/d eps_a) (axisymmetric
    compression, eps_v = eps_a + 2 eps_r), from a 5-point moving mean of the slope (radians)."""
    _need_ev(r, "psi_max")
    c = _tx(r)
    d = -c["dilatancy"].to_numpy(float)          # d eps_v / d eps_a
    if len(d) >= 5:
        d = np.convolve(d, np.ones(5) / 5, mode="valid")
    with np.errstate(invalid="ignore", divide="ignore"):
        s = -d / (2.0 - d)
    s = s[np.isfinite(s)]
    return float(math.asin(min(max(np.max(s), -1.0), 1.0))) if s.size else float("nan")


def _e50(r):
    """Secant modulus at half the peak deviator: q_50 / eps_a(q_50) on the rising branch (Pa)."""
    c = _tx(r)
    ea, q = c["eps_a"].to_numpy(float), c["q"].to_numpy(float)
    j = int(np.nanargmax(q))
    half = 0.5 * q[j]
    k = int(np.argmax(q[: j + 1] >= half))
    if k == 0:
        return float(half / ea[0]) if ea[0] > 0 else float("nan")
    e = np.interp(half, [q[k - 1], q[k]], [ea[k - 1], ea[k]])
    return float(half / e) if e > 0 else float("nan")


for _name, _tag, _unit, _floor, _desc, _fn, _sense in [
    ("eps_a_peak", "peak_strain", "1", 1e-3, "axial strain at the peak of q", _eps_a_peak, 1.0),
    ("phi_cs", "critical", "rad", 1e-3, "critical-state friction angle: mean mobilised angle over "
     "the last 10 % of the axial-strain range", _phi_cs, 1.0),
    ("softening", "softening", "1", 0.01, "post-peak drop (q_peak - q_cs) / q_peak", _softening, 1.0),
    ("eps_v_end", "dilation", "1", 1e-4, "volumetric strain (contraction positive) at the end of "
     "the record", _eps_v_end, -1.0),
    ("psi_max", "dilation", "rad", 1e-3, "maximum dilatancy angle", _psi_max, 1.0),
    ("E50", "stiffness", "Pa", 1e5, "secant modulus at half the peak deviator", _e50, -1.0),
]:
    register(Observable(_name, "triaxial_shear", _unit, _tag, "linear", _floor, _desc, _fn, _sense))

#: the scalars a measured triaxial curve is reduced to (those needing eps_v only when it is given)
CREEP_CURVE_SCALARS = ("instantaneous_strain", "creep_strain_after_decel", "creep_strain_end",
                       "creep_share", "decel_duration", "steady_rate")   # derived from a creep_curve
CURVE_SCALARS = ("q_peak", "phi_peak", "eps_a_peak", "phi_cs", "softening", "E50", "eps_v_end", "psi_max")
NEEDS_EPS_V = ("eps_v_end", "psi_max")


PRIMARY_MIN = 1.0e-4    # creep strain after decelerating creep that counts as primary creep


def _primary(r):
    """1 if the record shows primary (decelerating) creep of at least PRIMARY_MIN, else 0: the
    yes/no statement a paper makes when it gives no creep numbers (seed 003 Section 4)."""
    return 1.0 if _metrics(r).creep_strain_after_decel >= PRIMARY_MIN else 0.0


def _held(r):
    """1 if the stage carried its load to the end of its duration, else 0: the record's own
    ``stage_held`` where the deck measures the held stress (the direct shear box: median
    creep-phase shear stress >= 95 % of the target, tools.seeds.seed000_predict), otherwise no
    creep failure before the end of the stage (t_failure >= duration)."""
    if "stage_held" in r:
        return 1.0 if r["stage_held"] else 0.0
    return 1.0 if float(r.get("t_failure", math.inf)) >= float(r["duration"]) else 0.0


register(Observable("stage_held", "creep_stage", "1", "failure", "linear", 0.05,
                    "stage held (1: its stress carried to the end of the stage) or creep failure "
                    "in the stage (0)", _held))
register(Observable("primary_creep", "creep_stage", "1", "time_dependent", "linear", 0.05,
                    f"primary creep present (1) or not (0): creep strain after decelerating creep "
                    f">= {PRIMARY_MIN:g}", _primary))


def compute(name: str, record: dict) -> float:
    return float(REGISTRY[name].compute(record))


def transform(name: str, values):
    """Values in the space residuals are taken in (log10 for 'log' observables)."""
    v = np.asarray(values, dtype=float)
    if REGISTRY[name].space == "log":
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.log10(np.maximum(v, 1e-300))
    return v
