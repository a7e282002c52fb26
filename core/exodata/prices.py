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


@dataclass(frozen=True)
class DemandCharge:
    """A demand charge on the peak electric power within a daily local-time period."""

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

    def __post_init__(self) -> None:
        if not (np.isfinite(self.price) and self.price >= 0):
            raise DataError(
                f"demand charge '{self.name}' has an invalid price",
                expected="a price >= 0 [$/W]",
                found=str(self.price),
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

    def cost(self, power: pd.Series) -> float:
        """Charge [$] for a power series [W]: price times its peak within the period."""
        mask = self.active(power.index).to_numpy()
        if not mask.any():
            return 0.0
        return float(self.price * np.nanmax(power.to_numpy(float)[mask]))
