"""Fixtures for the systems tests: the sample FMU, a January week of real Chicago weather,
and hostile FMUs built once per session with gcc."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pandas as pd
import pytest
from systems_helpers import AREAS, zip_like

from core.exodata import derive_weather, office_loads, read_epw
from core.systems import sample_fmu_path
from core.systems.sample import EMULATOR_DIR, MODEL_IDENTIFIER, fmi_headers_dir, platform_tag


@pytest.fixture(scope="session")
def emulator_fmu() -> Path:
    return sample_fmu_path()


@pytest.fixture(scope="session")
def chicago_weather(chicago_epw):
    """Chicago TMY3 weather with solar position, sky temperature and facade irradiance."""
    weather, meta = read_epw(chicago_epw)
    weather = derive_weather(weather, meta["latitude"], meta["longitude"], meta["elevation"])
    return weather, meta


@pytest.fixture(scope="session")
def january(chicago_weather):
    """(exogenous frame, start, end, metadata) for a January week (Mon 9 - Mon 16 Jan, local)."""
    weather, meta = chicago_weather
    year = meta["year"]
    offset = pd.Timedelta(hours=meta["tz_offset_hours"])
    start = pd.Timestamp(year, 1, 9, tz="UTC") - offset
    end = start + pd.Timedelta(days=7)
    idx = pd.date_range(start - pd.Timedelta(days=1), end + pd.Timedelta(days=1), freq="600s")
    loads = office_loads(idx, AREAS, tz=meta["tz"] or "Etc/GMT+6")
    window = weather.loc[start - pd.Timedelta(days=1) : end + pd.Timedelta(days=1)]
    exo = pd.concat([window, loads], axis=1, sort=True)
    return exo, start, end, meta


# ---------------------------------------------------------------------------- hostile FMUs

HOSTILE_C = r"""
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "fmi2Functions.h"
fmi2Status emu_fmi2DoStep(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
static int calls = 0;
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean nsp) {
    if (++calls > 3) {
#if MODE == 1
        *(volatile int *)0 = 42;                     /* segfault */
#elif MODE == 2
        for (;;) sleep(1);                           /* never returns */
#elif MODE == 3
        for (;;) {                                   /* allocates without bound */
            char *p = malloc(16u << 20);
            memset(p, 1, 16u << 20);                 /* NULL when the limit hits: crash */
        }
#elif MODE == 5
        /* forge a reply on every descriptor: the socket keeps the caller's fd number, which is
           high when the test process has opened many files and sockets before */
        for (int fd = 3; fd < 4096; fd++) write(fd, "MPCS\xff\xff\xff\x7f{pickle?", 17);
        for (;;) sleep(1);
#elif MODE == 4
        for (;;) {                                   /* allocates, checks, reports an error */
            char *p = malloc(64u << 20);
            if (!p) return fmi2Error;
            memset(p, 1, 64u << 20);
        }
#endif
    }
    return emu_fmi2DoStep(c, t, h, nsp);
}
"""
HOSTILE_MODES = {"segfault": 1, "hang": 2, "memory": 3, "memory_checked": 4, "forged_reply": 5}


@pytest.fixture(scope="session")
def hostile_fmus(tmp_path_factory, emulator_fmu) -> dict[str, Path]:
    """The sample emulator with a doStep that misbehaves after 3 calls, one FMU per mode."""
    if not shutil.which("gcc") or not shutil.which("objcopy"):
        pytest.fail("gcc and objcopy are needed to build the hostile test FMUs")
    tmp = tmp_path_factory.mktemp("hostile")
    inc = ["-I", str(fmi_headers_dir()), "-I", str(EMULATOR_DIR)]
    emu_o = tmp / "emulator.o"
    subprocess.run(
        ["gcc", "-c", "-fPIC", "-O2", *inc, str(EMULATOR_DIR / "emulator.c"), "-o", str(emu_o)],
        check=True,
    )
    subprocess.run(
        ["objcopy", "--redefine-sym", "fmi2DoStep=emu_fmi2DoStep", str(emu_o)], check=True
    )
    (tmp / "hostile.c").write_text(HOSTILE_C)
    plat, ext = platform_tag()
    out = {}
    for name, mode in HOSTILE_MODES.items():
        lib = tmp / f"{name}{ext}"
        subprocess.run(
            ["gcc", "-shared", "-fPIC", "-O1", f"-DMODE={mode}", *inc, str(tmp / "hostile.c"),
             str(emu_o), "-o", str(lib), "-lm"],
            check=True,
        )  # fmt: skip
        out[name] = zip_like(
            emulator_fmu,
            tmp / f"{name}.fmu",
            {f"binaries/{plat}/{MODEL_IDENTIFIER}{ext}": lib.read_bytes()},
        )
    return out
