"""Plants (issue 16): COP curves, heating and cooling in the templates, and a fit on data of a
cooled zone with the cooling signal derived from the measured heat-pump power."""

from __future__ import annotations

import numpy as np
import pytest

from core.errors import ModelError, ScenarioError
from core.models import estimate, simulate, two_r_two_c, validate
from core.models.plants import COPCurve, Plant, cop_curve
from core.scenario.measured import model_controls

CURVE = COPCurve((293.15, 308.15), (4.5, 2.5))


def test_a_cop_table_is_linear_between_its_points_and_held_beyond():
    t = np.array([283.15, 293.15, 300.65, 308.15, 320.0])
    assert CURVE.cop(t) == pytest.approx([4.5, 4.5, 3.5, 2.5, 2.5])
    assert CURVE.factor(300.65) == pytest.approx(1 / 3.5)
    sloped = COPCurve((293.15,), (3.0,), zone_slope=0.1, zone_reference=297.15)
    assert not sloped.linear and CURVE.linear
    assert sloped.cop(300.0, 299.15) == pytest.approx(3.2)
    assert sloped.cop(300.0) == pytest.approx(3.0)  # without a zone temperature: the reference
    assert sloped.cop(300.0, 200.0) == pytest.approx(0.1)  # never below MIN_COP
    f = cop_curve([(68.0, 4.0), (95.0, 2.5)], "degF")
    assert f.temperatures == pytest.approx((293.15, 308.15))


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda: COPCurve((300.0, 290.0), (3.0, 4.0)), "strictly increasing"),
        (lambda: COPCurve((300.0,), (0.0,)), "positive"),
        (lambda: Plant("heat_pump"), "needs a COP curve"),
        (lambda: Plant("ideal", curve=CURVE), "is for a heat_pump"),
        (lambda: Plant("resistance", efficiency=1.5), "efficiency"),
        (lambda: two_r_two_c(cooling=Plant("resistance")), "cannot cool"),
    ],
)
def test_bad_plants_are_refused_with_a_sentence(make, words):
    with pytest.raises(ModelError, match=words):
        make()


def _cooled():
    return two_r_two_c(
        zone="zon", area=40.0, heater="signal",
        heating=Plant("heat_pump", 3000.0, curve=COPCurve((263.15, 283.15), (2.5, 4.0))),
        cooling=Plant("heat_pump", 3000.0, curve=CURVE),
    )  # fmt: skip


def test_a_cooled_zone_is_fitted_with_the_signal_from_the_measured_power(synth):
    truth = _cooled()
    assert truth.controls == ("conHea_zon", "conCoo_zon")
    ex, u = synth(truth, days=2, seed=3)
    ex["weaTDryBul"] += 25.0  # a summer: 16 to 28 degC
    sim = simulate(truth, ex, u, {"TZon_zon": 297.0, "TMas_zon": 296.0})
    # the power is thermal / COP at the outdoor temperature of each sample
    cop = CURVE.cop(ex["weaTDryBul"].to_numpy())
    assert np.allclose(sim["PCoo_zon"], 3000.0 * u["conCoo_zon"] / cop)
    assert np.allclose(sim["PTot"], sim["PCoo_zon"] + sim["PHea_zon"])
    # a BMS records the powers, not the signals: they are derived through the COP
    measured = sim[["TZon_zon", "PHea_zon", "PCoo_zon"]].join(ex[["weaTDryBul"]])
    controls, notes = model_controls(truth, measured)
    assert np.allclose(controls["conCoo_zon"], u["conCoo_zon"])
    assert np.allclose(controls["conHea_zon"], u["conHea_zon"])
    assert any("COP(weaTDryBul)" in n for n in notes)
    with pytest.raises(ScenarioError, match="no outdoor temperature"):
        model_controls(truth, measured.drop(columns="weaTDryBul"))
    # the fit from guesses 2x off recovers the truth (exact data)
    guess = truth.with_parameters(
        {n: truth.parameters.at[n, "Value"] * (2.0 if i % 2 else 0.5)
         for i, n in enumerate(truth.free_parameters)}
    )  # fmt: skip
    with np.errstate(all="ignore"):
        fit = estimate(guess, sim[["TZon_zon"]], ex, (ex.index[0], ex.index[-1]), ["TZon_zon"],
                       controls)  # fmt: skip
    rel = (fit.parameters["Value"] / truth.parameters["Value"] - 1).abs()
    assert rel.max() < 1e-3, rel.sort_values().tail()
    # validation on the second day, with the derived signals
    day2 = (ex.index[144], ex.index[-1])
    x_day2 = sim.loc[day2[0], list(truth.states)].to_dict()
    check = validate(fit.model, sim[["TZon_zon"]], ex, day2, ["TZon_zon"], x0=x_day2,
                     controls=controls)  # fmt: skip
    assert check.metrics.loc["TZon_zon", "RMSE"] < 1e-3  # [K] exact data from the true state
