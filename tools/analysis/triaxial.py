"""Drained triaxial compression: stress-strain curves, friction angles, characteristic states.

Input: a table of a triaxial test (``fix print`` output read by :func:`tools.readers.read_print`,
a thermo block of :func:`tools.readers.read_thermo`, or any DataFrame / dict of arrays) with an
axial strain column, a volumetric strain column and either (sigma1, sigma3), (q, p) or
(q, sigma3); :func:`loading_branch` keeps the monotonic shearing part (e.g. ``creep == 0`` of
the ``triaxial.print`` written by ``templates/triaxial.in.j2``, then
``analyse_triaxial(branch, sigma1="sig1_Pa", sigma3="sig3_Pa")``).  Every function here is
pure (arrays in, numbers/DataFrames out); plotting is in :mod:`tools.plots`.

Units and signs (geomechanics)
------------------------------
Stresses in Pa, **compression positive**; strains dimensionless (not %), **compression
positive**: axial strain ``eps_a > 0`` when the specimen shortens, volumetric strain
``eps_v > 0`` when its volume decreases (contraction), ``eps_v < 0`` dilation.  Tables that
use the other sign (e.g. ``eps_v = (V - V0)/V0`` from LIGGGHTS) are flipped with
``eps_v_sign=-1`` (and ``eps_a_sign``); percent columns with ``strain_scale=0.01``, kPa with
``stress_scale=1e3``.  Axisymmetric compression: sigma1 axial, sigma2 = sigma3 radial::

    q = sigma1 - sigma3,   p = (sigma1 + 2 sigma3) / 3
    sigma1 = p + 2q/3,     sigma3 = p - q/3

Mobilized friction angle (cohesionless): ``sin(phi_mob) = (sigma1 - sigma3) / (sigma1 + sigma3)``.
Peak angle ``phi_p = max phi_mob``; critical-state angle ``phi_cs`` = mean of phi_mob over the last
:data:`CS_FRACTION` of the axial-strain range (``q_cs``, ``p_cs``, ``eps_v`` rate likewise).

Characteristic states (seed 001, Section 3.1, Figs 7-8)
--------------------------------------------------------
Seed 001 names five points of the q-eps_a / eps_v-eps_a curves; it defines them in words only.
The criteria used here (:func:`characteristic_states`):

* **A, initial yield** (end of the quasi-linear start, "beginning of the volume change"): the
  first point where q falls more than :data:`YIELD_DEVIATION` (5 %) below the initial tangent
  line ``q0 + E0 (eps_a - eps_a0)``; ``E0`` is the least-squares slope through the samples with
  ``q - q0 <= INITIAL_FIT_FRACTION * (q_peak - q0)`` (at least 3 samples).  The crossing is
  interpolated linearly between samples.
* **B, phase transformation** (shear contraction turns into dilation, ``d eps_v / d eps_a = 0``,
  maximum contraction): the maximum of eps_v, located by the vertex of the parabola through
  the maximal sample and its neighbours; only if eps_v afterwards decreases by more than
  :data:`PT_MIN_DILATION` (otherwise the specimen contracts to the end: hardening, no B).
* **C, peak**: the maximum of q (parabolic vertex as for B).  ``peak_is_interior`` is False
  when the maximum lies in the last CS_FRACTION of the test (a hardening curve: the "peak" is
  the end of loading).  Also reported: the strain of the fastest dilation
  (``eps_a_max_dilation_rate``), which seed 001 associates with C for softening curves.
* **D, critical state** ("volume change levelling off" while q stabilizes): the first sample
  at or after C from which, to the end of the test, ``|q - q_cs| <= CS_Q_BAND * q_cs`` and
  ``|d eps_v / d eps_a| <= CS_DILATANCY_TOL``.  None if the test never settles (q still
  climbing; seed 001's hardening curves, where peak and critical coincide at the end, D').
* **E, end**: the last sample.

Softening vs hardening: a curve is *softening* when its peak is interior and
``(q_peak - q_cs) / q_peak > SOFTENING_THRESHOLD`` (post-peak drop of q relative to the
peak), *hardening* otherwise.

Creep rupture (seed 003, Section 3.3): a creep path (eps_a growing at constant q) ruptures
where it meets the post-peak branch of the complete stress-strain curve;
:func:`creep_rupture` calls :func:`tools.analysis.creep.creep_rupture_strain` /
:func:`tools.analysis.creep.intersect_path_with_curve`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .creep import creep_rupture_strain, intersect_path_with_curve

__all__ = [
    "CS_FRACTION", "YIELD_DEVIATION", "INITIAL_FIT_FRACTION", "PT_MIN_DILATION", "CS_Q_BAND",
    "CS_DILATANCY_TOL", "SOFTENING_THRESHOLD", "triaxial_curve", "mobilized_friction_deg",
    "loading_branch", "peak_friction", "critical_state", "characteristic_states", "classify_curve",
    "creep_rupture", "TriaxialResult", "analyse_triaxial",
]

#: share of the axial-strain range at the end of the test averaged for the critical state
CS_FRACTION = 0.10
#: state A: q more than this fraction below the initial tangent line
YIELD_DEVIATION = 0.05
#: state A: initial tangent fitted through q - q0 <= this fraction of (q_peak - q0)
INITIAL_FIT_FRACTION = 0.2
#: state B: eps_v must drop by more than this (strain) after its maximum
PT_MIN_DILATION = 1e-4
#: state D: q within this relative band of q_cs ...
CS_Q_BAND = 0.05
#: ... and |d eps_v / d eps_a| below this
CS_DILATANCY_TOL = 0.05
#: softening when the post-peak drop (q_peak - q_cs) / q_peak exceeds this
SOFTENING_THRESHOLD = 0.05

_STATE_NAMES = {"A": "initial yield", "B": "phase transformation", "C": "peak",
                "D": "critical state", "E": "end of loading"}


def _col(table, name, what):
    try:
        v = table[name]
    except (KeyError, IndexError, TypeError):
        have = list(table.columns) if hasattr(table, "columns") else list(table)
        raise ValueError(f"{what} column {name!r} not in the table (columns: {have})") from None
    return np.asarray(v, dtype=float)


def triaxial_curve(table, eps_a="eps_a", eps_v="eps_v", sigma1=None, sigma3=None, q=None,
                   p=None, strain_scale: float = 1.0, stress_scale: float = 1.0,
                   eps_a_sign: float = 1.0, eps_v_sign: float = 1.0, zero_strain: bool = False
                   ) -> pd.DataFrame:
    """Standard curve table from a triaxial record.

    ``eps_a``, ``eps_v``, ``sigma1``, ``sigma3``, ``q``, ``p``: column names in ``table``; give one
    of the pairs (sigma1, sigma3), (q, p), (q, sigma3), (sigma1, p).  Scales/signs as in the
    module doc; ``zero_strain`` subtracts the first strain values.

    Returns a DataFrame sorted by nothing (test order kept) with ``eps_a eps_v sigma1 sigma3 q p
    eta`` (= q/p) ``sin_phi_mob phi_mob_deg`` and ``dilatancy`` (= -d eps_v / d eps_a, positive
    when dilating), SI.
    """
    ea = eps_a_sign * strain_scale * _col(table, eps_a, "axial strain")
    ev = eps_v_sign * strain_scale * _col(table, eps_v, "volumetric strain")
    get = {k: (None if v is None else stress_scale * _col(table, v, k))
           for k, v in (("sigma1", sigma1), ("sigma3", sigma3), ("q", q), ("p", p))}
    s1, s3, qq, pp = get["sigma1"], get["sigma3"], get["q"], get["p"]
    if s1 is not None and s3 is not None:
        pass
    elif qq is not None and pp is not None:
        s1, s3 = pp + 2.0 * qq / 3.0, pp - qq / 3.0
    elif qq is not None and s3 is not None:
        s1 = s3 + qq
    elif s1 is not None and pp is not None:
        s3 = 1.5 * pp - 0.5 * s1
    else:
        raise ValueError("give sigma1 and sigma3, or q and p, or q and sigma3, or sigma1 and p")
    if zero_strain and len(ea):
        ea, ev = ea - ea[0], ev - ev[0]
    qv = s1 - s3
    pv = (s1 + 2.0 * s3) / 3.0
    with np.errstate(invalid="ignore", divide="ignore"):
        eta = qv / pv
        dil = -np.gradient(ev, ea) if len(ea) > 2 else np.full(len(ea), np.nan)
    return pd.DataFrame({"eps_a": ea, "eps_v": ev, "sigma1": s1, "sigma3": s3, "q": qv, "p": pv,
                         "eta": eta, "sin_phi_mob": _sin_phi(s1, s3),
                         "phi_mob_deg": mobilized_friction_deg(s1, s3), "dilatancy": dil})


def loading_branch(table, stage_column: str | None = None, stage_value=0,
                   eps_a: str = "eps_a") -> pd.DataFrame:
    """The monotonic shearing branch of a record, ready for :func:`characteristic_states`.

    ``stage_column``/``stage_value``: keep only rows of that stage (e.g. ``creep == 0`` in the
    ``triaxial.print`` of ``templates/triaxial.in.j2``: columns ``time_s creep eps_a eps_r
    eps_v eps_q sig1_Pa sig3_Pa ... q_Pa p_Pa``, eps_v = 1 - V/V0, contraction positive).
    Then rows whose ``eps_a`` does not exceed every earlier value (DEM noise, pauses) are
    dropped, so eps_a is strictly increasing.  Row order kept, index reset.
    """
    t = table if isinstance(table, pd.DataFrame) else pd.DataFrame(table)
    if stage_column is not None:
        t = t[t[stage_column] == stage_value]
    ea = t[eps_a].to_numpy(float)
    prev = np.maximum.accumulate(np.concatenate([[-np.inf], ea[:-1]])) if len(ea) else ea
    return t[ea > prev].reset_index(drop=True)


def _sin_phi(s1, s3):
    s1, s3 = np.asarray(s1, float), np.asarray(s3, float)
    with np.errstate(invalid="ignore", divide="ignore"):
        return (s1 - s3) / (s1 + s3)


def mobilized_friction_deg(sigma1, sigma3):
    """``phi_mob = asin((sigma1 - sigma3) / (sigma1 + sigma3))`` in degrees (NaN where undefined)."""
    s = _sin_phi(sigma1, sigma3)
    with np.errstate(invalid="ignore"):
        return np.degrees(np.arcsin(np.where(np.abs(s) <= 1.0, s, np.nan)))


def _tail(eps_a, fraction):
    ea = np.asarray(eps_a, float)
    lo, hi = np.nanmin(ea), np.nanmax(ea)
    return ea >= hi - (fraction + 1e-12) * (hi - lo)    # 1e-12: grid points on the bound count


def peak_friction(curve: pd.DataFrame) -> dict:
    """``phi_p_deg`` (max phi_mob), ``eps_a`` at it, ``q_peak`` (max q, Pa) and its ``eps_a_q_peak``."""
    i = int(np.nanargmax(curve["phi_mob_deg"].to_numpy()))
    j = int(np.nanargmax(curve["q"].to_numpy()))
    return {"phi_p_deg": float(curve["phi_mob_deg"].iloc[i]), "eps_a_phi_p": float(curve["eps_a"].iloc[i]),
            "q_peak": float(curve["q"].iloc[j]), "eps_a_q_peak": float(curve["eps_a"].iloc[j])}


def critical_state(curve: pd.DataFrame, fraction: float = CS_FRACTION) -> dict:
    """Means over the last ``fraction`` of the axial-strain range: ``phi_cs_deg q_cs p_cs eta_cs
    eps_v_cs dilatancy_cs`` (the mean slope -d eps_v/d eps_a there) and ``eps_a_cs_start``."""
    if not 0 < fraction <= 1:
        raise ValueError("fraction must be in (0, 1]")
    m = _tail(curve["eps_a"], fraction)
    c = curve[m]
    sl = np.polyfit(c["eps_a"], c["eps_v"], 1)[0] if len(c) >= 2 and np.ptp(c["eps_a"]) > 0 else np.nan
    return {"phi_cs_deg": float(c["phi_mob_deg"].mean()), "q_cs": float(c["q"].mean()),
            "p_cs": float(c["p"].mean()), "eta_cs": float(c["eta"].mean()),
            "eps_v_cs": float(c["eps_v"].mean()), "dilatancy_cs": float(-sl),
            "eps_a_cs_start": float(c["eps_a"].min())}


def _vertex(x, y, i):
    """Sub-sample location of an extremum at sample i: vertex of the parabola through i-1, i, i+1."""
    if i <= 0 or i >= len(x) - 1:
        return float(x[i]), float(y[i])
    xs, ys = x[i - 1:i + 2], y[i - 1:i + 2]
    try:
        a, b, c = np.polyfit(xs, ys, 2)
    except (np.linalg.LinAlgError, ValueError):
        return float(x[i]), float(y[i])
    if a == 0 or not np.isfinite(a):
        return float(x[i]), float(y[i])
    xv = -b / (2 * a)
    if not xs[0] <= xv <= xs[2]:
        return float(x[i]), float(y[i])
    return float(xv), float(np.polyval([a, b, c], xv))


def _interp_at(curve, eps):
    ea = curve["eps_a"].to_numpy()
    return {k: float(np.interp(eps, ea, curve[k].to_numpy())) for k in ("q", "p", "eps_v", "phi_mob_deg")}


def characteristic_states(curve: pd.DataFrame, cs_fraction: float = CS_FRACTION,
                          yield_deviation: float = YIELD_DEVIATION,
                          initial_fit_fraction: float = INITIAL_FIT_FRACTION,
                          pt_min_dilation: float = PT_MIN_DILATION, cs_q_band: float = CS_Q_BAND,
                          cs_dilatancy_tol: float = CS_DILATANCY_TOL) -> pd.DataFrame:
    """States A-E of seed 001 (criteria in the module doc) from a :func:`triaxial_curve` table.

    The curve must be a monotonic loading record (``eps_a`` increasing).  Returns a DataFrame
    indexed by ``state`` (A..E) with ``name found index eps_a q p eps_v phi_mob_deg criterion``;
    states not reached have ``found = False`` and NaN values (index -1).
    """
    ea = curve["eps_a"].to_numpy(float)
    if len(ea) < 5:
        raise ValueError("need at least 5 samples")
    if np.any(np.diff(ea) <= 0):
        raise ValueError("eps_a must be strictly increasing (one monotonic loading branch)")
    q = curve["q"].to_numpy(float)
    ev = curve["eps_v"].to_numpy(float)
    rows = {}

    def put(state, idx, eps, criterion):
        if idx is None:
            rows[state] = dict(name=_STATE_NAMES[state], found=False, index=-1, eps_a=np.nan,
                               q=np.nan, p=np.nan, eps_v=np.nan, phi_mob_deg=np.nan,
                               criterion=criterion)
        else:
            rows[state] = dict(name=_STATE_NAMES[state], found=True, index=int(idx),
                               eps_a=float(eps), **_interp_at(curve, eps), criterion=criterion)

    # A: departure from the initial tangent
    ipk = int(np.argmax(q))
    q0, e0 = q[0], ea[0]
    lead = (q[:ipk + 1] - q0) <= initial_fit_fraction * (q[ipk] - q0)
    nfit = int(np.argmin(lead)) if not lead.all() else len(lead)
    nfit = min(max(3, nfit), len(q))
    E0 = float(np.polyfit(ea[:nfit] - e0, q[:nfit] - q0, 1)[0])
    line = q0 + E0 * (ea - e0)
    with np.errstate(invalid="ignore", divide="ignore"):
        dev = (line - q) - yield_deviation * np.abs(line - q0)   # > 0: q more than 5 % below the line
    ia = None
    cand = np.nonzero((dev > 0) & (np.arange(len(q)) >= 1))[0]
    if len(cand) and np.isfinite(E0) and E0 > 0:
        ia = int(cand[0])
        a, b = dev[ia - 1], dev[ia]
        eps_A = ea[ia - 1] + (ea[ia] - ea[ia - 1]) * (-a / (b - a) if b != a and a <= 0 else 0.0)
    put("A", ia, eps_A if ia is not None else np.nan,
        f"q < (1 - {yield_deviation:g}) x initial tangent (E0 = {E0:.6g} Pa)")

    # B: maximum contraction
    ib = int(np.argmax(ev))
    if ib < len(ev) - 1 and (ev[ib] - ev[ib:].min()) > pt_min_dilation:
        eps_B, _ = _vertex(ea, ev, ib)
        put("B", ib, eps_B, f"max eps_v (d eps_v/d eps_a = 0), dilation after > {pt_min_dilation:g}")
    else:
        put("B", None, np.nan, "eps_v never decreases after its maximum (contractive to the end)")

    # C: peak of q
    eps_C, _ = _vertex(ea, q, ipk)
    put("C", ipk, eps_C, "max q")

    # D: critical state
    cs = critical_state(curve, cs_fraction)
    qcs = cs["q_cs"]
    rate = np.gradient(ev, ea)
    ok = (np.abs(q - qcs) <= cs_q_band * abs(qcs)) & (np.abs(rate) <= cs_dilatancy_tol)
    # first index k >= peak such that ok[k:] all True
    bad = np.nonzero(~ok)[0]
    kD = (int(bad[-1]) + 1) if len(bad) else 0
    kD = max(kD, ipk)
    if kD < len(q) and ok[kD:].all() and kD < len(q) - 1:
        put("D", kD, ea[kD], f"|q - q_cs| <= {cs_q_band:g} q_cs and |d eps_v/d eps_a| <= "
                             f"{cs_dilatancy_tol:g} from here to the end")
    else:
        put("D", None, np.nan, "q / eps_v do not settle before the end of the test")

    put("E", len(q) - 1, ea[-1], "last sample")
    out = pd.DataFrame.from_dict(rows, orient="index")
    out.index.name = "state"
    return out


def classify_curve(curve: pd.DataFrame, threshold: float = SOFTENING_THRESHOLD,
                   cs_fraction: float = CS_FRACTION) -> dict:
    """``behaviour`` ('softening' / 'hardening'), ``drop`` = (q_peak - q_cs)/q_peak, ``peak_is_interior``.

    Softening iff the peak lies before the last ``cs_fraction`` of the strain range and
    ``drop > threshold``.
    """
    q = curve["q"].to_numpy(float)
    ea = curve["eps_a"].to_numpy(float)
    ipk = int(np.nanargmax(q))
    cs = critical_state(curve, cs_fraction)
    interior = bool(ea[ipk] < cs["eps_a_cs_start"])
    drop = (q[ipk] - cs["q_cs"]) / q[ipk] if q[ipk] != 0 else np.nan
    soft = interior and drop > threshold
    return {"behaviour": "softening" if soft else "hardening", "drop": float(drop),
            "peak_is_interior": interior}


def creep_rupture(curve: pd.DataFrame, q_creep: float, path_eps_a=None, path_q=None,
                  start_strain=None) -> dict:
    """Creep rupture: where a creep path meets the complete stress-strain curve q(eps_a).

    Without a path: the horizontal line q = ``q_creep`` (Pa) from ``start_strain`` (default:
    where the curve first reaches q_creep) -- :func:`tools.analysis.creep.creep_rupture_strain`.
    With a recorded path (``path_eps_a``, ``path_q``: a creep test's axial strain and q):
    :func:`tools.analysis.creep.intersect_path_with_curve`.  Returns ``ruptures`` (bool),
    ``eps_a`` and ``q`` at rupture (NaN when the path never meets the curve, e.g.
    q_creep below the residual q) and ``method``.
    """
    ea = curve["eps_a"].to_numpy(float)
    q = curve["q"].to_numpy(float)
    if path_eps_a is None:
        s = creep_rupture_strain(q_creep, ea, q, start_strain=start_strain)
        if s is None:
            return {"ruptures": False, "eps_a": np.nan, "q": np.nan, "method": "constant q"}
        return {"ruptures": True, "eps_a": float(s), "q": float(q_creep), "method": "constant q"}
    if path_q is None:
        path_q = np.full(len(np.asarray(path_eps_a)), float(q_creep))
    hit = intersect_path_with_curve(path_eps_a, path_q, ea, q)
    if hit is None:
        return {"ruptures": False, "eps_a": np.nan, "q": np.nan, "method": "path"}
    return {"ruptures": True, "eps_a": hit[0], "q": hit[1], "method": "path"}


@dataclass
class TriaxialResult:
    """Everything :func:`analyse_triaxial` finds (SI; angles in degrees)."""
    curve: pd.DataFrame
    states: pd.DataFrame
    phi_p_deg: float
    phi_cs_deg: float
    q_peak: float
    q_cs: float
    p_cs: float
    behaviour: str
    drop: float
    peak_is_interior: bool
    eps_a_max_dilation_rate: float
    extras: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """Scalars and the states' axial strains as a flat dict (for JSON/reports)."""
        d = {k: getattr(self, k) for k in ("phi_p_deg", "phi_cs_deg", "q_peak", "q_cs", "p_cs",
                                           "behaviour", "drop", "peak_is_interior",
                                           "eps_a_max_dilation_rate")}
        for s, r in self.states.iterrows():
            d[f"eps_a_{s}"] = float(r["eps_a"])
            d[f"q_{s}"] = float(r["q"])
        d.update(self.extras)
        return d


def analyse_triaxial(table, cs_fraction: float = CS_FRACTION,
                     softening_threshold: float = SOFTENING_THRESHOLD, **columns) -> TriaxialResult:
    """:func:`triaxial_curve` + friction angles + :func:`characteristic_states` + :func:`classify_curve`.

    ``table`` is a DataFrame (or a curve already made by :func:`triaxial_curve`, recognized by
    its columns when no column keywords are given); ``columns`` go to :func:`triaxial_curve`.
    """
    std = {"eps_a", "eps_v", "sigma1", "sigma3", "q", "p", "phi_mob_deg", "eta", "dilatancy"}
    if not columns and hasattr(table, "columns") and std <= set(table.columns):
        curve = table
    else:
        if not columns and hasattr(table, "columns") and {"q", "p"} <= set(table.columns):
            columns = {"q": "q", "p": "p"}
        curve = triaxial_curve(table, **columns)
    pk = peak_friction(curve)
    cs = critical_state(curve, cs_fraction)
    st = characteristic_states(curve, cs_fraction=cs_fraction)
    cl = classify_curve(curve, softening_threshold, cs_fraction)
    dil = curve["dilatancy"].to_numpy(float)
    emd = float(curve["eps_a"].iloc[int(np.nanargmax(dil))]) if np.isfinite(dil).any() else np.nan
    return TriaxialResult(curve=curve, states=st, phi_p_deg=pk["phi_p_deg"],
                          phi_cs_deg=cs["phi_cs_deg"], q_peak=pk["q_peak"], q_cs=cs["q_cs"],
                          p_cs=cs["p_cs"], behaviour=cl["behaviour"], drop=cl["drop"],
                          peak_is_interior=cl["peak_is_interior"], eps_a_max_dilation_rate=emd,
                          extras={"eta_cs": cs["eta_cs"], "dilatancy_cs": cs["dilatancy_cs"]})
