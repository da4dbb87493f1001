"""Contact-based micromechanics of a granular specimen: stress, fabric, sliding, force chains.

Seed 003 (Wang, Lau & Gao 2014, Section 4) describes creep through these quantities; this module
computes them per dump frame from the contact list of ``compute pair/gran/local`` (see
:func:`tools.readers.read_pair_local`) matched by timestep to a per-atom dump.

Units and signs
---------------
SI throughout: positions and branch vectors m, forces N, volumes m^3, stresses Pa, angles in
degrees where a column name says ``_deg``.  **Stresses are compression-positive**
(geomechanics convention): an assembly squeezed by its walls has ``p > 0``.

Per contact ``c`` between particles 1 and 2 (the ``id1``/``id2`` of the dump):

* branch vector ``l = x2 - x1`` (centre of 1 to centre of 2, m; minimum image across periodic
  box dimensions), length ``R = |l|``, unit normal ``n = l / R`` (for spheres the contact
  normal lies along the line of centres);
* ``f`` = the force **on particle 1** (the ``fx fy fz`` columns of LIGGGHTS; checked on a
  consolidated specimen: ``f . (x1 - x2) > 0`` for a pushing contact); the force on particle 2
  is ``-f``;
* normal force ``N = -f . n`` (N, positive when the contact pushes the particles apart) and
  normal/tangential vectors ``f_n = (f . n) n``, ``f_t = f - f_n``, ``T = |f_t|``.  When the dump
  has ``force_normal``/``force_tangential`` columns (``fnx..``, ``ftx..``) those are used
  instead of the decomposition (they also exclude cohesion, which is in ``fx..``).

Average stress (Love-Weber; seed 003 Eq 14)::

    sigma_ij = (1/V) sum_c l_i (-f)_j
             = (1/V) sum_c R N n_i n_j  +  (1/V) sum_c R T n_i t_j
               \\-- normal part sigma^n --/    \\-- tangential part sigma^t --/

i.e. branch index first, force (on particle 2) index second, as in Eq 14 (the transpose,
``f_i l_j``, differs only in the antisymmetric part of sigma^t; every scalar reported here
(p, q, principal values) is computed from the symmetric part and is the same for both
orderings).  Particle-wall contacts are optional (``wall_contacts``; they add
``(x_c - x_p) (x) f_p`` with the sign flipped for compression-positive), so by default sigma
is the contribution of the particle-particle contacts only, which misses a boundary layer
of relative size ~ particle radius / specimen size.

Axisymmetric (triaxial) invariants, ``a`` = the vertical axis (``vertical='z'``), ``r`` the two
other axes::

    p = (s_xx + s_yy + s_zz) / 3,        q = s_aa - (s_rr1 + s_rr2) / 2

q and p are linear in sigma, so ``q = q_n + q_t`` and ``p = p_n + p_t`` exactly (Fig 10/11 of
seed 003).  The principal values sigma1 >= sigma2 >= sigma3 of the symmetric part and
``q_principal = sigma1 - sigma3`` are reported too.

Fabric (seed 003 Eq 15-18)::

    phi_ij = (1/N_c) sum_c n_i n_j          (trace 1; isotropic = diag(1/3))
    phi    = (1 - N_p) phi^W + N_p phi^S    (Eq 16; N_p = share of strong contacts)

Strong contacts: ``N > k * <N>`` (Radjai et al.; k = 1 in the paper, ``k_strong``), weak
contacts the rest; ``<N>`` is the mean over the active contacts of the frame.  In the vertical
plane of a horizontal axis h (x) and the vertical axis v (z), Eq 18 gives::

    phi_1,3 = (phi_hh + phi_vv)/2 +- sqrt(((phi_hh - phi_vv)/2)^2 + phi_hv^2)

with **deviator fabric** ``phi_1 - phi_3`` (``dev_xz_*``) and Eq 17 the orientation of the major
fabric direction **from the horizontal** ``theta = 1/2 atan2(2 phi_hv, phi_hh - phi_vv)``
(``theta_xz_*_deg``, in [0, 180), 90 = vertical; atan2 resolves the quadrant that Eq 17's
``tan^-1`` leaves open).  The 3-D counterparts: eigenvalues ``phi1 >= phi2 >= phi3`` of phi,
``dev_* = phi1 - phi3`` and the angle of the major eigenvector **to the vertical**
(``angle_vertical_*_deg`` in [0, 90]).

Sliding ratio (seed 003 Fig 15): number of sliding contacts over the number of active contacts,
a contact sliding when ``T >= (1 - SLIDING_TOL) * mu * N`` (Coulomb limit reached within the
round-off of the dump's 6-digit output).  Active contact: ``N > 0``.

Force chains / rose diagrams: contacts with ``N > k <N>`` (``k = 1`` by default, the strong
network of seed 003 Figs 12-13; larger k, e.g. 1.5-2, for chains in the stricter sense of
seed 001 Fig 11/15), their number, the particles they join, their connected clusters, and
orientation histograms of the contact normals in the x-z plane (angle from the horizontal in
[0, 180), ``n`` and ``-n`` being the same direction) for the rose diagrams.

Every quantity is available as a pure function on arrays (``love_weber_stress``,
``fabric_tensor``, ``fabric_in_plane``, ``sliding_ratio``, ``rose_histogram``, ...); the
:class:`tools.analysis.base.DumpAnalysis` subclasses :class:`ContactStress`, :class:`Fabric`,
:class:`SlidingRatio`, :class:`ForceChains` call them frame by frame.
"""
from __future__ import annotations

from typing import NamedTuple, Sequence

import numpy as np
import pandas as pd

from .base import DumpAnalysis
from .packing import _entries_at, _open_local

__all__ = [
    "SLIDING_TOL", "K_STRONG", "ContactSet", "branch_vectors", "split_forces", "contact_set",
    "frame_contacts", "love_weber_stress", "stress_split", "stress_invariants", "wall_stress",
    "fabric_tensor", "fabric_principal", "fabric_in_plane", "strong_mask", "sliding_mask",
    "sliding_ratio", "plane_angles", "rose_histogram", "chain_clusters",
    "ContactStress", "Fabric", "SlidingRatio", "ForceChains",
]

#: relative tolerance on the Coulomb limit: sliding when T >= (1 - SLIDING_TOL) mu N
SLIDING_TOL = 1e-3
#: strong contacts: N > K_STRONG * mean(N) (seed 003 / Radjai: N / <N> > 1)
K_STRONG = 1.0

_AXES = {"x": 0, "y": 1, "z": 2}
_NAMES = ("x", "y", "z")


def _axis(a) -> int:
    if isinstance(a, str):
        if a not in _AXES:
            raise ValueError(f"axis must be 'x', 'y' or 'z', not {a!r}")
        return _AXES[a]
    a = int(a)
    if a not in (0, 1, 2):
        raise ValueError(f"axis index must be 0, 1 or 2, not {a}")
    return a


def _vec3(a, name) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    if a.ndim == 1 and a.shape[0] == 3:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{name} must have shape (n, 3), got {a.shape}")
    return a


# ----------------------------------------------------------------------------------------
# contact geometry and forces
# ----------------------------------------------------------------------------------------

def branch_vectors(x1, x2, box_lengths=None, periodic=(False, False, False)):
    """Branch vectors ``l = x2 - x1`` (m), their lengths ``R`` (m) and unit normals ``n``.

    ``box_lengths``/``periodic``: along each periodic dimension the minimum image is taken
    (``l -= L round(l / L)``).  Zero-length branches give ``n = nan``.
    Returns ``(l, R, n)`` with shapes (n, 3), (n,), (n, 3).
    """
    l = _vec3(x2, "x2") - _vec3(x1, "x1")
    if box_lengths is not None:
        L = np.asarray(box_lengths, dtype=float)
        for k in range(3):
            if periodic[k]:
                l[:, k] -= L[k] * np.round(l[:, k] / L[k])
    R = np.linalg.norm(l, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        n = l / R[:, None]
    return l, R, n


def split_forces(f, n):
    """Normal/tangential split of the forces ``f`` on particle 1 (N) for unit normals ``n`` (1 -> 2).

    Returns ``(N, T, fn, ft)``: ``N = -f . n`` (N, compression positive), ``T = |ft|`` (N),
    ``fn = (f . n) n`` and ``ft = f - fn`` (vectors on particle 1).
    """
    f = _vec3(f, "f")
    n = _vec3(n, "n")
    fdn = np.einsum("ij,ij->i", f, n)
    fn = fdn[:, None] * n
    ft = f - fn
    return -fdn, np.linalg.norm(ft, axis=1), fn, ft


class ContactSet(NamedTuple):
    """Arrays of the contacts of one frame (SI): see the module doc for the signs.

    ``l`` branch vectors 1 -> 2 (m), ``R`` lengths (m), ``n`` unit normals, ``f`` total force on
    particle 1 (N), ``fn``/``ft`` its normal/tangential vectors, ``N`` normal force
    (compression positive, N), ``T`` tangential magnitude (N), ``id1``/``id2`` particle ids
    (or ``None``).
    """
    l: np.ndarray
    R: np.ndarray
    n: np.ndarray
    f: np.ndarray
    fn: np.ndarray
    ft: np.ndarray
    N: np.ndarray
    T: np.ndarray
    id1: np.ndarray | None = None
    id2: np.ndarray | None = None

    def __len__(self):
        return len(self.R)

    def subset(self, mask) -> "ContactSet":
        mask = np.asarray(mask)
        return ContactSet(*(None if a is None else a[mask] for a in self))

    @classmethod
    def empty(cls):
        z3, z = np.zeros((0, 3)), np.zeros(0)
        return cls(z3, z, z3, z3, z3, z3, z, z, np.zeros(0, np.int64), np.zeros(0, np.int64))


def contact_set(x1, x2, f, fn=None, ft=None, id1=None, id2=None, box_lengths=None,
                periodic=(False, False, False)) -> ContactSet:
    """Build a :class:`ContactSet` from centre positions (m) and forces on particle 1 (N).

    ``fn``/``ft`` (normal/tangential force vectors on particle 1) override the decomposition of
    ``f`` along the line of centres when given (then ``N = -fn . n``, ``T = |ft|``).
    """
    l, R, n = branch_vectors(x1, x2, box_lengths, periodic)
    f = _vec3(f, "f")
    if len(f) != len(R):
        raise ValueError("f and the positions have different lengths")
    if fn is None or ft is None:
        N, T, fnv, ftv = split_forces(f, n)
    else:
        fnv, ftv = _vec3(fn, "fn"), _vec3(ft, "ft")
        N = -np.einsum("ij,ij->i", fnv, n)
        T = np.linalg.norm(ftv, axis=1)
    ids = [None if a is None else np.asarray(a, dtype=np.int64) for a in (id1, id2)]
    return ContactSet(l, R, n, f, fnv, ftv, N, T, *ids)


# ----------------------------------------------------------------------------------------
# stress
# ----------------------------------------------------------------------------------------

def love_weber_stress(l, f, volume: float) -> np.ndarray:
    """Average stress (Pa, compression positive) ``sigma_ij = (1/V) sum_c l_i (-f)_j``.

    ``l``: branch vectors 1 -> 2 (m); ``f``: forces on particle 1 (N); ``volume``: V (m^3).
    The result is the 3x3 tensor as summed (not symmetrized).
    """
    l, f = _vec3(l, "l"), _vec3(f, "f")
    if volume <= 0:
        raise ValueError(f"volume must be > 0, got {volume}")
    return -np.einsum("ci,cj->ij", l, f) / float(volume)


def stress_split(cs: ContactSet, volume: float):
    """``(sigma, sigma_n, sigma_t)`` of seed 003 Eq 14 (Pa, compression positive).

    ``sigma_n = (1/V) sum R N n n`` (symmetric), ``sigma_t = (1/V) sum l (-ft)``;
    ``sigma = sigma_n + sigma_t`` (exactly, when fn + ft = f).
    """
    sn = love_weber_stress(cs.l, cs.fn, volume)
    st = love_weber_stress(cs.l, cs.ft, volume)
    return sn + st, sn, st


def wall_stress(xc, xp, f, volume: float) -> np.ndarray:
    """Contribution of particle-wall contacts (Pa, compression positive).

    ``xc``: contact points (m), ``xp``: particle centres (m), ``f``: force on the particle
    (N): ``sigma_ij = -(1/V) sum (xc - xp)_i f_j``.  (For a pair contact the same formula,
    applied to both particles, gives :func:`love_weber_stress`.)
    """
    d = _vec3(xc, "xc") - _vec3(xp, "xp")
    return love_weber_stress(d, f, volume)


def stress_invariants(sigma, vertical="z") -> dict:
    """Scalars of a stress tensor (Pa, compression positive).

    ``p`` = trace/3, ``q`` = s_vv - mean of the two lateral normal stresses (axisymmetric
    deviator; linear in sigma), ``sigma1 >= sigma2 >= sigma3`` principal values of the
    symmetric part and ``q_principal = sigma1 - sigma3``.
    """
    s = np.asarray(sigma, dtype=float)
    v = _axis(vertical)
    lat = [k for k in range(3) if k != v]
    sym = 0.5 * (s + s.T)
    if not np.all(np.isfinite(sym)):
        ev = np.full(3, np.nan)
    else:
        ev = np.sort(np.linalg.eigvalsh(sym))[::-1]
    return {"p": float(np.trace(s) / 3.0), "q": float(s[v, v] - 0.5 * (s[lat[0], lat[0]] + s[lat[1], lat[1]])),
            "sigma1": float(ev[0]), "sigma2": float(ev[1]), "sigma3": float(ev[2]),
            "q_principal": float(ev[0] - ev[2])}


# ----------------------------------------------------------------------------------------
# fabric
# ----------------------------------------------------------------------------------------

def fabric_tensor(n) -> np.ndarray:
    """``phi_ij = (1/Nc) sum n_i n_j`` of unit normals ``n`` (seed 003 Eq 15); NaN for no contact."""
    n = _vec3(n, "n") if len(np.asarray(n)) else np.zeros((0, 3))
    if len(n) == 0:
        return np.full((3, 3), np.nan)
    return np.einsum("ci,cj->ij", n, n) / len(n)


def fabric_principal(phi, vertical="z"):
    """3-D principal fabric: ``(phi1, phi2, phi3, major, angle_vertical_deg)``.

    Eigenvalues ``phi1 >= phi2 >= phi3``, ``major`` = unit eigenvector of phi1 (sign chosen with
    a non-negative vertical component), angle between it and the vertical axis (deg, 0..90).
    """
    phi = np.asarray(phi, dtype=float)
    if not np.all(np.isfinite(phi)):
        return np.nan, np.nan, np.nan, np.full(3, np.nan), np.nan
    w, V = np.linalg.eigh(0.5 * (phi + phi.T))
    order = np.argsort(w)[::-1]
    w, V = w[order], V[:, order]
    major = V[:, 0]
    v = _axis(vertical)
    if major[v] < 0:
        major = -major
    ang = float(np.degrees(np.arccos(np.clip(abs(major[v]), 0.0, 1.0))))
    return float(w[0]), float(w[1]), float(w[2]), major, ang


def fabric_in_plane(phi, horizontal="x", vertical="z"):
    """Seed 003 Eq 17-18 in the (horizontal, vertical) plane: ``(phi_1, phi_3, deviator, theta_deg)``.

    ``phi_1,3 = (phi_hh + phi_vv)/2 +- sqrt(((phi_hh - phi_vv)/2)^2 + phi_hv^2)``,
    ``deviator = phi_1 - phi_3``, ``theta = 1/2 atan2(2 phi_hv, phi_hh - phi_vv)`` = angle of the
    major direction from the horizontal axis, in degrees in [0, 180) (90 = vertical).
    """
    phi = np.asarray(phi, dtype=float)
    h, v = _axis(horizontal), _axis(vertical)
    a, b, c = phi[h, h], phi[v, v], 0.5 * (phi[h, v] + phi[v, h])
    mean, rad = 0.5 * (a + b), np.hypot(0.5 * (a - b), c)
    theta = 0.5 * np.degrees(np.arctan2(2.0 * c, a - b)) % 180.0
    return float(mean + rad), float(mean - rad), float(2.0 * rad), float(theta)


def strong_mask(N, k: float = K_STRONG) -> np.ndarray:
    """Strong contacts: ``N > k * mean(N)`` (N in N; empty -> empty)."""
    N = np.asarray(N, dtype=float)
    if len(N) == 0:
        return np.zeros(0, bool)
    return N > k * float(np.mean(N))


def sliding_mask(N, T, mu: float, tol: float = SLIDING_TOL) -> np.ndarray:
    """Contacts at the Coulomb limit: ``N > 0`` and ``T >= (1 - tol) * mu * N``."""
    N, T = np.asarray(N, dtype=float), np.asarray(T, dtype=float)
    if mu < 0 or not 0 <= tol < 1:
        raise ValueError("need mu >= 0 and 0 <= tol < 1")
    return (N > 0) & (T >= (1.0 - tol) * mu * N)


def sliding_ratio(N, T, mu: float, tol: float = SLIDING_TOL) -> float:
    """Sliding contacts / active contacts (N > 0); NaN when there is no active contact."""
    N = np.asarray(N, dtype=float)
    active = N > 0
    if not active.any():
        return float("nan")
    return float(np.sum(sliding_mask(N, T, mu, tol)) / np.sum(active))


def plane_angles(n, horizontal="x", vertical="z") -> np.ndarray:
    """Orientation of each normal's projection on the (h, v) plane, deg from h, in [0, 180).

    ``n`` and ``-n`` give the same angle (a contact normal is a direction, not a vector).
    Normals perpendicular to the plane (zero projection) give NaN.
    """
    n = _vec3(n, "n") if len(np.asarray(n)) else np.zeros((0, 3))
    h, v = _axis(horizontal), _axis(vertical)
    a = np.degrees(np.arctan2(n[:, v], n[:, h])) % 180.0
    a = np.where(np.hypot(n[:, v], n[:, h]) > 1e-12, a, np.nan)
    return np.where(np.isclose(a, 180.0), 0.0, a)


def rose_histogram(n, nbins: int = 18, horizontal="x", vertical="z", weights=None) -> pd.DataFrame:
    """Rose-diagram data: histogram of :func:`plane_angles` over [0, 180) in ``nbins`` bins.

    Returns a DataFrame with ``bin, angle_lo, angle_hi, angle_mid`` (deg), ``count``,
    ``fraction`` (count / contacts with a defined angle) and ``mean_weight`` (mean of
    ``weights`` in the bin, e.g. the normal force in N; NaN without weights or in empty bins).
    Mirror it by 180 deg to draw the full rose.
    """
    if nbins < 1:
        raise ValueError("nbins must be >= 1")
    ang = plane_angles(n, horizontal, vertical)
    ok = np.isfinite(ang)
    edges = np.linspace(0.0, 180.0, nbins + 1)
    idx = np.clip(np.searchsorted(edges, ang[ok], side="right") - 1, 0, nbins - 1)
    count = np.bincount(idx, minlength=nbins)
    if weights is not None:
        w = np.asarray(weights, dtype=float)[ok]
        wsum = np.bincount(idx, weights=w, minlength=nbins)
        with np.errstate(invalid="ignore", divide="ignore"):
            mw = np.where(count > 0, wsum / np.maximum(count, 1), np.nan)
    else:
        mw = np.full(nbins, np.nan)
    tot = int(ok.sum())
    return pd.DataFrame({"bin": np.arange(nbins), "angle_lo": edges[:-1], "angle_hi": edges[1:],
                         "angle_mid": 0.5 * (edges[:-1] + edges[1:]), "count": count,
                         "fraction": count / tot if tot else np.full(nbins, np.nan),
                         "mean_weight": mw})


def chain_clusters(id1, id2):
    """Connected clusters of the graph of contacts ``id1 - id2`` (e.g. the strong contacts).

    Returns ``(n_particles, n_clusters, largest)``: particles touched by at least one of the
    contacts, number of connected components among them, particles in the largest one.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    a, b = np.asarray(id1, dtype=np.int64), np.asarray(id2, dtype=np.int64)
    if len(a) == 0:
        return 0, 0, 0
    ids, inv = np.unique(np.concatenate([a, b]), return_inverse=True)
    m = len(ids)
    ia, ib = inv[:len(a)], inv[len(a):]
    g = coo_matrix((np.ones(len(a)), (ia, ib)), shape=(m, m))
    nc, labels = connected_components(g, directed=False)
    return int(m), int(nc), int(np.bincount(labels).max())


# ----------------------------------------------------------------------------------------
# per-frame analyses
# ----------------------------------------------------------------------------------------

_SUBSETS = ("all", "strong", "weak")


class _ContactAnalysis(DumpAnalysis):
    """Common part: per frame, the contacts of the atom-dump frame's timestep as a ContactSet.

    Parameters
    ----------
    dump : AtomDump / path of the per-atom dump (ids, centres x y z, radius for ``volume='bbox'``).
    contacts : LocalDump / path of ``compute pair/gran/local`` (opened with
        ``contact_keywords``, e.g. ``['pos', 'id', 'force', 'delta']``) or a DataFrame with
        ``timestep`` and the contact columns.  Needs ``fx fy fz`` (or ``fnx..`` + ``ftx..``) and
        either ``x1 .. z2`` or ``id1 id2`` (centres are then taken from the atom dump).
    region : only contacts whose midpoint ``(x1 + x2)/2`` lies in this region
        (:class:`tools.analysis.packing.BoxRegion`, ``CylinderRegion``, ...).
    active_only : drop contacts with ``N <= 0`` (no compressive normal force) -- default True:
        the paper's "active contacts".
    require_overlap : drop rows with ``delta <= 0`` (needs the ``delta`` column).
    """

    def __init__(self, dump, contacts, region=None, active_only: bool = True,
                 require_overlap: bool = False, contact_keywords: Sequence[str] | None = None,
                 dt: float | None = None, verbose=False):
        super().__init__(dump, dt=dt, verbose=verbose)
        self.contacts = _open_local(contacts, False, contact_keywords)
        self.region = region
        self.active_only = active_only
        self.require_overlap = require_overlap

    def _prepare(self):
        pass

    def _contact_set(self) -> ContactSet:
        ts = self._ts
        e = _entries_at(self.contacts, ts.timestep, "contacts")
        return frame_contacts(e, ts.atoms, ts.box, region=self.region,
                              active_only=self.active_only, require_overlap=self.require_overlap)


def frame_contacts(entries: pd.DataFrame, atoms: pd.DataFrame | None = None, box=None,
                   region=None, active_only: bool = True, require_overlap: bool = False) -> ContactSet:
    """:class:`ContactSet` of one frame's contact rows (``compute pair/gran/local`` columns).

    Centres from ``x1 .. z2`` when present, otherwise looked up by ``id1 id2`` in ``atoms``
    (``id x y z``).  Minimum image along the periodic dimensions of ``box``
    (:class:`tools.readers.Box`).  See :class:`_ContactAnalysis` for the filters.
    """
    e = entries
    cols = set(e.columns)
    if require_overlap:
        if "delta" not in cols:
            raise ValueError("require_overlap needs the 'delta' column")
        e = e[e["delta"] > 0]
    if not {"fx", "fy", "fz"} <= cols and not {"fnx", "ftx"} <= cols:
        raise ValueError(f"contacts have no force columns ({sorted(cols)}): use the 'force' "
                         "keyword of compute pair/gran/local and pass contact_keywords")
    if {"x1", "y1", "z1", "x2", "y2", "z2"} <= cols:
        x1 = e[["x1", "y1", "z1"]].to_numpy(float)
        x2 = e[["x2", "y2", "z2"]].to_numpy(float)
    elif {"id1", "id2"} <= cols and atoms is not None:
        pos = atoms.set_index("id")[["x", "y", "z"]]
        try:
            x1 = pos.loc[e["id1"].to_numpy()].to_numpy(float)
            x2 = pos.loc[e["id2"].to_numpy()].to_numpy(float)
        except KeyError as exc:
            raise ValueError(f"contact ids not in the atom dump: {exc}") from None
    else:
        raise ValueError("contacts need x1..z2 ('pos' keyword) or id1 id2 with an atom dump")
    fn = ft = None
    if {"fnx", "fny", "fnz", "ftx", "fty", "ftz"} <= cols:
        fn = e[["fnx", "fny", "fnz"]].to_numpy(float)
        ft = e[["ftx", "fty", "ftz"]].to_numpy(float)
        f = e[["fx", "fy", "fz"]].to_numpy(float) if {"fx", "fy", "fz"} <= cols else fn + ft
    else:
        f = e[["fx", "fy", "fz"]].to_numpy(float)
    L, per = None, (False, False, False)
    if box is not None:
        L = box.lengths
        per = tuple(str(b).startswith("p") for b in box.boundary) if box.boundary else per
        if len(per) != 3:
            per = (False, False, False)
    ids = (e["id1"].to_numpy(np.int64), e["id2"].to_numpy(np.int64)) if {"id1", "id2"} <= cols \
        else (None, None)
    cs = contact_set(x1, x2, f, fn, ft, *ids, box_lengths=L, periodic=per)
    keep = np.isfinite(cs.n).all(axis=1)
    if region is not None:
        keep &= region.contains(x1 + 0.5 * cs.l)
    if active_only:
        keep &= cs.N > 0
    return cs if keep.all() else cs.subset(keep)


def _volume_of(volume, frame, atoms):
    """Specimen volume V (m^3) for a frame; see :class:`ContactStress`."""
    if isinstance(volume, (int, float, np.floating)):
        return float(volume)
    if volume is None or (isinstance(volume, str) and volume == "bbox"):
        xyz = atoms[["x", "y", "z"]].to_numpy(float)
        if "radius" in atoms.columns:
            r = atoms["radius"].to_numpy(float)
        elif "diameter" in atoms.columns:
            r = 0.5 * atoms["diameter"].to_numpy(float)
        else:
            raise ValueError("volume='bbox' needs a radius column in the atom dump; pass volume=")
        ext = (xyz + r[:, None]).max(axis=0) - (xyz - r[:, None]).min(axis=0)
        return float(np.prod(ext))
    if isinstance(volume, str) and volume == "box":
        return float(frame.box.volume)
    if isinstance(volume, pd.Series):
        return float(volume.loc[frame.timestep])
    if hasattr(volume, "volume"):
        return float(volume.volume)
    if callable(volume):
        return float(volume(frame))
    raise ValueError(f"cannot get a volume from {volume!r}")


_TENSOR = ("xx", "yy", "zz", "xy", "xz", "yz")
_IJ = {"xx": (0, 0), "yy": (1, 1), "zz": (2, 2), "xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}


def _sym_components(s, prefix, suffix=""):
    sym = 0.5 * (s + s.T)
    return {f"{prefix}{c}{suffix}": float(sym[_IJ[c]]) for c in _TENSOR}


class ContactStress(_ContactAnalysis):
    """Love-Weber average stress and its normal/tangential split (seed 003 Eq 14), per frame.

    Parameters (besides those of the contact analyses: ``dump, contacts, region, active_only,
    require_overlap, contact_keywords``):

    volume : the specimen volume V (m^3): a number; ``'bbox'`` (default: the bounding box of
        the particles, ``x +- r`` -- right for a box specimen between walls, wrong by pi/4 for
        a cylinder); ``'box'`` (the dump's simulation box); an object with ``.volume``
        (a region); a pandas Series indexed by timestep; or a callable ``frame -> V``.
        With ``region`` given and ``volume`` left at its default, ``region.volume`` is used.
    wall_contacts : optional ``compute wall/gran/local`` dump/LocalDump/DataFrame with
        ``xc yc zc x y z fx fy fz`` (contact point, particle centre, force on the particle): their
        :func:`wall_stress` is added to the total and reported as ``*_wall`` columns.
    vertical : the axial (loading) axis.

    Results: ``results.stress`` with ``frame timestep time n_contacts volume``, the symmetric
    components ``sxx syy szz sxy sxz syz`` (Pa) and ``p q sigma1 sigma2 sigma3 q_principal``
    of the total; the same components and ``p_n q_n`` / ``p_t q_t`` for the normal and
    tangential parts (suffixes ``_n`` and ``_t``, e.g. ``szz_n``); ``q_n_share = q_n / q``; and
    ``p_wall q_wall`` (NaN without wall data).  All compression positive.
    """

    _tables = {"stress": (["frame", "timestep", "time", "n_contacts", "volume"]
                          + ["s" + c for c in _TENSOR]
                          + ["p", "q", "sigma1", "sigma2", "sigma3", "q_principal"]
                          + ["s" + c + "_n" for c in _TENSOR] + ["p_n", "q_n"]
                          + ["s" + c + "_t" for c in _TENSOR] + ["p_t", "q_t"]
                          + ["q_n_share", "p_wall", "q_wall"])}

    def __init__(self, dump, contacts, volume="bbox", wall_contacts=None, vertical="z",
                 wall_keywords: Sequence[str] | None = None, **kwargs):
        super().__init__(dump, contacts, **kwargs)
        self.volume = volume
        self.vertical = vertical
        self.wall_contacts = _open_local(wall_contacts, True, wall_keywords)

    def _single_frame(self):
        ts = self._ts
        cs = self._contact_set()
        vol = self.volume
        if self.region is not None and isinstance(vol, str) and vol == "bbox":
            vol = self.region
        V = _volume_of(vol, ts, ts.atoms)
        s, sn, st = stress_split(cs, V)
        pw = qw = np.nan
        if self.wall_contacts is not None:
            w = _entries_at(self.wall_contacts, ts.timestep, "wall_contacts")
            need = ["xc", "yc", "zc", "x", "y", "z", "fx", "fy", "fz"]
            if not set(need) <= set(w.columns):
                raise ValueError(f"wall contacts need columns {need}, have {list(w.columns)}")
            sw = wall_stress(w[need[:3]].to_numpy(float), w[need[3:6]].to_numpy(float),
                             w[need[6:]].to_numpy(float), V)
            s = s + sw
            iw = stress_invariants(sw, self.vertical)
            pw, qw = iw["p"], iw["q"]
        inv = stress_invariants(s, self.vertical)
        i_n = stress_invariants(sn, self.vertical)
        i_t = stress_invariants(st, self.vertical)
        row = dict(n_contacts=len(cs), volume=V, **_sym_components(s, "s"), **inv,
                   **_sym_components(sn, "s", "_n"), p_n=i_n["p"], q_n=i_n["q"],
                   **_sym_components(st, "s", "_t"), p_t=i_t["p"], q_t=i_t["q"],
                   q_n_share=(i_n["q"] / inv["q"] if inv["q"] != 0 else np.nan),
                   p_wall=pw, q_wall=qw)
        self._add_row("stress", **row)


def _fabric_columns():
    cols = ["frame", "timestep", "time", "n_contacts", "n_strong", "strong_fraction", "mean_N",
            "k_strong"]
    for s in _SUBSETS:
        cols += [f"phi_{c}_{s}" for c in _TENSOR]
        cols += [f"phi1_{s}", f"phi2_{s}", f"phi3_{s}", f"dev_{s}", f"major_x_{s}",
                 f"major_y_{s}", f"major_z_{s}", f"angle_vertical_{s}_deg",
                 f"phi1_xz_{s}", f"phi3_xz_{s}", f"dev_xz_{s}", f"theta_xz_{s}_deg"]
    return cols


class Fabric(_ContactAnalysis):
    """Contact fabric tensor of all, strong and weak contacts (seed 003 Eq 15-18), per frame.

    Parameters: those of the contact analyses, ``k_strong`` (strong: ``N > k <N>``, default 1),
    ``vertical`` (default ``'z'``) and ``horizontal`` (default ``'x'``: the x-z plane of
    seed 003's Figs 12-16).

    Results: ``results.fabric`` with ``frame timestep time n_contacts n_strong
    strong_fraction`` (N_p of Eq 16) ``mean_N`` (N) ``k_strong`` and, for each subset
    ``s`` in ``all strong weak``: ``phi_xx_s .. phi_yz_s`` (components), ``phi1_s phi2_s phi3_s``
    (3-D eigenvalues, descending), ``dev_s`` (= phi1 - phi3, 3-D), ``major_x_s major_y_s
    major_z_s`` (major eigenvector, vertical component >= 0), ``angle_vertical_s_deg`` (its
    angle to the vertical), ``phi1_xz_s phi3_xz_s dev_xz_s`` (Eq 18 and the paper's deviator
    fabric phi1 - phi3 in the vertical plane) and ``theta_xz_s_deg`` (Eq 17, major direction
    from the horizontal, 90 = vertical).  A subset without contacts gives NaN.
    """

    _tables = {"fabric": _fabric_columns()}

    def __init__(self, dump, contacts, k_strong: float = K_STRONG, vertical="z", horizontal="x",
                 **kwargs):
        super().__init__(dump, contacts, **kwargs)
        self.k_strong = k_strong
        self.vertical = vertical
        self.horizontal = horizontal

    def _single_frame(self):
        cs = self._contact_set()
        strong = strong_mask(cs.N, self.k_strong)
        row = dict(n_contacts=len(cs), n_strong=int(strong.sum()),
                   strong_fraction=(float(strong.mean()) if len(cs) else np.nan),
                   mean_N=(float(cs.N.mean()) if len(cs) else np.nan), k_strong=self.k_strong)
        for name, sel in (("all", np.ones(len(cs), bool)), ("strong", strong), ("weak", ~strong)):
            phi = fabric_tensor(cs.n[sel])
            p1, p2, p3, major, ang = fabric_principal(phi, self.vertical)
            a1, a3, dxz, th = fabric_in_plane(phi, self.horizontal, self.vertical)
            row.update({f"phi_{c}_{name}": float(phi[_IJ[c]]) for c in _TENSOR})
            row.update({f"phi1_{name}": p1, f"phi2_{name}": p2, f"phi3_{name}": p3,
                        f"dev_{name}": p1 - p3, f"major_x_{name}": major[0],
                        f"major_y_{name}": major[1], f"major_z_{name}": major[2],
                        f"angle_vertical_{name}_deg": ang, f"phi1_xz_{name}": a1,
                        f"phi3_xz_{name}": a3, f"dev_xz_{name}": dxz, f"theta_xz_{name}_deg": th})
        self._add_row("fabric", **row)


class SlidingRatio(_ContactAnalysis):
    """Sliding ratio of all, strong and weak contacts (seed 003 Fig 15), per frame.

    ``mu``: the particle-particle friction coefficient of the run; ``tol``: relative
    tolerance on the Coulomb limit (default :data:`SLIDING_TOL`); ``k_strong`` as in
    :class:`Fabric`.  Active contacts are those with N > 0 (``active_only`` is forced on).

    Results: ``results.sliding`` with ``frame timestep time n_active n_sliding sliding_ratio
    n_strong n_sliding_strong sliding_ratio_strong n_weak n_sliding_weak sliding_ratio_weak
    mean_mobilized`` (mean of T / (mu N) over the active contacts).
    """

    _tables = {"sliding": ["frame", "timestep", "time", "n_active", "n_sliding", "sliding_ratio",
                           "n_strong", "n_sliding_strong", "sliding_ratio_strong", "n_weak",
                           "n_sliding_weak", "sliding_ratio_weak", "mean_mobilized"]}

    def __init__(self, dump, contacts, mu: float, tol: float = SLIDING_TOL,
                 k_strong: float = K_STRONG, **kwargs):
        kwargs["active_only"] = True
        super().__init__(dump, contacts, **kwargs)
        if mu <= 0:
            raise ValueError("mu must be > 0")
        self.mu, self.tol, self.k_strong = float(mu), float(tol), float(k_strong)

    def _single_frame(self):
        cs = self._contact_set()
        sl = sliding_mask(cs.N, cs.T, self.mu, self.tol)
        strong = strong_mask(cs.N, self.k_strong)

        def ratio(sel):
            n = int(sel.sum())
            return n, int((sl & sel).sum()), (float((sl & sel).sum() / n) if n else np.nan)

        na, nsa, ra = ratio(np.ones(len(cs), bool))
        ns, nss, rs = ratio(strong)
        nw, nsw, rw = ratio(~strong)
        mob = float(np.mean(cs.T / (self.mu * cs.N))) if len(cs) else np.nan
        self._add_row("sliding", n_active=na, n_sliding=nsa, sliding_ratio=ra, n_strong=ns,
                      n_sliding_strong=nss, sliding_ratio_strong=rs, n_weak=nw,
                      n_sliding_weak=nsw, sliding_ratio_weak=rw, mean_mobilized=mob)


class ForceChains(_ContactAnalysis):
    """Strong force chains and rose-diagram data, per frame.

    Chain contacts: ``N > k <N>`` (``k``, default 1 = the strong network of seed 003).
    ``nbins``: rose bins over [0, 180) deg in the (``horizontal``, ``vertical``) plane.

    Results:

    * ``results.chains``: ``frame timestep time n_contacts mean_N threshold`` (N, = k <N>)
      ``n_chain_contacts chain_fraction n_chain_particles n_clusters largest_cluster``
      (connected components of the chain-contact graph, particles) ``mean_N_chain`` (N)
      ``angle_vertical_chain_deg`` (3-D angle of the major fabric direction of the chain
      contacts to the vertical) ``mean_abs_cos_vertical`` (mean |n_v| of the chain contacts;
      1/2 for isotropic, 1 when all vertical).
    * ``results.rose``: one row per frame, subset (``all``, ``chain``, ``nonchain``) and bin:
      ``frame timestep time subset bin angle_lo angle_hi angle_mid count fraction mean_N``.
    """

    _tables = {
        "chains": ["frame", "timestep", "time", "n_contacts", "mean_N", "threshold",
                   "n_chain_contacts", "chain_fraction", "n_chain_particles", "n_clusters",
                   "largest_cluster", "mean_N_chain", "angle_vertical_chain_deg",
                   "mean_abs_cos_vertical"],
        "rose": ["frame", "timestep", "time", "subset", "bin", "angle_lo", "angle_hi",
                 "angle_mid", "count", "fraction", "mean_N"],
    }

    def __init__(self, dump, contacts, k: float = K_STRONG, nbins: int = 18, horizontal="x",
                 vertical="z", **kwargs):
        super().__init__(dump, contacts, **kwargs)
        self.k, self.nbins = float(k), int(nbins)
        self.horizontal, self.vertical = horizontal, vertical

    def _single_frame(self):
        cs = self._contact_set()
        chain = strong_mask(cs.N, self.k)
        v = _axis(self.vertical)
        meanN = float(cs.N.mean()) if len(cs) else np.nan
        if cs.id1 is not None:
            npart, ncl, big = chain_clusters(cs.id1[chain], cs.id2[chain])
        else:
            npart = ncl = big = np.nan
        _, _, _, _, ang = fabric_principal(fabric_tensor(cs.n[chain]), self.vertical)
        self._add_row("chains", n_contacts=len(cs), mean_N=meanN, threshold=self.k * meanN,
                      n_chain_contacts=int(chain.sum()),
                      chain_fraction=(float(chain.mean()) if len(cs) else np.nan),
                      n_chain_particles=npart, n_clusters=ncl, largest_cluster=big,
                      mean_N_chain=(float(cs.N[chain].mean()) if chain.any() else np.nan),
                      angle_vertical_chain_deg=ang,
                      mean_abs_cos_vertical=(float(np.abs(cs.n[chain, v]).mean())
                                             if chain.any() else np.nan))
        for name, sel in (("all", np.ones(len(cs), bool)), ("chain", chain), ("nonchain", ~chain)):
            h = rose_histogram(cs.n[sel], self.nbins, self.horizontal, self.vertical,
                               weights=cs.N[sel])
            for r in h.itertuples(index=False):
                self._add_row("rose", subset=name, bin=int(r.bin), angle_lo=r.angle_lo,
                              angle_hi=r.angle_hi, angle_mid=r.angle_mid, count=int(r.count),
                              fraction=r.fraction, mean_N=r.mean_weight)
