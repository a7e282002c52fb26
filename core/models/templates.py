"""RC templates a non-expert can pick, and the ``TEMPLATES`` registry the wizard lists.

Every template builds an :class:`~core.models.rcmodel.RCModel` with glossary names: zone air
``TZon_<z>``, interior mass ``TMas_<z>``, exterior wall ``TWal_<z>`` [K]. The heater is either a
0..1 signal ``conHea_<z>`` with a fixed capacity ``QHeaMax_<z>`` [W] and efficiency ``etaHea_<z>``
[1] (``heater="signal"``, electric power ``PHea_<z> = QHeaMax_<z> * conHea_<z>``), or a heat input
``QHea_<z>`` [W] >= 0 (``heater="heat"``, ``PHea_<z> = QHea_<z>``). ``PTot`` sums the heaters.
Default values scale with the zone floor area ``area`` [m2]; bounds span a factor 20 each way.

Plants (:mod:`core.models.plants`): every template takes ``heating`` and ``cooling``, a
:class:`~core.models.plants.Plant` or ``{zone: Plant}``. A heating plant replaces the heater
above (``ideal``: ``etaHea`` 1; ``resistance``: ``QHeaMax`` the electric capacity =
thermal / efficiency, ``etaHea`` the efficiency; ``heat_pump``: ``QHeaMax`` the thermal
capacity and ``PHea_<z> = QHeaMax_<z> * conHea_<z> / COP(T_out)``). A cooling plant adds a
cooling signal ``conCoo_<z>`` 0..1 with capacity ``QCooMax_<z>`` [W thermal] removed from the
air (``heater="heat"``: a heat removal ``QCoo_<z>`` [W] >= 0) and its electric power
``PCoo_<z>`` (thermal, or thermal / COP for a heat pump / chiller). ``PTot`` sums them all.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from core.errors import ModelError
from core.models import sample
from core.models.network import Gain, Link, Network, Node, PowerOutput
from core.models.plants import Plant
from core.models.rcmodel import RCModel, parameter_table
from core.models.sample import SAMPLE_AREAS, SAMPLE_QHEAMAX, lbnl71t

ORIENTATIONS = ("Wes", "Eas", "Sou", "Nor")
_SPAN = 20.0  # bounds: default / 20 .. default * 20
STOREY_HEIGHT = 3.0
"""[m] height of a facade, for its area from the floor area (side of a square floor times this)."""
WINDOW_G = 0.5
"""[1] share of the sun on a window that enters (glass transmittance times frame share)."""

__all__ = [
    "ORIENTATIONS",
    "SAMPLE_AREAS",
    "SAMPLE_QHEAMAX",
    "TEMPLATES",
    "Template",
    "ZoneProperties",
    "envelope",
    "from_zones",
    "lbnl71t",
    "multizone",
    "one_r_one_c",
    "two_r_two_c",
]

PlantArg = Plant | Mapping[str, Plant] | None


def _plant_of(plants: PlantArg, zone: str) -> Plant | None:
    if plants is None or isinstance(plants, Plant):
        return plants
    if not isinstance(plants, Mapping):
        raise ModelError(f"a plant must be a Plant or {{zone: Plant}}, found {type(plants).__name__}")
    return plants.get(zone)


class _Builder:
    """Collects nodes, links, gains and parameter rows for one template."""

    def __init__(self) -> None:
        self.nodes: list[Node] = []
        self.links: list[Link] = []
        self.gains: list[Gain] = []
        self.powers: list[PowerOutput] = []
        self.controls: list[tuple[str, tuple[float, float]]] = []
        self.rows: list[tuple] = []
        self.desc: dict[str, str] = {}

    def param(self, name, value, unit, desc, free=True, lo=None, hi=None) -> str:
        lo = value / _SPAN if lo is None else lo
        hi = value * _SPAN if hi is None else hi
        self.rows.append((name, free, value, lo, hi, unit))
        self.desc[name] = desc
        return name

    def node(self, state: str, cap: str, value: float, desc: str) -> None:
        self.param(cap, value, "J/K", desc)
        self.nodes.append(Node(state, cap))

    def link(self, a: str, b: str, res: str, value: float, desc: str) -> None:
        self.param(res, value, "K/W", desc)
        self.links.append(Link(a, b, res))

    def heater(
        self, zone: str, kind: str, area: float, q_max: float | None, plant: Plant | None = None
    ) -> None:
        air = f"TZon_{zone}"
        if kind not in ("signal", "heat"):
            raise ModelError(f"heater must be 'signal' or 'heat', found '{kind}'")
        if plant is not None and plant.capacity is not None:
            q_max = plant.capacity
        pump = plant is not None and plant.kind == "heat_pump"
        eff = 1.0 if plant is None else plant.efficiency
        curve = plant.curve if pump else None
        if kind == "signal":
            guess = q_max if q_max is not None else 100.0 * area
            what = "thermal" if pump else "electric"
            qmax = self.param(
                f"QHeaMax_{zone}",
                guess / eff,
                "W",
                f"heater capacity of zone {zone} [{what}] (known, not estimated)",
                free=False,
            )
            if plant is None:
                eta = self.param(
                    f"etaHea_{zone}", 1.0, "1", f"heater efficiency of zone {zone}", False, 0.1, 1.0
                )
            else:
                eta = self.param(
                    f"etaHea_{zone}", eff, "1",
                    f"share of zone {zone}'s heater input that heats the air", False, 0.1, 1.0,
                )  # fmt: skip
            sig = f"conHea_{zone}"
            self.controls.append((sig, (0.0, 1.0)))
            self.gains.append(Gain(air, sig, (qmax, eta)))
            self.powers.append(PowerOutput(f"PHea_{zone}", sig, (qmax,), curve, zone))
        else:
            sig = f"QHea_{zone}"
            self.controls.append((sig, (0.0, float("inf") if q_max is None else float(q_max))))
            self.gains.append(Gain(air, sig))
            if plant is not None and plant.kind == "resistance":
                inv = self.param(
                    f"invEtaHea_{zone}", 1.0 / eff, "1",
                    f"electric per thermal power of zone {zone}'s heater", False, 1.0, 10.0,
                )  # fmt: skip
                self.powers.append(PowerOutput(f"PHea_{zone}", sig, (inv,)))
            else:
                self.powers.append(PowerOutput(f"PHea_{zone}", sig, (), curve, zone))

    def cooler(self, zone: str, kind: str, area: float, plant: Plant) -> None:
        """The cooling plant of ``zone``: ``conCoo_<z>`` (0..1 of ``QCooMax_<z>`` [W thermal])
        or ``QCoo_<z>`` [W] removed from the air; electric power ``PCoo_<z>``."""
        air = f"TZon_{zone}"
        if plant.kind == "resistance":
            raise ModelError(f"zone {zone}: a resistance cannot cool; use 'ideal' or 'heat_pump'")
        curve = plant.curve if plant.kind == "heat_pump" else None
        if kind == "signal":
            cap = plant.capacity if plant.capacity is not None else 80.0 * area
            qmax = self.param(
                f"QCooMax_{zone}", cap, "W",
                f"cooling capacity of zone {zone} [thermal] (known, not estimated)", free=False,
            )  # fmt: skip
            sig = f"conCoo_{zone}"
            self.controls.append((sig, (0.0, 1.0)))
            self.gains.append(Gain(air, sig, (qmax,), scale=-1.0))
            self.powers.append(PowerOutput(f"PCoo_{zone}", sig, (qmax,), curve, zone))
        elif kind == "heat":
            sig = f"QCoo_{zone}"
            hi = float("inf") if plant.capacity is None else float(plant.capacity)
            self.controls.append((sig, (0.0, hi)))
            self.gains.append(Gain(air, sig, scale=-1.0))
            self.powers.append(PowerOutput(f"PCoo_{zone}", sig, (), curve, zone))
        else:
            raise ModelError(f"heater must be 'signal' or 'heat', found '{kind}'")

    def plants(
        self, zone: str, kind: str, area: float, q_max, heating: PlantArg, cooling: PlantArg
    ) -> None:
        """The heater (or heating plant) of ``zone``, then its cooling plant if it has one."""
        self.heater(zone, kind, area, q_max, _plant_of(heating, zone))
        cool = _plant_of(cooling, zone)
        if cool is not None:
            self.cooler(zone, kind, area, cool)

    def model(self, name: str) -> RCModel:
        net = Network(
            nodes=tuple(self.nodes),
            links=tuple(self.links),
            gains=tuple(self.gains),
            controls=tuple(self.controls),
            powers=tuple(self.powers),
            name=name,
        )
        return RCModel(net, parameter_table(self.rows), dict(self.desc), template=name)


def _orientation(value: str, what: str) -> str:
    if value not in ORIENTATIONS:
        raise ModelError(f"{what}: orientation must be one of {ORIENTATIONS}, found '{value}'")
    return value


def one_r_one_c(
    zone: str = "zon",
    area: float = 40.0,
    heater: str = "heat",
    q_max: float | None = None,
    internal_gains: bool = False,
    heating: PlantArg = None,
    cooling: PlantArg = None,
) -> RCModel:
    """One capacitance ``C_<z>`` [J/K] and one resistance ``R_<z>`` [K/W] to outdoor air.

    ``C dT/dt = (weaTDryBul - T)/R + Q`` with ``Q`` the heater (``QHea_<z>`` [W] by default) and,
    if ``internal_gains``, ``intConGai_<z> + intRadGai_<z>`` [W]. Time constant ``R*C`` [s].
    """
    b = _Builder()
    air = f"TZon_{zone}"
    b.node(air, f"C_{zone}", 2.0e5 * area, f"heat capacity of zone {zone} (air and contents)")
    b.link(air, "weaTDryBul", f"R_{zone}", 1.0 / (1.5 * area), f"zone {zone} to outdoor air")
    b.plants(zone, heater, area, q_max, heating, cooling)
    if internal_gains:
        b.gains += [Gain(air, f"intConGai_{zone}"), Gain(air, f"intRadGai_{zone}")]
    return b.model("1R1C")


def _zone_air_mass(b: _Builder, zone: str, area: float, rad_to_mass: bool = True) -> None:
    air, mas = f"TZon_{zone}", f"TMas_{zone}"
    b.node(air, f"CAir_{zone}", 2.0e4 * area, f"heat capacity of zone {zone} air and furniture")
    b.node(mas, f"CMas_{zone}", 2.0e5 * area, f"heat capacity of zone {zone} interior mass")
    b.link(air, mas, f"RMas_{zone}", 1.0 / (6.0 * area), f"zone {zone} air to interior mass")
    b.gains.append(Gain(air, f"intConGai_{zone}"))
    b.gains.append(Gain(mas if rad_to_mass else air, f"intRadGai_{zone}"))


def _solar(b: _Builder, zone: str, facade: str, area: float, aperture: float | None = None,
           name: str | None = None) -> None:  # fmt: skip
    """Solar gains through windows on ``facade`` into the mass: an aperture [m2] (window area
    times the share of sun that enters), by default 0.15 m2 per m2 of floor."""
    default = 0.15 * area if aperture is None else aperture
    lo, hi = (0.002 * area, 1.0 * area) if aperture is None else (default / _SPAN, 2.0 * default)
    a = b.param(
        name or f"aSol_{zone}",
        default,
        "m2",
        f"solar aperture of zone {zone}'s {facade} windows (area times transmittance)",
        lo=lo,
        hi=max(hi, lo * 2),
    )
    b.gains.append(Gain(f"TMas_{zone}", f"weaHGlo{facade}", (a,)))


def window_aperture(area: float, window_share: float) -> float:
    """[m2] default solar aperture of a facade: its glazed area (``window_share`` of a facade
    :data:`STOREY_HEIGHT` high and as long as the side of a square floor of ``area`` [m2])
    times :data:`WINDOW_G`."""
    return WINDOW_G * window_share * STOREY_HEIGHT * area**0.5


def two_r_two_c(
    zone: str = "zon",
    area: float = 40.0,
    heater: str = "signal",
    q_max: float | None = None,
    solar: str | None = None,
    heating: PlantArg = None,
    cooling: PlantArg = None,
) -> RCModel:
    """Zone air ``TZon_<z>`` and interior mass ``TMas_<z>``; air to outdoor ``RExt_<z>``, air to
    mass ``RMas_<z>``. Convective gains and the heater heat the air, radiative gains (and solar
    through windows on the ``solar`` facade, if given) heat the mass."""
    b = _Builder()
    _zone_air_mass(b, zone, area)
    b.link(f"TZon_{zone}", "weaTDryBul", f"RExt_{zone}", 1.0 / (1.5 * area), "zone to outdoor air")
    if solar:
        _solar(b, zone, _orientation(solar, "solar"), area)
    b.plants(zone, heater, area, q_max, heating, cooling)
    return b.model("2R2C")


def _exterior(b: _Builder, zone: str, area: float, wall_node: bool) -> None:
    """Heat paths to outdoor air: windows and infiltration ``RInf`` from the air, and the opaque
    envelope ``RExt`` from the mass node (``wall_node=False``, the 3R2C model) or through a
    separate wall node ``TWal`` with ``RExt`` (outside) and ``RWal`` (inside)."""
    air = f"TZon_{zone}"
    b.link(air, "weaTDryBul", f"RInf_{zone}", 1.0 / (1.0 * area), "windows and infiltration")
    if wall_node:
        wal = f"TWal_{zone}"
        b.node(wal, f"CWal_{zone}", 1.0e5 * area, f"heat capacity of zone {zone}'s exterior wall")
        b.link(wal, "weaTDryBul", f"RExt_{zone}", 1.0 / (1.0 * area), "wall node to outdoor air")
        b.link(air, wal, f"RWal_{zone}", 1.0 / (2.0 * area), "zone air to wall node")
    else:
        b.link(
            f"TMas_{zone}", "weaTDryBul", f"RExt_{zone}", 1.0 / (0.5 * area), "mass to outdoor air"
        )


def envelope(
    zone: str = "zon",
    area: float = 40.0,
    facade: str = "Sou",
    heater: str = "signal",
    q_max: float | None = None,
    wall_node: bool = False,
    heating: PlantArg = None,
    cooling: PlantArg = None,
) -> RCModel:
    """One zone with air and a mass node (3R2C): windows/infiltration ``RInf`` from air to
    outdoor, envelope ``RExt`` from mass to outdoor, ``RMas`` between air and mass, and solar
    gains through ``facade`` windows (aperture ``aSol`` [m2]) into the mass. ``wall_node=True``
    adds a separate exterior wall node (more detail, but air temperatures alone rarely identify
    it: the fit then warns)."""
    b = _Builder()
    _zone_air_mass(b, zone, area)
    _exterior(b, zone, area, wall_node)
    _solar(b, zone, _orientation(facade, "facade"), area)
    b.plants(zone, heater, area, q_max, heating, cooling)
    return b.model("envelope")


def multizone(
    zones: Sequence[str] = ("zone1", "zone2"),
    exterior: Mapping[str, str | None] | Sequence[str] | None = None,
    windows: Mapping[str, str] | None = None,
    adjacency: Sequence[tuple[str, str]] = (),
    area: float | Mapping[str, float] = 40.0,
    heater: str = "signal",
    q_max: float | Mapping[str, float] | None = None,
    name: str = "multizone",
    wall_node: bool | Sequence[str] = False,
    apertures: Mapping[str, Mapping[str, float]] | None = None,
    heating: PlantArg = None,
    cooling: PlantArg = None,
) -> RCModel:
    """Several zones, each with air and interior mass, joined by partitions ``RPar_<a>_<b>``.

    exterior: zones that touch outdoor air (windows and infiltration ``RInf``, envelope
    ``RExt``): a mapping zone -> facade orientation or None, pairs of those, or a list of zones;
    windows: zone -> facade orientation of its windows (solar aperture ``aSol_<z>``; defaults to
    the orientations in ``exterior``); adjacency: pairs of zones sharing a partition; area:
    floor area per zone [m2] (scales the default guesses); q_max: heater capacity per zone [W]
    (default 100 W/m2); wall_node: give exterior zones (True, or the listed zones) a separate
    wall node instead of linking their mass to outdoor air; apertures: zone -> {facade
    orientation: default solar aperture [m2]} (each windowed facade its own gain, named
    ``aSol_<z>`` when the zone has one, ``aSol<orientation>_<z>`` when it has several; used
    instead of ``windows``). ``exterior=None``: every zone touches outdoor air. A zone with
    neither outdoor air nor a neighbour exchanges no heat and is refused.
    """
    zones = tuple(zones)
    if not zones or len(set(zones)) != len(zones):
        raise ModelError(f"zones must be distinct names, found {list(zones)}")
    if exterior is None:
        exterior = dict.fromkeys(zones)
    if isinstance(exterior, Mapping):
        ext = dict(exterior)
    else:
        ext = {e[0]: e[1] for e in exterior if not isinstance(e, str)}
        ext.update(dict.fromkeys([e for e in exterior if isinstance(e, str)]))
    if apertures is not None:
        win = {}
    else:
        win = dict(windows) if windows is not None else {z: o for z, o in ext.items() if o}
    for z in list(ext) + list(win) + list(apertures or {}) + [z for p in adjacency for z in p]:
        if z not in zones:
            raise ModelError(f"'{z}' is not one of the zones {list(zones)}")
    areas = area if isinstance(area, Mapping) else dict.fromkeys(zones, float(area))
    walls = set(zones) if wall_node is True else set(wall_node or ())
    qmax = q_max if isinstance(q_max, Mapping) else dict.fromkeys(zones, q_max)
    b = _Builder()
    for z in zones:
        _zone_air_mass(b, z, areas[z])
        if z in ext:
            _exterior(b, z, areas[z], z in walls)
        if z in win:
            _solar(b, z, _orientation(win[z], f"windows of {z}"), areas[z])
        own = (apertures or {}).get(z, {})
        for facade, aperture in own.items():
            _orientation(facade, f"windows of {z}")
            label = f"aSol_{z}" if len(own) == 1 else f"aSol{facade}_{z}"
            _solar(b, z, facade, areas[z], float(aperture), label)
    pairs: list[tuple[str, str]] = []
    for a, c in adjacency:
        if a == c:
            raise ModelError(f"zone '{a}' cannot be its own neighbour")
        pair = tuple(sorted((a, c), key=zones.index))
        if pair not in pairs:
            pairs.append(pair)
    lonely = [z for z in zones if z not in ext and not any(z in p for p in pairs)]
    if lonely and len(zones) > 1:
        raise ModelError(
            f"zone '{lonely[0]}' has no exterior facade and no neighbour, so it exchanges no "
            "heat: give it a facade or a neighbouring zone"
        )
    adjacency = pairs
    for a, c in adjacency:
        pa = min(areas[a], areas[c])
        b.link(f"TZon_{a}", f"TZon_{c}", f"RPar_{a}_{c}", 1.0 / (1.0 * pa), f"partition {a}-{c}")
    for z in zones:
        b.plants(z, heater, areas[z], qmax.get(z), heating, cooling)
    if not ext and not any("weaTDryBul" in (lk.a, lk.b) for lk in b.links):
        raise ModelError("multizone: no zone touches outdoor air; give at least one exterior zone")
    return b.model(name)


@dataclass(frozen=True)
class ZoneProperties:
    """What a user knows of a zone, for the model builder (:func:`from_zones`).

    area: floor area [m2]; facades: exterior facades as ``(orientation, window share [1])``
    pairs, ``()`` for an interior zone, None when not described (exterior walls without
    windows); neighbours: zones sharing a partition; q_max: heater capacity [W] (None: 100 W
    per m2 of floor); heating: the heating :class:`~core.models.plants.Plant` (None: the
    heater of ``q_max``); cooling: the cooling plant (None: not cooled).
    """

    area: float
    facades: tuple[tuple[str, float], ...] | None = None
    neighbours: tuple[str, ...] = ()
    q_max: float | None = None
    heating: Plant | None = None
    cooling: Plant | None = None


def from_zones(
    template: str, zones: Mapping[str, ZoneProperties], heater: str = "signal", **options
) -> RCModel:
    """Build ``template`` for the user's ``zones`` (in order): the zone properties become the
    template's arguments (area, heater capacity, exterior facades and their windows, partitions
    between neighbours, heating and cooling plants); ``options`` are more keyword arguments
    and win over them.

    ``multizone`` takes every zone; the one-zone templates (``1R1C``, ``2R2C``, ``envelope``)
    take the first (``options["zone"]`` picks another): ``2R2C`` gets solar gains through its
    most glazed facade, ``envelope`` that facade (south when the zone has none described).
    """
    if template not in TEMPLATES:
        raise ModelError(
            f"unknown template '{template}' (expected one of {', '.join(TEMPLATES)})"
        )
    if not zones:
        raise ModelError("the model needs at least one zone")
    for z, p in zones.items():
        if not p.area > 0:
            raise ModelError(f"zone '{z}': the floor area must be positive, found {p.area} m2")
        for o, share in p.facades or ():
            _orientation(o, f"facade of zone {z}")
            if not 0 <= share <= 1:
                raise ModelError(f"zone '{z}': window share must be 0..1, found {share}")
    build = TEMPLATES[template].build
    if template == "multizone":
        kw = {
            "zones": list(zones),
            "exterior": {z: None for z, p in zones.items() if p.facades is None or p.facades},
            "adjacency": [(z, n) for z, p in zones.items() for n in p.neighbours],
            "area": {z: p.area for z, p in zones.items()},
            "heater": heater,
            "q_max": {z: p.q_max for z, p in zones.items()},
            "heating": {z: p.heating for z, p in zones.items() if p.heating is not None},
            "cooling": {z: p.cooling for z, p in zones.items() if p.cooling is not None},
        }
        apertures = {
            z: {o: window_aperture(p.area, share) for o, share in p.facades if share > 0}
            for z, p in zones.items()
            if p.facades and any(share > 0 for _, share in p.facades)
        }
        if apertures and "windows" not in options:
            kw["apertures"] = apertures
        return build(**{**kw, **options})
    if template in ("1R1C", "2R2C", "envelope"):
        zone = options.pop("zone", None) or next(iter(zones))
        if zone not in zones:
            raise ModelError(f"'{zone}' is not one of the zones {list(zones)}")
        p = zones[zone]
        kw = {"zone": zone, "area": p.area, "heater": heater, "q_max": p.q_max,
              "heating": p.heating, "cooling": p.cooling}  # fmt: skip
        glazed = sorted(p.facades or (), key=lambda f: -f[1])
        if template == "2R2C" and glazed and glazed[0][1] > 0:
            kw["solar"] = glazed[0][0]
        if template == "envelope" and glazed:
            kw["facade"] = glazed[0][0]
        return build(**{**kw, **options})
    return build(heater=heater, **options)


@dataclass(frozen=True)
class Template:
    """A template the wizard can list: what it looks like, when to use it, and how to build it."""

    name: str
    title: str
    diagram: str
    when_to_use: str
    build: Callable[..., RCModel]
    options: str

    def parameters(self):
        """The default model's parameters with units, bounds, default guesses and descriptions."""
        return self.build().describe()


TEMPLATES: dict[str, Template] = {
    t.name: t
    for t in (
        Template(
            "1R1C",
            "One resistance, one capacitance",
            "Outdoor air --R-- zone (C) <- heater, internal gains",
            "A first look, or a light building where one time constant is enough; also the "
            "analytic test case.",
            one_r_one_c,
            "zone, area [m2], heater ('heat' or 'signal'), q_max [W], internal_gains, heating, cooling (plants)",
        ),
        Template(
            "2R2C",
            "Air and mass",
            "Outdoor air --RExt-- zone air (CAir) --RMas-- interior mass (CMas); heater and "
            "convective gains into the air, radiative gains and solar into the mass",
            "One zone where the air reacts fast and the structure slowly (most offices); the "
            "usual choice for MPC of a single zone.",
            two_r_two_c,
            "zone, area [m2], heater, q_max [W], solar (facade 'Wes'/'Eas'/'Sou'/'Nor' or None), heating, cooling",
        ),
        Template(
            "envelope",
            "Envelope with windows and solar gains",
            "Outdoor air --RInf-- zone air (CAir) --RMas-- mass (CMas) --RExt-- outdoor air; "
            "solar on the facade times an aperture aSol into the mass (option: a separate "
            "exterior wall node)",
            "One zone with a heavy exterior wall and large windows, when solar gains matter.",
            envelope,
            "zone, area [m2], facade, heater, q_max [W], wall_node, heating, cooling",
        ),
        Template(
            "multizone",
            "Several zones with partitions",
            "Each zone: air and mass; exterior zones link the air (windows, infiltration) and the "
            "mass (envelope) to outdoor air; windowed zones get solar on their facade; neighbours "
            "share a partition resistance RPar",
            "Buildings whose zones differ (orientation, use) and exchange heat; pick the zones, "
            "which have exterior walls and windows, and which are neighbours.",
            multizone,
            "zones, exterior {zone: facade}, windows {zone: facade}, adjacency [(a, b)], area, "
            "heater, q_max, wall_node, heating, cooling",
        ),
        Template(
            "lbnl71t",
            sample.TITLE,
            sample.DIAGRAM,
            sample.WHEN_TO_USE,
            lbnl71t,
            "heater, q_max [W]",
        ),
    )
}
