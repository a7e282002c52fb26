"""Internal loads: the weekday office builder and readers from CSV or a DataFrame."""

from __future__ import annotations

import numpy as np
import pandas as pd

from core.errors import DataError
from core.exodata._time import check_utc_index, local_clock

#: Default fraction of the peak per local hour 0..23 on weekdays (ASHRAE 90.1-style office:
#: lights, plugs and people together), and the constant fraction at night and on weekends.
OFFICE_WEEKDAY = (
    0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.3,  # 00-08
    0.9, 0.9, 0.9, 0.9, 0.8, 0.9, 0.9, 0.9,  # 08-16
    0.9, 0.5, 0.3, 0.2, 0.2, 0.1, 0.1, 0.1,  # 16-24
)  # fmt: skip
OFFICE_WEEKEND = 0.1


def office_schedule(
    index: pd.DatetimeIndex,
    tz: str | None = None,
    weekday: tuple[float, ...] = OFFICE_WEEKDAY,
    weekend: float = OFFICE_WEEKEND,
) -> pd.Series:
    """Fraction of peak load [1] at each instant, from local hour and weekday.

    Parameters
    ----------
    index : DatetimeIndex
        tz-aware instants; each takes the value of the local clock hour it falls in.
    tz : str, optional
        IANA zone of the building's clock (default UTC).
    weekday : tuple of 24 floats
        [1] fraction per hour Monday to Friday.
    weekend : float
        [1] fraction on Saturday and Sunday.
    """
    if len(weekday) != 24:
        raise DataError(
            "an office schedule needs one value per hour",
            expected="24 values",
            found=f"{len(weekday)} values",
        )
    hours, days = local_clock(index, tz)
    frac = np.asarray(weekday, float)[np.floor(hours).astype(int) % 24]
    frac = np.where(days >= 5, weekend, frac)
    return pd.Series(frac, index=check_utc_index(index), name="occ")


def office_loads(
    index: pd.DatetimeIndex,
    zone_areas: dict[str, float],
    peak_w_m2: float = 20.0,
    split: tuple[float, float, float] = (0.4, 0.4, 0.2),
    tz: str | None = None,
    schedule: pd.Series | None = None,
) -> pd.DataFrame:
    """Convective, radiative and latent internal gains of office zones [W].

    Parameters
    ----------
    index : DatetimeIndex
        UTC instants.
    zone_areas : dict
        zone -> floor area [m2].
    peak_w_m2 : float
        [W/m2] total internal gain at full occupancy.
    split : (float, float, float)
        [1] convective, radiative and latent fractions; they must sum to 1.
    tz : str, optional
        IANA zone of the office clock (default UTC).
    schedule : Series, optional
        [1] fraction of peak on ``index``; default :func:`office_schedule`.

    Returns
    -------
    DataFrame
        ``intConGai_<z> intRadGai_<z> intLatGai_<z>`` [W] for each zone.
    """
    index = check_utc_index(index)
    if len(split) != 3 or abs(sum(split) - 1.0) > 1e-9 or min(split) < 0:
        raise DataError(
            "the split of internal gains is invalid",
            expected="three non-negative fractions (convective, radiative, latent) summing to 1",
            found=str(tuple(split)),
        )
    bad = {z: a for z, a in zone_areas.items() if not (np.isfinite(a) and a > 0)}
    if not zone_areas or bad:
        raise DataError(
            "zone areas must be positive",
            expected="{zone: area [m2] > 0}",
            found=str(bad or zone_areas),
        )
    frac = office_schedule(index, tz) if schedule is None else schedule.reindex(index)
    total = frac.to_numpy(float) * peak_w_m2
    out = {}
    for zone, area in zone_areas.items():
        for stem, share in zip(("intConGai", "intRadGai", "intLatGai"), split, strict=True):
            out[f"{stem}_{zone}"] = total * area * share
    return pd.DataFrame(out, index=index)
