"""Malformed and hostile FMU archives: every class is a typed FMUArchiveError with one
sentence (issue 13's archive classes), identical duplicate entries are accepted."""

from __future__ import annotations

import struct
import warnings
import zipfile
import zlib

import pytest

from core.errors import FMUArchiveError
from core.systems import inspect_fmu
from core.systems.archive import check_archive, safe_extract


def _sample_entries(emulator_fmu) -> list[tuple[str, bytes]]:
    with zipfile.ZipFile(emulator_fmu) as zf:
        return [(i.filename, zf.read(i)) for i in zf.infolist()]


def _write(path, entries, method=zipfile.ZIP_DEFLATED):
    with zipfile.ZipFile(path, "w", method) as zf:
        for name, data in entries:
            if name.endswith("/"):
                zf.writestr(zipfile.ZipInfo(name), b"")
            else:
                zf.writestr(zipfile.ZipInfo(name), data, compress_type=method)
    return path


def _renamed(entries, new_name):
    return [(new_name if n == "modelDescription.xml" else n, d) for n, d in entries]


def _patch_headers(raw: bytes, name: bytes, local_at: int, central_at: int, fmt: str, value):
    """Overwrite a field of the local and central headers of the entry called ``name``."""
    buf = bytearray(raw)
    for sig, offset, name_len_at in ((b"PK\x03\x04", local_at, 26), (b"PK\x01\x02", central_at, 28)):
        pos = 0
        while (pos := buf.find(sig, pos)) >= 0:
            (n,) = struct.unpack_from("<H", buf, pos + name_len_at)
            start = pos + (30 if sig == b"PK\x03\x04" else 46)
            if bytes(buf[start : start + n]) == name:
                struct.pack_into(fmt, buf, pos + offset, value)
            pos += 4
    return bytes(buf)


def _bad_crc(tmp_path, entries):
    path = _write(tmp_path / "crc.fmu", entries, zipfile.ZIP_STORED)
    raw = bytearray(path.read_bytes())
    xml = dict(entries)["modelDescription.xml"]
    at = raw.find(xml[:200])
    raw[at + 100] ^= 0x01  # one bit of the stored description flipped
    path.write_bytes(bytes(raw))
    return path


def _encrypted(tmp_path, entries):
    path = _write(tmp_path / "enc.fmu", entries)
    raw = _patch_headers(path.read_bytes(), b"modelDescription.xml", 6, 8, "<H", 0x1)
    path.write_bytes(raw)
    return path


def _method_99(tmp_path, entries):
    path = _write(tmp_path / "m99.fmu", entries, zipfile.ZIP_STORED)
    raw = _patch_headers(path.read_bytes(), b"modelDescription.xml", 8, 10, "<H", 99)
    path.write_bytes(raw)
    return path


def _lying_bomb(tmp_path, entries):
    """50 MiB of zeros (about 50 kB deflated) whose size fields claim 1,000 bytes, so the
    ratio check passes; extraction must still stop it (it reads more than declared)."""
    path = tmp_path / "bomb.fmu"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in entries:
            zf.writestr(name, data)
        zf.writestr("resources/zeros.bin", b"\0" * (50 << 20))
    raw = _patch_headers(path.read_bytes(), b"resources/zeros.bin", 22, 24, "<I", 1000)
    path.write_bytes(raw)
    return path


CASES = {
    "dot-slash": (
        lambda tmp, e: _write(tmp / "dot.fmu", _renamed(e, "./modelDescription.xml")),
        r"expected a file named exactly 'modelDescription\.xml' at the top of the archive, "
        r"found '\./modelDescription\.xml', a different spelling",
    ),
    "wrong case": (
        lambda tmp, e: _write(tmp / "case.fmu", _renamed(e, "ModelDescription.xml")),
        r"found 'ModelDescription\.xml', a different spelling",
    ),
    "directory": (
        lambda tmp, e: _write(
            tmp / "dir.fmu",
            [(n, d) for n, d in e if n != "modelDescription.xml"]
            + [("modelDescription.xml/", b""), ("modelDescription.xml/x", b"x")],
        ),
        r"found 'modelDescription\.xml/', a directory",
    ),
    "bad CRC": (_bad_crc, r"entry 'modelDescription\.xml' is damaged and cannot be read \(Bad CRC"),
    "encrypted": (_encrypted, r"entry 'modelDescription\.xml' is encrypted"),
    "method 99": (
        _method_99,
        r"entry 'modelDescription\.xml' uses compression method 99 \(expected one of: stored",
    ),
    "long name": (
        lambda tmp, e: _write(tmp / "long.fmu", [*e, ("resources/" + "a" * 5000, b"x")]),
        r"entry name too long \('resources/a+\.\.\.', 5010 characters; expected at most 1024",
    ),
    "conflicting duplicate": (
        lambda tmp, e: _write(
            tmp / "dup.fmu", [*e, ("documentation/a.txt", b"one"), ("documentation/a.txt", b"two")]
        ),
        r"conflicting duplicate entries 'documentation/a\.txt' and 'documentation/a\.txt'",
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_each_archive_class_is_one_typed_sentence(tmp_path, emulator_fmu, case):
    make, pattern = CASES[case]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # zipfile warns when it writes a duplicate name
        path = make(tmp_path, _sample_entries(emulator_fmu))
    with pytest.raises(FMUArchiveError, match=pattern) as err:
        inspect_fmu(path)
        safe_extract(path, tmp_path / "out")
    text = str(err.value)
    assert text.startswith(path.name + ": ") and "\n" not in text and len(text) < 400


def test_a_lying_size_field_is_stopped_while_extracting(tmp_path, emulator_fmu):
    path = _lying_bomb(tmp_path, _sample_entries(emulator_fmu))
    check_archive(path)  # the declared sizes look harmless
    with pytest.raises(FMUArchiveError, match=r"entry 'resources/zeros\.bin' is damaged") as err:
        safe_extract(path, tmp_path / "out")
    assert "\n" not in str(err.value)
    assert sum(f.stat().st_size for f in (tmp_path / "out").rglob("*") if f.is_file()) < 60 << 20


def test_identical_duplicate_entries_are_accepted(tmp_path, emulator_fmu):
    entries = _sample_entries(emulator_fmu)
    xml = dict(entries)["modelDescription.xml"]
    with pytest.warns(UserWarning, match="Duplicate name"):
        path = _write(tmp_path / "twice.fmu", [*entries, ("modelDescription.xml", xml)])
    info = inspect_fmu(path)
    assert info.model_name == "ThreeZoneEmulator"
    out = safe_extract(path, tmp_path / "out")
    assert (out / "modelDescription.xml").read_bytes() == xml


def test_helpers_build_what_they_claim(tmp_path, emulator_fmu):
    """The patched archives really carry the flaw (so the tests above cannot pass vacuously)."""
    entries = _sample_entries(emulator_fmu)
    with zipfile.ZipFile(_encrypted(tmp_path, entries)) as zf:
        assert zf.getinfo("modelDescription.xml").flag_bits & 0x1
    with zipfile.ZipFile(_method_99(tmp_path, entries)) as zf:
        assert zf.getinfo("modelDescription.xml").compress_type == 99
    with zipfile.ZipFile(_bad_crc(tmp_path, entries)) as zf, pytest.raises(zipfile.BadZipFile):
        zf.read("modelDescription.xml")
    with zipfile.ZipFile(_lying_bomb(tmp_path, entries)) as zf:
        info = zf.getinfo("resources/zeros.bin")
        assert info.file_size == 1000
        with pytest.raises((zipfile.BadZipFile, zlib.error)):
            zf.read(info)
