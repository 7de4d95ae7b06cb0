"""The reader registry: each input format says, in one place, how it is chosen and read.

Every reader module registers one :class:`Format` when it is imported (at its
end: ``FORMAT = register(Format(...))``): its name, the file extensions it
takes, how it recognises its own first bytes, its options and the function
that reads it. :mod:`icropt.readers` imports every reader module, so the
registry is complete once ``icropt.readers`` is; the entry point
(:func:`icropt.readers.read_outline`), ``icropt batch``'s directory search and
the command line's option checks all ask the registry, so a new format is
added by writing its module alone (and importing it in ``icropt.readers``).

A file is read by the format of its extension; a file of another extension,
and standard input, by the first format (in registration order) whose
``sniff`` recognises its first bytes; else by the fallback format, text.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from .._messages import excerpt
from ..errors import InputError, ParameterError
from ._raw import Raw

__all__ = ["Format", "register", "formats", "get", "by_extension", "sniff", "extensions"]

#: The format that reads what no other recognises.
FALLBACK = "text"


@dataclass(frozen=True)
class Format:
    """One input format: how it is chosen, its options and its reader.

    Attributes
    ----------
    name : str
        Short name (``"image"``), the value of ``format=``.
    title : str
        What messages call it (``"an image"``).
    extensions : tuple of str
        File extensions, lower case with the dot (``(".png", ".jpg")``).
    options : tuple of str
        The keyword options its reader takes (``("pixel_size", ...)``).
    read : callable
        ``read(data, ext, *, max_vertices, **options) -> Raw``: the file's
        bytes (at most :data:`icropt.readers.MAX_INPUT_BYTES`), its extension
        (``""`` for standard input), the vertex limit (a reader may refuse
        early, before the entry point counts) and the options given (None
        values left out).
    read_all : callable or None
        For a format whose files may hold several objects (GeoJSON
        FeatureCollections): ``read_all(data, ext, *, max_vertices,
        **options)`` yields ``(index, name, Raw or InputError)`` for each, the
        index None for a file of one object; None: every file holds one.
    sniff : callable or None
        ``sniff(head) -> bool``: whether the first bytes of a file of another
        extension are of this format; None: only by extension.
    check_head : callable or None
        ``check_head(head)``: raise :class:`~icropt.errors.ParseError` when the
        first bytes show that the input is not of this format, before the rest
        is read (text refuses binary data this way); None: no early check.
    needs : str
        What must be installed, for the documentation (``""``: nothing).
    searched : tuple of str or None
        The extensions a directory search (``icropt batch DIR``) takes; None:
        all of ``extensions`` (text leaves ``.txt`` out: notes are no inputs).
    """

    name: str
    title: str
    extensions: tuple[str, ...]
    options: tuple[str, ...]
    read: Callable[..., Raw]
    read_all: Callable[..., Iterator[tuple[int | None, Any, Raw | InputError]]] | None = None
    sniff: Callable[[bytes], bool] | None = None
    check_head: Callable[[bytes], None] | None = None
    needs: str = ""
    searched: tuple[str, ...] | None = None


_REGISTRY: dict[str, Format] = {}


def register(fmt: Format) -> Format:
    """Add a format to the registry and return it.

    Raises
    ------
    ValueError
        The name, or one of its extensions, is already registered (a
        programming error, not an input error).
    """
    if fmt.name in _REGISTRY:
        raise ValueError(f"input format {fmt.name!r} is registered twice")
    taken = {e: f.name for f in _REGISTRY.values() for e in f.extensions}
    for ext in fmt.extensions:
        if ext != ext.lower() or not ext.startswith("."):
            raise ValueError(f"extension {ext!r} of format {fmt.name!r}: expected '.lower'")
        if ext in taken:
            raise ValueError(f"extension {ext!r} is registered by {taken[ext]!r} already")
    _REGISTRY[fmt.name] = fmt
    return fmt


def formats() -> Mapping[str, Format]:
    """Every registered format by name, in registration order (read-only)."""
    return MappingProxyType(_REGISTRY)


def get(name: Any) -> Format:
    """The format called ``name``.

    Raises
    ------
    icropt.errors.ParameterError
        No format has that name; the message lists those that do.
    """
    fmt = _REGISTRY.get(name) if isinstance(name, str) else None
    if fmt is None:
        raise ParameterError(
            f"unknown format {excerpt(name)}; choose one of {', '.join(_REGISTRY)}"
        )
    return fmt


def by_extension(ext: str) -> Format | None:
    """The format registered for the file extension ``ext`` (``".png"``), or None."""
    ext = ext.lower()
    for fmt in _REGISTRY.values():
        if ext in fmt.extensions:
            return fmt
    return None


def extensions(searched: bool = False) -> tuple[str, ...]:
    """Every registered file extension, in registration order; with ``searched``, those a
    directory search takes (see :attr:`Format.searched`)."""
    return tuple(
        e
        for fmt in _REGISTRY.values()
        for e in (fmt.searched if searched and fmt.searched is not None else fmt.extensions)
    )


def sniff(head: bytes) -> Format:
    """The format of input that starts with ``head``: the first that recognises it, else text."""
    for fmt in _REGISTRY.values():
        if fmt.sniff is not None and fmt.sniff(head):
            return fmt
    return _REGISTRY[FALLBACK]
