"""Every shell command of README.md and docs/*.md runs as written (tests/test_doc_commands.py).

The commands are taken from the pages themselves: the lines of ```sh and
```bash blocks, the command lines of indented and plain code blocks (those
starting with ``icropt``, ``python``, ``make``, ``pip``, ...), and the ``$ ...``
lines of transcripts, the included ``docs/snippets/*.txt`` among them. Each is
run from a folder laid out like a clone (``examples/``, ``benchmarks/`` and
``docs/``, its pictures folder empty so that no ``--plot`` overwrites a tracked
picture), page by page in order, so that a command may use a file an earlier
one wrote. A command exits with the status its transcript shows (``$ echo $?``)
or 0, and a transcript of ``docs/snippets/`` is what the command prints now,
wall-clock times elided as ``docs/gallery.py`` elides them: so ``make docs``
leaves every tracked snippet as it is.

Every command is run but those :data:`NOT_RUN` and :data:`RUN_ELSEWHERE` list,
each with its reason; :data:`ADAPTED` lists the ones run with a change and why,
:data:`STATUS` the exit statuses the prose gives. A rule that no command matches
fails the test, so the lists stay those of the pages. About a minute (50 s at
load 10 on 2 cores, a Dask batch of the README's and one of docs/batch.md's).
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = [ROOT / "README.md", *sorted(DOCS.glob("*.md"))]

#: Fenced blocks whose every line is a command.
SHELL_LANGS = {"sh", "bash", "shell", "console"}
#: In indented and plain fenced blocks, the lines that are commands start so.
COMMAND_START = re.compile(r"^(icropt|python3?|make|pip|\.venv/bin/\S+|echo)(\s|$)")
#: A snippet include (``pymdownx.snippets``).
INCLUDE = re.compile(r'^\s*--8<--\s+"([^"]+)"\s*$')

#: Commands not run here, by a regular expression on the command, with the reason.
NOT_RUN: dict[str, str] = {
    r"^make (demo|test|docs)\b": (
        "make targets: `make test` runs this suite and `make docs` regenerates what this "
        "test compares; `make demo` runs `icropt solve examples/letter-a.wkt --half-angle 20 "
        "--plot demo.png`, which runs here as snippets/solve-letter-a.txt"
    ),
    r"^(python3 -m venv|(\.venv/bin/)?pip install)\b": (
        "installs packages (from the network); the tests run in that installation"
    ),
    r"--scheduler t(cp|ls)://10\.0\.0\.5:8786": "needs the Dask cluster at that address",
    r"-m pytest\b": "runs tests: the suite runs them",
}
#: Transcripts run and compared by another test, by page.
RUN_ELSEWHERE: dict[str, str] = {
    "inputs.md": "tests/test_readers_docs.py runs the page's doctests (which write its files) "
    "and then its transcripts, and compares their output",
}
#: Commands run with a change, by a regular expression on the command: (replacement, reason).
ADAPTED: dict[str, tuple[str, str]] = {
    r"^(python benchmarks/glyphs\.py \S+(?: --directory)?(?: --fonts \S+)?)(?: --limit \d+)?"
    r"(\s*(?:#.*)?)$": (
        r"\1 --limit 20\2",
        "a few glyphs, not thousands: the whole font takes ~10 s and the batch.md batch "
        "of 1000 glyphs a minute; the commands and options are those written",
    ),
}
#: Exit statuses the prose gives (not a ``$ echo $?``), by a regular expression on the command.
STATUS: dict[str, tuple[int, str]] = {
    r"^icropt batch examples/ bowtie\.wkt glyphs\.geojson ": (
        4,
        "batch.md: 'and exit status 4 (some rows are errors)', the bow tie's",
    ),
}
#: Seconds any one command may take.
COMMAND_TIMEOUT = 120


@dataclass(frozen=True)
class Command:
    """One command of a page: where, what, and what its transcript shows."""

    page: str
    line: int
    text: str
    #: The exit status shown (``$ echo $?``), else 0.
    status: int = 0
    #: The snippet file holding the transcript, when it is one.
    snippet: str | None = None
    #: A transcript's text for this command (its ``$`` line, output and status), as shown.
    transcript: str | None = None

    @property
    def where(self) -> str:
        return f"{self.page}:{self.line}" + (f" ({self.snippet})" if self.snippet else "")


def logical_lines(lines: list[str]) -> list[tuple[int, str]]:
    """``(index, line)`` with backslash continuations joined."""
    out: list[tuple[int, str]] = []
    k = 0
    while k < len(lines):
        start, text = k, lines[k].rstrip()
        while text.endswith("\\") and k + 1 < len(lines):
            k += 1
            text = text[:-1].rstrip() + " " + lines[k].strip()
        out.append((start, text.strip()))
        k += 1
    return out


def transcripts(text: str, page: str, line: int, snippet: str | None) -> list[Command]:
    """The ``$ ...`` commands of a transcript, each with its exit status."""
    found: list[Command] = []
    lines = text.splitlines()
    starts = [k for k, ln in enumerate(lines) if ln.startswith("$ ")]
    for n, k in enumerate(starts):
        cmd = lines[k][2:].strip()
        if cmd == "echo $?":
            continue
        end = starts[n + 1] if n + 1 < len(starts) else len(lines)
        status = 0
        if end < len(lines) and lines[end] == "$ echo $?":
            status = int(lines[end + 1])
            end += 2
        shown = "".join(ln + "\n" for ln in lines[k:end])
        found.append(Command(page, line + k, cmd, status, snippet, shown))
    return found


def page_commands(path: Path) -> list[Command]:
    """Every command of one page, in order."""
    lines = path.read_text(encoding="utf-8").splitlines()
    name = path.name
    found: list[Command] = []
    k = 0
    while k < len(lines):
        fence = re.match(r"^\s*(```+|~~~+)\s*([\w-]*)", lines[k])
        if fence:
            mark, lang = fence[1], fence[2]
            end = k + 1
            while end < len(lines) and not lines[end].strip().startswith(mark):
                end += 1
            indent = len(lines[k]) - len(lines[k].lstrip())  # a block in an admonition
            body = [ln[indent:] if ln[:indent].isspace() else ln for ln in lines[k + 1 : end]]
            if lang in SHELL_LANGS:
                for j, text in logical_lines(body):
                    if text and not text.startswith("#"):
                        found.append(Command(name, k + 2 + j, text))
            elif lang in ("", "text"):
                for j, ln in enumerate(body):
                    inc = INCLUDE.match(ln)
                    if inc:
                        snip = (DOCS / inc[1]).read_text(encoding="utf-8")
                        found += transcripts(snip, name, k + 2 + j, inc[1])
                found += transcripts("\n".join(body), name, k + 2, None)
                if not any(ln.startswith("$ ") for ln in body):
                    found += [
                        Command(name, k + 2 + j, text)
                        for j, text in logical_lines(body)
                        if COMMAND_START.match(text)
                    ]
            k = end + 1
            continue
        if lines[k].startswith("    ") and (k == 0 or not lines[k - 1].strip()):
            end = k
            while end < len(lines) and (lines[end].startswith("    ") or not lines[end].strip()):
                end += 1
            body = [ln[4:] for ln in lines[k:end]]
            found += [
                Command(name, k + 1 + j, text)
                for j, text in logical_lines(body)
                if COMMAND_START.match(text)
            ]
            k = end
            continue
        k += 1
    return found


def all_commands() -> list[Command]:
    return [c for page in PAGES for c in page_commands(page)]


def not_run_reason(cmd: Command) -> str | None:
    if cmd.page in RUN_ELSEWHERE and cmd.snippet is None:
        return RUN_ELSEWHERE[cmd.page]
    for pattern, reason in NOT_RUN.items():
        if re.search(pattern, cmd.text):
            return reason
    return None


def as_run(text: str) -> str:
    """The command as run here (see :data:`ADAPTED`)."""
    for pattern, (replacement, _) in ADAPTED.items():
        text = re.sub(pattern, replacement, text)
    return text


@pytest.fixture(scope="module")
def clone(tmp_path_factory) -> Path:
    """A folder laid out like the repository for a reader: examples/ and benchmarks/ as
    they are, docs/ with every file but an empty img/."""
    where = tmp_path_factory.mktemp("clone")
    for name in ("examples", "benchmarks"):
        (where / name).symlink_to(ROOT / name)
    (where / "docs").mkdir()
    for entry in DOCS.iterdir():
        if entry.name not in ("img", "__pycache__"):
            (where / "docs" / entry.name).symlink_to(entry)
    (where / "docs" / "img").mkdir()
    return where


def gallery_module():
    sys.path.insert(0, str(DOCS))
    try:
        import gallery
    finally:
        sys.path.remove(str(DOCS))
    return gallery


def run_shell(text: str, cwd: Path) -> tuple[int, str]:
    """Run ``text`` with bash from ``cwd``, this Python's icropt and python first on PATH."""
    env = {**os.environ, "MPLBACKEND": "Agg", "COLUMNS": "80"}
    env["PATH"] = os.path.dirname(sys.executable) + os.pathsep + env.get("PATH", "")
    proc = subprocess.run(
        ["bash", "-c", text],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=COMMAND_TIMEOUT,
    )
    return proc.returncode, proc.stdout + proc.stderr


def run_one(cmd: Command, cwd: Path, gallery) -> str | None:
    """Run one command; a sentence on what went wrong, or None."""
    text = as_run(cmd.text)
    plain = text.startswith("icropt ") and not re.search(r"[|<>;&$`]", text)
    pipe = re.fullmatch(r"(echo '[^']*') \| (icropt .*)", text)
    if cmd.transcript is not None and (plain or pipe):
        # a transcript: exactly what docs/gallery.py writes for it (times elided)
        stdin = None
        if pipe:
            stdin = shlex.split(pipe[1])[1] + "\n"
            text = pipe[2]
        args = shlex.split(text)[1:]
        try:
            got = gallery.transcript(
                "",
                args,
                stdin=stdin,
                expect=cmd.status,
                pipe=pipe[1] if pipe else "",
                cwd=cwd,
                write=False,
            )
        except SystemExit as e:
            return str(e)
        if got != cmd.transcript:
            return f"prints other than the page shows (run docs/gallery.py):\n{got}"
        return None
    if plain:
        out, err = io.StringIO(), io.StringIO()
        old = os.getcwd()
        try:
            os.chdir(cwd)
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                from icropt.cli import main

                code = main(shlex.split(text, comments=True)[1:])
        finally:
            os.chdir(old)
        output = out.getvalue() + err.getvalue()
    else:
        code, output = run_shell(text, cwd)
    want = next((st for p, (st, _) in STATUS.items() if re.search(p, cmd.text)), cmd.status)
    if code != want:
        return f"exit status {code}, the page says {want}:\n{output[-2000:]}"
    return None


def test_the_pages_hold_the_commands_they_should():
    # guards the extraction: each kind of block is found
    commands = all_commands()
    texts = {c.text for c in commands}
    readme_batch = "icropt batch examples/ --mu 0.2:0.6:0.1 --no-certify -o rows.jsonl"
    assert any(t.startswith(readme_batch) for t in texts)
    assert any(c.page == "README.md" and c.text.startswith("make demo") for c in commands)
    assert any(c.page == "gallery.md" and c.text.startswith("python -c") for c in commands)
    assert any(c.snippet == "snippets/error-missing.txt" and c.status == 2 for c in commands)
    assert any(c.text.startswith("icropt batch examples/ bowtie.wkt glyphs.geojson --half-angle")
               and c.text.endswith("-o glyphs.jsonl") for c in commands)  # fmt: skip
    assert len(commands) > 60


def test_every_rule_is_used():
    commands = all_commands()
    for pattern in NOT_RUN:
        assert any(re.search(pattern, c.text) for c in commands), f"no command matches {pattern}"
    for pattern in [*ADAPTED, *STATUS]:
        assert any(re.search(pattern, c.text) for c in commands), f"no command matches {pattern}"
    for page in RUN_ELSEWHERE:
        assert any(c.page == page for c in commands), page


def test_every_command_in_the_readme_and_docs_runs(clone):
    gallery = gallery_module()
    failures = []
    done: set[tuple[str, str]] = set()
    for cmd in all_commands():
        if not_run_reason(cmd) is not None:
            continue
        key = (cmd.text, cmd.snippet or "")
        if key in done:  # the same snippet included twice
            continue
        done.add(key)
        problem = run_one(cmd, clone, gallery)
        if problem:
            failures.append(f"{cmd.where}: {cmd.text}\n  {problem}")
    assert not failures, "\n\n".join(failures)


NUMBER_WORDS = ["no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine"]


def test_batch_page_counts_the_examples():
    text = (DOCS / "batch.md").read_text(encoding="utf-8")
    said = re.search(r"runs the (\w+) files of `examples/`", text)
    assert said, "batch.md no longer says how many files examples/ holds"
    files = [p for p in (ROOT / "examples").iterdir() if p.is_file()]
    assert NUMBER_WORDS.index(said[1]) == len(files), [p.name for p in files]
    rows = re.search(r"(\d+) rows, \((\d+) \+ 1 \+ 1000\) objects", text)
    assert rows and int(rows[2]) == len(files) and int(rows[1]) == (len(files) + 1001) * 4
