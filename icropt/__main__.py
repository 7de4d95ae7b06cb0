"""``python -m icropt``: the command line (see :mod:`icropt.cli`)."""

from __future__ import annotations

from .cli import main

if __name__ == "__main__":  # pragma: no branch
    raise SystemExit(main())
