"""FMI 3.0: a first-order lag FMU (built here with gcc against fmpy's FMI 3.0 headers),
inspected and simulated by co-simulation and by model exchange, against the closed form."""

from __future__ import annotations

import shutil
import zipfile

import numpy as np
import pandas as pd
import pytest
from systems_helpers import compile_test_fmu

from core.errors import FMUArchiveError
from core.systems import FMUSystem, inspect_fmu

LAG3_C = r"""
#include <math.h>
#include <stdlib.h>
#include "fmi3Functions.h"
/* x' = (u - x) / tau; co-simulation steps with the exact solution for u held. */
typedef struct { double t, u, x, tau; } Lag;
#define L ((Lag *)c)
static Lag *make(void) { Lag *s = calloc(1, sizeof(Lag)); s->tau = 100.0; return s; }
const char *fmi3GetVersion(void) { return fmi3Version; }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n,
                               const fmi3String cat[]) { return fmi3OK; }
fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String res,
    fmi3Boolean vis, fmi3Boolean log, fmi3InstanceEnvironment env, fmi3LogMessageCallback cb) {
    return make();
}
fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String res,
    fmi3Boolean vis, fmi3Boolean log, fmi3Boolean evm, fmi3Boolean early,
    const fmi3ValueReference req[], size_t nreq, fmi3InstanceEnvironment env,
    fmi3LogMessageCallback cb, fmi3IntermediateUpdateCallback upd) { return make(); }
void fmi3FreeInstance(fmi3Instance c) { free(c); }
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean td, fmi3Float64 tol,
    fmi3Float64 t0, fmi3Boolean sd, fmi3Float64 stop) { L->t = t0; return fmi3OK; }
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3EnterEventMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          fmi3Float64 v[], size_t nv) {
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
            case 0: v[i] = L->t; break;
            case 1: v[i] = L->u; break;
            case 2: v[i] = L->x; break;
            case 3: v[i] = (L->u - L->x) / L->tau; break;
            case 4: v[i] = L->tau; break;
            default: return fmi3Error;
        }
    }
    return fmi3OK;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          const fmi3Float64 v[], size_t nv) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 1) L->u = v[i]; else if (vr[i] == 2) L->x = v[i];
        else if (vr[i] == 4) L->tau = v[i]; else return fmi3Error;
    }
    return fmi3OK;
}
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *upd, fmi3Boolean *term,
    fmi3Boolean *nom, fmi3Boolean *val, fmi3Boolean *defined, fmi3Float64 *next) {
    *upd = *term = *nom = *val = *defined = fmi3False; *next = 0.0; return fmi3OK;
}
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean nsp, fmi3Boolean *ev,
                                       fmi3Boolean *term) { *ev = *term = fmi3False; return fmi3OK; }
fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t) { L->t = t; return fmi3OK; }
fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n) { L->x = x[0]; return fmi3OK; }
fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) { x[0] = L->x; return fmi3OK; }
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 dx[], size_t n) {
    dx[0] = (L->u - L->x) / L->tau; return fmi3OK;
}
fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 z[], size_t n) { return fmi3OK; }
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) { x[0] = 1.0; return fmi3OK; }
fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean nsp,
    fmi3Boolean *ev, fmi3Boolean *term, fmi3Boolean *early, fmi3Float64 *last) {
    L->x = L->u + (L->x - L->u) * exp(-h / L->tau); L->t = t + h;
    *ev = *term = *early = fmi3False; *last = L->t; return fmi3OK;
}
"""

LAG3_XML = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Lag3" instantiationToken="{lag3}"
  description="first-order lag" generationTool="tests/systems">
  <ModelExchange modelIdentifier="Lag3"/>
  <CoSimulation modelIdentifier="Lag3"/>
  <UnitDefinitions><Unit name="s"><BaseUnit s="1"/></Unit></UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="600" stepSize="60"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="u" valueReference="1" causality="input" variability="continuous" start="0"
      description="input"/>
    <Float64 name="x" valueReference="2" causality="output" variability="continuous"
      initial="exact" start="0" description="lagged input"/>
    <Float64 name="der(x)" valueReference="3" causality="local" variability="continuous"
      derivative="2"/>
    <Float64 name="tau" valueReference="4" causality="parameter" variability="fixed" start="100"
      unit="s" description="time constant"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2"/>
    <ContinuousStateDerivative valueReference="3"/>
    <InitialUnknown valueReference="3"/>
  </ModelStructure>
</fmiModelDescription>
"""

START = pd.Timestamp("2024-03-01 00:00", tz="UTC")
TAU = 120.0  # [s] set as (2, "min") to check the unit conversion of parameters


@pytest.fixture(scope="module")
def lag3_fmu(tmp_path_factory):
    if not shutil.which("gcc"):
        pytest.fail("gcc is needed to build the FMI 3.0 test FMU")
    return compile_test_fmu(tmp_path_factory.mktemp("lag3"), "Lag3", LAG3_XML, LAG3_C, fmi=3)


def closed_form(t: np.ndarray, x0: float, changes: list[tuple[float, float]]) -> np.ndarray:
    """x(t) of x' = (u - x) / TAU with u piecewise constant: ``changes`` = [(t_k, u_k)]."""
    out = []
    for ti in t:
        x = x0
        for k, (tk, uk) in enumerate(changes):
            if ti <= tk:
                break
            t_next = changes[k + 1][0] if k + 1 < len(changes) else np.inf
            x = uk + (x - uk) * np.exp(-(min(ti, t_next) - tk) / TAU)
        out.append(x)
    return np.array(out)


def test_inspect_fmi3(lag3_fmu):
    info = inspect_fmu(lag3_fmu)
    assert info.fmi_version == "3.0"
    assert info.model_exchange and info.co_simulation
    assert info.inputs == ["u"] and info.outputs == ["x"] and info.parameters == ["tau"]
    assert info.default_experiment["step"] == 60.0
    tau = info.variables.set_index("name").loc["tau"]
    assert (tau["type"], tau["unit"], tau["start"]) == ("Float64", "s", 100.0)
    assert info.platforms == ("x86_64-linux",)


@pytest.mark.parametrize("interface, atol", [("cs", 1e-12), ("me", 2e-6)])
def test_fmi3_simulation_matches_the_closed_form(lag3_fmu, interface, atol):
    """Co-simulation steps with the exact solution, so it matches to rounding (1e-12); model
    exchange integrates with CVode at rtol 1e-8, well within 2e-6 for values of order 1."""
    controls = pd.DataFrame({"u": [1.0, -2.0]}, index=[START, START + pd.Timedelta("300s")])
    with FMUSystem(
        lag3_fmu, interface=interface, epoch=START, parameters={"tau": (2, "min")}, rtol=1e-8
    ) as lag:
        assert lag.interface == interface and lag.fmi == 3
        out = lag.simulate(START, START + pd.Timedelta("600s"), None, controls, step=60,
                           x_init={"x": 0.5})  # fmt: skip
    assert list(out.columns) == ["x"] and len(out) == 11
    t = (out.index - START).total_seconds().to_numpy()
    expected = closed_form(t, 0.5, [(0.0, 1.0), (300.0, -2.0)])
    np.testing.assert_allclose(out["x"].to_numpy(), expected, rtol=0, atol=atol)


def test_fmi3_stepping_equals_one_run(lag3_fmu):
    controls = pd.DataFrame({"u": [1.0, 3.0]}, index=[START, START + pd.Timedelta("240s")])
    end = START + pd.Timedelta("600s")
    with FMUSystem(lag3_fmu, epoch=START, step=60, parameters={"tau": TAU}) as lag:
        whole = lag.simulate(START, end, None, controls, step=60)
        lag.reset(START)
        parts = [lag.advance(START + pd.Timedelta(seconds=s), None, controls) for s in (120, 600)]
    pd.testing.assert_frame_equal(pd.concat(parts), whole, check_freq=False)
    t = (whole.index - START).total_seconds().to_numpy()
    np.testing.assert_allclose(
        whole["x"], closed_form(t, 0.0, [(0.0, 1.0), (240.0, 3.0)]), atol=1e-12
    )


def test_fmi3_without_a_binary_names_the_fmi3_platform_folder(lag3_fmu, tmp_path):
    """FMI 3.0 binaries live under ``binaries/x86_64-linux`` (FMI 2.0: ``linux64``)."""
    moved = tmp_path / "lag3_fmi2_folder.fmu"
    with zipfile.ZipFile(lag3_fmu) as src, zipfile.ZipFile(moved, "w") as dst:
        for info in src.infolist():
            name = info.filename.replace("binaries/x86_64-linux/", "binaries/linux64/")
            dst.writestr(name, src.read(info.filename))
    with pytest.raises(FMUArchiveError, match=r"binaries/x86_64-linux/Lag3\.so.*found linux64"):
        FMUSystem(moved)
