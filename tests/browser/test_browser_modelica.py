"""The sample study with the building's model uploaded as a Modelica file, in Chromium: the
Model page shows the .mo's states and wiring, trains it, and the Control page runs MPC on it."""

from __future__ import annotations

import re
import time
from pathlib import Path

import pytest
from test_browser_study import (
    _goto,
    _idle,
    _no_errors,
    _number,
    _one_text,
    _open_sample,
    _run_closed_loop,
    _select,
    _shot,
    _train_one_day,
    _upload,
)

pytestmark = [pytest.mark.browser, pytest.mark.slow]

MODELS = Path(__file__).resolve().parents[2] / "sample_data" / "models"


def test_upload_a_modelica_model_and_run_mpc(page, app_url):
    t0 = time.time()
    _open_sample(page, app_url)

    _goto(page, "Model")
    _select(page, "RC template", "modelica: your own model (a Modelica .mo file)")
    _upload(page, "Upload a Modelica model (.mo)", MODELS / "lbnl71t.mo")
    _upload(page, "Upload its parameter table", MODELS / "lbnl71t_parameters.csv")
    page.get_by_text(re.compile("The model is linear in its states and inputs")).wait_for()
    page.get_by_text("Model file: lbnl71t.mo; parameters: lbnl71t_parameters.csv").wait_for()
    page.get_by_text("TWal_eas").first.wait_for()  # a state of the .mo
    _no_errors(page, "Model (Modelica)")
    _train_one_day(page)
    _no_errors(page, "Model (trained)")
    _shot(page, "modelica_1_model")

    _goto(page, "Control")
    _number(page, "Closed loop: days", "1")
    page.get_by_role("button", name="Apply the settings").click()
    _idle(page)
    _run_closed_loop(page, "modelica 1 day")
    page.get_by_text("KPIs (BOPTEST definitions)").wait_for()
    _one_text(page)
    _no_errors(page, "Control (Modelica)")
    _shot(page, "modelica_2_control")
    print(f"\nModelica model to MPC in the browser: {time.time() - t0:.0f} s")
