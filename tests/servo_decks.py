"""Tiny decks for fix servo/wall/stress (tests/test_servo.py and the doc-page comparison).

The decks are templates/scripted/servo_*.in.j2 (rendered by tools.scripted with the constants
below); this module names the constants and writes the plates.

All SI. A box specimen of ~500 Hertz spheres (r = 1.0/1.2 mm), compressed by mesh plates
(fix mesh/surface/stress) that are larger than the specimen so that the faces never open a gap.
"""
from __future__ import annotations

from pathlib import Path

from tools import scripted
from tools.meshgen import axis_plate

# specimen and material (named so the decks carry no bare numbers)
HALF_START = 0.013          # initial half size of the box (m)
PLATE_HALF = 0.017          # half width of each square plate (m), > HALF_START
DOMAIN_HALF = 0.022         # simulation box half size (m)
N_PARTICLES = 500
R_SMALL, R_LARGE = 0.0010, 0.0012
DENSITY = 2500.0
YOUNG = 5.0e7
POISSON = 0.3
RESTITUTION = 0.5
FRICTION = 0.3
DT = 2.0e-6
SKIN = 0.0005
VMAX = 0.2                  # servo velocity cap (m/s); vmax*dt = 0.4 um << skin/2
PRINT_EVERY = 50

# the six faces: name, inward axis, the plane coordinate index and sign
FACES = [("xlo", (1, 0, 0)), ("xhi", (-1, 0, 0)), ("ylo", (0, 1, 0)),
         ("yhi", (0, -1, 0)), ("zlo", (0, 0, 1)), ("zhi", (0, 0, -1))]
N_OUT = 8  # entries per wall of the fix's global vector


def write_plate(path: Path, axis: int, coord: float, half: float):
    """Square plate (two triangles) normal to coordinate `axis` at `coord`, side 2*half."""
    axis_plate(path, axis, coord, half)


def write_box_plates(folder: Path, half: float = HALF_START, faces=FACES):
    folder.mkdir(parents=True, exist_ok=True)
    for name, n in faces:
        axis = [abs(c) for c in n].index(1)
        sign = -1.0 if n[axis] > 0 else 1.0     # inward +x -> plate at -half
        write_plate(folder / f"{name}.stl", axis, sign * half, PLATE_HALF)


def _constants() -> dict:
    """The module's named constants (the decks carry no bare numbers), for the templates."""
    return {k: v for k, v in globals().items() if k.isupper()}


def header(dom=((-DOMAIN_HALF, DOMAIN_HALF),) * 3) -> str:
    return scripted.render("servo_header", dom=dom, c=_constants())


def wall_index(iw: int, k: int) -> int:
    """1-based f_ID[] index of entry k (0 sigma, 1 target, 2 v, 3 Nc, 4 pos, 5 kn, 6 area, 7 cn)."""
    return N_OUT * iw + k + 1


def box_servo_deck(target: str = "v_sig", alpha: float = 0.5, extra: str = "",
                   stages=((1.0e5, 14000),)) -> str:
    """Six servo walls compress a box of N_PARTICLES isotropically; stages = ((sigma, steps), ...)."""
    pos = {name: f"f_sv[{wall_index(i, 4)}]" for i, (name, _) in enumerate(FACES)}
    cols = [f"f_sv[{wall_index(i, k)}]" for i in range(len(FACES)) for k in range(N_OUT)]
    return scripted.render("servo_box", dom=((-DOMAIN_HALF, DOMAIN_HALF),) * 3, c=_constants(),
                           half=HALF_START - R_LARGE, n=N_PARTICLES, faces=FACES, target=target, alpha=alpha,
                           extra=extra, stages=stages, pos=pos, cols=cols)


# ---- one platen on a bed (oedometer: primitive side walls and bottom, top mesh platen) ----
OED_HALF = 0.009            # half width of the square cell (m)
OED_HEIGHT = 0.034          # height of the insertion region = cell height (m)
OED_AREA = (2 * OED_HALF) ** 2
SETTLE_GRAVITY = 50.0       # pluviation gravity (m/s^2), raised so the bed settles in ~0.03 s
SETTLE_STEPS = 15000
PLATEN_GAP = 0.001          # platen placed this far above the highest particle (m)
PID_KP = 5.0                # LIGGGHTS doc example gain of mesh/surface/stress/servo


def platen_bed_deck(servo: str, target: float, steps: int, n=N_PARTICLES, stages=None,
                    settle_steps: int = SETTLE_STEPS, gap: float = PLATEN_GAP, kp: float = PID_KP,
                    alpha: float = 0.5, extra: str = "") -> str:
    """A bed pluviated under gravity, then a top platen placed `gap` above it is servo-controlled.

    servo: 'own' (fix servo/wall/stress) or 'pid' (LIGGGHTS fix mesh/surface/stress/servo with a
    force target sigma*A). stages = ((sigma, steps), ...) change the target (own servo only)."""
    margin = 2 * R_LARGE
    dom = ((-OED_HALF - margin, OED_HALF + margin), (-OED_HALF - margin, OED_HALF + margin),
           (-margin, OED_HEIGHT + 2 * margin))
    hz = 0.5 * OED_HEIGHT - R_LARGE
    return scripted.render("servo_platen", dom=dom, c=_constants(), hx=OED_HALF - R_LARGE, hz=hz, z0=R_LARGE + hz,
                           n=n, settle_steps=settle_steps, zgap=R_LARGE + gap, servo=servo, target=target,
                           alpha=alpha, extra=extra, kp=kp, force=target * OED_AREA, stages=stages, steps=steps)


def write_platen(folder: Path):
    """top platen at z = 0 (the deck moves it above the settled bed)."""
    folder.mkdir(parents=True, exist_ok=True)
    write_plate(folder / "top.stl", 2, 0.0, OED_HALF + R_LARGE)


def read_series(path: Path):
    rows = []
    for ln in Path(path).read_text().splitlines():
        parts = ln.split()
        if not parts:
            continue
        rows.append([float(x) for x in parts])
    return rows


def settle_metrics(t, s, target, band=0.01, t_from=0.0):
    """settling time (first time after which |s/target-1| stays < band), overshoot, final error.

    Overshoot is max(s)/target - 1 over samples with t >= t_from (clipped at 0); the final error is
    the largest |s/target-1| over the last 20 % of the samples."""
    idx = [i for i, ti in enumerate(t) if ti >= t_from]
    ts = None
    for i in reversed(idx):
        if abs(s[i] / target - 1.0) >= band:
            ts = t[i + 1] if i + 1 < len(t) else None
            break
    else:
        ts = t[idx[0]] if idx else None
    overshoot = max(0.0, max(s[i] for i in idx) / target - 1.0) if idx else float("nan")
    tail = idx[int(0.8 * len(idx)):]
    final_err = max(abs(s[i] / target - 1.0) for i in tail) if tail else float("nan")
    return ts, overshoot, final_err


def restart_deck(target: float, steps: int) -> str:
    """Continue the platen_bed_deck('own', ...) state from servo.restart with a new target."""
    h = header().splitlines()
    keep = [ln for ln in h if not ln.startswith(("atom_style", "atom_modify", "boundary", "region dom",
                                                 "create_box", "units"))]
    return scripted.render("servo_restart", keep="\n".join(keep), c=_constants(), target=target, steps=steps)
