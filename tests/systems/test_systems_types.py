"""Every scalar type as input and output, with checked conversions; discrete inputs set in
event mode in model exchange; strings listed, never wired, never in the way. Each FMU is
built here from C and run by FMUSystem and by fmpy on the same inputs."""

from __future__ import annotations

import shutil

import numpy as np
import pandas as pd
import pytest
from fmpy import simulate_fmu
from systems_helpers import compile_test_fmu

from core.errors import DataError, FMUError
from core.systems import FMUSystem, inspect_fmu

START = pd.Timestamp("2024-01-01", tz="UTC")


@pytest.fixture(scope="module")
def build(tmp_path_factory):
    if not shutil.which("gcc"):
        pytest.fail("gcc is needed to build the test FMUs")

    def make(model_id, xml, c_source, fmi=2):
        return compile_test_fmu(tmp_path_factory.mktemp(model_id), model_id, xml, c_source, fmi)

    return make


def held(changes: list[tuple[float, float]], t: np.ndarray) -> np.ndarray:
    """Value at ``t`` of a signal that takes ``v_k`` from ``t_k`` on: ``changes`` [(t_k, v_k)]."""
    times = np.array([c[0] for c in changes])
    values = np.array([c[1] for c in changes], dtype=float)
    return values[np.searchsorted(times, t, side="right") - 1]


def integral(changes: list[tuple[float, float]], t: np.ndarray) -> np.ndarray:
    """Integral from 0 to ``t`` of the held signal (exact)."""
    out = np.zeros_like(t)
    for k, (tk, vk) in enumerate(changes):
        t_next = changes[k + 1][0] if k + 1 < len(changes) else np.inf
        out += vk * np.clip(np.minimum(t, t_next) - tk, 0, None)
    return out


def controls_frame(signals: dict[str, list[tuple[float, float]]]) -> pd.DataFrame:
    times = sorted({tk for changes in signals.values() for tk, _ in changes})
    index = START + pd.to_timedelta(times, unit="s")
    return pd.DataFrame(
        {name: held(changes, np.array(times)) for name, changes in signals.items()}, index=index
    )


def fmpy_inputs(signals: dict, dtypes: dict, stop: float) -> np.ndarray:
    """fmpy's structured input array for held signals (a repeated time at each change)."""
    times = sorted({tk for changes in signals.values() for tk, _ in changes})
    rows = []
    for k, tk in enumerate(times):
        if k:
            rows.append((tk, {n: held(c, np.array([times[k - 1]]))[0] for n, c in signals.items()}))
        rows.append((tk, {n: held(c, np.array([tk]))[0] for n, c in signals.items()}))
    rows.append((stop, {n: held(c, np.array([stop]))[0] for n, c in signals.items()}))
    arr = np.zeros(len(rows), dtype=[("time", np.float64)] + [(n, dtypes[n]) for n in signals])
    for i, (tk, values) in enumerate(rows):
        arr["time"][i] = tk
        for n, v in values.items():
            arr[n][i] = v
    return arr


# ---------------------------------------------------------------------------- FMI 2.0

FT2_C = r"""
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"
/* Feedthrough of an Integer, a Boolean, an Enumeration and a discrete Real input; x' = ud.
   Like tools that check modes, it refuses a discrete input set in continuous-time mode. */
typedef struct { double t, ud, x; int ui, ub, ue, mode; } F;  /* mode 2: continuous time */
#define S ((F *)c)
fmi2Component fmi2Instantiate(fmi2String n, fmi2Type t, fmi2String g, fmi2String r,
                              const fmi2CallbackFunctions *cb, fmi2Boolean v, fmi2Boolean l) {
    F *s = calloc(1, sizeof(F)); s->ue = 1; return s;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean a, fmi2Real b, fmi2Real t0,
                               fmi2Boolean d, fmi2Real e) { S->t = t0; return fmi2OK; }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real x[]) {
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
            case 4: case 14: x[i] = S->ud; break; case 15: x[i] = S->x; break;
            case 17: x[i] = S->ud; break; default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real x[]) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 4) { if (S->mode == 2) return fmi2Error; S->ud = x[i]; }
        else if (vr[i] == 15) S->x = x[i]; else return fmi2Error;
    }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer x[]) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 1 || vr[i] == 11) x[i] = S->ui; else if (vr[i] == 3 || vr[i] == 13) x[i] = S->ue;
        else return fmi2Error;
    }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer x[]) {
    for (size_t i = 0; i < n; i++) {
        if (S->mode == 2) return fmi2Error;
        if (vr[i] == 1) S->ui = x[i]; else if (vr[i] == 3) S->ue = x[i]; else return fmi2Error;
    }
    return fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean x[]) {
    for (size_t i = 0; i < n; i++) { if (vr[i] != 2 && vr[i] != 12) return fmi2Error; x[i] = S->ub; }
    return fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean x[]) {
    for (size_t i = 0; i < n; i++) { if (vr[i] != 2 || S->mode == 2) return fmi2Error; S->ub = x[i]; }
    return fmi2OK;
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String x[]) {
    for (size_t i = 0; i < n; i++) { if (vr[i] != 16) return fmi2Error; x[i] = "a label"; }
    return fmi2OK;
}
fmi2Status fmi2EnterEventMode(fmi2Component c) { S->mode = 1; return fmi2OK; }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) { memset(info, 0, sizeof *info); return fmi2OK; }
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { S->mode = 2; return fmi2OK; }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean a, fmi2Boolean *e,
                                       fmi2Boolean *t) { *e = fmi2False; *t = fmi2False; return fmi2OK; }
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { S->t = t; return fmi2OK; }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) { S->x = x[0]; return fmi2OK; }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) { x[0] = S->x; return fmi2OK; }
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) { dx[0] = S->ud; return fmi2OK; }
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) { return fmi2OK; }
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) { x[0] = 1.0; return fmi2OK; }
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean nsp) {
    S->x += S->ud * h; S->t = t + h; return fmi2OK;
}
"""

FT2_XML = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Feed2" guid="{feed2}" numberOfEventIndicators="0"
  generationTool="tests/systems">
  <ModelExchange modelIdentifier="Feed2"/>
  <CoSimulation modelIdentifier="Feed2"/>
  <TypeDefinitions>
    <SimpleType name="Mode"><Enumeration><Item name="off" value="1"/><Item name="on" value="2"/>
      <Item name="boost" value="3"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="ui" valueReference="1" causality="input" variability="discrete">
      <Integer start="0"/></ScalarVariable>
    <ScalarVariable name="ub" valueReference="2" causality="input" variability="discrete">
      <Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="ue" valueReference="3" causality="input" variability="discrete">
      <Enumeration declaredType="Mode" start="1"/></ScalarVariable>
    <ScalarVariable name="ud" valueReference="4" causality="input" variability="discrete">
      <Real start="0"/></ScalarVariable>
    <ScalarVariable name="yi" valueReference="11" causality="output" variability="discrete">
      <Integer/></ScalarVariable>
    <ScalarVariable name="yb" valueReference="12" causality="output" variability="discrete">
      <Boolean/></ScalarVariable>
    <ScalarVariable name="ye" valueReference="13" causality="output" variability="discrete">
      <Enumeration declaredType="Mode"/></ScalarVariable>
    <ScalarVariable name="yd" valueReference="14" causality="output" variability="discrete">
      <Real/></ScalarVariable>
    <ScalarVariable name="x" valueReference="15" causality="output" variability="continuous"
      initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="16" causality="output" variability="discrete">
      <String/></ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="17" causality="local" variability="continuous">
      <Real derivative="9"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="5"/><Unknown index="6"/><Unknown index="7"/><Unknown index="8"/>
      <Unknown index="9"/><Unknown index="10"/></Outputs>
    <Derivatives><Unknown index="11"/></Derivatives>
  </ModelStructure>
</fmiModelDescription>
"""

SIGNALS2 = {
    "ui": [(0.0, 3), (0.3, -7), (0.6, 2**31 - 1)],
    "ub": [(0.0, 1), (0.3, 0), (0.6, 1)],
    "ue": [(0.0, 1), (0.3, 3), (0.6, 2)],
    "ud": [(0.0, 1.5), (0.3, -2.0), (0.6, 0.25)],
}
DTYPES2 = {"ui": np.int32, "ub": np.bool_, "ue": np.int32, "ud": np.float64}


@pytest.fixture(scope="module")
def feed2(build):
    return build("Feed2", FT2_XML, FT2_C)


def test_fmi2_types_are_listed_and_only_wireable_ones_offered(feed2):
    info = inspect_fmu(feed2)
    assert info.wireable_inputs == ["ui", "ub", "ue", "ud"]
    assert info.wireable_outputs == ["yi", "yb", "ye", "yd", "x"]  # no String
    assert "label" in info.outputs


@pytest.mark.parametrize("interface", ["cs", "me"])
def test_fmi2_integer_boolean_enumeration_and_discrete_real(feed2, interface):
    """Outputs after step k equal the inputs held over step k, exactly, for every type;
    x integrates the discrete Real exactly (a held value: ME to CVode's rtol, CS exact).
    In ME the FMU refuses discrete inputs outside event mode, so this passes only when they
    are set there. fmpy, given the same held signals, gives the same outputs."""
    step, stop = 0.1, 1.0
    with FMUSystem(feed2, interface=interface, epoch=START, step=step, rtol=1e-9) as s:
        out = s.simulate(START, START + pd.Timedelta(seconds=stop), None,
                         controls_frame(SIGNALS2), step=step)  # fmt: skip
    assert list(out.columns) == ["yi", "yb", "ye", "yd", "x"]
    t = np.round((out.index - START).total_seconds().to_numpy(), 9)
    t_set = np.maximum(t - step, 0.0)  # the input held over the step that ended at t
    for name, y in (("ui", "yi"), ("ub", "yb"), ("ue", "ye"), ("ud", "yd")):
        expected = held(SIGNALS2[name], t_set + 1e-9)
        expected[0] = held(SIGNALS2[name], np.array([0.0]))[0]
        np.testing.assert_array_equal(out[y].to_numpy(), expected, err_msg=y)
    np.testing.assert_allclose(out["x"].to_numpy(), integral(SIGNALS2["ud"], t), atol=1e-7)
    ref = simulate_fmu(
        str(feed2), stop_time=stop, output_interval=step, relative_tolerance=1e-9,
        fmi_type="ModelExchange" if interface == "me" else "CoSimulation",
        input=fmpy_inputs(SIGNALS2, DTYPES2, stop), output=["yi", "yb", "ye", "x"],
        **({"record_events": False} if interface == "me" else {}),
    )  # fmt: skip
    ref_t = np.round(ref["time"], 9)
    both = np.isin(t, ref_t)
    assert both.sum() >= 10
    # at an input change fmpy ME records after the event (the new input already fed
    # through); FMUSystem's row is the end of the step before it, as in co-simulation
    steady = ~np.isin(t, [0.3, 0.6]) if interface == "me" else np.ones(len(t), bool)
    np.testing.assert_array_equal(
        out["yi"].to_numpy()[both & steady], ref["yi"][np.isin(ref_t, t[steady])]
    )
    np.testing.assert_allclose(out["x"].to_numpy()[both], ref["x"][np.isin(ref_t, t)], atol=1e-7)


@pytest.mark.parametrize(
    "column, value, expected",
    [
        ("ui", 2.5, "a whole number from -2147483648 to 2147483647 (Integer)"),
        ("ui", 2.0**31, "a whole number from -2147483648 to 2147483647"),
        ("ub", 2.0, "0 or 1"),
        ("ud", np.inf, "a finite number"),
    ],
)
def test_fmi2_conversions_are_checked(feed2, column, value, expected):
    signals = {k: list(v) for k, v in SIGNALS2.items()}
    signals[column] = [(0.0, signals[column][0][1]), (0.3, value)]
    with FMUSystem(feed2, epoch=START, step=0.1) as s, pytest.raises(DataError) as err:
        s.simulate(START, START + pd.Timedelta(seconds=1), None, controls_frame(signals), 0.1)
    text = str(err.value)
    assert f"input {column!r}" in text and "00:00:00.300000" in text and expected in text


def test_a_string_output_is_refused_with_a_sentence_and_never_blocks(feed2):
    with pytest.raises(FMUError, match="output 'label' has type String, which is listed but"):
        FMUSystem(feed2, outputs=["label", "yi"])
    with FMUSystem(feed2, epoch=START, step=0.1, missing_inputs="start") as s:
        out = s.simulate(START, START + pd.Timedelta(seconds=0.2), step=0.1)
    assert "label" not in out.columns and (out["ye"] == 1).all()


# ---------------------------------------------------------------------------- FMI 3.0

TYPES3 = [
    ("Float32", "f32", 1.5, 2.0**127, np.float32),  # both exact in float32
    ("Int8", "i8", -128, 127, np.int8),
    ("UInt8", "u8", 0, 255, np.uint8),
    ("Int16", "i16", -32768, 32767, np.int16),
    ("UInt16", "u16", 7, 65535, np.uint16),
    ("Int32", "i32", 3, -(2**31), np.int32),
    ("UInt32", "u32", 1, 2**32 - 1, np.uint32),
    ("Int64", "i64", -(2**53), 2**53, np.int64),
    ("UInt64", "u64", 5, 2**53, np.uint64),
    ("Boolean", "b", 1, 0, np.bool_),
    ("Enumeration", "e", 2, 3, np.int64),
]
_CTYPE = {"Enumeration": "fmi3Int64"}


def _ft3_source() -> str:
    """C source: one stored value per type, input vr k, output vr 100 + k."""
    fields = "".join(f"    {_CTYPE.get(k, 'fmi3' + k)} {s};\n" for k, s, *_ in TYPES3)
    funcs = []
    for i, (kind, short, *_r) in enumerate(TYPES3, start=1):
        if kind == "Enumeration":
            continue
        ct = "fmi3" + kind
        body = [f"if (vr[i] == {i} || vr[i] == {100 + i}) v[i] = S->{short};"]
        if kind == "Int64":
            body.append(f"else if (vr[i] == {len(TYPES3)} || vr[i] == {100 + len(TYPES3)}) "
                        "v[i] = S->e;")  # fmt: skip
        get = (f"fmi3Status fmi3Get{kind}(fmi3Instance c, const fmi3ValueReference vr[], "
               f"size_t n, {ct} v[], size_t nv) {{\n    for (size_t i = 0; i < n; i++) {{ "
               f"{' '.join(body)} else return fmi3Error; }}\n    return fmi3OK;\n}}\n")  # fmt: skip
        sbody = [f"if (vr[i] == {i}) S->{short} = v[i];"]
        if kind == "Int64":
            sbody.append(f"else if (vr[i] == {len(TYPES3)}) S->e = v[i];")
        put = (f"fmi3Status fmi3Set{kind}(fmi3Instance c, const fmi3ValueReference vr[], "
               f"size_t n, const {ct} v[], size_t nv) {{\n    for (size_t i = 0; i < n; i++) {{ "
               f"{' '.join(sbody)} else return fmi3Error; }}\n    return fmi3OK;\n}}\n")  # fmt: skip
        funcs += [get, put]
    return (
        '#include <stdlib.h>\n#include "fmi3Functions.h"\n'
        f"typedef struct {{\n{fields}    double t;\n}} F;\n#define S ((F *)c)\n"
        r"""
fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String res,
    fmi3Boolean vis, fmi3Boolean log, fmi3Boolean evm, fmi3Boolean early,
    const fmi3ValueReference req[], size_t nreq, fmi3InstanceEnvironment env,
    fmi3LogMessageCallback cb, fmi3IntermediateUpdateCallback upd) {
    F *s = calloc(1, sizeof(F)); s->e = 1; return s;
}
void fmi3FreeInstance(fmi3Instance c) { free(c); }
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean td, fmi3Float64 tol,
    fmi3Float64 t0, fmi3Boolean sd, fmi3Float64 stop) { S->t = t0; return fmi3OK; }
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                         fmi3String v[], size_t nv) { for (size_t i = 0; i < n; i++) v[i] = "x"; return fmi3OK; }
fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean nsp,
    fmi3Boolean *ev, fmi3Boolean *term, fmi3Boolean *early, fmi3Float64 *last) {
    S->t = t + h; *ev = *term = *early = fmi3False; *last = S->t; return fmi3OK;
}
"""
        + "".join(funcs)
    )


def _ft3_xml() -> str:
    ins, outs, structure = [], [], []
    for i, (kind, short, start, _v, _d) in enumerate(TYPES3, start=1):
        extra = ' declaredType="Mode"' if kind == "Enumeration" else ""
        s0 = "true" if kind == "Boolean" and start else ("false" if kind == "Boolean" else start)
        ins.append(f'    <{kind} name="{short}" valueReference="{i}" causality="input" '
                   f'variability="discrete" start="{s0}"{extra}/>')  # fmt: skip
        outs.append(f'    <{kind} name="y_{short}" valueReference="{100 + i}" causality="output" '
                    f'variability="discrete"{extra}/>')  # fmt: skip
        structure.append(f'    <Output valueReference="{100 + i}"/>')
    variables = "\n".join(ins + outs)
    outputs = "\n".join(structure)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Feed3" instantiationToken="{{feed3}}"
  generationTool="tests/systems">
  <CoSimulation modelIdentifier="Feed3"/>
  <TypeDefinitions>
    <EnumerationType name="Mode"><Item name="a" value="1"/><Item name="b" value="2"/>
      <Item name="c" value="3"/></EnumerationType>
  </TypeDefinitions>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
{variables}
    <String name="label" valueReference="200" causality="output" variability="discrete"/>
  </ModelVariables>
  <ModelStructure>
{outputs}
    <Output valueReference="200"/>
  </ModelStructure>
</fmiModelDescription>
"""


@pytest.fixture(scope="module")
def feed3(build):
    return build("Feed3", _ft3_xml(), _ft3_source(), fmi=3)


def test_fmi3_every_numeric_type_round_trips(feed3):
    """Each type's input, set from a float64 column, comes back unchanged from its output
    (extreme values of every range; Int64/UInt64 up to 2**53, the float64 limit), as with
    fmpy given the same typed signals; the String output is listed, not recorded."""
    info = inspect_fmu(feed3)
    assert info.wireable_inputs == [s for _, s, *_ in TYPES3]
    assert "label" in info.outputs and "label" not in info.wireable_outputs
    signals = {short: [(0.0, a), (0.5, b)] for _, short, a, b, _ in TYPES3}
    with FMUSystem(feed3, epoch=START, step=0.25) as s:
        out = s.simulate(START, START + pd.Timedelta(seconds=1), None, controls_frame(signals),
                         step=0.25)  # fmt: skip
    ref = simulate_fmu(
        str(feed3), stop_time=1.0, output_interval=0.25, fmi_type="CoSimulation",
        input=fmpy_inputs(signals, {s: d for _, s, _, _, d in TYPES3}, 1.0),
        output=[f"y_{s}" for _, s, *_ in TYPES3],
    )  # fmt: skip
    t = np.round((out.index - START).total_seconds().to_numpy(), 9)
    for kind, short, a, b, _ in TYPES3:
        expected = np.where(t <= 0.5, float(a), float(b))
        np.testing.assert_array_equal(out[f"y_{short}"].to_numpy(), expected, err_msg=kind)
        np.testing.assert_array_equal(
            out[f"y_{short}"].to_numpy(), ref[f"y_{short}"].astype(float), err_msg=kind
        )
    assert out["y_i32"].iloc[1] == 3.0  # the issue's case: an Int32 input of 3 gives 3


@pytest.mark.parametrize(
    "short, value, expected",
    [
        ("i8", 128, "a whole number from -128 to 127 (Int8)"),
        ("u8", -1, "a whole number from 0 to 255 (UInt8)"),
        ("u64", 2.0**60, "a whole number from 0 to 9007199254740992 (UInt64)"),
        ("f32", 1e39, "a value within"),
        ("b", 0.5, "0 or 1"),
    ],
)
def test_fmi3_out_of_range_inputs_are_data_errors(feed3, short, value, expected):
    signals = {s: [(0.0, a)] for _, s, a, _, _ in TYPES3}
    signals[short] = [(0.0, signals[short][0][1]), (0.5, value)]
    with FMUSystem(feed3, epoch=START, step=0.25) as s, pytest.raises(DataError) as err:
        s.simulate(START, START + pd.Timedelta(seconds=1), None, controls_frame(signals), 0.25)
    assert f"input {short!r}" in str(err.value) and expected in str(err.value)
    assert "00:00:00.500000" in str(err.value)
