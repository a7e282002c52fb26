"""Model exchange done as FMI prescribes: CVode carries on across communication steps and
restarts only at events; state events, time events and termination. Each FMU is built here
from C and run by FMUSystem and by fmpy (in this process, same grid), and checked against an
exact solution where one exists."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pandas as pd
import pytest
from fmpy import simulate_fmu
from systems_helpers import compile_test_fmu

from core.errors import FMUError
from core.systems import FMUSystem

START = pd.Timestamp("2024-01-01", tz="UTC")


def _fmpy(fmu, stop, step, rtol, **kw):
    if kw.get("fmi_type", "ModelExchange") == "ModelExchange":
        kw["record_events"] = False  # rows on the output grid only, as FMUSystem
    return simulate_fmu(
        str(fmu), stop_time=stop, output_interval=step, relative_tolerance=rtol, **kw
    )


@pytest.fixture(scope="module")
def build(tmp_path_factory):
    if not shutil.which("gcc"):
        pytest.fail("gcc is needed to build the test FMUs")

    def make(model_id, xml, c_source, fmi=2):
        return compile_test_fmu(tmp_path_factory.mktemp(model_id), model_id, xml, c_source, fmi)

    return make


# ---------------------------------------------------------------------------- bouncing ball

BALL_C = r"""
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"
/* h' = v, v' = -g; at h = 0 falling: v = -e v and the bounce counter n goes up. */
typedef struct { double t, h, v, g, e; int n; } Ball;
#define B ((Ball *)c)
fmi2Component fmi2Instantiate(fmi2String n, fmi2Type t, fmi2String g, fmi2String r,
                              const fmi2CallbackFunctions *cb, fmi2Boolean v, fmi2Boolean l) {
    Ball *b = calloc(1, sizeof(Ball)); b->h = 1.0; b->g = 9.81; b->e = 0.7; return b;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean a, fmi2Real b, fmi2Real t0,
                               fmi2Boolean d, fmi2Real e) { B->t = t0; return fmi2OK; }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real x[]) {
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
            case 0: x[i] = B->h; break; case 1: x[i] = B->v; break;
            case 2: x[i] = B->v; break; case 3: x[i] = -B->g; break;
            case 4: x[i] = B->g; break; case 5: x[i] = B->e; break;
            default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real x[]) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 0) B->h = x[i]; else if (vr[i] == 1) B->v = x[i];
        else if (vr[i] == 4) B->g = x[i]; else if (vr[i] == 5) B->e = x[i]; else return fmi2Error;
    }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer x[]) {
    for (size_t i = 0; i < n; i++) { if (vr[i] != 6) return fmi2Error; x[i] = B->n; }
    return fmi2OK;
}
fmi2Status fmi2EnterEventMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    memset(info, 0, sizeof *info);
    if (B->h <= 0.0 && B->v < 0.0) {
        B->h = 0.0; B->v = -B->e * B->v; B->n += 1; info->valuesOfContinuousStatesChanged = fmi2True;
    }
    return fmi2OK;
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean a, fmi2Boolean *e,
                                       fmi2Boolean *t) { *e = fmi2False; *t = fmi2False; return fmi2OK; }
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { B->t = t; return fmi2OK; }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) { B->h = x[0]; B->v = x[1]; return fmi2OK; }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) { x[0] = B->h; x[1] = B->v; return fmi2OK; }
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) { dx[0] = B->v; dx[1] = -B->g; return fmi2OK; }
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) { z[0] = B->h; return fmi2OK; }
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) { x[0] = 1.0; x[1] = 1.0; return fmi2OK; }
"""

BALL_XML = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Ball" guid="{ball2}" numberOfEventIndicators="1"
  generationTool="tests/systems">
  <ModelExchange modelIdentifier="Ball"/>
  <ModelVariables>
    <ScalarVariable name="h" valueReference="0" causality="output" variability="continuous"
      initial="exact"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="1" causality="output" variability="continuous"
      initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="der(h)" valueReference="2" causality="local" variability="continuous">
      <Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="der(v)" valueReference="3" causality="local" variability="continuous">
      <Real derivative="2"/></ScalarVariable>
    <ScalarVariable name="g" valueReference="4" causality="parameter" variability="fixed"
      initial="exact"><Real start="9.81"/></ScalarVariable>
    <ScalarVariable name="e" valueReference="5" causality="parameter" variability="tunable"
      initial="exact"><Real start="0.7"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="6" causality="output" variability="discrete"
      initial="exact"><Integer start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="2"/><Unknown index="7"/></Outputs>
    <Derivatives><Unknown index="3"/><Unknown index="4"/></Derivatives>
  </ModelStructure>
</fmiModelDescription>
"""


def bounce_times(n: int, h0=1.0, g=9.81, e=0.7) -> np.ndarray:
    """Instants of the first ``n`` bounces of a ball dropped from ``h0`` [s]."""
    t, v, out = math.sqrt(2 * h0 / g), None, []
    v = g * t
    for _ in range(n):
        out.append(t)
        v *= e
        t += 2 * v / g
    return np.array(out)


def ball_state(t: np.ndarray, h0=1.0, g=9.81, e=0.7) -> tuple[np.ndarray, np.ndarray]:
    """Height [m] and bounce count of the ball at ``t`` (closed form between bounces)."""
    hits = bounce_times(40, h0, g, e)
    n = np.searchsorted(hits, t, side="right")
    h = np.empty_like(t)
    for i, (ti, k) in enumerate(zip(t, n, strict=True)):
        if k == 0:
            h[i] = h0 - 0.5 * g * ti**2
        else:
            v_up = e**k * g * hits[0]
            tau = ti - hits[k - 1]
            h[i] = v_up * tau - 0.5 * g * tau**2
    return h, n


@pytest.fixture(scope="module")
def ball_fmu(build):
    return build("Ball", BALL_XML, BALL_C)


@pytest.mark.parametrize("rtol", [1e-6, 1e-8])
def test_bouncing_ball_against_the_closed_form_and_fmpy(ball_fmu, rtol):
    """Bounces are state events (h crosses 0); CVode finds each by root finding and the
    counter ``n`` steps exactly there. On a 10 ms grid over 2 s (4 bounces): the count at
    every output equals the analytic count (no bounce is late by a step), the heights match
    the closed form as closely as fmpy's do at the same tolerance (at most 3x its error +
    10 rtol, since the two CVode setups differ in their maximum step), and the two agree."""
    step, stop = 0.01, 2.0
    with FMUSystem(ball_fmu, interface="me", epoch=START, step=step, rtol=rtol) as ball:
        out = ball.simulate(START, START + pd.Timedelta(seconds=stop), step=step)
        assert ball.stats["events"] >= 4
    t = (out.index - START).total_seconds().to_numpy()
    h_exact, n_exact = ball_state(t)
    ref = _fmpy(ball_fmu, stop, step, rtol, output=["h", "n"])
    assert len(ref) == len(out)
    # away from a bounce by more than the tolerance in time, the count is exact
    far = np.min(np.abs(t[:, None] - bounce_times(4)[None, :]), axis=1) > 1e-4
    np.testing.assert_array_equal(out["n"].to_numpy()[far], n_exact[far])
    ours = np.max(np.abs(out["h"].to_numpy() - h_exact))
    theirs = np.max(np.abs(ref["h"] - h_exact))
    assert ours <= 3 * theirs + 10 * rtol, (ours, theirs)
    np.testing.assert_allclose(out["h"].to_numpy(), ref["h"], atol=3 * theirs + 10 * rtol)
    np.testing.assert_array_equal(out["n"].to_numpy()[far], ref["n"][far])


def test_ball_stepped_in_pieces_equals_one_run(ball_fmu):
    """CVode carries on across ``advance`` calls: stepping in pieces gives the same rows."""
    with FMUSystem(ball_fmu, interface="me", epoch=START, step=0.02, rtol=1e-8) as ball:
        whole = ball.simulate(START, START + pd.Timedelta(seconds=1.6), step=0.02)
        ball.reset(START)
        parts = [ball.advance(START + pd.Timedelta(seconds=s)) for s in (0.2, 0.9, 1.6)]
    got = pd.concat(parts)
    np.testing.assert_allclose(got["h"].to_numpy(), whole["h"].to_numpy(), atol=1e-9)


# ---------------------------------------------------------------------------- Van der Pol

VDP_C = r"""
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"
typedef struct { double t, x0, x1, mu; } V;
#define S ((V *)c)
fmi2Component fmi2Instantiate(fmi2String n, fmi2Type t, fmi2String g, fmi2String r,
                              const fmi2CallbackFunctions *cb, fmi2Boolean v, fmi2Boolean l) {
    V *s = calloc(1, sizeof(V)); s->x0 = 2.0; s->mu = 1.0; return s;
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
            case 0: x[i] = S->x0; break; case 1: x[i] = S->x1; break;
            case 2: x[i] = S->x1; break;
            case 3: x[i] = S->mu * (1 - S->x0 * S->x0) * S->x1 - S->x0; break;
            case 4: x[i] = S->mu; break; default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real x[]) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 0) S->x0 = x[i]; else if (vr[i] == 1) S->x1 = x[i];
        else if (vr[i] == 4) S->mu = x[i]; else return fmi2Error;
    }
    return fmi2OK;
}
fmi2Status fmi2EnterEventMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) { memset(info, 0, sizeof *info); return fmi2OK; }
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean a, fmi2Boolean *e,
                                       fmi2Boolean *t) { *e = fmi2False; *t = fmi2False; return fmi2OK; }
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { S->t = t; return fmi2OK; }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) { S->x0 = x[0]; S->x1 = x[1]; return fmi2OK; }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) { x[0] = S->x0; x[1] = S->x1; return fmi2OK; }
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    dx[0] = S->x1; dx[1] = S->mu * (1 - S->x0 * S->x0) * S->x1 - S->x0; return fmi2OK;
}
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) { return fmi2OK; }
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) { x[0] = 1.0; x[1] = 1.0; return fmi2OK; }
"""

VDP_XML = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="VanDerPol" guid="{vdp}" numberOfEventIndicators="0"
  generationTool="tests/systems">
  <ModelExchange modelIdentifier="VanDerPol"/>
  <ModelVariables>
    <ScalarVariable name="x0" valueReference="0" causality="output" variability="continuous"
      initial="exact"><Real start="2"/></ScalarVariable>
    <ScalarVariable name="x1" valueReference="1" causality="output" variability="continuous"
      initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="der(x0)" valueReference="2" causality="local" variability="continuous">
      <Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="der(x1)" valueReference="3" causality="local" variability="continuous">
      <Real derivative="2"/></ScalarVariable>
    <ScalarVariable name="mu" valueReference="4" causality="parameter" variability="fixed"
      initial="exact"><Real start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="2"/></Outputs>
    <Derivatives><Unknown index="3"/><Unknown index="4"/></Derivatives>
  </ModelStructure>
</fmiModelDescription>
"""


@pytest.fixture(scope="module")
def vdp_fmu(build):
    return build("VanDerPol", VDP_XML, VDP_C)


def test_van_der_pol_as_accurate_as_fmpy(vdp_fmu):
    """No event, no input: CVode must never restart, so the error against a tight reference
    (scipy DOP853 at rtol 1e-12) is of fmpy's size at the same rtol 1e-6 (within 1.5x, since
    fmpy also caps CVode's step at 1/50 of the run), not 100x larger as with a restart at
    every communication step."""
    from scipy.integrate import solve_ivp

    step, stop, rtol = 0.1, 20.0, 1e-6
    with FMUSystem(vdp_fmu, interface="me", epoch=START, step=step, rtol=rtol) as vdp:
        out = vdp.simulate(START, START + pd.Timedelta(seconds=stop), step=step)
        assert vdp.stats["restarts"] == 0
    t = (out.index - START).total_seconds().to_numpy()

    def f(_t, x):
        return [x[1], (1 - x[0] ** 2) * x[1] - x[0]]

    exact = solve_ivp(f, (0, stop), [2.0, 0.0], method="DOP853", t_eval=t, rtol=1e-12, atol=1e-12)
    ref = _fmpy(vdp_fmu, stop, step, rtol, output=["x0", "x1"])
    ours = np.max(np.abs(out["x0"].to_numpy() - exact.y[0]))
    theirs = np.max(np.abs(ref["x0"] - exact.y[0]))
    assert ours <= 1.5 * theirs, (ours, theirs)
    assert ours < 1e-3


# ---------------------------------------------------------------------------- stair with stop

STAIR_C = r"""
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"
/* y = k, the number of stair events so far (one every `period`), x' = y; the model asks to
   terminate at t = stop (a time event in ME; doStep returns fmi2Discard in CS). */
typedef struct { double t, x, period, stop, next, last; int k, done; } St;
#define S ((St *)c)
static double xa(double t, double p) { double k = floor(t / p + 1e-9); return p * k * (k - 1) / 2 + k * (t - k * p); }
fmi2Component fmi2Instantiate(fmi2String n, fmi2Type t, fmi2String g, fmi2String r,
                              const fmi2CallbackFunctions *cb, fmi2Boolean v, fmi2Boolean l) {
    St *s = calloc(1, sizeof(St)); s->period = 0.3; s->stop = 1.05; return s;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean a, fmi2Real b, fmi2Real t0,
                               fmi2Boolean d, fmi2Real e) { S->t = t0; return fmi2OK; }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    S->k = (int)floor(S->t / S->period + 1e-9); S->next = (S->k + 1) * S->period; S->x = xa(S->t, S->period);
    return fmi2OK;
}
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real x[]) {
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
            case 0: x[i] = S->x; break; case 1: x[i] = S->k; break; case 2: x[i] = S->k; break;
            case 3: x[i] = S->period; break; case 4: x[i] = S->stop; break; default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real x[]) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 0) S->x = x[i]; else if (vr[i] == 3) S->period = x[i];
        else if (vr[i] == 4) S->stop = x[i]; else return fmi2Error;
    }
    return fmi2OK;
}
fmi2Status fmi2EnterEventMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    memset(info, 0, sizeof *info);
    if (S->t >= S->next - 1e-9) { S->k += 1; S->next += S->period; }
    if (S->t >= S->stop - 1e-9) info->terminateSimulation = fmi2True;
    info->nextEventTimeDefined = fmi2True;
    info->nextEventTime = S->next < S->stop ? S->next : S->stop;
    return fmi2OK;
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean a, fmi2Boolean *e,
                                       fmi2Boolean *t) { *e = fmi2False; *t = fmi2False; return fmi2OK; }
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { S->t = t; return fmi2OK; }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) { S->x = x[0]; return fmi2OK; }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) { x[0] = S->x; return fmi2OK; }
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) { dx[0] = S->k; return fmi2OK; }
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) { return fmi2OK; }
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) { x[0] = 1.0; return fmi2OK; }
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean nsp) {
    double end = t + h;
    if (end > S->stop + 1e-9) { end = S->stop; S->done = 1; }
    S->t = end; S->x = xa(end, S->period); S->k = (int)floor(end / S->period + 1e-9);
    S->last = end;
    return S->done ? fmi2Discard : fmi2OK;
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    if (s != fmi2Terminated) return fmi2Error; *v = S->done ? fmi2True : fmi2False; return fmi2OK;
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    if (s != fmi2LastSuccessfulTime) return fmi2Error; *v = S->last; return fmi2OK;
}
"""

STAIR_XML = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Stair" guid="{stair}" numberOfEventIndicators="0"
  generationTool="tests/systems">
  <ModelExchange modelIdentifier="Stair"/>
  <CoSimulation modelIdentifier="Stair"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output" variability="continuous"
      initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="1" causality="local" variability="continuous">
      <Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output" variability="discrete"
      initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="period" valueReference="3" causality="parameter" variability="fixed"
      initial="exact"><Real start="0.3"/></ScalarVariable>
    <ScalarVariable name="stop" valueReference="4" causality="parameter" variability="fixed"
      initial="exact"><Real start="1.05"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="3"/></Outputs>
    <Derivatives><Unknown index="2"/></Derivatives>
    <InitialUnknowns><Unknown index="2"/><Unknown index="3"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""


def stair(t: np.ndarray, period=0.3) -> tuple[np.ndarray, np.ndarray]:
    """x(t) and y(t) = floor(t / period) of x' = y (exact)."""
    k = np.floor(t / period + 1e-9)
    return period * k * (k - 1) / 2 + k * (t - k * period), k


@pytest.fixture(scope="module")
def stair_fmu(build):
    return build("Stair", STAIR_XML, STAIR_C)


@pytest.mark.parametrize("interface", ["me", "cs"])
def test_stair_that_terminates_returns_the_rows_up_to_the_stop(stair_fmu, interface):
    """Time events every 0.3 s inside 0.25 s steps; the FMU asks to stop at 1.05 s (a time
    event in ME, fmi2Discard + terminated in CS). The rows up to the stop come back (the last
    one at 1.05 s), the note says when and why, and the next advance refuses. Values: the
    closed form (1e-6) and fmpy's rows at the same times (it stops there too)."""
    step = 0.25
    with FMUSystem(stair_fmu, interface=interface, epoch=START, step=step, rtol=1e-9) as s:
        out = s.simulate(START, START + pd.Timedelta(seconds=2.0), step=step)
        assert s.stopped is not None
        assert s.stopped["time"] == START + pd.Timedelta(seconds=1.05)
        assert "terminate" in s.stopped["reason"]
        assert len(s.notes) == 1 and "2024-01-01 00:00:01.050000" in s.notes[0]
        assert out.attrs["notes"] == s.notes
        with pytest.raises(FMUError, match=r"stopped at 2024-01-01 00:00:01\.05.*call reset"):
            s.advance(START + pd.Timedelta(seconds=2.25))
    t = (out.index - START).total_seconds().to_numpy()
    np.testing.assert_allclose(t, [0, 0.25, 0.5, 0.75, 1.0, 1.05], atol=1e-9)
    x, y = stair(t)
    np.testing.assert_allclose(out["x"].to_numpy(), x, atol=1e-6)
    np.testing.assert_array_equal(out["y"].to_numpy(), y)
    fmi_type = "ModelExchange" if interface == "me" else "CoSimulation"
    ref = _fmpy(stair_fmu, 2.0, step, 1e-9, fmi_type=fmi_type, output=["x", "y"])
    common = np.isin(np.round(t, 9), np.round(ref["time"], 9))
    assert common.sum() >= 5
    np.testing.assert_allclose(out["x"].to_numpy()[common], ref["x"][np.isin(
        np.round(ref["time"], 9), np.round(t, 9))], atol=1e-6)  # fmt: skip
