"""Tests of reading files and standard input (icropt.readers.read_geometry_file)."""

from __future__ import annotations

import errno
import io
import json
import os
import pickle
import sys

import numpy as np
import pytest
from support import RECT_2x1
from support_readers import GEOJSON_COLLECTION, GEOJSON_FEATURE, HOLE, SHELL, assert_rect

import icropt
from icropt.errors import (
    MissingFileError,
    NotPolygonalError,
    ParameterError,
    ParseError,
)
from icropt.readers import read_geometry_file, read_outline
from icropt.readers import source as readers_source

# files and standard input


def test_read_files(tmp_path):
    wkt = tmp_path / "rect.wkt"
    wkt.write_text(RECT_2x1 + "\n", encoding="utf-8")
    assert_rect(read_geometry_file(wkt))
    assert_rect(read_geometry_file(str(wkt)))
    geojson = tmp_path / "rect.geojson"
    geojson.write_text(json.dumps(GEOJSON_COLLECTION, indent=2), encoding="utf-8")
    assert_rect(read_geometry_file(geojson))
    form = tmp_path / "holed.json"
    form.write_text(json.dumps({"exterior": SHELL, "holes": [HOLE]}), encoding="utf-8")
    assert len(read_geometry_file(form).interiors) == 1


def test_read_file_with_bom_and_crlf(tmp_path):
    path = tmp_path / "rect.wkt"
    path.write_bytes(b"\xef\xbb\xbf" + RECT_2x1.encode() + b"\r\n")
    assert_rect(read_geometry_file(path))


def test_missing_file(tmp_path):
    path = tmp_path / "x.wkt"
    with pytest.raises(ParseError, match=r"cannot read '.*x\.wkt': no such file"):
        read_geometry_file(path)


def test_missing_file_is_file_not_found(tmp_path):
    # as shapely and geopandas users catch it: FileNotFoundError, errno and filename set
    path = tmp_path / "x.wkt"
    for read in (read_geometry_file, read_outline, icropt.optimal_icr):
        with pytest.raises(FileNotFoundError) as info:
            read(path)
        e = info.value
        assert isinstance(e, MissingFileError) and isinstance(e, ParseError)
        assert e.errno == errno.ENOENT and e.filename == str(path)
        assert str(e) == f"cannot read {str(path)!r}: no such file"
    back = pickle.loads(pickle.dumps(e))  # crosses process pools as it is
    assert type(back) is MissingFileError and str(back) == str(e) and back.filename == e.filename


def test_missing_extra_error_with_the_rest():
    from icropt import batch, errors

    assert errors.MissingExtraError is batch.MissingExtraError
    assert "MissingExtraError" in errors.__all__ and "MissingFileError" in errors.__all__
    assert issubclass(errors.MissingExtraError, (errors.ICRError, ImportError))


def test_directory(tmp_path):
    with pytest.raises(ParseError, match=r"cannot read '.*': it is a directory"):
        read_geometry_file(tmp_path)


@pytest.mark.skipif(
    not hasattr(os, "geteuid") or os.geteuid() == 0,
    reason="needs a user without root rights",
)
def test_unreadable_file(tmp_path):
    path = tmp_path / "secret.wkt"
    path.write_text(RECT_2x1, encoding="utf-8")
    path.chmod(0)
    try:
        with pytest.raises(
            ParseError,
            match=r"cannot read '.*secret\.wkt': permission denied",
        ):
            read_geometry_file(path)
    finally:
        path.chmod(0o600)


def test_unreadable_file_simulated(tmp_path, monkeypatch):
    path = tmp_path / "secret.wkt"
    path.write_text(RECT_2x1, encoding="utf-8")

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(readers_source, "open", refuse, raising=False)
    with pytest.raises(
        ParseError,
        match=r"cannot read '.*secret\.wkt': permission denied",
    ):
        read_geometry_file(path)


def test_not_utf8_file(tmp_path):
    path = tmp_path / "latin1.wkt"
    path.write_bytes("POLYGON ((0 0, 1 0, 1 1, 0 0)) # caf\u00e9".encode("latin-1"))
    with pytest.raises(
        ParseError,
        match=r"cannot read '.*latin1\.wkt': not a UTF-8 text file \(byte 0xe9 at offset 36\)",
    ):
        read_geometry_file(path)


@pytest.mark.parametrize("content", [b"", b"   \n\t\r\n", b"\xef\xbb\xbf\n"])
def test_empty_file(tmp_path, content):
    path = tmp_path / "x.wkt"
    path.write_bytes(content)
    with pytest.raises(ParseError, match=r"'.*x\.wkt' is empty"):
        read_geometry_file(path)


def test_file_content_errors_keep_their_class_and_name_the_file(tmp_path):
    path = tmp_path / "point.wkt"
    path.write_text("POINT (1 2)", encoding="utf-8")
    with pytest.raises(NotPolygonalError, match=r"'.*point\.wkt': expected a Polygon"):
        read_geometry_file(path)
    path.write_text('{"exterior": [[0, 0], [1, 0]', encoding="utf-8")
    with pytest.raises(
        ParseError,
        match=r"point\.wkt': not valid JSON: .* line 1 column",
    ):
        read_geometry_file(path)


def test_bad_path_type():
    with pytest.raises(ParseError, match="expected a file path, got int"):
        read_geometry_file(3)


def test_stdin(monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.StringIO("\n" + RECT_2x1 + "\n"))
    assert_rect(read_geometry_file("-"))


def test_stdin_json(monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.StringIO(json.dumps(GEOJSON_FEATURE)))
    assert_rect(read_geometry_file("-"))


def test_stdin_bytes(monkeypatch):
    stream = io.TextIOWrapper(io.BytesIO(RECT_2x1.encode()), encoding="utf-8")
    monkeypatch.setattr(sys, "stdin", stream)
    assert_rect(read_geometry_file("-"))


def test_empty_stdin(monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.StringIO(" \n"))
    with pytest.raises(ParseError, match="standard input is empty"):
        read_geometry_file("-")


def test_stdin_not_utf8(monkeypatch):
    stream = io.TextIOWrapper(io.BytesIO(b"POLYGON \xff"), encoding="latin-1")
    monkeypatch.setattr(sys, "stdin", stream)
    with pytest.raises(ParseError, match="cannot read standard input: not a UTF-8 text file"):
        read_geometry_file("-")


def test_stdin_content_error(monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.StringIO("LINESTRING (0 0, 1 1)"))
    with pytest.raises(NotPolygonalError, match=r"standard input: .*LineString"):
        read_geometry_file("-")


# ---------------------------------------------------------------------------
# hardening: caps on what is read, binary input refused early


class CountingReader(io.RawIOBase):
    """A binary stream of ``size`` bytes of ``fill`` that counts what is read of it."""

    def __init__(self, size: int, fill: bytes = b"\0", prefix: bytes = b"") -> None:
        self.size, self.fill, self.prefix, self.pos = size, fill, prefix, 0

    def readable(self) -> bool:
        return True

    def readinto(self, b) -> int:
        n = min(len(b), self.size - self.pos)
        chunk = (self.prefix + self.fill * n)[self.pos : self.pos + n]
        if len(chunk) < n:
            chunk = self.fill * n
        b[:n] = chunk
        self.pos += n
        return n


class FakeStdin:
    def __init__(self, raw: io.RawIOBase) -> None:
        self.buffer = io.BufferedReader(raw)


def test_binary_stdin_is_refused_after_the_first_bytes(monkeypatch):
    # `icropt solve /dev/zero` used to read until memory ran out
    raw = CountingReader(10**12)
    monkeypatch.setattr(sys, "stdin", FakeStdin(raw))
    with pytest.raises(ParseError, match=r"not a text file \(NUL byte at offset 0\)"):
        read_geometry_file("-")
    assert raw.pos <= 65536


def test_text_stdin_stops_at_the_cap(monkeypatch):
    monkeypatch.setattr(readers_source, "MAX_INPUT_BYTES", 100_000)
    raw = CountingReader(10**12, fill=b" ")
    monkeypatch.setattr(sys, "stdin", FakeStdin(raw))
    with pytest.raises(ParseError, match=r"standard input: it holds more than 0 MiB"):
        read_geometry_file("-")
    assert raw.pos <= 100_000 + 65536


def test_large_file_is_refused_from_its_size(tmp_path, monkeypatch):
    monkeypatch.setattr(readers_source, "MAX_INPUT_BYTES", 1000)
    path = tmp_path / "big.wkt"
    path.write_text(RECT_2x1 + " " * 2000, encoding="utf-8")
    with pytest.raises(ParseError, match=r"big\.wkt': it is 2035 bytes, more than icropt reads"):
        read_geometry_file(path)


def test_cap_is_documented_and_sane():
    from icropt.readers import MAX_INPUT_BYTES

    assert MAX_INPUT_BYTES == 256 * 2**20


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_fifo_stops_at_the_cap(tmp_path, monkeypatch):
    import threading

    monkeypatch.setattr(readers_source, "MAX_INPUT_BYTES", 50_000)
    fifo = tmp_path / "pipe.wkt"
    os.mkfifo(fifo)

    def write():
        try:
            with open(fifo, "wb") as f:
                for _ in range(100):
                    f.write(b" " * 10_000)
        except BrokenPipeError:
            pass

    writer = threading.Thread(target=write, daemon=True)
    writer.start()
    with pytest.raises(ParseError, match="pipe.wkt': it holds more than"):
        read_geometry_file(fifo)
    writer.join(5)


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
def test_dev_zero_is_refused():
    with pytest.raises(ParseError, match=r"cannot read '/dev/zero': not a text file"):
        read_geometry_file("/dev/zero")


def test_binary_file_names_what_it_looks_like(tmp_path):
    path = tmp_path / "picture.wkt"
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 100)
    with pytest.raises(ParseError, match="not a text file .*; it looks like a PNG image"):
        read_geometry_file(path)


@pytest.mark.parametrize("codec", ["utf-16", "utf-16-le", "utf-32"])
def test_utf16_file(tmp_path, codec):
    path = tmp_path / "rect.wkt"
    path.write_bytes(RECT_2x1.encode(codec))
    assert_rect(read_geometry_file(path))


def test_nul_byte_in_a_file(tmp_path):
    path = tmp_path / "junk.wkt"
    path.write_bytes(RECT_2x1.encode() + b"\0junk")
    with pytest.raises(ParseError, match=r"not a text file \(NUL byte at offset 35\)"):
        read_geometry_file(path)


def test_unclosed_ring_in_a_file(tmp_path):
    path = tmp_path / "open.wkt"
    path.write_text("POLYGON ((0 0, 2 0, 2 1, 0 1))\n", encoding="utf-8")
    assert_rect(read_geometry_file(path))


def test_long_path_is_shortened_in_messages(tmp_path):
    deep = tmp_path / ("d" * 200) / "x.wkt"
    with pytest.raises(ParseError) as info:
        read_geometry_file(deep)
    message = str(info.value)
    assert len(message) < 200 and "x.wkt" in message and "no such file" in message


# ---------------------------------------------------------------------------
# choosing the reader, and its options


def test_format_by_content_on_standard_input(monkeypatch, tmp_path):
    from support_readers import write_png

    png = write_png(tmp_path / "m.png", np.pad(np.ones((4, 8), bool), 2)).read_bytes()
    monkeypatch.setattr(sys, "stdin", FakeStdin(io.BytesIO(png)))
    out = read_outline("-")
    assert out.format == "image" and out.geometry.area > 0


def test_options_must_fit_the_format(tmp_path):
    path = tmp_path / "rect.wkt"
    path.write_text(RECT_2x1, encoding="utf-8")
    with pytest.raises(ParameterError, match="option pixel_size does not apply to .*rect.wkt"):
        read_geometry_file(path, pixel_size=2.0)
    with pytest.raises(ParameterError, match="unknown reader option 'colour'"):
        read_geometry_file(path, colour="red")
    with pytest.raises(ParameterError, match="unknown format 'gif'"):
        read_geometry_file(path, format="gif")
    assert_rect(read_geometry_file(path, pixel_size=None))  # None: not given


def test_outline_of_text_has_no_note(tmp_path):
    path = tmp_path / "rect.wkt"
    path.write_text(RECT_2x1, encoding="utf-8")
    out = read_outline(path)
    assert out.format == "text" and out.note is None and dict(out.details) == {}
    assert_rect(out.geometry)
