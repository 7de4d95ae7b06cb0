"""Reading the bytes of a file or of standard input, with a size cap.

Nothing is read past :data:`MAX_INPUT_BYTES` (plus one byte, to tell that the
input is larger), whatever the file is: a regular file larger than the cap is
refused from its size alone, and a pipe, FIFO or character device such as
``/dev/zero`` stops at the cap. The first :data:`~icropt.readers.text.HEAD_BYTES`
are read first, so that binary data given as text is refused at once.
"""

from __future__ import annotations

import os
import stat
import sys
from typing import BinaryIO

from .._messages import excerpt, one_line, path_label
from ..errors import MissingFileError, ParseError
from .text import HEAD_BYTES

__all__ = ["MAX_INPUT_BYTES", "Source", "open_source"]

MAX_INPUT_BYTES = 256 * 2**20
"""Largest input read, in bytes (256 MiB): about ten million vertices of text,
fifty times more than :data:`~icropt.readers.validate.MAX_VERTICES` allows, or
a large image. Larger input is refused before it is read."""


def _too_large(label: str, size: int | None = None) -> ParseError:
    limit = f"{MAX_INPUT_BYTES // 2**20} MiB"
    what = f"is {size} bytes" if size is not None else f"holds more than {limit}"
    return ParseError(
        f"cannot read {label}: it {what}, more than icropt reads (MAX_INPUT_BYTES = {limit})"
    )


class Source:
    """An open input: its label for messages, extension, first bytes and the rest."""

    def __init__(self, stream: BinaryIO | None, label: str, ext: str, head: bytes) -> None:
        self._stream = stream
        self.label = label
        self.ext = ext
        self.head = head

    def read_all(self) -> bytes:
        """Return every byte of the input (at most :data:`MAX_INPUT_BYTES`), and close it."""
        if self._stream is None:
            return self.head
        try:
            rest = self._stream.read(MAX_INPUT_BYTES + 1 - len(self.head))
        except OSError as e:
            raise ParseError(
                f"cannot read {self.label}: {one_line(e.strerror or e, 80).lower()}"
            ) from None
        finally:
            self.close()
        data = self.head + rest
        if len(data) > MAX_INPUT_BYTES:
            raise _too_large(self.label)
        return data

    def close(self) -> None:
        """Close the input (standard input is left open)."""
        stream, self._stream = self._stream, None
        if stream is not None and stream is not getattr(sys.stdin, "buffer", None):
            stream.close()


def open_source(path: str | bytes | os.PathLike) -> Source:
    """Open a file, or standard input for ``"-"``, and read its first bytes.

    Raises
    ------
    icropt.errors.ParseError
        Missing, a directory, unreadable or too large; the message names the path.
    """
    if not isinstance(path, (str, bytes, os.PathLike)):
        raise ParseError(f"expected a file path, got {type(path).__name__} {excerpt(path)}")
    name = os.fsdecode(path)
    if name == "-":
        return _open_stdin()
    label = path_label(name)
    if "\x00" in name:
        raise ParseError(f"cannot read {label}: a file name cannot hold a NUL character")
    try:
        f = open(name, "rb")  # closed by Source
    except FileNotFoundError:
        raise MissingFileError(f"cannot read {label}: no such file", name) from None
    except IsADirectoryError:
        raise ParseError(f"cannot read {label}: it is a directory") from None
    except PermissionError:
        raise ParseError(f"cannot read {label}: permission denied") from None
    except OSError as e:
        raise ParseError(f"cannot read {label}: {one_line(e.strerror or e, 80).lower()}") from None
    try:
        st = os.fstat(f.fileno())
        if stat.S_ISDIR(st.st_mode):
            raise ParseError(f"cannot read {label}: it is a directory")
        if stat.S_ISREG(st.st_mode) and st.st_size > MAX_INPUT_BYTES:
            raise _too_large(label, st.st_size)
        head = f.read(HEAD_BYTES)
    except OSError as e:
        f.close()
        raise ParseError(f"cannot read {label}: {one_line(e.strerror or e, 80).lower()}") from None
    except BaseException:
        f.close()
        raise
    ext = os.path.splitext(name)[1].lower()
    return Source(f, label, ext, head)


def _open_stdin() -> Source:
    label = "standard input"
    stream = sys.stdin
    if stream is None:
        raise ParseError("cannot read standard input: there is none")
    buffer = getattr(stream, "buffer", None)
    try:
        if buffer is not None:
            return Source(buffer, label, "", buffer.read(HEAD_BYTES))
        text = stream.read(MAX_INPUT_BYTES + 1)
    except UnicodeDecodeError as e:
        raise ParseError(f"cannot read standard input: not UTF-8 text (offset {e.start})") from None
    except OSError as e:
        raise ParseError(f"cannot read standard input: {one_line(e.strerror or e, 80)}") from None
    if not isinstance(text, str):
        raise ParseError(f"cannot read standard input: got {type(text).__name__}, not text")
    data = text.encode("utf-8", "surrogatepass")
    if len(data) > MAX_INPUT_BYTES:
        raise _too_large(label)
    return Source(None, label, "", data)
