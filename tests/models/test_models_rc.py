"""RC networks, templates and simulation against analytic answers."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError, ModelError
from core.models import (
    TEMPLATES,
    Link,
    Network,
    Node,
    RCModel,
    lbnl71t,
    multizone,
    one_r_one_c,
    parameter_table,
    rk4_substeps,
    simulate,
    two_r_two_c,
)


def _grid(n: int, step: str = "600s") -> pd.DatetimeIndex:
    return pd.date_range("2026-01-01", periods=n, freq=step, tz="UTC")


def test_one_r_one_c_step_response_is_analytic():
    m = one_r_one_c(heater="heat")
    R, C = m.parameters.at["R_zon", "Value"], m.parameters.at["C_zon", "Value"]
    idx = _grid(145)
    ex = pd.DataFrame({"weaTDryBul": 263.15}, index=idx)
    u = pd.DataFrame({"QHea_zon": 1500.0}, index=idx)
    out = simulate(m, ex, u, x0=293.15)
    t = (idx - idx[0]).total_seconds().to_numpy()
    t_inf = 263.15 + R * 1500.0
    expected = t_inf + (293.15 - t_inf) * np.exp(-t / (R * C))
    # exact ZOH of a constant input: only floating-point error remains
    np.testing.assert_allclose(out["TZon_zon"].to_numpy(), expected, atol=1e-9)
    np.testing.assert_allclose(out["PHea_zon"], 1500.0)
    np.testing.assert_allclose(out["PTot"], 1500.0)


def test_linear_matrices_match_f_and_h():
    m = lbnl71t()
    A, B, E, C, D, F = m.linear()
    rng = np.random.default_rng(1)
    x, u, d = (
        rng.normal(293, 5, A.shape[0]),
        rng.uniform(0, 1, B.shape[1]),
        rng.normal(size=E.shape[1]),
    )
    np.testing.assert_allclose(m.f(x, u, d, m.p).full().ravel(), A @ x + B @ u + E @ d, rtol=1e-12)
    np.testing.assert_allclose(m.h(x, u, d, m.p).full().ravel(), C @ x + D @ u + F @ d, rtol=1e-12)
    # energy balance: with every temperature equal and no inputs, nothing moves
    assert np.allclose(A @ np.full(A.shape[0], 1.0) + E[:, 0], 0.0, atol=1e-15)


def test_rk4_step_error_within_stated_bound():
    m = two_r_two_c()
    dt = 600.0
    n_sub = rk4_substeps(m, dt)
    F = m.step_function(dt, n_sub)
    Ad, Bd, Ed = m.discretize(dt)
    x = np.array([295.0, 290.0])
    u, d = np.array([0.7]), np.array([270.0, 200.0, 100.0])
    exact = Ad @ x + Bd @ u + Ed @ d
    rk4 = F(x, u, d, m.p).full().ravel()
    # per sub-step relative error < 0.2^5/120 = 2.7e-6 of the state change scale (|x - T_eq| ~ 60 K)
    assert np.max(np.abs(rk4 - exact)) < n_sub * 2.7e-6 * 60.0


def test_zoh_discretisation_matches_fine_rk4_over_a_day():
    m = lbnl71t()
    rng = np.random.default_rng(0)
    D = np.zeros((145, len(m.disturbances)))
    D[:, m.disturbances.index("weaTDryBul")] = 268.0 + 5 * np.sin(np.arange(145) / 20)
    D[:, m.disturbances.index("weaHGloWes")] = np.clip(400 * np.sin(np.arange(145) / 23), 0, None)
    U = rng.uniform(0, 1, (145, 3))
    Ad, Bd, Ed = m.discretize(600.0)  # zero-order hold of u and d (simulate holds only u)
    F = m.step_function(600.0, 40)
    x = xz = np.full(len(m.states), 293.0)
    for k in range(144):
        x = F(x, U[k], D[k], m.p).full().ravel()
        xz = Ad @ xz + Bd @ U[k] + Ed @ D[k]
    # RK4 with h = 15 s on tau_min ~ 1600 s: error ~ 1e-9 K, far below the 1e-6 K tolerance
    np.testing.assert_allclose(xz, x, atol=1e-6)


def test_templates_describe_themselves():
    assert {"1R1C", "2R2C", "envelope", "multizone", "lbnl71t"} <= set(TEMPLATES)
    for t in TEMPLATES.values():
        assert t.diagram and t.when_to_use and t.title
        table = t.parameters()
        assert (table["Description"] != "").all()
        assert (table["Unit"] != "").all()
        assert (table["Minimum"] <= table["Value"]).all() and (
            table["Value"] <= table["Maximum"]
        ).all()
        m = t.build()
        assert all(s.split("_")[0] in {"TZon", "TMas", "TWal"} for s in m.states)
        assert "PTot" in m.power_outputs
        # stable: every time constant positive and finite
        assert np.all(m.time_constants() > 0)


def test_multizone_options_shape_the_network():
    m = multizone(
        ("a", "b", "c", "d"),
        exterior={"a": "Sou", "d": None},
        adjacency=[("a", "b"), ("b", "c"), ("c", "d")],
        wall_node=True,
    )
    assert "TWal_a" in m.states and "TWal_d" in m.states and "TWal_b" not in m.states
    assert "weaHGloSou" in m.disturbances and "aSol_a" in m.parameters.index
    assert "aSol_d" not in m.parameters.index
    assert m.control_bounds["conHea_c"] == (0.0, 1.0)
    assert not m.parameters.at["QHeaMax_a", "Free"]
    with pytest.raises(ModelError, match="not one of the zones"):
        multizone(("a", "b"), exterior=("a",), adjacency=[("a", "x")])
    with pytest.raises(ModelError, match="orientation"):
        multizone(("a",), exterior={"a": "Up"}, adjacency=())


def test_ill_defined_network_raises_model_error():
    table = parameter_table([("C", True, 1e6, 1e5, 1e7, "J/K")])
    net = Network(nodes=(Node("TZon_a", "C"),), links=(Link("TZon_a", "weaTDryBul", "R"),))
    with pytest.raises(ModelError, match=r"missing from the parameter table: \['R'\]"):
        RCModel(net, table)
    m = one_r_one_c()
    with pytest.raises(ModelError, match="outside its bounds"):
        m.with_parameters({"R_zon": 10.0})
    with pytest.raises(ModelError, match="unknown parameters"):
        m.with_parameters({"nope": 1.0})


def test_simulate_names_missing_or_bad_columns():
    m = two_r_two_c()
    idx = _grid(5)
    ex = pd.DataFrame({"weaTDryBul": 270.0, "intConGai_zon": 0.0}, index=idx)
    u = pd.DataFrame({"conHea_zon": 0.5}, index=idx)
    with pytest.raises(DataError, match="column 'intRadGai_zon'"):
        simulate(m, ex, u, 293.0)
    ex["intRadGai_zon"] = 0.0
    ex.iloc[2, 0] = np.nan
    with pytest.raises(DataError, match=r"column 'weaTDryBul'.*found nan"):
        simulate(m, ex, u, 293.0)
    with pytest.raises(ModelError, match="initial state lacks"):
        simulate(m, ex.fillna(270.0), u, {"TZon_zon": 293.0})


def test_partial_wall_nodes_and_disturbance_boundaries():
    m = multizone(
        ("a", "b"), exterior={"a": "Sou", "b": None}, adjacency=[("a", "b")], wall_node=("a",)
    )
    assert "TWal_a" in m.states and "TWal_b" not in m.states
    # steady state with outdoor air at 284 K and no other input: every node at 284 K
    A, _, E, *_ = m.linear()
    d = np.zeros(E.shape[1])
    d[m.disturbances.index("weaTDryBul")] = 284.0
    np.testing.assert_allclose(np.linalg.solve(A, -(E @ d)), 284.0, atol=1e-9)
    # a ground temperature is a disturbance column, not a parameter (keeps the model linear)
    rows = [("C", True, 1e6, 1e5, 1e7, "J/K"), ("R", True, 0.01, 1e-3, 1, "K/W")]
    net = Network(nodes=(Node("TMas_a", "C"),), links=(Link("TMas_a", "TGro", "R"),))
    assert RCModel(net, parameter_table(rows)).disturbances == ("TGro",)
    with_param = parameter_table([*rows, ("TGro", False, 283.0, 250.0, 320.0, "K")])
    with pytest.raises(ModelError, match="ends at parameter 'TGro'"):
        RCModel(net, with_param)
