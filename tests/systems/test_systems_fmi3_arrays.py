"""FMI 3.0 arrays (a state-space model with array states, inputs and outputs) wired element
by element, against the exact solution and fmpy; FMUs with clocks refused with a sentence."""

from __future__ import annotations

import shutil

import numpy as np
import pandas as pd
import pytest
from fmpy import simulate_fmu
from scipy.linalg import expm
from systems_helpers import compile_test_fmu

from core.errors import DataError, FMUError
from core.systems import FMUSystem, check_runnable, inspect_fmu

START = pd.Timestamp("2024-01-01", tz="UTC")
A = np.array([[-1.0, 0.5, 0.0], [0.0, -2.0, 1.0], [0.0, 0.0, -0.5]])
B = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
X0 = np.array([1.0, 0.0, -1.0])

SS_C = r"""
#include <stdlib.h>
#include <string.h>
#include "fmi3Functions.h"
/* x' = A x + B u (3 states, 2 inputs), y = 2 x; x, u, y are arrays. */
static const double A[3][3] = {{-1, 0.5, 0}, {0, -2, 1}, {0, 0, -0.5}};
static const double B[3][2] = {{1, 0}, {0, 1}, {1, 1}};
typedef struct { double t, x[3], u[2]; } SS;
#define S ((SS *)c)
static void der(SS *s, double *dx) {
    for (int i = 0; i < 3; i++) {
        dx[i] = B[i][0] * s->u[0] + B[i][1] * s->u[1];
        for (int j = 0; j < 3; j++) dx[i] += A[i][j] * s->x[j];
    }
}
fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String res,
    fmi3Boolean vis, fmi3Boolean log, fmi3InstanceEnvironment env, fmi3LogMessageCallback cb) {
    SS *s = calloc(1, sizeof(SS)); s->x[0] = 1; s->x[2] = -1; return s;
}
void fmi3FreeInstance(fmi3Instance c) { free(c); }
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean td, fmi3Float64 tol,
    fmi3Float64 t0, fmi3Boolean sd, fmi3Float64 stop) { S->t = t0; return fmi3OK; }
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3EnterEventMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          fmi3Float64 v[], size_t nv) {
    size_t k = 0; double dx[3];
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
            case 0: v[k++] = S->t; break;
            case 1: for (int j = 0; j < 3; j++) v[k++] = S->x[j]; break;
            case 2: der(S, dx); for (int j = 0; j < 3; j++) v[k++] = dx[j]; break;
            case 3: for (int j = 0; j < 2; j++) v[k++] = S->u[j]; break;
            case 4: for (int j = 0; j < 3; j++) v[k++] = 2 * S->x[j]; break;
            default: return fmi3Error;
        }
    }
    return k == nv ? fmi3OK : fmi3Error;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          const fmi3Float64 v[], size_t nv) {
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 1) for (int j = 0; j < 3; j++) S->x[j] = v[k++];
        else if (vr[i] == 3) for (int j = 0; j < 2; j++) S->u[j] = v[k++];
        else return fmi3Error;
    }
    return k == nv ? fmi3OK : fmi3Error;
}
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *upd, fmi3Boolean *term,
    fmi3Boolean *nom, fmi3Boolean *val, fmi3Boolean *defined, fmi3Float64 *next) {
    *upd = *term = *nom = *val = *defined = fmi3False; *next = 0.0; return fmi3OK;
}
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean nsp, fmi3Boolean *ev,
                                       fmi3Boolean *term) { *ev = *term = fmi3False; return fmi3OK; }
fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t) { S->t = t; return fmi3OK; }
fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n) { memcpy(S->x, x, 3 * sizeof(double)); return fmi3OK; }
fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) { memcpy(x, S->x, 3 * sizeof(double)); return fmi3OK; }
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 dx[], size_t n) { der(S, dx); return fmi3OK; }
fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 z[], size_t n) { return fmi3OK; }
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) { for (size_t i = 0; i < n; i++) x[i] = 1.0; return fmi3OK; }
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) { *n = 3; return fmi3OK; }
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) { *n = 0; return fmi3OK; }
"""

SS_XML = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="StateSpace" instantiationToken="{ss}"
  generationTool="tests/systems">
  <ModelExchange modelIdentifier="StateSpace"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="1" causality="output" variability="continuous"
      initial="exact" start="1 0 -1"><Dimension start="3"/></Float64>
    <Float64 name="der(x)" valueReference="2" causality="local" variability="continuous"
      derivative="1"><Dimension start="3"/></Float64>
    <Float64 name="u" valueReference="3" causality="input" variability="continuous"
      start="0 0"><Dimension start="2"/></Float64>
    <Float64 name="y" valueReference="4" causality="output" variability="continuous">
      <Dimension start="3"/></Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="4"/>
    <ContinuousStateDerivative valueReference="2"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="4"/>
  </ModelStructure>
</fmiModelDescription>
"""


@pytest.fixture(scope="module")
def build(tmp_path_factory):
    if not shutil.which("gcc"):
        pytest.fail("gcc is needed to build the test FMUs")

    def make(model_id, xml, c_source, fmi=3):
        return compile_test_fmu(tmp_path_factory.mktemp(model_id), model_id, xml, c_source, fmi)

    return make


@pytest.fixture(scope="module")
def ss_fmu(build):
    return build("StateSpace", SS_XML, SS_C)


def exact(t_grid: np.ndarray, u_rows: np.ndarray) -> np.ndarray:
    """x at the grid points with u held over each step: the zero-order-hold discretisation
    through the matrix exponential of the augmented system [[A, B], [0, 0]]."""
    h = t_grid[1] - t_grid[0]
    M = np.zeros((5, 5))
    M[:3, :3], M[:3, 3:] = A, B
    E = expm(M * h)
    Ad, Bd = E[:3, :3], E[:3, 3:]
    xs = [X0]
    for k in range(len(t_grid) - 1):
        xs.append(Ad @ xs[-1] + Bd @ u_rows[k])
    return np.array(xs)


def test_inspect_shows_array_dimensions_and_the_true_state_count(ss_fmu):
    info = inspect_fmu(ss_fmu)
    dims = info.variables.set_index("name")["dimensions"]
    assert (dims["x"], dims["u"], dims["y"], dims["time"]) == ("3", "2", "3", "")
    assert info.number_of_states == 3  # one derivative variable, three elements
    assert info.shapes == {"x": (3,), "der(x)": (3,), "u": (2,), "y": (3,)}
    assert info.wireable_inputs == ["u[1]", "u[2]"]
    assert info.wireable_outputs == ["x[1]", "x[2]", "x[3]", "y[1]", "y[2]", "y[3]"]
    check_runnable(info)


def test_array_state_space_element_wise_against_expm_and_fmpy(ss_fmu):
    """Inputs ``u[1]``, ``u[2]`` from columns (the whole array set at once), outputs
    ``y[i]`` = 2 x_i: equal to the exact ZOH solution to 1e-6 (CVode at rtol 1e-9, values of
    order 1) and, without input, to fmpy's model exchange of the same FMU."""
    step, stop = 0.1, 3.0
    times = [0.0, 1.0, 2.0]
    u = pd.DataFrame({"u[1]": [1.0, -0.5, 0.0], "u[2]": [0.0, 2.0, 1.0]},
                     index=START + pd.to_timedelta(times, unit="s"))  # fmt: skip
    with FMUSystem(ss_fmu, epoch=START, step=step, rtol=1e-9) as ss:
        out = ss.simulate(START, START + pd.Timedelta(seconds=stop), None, u, step=step)
        free = ss.simulate(START, START + pd.Timedelta(seconds=stop), None,
                           u * 0.0, step=step)  # fmt: skip
    assert list(out.columns) == ["x[1]", "x[2]", "x[3]", "y[1]", "y[2]", "y[3]"]
    t = (out.index - START).total_seconds().to_numpy()
    rows = u.reindex(START + pd.to_timedelta(t, unit="s"), method="ffill").to_numpy()
    x = exact(t, rows)
    y = out[["y[1]", "y[2]", "y[3]"]].to_numpy()
    np.testing.assert_allclose(y, 2 * x, atol=1e-6)
    np.testing.assert_allclose(out[["x[1]", "x[2]", "x[3]"]].to_numpy(), x, atol=1e-6)
    ref = simulate_fmu(str(ss_fmu), stop_time=stop, output_interval=step,
                       relative_tolerance=1e-9, output=["x"], record_events=False)  # fmt: skip
    np.testing.assert_allclose(free[["x[1]", "x[2]", "x[3]"]].to_numpy(), ref["x"], atol=1e-6)


def test_an_array_wired_in_part_is_refused_with_a_sentence(ss_fmu):
    u = pd.DataFrame({"u[1]": [1.0]}, index=[START])
    with FMUSystem(ss_fmu, epoch=START, step=0.1) as ss, pytest.raises(DataError) as err:
        ss.simulate(START, START + pd.Timedelta(seconds=1), None, u, step=0.1)
    assert "array input 'u' is wired in part" in str(err.value)
    assert "none for u[2]" in str(err.value)


# ---------------------------------------------------------------------------- clocks

CLOCK_XML = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Clocked" instantiationToken="{clk}"
  generationTool="tests/systems">
  <CoSimulation modelIdentifier="Clocked" hasEventMode="true"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Clock name="tick" valueReference="1" causality="input" intervalVariability="triggered"/>
    <Float64 name="u" valueReference="2" causality="input" variability="discrete" start="0"
      clocks="1"/>
    <Float64 name="v" valueReference="4" causality="input" variability="continuous" start="0"/>
    <Float64 name="y" valueReference="3" causality="output" variability="discrete"
      clocks="1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3"/>
  </ModelStructure>
</fmiModelDescription>
"""


def test_an_fmu_with_clocks_is_refused_with_a_sentence(build):
    """fmpy reads the description (the FMU is valid FMI 3.0); MPC Studio lists it, offers
    only the unclocked input, and refuses to run it with a sentence that says why."""
    from fmpy import read_model_description

    fmu = build("Clocked", CLOCK_XML, '#include "fmi3Functions.h"\n')
    assert read_model_description(str(fmu)).modelVariables[1].type == "Clock"
    info = inspect_fmu(fmu)
    assert set(info.clocked) == {"tick", "u", "y"}
    assert info.wireable_inputs == ["v"] and info.wireable_outputs == []
    assert "clocks (tick)" in info.unsupported[0]
    with pytest.raises(FMUError, match=r"Clocked\.fmu: this FMU uses clocks \(tick\), which MPC"):
        FMUSystem(fmu)
