"""An FMU that fails: one sentence for the user (what failed, at what simulated time, which
variable); the worker's traceback in ``details`` and in the log, without absolute paths."""

from __future__ import annotations

import logging
import re
import shutil

import pandas as pd
import pytest
from systems_helpers import compile_test_fmu

from core.errors import FMUError
from core.systems import FMUSystem

START = pd.Timestamp("2024-01-01", tz="UTC")

FAIL_C = r"""
#include <stdlib.h>
#include "fmi2Functions.h"
/* y = u; doStep fails from t = 0.5 s on; u above 10 is refused. */
typedef struct { double t, u; } F;
#define S ((F *)c)
fmi2Component fmi2Instantiate(fmi2String n, fmi2Type t, fmi2String g, fmi2String r,
                              const fmi2CallbackFunctions *cb, fmi2Boolean v, fmi2Boolean l) {
    return calloc(1, sizeof(F));
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean a, fmi2Real b, fmi2Real t0,
                               fmi2Boolean d, fmi2Real e) { S->t = t0; return fmi2OK; }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real x[]) {
    for (size_t i = 0; i < n; i++) x[i] = S->u;
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real x[]) {
    for (size_t i = 0; i < n; i++) { if (x[i] > 10) return fmi2Error; S->u = x[i]; }
    return fmi2OK;
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean nsp) {
    if (t >= 0.5 - 1e-9) return fmi2Error;
    S->t = t + h; return fmi2OK;
}
"""

FAIL_XML = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Fails" guid="{fails}" generationTool="tests">
  <CoSimulation modelIdentifier="Fails"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous">
      <Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous"
      initial="calculated"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="2"/></Outputs>
    <InitialUnknowns><Unknown index="2"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""


@pytest.fixture(scope="module")
def fails_fmu(tmp_path_factory):
    if not shutil.which("gcc"):
        pytest.fail("gcc is needed to build the test FMU")
    return compile_test_fmu(tmp_path_factory.mktemp("fails"), "Fails", FAIL_XML, FAIL_C)


ABSOLUTE = re.compile(r"(?<![\w.])/(?:home|tmp|work|usr|root|opt|var)/")


def _check(err: FMUError) -> None:
    text = str(err)
    assert "\n" not in text and len(text) < 300, text
    assert "Traceback" not in text and not ABSOLUTE.search(text), text
    assert "Traceback" in err.details and "fmpy" in err.details
    assert not ABSOLUTE.search(err.details), err.details


@pytest.mark.parametrize(
    "values, expected",
    [
        ([1.0, 2.0], r"Fails\.fmu: fmi2DoStep returned error at simulated time 2024-01-01 "
                     r"00:00:00\.500000\+00:00 \(FMU time 0\.5 s\) while stepping"),
        ([1.0, 20.0], r"Fails\.fmu: fmi2SetReal returned error at simulated time 2024-01-01 "
                      r"00:00:00\.250000\+00:00 \(FMU time 0\.25 s\) while setting input 'u'"),
    ],
)  # fmt: skip
def test_a_failing_fmu_gives_one_sentence_and_details(fails_fmu, caplog, values, expected):
    u = pd.DataFrame({"u": values}, index=[START, START + pd.Timedelta(seconds=0.25)])
    with (
        caplog.at_level(logging.WARNING, logger="core.systems.sandbox"),
        FMUSystem(fails_fmu, epoch=START, step=0.25) as s,
        pytest.raises(FMUError, match=expected) as err,
    ):
        s.simulate(START, START + pd.Timedelta(seconds=1), None, u, step=0.25)
    _check(err.value)
    assert any("Traceback" in r.getMessage() for r in caplog.records)  # the log has it all


def test_a_crash_keeps_the_worker_output_out_of_the_sentence(hostile_fmus):
    from systems_helpers import constant_controls, synthetic_weather

    from core.errors import FMUCrashError
    from core.systems import SandboxLimits

    start = pd.Timestamp("2023-01-09 06:00", tz="UTC")
    exo = synthetic_weather(start, 1, 263.15, step=600)
    with (
        FMUSystem(hostile_fmus["segfault"], limits=SandboxLimits(memory_mb=256)) as system,
        pytest.raises(FMUCrashError) as err,
    ):
        system.simulate(start, start + pd.Timedelta(hours=2), exo, constant_controls(start, 0.5))
    text = str(err.value)
    assert "\n" not in text and "Last worker output" not in text
    assert "Segmentation fault" in err.value.details or "Fatal Python error" in err.value.details
    assert not ABSOLUTE.search(err.value.details)
