"""Triangle meshes (STL, OBJ, PLY, OFF) to the outline of a cross-section.

Needs the optional extra ``io`` (trimesh). A parallel-jaw grasp closes in a
plane; the object it sees is the mesh's cross-section by that plane. The
plane is ``z = slice_z`` (default: the middle of the mesh's z extent), or any
plane through ``plane_origin`` with normal ``plane_normal``.

The 2D frame of the cross-section: for ``z = slice_z`` it is the world's x
and y. For a general plane with unit normal n, the origin is ``plane_origin``
(default: the centre of the mesh's bounding box), the u axis is the world x
axis projected into the plane (the world y axis when n is along x), and
``v = n x u``, so that (u, v, n) is right-handed: the outline is seen from the
side n points to, as the z = const plane is seen from above.

Every closed loop of the cut is an outline; loops are nested even-odd
(:mod:`icropt.readers.nesting`). Cut points closer than 1e-9 times the mesh's
size are merged; a cut that does not close (a mesh with holes) is refused.

Where the plane passes through vertices of the mesh, the cross-section is the
one just above the plane (on the side its normal points to), or just below it
where nothing of the mesh lies above (the top of the mesh): so ``slice_z`` at
the bottom of the z extent gives the bottom face's outline and at the top the
top face's, alike. A plane that holds triangles (a flat face of the mesh) is
ambiguous, and an :class:`~icropt.errors.InputWarning` says which side was
taken.

Limits, checked before trimesh reads the file: at most :data:`MAX_TRIANGLES`
triangles (from a binary STL's header, which must agree with the file's
size, or the count of faces the file declares or holds), and at most
``max_vertices`` cut edges before they are chained into loops. A NaN or
infinite vertex is an error naming it.
"""

from __future__ import annotations

import io
import re
import struct
from typing import Any

import numpy as np

from .._messages import excerpt
from ..errors import (
    GeometryError,
    NonFiniteError,
    NotPolygonalError,
    ParameterError,
    ParseError,
    TooLargeError,
)
from ..tolerances import MAX_EXTENT
from ._raw import Raw
from ._util import is_number, missing_extra, plural, xy
from .nesting import nest
from .registry import Format, register
from .validate import MAX_VERTICES, from_shapely

__all__ = ["EXTENSIONS", "MAX_TRIANGLES", "MERGE_RTOL", "read_mesh", "plane_frame"]

#: File extensions read as meshes.
EXTENSIONS = (".stl", ".obj", ".ply", ".off")

MERGE_RTOL = 1e-9
"""Cut points closer than this times the mesh's bounding-box diagonal are one
point, and vertices that close to the plane lie in it."""

MAX_TRIANGLES = 2_000_000
"""Most triangles a mesh may have, counted before trimesh reads it (trimesh
takes about 2 s per million triangles of binary STL, 5 to 10 s of text)."""

#: A binary STL: an 80-byte header, a triangle count, 50 bytes a triangle.
_STL_HEADER, _STL_TRIANGLE = 84, 50


def _vector(name: str, value: Any) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        v = None
    if v is None or v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ParameterError(f"{name} must be three finite numbers (x, y, z), got {excerpt(value)}")
    return v


def plane_frame(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the unit normal and the (u, v) axes of the module's 2D frame.

    Parameters
    ----------
    normal : (3,) ndarray
        The plane's normal (not zero).

    Returns
    -------
    n, u, v : (3,) ndarray
        Unit vectors, (u, v, n) right-handed; u is the world x axis projected
        into the plane (y when the normal is along x).
    """
    n = normal / np.linalg.norm(normal)
    for axis in (np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])):
        u = axis - np.dot(axis, n) * n
        if np.linalg.norm(u) > 1e-6:
            break
    u = u / np.linalg.norm(u)
    if n[2] == 1.0:
        u = np.array([1.0, 0.0, 0.0])  # exactly, so that z-slices keep x and y
    v = np.cross(n, u)
    return n, u, v


def _count_triangles(data: bytes, file_type: str) -> int | None:
    """The triangles (or faces) the file holds, counted without reading it as a mesh.

    None when the file does not say (a PLY or OFF file too broken to count):
    trimesh will judge it.

    Raises
    ------
    icropt.errors.ParseError
        A binary STL whose header's count disagrees with its size.
    icropt.errors.TooLargeError
        More than :data:`MAX_TRIANGLES`.
    """
    kind = file_type.upper()
    if file_type == "stl":
        n = _stl_triangles(data)
    elif file_type == "obj":
        n = len(re.findall(rb"(?m)^[ \t]*f[ \t]", data))
    else:
        n = _declared_faces(data, file_type)
    if n is None:
        return None
    if n > MAX_TRIANGLES:
        raise TooLargeError(
            f"the {kind} file holds {n} triangles, more than icropt reads "
            f"(MAX_TRIANGLES = {MAX_TRIANGLES}); decimate the mesh first"
        )
    if n == 0:
        raise ParseError(f"the {kind} file holds no triangles")
    return n


def _stl_triangles(data: bytes) -> int:
    if len(data) >= _STL_HEADER:
        (count,) = struct.unpack_from("<I", data, 80)
        if _STL_HEADER + _STL_TRIANGLE * count == len(data):
            return count  # binary (even if its header starts with "solid")
    head = data[:1024].lstrip().lower()
    if head.startswith(b"solid") and (b"facet" in head or b"endsolid" in head):
        return data.count(b"endfacet") or data.lower().count(b"endfacet")
    if len(data) < _STL_HEADER:
        raise ParseError(f"not an STL file: {len(data)} bytes, shorter than a binary STL's header")
    room = (len(data) - _STL_HEADER) // _STL_TRIANGLE
    raise ParseError(
        f"the binary STL's header says {count} triangles ({_STL_HEADER + _STL_TRIANGLE * count} "
        f"bytes) but the file has {len(data)} bytes (room for {room}): it is truncated, or "
        "not an STL file"
    )


def _declared_faces(data: bytes, file_type: str) -> int | None:
    """The face count a PLY header or an OFF file's counts line declares."""
    if file_type == "ply":
        m = re.search(rb"(?m)^element[ \t]+face[ \t]+(\d+)", data[:65536])
        return int(m.group(1)) if m else None
    lines = (ln.split(b"#")[0].strip() for ln in data[:65536].splitlines())
    words = [w for ln in lines if ln for w in ln.split()]
    if words[:1] and words[0].upper().endswith(b"OFF"):  # OFF, COFF, NOFF, ...
        words = words[1:]  # then the counts: vertices, faces, edges
    try:
        return int(words[1])
    except (IndexError, ValueError):
        return None


def _check_vertices(mesh: Any, file_type: str) -> None:
    """Refuse a NaN, infinite or too large vertex that a triangle uses, naming it."""
    v = np.asarray(mesh.vertices, dtype=float)
    used = np.unique(np.asarray(mesh.faces))
    bad = used[~np.all(np.isfinite(v[used]) & (np.abs(v[used]) <= MAX_EXTENT), axis=1)]
    if not len(bad):
        return
    i = int(bad[0])
    if file_type == "stl":
        where = f"triangle {i // 3} corner {i % 3}"
    elif file_type == "obj":
        where = f"vertex {i + 1}"  # OBJ numbers its vertices from 1
    else:
        where = f"vertex {i}"
    point = "(" + ", ".join(f"{float(c):.6g}" for c in v[i]) + ")"
    if np.all(np.isfinite(v[i])):
        raise GeometryError(
            f"{where} is {point}, beyond the largest coordinate icropt supports ({MAX_EXTENT:g})"
        )
    raise NonFiniteError(f"{where} is {point}, not finite")


def _section(
    vertices: np.ndarray, faces: np.ndarray, origin: np.ndarray, n: np.ndarray, scale: float
) -> tuple[np.ndarray, int, str | None]:
    """Cut the mesh by a plane: the cut segments ``(k, 2, 3)``, coplanar triangles, side.

    Vertices within ``MERGE_RTOL * scale`` of the plane lie in it. They count
    as below it (the section just above the plane), or as above it where no
    vertex lies above (just below: the top of the mesh). Each cut edge's point
    is computed from its lower end, so that the two triangles sharing an edge
    give the same point to the bit.
    """
    d = (vertices - origin) @ n
    eps = MERGE_RTOL * scale
    on = np.abs(d) <= eps
    used = np.zeros(len(vertices), dtype=bool)
    used[faces.ravel()] = True
    if np.any(used & (d > eps)):
        positive, side = d > eps, "above"
    else:
        positive, side = d >= -eps, "below"
    coplanar = int(np.count_nonzero(on[faces].all(axis=1)))
    pos = positive[faces]
    npos = pos.sum(axis=1)
    cut = (npos == 1) | (npos == 2)
    f, p = faces[cut], pos[cut]
    # the two edges of each cut triangle whose ends lie on either side
    ends = np.stack([f, np.roll(f, -1, axis=1)], axis=-1)  # (k, 3, 2): edges 01, 12, 20
    crossing = p != np.roll(p, -1, axis=1)
    edges = ends[crossing].reshape(-1, 2, 2)
    first = positive[edges[..., 0]]
    lo = np.where(first, edges[..., 1], edges[..., 0])
    hi = np.where(first, edges[..., 0], edges[..., 1])
    dl, dh = d[lo], d[hi]
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(on[lo], 0.0, np.where(on[hi], 1.0, dl / (dl - dh)))
    points = vertices[lo] + t[..., None] * (vertices[hi] - vertices[lo])
    return points, coplanar, side if coplanar or np.any(on[used]) else None


def _loops(points: np.ndarray, scale: float) -> list[np.ndarray]:
    """Chain 2D cut segments ``(k, 2, 2)`` into closed loops of points."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    ends = points.reshape(-1, 2)
    pairs = cKDTree(ends).query_pairs(MERGE_RTOL * scale, output_type="ndarray")
    n = len(ends)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    seg = label.reshape(-1, 2)
    seg = seg[seg[:, 0] != seg[:, 1]]
    seg = np.unique(np.sort(seg, axis=1), axis=0)
    first = np.zeros(label.max() + 1, dtype=int)
    first[label[::-1]] = np.arange(n)[::-1]  # a representative point per merged label
    where = ends[first]
    degree = np.bincount(seg.ravel(), minlength=len(first))
    used = np.unique(seg)
    bad = used[degree[used] != 2]
    if len(bad):
        raise GeometryError(
            f"the cross-section does not close near {xy(*where[bad[0]])} "
            f"({degree[bad[0]]} cut edges meet there, not 2): is the mesh watertight?"
        )
    nbr = np.full((len(first), 2), -1)
    fill = np.zeros(len(first), dtype=int)
    for a, b in seg.tolist():
        nbr[a, fill[a]] = b
        fill[a] += 1
        nbr[b, fill[b]] = a
        fill[b] += 1
    seen = np.zeros(len(first), dtype=bool)
    loops = []
    for start in used.tolist():
        if seen[start]:
            continue
        loop = [start]
        seen[start] = True
        prev, cur = start, int(nbr[start, 0])
        while cur != start:
            loop.append(cur)
            seen[cur] = True
            a, b = nbr[cur]
            prev, cur = cur, int(b if a == prev else a)
        loops.append(where[loop])
    return loops


def read_mesh(
    data: bytes,
    file_type: str,
    *,
    slice_z: float | None = None,
    plane_origin: Any = None,
    plane_normal: Any = None,
    max_vertices: int | None = MAX_VERTICES,
) -> Raw:
    """Read a mesh file's bytes and return the outline of its cross-section.

    Parameters
    ----------
    data : bytes
        The mesh file.
    file_type : {"stl", "obj", "ply", "off"}
        Its format.
    slice_z : float, optional
        Cut by the plane ``z = slice_z`` (default: the middle of the mesh's z
        extent, unless a plane is given); the bottom and the top of the z
        extent are accepted alike.
    plane_origin : (3,) array_like, optional
        A point of the cutting plane (default: the centre of the mesh's
        bounding box); not with ``slice_z``.
    plane_normal : (3,) array_like, optional
        The cutting plane's normal (default ``(0, 0, 1)``); not with ``slice_z``.
    max_vertices : int or None, optional
        Refuse a cross-section of more cut edges than this, before they are
        chained (default :data:`~icropt.readers.validate.MAX_VERTICES`); None
        for no limit.

    Returns
    -------
    Raw
        The rings in the plane's 2D frame (see the module's description) and a
        note naming the plane; ``details["section_side"]`` is ``"above"`` or
        ``"below"`` when the plane passes through vertices (None otherwise)
        and ``details["n_coplanar"]`` counts the triangles lying in it.

    Warns
    -----
    icropt.errors.InputWarning
        The plane holds triangles of the mesh (a flat face): the message says
        how many and which side's cross-section was taken.

    Raises
    ------
    icropt.errors.ParseError
        Not a mesh trimesh can read, no triangles, a binary STL whose
        triangle count disagrees with its size (or trimesh not installed).
    icropt.errors.NonFiniteError
        A NaN or infinite vertex (naming it).
    icropt.errors.TooLargeError
        More than :data:`MAX_TRIANGLES` triangles, or more than
        ``max_vertices`` cut edges.
    icropt.errors.ParameterError
        ``slice_z`` with a plane, a zero or non-finite vector.
    icropt.errors.NotPolygonalError
        The plane does not meet the mesh.
    icropt.errors.GeometryError
        The cut does not close (the mesh is not watertight there).

    Notes
    -----
    O(F + k log k) for F triangles and k cut edges (the plane's side of every
    vertex in numpy, then a k-d tree to merge cut points).
    """
    if slice_z is not None and (plane_origin is not None or plane_normal is not None):
        raise ParameterError("give either slice_z or plane_origin/plane_normal, not both")
    if slice_z is not None and (not is_number(slice_z) or not np.isfinite(float(slice_z))):
        raise ParameterError(f"slice_z must be a finite number, got {excerpt(slice_z)}")
    origin = None if plane_origin is None else _vector("plane_origin", plane_origin)
    normal = (
        np.array([0.0, 0.0, 1.0]) if plane_normal is None else _vector("plane_normal", plane_normal)
    )
    if not np.linalg.norm(normal) > 0:
        raise ParameterError("plane_normal must not be zero")
    try:
        import trimesh
    except ImportError:
        raise missing_extra("meshes", "trimesh") from None
    _count_triangles(data, file_type)
    try:
        mesh = trimesh.load(io.BytesIO(data), file_type=file_type, force="mesh", process=False)
    except Exception as e:  # a third-party parser on untrusted input: any failure is the file's
        raise ParseError(
            f"not a {file_type.upper()} mesh trimesh can read "
            f"({type(e).__name__}: {excerpt(str(e), 60)})"
        ) from None
    faces = getattr(mesh, "faces", None)
    if faces is None or len(faces) == 0:
        raise ParseError(f"the {file_type.upper()} file holds no triangles")
    faces = np.asarray(faces)
    _check_vertices(mesh, file_type)
    vertices = np.asarray(mesh.vertices, dtype=float)
    used = vertices[np.unique(faces)]
    lo, hi = used.min(axis=0), used.max(axis=0)
    scale = float(np.linalg.norm(hi - lo))
    if slice_z is not None or (origin is None and plane_normal is None):
        z = float(slice_z) if slice_z is not None else float(lo[2] + 0.5 * (hi[2] - lo[2]))
        origin = np.array([0.0, 0.0, z])
        normal = np.array([0.0, 0.0, 1.0])
        plane = f"z = {z:.6g}"
    else:
        if origin is None:
            origin = lo + 0.5 * (hi - lo)
        plane = f"the plane through {_fmt(origin)} with normal {_fmt(normal)}"
    n, u, v = plane_frame(normal)
    segments, coplanar, side = _section(vertices, faces, origin, n, scale)
    if len(segments) == 0:
        if n[2] == 1.0:
            extent = f"its z extent is [{float(lo[2]):.6g}, {float(hi[2]):.6g}]"
        else:
            d = used @ n - float(np.dot(origin, n))
            extent = (
                f"its vertices lie {float(d.min()):.6g} to {float(d.max()):.6g} "
                "from it along the normal"
            )
        raise NotPolygonalError(f"{plane} does not meet the mesh ({extent})")
    if max_vertices is not None and len(segments) > max_vertices:
        raise TooLargeError(
            f"{plane} cuts {len(segments)} edges of the mesh, more vertices than icropt reads "
            f"({max_vertices}); decimate the mesh first"
        )
    found = []
    if coplanar:
        where = "above it" if side == "above" else "below it (the top of the mesh)"
        found.append(
            f"{plane} holds {plural(coplanar, 'triangle')} of the mesh (a flat face in the "
            f"plane); the cross-section is the one just {where}"
        )
    rel = segments - (origin if n[2] != 1.0 else np.array([0.0, 0.0, 0.0]))
    flat = np.stack([rel @ u, rel @ v], axis=-1)
    rings = _loops(flat, scale)
    geom = nest(rings, [f"cut loop {k}" for k in range(len(rings))])
    parts, multi = from_shapely(geom)
    n_holes = sum(len(r) - 1 for r in parts)
    note = (
        f"mesh: {len(faces)} triangles cut by {plane}: {len(rings)} "
        f"loop{'s' if len(rings) != 1 else ''}, {len(parts)} part{'s' if len(parts) != 1 else ''}, "
        f"{n_holes} hole{'s' if n_holes != 1 else ''}"
        + (
            f"; the section just {side} the plane ({plural(coplanar, 'triangle')} in it)"
            if coplanar
            else ""
        )
    )
    details = {
        "n_triangles": int(len(faces)),
        "plane_origin": tuple(float(c) for c in origin),
        "plane_normal": tuple(float(c) for c in n),
        "section_side": side,
        "n_coplanar": coplanar,
        "n_loops": len(rings),
        "n_parts": len(parts),
        "n_holes": n_holes,
    }
    return Raw(parts, multi, note, details, found)


def _fmt(p: np.ndarray) -> str:
    return "(" + ", ".join(f"{float(c):.6g}" for c in p) + ")"


# ---------------------------------------------------------------------------
# registration (see icropt.readers.registry)


def _sniff(head: bytes) -> bool:
    start = head.lstrip()[:8].lower()
    return head.startswith(b"ply") or start.startswith((b"off", b"solid"))


def _file_type(ext: str, head: bytes) -> str:
    """The trimesh file type: by extension, else by the first bytes (PLY, OFF, else STL)."""
    if ext in EXTENSIONS:
        return ext[1:]
    start = head.lstrip()[:8].lower()
    return "ply" if start.startswith(b"ply") else "off" if start.startswith(b"off") else "stl"


FORMAT = register(
    Format(
        name="mesh",
        title="a mesh",
        extensions=EXTENSIONS,
        options=("slice_z", "plane_origin", "plane_normal"),
        read=lambda data, ext, *, max_vertices=None, **options: read_mesh(
            data, _file_type(ext, data[:16]), max_vertices=max_vertices, **options
        ),
        sniff=_sniff,
        needs="pip install 'icropt[io]' (trimesh)",
    )
)
