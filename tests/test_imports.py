"""What each entry point imports: heavy and optional packages only when used."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RECT = str(ROOT / "examples" / "rectangle.wkt")

#: Imported only for a certificate.
SOLVERS = ("cvxpy", "clarabel")
#: The optional readers' packages and the batch engine.
EXTRAS = ("svgelements", "ezdxf", "trimesh", "dask", "distributed", "tqdm")
#: Pictures only.
PLOTS = ("matplotlib",)

PROBE = """
import json, sys
sys.argv = ["icropt", *json.loads(sys.argv[1])]
from icropt.cli import main
try:
    code = main(sys.argv[1:])
except SystemExit as e:
    code = e.code
sys.stdout.flush()
print("\\nMODULES " + json.dumps(sorted({m.split(".")[0] for m in sys.modules})))
sys.exit(code)
"""


def modules_after(*argv: str) -> set[str]:
    """Top-level packages loaded by ``icropt ARGV`` in a fresh interpreter."""
    proc = subprocess.run(
        [sys.executable, "-c", PROBE, json.dumps(argv)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr
    line = proc.stdout.rsplit("MODULES ", 1)[1]
    return set(json.loads(line))


def test_import_icropt_loads_no_solver_extra_or_plotting():
    code = (
        "import json, sys, icropt; "
        "print(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    ).stdout
    loaded = set(json.loads(out))
    assert "icropt" in loaded and "numpy" in loaded
    assert loaded.isdisjoint(SOLVERS + EXTRAS + PLOTS), loaded & set(SOLVERS + EXTRAS + PLOTS)


@pytest.mark.parametrize(
    "argv",
    [
        ("--help",),
        ("--version",),
        ("solve", "--help"),
        ("solve", RECT, "--no-certify"),
        ("solve", RECT, "--no-certify", "--format", "json"),
        ("sweep", RECT, "--half-angle", "10:20:10", "--no-certify"),
    ],
    ids=lambda a: " ".join(a).replace(RECT, "rect"),
)
def test_commands_without_a_certificate_load_no_solver(argv):
    loaded = modules_after(*argv)
    assert loaded.isdisjoint(SOLVERS + EXTRAS + PLOTS), loaded & set(SOLVERS + EXTRAS + PLOTS)


def test_a_certificate_loads_the_solver_and_nothing_optional():
    loaded = modules_after("solve", RECT)
    assert set(SOLVERS) <= loaded
    assert loaded.isdisjoint(EXTRAS + PLOTS), loaded & set(EXTRAS + PLOTS)
