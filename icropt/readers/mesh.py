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
"""

from __future__ import annotations

import io
from typing import Any

import numpy as np

from ..errors import GeometryError, NotPolygonalError, ParameterError, ParseError
from ._raw import Raw
from ._util import excerpt, is_number, missing_extra, xy
from .nesting import nest
from .registry import Format, register
from .validate import from_shapely

__all__ = ["EXTENSIONS", "MERGE_RTOL", "read_mesh", "plane_frame"]

#: File extensions read as meshes.
EXTENSIONS = (".stl", ".obj", ".ply", ".off")

MERGE_RTOL = 1e-9
"""Cut points closer than this times the mesh's bounding-box diagonal are one point."""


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
        extent, unless a plane is given).
    plane_origin : (3,) array_like, optional
        A point of the cutting plane (default: the centre of the mesh's
        bounding box); not with ``slice_z``.
    plane_normal : (3,) array_like, optional
        The cutting plane's normal (default ``(0, 0, 1)``); not with ``slice_z``.

    Returns
    -------
    Raw
        The rings in the plane's 2D frame (see the module's description) and a
        note naming the plane.

    Raises
    ------
    icropt.errors.ParseError
        Not a mesh trimesh can read, or no triangles (or trimesh not installed).
    icropt.errors.ParameterError
        ``slice_z`` with a plane, a zero or non-finite vector.
    icropt.errors.NotPolygonalError
        The plane does not meet the mesh.
    icropt.errors.GeometryError
        The cut does not close (the mesh is not watertight there).

    Notes
    -----
    O(F + k log k) for F triangles and k cut edges (trimesh's plane
    intersection, then a k-d tree to merge cut points).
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
        from trimesh.intersections import mesh_plane
    except ImportError:
        raise missing_extra("meshes", "trimesh") from None
    try:
        mesh = trimesh.load(io.BytesIO(data), file_type=file_type, force="mesh")
    except Exception as e:  # a third-party parser on untrusted input: any failure is the file's
        raise ParseError(
            f"not a {file_type.upper()} mesh trimesh can read "
            f"({type(e).__name__}: {excerpt(str(e), 60)})"
        ) from None
    faces = getattr(mesh, "faces", None)
    if faces is None or len(faces) == 0:
        raise ParseError(f"the {file_type.upper()} file holds no triangles")
    lo, hi = mesh.bounds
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
    segments = mesh_plane(mesh, n, origin)
    if len(segments) == 0:
        if n[2] == 1.0:
            extent = f"its z extent is [{float(lo[2]):.6g}, {float(hi[2]):.6g}]"
        else:
            d = np.asarray(mesh.vertices) @ n - float(np.dot(origin, n))
            extent = (
                f"its vertices lie {float(d.min()):.6g} to {float(d.max()):.6g} "
                "from it along the normal"
            )
        raise NotPolygonalError(f"{plane} does not meet the mesh ({extent})")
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
    )
    details = {
        "n_triangles": int(len(faces)),
        "plane_origin": tuple(float(c) for c in origin),
        "plane_normal": tuple(float(c) for c in n),
        "n_loops": len(rings),
        "n_parts": len(parts),
        "n_holes": n_holes,
    }
    return Raw(parts, multi, note, details)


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
            data, _file_type(ext, data[:16]), **options
        ),
        sniff=_sniff,
        needs="pip install 'icropt[io]' (trimesh)",
    )
)
