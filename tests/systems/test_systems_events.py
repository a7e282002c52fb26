"""Model exchange with state events: a bouncing ball FMU (built here with gcc) against the
analytic bounce times and heights."""

from __future__ import annotations

import math
import shutil
import subprocess
import zipfile

import numpy as np
import pandas as pd
import pytest
from systems_helpers import compile_test_fmu

from core.systems import FMUSystem
from core.systems.sample import fmi_headers_dir, platform_tag

BALL_C = r"""
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"
typedef struct { double t, h, v, g, e; fmi2CallbackFunctions cb; } Ball;
#define B ((Ball *)c)
#define UNUSED(...) (void)(__VA_ARGS__)
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean o, size_t n, const fmi2String s[]) { UNUSED(c, o, n, s); return fmi2OK; }
fmi2Component fmi2Instantiate(fmi2String n, fmi2Type t, fmi2String g, fmi2String r, const fmi2CallbackFunctions *cb, fmi2Boolean v, fmi2Boolean l) {
    UNUSED(n, t, g, r, v, l);
    Ball *b = calloc(1, sizeof(Ball)); b->h = 1.0; b->g = 9.81; b->e = 0.7; b->cb = *cb; return b;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean a, fmi2Real b, fmi2Real t0, fmi2Boolean d, fmi2Real e) { UNUSED(a, b, d, e); B->t = t0; return fmi2OK; }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { UNUSED(c); return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { UNUSED(c); return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { UNUSED(c); return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { UNUSED(c); return fmi2Error; }
static double *ref(fmi2Component c, fmi2ValueReference vr) {
    switch (vr) { case 0: return &B->h; case 1: return &B->v; case 4: return &B->g; case 5: return &B->e; }
    return NULL;
}
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real x[]) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 2) x[i] = B->v; else if (vr[i] == 3) x[i] = -B->g;
        else if (ref(c, vr[i])) x[i] = *ref(c, vr[i]); else return fmi2Error;
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real x[]) {
    for (size_t i = 0; i < n; i++) { if (!ref(c, vr[i])) return fmi2Error; *ref(c, vr[i]) = x[i]; }
    return fmi2OK;
}
#define NOVARS(T, N) fmi2Status N(fmi2Component c, const fmi2ValueReference vr[], size_t n, T x[]) { UNUSED(c, vr, x); return n ? fmi2Error : fmi2OK; }
NOVARS(fmi2Integer, fmi2GetInteger) NOVARS(fmi2Boolean, fmi2GetBoolean) NOVARS(fmi2String, fmi2GetString)
NOVARS(const fmi2Integer, fmi2SetInteger) NOVARS(const fmi2Boolean, fmi2SetBoolean) NOVARS(const fmi2String, fmi2SetString)
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { UNUSED(c, s); return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { UNUSED(c, s); return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { UNUSED(c, s); return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { UNUSED(c, s, n); return fmi2Error; }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { UNUSED(c, s, b, n); return fmi2Error; }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { UNUSED(c, b, n, s); return fmi2Error; }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) { UNUSED(c, u, nu, z, nz, dv, dz); return fmi2Error; }
fmi2Status fmi2EnterEventMode(fmi2Component c) { UNUSED(c); return fmi2OK; }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    memset(info, 0, sizeof *info);
    if (B->h <= 0.0 && B->v < 0.0) { B->h = 0.0; B->v = -B->e * B->v; info->valuesOfContinuousStatesChanged = fmi2True; }
    return fmi2OK;
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { UNUSED(c); return fmi2OK; }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean a, fmi2Boolean *e, fmi2Boolean *t) { UNUSED(c, a); *e = fmi2False; *t = fmi2False; return fmi2OK; }
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { B->t = t; return fmi2OK; }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) { UNUSED(n); B->h = x[0]; B->v = x[1]; return fmi2OK; }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) { UNUSED(n); x[0] = B->h; x[1] = B->v; return fmi2OK; }
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) { UNUSED(n); dx[0] = B->v; dx[1] = -B->g; return fmi2OK; }
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) { UNUSED(n); z[0] = B->h; return fmi2OK; }
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) { UNUSED(c, n); x[0] = 1.0; x[1] = 1.0; return fmi2OK; }
"""

BALL_XML = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Ball" guid="{ball}" numberOfEventIndicators="1"
  generationTool="tests/systems">
  <ModelExchange modelIdentifier="Ball"/>
  <ModelVariables>
    <ScalarVariable name="h" valueReference="0" causality="output" variability="continuous"
      initial="exact"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="1" causality="local" variability="continuous"
      initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="der(h)" valueReference="2" causality="local" variability="continuous">
      <Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="der(v)" valueReference="3" causality="local" variability="continuous">
      <Real derivative="2"/></ScalarVariable>
    <ScalarVariable name="g" valueReference="4" causality="parameter" variability="fixed"
      initial="exact"><Real start="9.81"/></ScalarVariable>
    <ScalarVariable name="e" valueReference="5" causality="parameter" variability="tunable"
      initial="exact"><Real start="0.7"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/></Outputs>
    <Derivatives><Unknown index="3"/><Unknown index="4"/></Derivatives>
  </ModelStructure>
</fmiModelDescription>
"""


@pytest.fixture(scope="module")
def ball_fmu(tmp_path_factory):
    if not shutil.which("gcc"):
        pytest.fail("gcc is needed to build the bouncing ball test FMU")
    tmp = tmp_path_factory.mktemp("ball")
    (tmp / "ball.c").write_text(BALL_C)
    plat, ext = platform_tag()
    lib = tmp / f"Ball{ext}"
    subprocess.run(
        ["gcc", "-shared", "-fPIC", "-O2", "-I", str(fmi_headers_dir()), str(tmp / "ball.c"),
         "-o", str(lib)],
        check=True,
    )  # fmt: skip
    fmu = tmp / "ball.fmu"
    with zipfile.ZipFile(fmu, "w") as zf:
        zf.writestr("modelDescription.xml", BALL_XML)
        zf.write(lib, f"binaries/{plat}/Ball{ext}")
    return fmu


def analytic_height(t: np.ndarray, h0=1.0, g=9.81, e=0.7) -> np.ndarray:
    """Height of a ball dropped from h0 that bounces with restitution e [m]."""
    out = np.empty_like(t)
    for i, ti in enumerate(t):
        t_hit, v_up = math.sqrt(2 * h0 / g), None
        if ti <= t_hit:
            out[i] = h0 - 0.5 * g * ti**2
            continue
        v_up = e * g * t_hit
        while ti > t_hit + 2 * v_up / g:
            t_hit += 2 * v_up / g
            v_up *= e
        tau = ti - t_hit
        out[i] = v_up * tau - 0.5 * g * tau**2
    return out


def test_model_exchange_handles_state_events(ball_fmu):
    """CVode at rtol 1e-8 locates each bounce by root finding; heights at the output times
    then match the closed form to 1e-5 m (without event handling the ball would fall through
    the floor: h(1.2 s) would be about -6 m)."""
    start = pd.Timestamp("2024-01-01", tz="UTC")
    with FMUSystem(ball_fmu, interface="me", epoch=start, step=0.02, rtol=1e-8) as ball:
        out = ball.simulate(start, start + pd.Timedelta(seconds=1.4), step=0.02)
    t = (out.index - start).total_seconds().to_numpy()
    np.testing.assert_allclose(out["h"].to_numpy(), analytic_height(t), atol=1e-5)
    assert out["h"].min() > -1e-6


# ---------------------------------------------------------------------------- time events

TIMER_C = r"""
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"
/* x' = n, where the counter n goes up by one at every time event t = k * period. */
typedef struct { double t, x, period, next; int n; } Timer;
#define T ((Timer *)c)
fmi2Component fmi2Instantiate(fmi2String n, fmi2Type t, fmi2String g, fmi2String r,
                              const fmi2CallbackFunctions *cb, fmi2Boolean v, fmi2Boolean l) {
    Timer *s = calloc(1, sizeof(Timer)); s->period = 0.3; return s;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean a, fmi2Real b, fmi2Real t0,
                               fmi2Boolean d, fmi2Real e) { T->t = t0; return fmi2OK; }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    T->n = (int)floor(T->t / T->period + 1e-9); T->next = (T->n + 1) * T->period; return fmi2OK;
}
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real x[]) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 0) x[i] = T->x; else if (vr[i] == 1) x[i] = T->n;
        else if (vr[i] == 3) x[i] = T->period; else return fmi2Error;
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real x[]) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 0) T->x = x[i]; else if (vr[i] == 3) T->period = x[i]; else return fmi2Error;
    }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer x[]) {
    for (size_t i = 0; i < n; i++) { if (vr[i] != 2) return fmi2Error; x[i] = T->n; }
    return fmi2OK;
}
fmi2Status fmi2EnterEventMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    memset(info, 0, sizeof *info);
    if (T->t >= T->next - 1e-9 * T->period) { T->n += 1; T->next += T->period; }
    info->nextEventTimeDefined = fmi2True; info->nextEventTime = T->next;
    return fmi2OK;
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean a, fmi2Boolean *e,
                                       fmi2Boolean *t) { *e = fmi2False; *t = fmi2False; return fmi2OK; }
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { T->t = t; return fmi2OK; }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) { T->x = x[0]; return fmi2OK; }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) { x[0] = T->x; return fmi2OK; }
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) { dx[0] = T->n; return fmi2OK; }
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) { return fmi2OK; }
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) { x[0] = 1.0; return fmi2OK; }
"""

TIMER_XML = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Timer" guid="{timer}" numberOfEventIndicators="0"
  generationTool="tests/systems">
  <ModelExchange modelIdentifier="Timer"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output" variability="continuous"
      initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="1" causality="local" variability="continuous">
      <Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="2" causality="output" variability="discrete"
      initial="calculated"><Integer/></ScalarVariable>
    <ScalarVariable name="period" valueReference="3" causality="parameter" variability="fixed"
      initial="exact"><Real start="0.3"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="3"/></Outputs>
    <Derivatives><Unknown index="2"/></Derivatives>
    <InitialUnknowns><Unknown index="2"/><Unknown index="3"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""


@pytest.fixture(scope="module")
def timer_fmu(tmp_path_factory):
    if not shutil.which("gcc"):
        pytest.fail("gcc is needed to build the timer test FMU")
    return compile_test_fmu(tmp_path_factory.mktemp("timer"), "Timer", TIMER_XML, TIMER_C)


def analytic_ramp(t: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """x(t) and n(t) of x' = n, n = floor(t / period): x = P k (k - 1) / 2 + k (t - k P)."""
    k = np.floor(t / period + 1e-9)
    return period * k * (k - 1) / 2 + k * (t - k * period), k


@pytest.mark.parametrize("step, period", [(0.25, 0.3), (0.1, 0.3), (1.0, 0.15)])
def test_model_exchange_handles_time_events(timer_fmu, step, period):
    """Time events inside a communication step (0.25 s steps, events every 0.3 s), on a
    communication point (1.5 s is both), and several per step (1 s steps, 0.15 s events).
    The derivative is piecewise constant between events, so CVode is exact up to its
    tolerance: 1e-6 on x (values up to ~15). Without time events n would stay 0 and x = 0;
    with events detected only at communication points x would lag by up to a whole step."""
    start = pd.Timestamp("2024-01-01", tz="UTC")
    with FMUSystem(timer_fmu, epoch=start, step=step, rtol=1e-9,
                   parameters={"period": period}) as timer:  # fmt: skip
        assert timer.interface == "me"
        out = timer.simulate(start, start + pd.Timedelta(seconds=3.0), step=step)
    t = (out.index - start).total_seconds().to_numpy()
    x, n = analytic_ramp(t, period)
    np.testing.assert_array_equal(out["n"].to_numpy(), n)
    np.testing.assert_allclose(out["x"].to_numpy(), x, rtol=0, atol=1e-6)
    assert out["x"].iloc[-1] == pytest.approx(analytic_ramp(np.array([3.0]), period)[0][0])


def test_time_events_continue_across_advance_calls(timer_fmu):
    """The next time event is remembered between ``advance`` calls (the closed loop)."""
    start = pd.Timestamp("2024-01-01", tz="UTC")
    with FMUSystem(timer_fmu, epoch=start, step=0.25, rtol=1e-9) as timer:
        timer.reset(start)
        parts = [timer.advance(start + pd.Timedelta(seconds=s)) for s in (0.5, 1.25, 3.0)]
    out = pd.concat(parts)
    assert not out.index.has_duplicates and len(out) == 13
    t = (out.index - start).total_seconds().to_numpy()
    np.testing.assert_allclose(out["x"].to_numpy(), analytic_ramp(t, 0.3)[0], atol=1e-6)
