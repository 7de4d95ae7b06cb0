"""Unit tests of icropt._messages (one line, cut, quoted values, keywords renamed) and of
the command line's table of option names, icropt.cli._options."""

from __future__ import annotations

import numpy as np
import pytest

from icropt._messages import (
    CLI_LINE_CHARS,
    EXCERPT_CHARS,
    MESSAGE_CHARS,
    cut,
    excerpt,
    one_line,
    path_label,
    rename_keywords,
    short_repr,
)
from icropt.cli import build_parser
from icropt.cli._options import OPTION_NAMES, READER_FLAGS, THREE_FINGER_FLAGS, with_option_names


@pytest.mark.parametrize("limit", [3, 4, 10, 11, 12, 100])
def test_cut_keeps_short_text_and_cuts_long_text_to_the_limit(limit):
    text = "abcdefghijk"  # 11 characters
    got = cut(text, limit)
    if len(text) <= limit:
        assert got == text
    else:
        assert len(got) == limit and got.endswith("...") and text.startswith(got[:-3])


def test_one_line_makes_every_run_of_whitespace_one_space():
    assert one_line("  a\n\tb  \r\n c ") == "a b c"
    assert one_line(ValueError("x\ny")) == "x y"
    assert one_line("word " * 200, CLI_LINE_CHARS) == cut(" ".join(["word"] * 200), 500)
    assert len(one_line("x" * 1000, MESSAGE_CHARS)) == MESSAGE_CHARS


def test_short_repr_is_one_cut_line_of_the_repr():
    assert short_repr("a\nb") == "'a\\nb'"
    assert short_repr(np.float64(2.5)) == repr(np.float64(2.5))
    long = short_repr(list(range(100)))
    assert len(long) == 40 and long.startswith("[0, 1, 2") and long.endswith("...")


def test_excerpt_and_path_label_are_printable_and_short():
    assert excerpt("x\x00y") == "'x\\x00y'"
    assert len(excerpt("z" * 1000)) == EXCERPT_CHARS
    assert excerpt(10**5000).startswith("<an integer of about")
    assert excerpt({"a": [1, 2, 3, 4, 5]}) == "{'a': [1, 2, 3, 4, ...]}"
    label = path_label("/very/" + "long/" * 50 + "name.wkt")
    assert label.startswith("'...") and label.endswith("/name.wkt'") and len(label) == 120
    assert path_label("a\nb.wkt").isprintable()


@pytest.mark.parametrize(
    "message, expected",
    [
        ("option pixel_size does not apply", "--pixel-size does not apply"),
        ("pixel_size must be > 0, got 0", "--pixel-size must be > 0, got 0"),
        ("retry with certify=False (it is exact)", "retry with --no-certify (it is exact)"),
        ("k must be an integer >= 1; got 0", "--top must be an integer >= 1; got 0"),
        ("dashboard 'x' is not HOST:PORT", "--dashboard 'x' is not HOST:PORT"),
        ("dashboard is for the local cluster", "--dashboard is for the local cluster"),
        ("no answer within 5 s (connect_timeout)", "no answer within 5 s (--connect-timeout)"),
        ("tls_ca_file, tls_client_cert, tls_client_key", "--tls-ca-file, --tls-cert, --tls-key"),
        # plain words elsewhere stay words, and no keyword is renamed inside a longer name
        ("the local cluster's workers did not start", "the local cluster's workers did not start"),
        ("the k regions (dashboard http://x)", "the k regions (dashboard http://x)"),
        ("min_separation must be >= 0", "--min-separation must be >= 0"),
        ("max_widths and --max_width", "max_widths and --max_width"),
    ],
)
def test_the_command_line_names_its_options(message, expected):
    assert with_option_names(message) == expected


def test_no_names_change_nothing():
    assert rename_keywords("option pixel_size must be > 0", None) == "option pixel_size must be > 0"


def _flags() -> set[str]:
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    return {o for p in sub.choices.values() for a in p._actions for o in a.option_strings}


def test_every_option_of_the_table_is_an_option_of_a_subcommand():
    flags = _flags()
    assert set(OPTION_NAMES.values()) <= flags, set(OPTION_NAMES.values()) - flags
    assert set(READER_FLAGS) | set(THREE_FINGER_FLAGS) <= flags
    for table in (READER_FLAGS, THREE_FINGER_FLAGS):
        assert all(OPTION_NAMES[key] == flag for flag, key in table.items())
