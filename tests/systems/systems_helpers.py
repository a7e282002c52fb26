"""Helpers shared by the systems tests (imported by name; pytest puts this folder on the path)."""

from __future__ import annotations

import os
import zipfile
from pathlib import Path

import pandas as pd

ZONES = ("wes", "hal", "eas")
AREAS = {"wes": 25.0, "hal": 20.0, "eas": 25.0}
HEATERS = [f"conHea_{z}" for z in ZONES]


def constant_controls(start, value: float | dict) -> pd.DataFrame:
    values = value if isinstance(value, dict) else {h: value for h in HEATERS}
    return pd.DataFrame({h: [float(values[h])] for h in HEATERS}, index=pd.DatetimeIndex([start]))


def zip_like(sample: Path, out: Path, replace: dict[str, bytes | None]) -> Path:
    """Copy ``sample`` to ``out``, replacing (bytes) or dropping (None) entries."""
    with zipfile.ZipFile(sample) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for info in src.infolist():
            if info.filename in replace:
                data = replace[info.filename]
                if data is not None:
                    dst.writestr(info.filename, data)
            else:
                dst.writestr(info.filename, src.read(info.filename))
        for name, data in replace.items():
            if data is not None and name not in src.namelist():
                dst.writestr(name, data)
    return out


def children_of_me() -> list[int]:
    """PIDs of live or zombie child processes of this test process (from /proc)."""
    me, kids = os.getpid(), []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if int(fields[1]) == me:
            kids.append(int(entry.name))
    return kids


def synthetic_weather(
    start, days: float, TOut, TSky=None, wind: float = 3.0, step: float = 3600.0, gains: float = 0.0
) -> pd.DataFrame:
    """Weather without sun on a regular grid; ``TOut``/``TSky`` are numbers or functions of
    the elapsed time [s] -> [K]. Internal gains are ``gains`` [W] per zone and kind."""
    import numpy as np

    idx = pd.date_range(start, start + pd.Timedelta(days=days), freq=pd.Timedelta(seconds=step))
    t = (idx - idx[0]).total_seconds().to_numpy()
    tout = TOut(t) if callable(TOut) else np.full(len(t), float(TOut))
    tsky = tout if TSky is None else (TSky(t) if callable(TSky) else np.full(len(t), float(TSky)))
    frame = pd.DataFrame(
        {
            "weaTDryBul": tout,
            "weaTBlaSky": tsky,
            "weaHGloHor": 0.0,
            "weaHDirNor": 0.0,
            "weaHDifHor": 0.0,
            "weaHHorIR": 0.0,
            "weaWinSpe": wind,
            "weaRelHum": 0.5,
        },
        index=idx,
    )
    for z in ZONES:
        for kind in ("intConGai", "intRadGai", "intLatGai"):
            frame[f"{kind}_{z}"] = gains
    return frame


SIGMA = 5.670374419e-8


def envelope_ua(p: dict, zone: str, TOut: float, wind: float) -> float:
    """Exterior conductance of a zone [W/K] from the constructions documented in EMULATOR.md,
    with the sky and the ground at the outdoor temperature (an independent hand calculation:
    series resistances of the layers and films, parallel paths, infiltration)."""
    hc = 4.0 + 4.0 * wind
    hr = 4.0 * p["epsExt"] * SIGMA * TOut**3
    r_wall = 1 / (hc + hr) + 0.10 / 0.89 + p["dInsWal"] / p["kIns"] + 0.15 / 1.4 + 1 / p["hIn"]
    r_roof = 1 / (hc + hr) + p["dInsRoo"] / p["kIns"] + 0.18 / 1.4 + 1 / p["hIn"]
    r_slab = 1 / p["hIn"] + 0.15 / 1.4 + p["dInsSla"] / p["kIns"] + 1.0 / 1.3
    area = p[f"AFlo_{zone}"]
    win = p.get(f"AWin_{zone}", 0.0)
    ach = p[f"ach_{zone}"] + p["achWin"] * wind
    return (
        (p[f"AWal_{zone}"] - win) / r_wall
        + area / r_roof
        + area / r_slab
        + win * p["UWin"]
        + 1.2 * 1006.0 * area * p["hRoo"] * ach / 3600.0
    )


def compile_test_fmu(tmp: Path, model_id: str, xml: str, c_source: str, fmi: int = 2) -> Path:
    """Compile ``c_source`` (which defines what the test uses) into ``tmp/<model_id>.fmu``.

    fmpy binds every function of the FMI API when it loads a binary, so the functions the
    source does not define are added as stubs that return ``fmi2Error``/``fmi3Error`` (3);
    the names come from fmpy's own wrapper classes.
    """
    import inspect
    import re
    import subprocess

    import fmpy
    from fmpy import fmi2, fmi3

    from core.systems.sample import fmi_headers_dir

    prefix = f"fmi{fmi}"
    classes = (fmi3.FMU3Model, fmi3.FMU3Slave) if fmi == 3 else (fmi2.FMU2Model, fmi2.FMU2Slave)
    wanted = {n for cls in classes for n, _ in inspect.getmembers(cls) if n.startswith(prefix)}
    defined = set(re.findall(rf"\b({prefix}\w+)\s*\([^;{{]*\)\s*{{", c_source))
    stubs = "".join(f"int {n}(void) {{ return 3; }}\n" for n in sorted(wanted - defined))
    (tmp / f"{model_id}.c").write_text(c_source)
    (tmp / f"{model_id}_stubs.c").write_text(stubs)
    lib = tmp / f"{model_id}{fmpy.sharedLibraryExtension}"
    subprocess.run(
        ["gcc", "-shared", "-fPIC", "-O2", "-I", str(fmi_headers_dir()), str(tmp / f"{model_id}.c"),
         str(tmp / f"{model_id}_stubs.c"), "-o", str(lib), "-lm"],
        check=True,
    )  # fmt: skip
    platform = fmpy.platform_tuple if fmi == 3 else fmpy.platform
    fmu = tmp / f"{model_id}.fmu"
    with zipfile.ZipFile(fmu, "w") as zf:
        zf.writestr("modelDescription.xml", xml)
        zf.write(lib, f"binaries/{platform}/{lib.name}")
    return fmu
