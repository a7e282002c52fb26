"""The column-mapping table for an uploaded CSV: variable and unit per column, time settings.

Pre-filled by :func:`core.exodata.suggest_mapping`; the user edits it in dropdowns. What it
returns goes as is to :func:`core.exodata.read_csv`.
"""

from __future__ import annotations

from dataclasses import dataclass
from zoneinfo import available_timezones

import pandas as pd
import streamlit as st

from app import cached, state, ui
from core.exodata.formats import UPLOAD_TYPES
from core.exodata.mapping import zones_of
from core.variables import label_with_code, names

IGNORE = "(ignore)"
DETECT = "(detect)"
FROM_SITE = "from the site's coordinates"

# Units a user may pick for a column (the readers parse any of them; see core.units).
UNIT_CHOICES = (
    "K",
    "degC",
    "degF",
    "W",
    "kW",
    "Btuh",
    "kBtuh",
    "W/m2",
    "Btu/(h.sf)",
    "1",
    "percent",
    "Pa",
    "kPa",
    "hPa",
    "inHg",
    "m/s",
    "mph",
    "km/h",
    "rad",
    "deg",
    "J",
    "kWh",
    "$/J",
    "$/kWh",
    "cents/kWh",
    "$/W",
    "$/kW",
    "W/sf",
    "m",
    "ft",
    "kg/kWh",
)

_TIME_FORMATS = (
    DETECT,
    "%Y-%m-%d %H:%M",
    "%Y-%m-%d %H:%M:%S",
    "%m/%d/%Y %H:%M",
    "%d/%m/%Y %H:%M",
    "%m/%d/%Y %I:%M %p",
    "epoch_s",
    "epoch_ms",
)


@dataclass(frozen=True)
class Mapping:
    """What the user chose for one CSV."""

    column_map: tuple[tuple[str, str, str], ...]
    """``(column, variable, unit)`` per mapped column."""
    time_column: str | None
    time_format: str | None
    tz: str | None
    """Zone of naive time stamps: an IANA name, ``"UTC"`` or ``"from_geography"``."""
    latitude: float | None = None
    """[deg] site, used with ``tz="from_geography"``."""
    longitude: float | None = None
    """[deg] site, used with ``tz="from_geography"``."""
    sheet: str | None = None
    """The sheet of a workbook (``None``: the first, or not a workbook)."""

    def reader_args(self) -> tuple:
        """Positional arguments of :func:`app.cached.read_csv` after ``sha, name``."""
        return (
            self.column_map,
            self.time_column,
            self.time_format,
            self.tz,
            self.latitude,
            self.longitude,
            self.sheet,
        )


@st.cache_data(show_spinner=False)
def _zones() -> list[str]:
    return sorted(available_timezones())


def variable_choices(zones: tuple[str, ...], kinds: tuple[str, ...] | None = None) -> list[str]:
    """Glossary names offered in the variable dropdown (per-zone names over ``zones``)."""
    if kinds is None:
        found = names(zones=zones)
    else:
        found = [n for kind in kinds for n in names(kind, zones=zones)]
    return [IGNORE, *dict.fromkeys(found)]


def _index(options: list, value, default: int = 0) -> int:
    return options.index(value) if value in options else default


def mapping_ui(
    page: str,
    sha: str,
    name: str,
    *,
    zones: tuple[str, ...],
    site: dict,
    kinds: tuple[str, ...] | None = None,
    kept: Mapping | None = None,
) -> Mapping | None:
    """Show the mapping table for a stored CSV; return the user's :class:`Mapping`.

    The table starts from ``kept`` (the mapping kept with the study, edited again) or else from
    :func:`core.exodata.suggest_mapping`. Zones named by the suggestion are offered beside the
    study's. Returns ``None`` (with a sentence on the page) while nothing is mapped.
    """
    sheets = cached.list_sheets(sha, name)
    sheet = None
    if len(sheets) > 1:
        sheet = st.selectbox(
            "Sheet",
            sheets,
            index=_index(sheets, kept.sheet if kept else None),
            key=state.widget_key(page, f"sheet.{sha[:12]}"),
            help="The workbook has several sheets: pick the one that holds the data.",
        )
    elif sheets:
        sheet = sheets[0]
    columns, sample = cached.peek_csv(sha, name, sheet)
    suggested = cached.suggest_mapping(tuple(columns), sample)
    if kept is not None:
        suggested = {c: (None, None) for c in columns} | {
            c: (v, u) for c, v, u in kept.column_map
        }
    offered = tuple(dict.fromkeys([*zones, *zones_of(suggested)]))
    choices = variable_choices(offered, kinds)
    st.caption(
        ("The mapping kept with the study; change it here and keep it again. "
         if kept is not None else "Pre-filled from the column names and values. ")
        + f"Pick the variable and the unit of each column, or '{IGNORE}' to leave it out."
    )  # fmt: skip
    head = st.columns([3, 2, 3, 2])
    for col, title in zip(head, ["CSV column", "first value", "variable", "unit"], strict=True):
        col.markdown(f"**{title}**")
    edited = []
    for i, col in enumerate(columns):
        var, unit = suggested.get(col, (None, None))
        var = var if var in choices else IGNORE
        units = list(UNIT_CHOICES)
        if unit and unit not in units:
            units.insert(0, unit)
        example = sample[col].iloc[0] if col in sample and len(sample) else ""
        c1, c2, c3, c4 = st.columns([3, 2, 3, 2], vertical_alignment="center")
        c1.markdown(f"`{col}`")
        c2.caption(str(example))
        picked_var = c3.selectbox(
            f"variable of {col}",
            choices,
            index=choices.index(var),
            format_func=label_with_code,
            key=state.widget_key(page, f"map.{sha[:12]}.{i}.var"),
            label_visibility="collapsed",
        )
        picked_unit = c4.selectbox(
            f"unit of {col}",
            ["", *units],
            index=(["", *units]).index(unit or ""),
            key=state.widget_key(page, f"map.{sha[:12]}.{i}.unit"),
            label_visibility="collapsed",
        )
        edited.append((str(col), picked_var, picked_unit))
    c1, c2, c3 = st.columns(3)
    time_options = [DETECT, *columns]
    time_column = c1.selectbox(
        "Time column",
        time_options,
        index=_index(time_options, kept.time_column if kept else None),
        key=state.widget_key(page, f"timecol.{sha[:12]}"),
        help=f"'{DETECT}' takes the first column named like Time, Timestamp or Date.",
    )
    time_column = None if time_column == DETECT else time_column
    time_format = c2.selectbox(
        "Time format",
        _TIME_FORMATS,
        index=_index(list(_TIME_FORMATS), kept.time_format if kept else None),
        key=state.widget_key(page, f"timefmt.{sha[:12]}"),
        help="'(detect)' recognises ISO 8601 and other common layouts; epoch_s and epoch_ms "
        "are seconds or milliseconds since 1970-01-01 UTC.",
    )
    zone_options = [FROM_SITE, "UTC", *_zones()]
    tz_pick = c3.selectbox(
        "Time zone of the time stamps",
        zone_options,
        index=_index(zone_options, kept.tz if kept else None),
        key=state.widget_key(page, f"tz.{sha[:12]}"),
        help="Local clock time with daylight saving is handled; the data is kept in UTC.",
    )
    lat, lon = site.get("latitude"), site.get("longitude")
    if tz_pick == FROM_SITE:
        if lat is None or lon is None:
            st.warning(
                "The site has no coordinates yet: load its weather on **Site and weather**, "
                "enter them, or pick a time zone here."
            )
            return None
        tz = "from_geography"
    else:
        tz = tz_pick
    mapped = tuple(
        (col, var, unit or "") for col, var, unit in edited if var != IGNORE and col != time_column
    )
    if not mapped:
        st.warning("No column is mapped to a variable yet: pick one in the table above.")
        return None
    missing_unit = [c for c, _v, u in mapped if not u]
    if missing_unit:
        st.warning(f"Pick a unit for {', '.join(missing_unit)}.")
        return None
    return Mapping(
        column_map=mapped,
        time_column=time_column,
        time_format=None if time_format == DETECT else time_format,
        tz=tz,
        latitude=lat,
        longitude=lon,
        sheet=sheet,
    )


def issues_ui(meta: dict, what: str) -> None:
    """List the data issues a reader found, in its own words."""
    issues = list(meta.get("issues") or [])
    if not issues:
        st.success(f"No gaps, outliers, duplicates or clock problems found in the {what}.")
        return
    st.markdown(f"**What was found in the {what} and what was done about it**")
    st.markdown("\n".join(f"- {text}" for text in issues))


@dataclass(frozen=True)
class MappedCSV:
    """An uploaded CSV, stored, mapped by the user and read by core (UTC, base units)."""

    sha: str
    name: str
    mapping: Mapping
    frame: pd.DataFrame
    meta: dict


def mapped_csv_ui(
    page: str,
    key: str,
    label: str,
    caption: str,
    *,
    zones: tuple[str, ...],
    site: dict,
    kinds: tuple[str, ...],
    what: str,
    map_key: str | None = None,
    kept: tuple[str, str, Mapping] | None = None,
) -> MappedCSV | None:
    """Upload a CSV, map its columns, read it with :func:`core.exodata.read_csv` and list the
    data issues found; ``None`` until a file is uploaded and mapped (or when reading failed: the
    sentence is on the page). ``map_key`` names the mapping table's widgets (``page.map_key``).

    ``kept`` is ``(sha256, file name, mapping)`` of the file the study keeps for this purpose:
    without an upload, its mapping is shown again to be edited (the file is read back from the
    store, nothing to upload again)."""
    upload = st.file_uploader(
        label, type=list(UPLOAD_TYPES), key=state.widget_key(page, key), help=ui.upload_note("CSV")
    )
    st.caption(ui.upload_note(caption))
    if upload is None and kept is None:
        return None
    what_file = upload.name if upload is not None else kept[1]
    with ui.guard(f"reading {what_file}"):
        previous = None
        if upload is not None:
            sha, name = cached.put_upload(upload, "csv")
            if kept is not None and kept[0] == sha:
                previous = kept[2]  # the same file again: start from what was kept
        else:
            sha, name, previous = kept
            st.caption(f"Mapping of **{name}** as kept with the study (read from the store).")
        table = f"{page}.{map_key or key}"
        chosen = mapping_ui(
            table, sha, name, zones=zones, site=site, kinds=kinds, kept=previous
        )
        if chosen is None:
            return None
        frame, meta = cached.read_csv(sha, name, *chosen.reader_args())
        issues_ui(meta, what)
        return MappedCSV(sha, name, chosen, frame, meta)
    return None


def kept_source(scenario, source: str, sha_of) -> tuple[str, str, Mapping] | None:
    """``(sha256, file name, Mapping)`` of the CSV source ``source`` the study keeps, for
    :func:`mapped_csv_ui` to edit again; ``None`` when the study has no such CSV.
    ``sha_of(source)`` gives ``(sha256, file name)`` (a file on disk is put in the store)."""
    src = scenario.sources.get(source)
    if src is None or src.kind != "csv":
        return None
    sha, name = sha_of(source)
    mapping = Mapping(
        column_map=tuple((c, s.variable, s.unit) for c, s in (src.column_map or {}).items()),
        time_column=src.time_column,
        time_format=src.time_format,
        tz=src.tz,
        latitude=scenario.site.latitude,
        longitude=scenario.site.longitude,
        sheet=src.sheet,
    )
    return sha, name, mapping
