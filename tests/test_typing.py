"""Type checkers see the public API as it is: no ``Any`` from it, and its option strings
are ``Literal`` types (a misspelt criterion fails the check).

A small user script is checked with ``mypy --strict`` (the dev extra installs
mypy and types-shapely): it must pass, every ``reveal_type`` of what the API
returns must be free of ``Any``, and a second script with ``criterion="areaa"``
must fail. pyright checks the same two scripts when it is installed (a node
program: ``npm install pyright``, or ``ICROPT_PYRIGHT`` naming it; the test says
it skipped otherwise); it passed here with pyright 1.1.414 from npm (~4 s).
"""

from __future__ import annotations

import ast
import json
import re
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import get_args

import pytest

import icropt

ROOT = Path(__file__).resolve().parents[1]

USER_SCRIPT = '''
"""A user's script: the public API used as documented."""

from __future__ import annotations

from collections.abc import Iterator

import icropt
from icropt import Criterion, Mode

RECT = "POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))"

criterion: Criterion = "square"
mode: Mode = "squeeze"
res = icropt.optimal_icr(RECT, 20, criterion=criterion, mode=mode, certify=False)
first = res.regions[0] if res.regions is not None else None
sites = icropt.top_icrs(RECT, 2, 20, certify=False)
margin = icropt.grasp_margin(RECT, (2, 0.5), (0, 0.5), 20)
outline = icropt.load_geometry(RECT)
three = icropt.three_finger_icr(RECT, 20, time_limit=1.0)
picture = icropt.plot_result(res)
drawn = icropt.plot_icr(res)
space = icropt.plot_configuration_space(result=res)
rows: Iterator[icropt.BatchRecord] = icropt.solve_many({"rect": RECT}, [10.0, 20.0])
items = icropt.read_objects(["examples/"])
names = icropt.schema_names()
text = str(res)

reveal_type(res)
reveal_type(res.value)
reveal_type(res.criterion)
reveal_type(res.mode)
reveal_type(res.kind)
reveal_type(res.regions)
reveal_type(first)
reveal_type(res.certificate)
reveal_type(res.geometry)
reveal_type(sites)
reveal_type(margin)
reveal_type(outline)
reveal_type(three)
reveal_type(three.lower)
reveal_type(three.regions)
reveal_type(picture)
reveal_type(drawn)
reveal_type(space)
reveal_type(rows)
reveal_type(items)
reveal_type(names)
reveal_type(text)
reveal_type(res._repr_svg_())
reveal_type(res._repr_html_())
reveal_type(icropt.optimal_icr)
reveal_type(icropt.top_icrs)
reveal_type(icropt.plot_result)
reveal_type(icropt.plot_icr)
reveal_type(icropt.plot_configuration_space)
reveal_type(icropt.solve_many)
reveal_type(icropt.read_objects)
reveal_type(icropt.three_finger_icr)
reveal_type(icropt.ThreeFingerICR)
reveal_type(icropt.BatchItem)
reveal_type(icropt.schema)
'''

MISSPELT = """
import icropt

icropt.optimal_icr("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", 20, criterion="areaa")
icropt.top_icrs("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", 2, mode="squeez")
"""

#: What a revealed type may hold of ``Any``: the JSON of a schema (as json.loads).
ALLOWED_ANY = {"icropt.schema": "dict[str, Any]"}


def _lazy_names() -> dict[str, str]:
    return dict(icropt._LAZY)


def test_literal_aliases_list_what_the_functions_accept():
    from icropt.cli.solve import FORMATS
    from icropt.options import CRITERIA, MODES
    from icropt.readers import FORMATS as READER_FORMATS

    assert get_args(icropt.Criterion) == CRITERIA
    assert get_args(icropt.Mode) == MODES
    assert get_args(icropt.Kind) == ("squeeze", "stretch")
    assert get_args(icropt.OutputFormat) == FORMATS
    assert set(get_args(icropt.ReaderFormat)) == set(READER_FORMATS)
    assert get_args(icropt.ThreeFingerCriterion) == ("cube",)
    with pytest.raises(icropt.errors.ParameterError):
        icropt.three_finger_icr(icropt.shapes.rectangle(), 20, criterion="square")


def test_every_lazy_name_is_listed_by_dir_without_importing_it():
    code = (
        "import json, sys, icropt; "
        "print(json.dumps([dir(icropt), 'matplotlib' in sys.modules, 'dask' in sys.modules]))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    ).stdout
    names, matplotlib, dask = json.loads(out)
    assert set(_lazy_names()) <= set(names)
    assert set(icropt.__all__) <= set(names)
    assert not matplotlib and not dask


def test_every_lazy_name_is_imported_for_type_checkers():
    tree = ast.parse((ROOT / "icropt" / "__init__.py").read_text(encoding="utf-8"))
    typed = {
        alias.asname or alias.name
        for node in tree.body
        if isinstance(node, ast.If) and ast.unparse(node.test) == "TYPE_CHECKING"
        for imp in node.body
        if isinstance(imp, ast.ImportFrom)
        for alias in imp.names
    }
    assert set(_lazy_names()) == typed
    for name, module in _lazy_names().items():
        assert getattr(icropt, name).__module__.startswith(f"icropt.{module}")


def run_mypy(tmp_path: Path, **scripts: str) -> list[str]:
    pytest.importorskip("mypy")
    for name, code in scripts.items():
        (tmp_path / f"{name}.py").write_text(textwrap.dedent(code), encoding="utf-8")
    proc = subprocess.run(
        [
            sys.executable, "-m", "mypy", "--strict", "--follow-imports=silent",
            "--no-error-summary", "--hide-error-context", "--cache-dir", str(tmp_path / "cache"),
            *(f"{name}.py" for name in scripts),
        ],
        cwd=tmp_path, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert proc.returncode in (0, 1), proc.stdout + proc.stderr  # 2: mypy itself failed
    return proc.stdout.splitlines()


@pytest.mark.slow
def test_a_user_script_type_checks_strictly_without_any(tmp_path):
    lines = run_mypy(tmp_path, user=USER_SCRIPT, misspelt=MISSPELT)
    user = [ln for ln in lines if ln.startswith("user.py:")]
    errors = [ln for ln in user if ": error:" in ln]
    assert not errors, "\n".join(errors)
    source = textwrap.dedent(USER_SCRIPT).splitlines()
    revealed = {}
    for ln in user:
        m = re.match(r'user\.py:(\d+): note: Revealed type is "(.*)"$', ln)
        if m:
            expr = re.fullmatch(r"reveal_type\((.*)\)", source[int(m[1]) - 1])[1]
            revealed[expr] = m[2]
    assert len(revealed) == sum(ln.startswith("reveal_type(") for ln in source)
    leaks = {}
    for expr, shown in revealed.items():
        # a function's own parameters may be Any (an object "in any form"): not its result
        result = shown.rsplit("->", 1)[-1] if shown.startswith("def ") else shown
        if re.search(r"\bAny\b", result) and ALLOWED_ANY.get(expr, "") not in result:
            leaks[expr] = shown
    assert not leaks, f"Any from the public API: {leaks}"
    # the lazy names are their functions and classes, not Any
    # (named by the private modules that define them)
    assert revealed["icropt.plot_result"].endswith("-> icropt.plotting._result.ResultPlot")
    rows = r"-> typing\.Iterator\[icropt\.batch\._rows\.BatchRecord\]$"
    assert re.search(rows, revealed["icropt.solve_many"])
    assert revealed["res.criterion"] == "Literal['area'] | Literal['square']"
    assert "Polygon" in revealed["res.geometry"]
    # and the misspelt options fail the check, naming what is allowed
    misspelt = [ln for ln in lines if ln.startswith("misspelt.py:") and ": error:" in ln]
    assert len(misspelt) == 2, lines
    assert "Literal['areaa']" in misspelt[0] and "Literal['area', 'square']" in misspelt[0]
    assert "Literal['squeez']" in misspelt[1]
    assert "Literal['both', 'squeeze', 'stretch']" in misspelt[1]


def pyright_command() -> list[str] | None:
    """pyright on this machine: ``ICROPT_PYRIGHT``, else ``pyright`` on PATH (npm's
    ``pyright`` package; pip's downloads it from npm on first use), else None."""
    import os
    import shutil

    found = os.environ.get("ICROPT_PYRIGHT") or shutil.which("pyright")
    return [found] if found else None


@pytest.mark.slow
def test_a_user_script_type_checks_with_pyright_without_any(tmp_path):
    command = pyright_command()
    if command is None:
        pytest.skip("pyright is not installed (npm install pyright; or set ICROPT_PYRIGHT)")
    for name, code in {"user": USER_SCRIPT, "misspelt": MISSPELT}.items():
        (tmp_path / f"{name}.py").write_text(textwrap.dedent(code), encoding="utf-8")
    proc = subprocess.run(
        [*command, "--outputjson", "--pythonpath", sys.executable, "user.py", "misspelt.py"],
        cwd=tmp_path, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    report = json.loads(proc.stdout)
    diagnostics = report["generalDiagnostics"]
    by_file: dict[str, list[dict]] = {"user.py": [], "misspelt.py": []}
    for d in diagnostics:
        by_file[Path(d["file"]).name].append(d)
    errors = [d["message"] for d in by_file["user.py"] if d["severity"] == "error"]
    assert not errors, "\n".join(errors)
    revealed = {}
    for d in by_file["user.py"]:
        m = re.fullmatch(r'Type of "(.*)" is "(.*)"', d["message"], re.S)
        if m:
            revealed[m[1]] = m[2]
    source = textwrap.dedent(USER_SCRIPT).splitlines()
    assert len(revealed) == sum(ln.startswith("reveal_type(") for ln in source)
    leaks = {}
    for expr, shown in revealed.items():
        # a function's own parameters may be Any (an object "in any form"): not its result
        result = shown.rsplit("->", 1)[-1] if shown.startswith("(") else shown
        if re.search(r"\b(Any|Unknown)\b", result) and ALLOWED_ANY.get(expr, "") not in result:
            leaks[expr] = shown
    assert not leaks, f"Any from the public API: {leaks}"
    assert revealed["icropt.plot_result"].endswith("-> ResultPlot")
    assert revealed["res.criterion"] == "Literal['area', 'square']"
    misspelt = [d["message"] for d in by_file["misspelt.py"] if d["severity"] == "error"]
    assert len(misspelt) == 2, misspelt
    assert "Literal['areaa']" in misspelt[0] and '"Criterion"' in misspelt[0]
    assert "Literal['squeez']" in misspelt[1] and '"Mode"' in misspelt[1]
