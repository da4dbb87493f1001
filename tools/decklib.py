"""Pieces of LIGGGHTS input shared by the decks that tools/ and tests/ write from Python
(templates/ decks have their own copy in Jinja2)."""


def granular_preamble(atom_style: str = "granular", boundary: str = "f f f",
                      hard_particles: bool = True) -> str:
    """Opening lines of every granular deck of this project.

    SI units; an atom map (id-indexed variables, bonds); ``newton off`` and ghost velocities, which
    pair gran requires; ``hard_particles yes`` lifts LIGGGHTS's E <= 1e9 Pa guard for rock and
    sand moduli.
    """
    lines = [f"atom_style {atom_style}", "atom_modify map array", f"boundary {boundary}",
             "newton off", "communicate single vel yes", "units si"]
    if hard_particles:
        lines.append("hard_particles yes")
    return "\n".join(lines) + "\n"
