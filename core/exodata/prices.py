"""Energy prices (time of use) and demand charges."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from core.errors import DataError
from core.exodata._time import check_tz, check_utc_index, in_window, local_clock


def time_of_use(
    index: pd.DatetimeIndex,
    base_price: float,
    windows: list[tuple[float, float, float]] | tuple = (),
    tz: str | None = None,
    weekdays_only: bool = False,
) -> pd.DataFrame:
    """Energy price series from a base price and local-time windows.

    ``time_of_use(idx, 0.15 / 3.6e6, [(18, 21, 5)], "America/Chicago")`` is "price x5 from 18:00
    to 21:00 local time". Windows are ``[start_h, end_h)``; a window with ``start_h > end_h``
    runs past midnight; where windows overlap the later one wins.

    Parameters
    ----------
    index : DatetimeIndex
        UTC instants.
    base_price : float
        [$/J] price outside the windows.
    windows : list of (start_h, end_h, factor)
        [h] [h] [1] local clock hours and the multiplier of the base price.
    tz : str, optional
        IANA zone of the tariff's clock (default UTC).
    weekdays_only : bool
        Apply the windows Monday to Friday only.

    Returns
    -------
    DataFrame
        ``price`` [$/J].
    """
    index = check_utc_index(index)
    if not np.isfinite(base_price):
        raise DataError("the base price is not a number", expected="[$/J]", found=str(base_price))
    hours, days = local_clock(index, tz)
    price = np.full(len(index), float(base_price))
    for window in windows:
        if len(window) != 3:
            raise DataError(
                "a price window is malformed",
                expected="(start_hour, end_hour, factor)",
                found=str(window),
            )
        start, end, factor = window
        mask = in_window(hours, start, end)
        if weekdays_only:
            mask &= days < 5
        price[mask] = base_price * factor
    return pd.DataFrame({"price": price}, index=index)


BILLING_PERIODS = ("month", "run")
"""How a demand charge's peak resets: every calendar month of the tariff clock, or never (one
period for the whole run)."""


@dataclass(frozen=True)
class DemandCharge:
    """A demand charge on the peak electric power within a daily local-time period, billed per
    billing period.

    Each billing period (a calendar month of the tariff clock by default) is charged
    ``price * billed``, where ``billed`` is the period's peak power inside the daily window or,
    with a ratchet, at least ``ratchet`` times the highest peak of the previous
    ``ratchet_months`` periods of the same run (a common utility clause: a peak keeps costing
    for a year). The peak resets at each period start.
    """

    price: float
    """[$/W] charge per watt of the period's peak power (e.g. 15 $/kW is 0.015)."""
    start_hour: float = 0.0
    """[h] local clock hour when the period starts each day."""
    end_hour: float = 24.0
    """[h] local clock hour when it ends (exclusive); past midnight if below ``start_hour``."""
    tz: str | None = None
    """IANA zone of the tariff clock (default UTC)."""
    name: str = "demand"
    """Label for results and the UI."""
    weekdays_only: bool = False
    """Count Monday to Friday only."""
    billing: str = "month"
    """Billing period: ``"month"`` (the peak resets each calendar month of the tariff clock) or
    ``"run"`` (one period for the whole run)."""
    ratchet: float = 0.0
    """[1] fraction of the previous periods' highest peak billed at least (0 = no ratchet)."""
    ratchet_months: int = 11
    """How many previous billing periods the ratchet looks back over."""

    def __post_init__(self) -> None:
        if not (np.isfinite(self.price) and self.price >= 0):
            raise DataError(
                f"demand charge '{self.name}' has an invalid price",
                expected="a price >= 0 [$/W]",
                found=str(self.price),
            )
        if self.billing not in BILLING_PERIODS:
            raise DataError(
                f"demand charge '{self.name}' has an unknown billing period",
                expected=f"one of {list(BILLING_PERIODS)}",
                found=repr(self.billing),
            )
        if not (np.isfinite(self.ratchet) and 0 <= self.ratchet <= 1):
            raise DataError(
                f"demand charge '{self.name}' has an invalid ratchet",
                expected="a fraction from 0 to 1",
                found=str(self.ratchet),
            )
        if not (isinstance(self.ratchet_months, int) and self.ratchet_months >= 0):
            raise DataError(
                f"demand charge '{self.name}' has an invalid ratchet look-back",
                expected="a whole number of billing periods >= 0",
                found=repr(self.ratchet_months),
            )
        check_tz(self.tz)
        in_window(np.zeros(1), self.start_hour, self.end_hour)

    def active(self, index: pd.DatetimeIndex) -> pd.Series:
        """True at the instants that fall within the charge's period."""
        hours, days = local_clock(index, self.tz)
        mask = in_window(hours, self.start_hour, self.end_hour)
        if self.weekdays_only:
            mask &= days < 5
        return pd.Series(mask, index=check_utc_index(index), name=self.name)

    def period(self, index: pd.DatetimeIndex) -> np.ndarray:
        """The billing period of each instant: ``"YYYY-MM"`` of the tariff clock (``"run"`` for
        one period)."""
        index = check_utc_index(index)
        if self.billing == "run":
            return np.full(len(index), "run", dtype=object)
        local = index.tz_convert(check_tz(self.tz) or "UTC").tz_localize(None)
        return np.asarray(local.strftime("%Y-%m"), dtype=object)

    def floor(self, peaks: dict[str, float], period: str) -> float:
        """[W] the ratchet's floor for ``period``: ``ratchet`` times the highest of the peaks of
        the ``ratchet_months`` periods before it (``peaks``: ``{period: W}``)."""
        if not self.ratchet or self.billing == "run":
            return 0.0
        earlier = sorted(p for p in peaks if p < period)[-self.ratchet_months :]
        if not self.ratchet_months or not earlier:
            return 0.0
        return float(self.ratchet * max(peaks[p] for p in earlier))

    def bill(self, power: pd.Series) -> pd.DataFrame:
        """The bill per billing period of a power series [W] (each value the mean power of the
        interval it starts, e.g. the 15-minute window means): ``peak`` [W] inside the daily
        window, ``billed`` [W] (the peak or the ratchet's floor), ``cost`` [$]."""
        values = power.to_numpy(float)
        mask = self.active(power.index).to_numpy() & np.isfinite(values)
        periods = self.period(power.index)
        rows, peaks = [], {}
        for label in dict.fromkeys(periods):
            inside = mask & (periods == label)
            peak = float(np.max(values[inside])) if inside.any() else 0.0
            billed = max(peak, self.floor(peaks, label))
            peaks[label] = peak
            rows.append((label, peak, billed, self.price * billed))
        frame = pd.DataFrame(rows, columns=["period", "peak", "billed", "cost"])
        return frame.set_index("period")

    def cost(self, power: pd.Series) -> float:
        """Charge [$] for a power series [W]: the sum over billing periods of price times the
        billed peak (see :meth:`bill`)."""
        if len(power) == 0:
            return 0.0
        return float(self.bill(power)["cost"].sum())
