"""The plates' materials: dry sliding friction per peg-on-plate pair, with its sources.

MuJoCo has one Coulomb coefficient per contact; along the bore the peg slides, so the kinetic
(sliding) coefficient is the one used (:data:`FRICTION_PAIRS`, sources in
:data:`FRICTION_SOURCES`, :func:`pair_friction`):

====================  ===========  ====================================================
peg on plate          range        source
====================  ===========  ====================================================
plastic on aluminium  0.18-0.35    Lust, *Engineering Guide CDA3000*, Table 7.21,
                                   "steel on plastic", dry sliding
wood on aluminium     0.30-0.60    same table, "wood on steel"
wood on wood          0.28-0.39    Villar-García, Vidal-López, Rodríguez-Robles, Moya
                                   Ignacio, "Determination of the friction coefficients
                                   of chestnut (*Castanea sativa* Mill.) sawn timber",
                                   International Agrophysics 34(1):65-77, 2020: dry
                                   sawn chestnut on itself, kinetic 0.28-0.39 over the
                                   sliding directions (mean 0.33; static 0.36-0.55,
                                   mean 0.46). Kramberger et al. 2016 do not name the
                                   wood: the species is an **assumption**
ABS on ABS            0.20-0.52    **assumption**: no handbook or datasheet found gives
                                   ABS on itself; the range is bracketed by the two
                                   neighbouring self-mated entries of Shackelford,
                                   *Materials Science and Engineering Handbook*, CRC
                                   2001, Table 399 (static, against self: ABS-
                                   polycarbonate alloy 0.2, polycarbonate 0.52)
====================  ===========  ====================================================

The default is the middle of the range (``friction_where`` 0.5 of
:class:`sim.insertion.plates.PhysicsOptions`); :mod:`sim.insertion.sensitivity` sweeps
``friction_where`` over the range. The plates' geoms get MuJoCo ``priority`` 1, so their
friction is the pair's (MuJoCo takes a contact's parameters from the geom of higher
priority, :func:`sim.insertion.plate_stack.add_plate_hole`).

Materials as Kramberger et al. 2016 (§IV) state them (:data:`PAPER_MATERIALS`): ABS pegs
*and holes* for the LWR-4 (0.3 mm clearance), a wooden peg *and hole* for the UR5 (1.2 mm).
``plate_material="matched"`` builds the plates of the peg's own material (ABS on ABS, wood on
wood); ``"aluminium"``, ``"wood"``, ``"plastic"`` name the plates' material explicitly.
"""

from __future__ import annotations

from asm.checks import check_scalar

__all__ = ["FRICTION_PAIRS", "FRICTION_SOURCES", "PAPER_MATERIALS", "pair_friction"]

#: dry sliding (kinetic) friction ranges, (peg material, plate material) -> (low, high)
FRICTION_PAIRS: dict[tuple[str, str], tuple[float, float]] = {
    ("plastic", "aluminium"): (0.18, 0.35),
    ("wood", "aluminium"): (0.30, 0.60),
    ("wood", "wood"): (0.28, 0.39),
    ("plastic", "plastic"): (0.20, 0.52),
}
#: where each range of :data:`FRICTION_PAIRS` comes from ("assumption" where none was found)
FRICTION_SOURCES: dict[tuple[str, str], str] = {
    ("plastic", "aluminium"): "Lust, Engineering Guide CDA3000, Table 7.21, steel on plastic",
    ("wood", "aluminium"): "Lust, Engineering Guide CDA3000, Table 7.21, wood on steel",
    ("wood", "wood"): (
        "Villar-Garcia et al., Int. Agrophysics 34(1):65-77, 2020, chestnut on chestnut, "
        "kinetic (the species is an assumption)"
    ),
    ("plastic", "plastic"): (
        "assumption: bracketed by Shackelford, Materials Science and Engineering Handbook "
        "(CRC 2001) Table 399, ABS-PC alloy 0.2 and PC 0.52 against self"
    ),
}
#: the peg and hole materials of Kramberger et al. 2016, §IV: robot -> (peg, hole)
PAPER_MATERIALS: dict[str, tuple[str, str]] = {
    "lwr4": ("plastic", "plastic"),  # ABS peg, ABS hole, 0.3 mm clearance
    "ur5": ("wood", "wood"),  # wooden peg, wooden hole, 1.2 mm clearance
}


def pair_friction(peg_material: str, plate_material: str, where: float = 0.5) -> float:
    """Dry sliding friction of a peg material on a plate material (handbook range).

    Parameters
    ----------
    peg_material : {"plastic", "wood"}
    plate_material : {"aluminium", "wood", "plastic"}
    where : float, default=0.5
        Position in the range, 0 (low end) ... 1 (high end).

    Returns
    -------
    float
        Coulomb coefficient, dimensionless.

    Examples
    --------
    >>> from sim.insertion.plate_materials import pair_friction
    >>> round(pair_friction("plastic", "plastic"), 2)  # the middle of the range 0.20-0.52
    0.36
    >>> round(pair_friction("wood", "wood", where=0.0), 2)  # its low end
    0.28
    """
    key = (peg_material, plate_material)
    if not (isinstance(peg_material, str) and isinstance(plate_material, str)):
        raise TypeError(
            f"plate_material: expected material names (str), got {peg_material!r} on "
            f"{plate_material!r}"
        )
    if key not in FRICTION_PAIRS:
        raise ValueError(
            f"plate_material: no friction range for a {peg_material!r} peg on "
            f"{plate_material!r}; known pairs {sorted(FRICTION_PAIRS)}"
        )
    where = check_scalar(where, "where", high=1.0, low_open=False)
    lo, hi = FRICTION_PAIRS[key]
    return lo + where * (hi - lo)
