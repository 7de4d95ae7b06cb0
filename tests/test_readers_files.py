"""Tests of reading files and standard input (icropt.readers.read_geometry_file)."""

from __future__ import annotations

import io
import json
import os
import sys

import pytest
from support_readers import (
    GEOJSON_COLLECTION,
    GEOJSON_FEATURE,
    HOLE,
    RECT_WKT,
    SHELL,
    assert_rect,
)

from icropt.errors import (
    NotPolygonalError,
    ParseError,
)
from icropt.readers import read_geometry_file
from icropt.readers import source as readers_source

# files and standard input


def test_read_files(tmp_path):
    wkt = tmp_path / "rect.wkt"
    wkt.write_text(RECT_WKT + "\n", encoding="utf-8")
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
    path.write_bytes(b"\xef\xbb\xbf" + RECT_WKT.encode() + b"\r\n")
    assert_rect(read_geometry_file(path))


def test_missing_file(tmp_path):
    path = tmp_path / "x.wkt"
    with pytest.raises(ParseError, match=r"cannot read '.*x\.wkt': no such file"):
        read_geometry_file(path)


def test_directory(tmp_path):
    with pytest.raises(ParseError, match=r"cannot read '.*': it is a directory"):
        read_geometry_file(tmp_path)


@pytest.mark.skipif(
    not hasattr(os, "geteuid") or os.geteuid() == 0,
    reason="needs a user without root rights",
)
def test_unreadable_file(tmp_path):
    path = tmp_path / "secret.wkt"
    path.write_text(RECT_WKT, encoding="utf-8")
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
    path.write_text(RECT_WKT, encoding="utf-8")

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
    monkeypatch.setattr(sys, "stdin", io.StringIO("\n" + RECT_WKT + "\n"))
    assert_rect(read_geometry_file("-"))


def test_stdin_json(monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.StringIO(json.dumps(GEOJSON_FEATURE)))
    assert_rect(read_geometry_file("-"))


def test_stdin_bytes(monkeypatch):
    stream = io.TextIOWrapper(io.BytesIO(RECT_WKT.encode()), encoding="utf-8")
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
