"""Unit wall meshes (ASCII STL) that decks scale, rotate and move with fix mesh/surface options."""
from __future__ import annotations

import math
from pathlib import Path

# facets of a cylinder mantle; 48 keeps the chord sag at R(1-cos(pi/48)) = 0.2 % of the radius
CYLINDER_SEGMENTS = 48


def _facet(f, a, b, c):
    ux, uy, uz = (b[i] - a[i] for i in range(3))
    vx, vy, vz = (c[i] - a[i] for i in range(3))
    n = (uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx)
    ln = math.sqrt(sum(x * x for x in n)) or 1.0
    f.write(f" facet normal {n[0]/ln:.9g} {n[1]/ln:.9g} {n[2]/ln:.9g}\n  outer loop\n")
    for p in (a, b, c):
        f.write(f"   vertex {p[0]:.9g} {p[1]:.9g} {p[2]:.9g}\n")
    f.write("  endloop\n endfacet\n")


def unit_plate(path: Path):
    """Square plate [-0.5,0.5]^2 in the xy plane at z=0 (two triangles)."""
    with open(path, "w") as f:
        f.write("solid unit_plate\n")
        a, b, c, d = (-0.5, -0.5, 0.0), (0.5, -0.5, 0.0), (0.5, 0.5, 0.0), (-0.5, 0.5, 0.0)
        _facet(f, a, b, c)
        _facet(f, a, c, d)
        f.write("endsolid unit_plate\n")


def axis_plate(path: Path, axis: int, coord: float, half_u: float, half_v: float | None = None):
    """Rectangle normal to coordinate ``axis`` (0, 1, 2) at ``coord``, centred on the other two
    axes, with half sizes ``half_u`` and ``half_v`` (default: square) along them (two triangles)."""
    half_v = half_u if half_v is None else half_v
    u, v = [k for k in range(3) if k != axis]

    def p(a, b):
        q = [0.0, 0.0, 0.0]
        q[axis], q[u], q[v] = coord, a, b
        return tuple(q)
    with open(path, "w") as f:
        f.write("solid plate\n")
        _facet(f, p(-half_u, -half_v), p(half_u, -half_v), p(half_u, half_v))
        _facet(f, p(-half_u, -half_v), p(half_u, half_v), p(-half_u, half_v))
        f.write("endsolid plate\n")


def unit_cylinder(path: Path, segments: int = CYLINDER_SEGMENTS, rings: int = 4):
    """Open cylinder mantle, radius 1, z in [0,1], axis z."""
    with open(path, "w") as f:
        f.write("solid unit_cylinder\n")
        for k in range(rings):
            z0, z1 = k / rings, (k + 1) / rings
            for i in range(segments):
                t0, t1 = 2 * math.pi * i / segments, 2 * math.pi * (i + 1) / segments
                p00 = (math.cos(t0), math.sin(t0), z0)
                p10 = (math.cos(t1), math.sin(t1), z0)
                p01 = (math.cos(t0), math.sin(t0), z1)
                p11 = (math.cos(t1), math.sin(t1), z1)
                _facet(f, p00, p10, p11)
                _facet(f, p00, p11, p01)
        f.write("endsolid unit_cylinder\n")


def cylinder_quarter(path: Path, half_height: float = 2.5, segments: int = CYLINDER_SEGMENTS // 4,
                     rings: int = 8):
    """Quarter of a cylinder mantle, radius 1, angles -45..+45 deg (bisector +x), z in +-half_height.

    Four rotated copies close the mantle. The net force on one quarter under a uniform pressure p
    over a contact height h is p*sqrt(2)*R*h along its bisector -- exact also for the facetted
    sector, whose edge normals integrate to the chord between its end points -- so decks recover
    the lateral wall stress from the quarters' net forces.
    """
    with open(path, "w") as f:
        f.write("solid cylinder_quarter\n")
        for k in range(rings):
            z0 = -half_height + 2 * half_height * k / rings
            z1 = -half_height + 2 * half_height * (k + 1) / rings
            for i in range(segments):
                t0 = -math.pi / 4 + (math.pi / 2) * i / segments
                t1 = -math.pi / 4 + (math.pi / 2) * (i + 1) / segments
                p00 = (math.cos(t0), math.sin(t0), z0)
                p10 = (math.cos(t1), math.sin(t1), z0)
                p01 = (math.cos(t0), math.sin(t0), z1)
                p11 = (math.cos(t1), math.sin(t1), z1)
                _facet(f, p00, p11, p10)   # normals point to the axis (towards the particles)
                _facet(f, p00, p01, p11)
        f.write("endsolid cylinder_quarter\n")


ASSETS = {"unit_plate.stl": unit_plate, "unit_cylinder.stl": unit_cylinder,
          "cylinder_quarter.stl": cylinder_quarter}


def write_asset(spec, folder: Path):
    """spec: an asset name, or a table {name = "...", <keyword arguments of its generator>}."""
    if isinstance(spec, dict):
        kwargs = dict(spec)
        name = kwargs.pop("name")
    else:
        name, kwargs = spec, {}
    if name not in ASSETS:
        raise ValueError(f"unknown deck asset '{name}' (known: {', '.join(ASSETS)})")
    ASSETS[name](Path(folder) / name, **kwargs)


def triaxial_sector(path: Path, n_sectors: int = 8, segments: int = 4, overlap_deg: float = 16.0,
                    seam_gap: float = 0.02, half_height: float = 2.5, rings: int = 8):
    """One mantle sector of the triaxial deck (templates/triaxial.in.j2), unit radius, bisector +x,
    z in +-half_height: the main arc (angles -180/n..+180/n deg) in ``segments`` flat facets at
    radius 1 and, for ``overlap_deg`` > 0, a seam flap past each end at radius 1 + ``seam_gap``
    (behind the neighbour sector), each strip split into ``rings`` rows of two triangles with
    normals towards the axis.

    The numbers are those the deck's former in-deck ``print`` lines wrote (same literals: pi to 14
    decimals, angles to 12 decimals, vertex coordinates with 15 significant digits), so the mesh is
    the same to the last bit.
    """
    PI = 3.14159265358979
    half = PI / n_sectors
    ovl = overlap_deg * PI / 180.0
    segs = [(-half + 2 * half * i / segments, -half + 2 * half * (i + 1) / segments, 1.0)
            for i in range(segments)]
    if overlap_deg > 0:
        segs += [(-half - ovl, -half, 1.0 + seam_gap), (half, half + ovl, 1.0 + seam_gap)]

    def lit(x, digits=12):
        return float(f"{x:.{digits}f}")

    def g(x):
        return f"{x:.15g}"
    with open(path, "w") as f:
        f.write("solid sector\n")
        for a0, a1, r in segs:
            rr = lit(r)
            ax, ay = rr * math.cos(lit(a0)), rr * math.sin(lit(a0))
            bx, by = rr * math.cos(lit(a1)), rr * math.sin(lit(a1))
            nx, ny = -math.cos(lit(0.5 * (a0 + a1))), -math.sin(lit(0.5 * (a0 + a1)))
            for k in range(rings):
                z0 = f"{-half_height + 2 * half_height * k / rings:.9f}"
                z1 = f"{-half_height + 2 * half_height * (k + 1) / rings:.9f}"
                for tri in (((ax, ay, z0), (bx, by, z1), (bx, by, z0)),
                            ((ax, ay, z0), (ax, ay, z1), (bx, by, z1))):
                    f.write(f"facet normal {g(nx)} {g(ny)} 0\nouter loop\n")
                    for x, y, z in tri:
                        f.write(f"vertex {g(x)} {g(y)} {z}\n")
                    f.write("endloop\nendfacet\n")
        f.write("endsolid sector\n")


ASSETS["sector.stl"] = triaxial_sector
