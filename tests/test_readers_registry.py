"""Tests of icropt.readers.registry: each format registered once, chosen by extension or bytes."""

from __future__ import annotations

import pytest

from icropt.errors import ParameterError
from icropt.readers import FORMATS, READER_MODULES, registry


def test_every_reader_module_registers_its_format_in_order():
    assert (
        list(registry.formats()) == list(READER_MODULES) == ["text", "image", "svg", "dxf", "mesh"]
    )
    assert dict(FORMATS) == {name: f.options for name, f in registry.formats().items()}
    assert FORMATS["image"] == (
        "threshold",
        "invert",
        "pixel_size",
        "simplify_px",
        "min_feature_px",
        "pixel_unit",
    )
    assert FORMATS["text"] == ("feature",)


@pytest.mark.parametrize(
    ("ext", "name"),
    [(".PNG", "image"), (".tiff", "image"), (".svg", "svg"), (".dxf", "dxf"), (".off", "mesh"),
     (".geojson", "text"), (".txt", "text"), (".pdf", None)],
)  # fmt: skip
def test_extensions(ext, name):
    fmt = registry.by_extension(ext)
    assert (fmt.name if fmt else None) == name


@pytest.mark.parametrize(
    ("head", "name"),
    [
        (b"\x89PNG\r\n\x1a\n....", "image"),
        (b"BM....", "image"),
        (b"  <?xml version='1.0'?><svg/>", "svg"),
        (b"0\nSECTION\n2\nHEADER", "dxf"),
        (b"ply\nformat ascii 1.0", "mesh"),
        (b"solid box\n facet", "mesh"),
        (b"POLYGON ((0 0, 1 0, 1 1))", "text"),
        (b"\x00\x00\x00", "text"),  # refused by the text reader's first look, not sniffed
    ],
)
def test_sniffing(head, name):
    assert registry.sniff(head).name == name


def test_directory_search_leaves_notes_out():
    assert ".txt" in registry.extensions() and ".txt" not in registry.extensions(searched=True)
    assert ".png" in registry.extensions(searched=True)


def test_a_format_or_extension_is_registered_once():
    text = registry.get("text")
    with pytest.raises(ValueError, match="registered twice"):
        registry.register(text)
    clash = registry.Format("other", "other", (".wkt",), (), text.read)
    with pytest.raises(ValueError, match="'.wkt' is registered by 'text' already"):
        registry.register(clash)
    assert "other" not in registry.formats()


def test_unknown_format_names_the_known_ones():
    with pytest.raises(
        ParameterError, match="unknown format 'pdf'; choose one of text, image, svg"
    ):
        registry.get("pdf")
