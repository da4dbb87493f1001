"""Packing analyses of spherical-particle specimens: porosity and coordination number.

SI units throughout: lengths m, volumes m^3; porosity and void ratio are dimensionless.

Geometry
--------
* :func:`lens_volume` -- exact volume of the intersection of two spheres.  Used for
  particles that are partly inside a measurement sphere, so sphere porosities are exact
  (up to particle-particle overlaps, which are counted twice, as everywhere in DEM).
* Box and cylinder regions (:class:`BoxRegion`, :class:`CylinderRegion`) are *not*
  clipped exactly.  The volume of a particle inside the region is its volume minus, for
  every boundary that cuts it, the spherical cap beyond that boundary, with the boundary
  taken as a plane (:func:`cap_volume`).  This is exact for a particle cut by a single
  planar face.  Approximations: (1) a particle straddling an edge or corner of a box (or
  the rim of a cylinder) has the region outside both faces subtracted twice, so its
  inside volume is underestimated by that doubly-removed wedge (the result is clipped
  at 0); (2) for the curved wall of a cylinder the cap is cut by the tangent plane at the
  point of the wall nearest to the particle centre; the true outside part is larger
  (the cylinder is convex), so the inside volume is overestimated by a relative amount of
  order (particle radius / cylinder radius) on the cut-off cap only.  For specimens many
  particle diameters wide both errors are far below the porosity resolution of interest.

Coordination
------------
Contacts come from the ``dump local`` of ``compute pair/gran/local`` (columns ``id1 id2``,
see :func:`tools.readers.read_pair_local`), matched to the atom dump frame by timestep.
Each unordered pair is counted once (duplicate rows are dropped and counted in
``n_duplicate_rows``).  Per-particle contact number ``c_i``; for a particle set S:
``Z = sum_S c_i / |S|`` (= 2 Nc / N for a closed set).  Mechanical coordination
(Thornton 2000), rattlers = particles with 0 or 1 contacts:
``Z_mech = (sum_S c_i - N1) / (|S| - N0 - N1)`` i.e. the mean of ``c_i`` over particles
with ``c_i >= 2``; with ``rattlers='iterative'`` rattlers are removed repeatedly (with
their contacts) until every remaining particle has >= 2 contacts, and Z_mech is the mean
contact number of the remaining particles.  Wall contacts: **excluded by default**
(particle-particle contacts only).  With ``wall_contacts`` (a ``compute wall/gran/local``
dump, mesh walls only; LIGGGHTS gives no per-contact data for primitive walls) their
number is reported (``n_wall_contacts``), and with ``include_wall_contacts=True`` each
wall contact also adds 1 to the particle's ``c_i`` in Z and Z_mech.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pandas as pd

from ..readers import LocalDump, read_pair_local, read_wall_local
from .base import DumpAnalysis


# ----------------------------------------------------------------------------------------
# geometry
# ----------------------------------------------------------------------------------------

def sphere_volume(r):
    """Volume of a sphere of radius ``r`` (m -> m^3)."""
    r = np.asarray(r, dtype=float)
    return 4.0 / 3.0 * np.pi * r ** 3


def cap_volume(r, h):
    """Volume of the cap of height ``h`` of a sphere of radius ``r`` (m -> m^3).

    ``pi h^2 (3r - h) / 3``; ``h`` is clipped to [0, 2r] (0 -> no cap, 2r -> whole sphere).
    """
    r = np.asarray(r, dtype=float)
    h = np.clip(np.asarray(h, dtype=float), 0.0, 2.0 * r)
    return np.pi * h ** 2 * (3.0 * r - h) / 3.0


def lens_volume(R, r, d):
    """Exact intersection volume of two spheres of radii ``R``, ``r`` with centres ``d`` apart (m^3).

    ``d >= R + r``: 0; ``d <= |R - r|``: volume of the smaller sphere; otherwise
    ``pi (R + r - d)^2 (d^2 + 2 d r - 3 r^2 + 2 d R + 6 r R - 3 R^2) / (12 d)``.
    """
    R, r, d = np.broadcast_arrays(np.asarray(R, float), np.asarray(r, float), np.asarray(d, float))
    out = np.zeros(R.shape)
    inner = d <= np.abs(R - r)
    out[inner] = sphere_volume(np.minimum(R, r)[inner])
    part = (~inner) & (d < R + r)
    Rp, rp, dp = R[part], r[part], d[part]
    out[part] = (np.pi * (Rp + rp - dp) ** 2
                 * (dp ** 2 + 2 * dp * rp - 3 * rp ** 2 + 2 * dp * Rp + 6 * rp * Rp - 3 * Rp ** 2)
                 / (12.0 * dp))
    return out if out.ndim else float(out)


def _planar_inside(c, r, lo, hi):
    """Sum of caps beyond planes x=lo and x=hi (m^3) for centre coordinates ``c``."""
    return cap_volume(r, r - (c - lo)) + cap_volume(r, r - (hi - c))


@dataclass(frozen=True)
class BoxRegion:
    """Axis-aligned box ``lo <= x <= hi`` (m)."""
    lo: Sequence[float]
    hi: Sequence[float]

    def __post_init__(self):
        lo, hi = np.asarray(self.lo, float), np.asarray(self.hi, float)
        if lo.shape != (3,) or hi.shape != (3,) or np.any(hi <= lo):
            raise ValueError(f"BoxRegion needs 3-vectors with hi > lo, got {self.lo}, {self.hi}")

    @property
    def volume(self) -> float:
        """m^3"""
        return float(np.prod(np.asarray(self.hi, float) - np.asarray(self.lo, float)))

    def contains(self, xyz) -> np.ndarray:
        """Boolean mask: which points (N,3) lie inside (boundary included)."""
        xyz = np.atleast_2d(xyz)
        return np.all((xyz >= np.asarray(self.lo)) & (xyz <= np.asarray(self.hi)), axis=1)

    def solid_volume(self, xyz, r) -> np.ndarray:
        """Approximate volume (m^3) of each sphere inside the box (planar caps, see module doc)."""
        xyz = np.atleast_2d(xyz)
        r = np.asarray(r, float)
        v = sphere_volume(r)
        for k in range(3):
            v = v - _planar_inside(xyz[:, k], r, self.lo[k], self.hi[k])
        return np.clip(v, 0.0, None)


@dataclass(frozen=True)
class CylinderRegion:
    """Cylinder of ``radius`` (m) about an axis parallel to ``axis`` ('x', 'y' or 'z')
    through ``center`` (the 2 coordinates perpendicular to the axis, in x,y,z order), from
    ``lo`` to ``hi`` along the axis (m)."""
    center: Sequence[float]
    radius: float
    lo: float
    hi: float
    axis: str = "z"

    def __post_init__(self):
        if self.axis not in ("x", "y", "z") or len(self.center) != 2 or self.radius <= 0 \
                or self.hi <= self.lo:
            raise ValueError(f"bad CylinderRegion {self}")

    @property
    def _k(self):
        return "xyz".index(self.axis)

    @property
    def volume(self) -> float:
        """m^3"""
        return float(np.pi * self.radius ** 2 * (self.hi - self.lo))

    def _split(self, xyz):
        xyz = np.atleast_2d(xyz)
        k = self._k
        perp = [i for i in range(3) if i != k]
        rho = np.hypot(xyz[:, perp[0]] - self.center[0], xyz[:, perp[1]] - self.center[1])
        return xyz[:, k], rho

    def contains(self, xyz) -> np.ndarray:
        a, rho = self._split(xyz)
        return (a >= self.lo) & (a <= self.hi) & (rho <= self.radius)

    def solid_volume(self, xyz, r) -> np.ndarray:
        """Approximate volume (m^3) of each sphere inside (tangent-plane caps, see module doc)."""
        a, rho = self._split(xyz)
        r = np.asarray(r, float)
        v = sphere_volume(r) - _planar_inside(a, r, self.lo, self.hi)
        v = v - cap_volume(r, r - (self.radius - rho))
        return np.clip(v, 0.0, None)


@dataclass(frozen=True)
class MeasurementSphere:
    """Measurement sphere: ``center`` (m, 3-vector) and ``radius`` (m)."""
    center: Sequence[float]
    radius: float

    @property
    def volume(self) -> float:
        return float(sphere_volume(self.radius))

    def distances(self, xyz) -> np.ndarray:
        return np.linalg.norm(np.atleast_2d(xyz) - np.asarray(self.center, float), axis=1)

    def contains(self, xyz) -> np.ndarray:
        """Particles whose centre lies inside (boundary included)."""
        return self.distances(xyz) <= self.radius

    def solid_volume(self, xyz, r) -> np.ndarray:
        """Exact volume (m^3) of each particle inside the sphere (lens formula)."""
        return lens_volume(self.radius, r, self.distances(xyz))


def _as_spheres(spheres):
    out = []
    for s in spheres or ():
        if isinstance(s, MeasurementSphere):
            out.append(s)
        else:
            c, rad = s
            out.append(MeasurementSphere(tuple(float(v) for v in c), float(rad)))
    return out


def _particles(atoms: pd.DataFrame, radius, types, where):
    if types is not None:
        atoms = atoms[atoms["type"].isin(list(types))]
    xyz = atoms[["x", "y", "z"]].to_numpy(float)
    if radius is not None:
        r = np.full(len(atoms), float(radius))
    elif "radius" in atoms.columns:
        r = atoms["radius"].to_numpy(float)
    elif "diameter" in atoms.columns:
        r = 0.5 * atoms["diameter"].to_numpy(float)
    else:
        raise ValueError(f"{where}: the dump has no 'radius' column; pass radius=")
    return atoms, xyz, r


# ----------------------------------------------------------------------------------------
# porosity
# ----------------------------------------------------------------------------------------

class Porosity(DumpAnalysis):
    """Porosity of the specimen and inside measurement spheres, per dump frame.

    Parameters
    ----------
    dump : AtomDump, path of a ``dump custom`` (needs x y z and radius, or pass ``radius``)
    region : :class:`BoxRegion` / :class:`CylinderRegion` of the specimen, or ``None`` for
        the dump's box of each frame (only right if the walls are the box faces).
    spheres : measurement spheres, :class:`MeasurementSphere` or ``(center, radius)``.
    radius : constant particle radius (m) when the dump has no radius column.
    types : only particles of these atom types count as solid.

    Results (``self.results``), SI:

    * ``specimen``: frame, timestep, time, volume, solid_volume, porosity, void_ratio,
      n_inside (centres inside), n_cut (particles crossing the boundary)
    * ``spheres``: frame, timestep, time, sphere (index), cx, cy, cz, radius, volume,
      solid_volume, porosity, void_ratio, n_inside, n_cut

    ``porosity = 1 - solid_volume / volume``, ``void_ratio = porosity / (1 - porosity)``.
    """

    _COLS = ["volume", "solid_volume", "porosity", "void_ratio", "n_inside", "n_cut"]
    _tables = {
        "specimen": ["frame", "timestep", "time"] + _COLS,
        "spheres": ["frame", "timestep", "time", "sphere", "cx", "cy", "cz", "radius"] + _COLS,
    }

    def __init__(self, dump, region=None, spheres=(), radius: float | None = None,
                 types: Sequence[int] | None = None, dt: float | None = None, verbose=False):
        super().__init__(dump, dt=dt, verbose=verbose)
        self.region = region
        self.spheres = _as_spheres(spheres)
        self.radius = radius
        self.types = types

    def _prepare(self):
        pass

    @staticmethod
    def _stats(volume, vin, inside, r):
        vs = float(np.sum(vin))
        n = 1.0 - vs / volume
        full = np.isclose(vin, sphere_volume(r), rtol=1e-12, atol=0.0)
        return dict(volume=volume, solid_volume=vs, porosity=n,
                    void_ratio=n / (1.0 - n) if n < 1.0 else np.inf,
                    n_inside=int(np.sum(inside)), n_cut=int(np.sum((vin > 0) & ~full)))

    def _single_frame(self):
        ts = self._ts
        _, xyz, r = _particles(ts.atoms, self.radius, self.types, self.dump.path)
        region = self.region if self.region is not None else BoxRegion(ts.box.lo, ts.box.hi)
        self._add_row("specimen", **self._stats(region.volume, region.solid_volume(xyz, r),
                                                region.contains(xyz), r))
        for k, s in enumerate(self.spheres):
            self._add_row("spheres", sphere=k, cx=s.center[0], cy=s.center[1], cz=s.center[2],
                          radius=s.radius,
                          **self._stats(s.volume, s.solid_volume(xyz, r), s.contains(xyz), r))


# ----------------------------------------------------------------------------------------
# coordination number
# ----------------------------------------------------------------------------------------

def _open_local(obj, wall, keywords):
    if obj is None or isinstance(obj, (LocalDump, pd.DataFrame)):
        return obj
    return (read_wall_local if wall else read_pair_local)(obj, keywords=keywords)


def _entries_at(src, timestep, what):
    if isinstance(src, pd.DataFrame):
        if "timestep" not in src.columns:
            raise ValueError(f"{what} DataFrame needs a 'timestep' column")
        return src[src["timestep"] == timestep]
    try:
        return src.at(timestep)
    except ValueError as exc:
        raise ValueError(f"{what}: {exc} (dump the contacts at the same steps as the atoms)") from None


class CoordinationNumber(DumpAnalysis):
    """Coordination number from a contact list, whole specimen and per measurement sphere.

    Parameters
    ----------
    dump : AtomDump / path of the per-atom dump (the particle set: ids and centres).
    contacts : :class:`tools.readers.LocalDump` of ``compute pair/gran/local`` with columns
        ``id1 id2`` (opened with ``contact_keywords`` when a path is given), or a DataFrame
        with ``timestep id1 id2``.
    spheres : measurement spheres (particles whose *centre* lies inside count).
    region : restrict the specimen set to particles whose centre lies in this region.
    wall_contacts : LocalDump/path of ``compute wall/gran/local`` (column ``id`` = particle)
        or DataFrame ``timestep id``; ``include_wall_contacts`` adds them to ``c_i``.
    rattlers : ``'single'`` (Thornton: particles with 0/1 contacts left out of the mean) or
        ``'iterative'`` (removed repeatedly with their contacts).
    require_overlap : keep only rows with ``delta > 0`` (needs the ``delta`` keyword).
    types : only particles of these atom types.

    Results: ``specimen`` (frame, timestep, time, n_particles, n_contacts, n_wall_contacts,
    n_duplicate_rows, Z, n_rattlers, Z_mech) and ``spheres`` (frame, timestep, time, sphere,
    cx, cy, cz, radius, n_particles, Z, n_rattlers, Z_mech); ``results.wall_contacts_included``.
    ``n_contacts``: particle-particle contacts with at least one particle in the set;
    ``n_wall_contacts``: NaN without wall data.  Z is NaN for an empty set.
    """

    _tables = {
        "specimen": ["frame", "timestep", "time", "n_particles", "n_contacts", "n_wall_contacts",
                     "n_duplicate_rows", "Z", "n_rattlers", "Z_mech"],
        "spheres": ["frame", "timestep", "time", "sphere", "cx", "cy", "cz", "radius",
                    "n_particles", "Z", "n_rattlers", "Z_mech"],
    }

    def __init__(self, dump, contacts, spheres=(), region=None, wall_contacts=None,
                 include_wall_contacts: bool = False, rattlers: str = "single",
                 require_overlap: bool = False, types: Sequence[int] | None = None,
                 contact_keywords: Sequence[str] | None = None,
                 wall_keywords: Sequence[str] | None = None, dt: float | None = None,
                 verbose=False):
        super().__init__(dump, dt=dt, verbose=verbose)
        if rattlers not in ("single", "iterative"):
            raise ValueError("rattlers must be 'single' or 'iterative'")
        if include_wall_contacts and wall_contacts is None:
            raise ValueError("include_wall_contacts=True needs wall_contacts")
        self.contacts = _open_local(contacts, False, contact_keywords)
        self.wall_contacts = _open_local(wall_contacts, True, wall_keywords)
        self.spheres = _as_spheres(spheres)
        self.region = region
        self.include_wall_contacts = include_wall_contacts
        self.rattlers = rattlers
        self.require_overlap = require_overlap
        self.types = types

    def _prepare(self):
        self.results.wall_contacts_included = self.include_wall_contacts
        self.results.rattler_definition = self.rattlers

    def _pairs(self, ids_index, timestep):
        e = _entries_at(self.contacts, timestep, "contacts")
        if not {"id1", "id2"} <= set(e.columns):
            raise ValueError(f"contacts have no id1/id2 columns ({list(e.columns)}): use the "
                             "'id' keyword in compute pair/gran/local and pass contact_keywords")
        if self.require_overlap:
            if "delta" not in e.columns:
                raise ValueError("require_overlap needs the 'delta' column")
            e = e[e["delta"] > 0]
        a = e["id1"].to_numpy(np.int64)
        b = e["id2"].to_numpy(np.int64)
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        pairs = np.unique(np.stack([lo, hi], axis=1), axis=0) if len(a) else np.zeros((0, 2), np.int64)
        ndup = len(a) - len(pairs)
        ia, ib = ids_index.get_indexer(pairs[:, 0]), ids_index.get_indexer(pairs[:, 1])
        keep = (ia >= 0) & (ib >= 0)
        if self.types is None and not np.all(keep):
            missing = sorted(set(pairs[~keep].ravel()) - set(ids_index))
            raise ValueError(f"timestep {timestep}: contact ids {missing[:10]} are not in the atom dump")
        return ia[keep], ib[keep], ndup

    def _walls(self, ids_index, n, timestep):
        if self.wall_contacts is None:
            return None
        e = _entries_at(self.wall_contacts, timestep, "wall_contacts")
        if "id" not in e.columns:
            raise ValueError(f"wall contacts have no particle 'id' column ({list(e.columns)})")
        iw = ids_index.get_indexer(e["id"].to_numpy(np.int64))
        return np.bincount(iw[iw >= 0], minlength=n)

    @staticmethod
    def _zstats(c, sel):
        c_s = c[sel]
        n = int(len(c_s))
        z = float(c_s.sum() / n) if n else np.nan
        mech = c_s >= 2
        nm = int(mech.sum())
        return n, z, n - nm, (float(c_s[mech].sum() / nm) if nm else np.nan)

    def _single_frame(self):
        ts = self._ts
        atoms, xyz, _ = _particles(ts.atoms, 0.0, self.types, self.dump.path)
        ids = pd.Index(atoms["id"].to_numpy(np.int64))
        n = len(ids)
        ia, ib, ndup = self._pairs(ids, ts.timestep)
        cw = self._walls(ids, n, ts.timestep)
        c = np.bincount(ia, minlength=n) + np.bincount(ib, minlength=n)
        if self.include_wall_contacts:
            c = c + cw
        if self.rattlers == "iterative":
            alive = np.ones(n, bool)
            while True:
                live = alive[ia] & alive[ib]
                cm = np.bincount(ia[live], minlength=n) + np.bincount(ib[live], minlength=n)
                if self.include_wall_contacts:
                    cm = cm + cw
                drop = alive & (cm < 2)
                if not drop.any():
                    break
                alive &= ~drop
        region_sel = self.region.contains(xyz) if self.region is not None else np.ones(n, bool)

        def stats(sel):
            npart, z, nr, zm = self._zstats(c, sel)
            if self.rattlers == "iterative":
                keep = sel & alive
                nr = int(sel.sum() - keep.sum())
                zm = float(cm[keep].sum() / keep.sum()) if keep.any() else np.nan
            return npart, z, nr, zm

        npart, z, nr, zm = stats(region_sel)
        nct = int(np.sum(region_sel[ia] | region_sel[ib]))
        self._add_row("specimen", n_particles=npart, n_contacts=nct,
                      n_wall_contacts=(float(cw[region_sel].sum()) if cw is not None else np.nan),
                      n_duplicate_rows=ndup, Z=z, n_rattlers=nr, Z_mech=zm)
        for k, s in enumerate(self.spheres):
            npart, z, nr, zm = stats(s.contains(xyz))
            self._add_row("spheres", sphere=k, cx=s.center[0], cy=s.center[1], cz=s.center[2],
                          radius=s.radius, n_particles=npart, Z=z, n_rattlers=nr, Z_mech=zm)
