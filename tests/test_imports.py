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


# ---------------------------------------------------------------- the import graph

#: The front ends: nothing in the solve imports them (``icropt/__init__.py`` loads
#: ``plotting`` and ``batch`` on first use, by name).
FRONT_ENDS = ("icropt.cli", "icropt.plotting", "icropt.batch", "icropt.testing", "icropt.__main__")
#: The stages before the optimisers, and what they never import.
EARLY = (
    "icropt.readers", "icropt.geometry", "icropt.allowed", "icropt.reach", "icropt.cells",
    "icropt.width", "icropt.cspace", "icropt.force_closure", "icropt.options",
    "icropt.interval_sets", "icropt.results", "icropt.errors", "icropt.tolerances",
)  # fmt: skip
LATE = ("icropt.two_finger", "icropt.three_finger", "icropt.pipeline", "icropt.api",
        "icropt.certificates")  # fmt: skip


def _within(name: str, packages) -> bool:
    return any(name == p or name.startswith(p + ".") for p in packages)


def _import_graph() -> dict[str, set[str]]:
    """Every icropt module and the icropt modules it imports, at the top or inside a
    function (a package's ``__init__`` re-exporting its own modules left out)."""
    import ast

    files = {}
    for path in (ROOT / "icropt").rglob("*.py"):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        package = parts[-1] == "__init__"
        files[".".join(parts[:-1] if package else parts)] = (path, package)
    graph: dict[str, set[str]] = {}
    for name, (path, package) in files.items():
        here = name.split(".") if package else name.split(".")[:-1]
        out = graph.setdefault(name, set())
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = here[: len(here) - node.level + 1] if node.level else []
                module = ".".join(base + ([node.module] if node.module else []))
                targets = [
                    f"{module}.{a.name}" if f"{module}.{a.name}" in files else module
                    for a in node.names
                ]
            else:
                continue
            for t in targets:
                if t in files and t != name and not (package and t.startswith(name + ".")):
                    out.add(t)
    return graph


def test_the_import_graph_has_no_cycle():
    graph = _import_graph()
    assert len(graph) > 50 and "icropt.two_finger.optimum" in graph["icropt.pipeline"]
    state: dict[str, int] = {}  # 1 on the path, 2 done

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycle = path[path.index(nxt) :] + [node, nxt] if nxt in path else [node, nxt]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if nxt not in state:
                visit(nxt, [*path, node])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [])


def test_data_flows_one_way():
    """No stage imports a front end, and no stage before the optimisers imports them."""
    wrong = []
    for name, targets in sorted(_import_graph().items()):
        for t in sorted(targets):
            if name != "icropt" and not _within(name, FRONT_ENDS) and _within(t, FRONT_ENDS):
                wrong.append(f"{name} imports the front end {t}")
            if _within(name, EARLY) and _within(t, LATE):
                wrong.append(f"{name} imports the later stage {t}")
    assert not wrong, "\n".join(wrong)
