"""Bonded clusters and breakable aggregates for the bonded-particle decks (seeds 002 and 004).

Design (all SI, all seeded with numpy's PCG64 so that one seed gives one geometry on any machine
and for any number of MPI ranks -- the geometry is made here, never by LIGGGHTS' insertion):

* The specimens are **monolayers of spheres whose centres lie in the x-z plane** (y = 0), the
  3D stand-in for the papers' PFC2D disc models: with all centres in one plane, zero initial
  y-velocities and frictionless walls normal to x or z, every contact and bond force lies in the
  plane and every torque is about y, so the assembly stays planar (checked in the decks by
  the y-extent of the atoms). Stresses are force / (length x slab thickness), thickness = the
  mean sphere diameter (`Packing.thickness`).

* **Clusters (seed 002)** are formed the way PFC forms them (Potyondy 1999): a dense packing is
  made first (RSA here, compaction in LIGGGHTS: `tools.bonded.compaction_deck`), then touching
  particles are grouped into clusters of `size` particles (`cluster_packing`). Intra- and
  inter-cluster bonds are told apart by **atom types**: clusters are coloured (greedy graph
  colouring of the cluster adjacency graph) so that two *different* clusters whose particles are
  within bonding distance never share a colour; colour c -> atom type c+1. Then a type pair
  (c, c) can only be bonded inside one cluster (intra-cluster: diagonal of the
  `peratomtypepair` matrices) and (c, c') with c != c' only between clusters (off-diagonal).
  `strength_matrices` writes those matrices; intra strengths below inter ones are refused unless
  `allow_weak_intra=True`.

* **Aggregates (seed 004)** are templates of touching discs (hexagonal lattice, spacing exactly
  one sub-diameter) clipped to an outline: `rounded` = a circle, `angular` = a random convex
  polygon with an elongation (irregular, angular corners). Each template is scaled so that its
  longest distance between two points (seed 004's "diameter", disc radii included) is the drawn
  diameter, rotated at random and placed by random sequential addition with a clearance larger
  than the bond gap, so that fix parallel/bond bonds only discs of one aggregate. All aggregates
  use atom type 1 (one bond property set, Table I); the aggregate of each atom is kept in
  `Assembly.cluster` and written to the `<data>.clusters` JSON side file (atom_style granular
  has no molecule id), which the analyses use to tell intra- from inter-cluster breaks.

Errors are :class:`ClusterError` naming the function and the keyword.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

MAX_TYPES = 40          # colours (atom types) allowed before the colouring is refused


class ClusterError(ValueError):
    """Bad input to the cluster/aggregate generator; the message names the command and keyword."""


@dataclass
class Assembly:
    """Discs (spheres with centres in the x-z plane) with cluster ids and atom types."""
    x: np.ndarray            # (n,) centre x [m]
    z: np.ndarray            # (n,) centre z [m]
    r: np.ndarray            # (n,) radius [m]
    cluster: np.ndarray      # (n,) cluster / aggregate id (0-based)
    types: np.ndarray        # (n,) atom type (1-based)
    box: tuple               # (xlo, xhi, zlo, zhi) of the walls [m]
    meta: dict = field(default_factory=dict)

    @property
    def n(self):
        return len(self.r)

    @property
    def ntypes(self):
        return int(self.types.max()) if self.n else 1

    @property
    def thickness(self):
        return float(2.0 * self.r.mean())

    def intra_pairs(self, gap: float):
        """Pairs (i<j) within `gap` of touching that belong to one cluster / other clusters."""
        pairs = _touching_pairs(self.x, self.z, self.r, gap)
        same = self.cluster[pairs[:, 0]] == self.cluster[pairs[:, 1]]
        return pairs[same], pairs[~same]

    def signature(self) -> str:
        """A hash of the geometry (positions rounded to 1e-12 m, radii, clusters, types)."""
        import hashlib
        h = hashlib.sha256()
        for a in (np.round(self.x, 12), np.round(self.z, 12), np.round(self.r, 12)):
            h.update(np.ascontiguousarray(a).tobytes())
        h.update(self.cluster.astype(np.int64).tobytes())
        h.update(self.types.astype(np.int64).tobytes())
        return h.hexdigest()[:16]


def _touching_pairs(x, z, r, gap):
    pts = np.column_stack([x, z])
    tree = cKDTree(pts)
    cand = tree.query_pairs(2.0 * r.max() + gap, output_type="ndarray")
    if len(cand) == 0:
        return np.zeros((0, 2), dtype=int)
    d = np.hypot(x[cand[:, 0]] - x[cand[:, 1]], z[cand[:, 0]] - z[cand[:, 1]])
    keep = d - (r[cand[:, 0]] + r[cand[:, 1]]) <= gap
    return cand[keep]


# ----------------------------------------------------------------------------- disc packings
def size_sample(rng, n, d_min, d_max, dist="normal", mean=None, sd=None, where="size_sample"):
    if not (0 < d_min <= d_max):
        raise ClusterError(f"{where}: need 0 < d_min <= d_max (got d_min={d_min}, d_max={d_max})")
    if dist == "uniform":
        return rng.uniform(d_min, d_max, n)
    if dist != "normal":
        raise ClusterError(f"{where}: keyword 'dist' must be 'normal' or 'uniform', got {dist!r}")
    mean = 0.5 * (d_min + d_max) if mean is None else mean
    sd = (d_max - d_min) / 4.0 if sd is None else sd
    if not d_min <= mean <= d_max:
        raise ClusterError(f"{where}: keyword 'mean' = {mean} outside [d_min, d_max]")
    out = np.empty(0)
    while len(out) < n:         # truncated normal by rejection
        d = rng.normal(mean, sd, 2 * n) if sd > 0 else np.full(n, mean)
        out = np.concatenate([out, d[(d >= d_min) & (d <= d_max)]])
    return out[:n]


def rsa_discs(n, d_min, d_max, width, height, seed, fill=0.5, dist="normal", max_tries=400000):
    """n discs placed without overlap by random sequential addition in a width x height area
    scaled up so that the discs fill `fill` of it; returns an Assembly (one cluster per disc).
    The box is centred on the origin."""
    where = "rsa_discs"
    if n < 1:
        raise ClusterError(f"{where}: keyword 'n' must be >= 1, got {n}")
    if width <= d_max or height <= d_max:
        raise ClusterError(f"{where}: box {width} x {height} m cannot hold a disc of d_max = {d_max} m "
                           "(keywords 'width'/'height')")
    if not 0.05 <= fill <= 0.6:
        raise ClusterError(f"{where}: keyword 'fill' = {fill} must be in [0.05, 0.6] (RSA jams near 0.55)")
    rng = np.random.Generator(np.random.PCG64(seed))
    d = np.sort(size_sample(rng, n, d_min, d_max, dist, where=where))[::-1]   # large first
    r = 0.5 * d
    area = np.pi * np.sum(r * r)
    scale = math.sqrt(area / fill / (width * height))
    W, H = width * scale, height * scale
    xs, zs, placed = np.empty(n), np.empty(n), 0
    cell = 2 * r.max()
    grid: dict = {}
    tries = 0
    for i in range(n):
        while True:
            tries += 1
            if tries > max_tries:
                raise ClusterError(f"{where}: could not place disc {i} of {n} in {W:.4g} x {H:.4g} m "
                                   f"after {max_tries} tries (lower keyword 'fill')")
            px = rng.uniform(-W / 2 + r[i], W / 2 - r[i])
            pz = rng.uniform(-H / 2 + r[i], H / 2 - r[i])
            gx, gz = int(math.floor(px / cell)), int(math.floor(pz / cell))
            ok = True
            for a in (gx - 1, gx, gx + 1):
                for b in (gz - 1, gz, gz + 1):
                    for j in grid.get((a, b), ()):
                        if (xs[j] - px) ** 2 + (zs[j] - pz) ** 2 < (r[i] + r[j]) ** 2:
                            ok = False
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if ok:
                break
        xs[i], zs[i] = px, pz
        grid.setdefault((gx, gz), []).append(i)
        placed += 1
    return Assembly(xs, zs, r, np.arange(n), np.ones(n, dtype=int), (-W / 2, W / 2, -H / 2, H / 2),
                    meta={"generator": "rsa_discs", "seed": seed, "fill": fill, "dist": dist})


# ----------------------------------------------------------------------------- clustering
def cluster_packing(asm: Assembly, size: int, seed: int, gap: float) -> Assembly:
    """Group touching discs (surface gap <= gap) of a packing into clusters of `size` particles
    and colour the clusters (atom types) so that different clusters within `gap` never share a
    type. size 1 = unclustered (one type). Particles that find no free touching neighbour stay
    in smaller clusters (counted in meta['cluster_sizes'])."""
    where = "cluster_packing"
    if size not in (1, 2, 3, 4):
        raise ClusterError(f"{where}: keyword 'size' must be 1 (unclustered), 2, 3 or 4, got {size}")
    if gap < 0:
        raise ClusterError(f"{where}: keyword 'gap' must be >= 0, got {gap}")
    n = asm.n
    pairs = _touching_pairs(asm.x, asm.z, asm.r, gap)
    nbr = [[] for _ in range(n)]
    for i, j in pairs:
        nbr[i].append(j)
        nbr[j].append(i)
    rng = np.random.Generator(np.random.PCG64(seed))
    cl = -np.ones(n, dtype=int)
    nc = 0
    for i in rng.permutation(n):
        if cl[i] >= 0:
            continue
        members = [i]
        cl[i] = nc
        while len(members) < size:
            free = sorted({j for m in members for j in nbr[m] if cl[j] < 0})
            if not free:
                break
            j = free[int(rng.integers(len(free)))]
            cl[j] = nc
            members.append(j)
        nc += 1
    sizes = np.bincount(np.bincount(cl), minlength=size + 1)[1:]
    if size > 1 and sizes[-1] == 0:
        raise ClusterError(f"{where}: no cluster of keyword 'size' = {size} could be built "
                           f"(no touching neighbours within gap {gap} m)")
    out = Assembly(asm.x.copy(), asm.z.copy(), asm.r.copy(), cl, np.ones(n, dtype=int), asm.box,
                   meta=dict(asm.meta))
    if size > 1:
        out.types = colour_clusters(out, gap) + 1
    out.meta.update(cluster_size=size, cluster_seed=seed, gap=gap,
                    cluster_sizes={str(k + 1): int(v) for k, v in enumerate(sizes)},
                    n_clusters=int(nc), ntypes=out.ntypes)
    return out


def colour_clusters(asm: Assembly, gap: float) -> np.ndarray:
    """Greedy (largest degree first) colouring of the cluster graph: clusters are adjacent when
    any two of their particles are within `gap`; returns the colour (0-based) of each particle."""
    pairs = _touching_pairs(asm.x, asm.z, asm.r, gap)
    nc = int(asm.cluster.max()) + 1
    adj = [set() for _ in range(nc)]
    for i, j in pairs:
        a, b = asm.cluster[i], asm.cluster[j]
        if a != b:
            adj[a].add(b)
            adj[b].add(a)
    order = sorted(range(nc), key=lambda c: (-len(adj[c]), c))
    col = -np.ones(nc, dtype=int)
    for c in order:
        used = {col[b] for b in adj[c] if col[b] >= 0}
        k = 0
        while k in used:
            k += 1
        col[c] = k
    if col.max() + 1 > MAX_TYPES:
        raise ClusterError(f"colour_clusters: {col.max() + 1} colours needed, more than MAX_TYPES = {MAX_TYPES}")
    return col[asm.cluster]


def strength_matrices(ntypes: int, intra: dict, inter: dict, allow_weak_intra: bool = False,
                      clustered: bool = True) -> dict:
    """peratomtypepair matrices (row-major lists) for the parallel bond: the diagonal (same
    colour: only inside one cluster) gets `intra`, the off-diagonal `inter`. intra/inter are
    dicts with keys sigma, sigma_sd, tau, tau_sd [Pa]. Unclustered (clustered False): every
    entry is `inter`."""
    where = "strength_matrices"
    keys = ("sigma", "sigma_sd", "tau", "tau_sd")
    for name, d in (("intra", intra), ("inter", inter)):
        for k in keys:
            if k not in d:
                raise ClusterError(f"{where}: keyword '{name}' lacks '{k}'")
            if d[k] < 0:
                raise ClusterError(f"{where}: keyword '{name}.{k}' must be >= 0, got {d[k]}")
    if clustered and not allow_weak_intra:
        for k in ("sigma", "tau"):
            if intra[k] < inter[k]:
                raise ClusterError(f"{where}: intra-cluster '{k}' = {intra[k]:.4g} Pa is below the "
                                   f"inter-cluster value {inter[k]:.4g} Pa (pass allow_weak_intra=True "
                                   "to override)")
    out = {}
    for k in keys:
        m = [[(intra[k] if (clustered and a == b) else inter[k]) for b in range(ntypes)]
             for a in range(ntypes)]
        out[k] = [v for row in m for v in row]
    return out


# ----------------------------------------------------------------------------- aggregates
def hex_fill(outline, d_sub):
    """Centres of a hexagonal lattice of discs of diameter d_sub (spacing d_sub) whose discs lie
    inside `outline` (a callable inside(x, z, margin) -> bool array) within [-1, 1]^2 units."""
    pts = []
    dz = d_sub * math.sqrt(3) / 2
    nmax = int(2.0 / d_sub) + 3
    for k in range(-nmax, nmax + 1):
        off = 0.5 * d_sub if k % 2 else 0.0
        for m in range(-nmax, nmax + 1):
            pts.append((m * d_sub + off, k * dz))
    pts = np.array(pts)
    keep = outline(pts[:, 0], pts[:, 1], 0.5 * d_sub)
    return pts[keep]


def _convex_polygon(rng, n_vert, elongation):
    # jittered angles (no slivers) and radii: an irregular, elongated convex outline
    k = np.arange(n_vert)
    ang = 2 * np.pi * (k + rng.uniform(-0.35, 0.35, n_vert)) / n_vert + rng.uniform(0, 2 * np.pi)
    rad = rng.uniform(0.75, 1.0, n_vert)
    v = np.column_stack([rad * np.cos(ang) * elongation, rad * np.sin(ang)])
    from scipy.spatial import ConvexHull
    hull = ConvexHull(v)
    return v[hull.vertices]


def _inside_polygon(poly):
    # inward distance test for a convex counter-clockwise polygon
    edges = []
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        t = b - a
        nrm = np.array([t[1], -t[0]]) / np.hypot(*t)      # outward for CCW
        edges.append((a, nrm))

    def inside(x, z, margin):
        ok = np.ones(len(x), dtype=bool)
        for a, nrm in edges:
            ok &= (x - a[0]) * nrm[0] + (z - a[1]) * nrm[1] <= -margin
        return ok
    return inside


def aggregate_template(shape: str, rng, d_sub_rel: float, n_vert=(5, 8), elongation=(1.3, 1.9)):
    """One template in relative units: centres (k,2) and relative sub-disc diameter, scaled so
    that its longest extent (disc radii included) is 1. Returns (centres, d_sub, outline_area)."""
    where = "aggregate_template"
    if shape == "rounded":
        # near-spherical: a circle, lattice shifted and turned at random (templates differ)
        sx, sz, th = rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(0, np.pi / 3)
        dd = d_sub_rel * 2.0
        cth, sth = math.cos(th), math.sin(th)

        def inside(x, z, m):
            xr, zr = cth * x - sth * z + sx * dd, sth * x + cth * z + sz * dd
            return xr * xr + zr * zr <= (1.0 - m) ** 2 + 1e-12
        area_rel = math.pi
    elif shape == "angular":
        poly = _convex_polygon(rng, int(rng.integers(n_vert[0], n_vert[1] + 1)),
                               float(rng.uniform(*elongation)))
        inside = _inside_polygon(poly)
        xs, zs = poly[:, 0], poly[:, 1]
        area_rel = 0.5 * abs(np.dot(xs, np.roll(zs, -1)) - np.dot(zs, np.roll(xs, -1)))
    else:
        raise ClusterError(f"{where}: keyword 'shape' must be 'rounded' or 'angular', got {shape!r}")
    # d_sub_rel is relative to the outline's longest extent (2 for the unit circle)
    ext = 2.0 if shape == "rounded" else float(np.max(np.hypot(*(poly[:, None, :] - poly[None, :, :]).T)))
    c = hex_fill(inside, d_sub_rel * ext)
    if len(c) < 2:
        raise ClusterError(f"{where}: sub-particle size (keyword 'd_sub') too large for a {shape} "
                           "aggregate: fewer than 2 discs fit")
    # keep the largest connected set (the lattice is touching; clipping may isolate corners)
    c = _largest_component(c, d_sub_rel * ext)
    span = _max_extent(c, 0.5 * d_sub_rel * ext)
    return c / span, d_sub_rel * ext / span, area_rel / span ** 2


def _largest_component(c, d):
    pairs = cKDTree(c).query_pairs(d * (1 + 1e-9), output_type="ndarray")
    parent = list(range(len(c)))

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a
    for i, j in pairs:
        parent[find(i)] = find(j)
    roots = np.array([find(i) for i in range(len(c))])
    best = np.bincount(roots).argmax()
    return c[roots == best]


def _max_extent(c, rad):
    if len(c) == 1:
        return 2 * rad
    diff = c[:, None, :] - c[None, :, :]
    return float(np.sqrt((diff ** 2).sum(-1)).max() + 2 * rad)


def check_template(centres, radii, where="check_template", tol=1e-9):
    """A template must not overlap itself (two sub-discs closer than the sum of their radii)
    and must be connected by touching discs (else it is no single breakable aggregate)."""
    c = np.asarray(centres, float)
    r = np.asarray(radii, float)
    if c.ndim != 2 or c.shape[1] != 2 or len(c) != len(r):
        raise ClusterError(f"{where}: keyword 'centres' must be (k, 2) with one radius each")
    if np.any(r <= 0):
        raise ClusterError(f"{where}: keyword 'radii' must be > 0")
    for i in range(len(c)):
        for j in range(i + 1, len(c)):
            d = math.hypot(*(c[i] - c[j]))
            if d < (r[i] + r[j]) * (1 - tol):
                raise ClusterError(f"{where}: overlapping template discs {i} and {j} "
                                   f"(distance {d:.6g} < {r[i] + r[j]:.6g}; keyword 'centres')")
    pairs = [(i, j) for i in range(len(c)) for j in range(i + 1, len(c))
             if math.hypot(*(c[i] - c[j])) <= (r[i] + r[j]) * (1 + 1e-6)]
    seen, stack = {0}, [0]
    while stack:
        a = stack.pop()
        for i, j in pairs:
            for p, q in ((i, j), (j, i)):
                if p == a and q not in seen:
                    seen.add(q)
                    stack.append(q)
    if len(seen) != len(c):
        raise ClusterError(f"{where}: template is not connected ({len(c) - len(seen)} discs touch no "
                           "other; keyword 'centres')")


def aggregate_specimen(shape: str, seed: int, d_min: float, d_max: float, d_mean: float,
                       d_sub: float, side: float | None = None, n_aggregates: int | None = None,
                       porosity: float = 0.3, fill: float = 0.45, clearance: float = 0.05,
                       max_tries: int = 200000, templates: list | None = None) -> Assembly:
    """Aggregates of one shape in a square box (x-z plane), placed by RSA at area fraction `fill`
    (aggregate outlines) in a box enlarged from the final `side`; compaction to the target
    porosity happens in LIGGGHTS. Give `side` (the count follows from porosity and the mean
    outline area) or `n_aggregates` (the side follows). `templates`: optional user templates
    [(centres (k,2) in m, radii (k,) in m), ...] used instead of the generated ones (checked by
    check_template). clearance: minimal gap between aggregates as a fraction of d_sub."""
    where = "aggregate_specimen"
    if shape not in ("rounded", "angular"):
        raise ClusterError(f"{where}: keyword 'shape' must be 'rounded' or 'angular', got {shape!r}")
    if not (0 < d_min <= d_mean <= d_max):
        raise ClusterError(f"{where}: need 0 < d_min <= d_mean <= d_max (keywords 'd_min', 'd_mean', 'd_max')")
    if not 0 < d_sub < 0.5 * d_min:
        raise ClusterError(f"{where}: keyword 'd_sub' = {d_sub} m must be below d_min/2 = {0.5 * d_min} m "
                           "(an aggregate needs several discs)")
    if not 0.0 < porosity < 0.9:
        raise ClusterError(f"{where}: keyword 'porosity' = {porosity} must be in (0, 0.9)")
    if (side is None) == (n_aggregates is None):
        raise ClusterError(f"{where}: give exactly one of keywords 'side' and 'n_aggregates'")
    if side is not None and side < 2.0 * d_max:
        raise ClusterError(f"{where}: keyword 'side' = {side} m cannot hold an aggregate of d_max = {d_max} m "
                           "(need side >= 2 d_max)")
    rng = np.random.Generator(np.random.PCG64(seed))
    # template library: the outline area per unit diameter^2 sets the count
    lib = []
    if templates:
        for k, (c, rr) in enumerate(templates):
            check_template(c, rr, where=f"{where}: templates[{k}]")
            c = np.asarray(c, float)
            rr = np.asarray(rr, float)
            span = _max_extent(c, rr.max()) if len(c) > 1 else 2 * rr[0]
            lib.append((c / span, rr / span, float(np.pi * np.sum(rr ** 2) / 0.9069 / span ** 2)))
    else:
        for _ in range(24):
            c, ds, a = aggregate_template(shape, rng, d_sub / d_mean)
            lib.append((c, np.full(len(c), 0.5 * ds), a))
    mean_area_rel = float(np.mean([t[2] for t in lib]))
    if side is not None:
        n_aggregates = max(1, int(round((1 - porosity) * side * side / (mean_area_rel * d_mean ** 2))))
    else:
        side = math.sqrt(n_aggregates * mean_area_rel * d_mean ** 2 / (1 - porosity))
    diam = size_sample(rng, n_aggregates, d_min, d_max, "normal", mean=d_mean, where=where)
    diam = np.sort(diam)[::-1]
    picks = rng.integers(len(lib), size=n_aggregates)
    area_tot = sum(lib[p][2] * D * D for p, D in zip(picks, diam))
    L = math.sqrt(area_tot / fill)
    L = max(L, side)
    if L < 2 * d_max:
        raise ClusterError(f"{where}: box side {L:.4g} m cannot hold an aggregate of d_max = {d_max} m")
    gap_min = clearance * d_sub
    X, Z, R, C = [], [], [], []
    tree_pts = np.zeros((0, 2))
    tree_r = np.zeros(0)
    tries = 0
    for a, (p, D) in enumerate(zip(picks, diam)):
        c_rel, r_rel, _ = lib[p]
        while True:
            tries += 1
            if tries > max_tries:
                raise ClusterError(f"{where}: could not place aggregate {a} of {n_aggregates} "
                                   f"({shape}, D = {D:.4g} m) in a {L:.4g} m box after {max_tries} tries "
                                   "(lower keyword 'fill' or 'porosity')")
            th = rng.uniform(0, 2 * np.pi)
            rot = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
            cc = (c_rel * D) @ rot.T
            rr = r_rel * D
            lo = cc.min(0) - rr.max()
            hi = cc.max(0) + rr.max()
            if np.any(hi - lo > L):
                continue
            off = rng.uniform(-L / 2 - lo, L / 2 - hi)
            cc = cc + off
            if len(tree_r):
                tree = cKDTree(tree_pts)
                hits = tree.query_ball_point(cc, rr.max() + tree_r.max() + gap_min)
                bad = False
                for k, hl in enumerate(hits):
                    if hl:
                        hl = np.array(hl)
                        dd = np.hypot(*(tree_pts[hl] - cc[k]).T)
                        if np.any(dd < rr[k] + tree_r[hl] + gap_min):
                            bad = True
                            break
                if bad:
                    continue
            break
        X.append(cc[:, 0]); Z.append(cc[:, 1]); R.append(rr); C.append(np.full(len(rr), a))
        tree_pts = np.vstack([tree_pts, cc])
        tree_r = np.concatenate([tree_r, rr])
    asm = Assembly(np.concatenate(X), np.concatenate(Z), np.concatenate(R), np.concatenate(C),
                   None, (-L / 2, L / 2, -L / 2, L / 2))
    asm.types = np.ones(asm.n, dtype=int)
    outline_area = float(area_tot)
    asm.meta = {"generator": "aggregate_specimen", "shape": shape, "seed": seed,
                "n_aggregates": int(n_aggregates), "target_side": float(side),
                "outline_area_m2": outline_area, "target_porosity": porosity,
                "diameters_m": [float(v) for v in diam], "d_sub": d_sub,
                "clearance_m": gap_min, "discs_per_aggregate": float(asm.n / n_aggregates)}
    return asm


# ----------------------------------------------------------------------------- output
def write_data(asm: Assembly, path, density: float, ntypes: int | None = None, ybox: float | None = None,
               margin: float = 0.2):
    """LIGGGHTS data file (atom_style granular: id type diameter density x y z); the box is the
    wall box enlarged by `margin` (relative) in x and z, +-ybox in y. Side file <path>.clusters
    (JSON: cluster id per atom id, meta)."""
    path = Path(path)
    ntypes = max(ntypes or 1, asm.ntypes)
    xlo, xhi, zlo, zhi = asm.box
    mx, mz = margin * (xhi - xlo), margin * (zhi - zlo)
    yb = ybox or 2.0 * asm.r.max()
    lines = [f"LIGGGHTS data file from tools.clusters ({asm.meta.get('generator', '')}, "
             f"signature {asm.signature()})", "",
             f"{asm.n} atoms", f"{ntypes} atom types", "",
             f"{xlo - mx:.12g} {xhi + mx:.12g} xlo xhi",
             f"{-yb:.12g} {yb:.12g} ylo yhi",
             f"{zlo - mz:.12g} {zhi + mz:.12g} zlo zhi", "", "Atoms", ""]
    for i in range(asm.n):
        lines.append(f"{i + 1} {int(asm.types[i])} {2 * asm.r[i]:.12g} {density:.12g} "
                     f"{asm.x[i]:.12g} 0 {asm.z[i]:.12g}")
    path.write_text("\n".join(lines) + "\n")
    side = {"cluster": [int(c) for c in asm.cluster], "types": [int(t) for t in asm.types],
            "box": list(asm.box), "meta": asm.meta, "signature": asm.signature()}
    Path(str(path) + ".clusters").write_text(json.dumps(side, indent=1))
    return path


def from_dump(dump_path, template: Assembly | None = None, box=None) -> Assembly:
    """Read a LIGGGHTS `dump custom ... id type x y z radius` (last frame) into an Assembly
    (atoms sorted by id; cluster ids = id-1 unless a template with the same atoms is given)."""
    lines = Path(dump_path).read_text().splitlines()
    starts = [k for k, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS")]
    if not starts:
        raise ClusterError(f"from_dump: no ITEM: ATOMS in {dump_path}")
    k = starts[-1]
    cols = lines[k].split()[2:]
    n = int(lines[k - 8 + 3]) if lines[k - 6].startswith("ITEM: NUMBER") else None
    rows = []
    for ln in lines[k + 1:]:
        if ln.startswith("ITEM"):
            break
        rows.append([float(v) for v in ln.split()])
    a = np.array(rows)
    a = a[np.argsort(a[:, cols.index("id")])]
    x, z, r = a[:, cols.index("x")], a[:, cols.index("z")], a[:, cols.index("radius")]
    cl = template.cluster.copy() if template is not None else np.arange(len(x))
    ty = a[:, cols.index("type")].astype(int)
    return Assembly(x, z, r, cl, ty, box if box is not None else (x.min() - r.max(), x.max() + r.max(),
                                                                   z.min() - r.max(), z.max() + r.max()),
                    meta={"generator": "from_dump", "source": str(dump_path)})
