"""The published JSON Schemas of icropt's documents, shipped in the package.

``icropt/schemas/NAME.schema.json`` (draft 2020-12), installed with the wheel
and published with the documentation (``docs/schemas/`` is the same folder):
:func:`schema` returns one, parsed; :func:`schema_names` lists them. The
schemas refer to each other by relative ``$ref`` under their ``$id``, so a
validator needs them all:

>>> import icropt
>>> names = icropt.schema_names()
>>> "solve" in names and "icr" in names
True
>>> icropt.schema("solve")["$id"].endswith("/solve.schema.json")
True
"""

from __future__ import annotations

import json
from importlib import resources
from typing import Any

from .errors import ParameterError

__all__ = ["schema", "schema_names"]

#: The folder of the schemas inside the package.
SCHEMA_FOLDER = "schemas"
SUFFIX = ".schema.json"


def _folder():
    return resources.files(__package__ or "icropt") / SCHEMA_FOLDER


def schema_names() -> tuple[str, ...]:
    """Names of the published schemas, sorted (``"solve"`` for ``solve.schema.json``).

    Returns
    -------
    tuple of str
    """
    return tuple(
        sorted(p.name[: -len(SUFFIX)] for p in _folder().iterdir() if p.name.endswith(SUFFIX))
    )


def schema(name: str) -> dict[str, Any]:
    """The JSON Schema ``name``, parsed (a new dict each call).

    Parameters
    ----------
    name : str
        One of :func:`schema_names`: ``"icr"`` (``ICR.to_dict()``), ``"solve"``
        (``icropt solve --format json``), ``"icr-geojson"``, ``"solve-geojson"``,
        ``"solve-top"``, ``"solve-top-geojson"``, ``"gspace"``, ``"sweep"``,
        ``"sweep-row"``, ``"batch-line"``, ``"three-finger"``,
        ``"three-finger-geojson"``; ``"solve.schema.json"`` is accepted too.

    Returns
    -------
    dict
        The schema as ``json.loads`` gives it.

    Raises
    ------
    icropt.errors.ParameterError
        For a name that is not one of them (the message lists them).

    Examples
    --------
    >>> import icropt
    >>> icropt.schema("icr")["$schema"]
    'https://json-schema.org/draft/2020-12/schema'
    """
    if not isinstance(name, str):
        raise ParameterError(f"name must be a schema name (a str); got {type(name).__name__}")
    key = name[: -len(SUFFIX)] if name.endswith(SUFFIX) else name
    names = schema_names()
    if key not in names:
        raise ParameterError(f"name: no schema {name!r}; the schemas are {', '.join(names)}")
    text = (_folder() / f"{key}{SUFFIX}").read_text(encoding="utf-8")
    out: dict[str, Any] = json.loads(text)
    return out
