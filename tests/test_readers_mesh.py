"""Tests of icropt.readers.mesh: cross-sections of triangle meshes (written by the tests)."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from support_readers import RECT_VALUE_20

import icropt
from icropt.errors import GeometryError, NotPolygonalError, ParameterError, ParseError
from icropt.readers import read_geometry_file, read_outline
from icropt.readers.mesh import plane_frame

trimesh = pytest.importorskip("trimesh")

#: The sliced box against the exact rectangle.
VALUE_RTOL = 1e-9


def box(tmp_path, ext: str, extents=(2.0, 1.0, 3.0), at=(5.0, 5.0, 1.5)):
    mesh = trimesh.creation.box(extents=extents)
    mesh.apply_translation(at)
    path = tmp_path / f"box{ext}"
    mesh.export(path)
    return path


@pytest.mark.parametrize("ext", [".stl", ".obj", ".ply", ".off"])
def test_box_sliced_at_mid_height_is_its_rectangle(tmp_path, ext):
    out = read_outline(box(tmp_path, ext))
    assert out.format == "mesh"
    assert out.note == "mesh: 12 triangles cut by z = 1.5: 1 loop, 1 part, 0 holes"
    assert out.geometry.bounds == (4.0, 4.5, 6.0, 5.5)  # world x and y
    res = icropt.optimal_icr(out.geometry, 20)
    assert res.value == pytest.approx(RECT_VALUE_20, rel=VALUE_RTOL)


def test_slice_z_and_a_hole(tmp_path):
    ring = trimesh.creation.annulus(r_min=1.0, r_max=2.0, height=1.0, sections=64)
    ring.export(tmp_path / "ring.stl")
    geom = read_geometry_file(tmp_path / "ring.stl", slice_z=0.25)
    assert len(geom.interiors) == 1
    assert geom.area == pytest.approx(np.pi * 3, rel=0.01)


def test_general_plane_and_its_frame(tmp_path):
    path = box(tmp_path, ".stl")
    geom = read_geometry_file(path, plane_normal=(1, 0, 0))
    # u = world y, v = z, origin at the box centre (5, 5, 1.5)
    assert geom.bounds == pytest.approx((-0.5, -1.5, 0.5, 1.5))
    geom = read_geometry_file(path, plane_normal=(0, 1, 1), plane_origin=(5, 5, 1.5))
    assert geom.area == pytest.approx(2 * np.sqrt(2))
    n, u, v = plane_frame(np.array([0.0, 1.0, 1.0]))
    assert np.allclose(u, (1, 0, 0)) and np.allclose(np.cross(u, v), n)


def test_plane_that_misses_the_mesh(tmp_path):
    with pytest.raises(NotPolygonalError, match="z = 10 does not meet the mesh"):
        read_geometry_file(box(tmp_path, ".stl"), slice_z=10)


def test_open_mesh(tmp_path):
    mesh = trimesh.creation.box(extents=(2, 1, 3))
    faces = mesh.faces[np.abs(mesh.face_normals[:, 0]) < 0.5]  # drop the two x faces
    trimesh.Trimesh(mesh.vertices, faces).export(tmp_path / "open.stl")
    with pytest.raises(GeometryError, match="does not close near .* watertight"):
        read_geometry_file(tmp_path / "open.stl")


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"slice_z": 1.0, "plane_normal": (0, 0, 1)}, "either slice_z or plane_origin"),
        ({"plane_normal": (0, 0, 0)}, "plane_normal must not be zero"),
        ({"plane_origin": (1, 2)}, "plane_origin must be three finite numbers"),
        ({"slice_z": float("inf")}, "slice_z must be a finite number"),
    ],
)
def test_bad_options(tmp_path, options, match):
    with pytest.raises(ParameterError, match=match):
        read_geometry_file(box(tmp_path, ".stl"), **options)


def test_not_a_mesh(tmp_path):
    path = tmp_path / "bad.ply"
    path.write_text("ply\nformat nonsense\n", encoding="utf-8")
    with pytest.raises(ParseError, match="bad.ply': not a PLY mesh trimesh can read"):
        read_geometry_file(path)


def test_missing_extra(tmp_path, monkeypatch):
    path = box(tmp_path, ".stl")
    monkeypatch.setitem(sys.modules, "trimesh", None)
    with pytest.raises(ParseError, match=r"reading meshes needs the optional extra"):
        read_geometry_file(path)
