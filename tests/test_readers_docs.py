"""Tests of docs/inputs.md (its examples print what it shows) and of the readers' docstrings."""

from __future__ import annotations

import contextlib
import doctest
import importlib
import inspect
import io
import os
import re
import shlex
from pathlib import Path

import pytest

from icropt.cli import main

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "inputs.md"
MODULES = [
    "icropt.readers",
    "icropt.readers.validate",
    "icropt.readers.text",
    "icropt.readers.wkt",
    "icropt.readers.geojson",
    "icropt.readers.source",
    "icropt.readers.nesting",
    "icropt.readers.registry",
    "icropt.readers.image",
    "icropt.readers.svg",
    "icropt.readers.dxf",
    "icropt.readers.mesh",
]

#: A transcript: a ```text block whose first line is ``$ icropt ...``.
TRANSCRIPT = re.compile(r"^```text\n\$ (icropt [^\n]*)\n(.*?)^```", re.M | re.S)
#: Lines that differ from run to run.
TIME_LINE = re.compile(r"^time: .*$", re.M)


def run_command(command: str) -> str:
    """Run ``icropt ...`` in this process; its output as a transcript shows it."""
    args = shlex.split(command)[1:]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(args)
    text = out.getvalue() + err.getvalue()
    if code != 0:
        text += f"$ echo $?\n{code}\n"
    return text


def normalise(text: str) -> str:
    return TIME_LINE.sub("time: ...", text)


def run_page(text: str) -> list[tuple[str, str, str]]:
    """Run the page's doctests here, then its transcripts: (command, shown, real output)."""
    test = doctest.DocTestParser().get_doctest(text, {}, PAGE.name, str(PAGE), 0)
    log = io.StringIO()
    result = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS).run(test, out=log.write)
    assert result.failed == 0, log.getvalue()
    return [(cmd, shown, run_command(cmd)) for cmd, shown in TRANSCRIPT.findall(text)]


def test_page_examples_print_what_the_page_shows(tmp_path, monkeypatch):
    for extra in ("svgelements", "ezdxf", "trimesh"):
        pytest.importorskip(extra, reason="the optional extra io is not installed")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("COLUMNS", "80")
    runs = run_page(PAGE.read_text(encoding="utf-8"))
    assert len(runs) >= 8
    formats = {"geojson", "png", "svg", "dxf", "stl"}
    assert formats <= {c.split()[2].rsplit(".", 1)[-1] for c, _, _ in runs}
    for cmd, shown, real in runs:
        assert normalise(shown) == normalise(real), f"$ {cmd}\n{real}"


def test_page_is_in_the_nav_and_linked_from_the_cli_reference():
    assert ": inputs.md" in (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    assert "(inputs.md" in (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")


@pytest.mark.parametrize("name", MODULES)
def test_readers_have_docstrings(name):
    module = importlib.import_module(name)
    assert (inspect.getdoc(module) or "").strip()
    missing = []
    for attr in getattr(module, "__all__", []):
        obj = getattr(module, attr)
        if inspect.isfunction(obj) or inspect.isclass(obj):
            if not (inspect.getdoc(obj) or "").strip():
                missing.append(attr)
    assert not missing, f"{name}: no docstring: {missing}"


def test_limits_on_the_page_are_the_code_s():
    from icropt.readers import MAX_INPUT_BYTES, MAX_VERTICES
    from icropt.readers.image import (
        DEFAULT_MIN_FEATURE_PX,
        DEFAULT_SIMPLIFY_PX,
        MAX_IMAGE_PIXELS,
        MAX_RINGS,
        MAX_TRACED_VERTICES,
    )
    from icropt.readers.text import MAX_JSON_DEPTH
    from icropt.readers.wkt import MAX_WKT_DEPTH

    text = PAGE.read_text(encoding="utf-8")
    assert f"| {MAX_TRACED_VERTICES:,} vertices".replace(",", " ") in text
    assert f"| {MAX_RINGS:,} parts and holes |".replace(",", " ") in text
    assert f"within `simplify_px`** (default {DEFAULT_SIMPLIFY_PX:g} px)" in text
    assert f"`min_feature_px` (default {DEFAULT_MIN_FEATURE_PX:g})" in text
    assert f"| {MAX_INPUT_BYTES // 2**20} MiB |" in text
    assert f"{MAX_VERTICES:,}".replace(",", " ") in text
    assert f"{MAX_WKT_DEPTH} levels of parentheses in WKT, {MAX_JSON_DEPTH} of brackets" in text
    assert MAX_IMAGE_PIXELS == 2**25 and "2^25 pixels" in text


if __name__ == "__main__":  # pragma: no cover - fills the page's transcripts in
    import sys
    import tempfile

    page = PAGE.read_text(encoding="utf-8")
    old = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        os.environ["COLUMNS"] = "80"
        try:
            runs = run_page(page)
        finally:
            os.chdir(old)
    for cmd, shown, real in runs:
        page = page.replace(f"```text\n$ {cmd}\n{shown}```", f"```text\n$ {cmd}\n{real}```", 1)
    PAGE.write_text(page, encoding="utf-8")
    sys.exit(0)
