"""Validate JSON documents against the published schemas in ``icropt/schemas/``.

::

    from support_schema import assert_valid

    assert_valid(json.loads(out), "solve")  # icropt/schemas/solve.schema.json

Every ``icropt/schemas/*.schema.json`` is loaded into one registry under its
``$id``, so that schemas may refer to each other by relative ``$ref``
(``"icr.schema.json#/$defs/region"``).
"""

from __future__ import annotations

import functools
import json
from pathlib import Path
from typing import Any

import pytest

SCHEMAS = Path(__file__).resolve().parent.parent / "icropt" / "schemas"
#: The JSON Schema dialect of every published schema.
DIALECT = "https://json-schema.org/draft/2020-12/schema"
#: Longest validation message shown (jsonschema's may quote a whole document).
MESSAGE_CHARS = 300


def schema_names() -> list[str]:
    """Names of the published schemas (``solve`` for ``solve.schema.json``), sorted."""
    return sorted(p.name[: -len(".schema.json")] for p in SCHEMAS.glob("*.schema.json"))


@functools.cache
def load_schema(name: str) -> dict[str, Any]:
    """The schema ``icropt/schemas/<name>.schema.json``, parsed."""
    path = SCHEMAS / f"{name}.schema.json"
    if not path.is_file():
        raise FileNotFoundError(f"no schema {path.name} in {SCHEMAS} (have: {schema_names()})")
    return json.loads(path.read_text(encoding="utf-8"))


@functools.cache
def _registry():
    from referencing import Registry, Resource

    resources = []
    for name in schema_names():
        schema = load_schema(name)
        resources.append((schema["$id"], Resource.from_contents(schema)))
    return Registry().with_resources(resources)


@functools.cache
def validator(name: str):
    """A ``jsonschema`` validator of ``<name>.schema.json`` that resolves the other schemas."""
    from jsonschema import Draft202012Validator

    schema = load_schema(name)
    Draft202012Validator.check_schema(schema)
    return Draft202012Validator(schema, registry=_registry())


def errors(document: Any, schema_name: str) -> list[str]:
    """Every way ``document`` breaks the schema, one line each (empty when valid).

    ``document`` is first passed through strict JSON (``json.dumps`` with
    ``allow_nan=False``, then ``json.loads``), as a reader would see it:
    tuples become lists, and NaN or infinity fail.
    """
    try:
        doc = json.loads(json.dumps(document, allow_nan=False))
    except (TypeError, ValueError) as e:
        return [f"not strict JSON: {e}"]
    out = []
    for err in sorted(validator(schema_name).iter_errors(doc), key=lambda e: list(e.path)):
        where = "/".join(str(p) for p in err.absolute_path) or "(root)"
        message = err.message
        if len(message) > MESSAGE_CHARS:
            message = message[: MESSAGE_CHARS - 3] + "..."
        out.append(f"at {where}: {message}")
    return out


def assert_valid(document: Any, schema_name: str) -> None:
    """Fail the calling test unless ``document`` is valid against ``<schema_name>.schema.json``.

    Parameters
    ----------
    document : JSON-ready value
        A parsed document (``json.loads`` of a command's output) or a dict such
        as ``ICR.to_dict()``; it must survive strict JSON (no NaN, no infinity).
    schema_name : str
        ``"solve"`` for ``icropt/schemas/solve.schema.json``, and so on.
    """
    problems = errors(document, schema_name)
    if problems:
        shown = "\n  ".join(problems[:10])
        more = f"\n  ... and {len(problems) - 10} more" if len(problems) > 10 else ""
        pytest.fail(f"not a valid {schema_name}.schema.json document:\n  {shown}{more}")
