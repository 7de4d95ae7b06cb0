"""Tests of icropt.readers.mesh: cross-sections of triangle meshes (written by the tests)."""

from __future__ import annotations

import struct
import sys

import numpy as np
import pytest
from support import RECT_AREA_20
from support_readers import FORMAT_VALUE_RTOL

import icropt
from icropt.errors import (
    GeometryError,
    InputWarning,
    NonFiniteError,
    NotPolygonalError,
    ParameterError,
    ParseError,
    TooLargeError,
)
from icropt.readers import read_geometry_file, read_outline
from icropt.readers.mesh import plane_frame

trimesh = pytest.importorskip("trimesh")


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
    assert res.value == pytest.approx(RECT_AREA_20, rel=FORMAT_VALUE_RTOL)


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


# ---------------------------------------------------------------- what the file says, checked


def test_a_binary_stl_whose_count_disagrees_with_its_size(tmp_path):
    """Said "holds no triangles"."""
    data = bytearray(box(tmp_path, ".stl").read_bytes())
    for count in (13, 10**9):
        bad = tmp_path / f"count{count}.stl"
        bad.write_bytes(bytes(data[:80]) + struct.pack("<I", count) + bytes(data[84:]))
        match = (
            rf"the binary STL's header says {count} triangles \({84 + 50 * count} bytes\) "
            rf"but the file has {len(data)} bytes \(room for 12\)"
        )
        with pytest.raises(ParseError, match=match):
            read_geometry_file(bad)


def nan_box(tmp_path, ext: str):
    mesh = trimesh.creation.box(extents=(2, 1, 3))
    v = mesh.vertices.copy()
    v[int(mesh.faces[0, 2])] = [np.nan, -0.5, 0.0]
    path = tmp_path / f"nan{ext}"
    trimesh.Trimesh(v, mesh.faces, process=False).export(path)
    return path, int(mesh.faces[0, 2])


@pytest.mark.parametrize("ext", [".stl", ".obj", ".ply", ".off"])
def test_a_nan_vertex_is_named(tmp_path, ext):
    """Asked "is the mesh watertight?"."""
    path, i = nan_box(tmp_path, ext)
    where = {".stl": "triangle 0 corner 2", ".obj": f"vertex {i + 1}"}.get(ext, f"vertex {i}")
    with pytest.raises(NonFiniteError, match=rf"{where} is \(nan, -0.5, 0\), not finite"):
        read_geometry_file(path)


def test_the_triangle_count_is_checked_before_trimesh_reads_the_file(tmp_path, monkeypatch):
    from icropt.readers import mesh

    monkeypatch.setattr(mesh, "MAX_TRIANGLES", 10)
    monkeypatch.setattr(trimesh, "load", lambda *a, **k: pytest.fail("trimesh was asked to load"))
    for ext in (".stl", ".obj", ".ply", ".off"):
        with pytest.raises(TooLargeError, match=r"holds 12 triangles, more than icropt reads"):
            read_geometry_file(box(tmp_path, ext))


def test_the_cut_edges_are_counted_before_they_are_chained(tmp_path):
    trimesh.creation.cylinder(radius=1, height=2, sections=64).export(tmp_path / "c.stl")
    with pytest.raises(TooLargeError, match="z = 0 cuts 128 edges of the mesh, more vertices than"):
        read_outline(tmp_path / "c.stl", max_vertices=50)


# ---------------------------------------------------------------- planes through vertices and faces


@pytest.mark.parametrize(
    ("z", "side"), [(0.0, "above it"), (3.0, "below it \\(the top of the mesh\\)")]
)
def test_the_bottom_and_the_top_of_the_z_extent_read_alike(tmp_path, z, side):
    """z = 3 on a z extent [0, 3] was refused while z = 0 was accepted."""
    path = box(tmp_path, ".stl")
    with pytest.warns(InputWarning, match=rf"z = {z:g} holds 2 triangles .* just {side}"):
        out = read_outline(path, slice_z=z)
    assert out.geometry.bounds == (4.0, 4.5, 6.0, 5.5)
    assert out.details["n_coplanar"] == 2
    assert out.details["section_side"] == ("above" if z == 0 else "below")


def stepped(tmp_path):
    """An L-shaped bar: z from 0 to 2, x in [0, 4] below z = 1 and [0, 2] above, y in [0, 3]."""
    ell = [(0, 0), (4, 0), (4, 1), (2, 1), (2, 2), (0, 2), (0, 1)]  # (x, z), (0, 1) splits x = 0
    caps = [(0, 1, 2), (0, 2, 3), (0, 3, 6), (6, 3, 4), (6, 4, 5)]
    k = len(ell)
    vertices = [(x, 0.0, z) for x, z in ell] + [(x, 3.0, z) for x, z in ell]
    faces = [c[::-1] for c in caps] + [tuple(i + k for i in c) for c in caps]
    for i in range(k):
        j = (i + 1) % k
        faces += [(i, j, j + k), (i, j + k, i + k)]
    path = tmp_path / "step.stl"
    trimesh.Trimesh(vertices, faces, process=False).export(path)
    return path


def test_a_plane_through_a_flat_face_takes_the_section_just_above(tmp_path):
    path = stepped(tmp_path)
    with pytest.warns(InputWarning, match=r"z = 1 holds 2 triangles .* just above it"):
        at = read_geometry_file(path, slice_z=1.0)
    above = read_geometry_file(path, slice_z=1.5)
    below = read_geometry_file(path, slice_z=0.5)
    assert at.area == pytest.approx(above.area) == pytest.approx(6.0)
    assert below.area == pytest.approx(12.0)


def test_a_plane_through_an_edge_only_does_not_warn(tmp_path):
    """An octahedron cut through its equator: vertices in the plane, no face in it."""
    mesh = trimesh.Trimesh(
        [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)],
        [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)],
    )
    mesh.export(tmp_path / "oct.stl")
    out = read_outline(tmp_path / "oct.stl")  # filterwarnings = error: no warning
    assert out.geometry.area == pytest.approx(2.0)
    assert out.details["section_side"] == "above" and out.details["n_coplanar"] == 0


@pytest.mark.parametrize(
    ("data", "faces"),
    [
        (b"OFF\n# a comment\n8 12 0\n", 12),
        (b"COFF 8 6 0\n", 6),
        (b"ply\nformat ascii 1.0\nelement vertex 8\nelement face 7\nend_header\n", 7),
        (b"OFF\n", None),  # says nothing: trimesh will judge it
    ],
)
def test_declared_face_counts(data, faces):
    from icropt.readers.mesh import _declared_faces

    kind = "ply" if data.startswith(b"ply") else "off"
    assert _declared_faces(data, kind) == faces
