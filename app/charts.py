"""Plotly figures of core time series: display units on the axes, local time on the time axis.

Core frames are UTC, glossary names, base units. Here (the display boundary) each column is
converted with :func:`core.units.convert` to the unit the user picked and the index is shown in
the site's time zone. Nothing is computed beyond that; long series are thinned for drawing
only (:func:`core.display.downsample`, min-max per bucket).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import pandas as pd
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from core.display import downsample
from core.errors import DataError
from core.units import convert
from core.variables import base_unit_of, plain_label

# Base unit -> display unit, by the user's two choices (temperature, power).
_DISPLAY = {
    "K": lambda t, p: t,
    "W": lambda t, p: p,
    "J": lambda t, p: "kWh",
    "$/J": lambda t, p: "$/kWh",
    "$/W": lambda t, p: "$/kW",
    "Pa": lambda t, p: "kPa",
    "rad": lambda t, p: "deg",
    "1": lambda t, p: "1",
    "kg/J": lambda t, p: "kg/kWh",
}


def display_unit(base: str, temp_unit: str = "degC", power_unit: str = "kW") -> str:
    """Display unit for a base unit given the user's temperature and power choices."""
    pick = _DISPLAY.get(base)
    return pick(temp_unit, power_unit) if pick else base


#: Recorded series named after a glossary variable: ``pred:TZon_zone-1`` (the MPC's one-step
#: prediction) has the variable's unit; ``peak:<charge>`` is the running demand-charge peak [W].
#: (``err:`` series are differences: they stay in base units, an offset unit would shift them.)
_PREFIXED = {"pred:": None, "peak:": "W"}


def _base(column: str) -> str:
    for prefix, unit in _PREFIXED.items():
        if column.startswith(prefix):
            if unit is not None:
                return unit
            column = column[len(prefix) :]
            break
    try:
        return base_unit_of(column)
    except DataError:  # a column outside the glossary (e.g. a KPI) is plotted as is
        return "1"


_PREFIX_WORDS = {"pred:": "MPC prediction", "err:": "error", "peak:": "running peak"}


def series_label(column: str) -> str:
    """The plain name of a plotted column: ``pred:TZon_zone-1`` -> ``Zone air temperature
    (zone 1), MPC prediction``; a name outside the glossary is shown as it is."""
    for prefix, words in _PREFIX_WORDS.items():
        if column.startswith(prefix):
            return f"{plain_label(column[len(prefix) :])}, {words}"
    return plain_label(column)


def to_display(
    frame: pd.DataFrame, tz: str | None, temp_unit: str = "degC", power_unit: str = "kW"
) -> tuple[pd.DataFrame, dict[str, str]]:
    """Copy of ``frame`` in display units with a local-time index; also ``{column: unit}``."""
    out = pd.DataFrame(index=frame.index)
    units: dict[str, str] = {}
    for col in frame.columns:
        base = _base(col)
        unit = display_unit(base, temp_unit, power_unit)
        values = pd.to_numeric(frame[col], errors="coerce")
        out[col] = convert(values, base, unit) if unit != base else values
        units[col] = unit
    if isinstance(out.index, pd.DatetimeIndex) and tz:
        idx = out.index if out.index.tz is not None else out.index.tz_localize("UTC")
        out.index = idx.tz_convert(tz)
    return out, units


def _axis(index: pd.Index):
    """The x values of a trace: a local-time index as naive wall-clock ``datetime64`` (what
    plotly.js draws for an offset-carrying stamp anyway), so plotly keeps a numpy array instead
    of deep-copying one ``Timestamp`` object per point (seconds for 100k points)."""
    if isinstance(index, pd.DatetimeIndex):
        return (index.tz_localize(None) if index.tz is not None else index).to_numpy()
    return index


def timeseries(
    frame: pd.DataFrame,
    columns: Iterable[str] | None = None,
    *,
    tz: str | None = None,
    temp_unit: str = "degC",
    power_unit: str = "kW",
    title: str = "",
    band: Sequence[tuple[str, str]] = (),
    step_columns: Iterable[str] = (),
    height_per_row: int = 220,
) -> go.Figure:
    """One subplot row per display unit, shared local-time x axis.

    Parameters
    ----------
    frame
        UTC-indexed frame in base units with glossary column names.
    columns
        Columns to plot (default all numeric columns).
    tz
        IANA time zone of the site for the time axis (UTC if ``None``).
    band
        Pairs ``(lower, upper)`` of columns drawn as a shaded band (e.g. the comfort band).
    step_columns
        Columns drawn as steps (controls, prices: values held over each interval).
    """
    columns = list(columns) if columns is not None else list(frame.columns)
    band_cols = {c for pair in band for c in pair}
    wanted = [c for c in dict.fromkeys([*columns, *band_cols]) if c in frame.columns]
    units = {c: display_unit(_base(c), temp_unit, power_unit) for c in wanted}
    rows = list(dict.fromkeys(units[c] for c in wanted))

    def piece(cols: list[str]) -> tuple[pd.DataFrame, object]:
        """``cols`` downsampled together (a trace, or the two edges of a band), in display
        units, with their own x values: each trace keeps its own few thousand points."""
        shown, _ = to_display(downsample(frame[cols]), tz, temp_unit, power_unit)
        return shown, _axis(shown.index)

    fig = make_subplots(rows=max(len(rows), 1), cols=1, shared_xaxes=True, vertical_spacing=0.06)
    steps = set(step_columns)
    for lo, hi in band:
        if lo not in wanted or hi not in wanted:
            continue
        shown, x = piece([lo, hi])
        r = rows.index(units[lo]) + 1
        fig.add_trace(
            go.Scatter(
                x=x,
                y=shown[hi],
                name=hi,
                line={"width": 0},
                showlegend=False,
                line_shape="hv",
                hoverinfo="skip",
            ),
            row=r,
            col=1,
        )
        fig.add_trace(
            go.Scatter(
                x=x,
                y=shown[lo],
                name=f"comfort band ({series_label(lo)} .. {series_label(hi)})",
                meta=f"{lo}..{hi}",
                fill="tonexty",
                fillcolor="rgba(46, 160, 67, 0.18)",
                line={"width": 0},
                line_shape="hv",
            ),
            row=r,
            col=1,
        )
    for col in columns:
        if col not in wanted or col in band_cols:
            continue
        shown, x = piece([col])
        r = rows.index(units[col]) + 1
        fig.add_trace(
            go.Scatter(
                x=x,
                y=shown[col],
                name=f"{series_label(col)} [{units[col]}]",
                meta=col,
                mode="lines",
                line_shape="hv" if col in steps else "linear",
            ),
            row=r,
            col=1,
        )
    for i, unit in enumerate(rows, start=1):
        fig.update_yaxes(title_text=f"[{unit}]", row=i, col=1)
    fig.update_xaxes(title_text=f"local time ({tz or 'UTC'})", row=max(len(rows), 1), col=1)
    legend_rows = math.ceil(len(fig.data) / 5)
    fig.update_layout(
        title=title or None,
        height=max(height_per_row * max(len(rows), 1), 260) + 22 * legend_rows,
        margin={"l": 60, "r": 20, "t": (45 if title else 15) + 22 * legend_rows, "b": 40},
        legend={"orientation": "h", "y": 1.0, "yanchor": "bottom", "x": 0},
        hovermode="x unified",
    )
    return fig


def measured_vs_predicted(
    measured: pd.Series,
    predicted: pd.Series,
    *,
    tz: str | None,
    temp_unit: str = "degC",
    power_unit: str = "kW",
    title: str = "",
) -> go.Figure:
    """Measured and predicted series of one output on one axis."""
    frame = downsample(pd.DataFrame({"measured": measured, "predicted": predicted}))
    base = _base(str(measured.name))
    unit = display_unit(base, temp_unit, power_unit)
    shown = frame.apply(lambda s: convert(s, base, unit) if unit != base else s)
    if tz and isinstance(shown.index, pd.DatetimeIndex):
        shown.index = shown.index.tz_convert(tz)
    x = _axis(shown.index)
    fig = go.Figure()
    name = str(measured.name)
    fig.add_trace(
        go.Scatter(x=x, y=shown["measured"], name="measured", mode="lines", meta=name)
    )
    fig.add_trace(
        go.Scatter(
            x=x, y=shown["predicted"], name="predicted", line={"dash": "dash"}, meta=name
        )
    )
    fig.update_layout(
        title=title or None,
        height=280,
        margin={"l": 60, "r": 20, "t": 70 if title else 40, "b": 40},
        yaxis_title=f"{series_label(name)} [{unit}]",
        xaxis_title=f"local time ({tz or 'UTC'})",
        legend={"orientation": "h", "y": 1.0, "yanchor": "bottom", "x": 0},
    )
    return fig


def bars(values: pd.DataFrame, unit: str, title: str = "") -> go.Figure:
    """Grouped bars: one group per row (e.g. KPI), one bar per column (e.g. run)."""
    fig = go.Figure()
    for col in values.columns:
        fig.add_trace(go.Bar(x=list(values.index), y=values[col], name=str(col)))
    fig.update_layout(
        barmode="group",
        title=title or None,
        yaxis_title=f"[{unit}]",
        height=300,
        margin={"l": 60, "r": 20, "t": 70 if title else 40, "b": 40},
    )
    return fig


def overlay(
    frame: pd.DataFrame,
    variable: str,
    labels: dict,
    *,
    tz: str | None,
    temp_unit: str = "degC",
    power_unit: str = "kW",
    title: str = "",
) -> go.Figure:
    """One variable of several runs (a column per run) on one axis.

    ``frame``'s index is UTC time, or a ``Timedelta`` (time since each run's start) when the
    runs cover different periods; ``labels`` maps a column to its legend text.
    """
    base = _base(variable)
    unit = display_unit(base, temp_unit, power_unit)
    frame = downsample(frame.dropna(how="all"))  # runs aligned on a shared index: own samples
    fig = go.Figure()
    elapsed = isinstance(frame.index, pd.TimedeltaIndex)
    x = frame.index.total_seconds() / 3600 if elapsed else frame.index
    if not elapsed and tz and isinstance(frame.index, pd.DatetimeIndex):
        x = frame.index.tz_convert(tz)
    x = _axis(x)
    for col in frame.columns:
        values = pd.to_numeric(frame[col], errors="coerce")
        y = convert(values, base, unit) if unit != base else values
        fig.add_trace(go.Scatter(x=x, y=y, name=str(labels.get(col, col)), mode="lines"))
    fig.update_layout(
        title=title or None,
        height=320,
        margin={"l": 60, "r": 20, "t": 70 if title else 40, "b": 40},
        yaxis_title=f"{series_label(variable)} [{unit}]",
        xaxis_title="time since the run's start [h]" if elapsed else f"local time ({tz or 'UTC'})",
        legend={"orientation": "h", "y": 1.0, "yanchor": "bottom", "x": 0},
        hovermode="x unified",
    )
    return fig
