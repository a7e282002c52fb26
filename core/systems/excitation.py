"""Heater excitation signals for estimation experiments (PRBS and staircase steps)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from core.errors import DataError

# Feedback taps of maximum-length LFSRs (Fibonacci form, 1-based bit positions).
_TAPS = {5: (5, 3), 6: (6, 5), 7: (7, 6), 8: (8, 6, 5, 4), 9: (9, 5), 10: (10, 7), 11: (11, 9)}


def mls(bits: int, state: int = 1) -> np.ndarray:
    """One period (``2**bits - 1`` values of 0/1) of a maximum-length sequence.

    ``state`` is the nonzero initial register; different states give shifted sequences.
    """
    if bits not in _TAPS:
        raise DataError(
            "unsupported PRBS register length", expected=f"one of {sorted(_TAPS)}", found=str(bits)
        )
    n = 2**bits - 1
    reg = state % n + 1  # nonzero, in 1..n
    out = np.empty(n, dtype=np.int8)
    for i in range(n):
        out[i] = reg & 1
        fb = 0
        for tap in _TAPS[bits]:
            fb ^= (reg >> (bits - tap)) & 1
        reg = (reg >> 1) | (fb << (bits - 1))
    return out


def excitation(
    index: pd.DatetimeIndex,
    controls,
    kind: str = "prbs",
    seed: int = 0,
    hold: float = 3600.0,
    low: float = 0.0,
    high: float = 1.0,
    bits: int = 9,
    levels: tuple = (0.0, 0.25, 0.5, 0.75, 1.0),
    step_hold: float = 6 * 3600.0,
) -> pd.DataFrame:
    """Heater signals for a training experiment on ``index``.

    Parameters
    ----------
    index: UTC ``DatetimeIndex`` of the result.
    controls: names of the control signals (e.g. ``["conHea_z1", "conHea_z2"]``).
    kind: ``"prbs"``: a maximum-length pseudo-random binary sequence between ``low`` and
        ``high``, clocked every ``hold`` [s] (so each level lasts at least ``hold``); channel
        *k* is the sequence shifted by ``k * period / n_controls`` (plus a shift from ``seed``),
        which keeps the channels nearly uncorrelated. ``"steps"``: a staircase over ``levels``
        in an order shuffled by ``seed``, each held ``step_hold`` [s], channels staggered.
    seed: selects the shift (prbs) or the order of levels (steps).
    hold: minimum hold time of the PRBS [s].
    low, high: the two PRBS levels [1].
    bits: PRBS register length; the period is ``(2**bits - 1) * hold``.

    Returns a DataFrame on ``index`` with one column per control [1].
    """
    if not isinstance(index, pd.DatetimeIndex) or index.tz is None:
        raise DataError(
            "excitation needs a tz-aware DatetimeIndex",
            expected="a UTC index",
            found=type(index).__name__,
        )
    names = [controls] if isinstance(controls, str) else list(controls)
    if not names:
        raise DataError("no control names given", expected="e.g. ['conHea_z1']", found="[]")
    if len(index) == 0:
        return pd.DataFrame(columns=names, index=index, dtype=float)
    elapsed = (index - index[0]).total_seconds().to_numpy()
    data = {}
    if kind == "prbs":
        if hold <= 0:
            raise DataError(
                "the PRBS hold time must be positive", expected="> 0 s", found=f"{hold} s"
            )
        seq = mls(bits)
        n = len(seq)
        rng = np.random.default_rng(seed)
        base = int(rng.integers(n))
        slot = np.floor(elapsed / hold + 1e-9).astype(np.int64)
        for k, name in enumerate(names):
            shift = base + (k * n) // len(names)
            bit = seq[(slot + shift) % n]
            data[name] = np.where(bit == 1, high, low).astype(float)
    elif kind == "steps":
        if step_hold <= 0:
            raise DataError(
                "the step hold time must be positive", expected="> 0 s", found=f"{step_hold} s"
            )
        rng = np.random.default_rng(seed)
        order = np.array(levels, dtype=float)[rng.permutation(len(levels))]
        slot = np.floor(elapsed / step_hold + 1e-9).astype(np.int64)
        for k, name in enumerate(names):
            data[name] = order[(slot + k) % len(order)]
    else:
        raise DataError("unknown excitation kind", expected="'prbs' or 'steps'", found=repr(kind))
    return pd.DataFrame(data, index=index)
