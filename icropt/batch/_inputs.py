"""A batch's objects: :func:`read_objects` (files, directories, globs and
FeatureCollections) and the items of what :func:`~icropt.batch.solve_many` is given.
"""

from __future__ import annotations

import glob
import os
import time
import warnings
from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import Any

from .._messages import one_line
from ..errors import ICRError, InputWarning, ParameterError, ParseError
from ._rows import BatchItem


def _listed(paths: list[str], limit: int = 5) -> str:
    shown = ", ".join(repr(p) for p in paths[:limit])
    return shown + (f" and {len(paths) - limit} more" if len(paths) > limit else "")


def _expand(inputs: Sequence[str | os.PathLike]) -> list[str]:
    """Input files in order: files as given, directories walked, globs matched.

    A directory is searched for every registered input format
    (:func:`icropt.readers.registry.extensions`, ``searched``); the other
    files it holds, and its hidden files, are skipped and listed in one
    :class:`~icropt.errors.InputWarning` per directory.
    """
    from ..readers import EXAMPLE_PREFIX, registry

    exts = registry.extensions(searched=True)
    out: list[str] = []
    seen: set[str] = set()

    def add(path: str) -> None:
        key = os.path.normpath(path) if path != "-" else path
        if key not in seen:
            seen.add(key)
            out.append(key)

    for raw in inputs:
        if not isinstance(raw, (str, os.PathLike)):
            raise ParameterError(f"inputs must be paths, got {type(raw).__name__} {raw!r}")
        spec = os.fspath(raw)
        if spec == "-" or spec.startswith(EXAMPLE_PREFIX):
            add(spec)
        elif os.path.isdir(spec):
            found, skipped, hidden = [], [], 0
            for root, dirs, files in os.walk(spec):
                hidden += sum(1 for d in dirs if d.startswith("."))
                dirs[:] = sorted(d for d in dirs if not d.startswith("."))
                for f in files:
                    path = os.path.join(root, f)
                    if f.startswith("."):
                        hidden += 1
                    elif os.path.splitext(f)[1].lower() in exts:
                        found.append(path)
                    else:
                        skipped.append(path)
            if not found:
                raise ParseError(
                    f"directory {spec!r} holds no input files ({', '.join(exts)})"
                    + (f"; it holds {_listed(sorted(skipped))}" if skipped else "")
                )
            what = []
            if skipped:
                s = "s" if len(skipped) != 1 else ""
                what.append(
                    f"{len(skipped)} file{s} of another format ({_listed(sorted(skipped))})"
                )
            if hidden:
                s = "s" if hidden != 1 else ""
                what.append(f"{hidden} hidden file{s} or folder{s}")
            if what:
                warnings.warn(
                    f"directory {spec!r}: skipped {' and '.join(what)}; from a directory batch "
                    f"reads {', '.join(exts)}",
                    InputWarning,
                    stacklevel=3,
                )
            for f in sorted(found):
                add(f)
        elif os.path.exists(spec):
            add(spec)
        elif glob.has_magic(spec):
            matches = sorted(p for p in glob.glob(spec, recursive=True) if os.path.isfile(p))
            if not matches:
                raise ParseError(f"no file matches {spec!r}")
            for f in matches:
                add(f)
        else:
            raise ParseError(f"cannot read {spec!r}: no such file or directory")
    return out


def _error_item(source, feature, fid, e: BaseException, t0: float) -> BatchItem:
    return BatchItem(
        source=source,
        feature=feature,
        id=fid,
        error=one_line(e),
        error_type=type(e).__name__,
        read_seconds=time.perf_counter() - t0,
    )


def _items_from_file(
    path: str, options: Mapping[str, Any], names: Mapping[str, str] | None
) -> Iterator[BatchItem]:
    """The objects of one input, read as ``icropt solve`` reads it
    (:func:`icropt.readers.read_features`), each option where it fits the format."""
    from ..readers import read_features

    t0 = time.perf_counter()
    n = 0
    try:
        for f in read_features(path, fitting_options=True, option_names=names, **options):
            fid = None if f.name is None else str(f.name)
            if f.error is not None:
                yield _error_item(path, f.index, fid, f.error, t0)
            else:
                seconds = time.perf_counter() - t0
                yield BatchItem(path, f.index, fid, f.geometry, read_seconds=seconds)
            n += 1
            t0 = time.perf_counter()
    except ICRError as e:  # the input as a whole does not read: one error row
        yield _error_item(path, None, None, e, t0)
        return
    if n == 0:  # an empty FeatureCollection: said, not skipped
        label = "standard input" if path == "-" else repr(path)
        e = ParseError(f"{label}: the GeoJSON FeatureCollection holds no features")
        yield _error_item(path, None, None, e, t0)


def read_objects(
    inputs: Sequence[str | os.PathLike],
    *,
    option_names: Mapping[str, str] | None = None,
    **options: Any,
) -> Iterator[BatchItem]:
    """The objects of files, directories, globs and FeatureCollections, one by one.

    Parameters
    ----------
    inputs : sequence of str or os.PathLike
        Each a file (any format :func:`icropt.readers.read_outline` reads), a
        directory (walked recursively for files of every input format, by
        extension, hidden ones skipped, in sorted order; what it skips is
        listed in an :class:`~icropt.errors.InputWarning`), a glob pattern
        (``**`` allowed), ``"-"`` (standard input) or ``example:NAME``. A
        GeoJSON FeatureCollection gives one object per feature, with its
        index as ``feature`` and its ``id`` or ``properties.name`` as ``id``.
    option_names : mapping, optional
        How messages and warnings name the options (the command line passes
        its flags), as for :func:`icropt.readers.read_outline`.
    **options
        Reader options (``pixel_size``, ``simplify_px``, ``flatten_tolerance``,
        ...; see :func:`icropt.readers.read_outline`), each applied to the
        files of the formats it fits, left out for the others.

    Returns
    -------
    iterator of BatchItem
        In input order, read lazily; an object that cannot be read or is
        invalid gives an item with ``error`` set instead of a geometry.

    Raises
    ------
    icropt.errors.ParseError
        Before anything is read, when an input does not exist, a glob matches
        no file or a directory holds no input file.
    icropt.errors.ParameterError
        When an input is not a path, or an option is unknown.

    Notes
    -----
    Every file is read as ``icropt solve`` reads it (the same strict JSON:
    duplicate keys refused, huge integers an error row; the same input cap,
    also for a symlink to ``/dev/zero`` or ``-``), then each object is
    validated by :func:`icropt.readers.load_geometry`, in O(n log n) for n
    vertices.
    """
    from ..readers import registry

    known = {o for f in registry.formats().values() for o in f.options}
    unknown = sorted(k for k in options if k not in known)
    if unknown:
        raise ParameterError(
            f"unknown reader option {unknown[0]!r}; known: {', '.join(sorted(known))}"
        )
    if isinstance(inputs, (str, os.PathLike)):
        inputs = [inputs]
    paths = _expand(inputs)
    return (item for path in paths for item in _items_from_file(path, options, option_names))


def items_from_objects(objects) -> Iterator[BatchItem]:
    """:class:`BatchItem` objects from what :func:`solve_many` was given (checked now,
    read lazily)."""
    if isinstance(objects, Mapping):
        pairs: Iterable = ((k, str(name), g) for k, (name, g) in enumerate(objects.items()))
    else:
        if isinstance(objects, (str, bytes)) or not isinstance(objects, Iterable):
            raise ParameterError(
                "objects must be an iterable of objects, BatchItems or a mapping of names "
                f"to objects; got {type(objects).__name__}"
            )
        pairs = ((k, None, g) for k, g in enumerate(objects))
    return _load_items(pairs)


def _load_items(pairs) -> Iterator[BatchItem]:
    from ..readers import load_geometry

    for k, name, g in pairs:
        if isinstance(g, BatchItem):
            yield g
            continue
        t0 = time.perf_counter()
        try:
            geom = load_geometry(g)
        except ICRError as e:
            yield _error_item(None, k, name, type(e)(f"object {k}: {e}"), t0)
            continue
        yield BatchItem(None, k, name, geom, read_seconds=time.perf_counter() - t0)
