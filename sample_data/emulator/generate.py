"""Generate ``modelDescription.xml`` and ``emulator_vars.h`` for the sample three-zone emulator.

Two variants come from the one C source ``emulator.c``:

- ``ThreeZoneEmulator`` (``modelDescription.xml``, ``emulator_vars.h``): heaters only, the
  winter emulator every study used so far, unchanged;
- ``ThreeZoneCoolingEmulator`` (``cooling/modelDescription.xml``, ``cooling/emulator_vars.h``):
  the same building with a cooling heat pump per zone (inputs ``conCoo_<z>``, outputs
  ``PCoo_<z>``, ``PTot`` including cooling). Its header defines ``WITH_COOLING``.

The outputs are committed; run this script again after changing the variable lists below:

    python sample_data/emulator/generate.py

The C source reads the value references and parameter defaults from the header, so the XML and
the C code cannot drift apart.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import escape

HERE = Path(__file__).resolve().parent
MODEL_IDENTIFIER = "ThreeZoneEmulator"
GUID = "{7c1f3a52-5d1e-4c56-9a1e-3b0c2f1d7e01}"
ZONES = ("wes", "hal", "eas")
ZONE_TEXT = {"wes": "west office", "hal": "core hall", "eas": "east office"}
COOLING_IDENTIFIER = "ThreeZoneCoolingEmulator"
COOLING_GUID = "{7c1f3a52-5d1e-4c56-9a1e-3b0c2f1d7e02}"

INPUTS = [
    ("weaTDryBul", "K", 273.15, "Outdoor dry-bulb temperature"),
    ("weaTBlaSky", "K", 263.15, "Black-body sky temperature (used when weaHHorIR <= 0)"),
    ("weaHGloHor", "W/m2", 0.0, "Global horizontal irradiance"),
    ("weaHDirNor", "W/m2", 0.0, "Direct normal irradiance"),
    ("weaHDifHor", "W/m2", 0.0, "Diffuse horizontal irradiance"),
    (
        "weaHHorIR",
        "W/m2",
        0.0,
        "Horizontal infrared irradiance from the sky (<= 0: use weaTBlaSky)",
    ),
    ("weaWinSpe", "m/s", 0.0, "Wind speed"),
    ("weaRelHum", "1", 0.5, "Outdoor relative humidity"),
]
INPUTS += [(f"intConGai_{z}", "W", 0.0, f"Convective internal gain, {ZONE_TEXT[z]}") for z in ZONES]
INPUTS += [(f"intRadGai_{z}", "W", 0.0, f"Radiative internal gain, {ZONE_TEXT[z]}") for z in ZONES]
INPUTS += [(f"intLatGai_{z}", "W", 0.0, f"Latent internal gain, {ZONE_TEXT[z]}") for z in ZONES]
INPUTS += [(f"conHea_{z}", "1", 0.0, f"Heater control signal 0..1, {ZONE_TEXT[z]}") for z in ZONES]

OUTPUTS = [(f"TZon_{z}", "K", f"Air temperature, {ZONE_TEXT[z]}") for z in ZONES]
OUTPUTS += [(f"PHea_{z}", "W", f"Heater electric power, {ZONE_TEXT[z]}") for z in ZONES]
OUTPUTS += [("PTot", "W", "Total electric power of the three heaters")]

LOCALS = [
    (f"XZon_{z}", "1", f"Air humidity ratio [kg water/kg dry air], {ZONE_TEXT[z]}") for z in ZONES
]
LOCALS += [(f"QHea_{z}", "W", f"Heat delivered by the heater, {ZONE_TEXT[z]}") for z in ZONES]
FACADE = {"wes": "west", "hal": "north", "eas": "east"}
LOCALS += [
    (f"HFac_{z}", "W/m2", f"Total irradiance on the {FACADE[z]} facade of the {ZONE_TEXT[z]}")
    for z in ZONES
]

# name, default, unit, description. Heater capacities are sized in EMULATOR.md.
PARAMETERS = [
    ("lat", 41.98, "deg", "Latitude (north positive)"),
    ("lon", -87.92, "deg", "Longitude (east positive)"),
    ("timZon", -21600.0, "s", "Time zone offset of local standard time from UTC"),
    ("AFlo_wes", 25.0, "m2", "Floor area, west office"),
    ("AFlo_hal", 20.0, "m2", "Floor area, core hall"),
    ("AFlo_eas", 25.0, "m2", "Floor area, east office"),
    ("hRoo", 3.0, "m", "Room height"),
    ("AWal_wes", 15.0, "m2", "Gross exterior wall area (west facade), west office"),
    ("AWal_hal", 12.0, "m2", "Gross exterior wall area (north facade), core hall"),
    ("AWal_eas", 15.0, "m2", "Gross exterior wall area (east facade), east office"),
    ("AWin_wes", 5.0, "m2", "Window area in the west facade"),
    ("AWin_eas", 5.0, "m2", "Window area in the east facade"),
    ("APar", 15.0, "m2", "Area of each partition between an office and the hall"),
    ("dInsWal", 0.08, "m", "Insulation thickness of the exterior walls"),
    ("dInsRoo", 0.15, "m", "Insulation thickness of the roof"),
    ("dInsSla", 0.05, "m", "Insulation thickness under the floor slab"),
    ("kIns", 0.04, "W/(m.K)", "Thermal conductivity of the insulation"),
    ("UWin", 1.8, "W/(m2.K)", "Window U-value (including both surface films)"),
    ("gWin", 0.6, "1", "Window solar heat gain coefficient at normal incidence"),
    ("absWal", 0.6, "1", "Solar absorptance of the exterior wall surface"),
    ("absRoo", 0.7, "1", "Solar absorptance of the roof surface"),
    ("epsExt", 0.9, "1", "Long-wave emissivity of exterior surfaces"),
    ("rhoGro", 0.2, "1", "Ground reflectance"),
    ("hIn", 7.7, "W/(m2.K)", "Combined interior surface coefficient"),
    ("cFur", 15000.0, "J/(m2.K)", "Furniture heat capacity per floor area"),
    ("fSolFlo", 0.5, "1", "Fraction of transmitted solar absorbed by the floor"),
    ("ach_wes", 0.3, "1/h", "Infiltration air changes at zero wind, west office"),
    ("ach_hal", 0.2, "1/h", "Infiltration air changes at zero wind, core hall"),
    ("ach_eas", 0.3, "1/h", "Infiltration air changes at zero wind, east office"),
    ("achWin", 0.03, "s/(m.h)", "Extra infiltration air changes per m/s of wind speed"),
    ("VDoo", 0.02, "m3/s", "Air exchange through each door between an office and the hall"),
    ("TGro", 283.15, "K", "Deep ground temperature under the slab"),
    ("QHeaMax_wes", 1850.0, "W", "Heater capacity, west office"),
    ("QHeaMax_hal", 1070.0, "W", "Heater capacity, core hall"),
    ("QHeaMax_eas", 1850.0, "W", "Heater capacity, east office"),
    ("etaHea", 1.0, "1", "Heater efficiency (heat delivered / electric power)"),
    ("TZon_wes_start", 294.15, "K", "Initial air temperature, west office"),
    ("TZon_hal_start", 294.15, "K", "Initial air temperature, core hall"),
    ("TZon_eas_start", 294.15, "K", "Initial air temperature, east office"),
    ("dtMax", 60.0, "s", "Largest internal RK4 step of the co-simulation solver"),
]

# The cooling variant: everything above plus a cooling heat pump per zone, appended after the
# winter variables (their value references stay the same). Capacities [W thermal] are sized in
# EMULATOR.md (size_cooling.py) for a Chicago July at 24 degC.
QCOO_MAX = {"wes": 1580.0, "hal": 290.0, "eas": 1320.0}
COOLING_INPUTS = INPUTS + [
    (f"conCoo_{z}", "1", 0.0, f"Cooler (heat pump) control signal 0..1, {ZONE_TEXT[z]}")
    for z in ZONES
]
COOLING_OUTPUTS = OUTPUTS[:-1]
COOLING_OUTPUTS += [("PTot", "W", "Total electric power of the three heaters and three coolers")]
COOLING_OUTPUTS += [(f"PCoo_{z}", "W", f"Cooler electric power, {ZONE_TEXT[z]}") for z in ZONES]
COOLING_LOCALS = LOCALS + [
    (f"QCoo_{z}", "W", f"Heat removed by the cooler, {ZONE_TEXT[z]}") for z in ZONES
]
COOLING_LOCALS += [("COPCoo", "1", "Cooling COP of the heat pumps at the outdoor temperature")]
COOLING_PARAMETERS = PARAMETERS + [
    (f"QCooMax_{z}", QCOO_MAX[z], "W", f"Cooling capacity (heat removed), {ZONE_TEXT[z]}")
    for z in ZONES
]
COOLING_PARAMETERS += [
    ("etaCarCoo", 0.45, "1", "Cooling COP as a fraction of the Carnot COP TEvaCoo / lift"),
    ("TEvaCoo", 283.15, "K", "Evaporating temperature of the cooling heat pumps"),
    ("dTConCoo", 10.0, "K", "Condensing temperature above the outdoor air temperature"),
    ("dTLifMinCoo", 10.0, "K", "Smallest temperature lift (caps the COP in mild weather)"),
]

# Thermal states in the order of emulator.c: per zone air, exterior wall (4), roof (3),
# slab (5), furniture, humidity; then the two partitions (2 nodes each).
STATES = []
for z in ZONES:
    STATES.append((f"{z}.TAir", "K", f"Air temperature, {ZONE_TEXT[z]}"))
    STATES += [
        (f"{z}.TWal[{i}]", "K", f"Exterior wall node {i} (1 = outside)") for i in range(1, 5)
    ]
    STATES += [(f"{z}.TRoo[{i}]", "K", f"Roof node {i} (1 = outside)") for i in range(1, 4)]
    STATES += [(f"{z}.TSla[{i}]", "K", f"Floor slab node {i} (1 = top)") for i in range(1, 6)]
    STATES.append((f"{z}.TFur", "K", f"Furniture, {ZONE_TEXT[z]}"))
    STATES.append((f"{z}.XAir", "1", f"Air humidity ratio, {ZONE_TEXT[z]}"))
for p in ("wes", "eas"):
    STATES += [
        (f"par_{p}.T[{i}]", "K", f"Partition {p}-hall node {i} (1 = {p} side)") for i in (1, 2)
    ]

VR_INPUT, VR_OUTPUT, VR_LOCAL, VR_PARAM, VR_STATE, VR_DER = 0, 100, 200, 300, 1000, 2000
UNITS = {
    "K": "<BaseUnit K='1'/>",
    "W": "<BaseUnit kg='1' m='2' s='-3'/>",
    "W/m2": "<BaseUnit kg='1' s='-3'/>",
    "m/s": "<BaseUnit m='1' s='-1'/>",
    "1": "",
    "deg": "<BaseUnit rad='1' factor='0.017453292519943295'/>",
    "s": "<BaseUnit s='1'/>",
    "m": "<BaseUnit m='1'/>",
    "m2": "<BaseUnit m='2'/>",
    "m3/s": "<BaseUnit m='3' s='-1'/>",
    "W/(m.K)": "<BaseUnit kg='1' m='1' s='-3' K='-1'/>",
    "W/(m2.K)": "<BaseUnit kg='1' s='-3' K='-1'/>",
    "J/(m2.K)": "<BaseUnit kg='1' s='-2' K='-1'/>",
    "1/h": "<BaseUnit s='-1' factor='0.0002777777777777778'/>",
    "s/(m.h)": "<BaseUnit m='-1' factor='0.0002777777777777778'/>",
    "K/s": "<BaseUnit K='1' s='-1'/>",
    "1/s": "<BaseUnit s='-1'/>",
}


def _real(name, vr, causality, variability, unit, description, start=None, initial=None, der=None):
    attrs = f'name="{escape(name)}" valueReference="{vr}" causality="{causality}"'
    attrs += f' variability="{variability}"'
    if initial:
        attrs += f' initial="{initial}"'
    attrs += f' description="{escape(description)}"'
    real = f'unit="{escape(unit)}"' if unit != "1" else ""
    if start is not None:
        real += f' start="{start!r}"'
    if der is not None:
        real += f' derivative="{der}"'
    return f"    <ScalarVariable {attrs}>\n      <Real {real.strip()}/>\n    </ScalarVariable>"


@dataclass(frozen=True)
class Variant:
    """One FMU built from ``emulator.c``: its identity and variable lists."""

    identifier: str
    guid: str
    description: str
    folder: Path
    inputs: list
    outputs: list
    locals: list
    parameters: list
    defines: tuple[str, ...] = ()


WINTER = Variant(
    MODEL_IDENTIFIER,
    GUID,
    "MPC Studio sample emulator: three-zone office building like LBNL71T (see EMULATOR.md)",
    HERE,
    INPUTS,
    OUTPUTS,
    LOCALS,
    PARAMETERS,
)
COOLING = Variant(
    COOLING_IDENTIFIER,
    COOLING_GUID,
    "MPC Studio sample emulator: three-zone office building like LBNL71T with a cooling heat "
    "pump per zone (see EMULATOR.md)",
    HERE / "cooling",
    COOLING_INPUTS,
    COOLING_OUTPUTS,
    COOLING_LOCALS,
    COOLING_PARAMETERS,
    ("WITH_COOLING",),
)
VARIANTS = (WINTER, COOLING)


def model_description(v: Variant = WINTER) -> str:
    """The XML text of the model description of variant ``v``."""
    rows, index = [], {}

    def add(name, text):
        rows.append(text)
        index[name] = len(rows)

    for i, (name, unit, start, desc) in enumerate(v.inputs):
        add(name, _real(name, VR_INPUT + i, "input", "continuous", unit, desc, start=start))
    for i, (name, unit, desc) in enumerate(v.outputs):
        add(name, _real(name, VR_OUTPUT + i, "output", "continuous", unit, desc))
    for i, (name, unit, desc) in enumerate(v.locals):
        add(
            name, _real(name, VR_LOCAL + i, "local", "continuous", unit, desc, initial="calculated")
        )
    for i, (name, start, unit, desc) in enumerate(v.parameters):
        add(
            name,
            _real(
                name, VR_PARAM + i, "parameter", "fixed", unit, desc, start=start, initial="exact"
            ),
        )
    for i, (name, unit, desc) in enumerate(STATES):
        add(
            name, _real(name, VR_STATE + i, "local", "continuous", unit, desc, initial="calculated")
        )
    for i, (name, unit, _desc) in enumerate(STATES):
        der_unit = "K/s" if unit == "K" else "1/s"
        add(
            f"der({name})",
            _real(
                f"der({name})",
                VR_DER + i,
                "local",
                "continuous",
                der_unit,
                f"Time derivative of {name} [{unit}/s]",
                initial="calculated",
                der=index[name],
            ),
        )
    unit_defs = "\n".join(
        f'    <Unit name="{escape(u)}">{b}</Unit>' if b else f'    <Unit name="{escape(u)}"/>'
        for u, b in UNITS.items()
    )
    outputs = "\n".join(f'      <Unknown index="{index[n]}"/>' for n, _, _ in v.outputs)
    ders = "\n".join(f'      <Unknown index="{index[f"der({n})"]}"/>' for n, _, _ in STATES)
    initial = [index[n] for n, _, _ in v.outputs]
    initial += [index[n] for n, _, _ in STATES] + [index[f"der({n})"] for n, _, _ in STATES]
    inits = "\n".join(f'      <Unknown index="{i}"/>' for i in sorted(initial))
    variables = "\n".join(rows)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="{v.identifier}"
  guid="{v.guid}"
  description="{v.description}"
  generationTool="MPC Studio sample_data/emulator/generate.py"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="{v.identifier}" canNotUseMemoryManagementFunctions="true">
    <SourceFiles>
      <File name="emulator.c"/>
    </SourceFiles>
  </ModelExchange>
  <CoSimulation modelIdentifier="{v.identifier}" canHandleVariableCommunicationStepSize="true"
    canNotUseMemoryManagementFunctions="true">
    <SourceFiles>
      <File name="emulator.c"/>
    </SourceFiles>
  </CoSimulation>
  <UnitDefinitions>
{unit_defs}
  </UnitDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="604800.0" stepSize="600.0"/>
  <ModelVariables>
{variables}
  </ModelVariables>
  <ModelStructure>
    <Outputs>
{outputs}
    </Outputs>
    <Derivatives>
{ders}
    </Derivatives>
    <InitialUnknowns>
{inits}
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""


def header(v: Variant = WINTER) -> str:
    """The C header of variant ``v`` with value references, parameter indices and defaults."""
    lines = [
        "/* Generated by generate.py: do not edit. */",
        "#ifndef EMULATOR_VARS_H",
        "#define EMULATOR_VARS_H",
        *(f"#define {name} 1" for name in v.defines),
        f'#define MODEL_GUID "{v.guid}"',
        f"#define NU {len(v.inputs)}",
        f"#define NY {len(v.outputs)}",
        f"#define NL {len(v.locals)}",
        f"#define NP {len(v.parameters)}",
        f"#define NX {len(STATES)}",
        f"#define VR_INPUT {VR_INPUT}",
        f"#define VR_OUTPUT {VR_OUTPUT}",
        f"#define VR_LOCAL {VR_LOCAL}",
        f"#define VR_PARAM {VR_PARAM}",
        f"#define VR_STATE {VR_STATE}",
        f"#define VR_DER {VR_DER}",
        "enum {",
    ]
    lines += [f"    U_{name}," for name, *_ in v.inputs]
    lines += ["};", "enum {"]
    lines += [f"    P_{name}," for name, *_ in v.parameters]
    lines += ["};", "static const double P_DEFAULT[NP] = {"]
    lines += [f"    {start!r}, /* {name} [{unit}] */" for name, start, unit, _ in v.parameters]
    lines += ["};", "static const double U_DEFAULT[NU] = {"]
    lines += [f"    {start!r}, /* {name} */" for name, _, start, _ in v.inputs]
    lines += ["};", "#endif", ""]
    return "\n".join(lines)


def main() -> None:
    for v in VARIANTS:
        v.folder.mkdir(exist_ok=True)
        (v.folder / "modelDescription.xml").write_text(model_description(v), encoding="utf-8")
        (v.folder / "emulator_vars.h").write_text(header(v), encoding="utf-8")


if __name__ == "__main__":
    main()
