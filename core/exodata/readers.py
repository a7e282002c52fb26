"""The other MPCPy data kinds from CSV or a DataFrame: internal loads, controls, other inputs,
prices and constraints. Each is :func:`core.exodata.read_csv` (or ``from_frame``) with a check
that the mapped variables are of the right kind.
"""

from __future__ import annotations

import pandas as pd

from core.errors import DataError
from core.exodata._source import source_name
from core.exodata.constraints import KINDS, Constraint
from core.exodata.tabular import from_frame, read_csv
from core.units import base_unit, check_quantity, convert
from core.variables import lookup, split_zone

_GAINS = ("intConGai", "intRadGai", "intLatGai", "intGai", "occ")


def _read(source, column_map, kw):
    if isinstance(source, pd.DataFrame):
        return from_frame(source, column_map, **kw)
    return read_csv(source, column_map, **kw)


def _name(source) -> str:
    return "<DataFrame>" if isinstance(source, pd.DataFrame) else source_name(source)


def _lookup(source, column, variable):
    """The glossary entry of ``variable``; an unknown name names the file and the column."""
    try:
        return lookup(variable)
    except DataError as exc:
        raise DataError(
            exc.message, file=_name(source), column=str(column), expected=exc.expected,
            found=exc.found,
        ) from None  # fmt: skip


def _check_kind(source, column_map, allowed, what: str, test) -> None:
    for col, spec in column_map.items():
        variable = spec if isinstance(spec, str) else spec[0]
        var = _lookup(source, col, variable)
        if not test(var):
            raise DataError(
                f"column '{col}' is mapped to {variable}, which is not {what}",
                file=_name(source),
                column=str(col),
                expected=allowed,
                found=variable,
            )


def is_per_area(unit) -> bool:
    """True for a unit of power per floor area (``W/m2``, ``W/ft2``, ``Btu/(h.ft2)``...)."""
    if unit in (None, ""):
        return False
    try:
        return base_unit(str(unit)) == "W/m2"
    except DataError:
        return False


def read_internal_loads(
    source, column_map, zone_areas=None, **kw
) -> tuple[pd.DataFrame, dict]:
    """Internal gains per zone (``intConGai_<z> intRadGai_<z> intLatGai_<z>`` [W]).

    A column in a unit of power per floor area (``W/m2``, ``W/ft2``..., as MPCPy's gain files
    are) is multiplied by the floor area of its variable's zone from ``zone_areas``
    (``{zone: m2}``), giving W. Without the zone's area such a column is a :class:`DataError`
    naming it. The metadata's ``per_area`` says which columns were scaled, by what area.
    """
    _check_kind(
        source,
        column_map,
        "intConGai_<z>, intRadGai_<z>, intLatGai_<z>, intGai_<z> or occ_<z>",
        "an internal load",
        lambda v: v.name.split("_")[0] in _GAINS,
    )
    per_area, plain = {}, {}
    for col, spec in column_map.items():
        variable, unit = (spec, None) if isinstance(spec, str) else tuple(spec)[:2]
        if not is_per_area(unit):
            plain[col] = spec
            continue
        zone = split_zone(variable)[1]
        areas = dict(zone_areas or {})
        if zone is None or zone not in areas:
            raise DataError(
                f"column '{col}' is in {unit}, a gain per floor area, and needs the floor area "
                f"of zone '{zone}' to give {variable} in W",
                file=_name(source),
                column=str(col),
                expected=f"zone_areas with '{zone}' [m2]",
                found=f"zone areas for {sorted(areas)}" if areas else "no zone_areas",
            )
        area = float(areas[zone])
        if not area > 0:
            raise DataError(
                f"the floor area of zone '{zone}' must be positive",
                file=_name(source), column=str(col), expected="an area > 0 [m2]",
                found=str(areas[zone]),
            )  # fmt: skip
        per_area[col] = (variable, str(unit), area)
    if not per_area:
        return _read(source, column_map, kw)
    table, meta = _read(source, plain, {**kw, "raw_columns": tuple(per_area)})
    for col, (variable, unit, area) in per_area.items():
        watts = convert(table[col].astype(float), unit, "W/m2") * area
        table = table.drop(columns=[col])
        table[variable] = watts.rename(variable)
    meta["per_area"] = {
        col: {"variable": v, "unit": u, "area_m2": a} for col, (v, u, a) in per_area.items()
    }
    return table, meta


def read_controls(source, column_map, **kw) -> tuple[pd.DataFrame, dict]:
    """Control signals (``conHea_<z>`` [1], ``QHea_<z>`` [W], set points [K]...)."""
    _check_kind(
        source,
        column_map,
        "a control such as conHea_<z>",
        "a control",
        lambda v: v.kind == "control",
    )
    return _read(source, column_map, kw)


def read_other_inputs(source, column_map, **kw) -> tuple[pd.DataFrame, dict]:
    """Any other glossary inputs (measured powers, zone temperatures, occupancy...)."""
    return _read(source, column_map, kw)


def read_prices(source, column_map, **kw) -> tuple[pd.DataFrame, dict]:
    """Energy price ``price`` [$/J], demand price ``priceDem`` [$/W], ``emiFac`` [kg/J]."""
    _check_kind(
        source, column_map, "price, priceDem or emiFac", "a price", lambda v: v.kind == "price"
    )
    return _read(source, column_map, kw)


def read_constraints(
    source, constraint_map: dict[str, tuple], **kw
) -> tuple[list[Constraint], dict]:
    """Constraints from columns of bounds.

    Parameters
    ----------
    source : path, buffer or DataFrame
        The table (time column as for :func:`read_csv`).
    constraint_map : dict
        ``{column: (variable, kind, unit)}`` or ``(variable, kind, unit, weight)`` for soft
        bounds, e.g. ``{"Tmin_zone1": ("TZon_z1", "GTE", "degC")}``. Rate bounds (``dGTE``,
        ``dLTE``) take a rate unit such as ``K/h``; ``initial`` and ``final`` take the first
        and last value of the column.

    Returns
    -------
    (list of Constraint, dict)
        Bounds in base units on the UTC index, and the reader's metadata.
    """
    specs = []
    for col, spec in constraint_map.items():
        if not isinstance(spec, tuple | list) or len(spec) not in (3, 4):
            raise DataError(
                "a constraint column is mapped badly",
                file=_name(source),
                column=str(col),
                expected="(variable, kind, unit) or (variable, kind, unit, weight)",
                found=str(spec),
            )
        variable, kind, unit = spec[:3]
        weight = spec[3] if len(spec) == 4 else None
        if kind not in KINDS or kind == "cyclic":
            raise DataError(
                f"unknown constraint kind for column '{col}'",
                file=_name(source),
                column=str(col),
                expected=", ".join(k for k in KINDS if k != "cyclic"),
                found=repr(kind),
            )
        var = _lookup(source, col, variable)
        if kind in ("dGTE", "dLTE"):
            target, unit_text = f"{var.unit}/s", f"a rate unit such as {var.unit}/h"
        else:
            target, unit_text = var.unit, f"a unit of {var.quantity}"
        try:
            if kind not in ("dGTE", "dLTE"):
                check_quantity(unit, var.quantity, column=str(col))
            convert(1.0, unit, target)  # validates the unit before reading the file
        except DataError as exc:
            raise type(exc)(
                exc.message, file=_name(source), column=str(col), expected=unit_text,
                found=exc.found,
            ) from None  # fmt: skip
        specs.append((col, variable, kind, weight, unit, target))
    raw = tuple(dict.fromkeys(s[0] for s in specs))
    if isinstance(source, pd.DataFrame):
        table, meta = from_frame(source, {}, raw_columns=raw, **kw)
    else:
        table, meta = read_csv(source, {}, raw_columns=raw, **kw)
    out: list[Constraint] = []
    for col, variable, kind, weight, unit, target in specs:
        series = convert(table[col], unit, target)
        if kind in ("initial", "final"):
            valid = series.dropna()
            if valid.empty:
                raise DataError(
                    f"a constraint column has no values for its {kind} value",
                    file=meta["file"],
                    column=str(col),
                    expected="at least one number",
                    found=f"{len(series)} empty cells",
                )
            value = float(valid.iloc[0] if kind == "initial" else valid.iloc[-1])
        else:
            value = series.rename(variable)
        out.append(Constraint(variable, kind, value, weight))
    meta["constraints"] = {s[0]: {"variable": s[1], "kind": s[2], "unit": s[4]} for s in specs}
    return out, meta
