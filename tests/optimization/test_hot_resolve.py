"""The re-solve's caches and fast paths give what the plain computation gives, bit for bit.

Each fast path of :meth:`core.optimization.Problem.solve` (node times as int64 stamps, the
row and column bounds filled into buffers and reused while unchanged, constant cost
products, one sparse product for the disturbance terms, the price read from the forecast
frame's array, band positions shared between zones) is checked against the computation it
replaces, written out here as the plain formula: ``np.concatenate`` of every group's bounds,
``K @ d`` per piece, ``hold`` on a DatetimeIndex. Equal means the same bytes (so even the sign
of a zero counts), since HiGHS must see the same LP. The caches must also notice what changes
between solves: a ``bounds=`` override, a Series mutated in place, a new frame, ``with_model``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError, OptimizationError
from core.exodata import Constraint
from core.models import two_r_two_c
from core.models.series import hold
from core.optimization import Problem
from core.optimization import problem as problem_module
from core.optimization.horizon import X_REF, SolveContext, initial_state
from core.optimization.series import hold_fast, hold_tighter, stamps

START = pd.Timestamp("2017-01-02 06:00", tz="UTC")
DT = 900.0
N = 8


def _same(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def _band(index) -> pd.Series:
    return pd.Series(np.where(index.hour % 6 < 3, 294.15, 293.15), index=index)


def _plain_bounds(problem: Problem, comp, ctx: SolveContext):
    """The bounds as the code before the buffers computed them (one concatenate per solve)."""
    d = ctx.disturbances.ravel()
    nx = len(problem.model.states)
    col_lo, col_hi = comp.col_lo.copy(), comp.col_hi.copy()
    fixed = ~np.isnan(ctx.x0)
    col_lo[:nx][fixed] = ctx.x0[fixed] - X_REF
    col_hi[:nx][fixed] = ctx.x0[fixed] - X_REF
    for _, first, n, lb, ub in comp.variables:
        col_lo[first : first + n] = lb(ctx)
        col_hi[first : first + n] = ub(ctx)
    g0 = comp.K @ d + comp.c0
    lo = np.concatenate([np.asarray(g.lb(ctx), dtype=float) for g in comp.groups])
    hi = np.concatenate([np.asarray(g.ub(ctx), dtype=float) for g in comp.groups])
    row_lo, row_hi = (lo - g0) * comp.r, (hi - g0) * comp.r
    if comp.fold is not None:  # a row a * w_j in [lo, hi] narrows column j's bounds
        keep, rows, columns, starts, a = comp.fold
        cols = np.repeat(columns, np.diff(np.append(starts, rows.size)))
        a = np.ones(rows.size) if a is None else a
        for i, j, aij in zip(rows, cols, a, strict=True):
            below, above = sorted((row_lo[i] / aij, row_hi[i] / aij))
            col_lo[j], col_hi[j] = max(col_lo[j], below), min(col_hi[j], above)
        row_lo, row_hi = row_lo[keep], row_hi[keep]
    return col_lo, col_hi, row_lo, row_hi


def _plain_costs(comp, ctx: SolveContext):
    """Costs as before: ``MT @ wts`` and ``K @ d`` per piece."""
    d = ctx.disturbances.ravel()
    cost, per_term = comp.penalty.copy(), []
    for pieces in comp.pieces:
        ct, const = np.zeros(comp.ncol), 0.0
        for MT, K, c, weights in pieces:
            wts = weights(ctx) if callable(weights) else weights
            ct += MT @ wts
            const += float(wts @ (K @ d + c))
        per_term.append((ct, const))
        cost += 1.0 * ct
    return cost, per_term


def _check(problem: Problem, ctx: SolveContext) -> None:
    comp = problem._hard
    d = ctx.disturbances.ravel()
    cost, per_term = problem._costs(comp, ctx, d, 1.0)
    ref_cost, ref_terms = _plain_costs(comp, ctx)
    assert _same(cost, ref_cost)
    for (ct, const), (rct, rconst) in zip(per_term, ref_terms, strict=True):
        assert _same(ct, rct) and _same(const, rconst)
    for got, ref in zip(problem._bounds(comp, ctx, d), _plain_bounds(problem, comp, ctx),
                        strict=True):  # fmt: skip
        assert _same(got, ref)


@pytest.fixture(scope="module")
def case(january_exogenous):
    model = two_r_two_c()
    ex = january_exogenous(model, START, 1.5)
    band = _band(ex.index)
    cons = [
        Constraint("TZon_zon", "sGTE", band, 1e-6),
        Constraint("TZon_zon", "LTE", 299.0),
        Constraint("conHea_zon", "dLTE", 0.5),
    ]
    return model, ex, band, cons


def test_bounds_and_costs_match_the_plain_formulas_across_changing_solves(case):
    model, ex, band, cons = case
    p = Problem(model, "cost", N, DT, cons)
    x0 = {s: 295.0 for s in model.states}
    label_hi, label_band = p.labels[1], p.labels[0]
    mutable = band.copy()
    steps = [
        {},  # the constraints' own values
        {},  # again: every buffer reused
        {"bounds": {label_hi: 298.5}},  # an override replaces the cached upper bound
        {"bounds": {label_hi: 298.5}},  # the same number again (equal, not the same object)
        {},  # back to the constraint's value
        {"bounds": {label_band: mutable}},  # a Series override
        {"bounds": {label_band: mutable}, "mutate": True},  # the same Series, changed in place
        {"previous": {"conHea_zon": 0.25}},  # the rate limit binds the first move
        {"bounds": {label_hi: np.float64(298.0)}},
    ]
    for k, step in enumerate(steps):
        if step.get("mutate"):
            mutable.iloc[:] = mutable.to_numpy() + 0.5
        start = START + pd.Timedelta(seconds=k * DT)
        ctx = p.context(start, x0, ex, None, None, step.get("bounds"), step.get("previous"))
        _check(p, ctx)
        p._run(p._hard, ctx)  # as solve() does, so the next step starts from this one
    # a compiled LP's array replaced is noticed; one changed in place needs _forget_hot
    comp = p._hard
    ctx = p.context(START, x0, ex)
    comp.col_lo = comp.col_lo.copy()
    control = len(model.states) * (N + 1)  # the first control column (no variable bound)
    comp.col_lo[control] = -5.0
    _check(p, ctx)
    comp.col_lo[control] = -6.0
    p._forget_hot(comp)
    _check(p, ctx)
    # with_model: a new problem (fresh buffers) gives what a fresh Problem gives
    table = model.parameters.copy()
    table["Value"] = table["Value"] * 1.1
    other = model.with_table(table)
    again = p.with_model(other)
    fresh = Problem(other, "cost", N, DT, cons)
    a = again.solve(x0, ex, start=START)
    b = fresh.solve(x0, ex, start=START)
    assert _same(a.values("controls"), b.values("controls")) and a.objective == b.objective


def test_the_frame_price_and_lazy_times_equal_the_series_path(case):
    model, ex, _, cons = case
    p = Problem(model, "cost", N, DT, cons)
    x0 = np.array([295.0, 294.0])
    for start in (START, START + pd.Timedelta(minutes=7), START.tz_convert("America/Chicago")):
        ctx = p.context(start, x0, ex)
        nodes = pd.Timestamp(start).tz_convert("UTC") + p._offsets
        pd.testing.assert_index_equal(ctx.nodes, nodes, exact=True)
        assert ctx.start == nodes[0] and _same(ctx.ns, nodes.asi8)
        assert ctx.intervals.equals(nodes[:-1])
        assert "price" in ctx.held  # read from the frame's array ...
        held = hold(ex["price"], nodes[:-1], "price")  # ... as hold reads the Series
        assert _same(ctx.held["price"], held)
        pd.testing.assert_series_equal(ctx.prices["price"], ex["price"])  # built when read
        # an explicit price takes the Series path; the costs are the same
        ctx2 = p.context(start, x0, ex, prices={"price": ex["price"]})
        assert not ctx2.held
        c1, _ = p._costs(p._hard, ctx, ctx.disturbances.ravel(), 1.0)
        c2, _ = p._costs(p._hard, ctx2, ctx2.disturbances.ravel(), 1.0)
        assert _same(c1, c2)
    # a NaN price where it is read: the frame path steps aside, the Series path names it
    bad = ex.copy()
    bad.loc[bad.index[2], "price"] = np.nan
    with pytest.raises(DataError, match="missing or non-finite value"):
        p.solve(x0, bad, start=START)
    # a frame with other columns (new column positions) and a later start
    wider = ex.assign(extra=1.0)[["extra", "price", *model.disturbances]]
    a = p.solve(x0, wider, start=START + pd.Timedelta(seconds=DT))
    b = Problem(model, "cost", N, DT, cons).solve(
        x0, ex[list(model.disturbances)], prices=ex["price"], start=START + pd.Timedelta(seconds=DT)
    )
    assert _same(a.values("controls"), b.values("controls")) and a.objective == b.objective
    pd.testing.assert_index_equal(a.states.index, b.states.index, exact=True)


@pytest.mark.parametrize("where", ["between rows", "on rows", "on rows to the last"])
def test_window_interpolation_reads_the_same_rows_whole_or_sliced(case, monkeypatch, where):
    model, ex, _, _ = case
    cols = ex.columns.get_indexer(list(model.disturbances))
    step = 900_000_000_000
    times = START.value + np.arange(N + 1, dtype=np.int64) * step
    if where == "between rows":
        times = times + step // 2
    elif where == "on rows to the last":  # the last time is the frame's last row
        times = times + (ex.index[-1].value - times[-1])
    whole = problem_module._window_interp(ex, cols, times, "f", problem_module._whole_array(ex))
    inside = problem_module._window_interp(ex, cols, times, "f")
    with monkeypatch.context() as m:
        m.setattr(problem_module, "_WHOLE", 0)  # a "large" frame: only the rows needed
        sliced = problem_module._window_interp(ex, cols, times, "f")
    assert _same(whole, inside) and _same(whole, sliced)
    ref = np.column_stack([np.interp(times, stamps(ex.index)[0], ex.iloc[:, j]) for j in cols])
    if where == "between rows":
        np.testing.assert_allclose(whole, ref, rtol=1e-14)  # the same interpolation, other rounding
    else:  # the frame's own values, read as they are
        rows = ex.index.get_indexer(pd.DatetimeIndex(times, tz="UTC"))
        assert (rows >= 0).all()
        assert _same(whole, ex.to_numpy(dtype=float)[rows][:, cols])
        np.testing.assert_array_equal(whole, ref)


def test_hold_fast_on_stamps_and_the_shared_band_positions():
    idx = pd.date_range(START, periods=200, freq="15min")
    series = [pd.Series(np.random.default_rng(i).normal(295, 1, 200), index=idx.copy())
              for i in range(3)]  # fmt: skip
    # three bands on equal but distinct indexes share one stamps array
    assert stamps(series[0].index)[0] is stamps(series[2].index)[0]
    times = pd.DatetimeIndex(START.value + np.arange(1, 40) * 437_000_000_000, tz="UTC")
    for s in series:
        for just_before in (False, True):
            ref = hold(s, times, "band", just_before)
            assert _same(hold_fast(s, times.asi8, "band", just_before), ref)
            assert _same(hold_fast(s, times, "band", just_before), ref)
        both = hold_tighter(s, times.asi8, np.maximum)
        assert _same(both, np.maximum(hold(s, times, "b"), hold(s, times, "b", just_before=True)))
    # a value changed in place is read again (only positions are cached, never values)
    s = series[1]
    s.iloc[5:] = 300.0
    assert _same(hold_fast(s, times.asi8, "band"), hold(s, times, "band"))
    # where hold would refuse, hold_tighter steps aside and hold_fast raises hold's error
    s.iloc[6] = np.inf
    assert hold_tighter(s, times.asi8, np.maximum) is None
    with pytest.raises(DataError, match="non-finite"):
        hold_fast(s, times.asi8, "band")
    early = pd.DatetimeIndex([START - pd.Timedelta(hours=1)])
    with pytest.raises(DataError, match="does not cover") as fast:
        hold_fast(series[0], early.as_unit("ns").asi8, "band")
    with pytest.raises(DataError, match="does not cover") as slow:
        hold(series[0], early, "band")
    assert str(fast.value) == str(slow.value)


def test_a_constant_bound_is_computed_once_and_an_override_is_not_cached(case):
    model, ex, _, _ = case
    p = Problem(model, "cost", N, DT, [Constraint("TZon_zon", "GTE", 294.0)])
    group = next(g for g in p._hard.groups if g.label == p.labels[0])
    ctx = p.context(START, {"TZon_zon": 295.0, "TMas_zon": 295.0}, ex)
    first = group.lb(ctx)
    assert group.lb(ctx) is first and not first.flags.writeable  # reused, read-only
    ctx.bounds[p.labels[0]] = 295.5
    over = group.lb(ctx)
    assert over is not first and _same(over, np.full(N, 295.5))
    ctx.bounds.clear()
    assert _same(group.lb(ctx), np.full(N, 294.0))


def test_an_initial_state_of_every_state_equals_the_general_path():
    states = ["TZon_zon", "TMas_zon"]
    cons = [Constraint("TMas_zon", "initial", 290.0)]
    for x0 in ({"TZon_zon": 295, "TMas_zon": np.float64(294.5)},  # the fast path
               {"TMas_zon": 294.5, "TZon_zon": 295.0}):  # fmt: skip
        got = initial_state(states, x0, {}, cons)
        ref = initial_state(states, pd.Series(x0, dtype=object), {}, cons)  # the general path
        assert _same(got, ref) and _same(got, np.array([295.0, 294.5]))
    # a None or a NaN falls through to the general rules: the initial constraint fills it
    for x0 in ({"TZon_zon": 295.0, "TMas_zon": None}, {"TZon_zon": 295.0, "TMas_zon": np.nan}):
        assert _same(initial_state(states, x0, {"TMas_zon": 290.0}, cons), np.array([295.0, 290.0]))
    with pytest.raises(OptimizationError, match="not determined"):
        initial_state(states, {"TZon_zon": 295.0, "TMas_zon": None}, {}, ())
