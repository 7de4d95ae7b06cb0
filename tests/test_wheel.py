"""The built wheel holds what an installed icropt needs: the JSON Schemas and py.typed.

Built offline from a copy of the package's own files (``pip wheel --no-deps
--no-build-isolation --no-index``: setuptools comes with the dev extra), installed
with ``pip install --target`` into a temporary folder, and used from there by a
fresh interpreter that cannot see the repository.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: What the wheel is built from (the rest of the repository is not in it).
SOURCES = ("pyproject.toml", "README.md", "LICENSE", "icropt")
SCHEMA_FILES = sorted(p.name for p in (ROOT / "icropt" / "schemas").glob("*.schema.json"))

USE = """
import json, sys
import icropt
names = icropt.schema_names()
print(json.dumps({
    "file": icropt.__file__,
    "names": list(names),
    "ids": [icropt.schema(n)["$id"] for n in names],
}))
"""


def pip(*args: str, cwd: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "pip", *args, "--no-index", "--disable-pip-version-check", "-q"],
        cwd=cwd, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    pytest.importorskip("setuptools", minversion="77")
    base = tmp_path_factory.mktemp("wheel")
    src = base / "src"
    src.mkdir()
    for name in SOURCES:
        path = ROOT / name
        if path.is_dir():
            shutil.copytree(path, src / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(path, src / name)
    pip("wheel", "--no-deps", "--no-build-isolation", "-w", str(base / "dist"), str(src), cwd=base)
    (found,) = (base / "dist").glob("icropt-*.whl")
    return found


@pytest.mark.slow
def test_the_wheel_holds_the_schemas_and_py_typed(wheel):
    assert len(SCHEMA_FILES) >= 12
    names = set(zipfile.ZipFile(wheel).namelist())
    missing = [f for f in SCHEMA_FILES if f"icropt/schemas/{f}" not in names]
    assert not missing, f"not in {wheel.name}: {missing}"
    assert "icropt/py.typed" in names


@pytest.mark.slow
def test_schemas_load_from_an_installed_wheel(wheel, tmp_path):
    site = tmp_path / "site"
    pip("install", "--no-deps", "--target", str(site), str(wheel), cwd=tmp_path)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)  # before the editable install's path
    proc = subprocess.run(
        [sys.executable, "-c", USE], cwd=tmp_path, env=env,
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert Path(out["file"]).resolve().is_relative_to(site.resolve()), out["file"]
    assert sorted(f"{n}.schema.json" for n in out["names"]) == SCHEMA_FILES
    pairs = zip(out["ids"], out["names"], strict=True)
    assert all(i.endswith(f"/{n}.schema.json") for i, n in pairs)
