"""Tests of the documentation: docstrings, the README, links, examples and the site build.

The pages under ``docs/`` are built by ``make docs`` (``docs/gallery.py``, then
``mkdocs build --strict``); these tests keep them honest without redrawing the
pictures: every public object has a docstring, the main entry points have the
numpydoc sections the API reference relies on, every relative link and
included transcript exists, every command-line option is documented, the
examples on the pages run and give what the pages say, and the site builds
with no warning.
"""

from __future__ import annotations

import doctest
import importlib
import importlib.metadata
import importlib.util
import inspect
import io
import json
import os
import re
import subprocess
import sys
import typing
from pathlib import Path

import pytest

import icropt
import icropt.force_closure
import icropt.plotting
import icropt.readers
import icropt.shapes
from icropt.cli import build_parser

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
README = ROOT / "README.md"
PAGES = sorted(DOCS.glob("*.md"))

#: Modules whose public functions and classes must all have docstrings.
MODULES = [icropt.readers, icropt.force_closure, icropt.shapes, icropt.plotting]

#: The entry points whose docstrings must have these numpydoc sections.
MAIN_API = [
    icropt.optimal_icr,
    icropt.graspable_set,
    icropt.grasp_margin,
    icropt.plotting.plot_icr,
    icropt.plotting.plot_configuration_space,
    icropt.plotting.plot_three_finger,
    icropt.geometric_force_closure,
    icropt.wrench_force_closure,
]
SECTIONS = ("Parameters", "Returns", "Notes", "References")

#: Pages with ``>>>`` examples, each run as a doctest (```python blocks without
#: prompts run as scripts: test_every_example_runs_as_a_script).
DOCTEST_PAGES = sorted(p.name for p in PAGES if re.search(r"^>>> ", p.read_text("utf-8"), re.M))
#: Pages known to hold doctests (guards the discovery above).
KNOWN_DOCTEST_PAGES = {"getting-started.md", "concepts.md", "certificates.md", "algorithms.md"}

#: Pictures that docs/gallery.py draws (benchmark plots belong to benchmarks/run.py).
OWN_PICTURES = ("demo.png", "concept_*.png", "gallery_*.png", "cli_*.png")


# ---------------------------------------------------------------- docstrings


def public_members(module):
    """Functions and classes defined in ``module`` (or, for a package, its modules) whose
    names do not start with '_'."""
    names = getattr(module, "__all__", None) or [n for n in vars(module) if not n.startswith("_")]
    for name in names:
        obj = getattr(module, name)
        home = getattr(obj, "__module__", None) or ""
        if (inspect.isfunction(obj) or inspect.isclass(obj)) and (
            home == module.__name__ or home.startswith(module.__name__ + ".")
        ):
            yield f"{module.__name__}.{name}", obj


def test_every_public_name_has_a_docstring():
    missing = []
    api = (DOCS / "api.md").read_text(encoding="utf-8")
    for name in icropt.__all__:
        obj = getattr(icropt, name)
        if typing.get_origin(obj) is typing.Literal:  # an option type: its row in api.md
            values = ", ".join(f'`"{v}"`' for v in typing.get_args(obj))
            if f"| `icropt.{name}` | {values} |" not in api:
                missing.append(f"icropt.{name} (a row of docs/api.md's option types)")
            continue
        if inspect.ismodule(obj) or inspect.isclass(obj) or callable(obj):
            if not (inspect.getdoc(obj) or "").strip():
                missing.append(f"icropt.{name}")
    for module in MODULES:
        if not (inspect.getdoc(module) or "").strip():
            missing.append(module.__name__)
        for name, obj in public_members(module):
            if not (inspect.getdoc(obj) or "").strip():
                missing.append(name)
    assert not missing, f"no docstring: {', '.join(missing)}"


@pytest.mark.parametrize("cls", [icropt.ICR, icropt.ContactRegion, icropt.Certificate])
def test_result_methods_and_properties_have_docstrings(cls):
    missing = []
    for name, member in vars(cls).items():
        if name.startswith("_"):
            continue
        func = member.fget if isinstance(member, property) else member
        if inspect.isfunction(func) and not (inspect.getdoc(func) or "").strip():
            missing.append(f"{cls.__name__}.{name}")
    assert not missing, f"no docstring: {', '.join(missing)}"


@pytest.mark.parametrize("func", MAIN_API, ids=lambda f: f.__name__)
def test_main_api_docstrings_have_numpydoc_sections(func):
    doc = inspect.getdoc(func) or ""
    missing = [s for s in SECTIONS if not re.search(rf"^{s}\n-{{{len(s)}}}\s*$", doc, re.M)]
    assert not missing, f"{func.__qualname__}: no numpydoc section {', '.join(missing)}"
    # every parameter is listed under Parameters ("a, b : float" lists two)
    block = doc.split("\nParameters\n", 1)[1].split("\n", 1)[1]
    block = re.split(r"\n[A-Z][A-Za-z ]+\n-+\n", block, maxsplit=1)[0]
    listed = {
        name.strip()
        for line in block.splitlines()
        if line and not line[0].isspace()
        for name in line.split(":")[0].split(",")
    }
    params = set(inspect.signature(func).parameters) - {"self", "kwargs"}
    assert params <= listed, f"{func.__qualname__}: undocumented {sorted(params - listed)}"


# ---------------------------------------------------------------- README


def test_readme_starts_with_make_demo_and_make_test():
    lines = [ln.strip() for ln in README.read_text(encoding="utf-8").splitlines() if ln.strip()]
    # the page's title ("# icropt") does not count as content
    if lines and re.match(r"#\s", lines[0]):
        lines = lines[1:]
    assert "make demo" in lines[0], lines[0]
    assert "make test" in lines[1], lines[1]


def test_readme_picture_is_the_demo():
    text = README.read_text(encoding="utf-8")
    assert "](docs/img/demo.png)" in text
    assert (DOCS / "img" / "demo.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# ---------------------------------------------------------------- links


def without_code(text: str) -> str:
    """Markdown text with fenced code blocks and inline code spans removed."""
    text = re.sub(r"^(```|~~~).*?^\1[ \t]*$", "", text, flags=re.M | re.S)
    return re.sub(r"`[^`\n]*`", "", text)


LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")


def relative_links(path: Path):
    for target in LINK.findall(without_code(path.read_text(encoding="utf-8"))):
        if re.match(r"[a-z][a-z0-9+.-]*:", target, re.I) or target.startswith("#"):
            continue  # http:, mailto:, ... and links within the page
        yield target


@pytest.mark.parametrize("path", [README, *PAGES], ids=lambda p: p.name)
def test_relative_links_point_to_existing_files(path):
    broken = []
    for target in relative_links(path):
        file = target.split("#", 1)[0].split("?", 1)[0]
        if file and not (path.parent / file).exists():
            broken.append(target)
    assert not broken, f"{path.name}: links to missing files: {', '.join(broken)}"


def test_link_checker_finds_links():
    # guard against a regular expression that silently matches nothing
    assert "docs/algorithms.md" in set(relative_links(README))
    assert "img/demo.png" in set(relative_links(DOCS / "index.md"))


@pytest.mark.parametrize("path", PAGES, ids=lambda p: p.name)
def test_included_transcripts_exist(path):
    text = path.read_text(encoding="utf-8")
    missing = [s for s in re.findall(r'--8<--\s+"([^"]+)"', text) if not (DOCS / s).is_file()]
    assert not missing, f"{path.name}: run docs/gallery.py; missing {', '.join(missing)}"


def test_every_page_is_in_the_nav():
    config = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    absent = [p.name for p in PAGES if f": {p.name}" not in config]
    assert not absent, f"pages missing from mkdocs.yml's nav: {', '.join(absent)}"


def test_pictures_are_small_pngs():
    pictures = sorted({p for pattern in OWN_PICTURES for p in (DOCS / "img").glob(pattern)})
    assert len(pictures) >= 10, "run docs/gallery.py"
    for p in pictures:
        data = p.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n", p.name
        assert len(data) < 250_000, f"{p.name} is {len(data)} bytes"


def test_gallery_page_is_generated():
    text = (DOCS / "gallery.md").read_text(encoding="utf-8")
    assert "Written by docs/gallery.py" in text
    for title in ("62 vertices", "128 vertices", "256 vertices", "with a hole", "two holes"):
        assert title in text
    assert text.count("](img/gallery_") == 10


# ---------------------------------------------------------------- CLI reference


def cli_options():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, p in sub.choices.items():
        for action in p._actions:
            for opt in action.option_strings:
                if opt not in ("-h", "--help"):
                    yield name, opt


def test_cli_reference_documents_every_subcommand_and_option():
    text = (DOCS / "cli.md").read_text(encoding="utf-8")
    options = list(cli_options())
    assert len(options) > 15
    missing = [f"{name} {opt}" for name, opt in options if opt not in text]
    missing += [name for name in {n for n, _ in options} if f"## `icropt {name}`" not in text]
    assert not missing, f"docs/cli.md does not mention: {', '.join(missing)}"


def test_cli_reference_documents_exit_statuses():
    text = (DOCS / "cli.md").read_text(encoding="utf-8")
    from icropt.cli import EXIT_STATUS

    section = text.split("## Exit status", 1)[1].split("\n## ", 1)[0]
    for status in EXIT_STATUS:
        assert f"\n| {status} |" in section, status
    assert "icropt: error: " in text


# ---------------------------------------------------------------- examples on the pages


def test_doctest_pages_are_found():
    assert KNOWN_DOCTEST_PAGES <= set(DOCTEST_PAGES)


@pytest.mark.parametrize("page", DOCTEST_PAGES)
def test_page_examples_run(page, examples_folder, monkeypatch):
    monkeypatch.chdir(examples_folder)  # examples read examples/ and write files of their own
    path = DOCS / page
    parser = doctest.DocTestParser()
    test = parser.get_doctest(path.read_text(encoding="utf-8"), {}, page, str(path), 0)
    assert test.examples, f"{page} has no examples"
    out = io.StringIO()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    result = runner.run(test, out=out.write)
    assert result.failed == 0, out.getvalue()


# ---------------------------------------------------------------- examples as scripts

#: What a page includes (``--8<-- "snippets/x.py"``).
INCLUDE = re.compile(r'^--8<--\s+"([^"]+)"\s*$', re.M)
#: Examples that start worker processes run alone, as ``python script.py``: only there does
#: a missing ``if __name__ == "__main__":`` guard show (the workers re-import the script).
OWN_PROCESS = re.compile(r"\bsolve_many\b|\bdask_client\b|\bdistributed\b|multiprocessing")
#: Marks the start of each example's output in a group of examples run in one process.
MARK = "----- docs example "


def python_blocks(page: Path) -> list[tuple[str, str]]:
    """``(name, code)`` of each ```python block of a page, includes resolved; the name is
    ``page:line``."""
    text = page.read_text(encoding="utf-8")
    found = []
    for m in re.finditer(r"^```python\n(.*?)^```", text, re.M | re.S):
        code = INCLUDE.sub(lambda inc: (DOCS / inc[1]).read_text(encoding="utf-8"), m[1])
        found.append((f"{page.name}:{text[: m.start()].count(chr(10)) + 1}", code))
    return found


def undefined_names(code: str) -> set[str]:
    """Names ``code`` uses that it neither defines nor imports (builtins aside)."""
    import builtins
    import symtable

    top = symtable.symtable(code, "<example>", "exec")
    defined = {s.get_name() for s in top.get_symbols() if s.is_assigned() or s.is_imported()}
    used: set[str] = set()

    def walk(table) -> None:
        for sym in table.get_symbols():
            if sym.is_referenced() and (table is top or sym.is_global()):
                used.add(sym.get_name())
        for child in table.get_children():
            walk(child)

    walk(top)
    return used - defined - set(dir(builtins))


def example_scripts() -> list[tuple[str, str]]:
    """Every ```python block of docs/ in a script: ``(name, code)``.

    ``>>>`` blocks are doctests (:func:`test_page_examples_run`). A block that
    defines or imports every name it uses is a complete example and starts a
    script; a block that uses names an earlier one defined (a continuation, as
    a reader types them) joins the script before it on its page.
    """
    scripts: list[list[str]] = []
    for page in PAGES:
        first = len(scripts)
        for name, code in python_blocks(page):
            if code.lstrip().startswith(">>>"):
                continue
            if not undefined_names(code) or len(scripts) == first:
                scripts.append([name, code])
            else:
                scripts[-1][0] += f"+{name.split(':')[1]}"
                scripts[-1][1] += f"\n# {name}\n{code}"
    return [(name, code) for name, code in scripts]


@pytest.fixture
def examples_folder(tmp_path):
    """A folder like the one a reader runs the examples from: the repository's examples/
    and docs/, an output of ``icropt batch`` (glyphs.jsonl) and a folder of parts."""
    from icropt.batch import BatchRecord

    for name in ("examples", "docs"):
        (tmp_path / name).symlink_to(ROOT / name)
    rows = [
        BatchRecord("g.geojson", k, None, "area", 10.0 * (1 + k % 2), 0.2, "both", False,
                    error=None if k else "x", error_type=None if k else "ParseError")
        for k in range(4)
    ]  # fmt: skip
    (tmp_path / "glyphs.jsonl").write_text(
        "".join(json.dumps({**r.to_dict(), "value": 0.5 * k}) + "\n" for k, r in enumerate(rows))
    )
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "rectangle.wkt").write_text(
        (ROOT / "examples" / "rectangle.wkt").read_text()
    )
    return tmp_path


def start_script(path: Path, cwd: Path) -> subprocess.Popen:
    """``python path`` from ``cwd``, as a reader runs a saved example (this Python's icropt
    on PATH, no plot windows)."""
    env = {**os.environ, "MPLBACKEND": "Agg"}
    env["PATH"] = os.path.dirname(sys.executable) + os.pathsep + env.get("PATH", "")
    return subprocess.Popen(
        [sys.executable, str(path)], cwd=cwd, env=env, text=True,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE,
    )  # fmt: skip


def test_every_python_block_is_in_a_whole_script():
    scripts = example_scripts()
    names = {name.split(":")[0] for name, _ in scripts}
    assert {"api.md", "batch.md", "cli.md", "getting-started.md", "gripper.md"} <= names
    assert any(n.startswith("getting-started.md:") and "+" in n for n, _ in scripts)  # joined
    lost = {name: sorted(undefined_names(code)) for name, code in scripts if undefined_names(code)}
    assert not lost, f"examples that use names no block before them defines: {lost}"
    assert undefined_names("import os\nprint(os.sep, len([x for x in 'ab']))") == set()
    assert undefined_names("fig.savefig('a.png')\ndef f():\n    return res") == {"fig", "res"}


def test_every_example_runs_as_a_script(examples_folder):
    """Each example is saved as a script and run with ``python``, as a reader would: those
    that start worker processes alone, the others one after another in one process
    (``runpy``, each as ``__main__``); what gripper.md says its example prints, it prints."""
    alone, grouped = [], []
    for n, (name, code) in enumerate(example_scripts()):
        path = examples_folder / f"example_{n:02d}.py"
        path.write_text(f"# {name}\n{code}", encoding="utf-8")
        (alone if OWN_PROCESS.search(code) else grouped).append((name, path))
    assert alone and grouped
    driver = examples_folder / "run_examples.py"
    driver.write_text(
        "import runpy, sys\n"
        f"for name, path in {[(name, str(path)) for name, path in grouped]!r}:\n"
        f"    print({MARK!r} + name, flush=True)\n"
        "    runpy.run_path(path, run_name='__main__')\n"
    )
    runs = [("the examples run in one process", driver), *alone]
    procs = [start_script(path, examples_folder) for _, path in runs]  # side by side
    failures = []
    for (name, path), proc in zip(runs, procs, strict=True):
        try:
            stdout, stderr = proc.communicate(timeout=600)
        finally:
            proc.kill()
        if proc.returncode != 0 or "Traceback" in stderr:
            failures.append(f"{name}: exit status {proc.returncode}\n{stderr[-3000:]}")
        if path == driver:
            outputs = dict(part.split("\n", 1) for part in stdout.split(MARK)[1:])
    assert not failures, "\n\n".join(failures)
    gripper = next(o for name, o in outputs.items() if name.startswith("gripper.md"))
    assert gripper == (DOCS / "snippets" / "gripper-api-output.txt").read_text(encoding="utf-8")


# ---------------------------------------------------------------- the site


def mkdocs_available() -> bool:
    for name in ("mkdocs", "material", "mkdocstrings", "mkdocstrings_handlers.python"):
        try:
            if importlib.util.find_spec(name) is None:
                return False
        except ImportError:
            return False
    return True


@pytest.mark.skipif(
    not mkdocs_available(),
    reason="mkdocs, mkdocs-material or mkdocstrings[python] is not installed "
    "(pip install -e '.[docs]')",
)
def test_mkdocs_build_strict(tmp_path):
    site = tmp_path / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(site)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, log
    assert "WARNING" not in log, log
    for page in ("index.html", "gallery/index.html", "cli/index.html", "api/index.html"):
        assert (site / page).is_file(), page
    api = (site / "api" / "index.html").read_text(encoding="utf-8")
    for anchor in ('id="icropt.optimal_icr"', 'id="icropt.ICR"', 'id="icropt.shapes"'):
        assert anchor in api, anchor
    # reST roles and citations were turned into Markdown (docs/griffe_rst.py)
    assert ":func:" not in api and ".. [1]" not in api
    # every page links to the repository and shows the version (docs/hooks.py)
    index = (site / "index.html").read_text(encoding="utf-8")
    url = _pyproject()["project"]["urls"]["Repository"]
    assert f'href="{url}"' in index
    assert f"icropt {icropt.__version__}" in index


def _pyproject() -> dict:
    """``pyproject.toml`` parsed (tomllib from Python 3.11, tomli before)."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        tomllib = pytest.importorskip("tomli")
    return tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))


def test_one_source_for_the_version():
    """``icropt/_version.py`` holds it; pyproject reads it; the install agrees."""
    meta = _pyproject()
    assert "version" not in meta["project"] and meta["project"]["dynamic"] == ["version"]
    attr = meta["tool"]["setuptools"]["dynamic"]["version"]["attr"]
    assert attr == "icropt._version.__version__"
    assert importlib.metadata.version("icropt") == icropt.__version__
    assert re.fullmatch(r"\d+\.\d+\.\d+(\.dev\d+)?", icropt.__version__)


#: What citing the planning files outside the repository looks like.
OUTSIDE_CITATION = re.compile(r"\.\./shared|DESIGN\.md|perf-study")


def test_the_repository_stands_alone():
    """No tracked file cites planning files outside the repository."""
    if not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    try:
        run = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True)
    except (OSError, subprocess.CalledProcessError) as e:  # no git, or not our checkout
        pytest.skip(f"git ls-files failed: {e}")
    listed = run.stdout.decode().split("\0")
    suffixes = {".py", ".md", ".toml", ".yml", ".yaml", ".cfg", ".txt", ".json", ""}
    citing = []
    for name in filter(None, listed):
        path = ROOT / name
        if path.suffix not in suffixes or not path.is_file():
            continue
        text = path.read_text(encoding="utf-8", errors="replace")
        citing += [
            f"{name}:{i}"
            for i, line in enumerate(text.splitlines(), 1)
            if OUTSIDE_CITATION.search(line) and "OUTSIDE_CITATION" not in line
        ]
    assert citing == []
