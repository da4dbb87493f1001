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


ASSETS = {"unit_plate.stl": unit_plate, "unit_cylinder.stl": unit_cylinder}


def write_asset(name: str, folder: Path):
    if name not in ASSETS:
        raise ValueError(f"unknown deck asset '{name}' (known: {', '.join(ASSETS)})")
    ASSETS[name](Path(folder) / name)
