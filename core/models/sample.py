"""The sample building's model: three zones west ``wes``, core hall ``hal``, east ``eas``.

This is the one place in :mod:`core.models` that names the sample's zones, areas and heater
capacities (the sample emulator's, see ``sample_data/EMULATOR.md``); every other template takes
the user's zones. :data:`core.models.TEMPLATES` lists it as ``lbnl71t``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

SAMPLE_ZONES = ("wes", "hal", "eas")
"""The sample building's zones: west, core hall, east (like MPCPy's LBNL71T)."""
SAMPLE_AREAS = {"wes": 25.0, "hal": 20.0, "eas": 25.0}
"""[m2] floor areas of the sample building."""
SAMPLE_QHEAMAX = {"wes": 1850.0, "hal": 1070.0, "eas": 1850.0}
"""[W] heater capacities of the sample building."""

TITLE = "Three zones west / hall / east (the sample building, LBNL71T-like)"
DIAGRAM = (
    "wes (air, mass, exterior wall, west windows) --RPar-- hal (air, mass) --RPar-- eas "
    "(air, mass, exterior wall, east windows); every zone also loses heat to outdoor air"
)
WHEN_TO_USE = "The sample study's three-zone building (its zones, areas and heaters are fixed)."


def lbnl71t(
    heater: str = "signal",
    q_max: float | Mapping[str, float] | None = None,
    area: float | Mapping[str, float] | None = None,
    wall_node: bool | Sequence[str] = ("wes", "eas"),
):
    """The three-zone LBNL71T-like configuration: west ``wes``, core hall ``hal``, east ``eas``.

    Every zone has air and interior mass and loses heat to outdoor air through windows and
    infiltration (``RInf``); west and east have a separate exterior wall node (``TWal``, between
    ``RExt`` and ``RWal``), the hall's envelope links its mass to outdoor air; west and east
    have windows on their facades (solar ``weaHGloWes`` / ``weaHGloEas``); the hall shares a
    partition with each. Defaults (floor areas, heater capacities) are the sample emulator's.
    """
    from core.models.templates import multizone

    return multizone(
        SAMPLE_ZONES,
        exterior={"wes": "Wes", "hal": None, "eas": "Eas"},
        windows={"wes": "Wes", "eas": "Eas"},
        adjacency=(("wes", "hal"), ("hal", "eas")),
        area=SAMPLE_AREAS if area is None else area,
        heater=heater,
        q_max=SAMPLE_QHEAMAX if q_max is None else q_max,
        name="lbnl71t",
        wall_node=wall_node,
    )
