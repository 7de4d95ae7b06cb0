"""Exceptions raised by icropt.

Every exception raised on purpose by icropt derives from :class:`ICRError`, so
``except icropt.ICRError`` catches all of them. Each message names the
parameter or the place in the input that is wrong. "No force-closure grasp
exists" is an answer (an :class:`~icropt.results.ICR` with value 0), never an
exception.

The hierarchy::

    ICRError
    ├── InputError (also a ValueError): the object cannot be used
    │   ├── ParseError: not WKT, GeoJSON, icropt's JSON form or an array
    │   │   └── MissingFileError (also a FileNotFoundError): no such input file
    │   └── GeometryError: it parses, but is not a valid outline
    │       ├── NotPolygonalError, TooFewVerticesError, NonFiniteError,
    │       └── SelfIntersectionError, HoleOutsideShellError, OverlappingPartsError
    ├── ParameterError (also a ValueError): an option is out of range
    ├── TooLargeError (also a ValueError): too many edge pairs; simplify the object
    ├── MissingExtraError (also an ImportError): an optional extra is not installed
    └── SolverError (also a RuntimeError): a convex solver failed
        └── CertificateError: the certificate disagrees with the exact optimum

Warnings (not errors: the call goes on)::

    ICRWarning (also a UserWarning)
    └── InputWarning: the input was changed on reading, or looks suspicious

The command line prints any of them as one line and exits with status 2
(``icropt: error: <message>``), except solver trouble, which is not the
input's fault: a :class:`SolverError` exits with status 3 (``icropt: solver
error: ...``) and a :class:`CertificateError` with status 5 (``icropt:
certificate error: ...``); see :mod:`icropt.cli`.

Examples
--------
>>> import icropt
>>> try:
...     icropt.optimal_icr("POLYGON ((0 0, 2 2, 2 0, 0 2, 0 0))")
... except icropt.errors.GeometryError as e:
...     print(type(e).__name__, "-", e)
SelfIntersectionError - ring 0 self-intersects near (1, 1) (polygon 0 exterior)
"""

from __future__ import annotations

import errno
import os

__all__ = [
    "ICRError",
    "InputError",
    "ParseError",
    "MissingFileError",
    "GeometryError",
    "NotPolygonalError",
    "TooFewVerticesError",
    "NonFiniteError",
    "SelfIntersectionError",
    "HoleOutsideShellError",
    "OverlappingPartsError",
    "ParameterError",
    "SolverError",
    "CertificateError",
    "TooLargeError",
    "MissingExtraError",
    "ICRWarning",
    "InputWarning",
]


class ICRError(Exception):
    """Base class of every error raised by icropt."""


class InputError(ICRError, ValueError):
    """The input object could not be read or is not a valid polygonal object."""


class ParseError(InputError):
    """The input text is not WKT, GeoJSON or icropt's JSON form, or is truncated."""


class MissingFileError(ParseError, FileNotFoundError):
    """The input file does not exist.

    Also a :class:`FileNotFoundError` (``errno`` ENOENT, ``filename`` the path),
    so ``except FileNotFoundError`` catches it as it catches ``open``'s.

    Parameters
    ----------
    message : str
        The message, naming the path.
    filename : str, optional
        The path as given.
    """

    def __init__(self, message: str, filename: str | None = None) -> None:
        super().__init__(message)
        self.errno = errno.ENOENT
        self.strerror = os.strerror(errno.ENOENT)
        self.filename = filename

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""

    def __reduce__(self):
        return (type(self), (str(self), self.filename))


class GeometryError(InputError):
    """The input parses but is not a valid object outline."""


class NotPolygonalError(GeometryError):
    """The geometry is not a Polygon or MultiPolygon (e.g. a point or a line)."""


class TooFewVerticesError(GeometryError):
    """A ring has fewer than three distinct vertices, or no area."""


class NonFiniteError(GeometryError):
    """A coordinate is NaN or infinite."""


class SelfIntersectionError(GeometryError):
    """A ring crosses or touches itself, or two rings of one polygon cross."""


class HoleOutsideShellError(GeometryError):
    """A hole lies outside its shell or crosses it."""


class OverlappingPartsError(GeometryError):
    """Two polygons of a multipolygon overlap or touch."""


class ParameterError(ICRError, ValueError):
    """An option is out of range or of the wrong kind (names the parameter)."""


class SolverError(ICRError, RuntimeError):
    """A convex solver failed; the message names the solver and what to try next."""


class CertificateError(SolverError):
    """A certificate's convex program disagrees with the combinatorial optimum.

    Raised instead of returning a result whose certificate gap exceeds
    :data:`icropt.tolerances.CERTIFICATE_RTOL`; the message gives the values,
    the cell range and what to try next.
    """


class TooLargeError(ICRError, ValueError):
    """The object is too large to solve within the memory limit; simplify it."""


class MissingExtraError(ICRError, ImportError):
    """An optional dependency is not installed; the message names the extra."""


class ICRWarning(UserWarning):
    """Base class of every warning issued by icropt."""


class InputWarning(ICRWarning):
    """The input was changed on reading, or looks suspicious.

    Issued, for example, when a reader drops specks or fills pin-holes, when
    simplification moves the outline by more than a stated tolerance, or when
    a slice passes through a face. The command line prints each as one line on
    standard error (``icropt: warning: <message>``).
    """
