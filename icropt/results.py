"""Result types: frozen values for contact regions, certificates and ICRs.

A flag never changes the return type: :func:`icropt.optimal_icr` always
returns an :class:`ICR`; when no force-closure grasp exists its value is 0,
``regions`` is None and so is the certificate.

The results are values: two results are equal when their contents are
(arrays compared element by element, the object's geometry exactly), they are
hashable, and their arrays and mappings (:class:`FrozenDict`) are read-only,
so a result used as a key or in a set cannot change. Wall-clock times (``ICR.timings``,
``Certificate.solve_seconds``) are measurements, not part of the value: they
are kept, serialised and shown, but ignored by ``==`` and ``hash``.

:meth:`ICR.to_dict` gives the JSON-ready form (``icropt solve --format json``)
and :meth:`ICR.from_dict` reads it back, exactly: ``ICR.from_dict(r.to_dict())
== r``. ``__geo_interface__`` (GeoJSON) is provided by :class:`ContactRegion`
(a LineString feature) and :class:`ICR` (a FeatureCollection of the object and
both regions), so shapely, geopandas and GIS tools read them directly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Polygon, shape

from ._typing import Criterion, Kind, Mode
from ._version import __version__

__all__ = [
    "SCHEMA_VERSION",
    "BoundaryInterval",
    "ContactRegion",
    "Certificate",
    "ICR",
    "FrozenDict",
]

#: Version of the JSON documents icropt writes (``schema_version`` key); the
#: schemas ship in the package, ``icropt/schemas/`` (:func:`icropt.schema`).
#: Bumped on incompatible changes.
SCHEMA_VERSION = "1.0"


def _frozen_array(a, shape_: tuple[int, ...] | None = None) -> np.ndarray:
    """A read-only float copy of ``a`` (C order)."""
    out = np.array(a, dtype=float, order="C", copy=True)
    if shape_ is not None:
        out = out.reshape(shape_)
    out.setflags(write=False)
    return out


class FrozenDict(dict):
    """A ``dict`` that cannot change after it is made.

    The mappings of a result (``ICR.stats``, each of ``ICR.rings``,
    ``Certificate.values``, ``gaps`` and ``status``) are part of its value,
    its equality and its hash, so they are read-only like its arrays;
    ``ICR.timings`` (measurements, not part of the value) is read-only too.
    It is a ``dict`` subclass, so ``json.dumps`` and code that reads dicts
    take it as it is; ``dict(m)`` and ``m | other`` give mutable copies.
    """

    __slots__ = ()

    def _read_only(self, *args, **kwargs):
        raise TypeError("result mappings are read-only; copy them with dict(...) to change them")

    __setitem__ = __delitem__ = __ior__ = _read_only
    clear = pop = popitem = setdefault = update = _read_only

    def __new__(cls, *args, **kwargs):
        self = super().__new__(cls)
        dict.__init__(self, *args, **kwargs)
        return self

    def __init__(self, *args, **kwargs) -> None:
        # filled by __new__: calling __init__ again changes nothing
        pass

    @classmethod
    def fromkeys(cls, keys, value=None):
        """A new read-only mapping with ``keys``, each holding ``value``."""
        return cls((k, value) for k in keys)

    def __reduce__(self):
        return (type(self), (dict(self),))

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return self

    def __repr__(self) -> str:
        return dict.__repr__(self)


def _array_key(a: np.ndarray | None):
    if a is None:
        return None
    return (a.shape, a.tobytes())


def json_float(x) -> float | None:
    """JSON-safe float: non-finite values become None."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


class ValueRecord:
    """Base of the result values: equality and hashing by the value of :meth:`_key`.

    A subclass (here and in :mod:`icropt.three_finger`) defines ``_key``, a
    hashable tuple of what makes its value (arrays as bytes, geometry as
    :func:`geometry_key`), leaving out measurements such as wall-clock times.
    """

    __slots__ = ()

    def _key(self) -> tuple:  # pragma: no cover - every subclass defines it
        raise NotImplementedError

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())


@dataclass(frozen=True)
class BoundaryInterval:
    """A stretch of one ring's boundary, in arc length.

    Attributes
    ----------
    ring : int
        Ring number (shapely order: each polygon's exterior, then its holes).
    start : float
        Arc length where the stretch starts, in ``[0, L)`` of the ring.
    length : float
        Its length, in ``(0, L]``; it may run past the ring's first vertex.
    """

    ring: int
    start: float
    length: float

    @property
    def end(self) -> float:
        """Arc length where the stretch ends (may exceed the ring length)."""
        return self.start + self.length

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form ``{"ring", "start", "length"}``."""
        return {"ring": int(self.ring), "start": float(self.start), "length": float(self.length)}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> BoundaryInterval:
        """Inverse of :meth:`to_dict`."""
        return cls(ring=int(d["ring"]), start=float(d["start"]), length=float(d["length"]))


@dataclass(frozen=True, eq=False)
class ContactRegion(ValueRecord):
    """One finger's boundary interval.

    Every contact in this interval, taken with every contact in the other
    finger's interval, is a force-closure grasp.

    Attributes
    ----------
    ring : int
        Ring number (shapely order: each polygon's exterior, then its holes).
    start : float
        Arc length where the interval starts, in ``[0, L)`` of the ring.
    length : float
        Length of the interval; it may run past the ring's first vertex.
    points : (k, 2) ndarray
        The boundary path from ``start`` to ``start + length``, every vertex
        passed included (read-only).
    edges : tuple of int
        The ring's edges the interval runs along, in order, in the input's own
        vertex numbering (edge ``i`` runs from vertex ``i`` to vertex ``i + 1``).
    normals : (2, 2) ndarray or None
        Unit inward normals of the boundary at the interval's start and end
        (read-only).
    """

    ring: int
    start: float
    length: float
    points: np.ndarray = field(repr=False)
    edges: tuple[int, ...] = ()
    normals: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "points", _frozen_array(self.points).reshape(-1, 2))
        object.__setattr__(self, "edges", tuple(int(e) for e in self.edges))
        if self.normals is not None:
            object.__setattr__(self, "normals", _frozen_array(self.normals, (2, 2)))

    def _key(self) -> tuple:
        return (
            self.ring,
            self.start,
            self.length,
            _array_key(self.points),
            self.edges,
            _array_key(self.normals),
        )

    @property
    def end(self) -> float:
        """Arc length where the interval ends (may exceed the ring length)."""
        return self.start + self.length

    def __repr__(self) -> str:
        """Short and exact: ring, start, length and edges (the path left out)."""
        return (
            f"ContactRegion(ring={self.ring!r}, start={self.start!r}, length={self.length!r}, "
            f"edges={self.edges!r})"
        )

    @property
    def linestring(self) -> LineString:
        """The interval as a shapely LineString."""
        return LineString(self.points)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form: ring, start, length, points, edges and end normals."""
        return {
            "ring": int(self.ring),
            "start": float(self.start),
            "length": float(self.length),
            "points": self.points.tolist(),
            "edges": list(self.edges),
            "normals": None if self.normals is None else self.normals.tolist(),
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ContactRegion:
        """Inverse of :meth:`to_dict`."""
        return cls(
            ring=int(d["ring"]),
            start=float(d["start"]),
            length=float(d["length"]),
            points=np.asarray(d["points"], dtype=float).reshape(-1, 2),
            edges=tuple(d.get("edges", ())),
            normals=None if d.get("normals") is None else np.asarray(d["normals"], dtype=float),
        )

    def _properties(self) -> dict[str, Any]:
        d = self.to_dict()
        del d["points"]
        return d

    @property
    def __geo_interface__(self) -> dict[str, Any]:
        """GeoJSON Feature: the interval's path as a LineString, its data as properties."""
        return {
            "type": "Feature",
            "geometry": {"type": "LineString", "coordinates": self.points.tolist()},
            "properties": self._properties(),
        }


@dataclass(frozen=True, eq=False)
class Certificate(ValueRecord):
    """Convex cross-check of a combinatorial optimum.

    For the returned rectangle's cell range the containment constraints are
    linear in the two corners, so the best rectangle of that range is a convex
    program: an LP for the square criterion, and for the area both a
    geometric-mean (second-order cone) and a log (exponential cone) program.
    They are solved with Clarabel and must agree with the combinatorial value
    (see ``docs/certificates.md``).

    Attributes
    ----------
    cell_range : (int, int, int, int)
        Columns ``a..b`` and rows ``c..d`` of the extended grid.
    values : dict of str to float
        ``"combinatorial"`` and one entry per program (``"lp"``, or
        ``"geo_mean"`` and ``"log"``).
    gaps : dict of str to float
        Relative gap of each program's value to the combinatorial one.
    status : dict of str to str
        Solver status per program.
    solver : str
        Name of the conic solver.
    n_constraints : int
        Rows of the program's constraint matrix.
    solve_seconds : float
        Wall time of building and solving the programs (not part of the value).
    """

    cell_range: tuple[int, int, int, int]
    values: dict[str, float]
    gaps: dict[str, float]
    status: dict[str, str]
    solver: str
    n_constraints: int
    solve_seconds: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "cell_range", tuple(int(x) for x in self.cell_range))
        values = FrozenDict((str(k), float(v)) for k, v in self.values.items())
        gaps = FrozenDict((str(k), float(v)) for k, v in self.gaps.items())
        status = FrozenDict((str(k), str(v)) for k, v in self.status.items())
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "gaps", gaps)
        object.__setattr__(self, "status", status)

    def _key(self) -> tuple:
        return (
            self.cell_range,
            tuple(sorted(self.values.items())),
            tuple(sorted(self.gaps.items())),
            tuple(sorted(self.status.items())),
            self.solver,
            self.n_constraints,
        )

    @property
    def max_gap(self) -> float:
        """Largest relative gap over the programs."""
        return float(max(self.gaps.values())) if self.gaps else 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "cell_range": list(self.cell_range),
            "values": {k: json_float(v) for k, v in self.values.items()},
            "gaps": {k: json_float(v) for k, v in self.gaps.items()},
            "max_gap": json_float(self.max_gap),
            "status": dict(self.status),
            "solver": self.solver,
            "n_constraints": int(self.n_constraints),
            "solve_seconds": float(self.solve_seconds),
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Certificate:
        """Inverse of :meth:`to_dict` (``max_gap`` is derived, so it is not read)."""

        def floats(m):
            return {k: (math.nan if v is None else float(v)) for k, v in m.items()}

        return cls(
            cell_range=tuple(d["cell_range"]),
            values=floats(d["values"]),
            gaps=floats(d["gaps"]),
            status=dict(d["status"]),
            solver=str(d["solver"]),
            n_constraints=int(d["n_constraints"]),
            solve_seconds=float(d.get("solve_seconds", 0.0)),
        )


def check_document(d, name: str, version: str) -> None:
    """Refuse what ``name.from_dict`` cannot read: not a dict, or another major ``version``.

    Raises
    ------
    icropt.errors.ParseError
    """
    from .errors import ParseError

    if not isinstance(d, dict):
        raise ParseError(f"{name}.from_dict needs a dict, got {type(d).__name__}")
    found = str(d.get("schema_version", version))
    if found.split(".")[0] != version.split(".")[0]:
        raise ParseError(
            f"schema_version {found!r} is not readable by icropt {__version__} "
            f"(reads {version.split('.')[0]}.x)"
        )


def read_common(d: dict[str, Any]) -> dict[str, Any]:
    """The fields every result document shares, read back for its ``from_dict``.

    Friction, regions, timings, stats, the object, its rings and the fingertip
    (radius and unreachable boundary); a missing required key raises KeyError.
    """
    regions = d.get("regions")
    geometry = d.get("geometry")
    return {
        "half_angle_deg": float(d["half_angle_deg"]),
        "mu": float(d["mu"]),
        "regions": None if regions is None else tuple(ContactRegion.from_dict(r) for r in regions),
        "timings": {k: float(v) for k, v in d.get("timings", {}).items()},
        "stats": dict(d.get("stats", {})),
        "geometry": None if geometry is None else shape(geometry),
        "rings": tuple(dict(r) for r in d.get("rings", ())),
        "finger_radius": None if d.get("finger_radius") is None else float(d["finger_radius"]),
        "unreachable": tuple(BoundaryInterval.from_dict(u) for u in d.get("unreachable", ())),
    }


def geometry_key(g):
    """Hashable, exact stand-in for a shapely geometry (its WKB bytes), None for None."""
    return None if g is None else shapely.to_wkb(g, hex=False, include_srid=False)


@dataclass(frozen=True, eq=False)
class ICR(ValueRecord):
    """An optimal independent contact region.

    Attributes
    ----------
    criterion : {"area", "square"}
    half_angle_deg : float
        Friction-cone half-angle in degrees.
    mu : float
        Friction coefficient, ``tan(half_angle)``.
    mode : {"both", "squeeze", "stretch"}
    value : float
        ``a * b`` for "area", ``min(a, b)`` for "square", with a and b the
        two regions' lengths; 0 when no force-closure grasp exists.
    regions : (ContactRegion, ContactRegion) or None
        Finger 1's and finger 2's intervals; None when no grasp exists.
    rectangle : (4,) ndarray or None
        ``(u0, u0', u1, u1')``: the rectangle in configuration space, with
        ``u0 = regions[0].start`` in ``[0, L)``, ``u0' = regions[1].start`` in
        ``[0, L')``, ``u1 - u0 = a`` and ``u1' - u0' = b``; ``u1`` may exceed
        ``L`` when the region runs past the ring's first vertex (read-only).
    kind : {"squeeze", "stretch"} or None
        Whether the region's grasps squeeze or stretch the object.
    certificate : Certificate or None
        None when no grasp exists or when ``certify=False``.
    timings : dict of str to float
        Seconds spent per stage (not part of the value).
    stats : dict of str to int
        Sizes: vertices, ring pairs, pieces, candidate ranges.
    geometry : shapely Polygon or MultiPolygon
        The object, as given (validated).
    rings : tuple of dict
        One dict per ring of the object: ``ring`` (its number), ``polygon``
        (the part it belongs to), ``kind`` (``"exterior"`` or ``"hole"``) and
        ``length`` (its arc length L).
    max_width : float or None
        The gripper's maximum opening: every contact pair of the regions is at
        most this far apart. None: no limit.
    finger_radius : float or None
        Radius of the disc fingertips: contacts only where such a disc touches
        the boundary from outside the material. None: point fingers.
    unreachable : tuple of BoundaryInterval
        Boundary a fingertip of ``finger_radius`` cannot touch (empty for point
        fingers).
    excluded : tuple of BoundaryInterval
        Boundary taken by earlier alternatives (:func:`icropt.top_icrs`): the
        stretches of their optimal rectangles, each holding one earlier region
        and longer only by its inset. The regions avoid it.

    Examples
    --------
    >>> import icropt
    >>> res = icropt.optimal_icr("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", 20, certify=False)
    >>> res.found, res.kind, [r.edges for r in res.regions]
    (True, 'squeeze', [(1,), (3,)])
    >>> icropt.ICR.from_dict(res.to_dict()) == res
    True
    """

    criterion: Criterion
    half_angle_deg: float
    mu: float
    mode: Mode
    value: float
    regions: tuple[ContactRegion, ContactRegion] | None
    rectangle: np.ndarray | None = field(repr=False)
    kind: Kind | None = None
    certificate: Certificate | None = field(default=None, repr=False)
    timings: dict[str, float] = field(default_factory=dict, repr=False)
    stats: dict[str, int] = field(default_factory=dict, repr=False)
    geometry: Polygon | MultiPolygon | None = field(default=None, repr=False)
    rings: tuple[dict[str, Any], ...] = field(default=(), repr=False)
    max_width: float | None = None
    finger_radius: float | None = None
    unreachable: tuple[BoundaryInterval, ...] = field(default=(), repr=False)
    excluded: tuple[BoundaryInterval, ...] = field(default=(), repr=False)

    def __post_init__(self) -> None:
        if self.rectangle is not None:
            object.__setattr__(self, "rectangle", _frozen_array(self.rectangle, (4,)))
        if self.regions is not None:
            object.__setattr__(self, "regions", tuple(self.regions))
        object.__setattr__(self, "rings", tuple(FrozenDict(r) for r in self.rings))
        object.__setattr__(self, "timings", FrozenDict(self.timings))
        object.__setattr__(self, "stats", FrozenDict(self.stats))
        object.__setattr__(self, "unreachable", tuple(self.unreachable))
        object.__setattr__(self, "excluded", tuple(self.excluded))

    def _key(self) -> tuple:
        return (
            self.criterion,
            self.half_angle_deg,
            self.mu,
            self.mode,
            self.value,
            self.regions,
            _array_key(self.rectangle),
            self.kind,
            self.certificate,
            tuple(sorted(self.stats.items())),
            geometry_key(self.geometry),
            tuple(tuple(sorted(r.items())) for r in self.rings),
            self.max_width,
            self.finger_radius,
            self.unreachable,
            self.excluded,
        )

    @property
    def found(self) -> bool:
        """Whether a force-closure grasp exists (``regions`` is not None)."""
        return self.regions is not None

    def __str__(self) -> str:
        """The readable summary ``icropt solve`` prints (the object named by its size)."""
        from ._text import solve_text

        return solve_text(self)

    def __repr__(self) -> str:
        """Short and exact: the problem, the value, the kind and the regions (full floats)."""
        extra = "".join(
            f", {name}={getattr(self, name)!r}"
            for name in ("max_width", "finger_radius")
            if getattr(self, name) is not None
        )
        return (
            f"ICR(criterion={self.criterion!r}, half_angle_deg={self.half_angle_deg!r}, "
            f"mode={self.mode!r}, value={self.value!r}, kind={self.kind!r}, "
            f"regions={self.regions!r}{extra})"
        )

    def _repr_svg_(self) -> str:
        """Jupyter: a small SVG of the object, both regions and the value (:mod:`icropt._repr`)."""
        from ._repr import svg

        return svg(self)

    def _repr_html_(self) -> str:
        """Jupyter: the picture beside a table of value, kind, regions and certificate."""
        from ._repr import html_table

        return html_table(self)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (the CLI's ``--format json``); :meth:`from_dict` reads it back.

        Returns
        -------
        dict
            Plain Python values only: ``schema_version`` and ``icropt_version``,
            the parameters, ``value``, ``kind``, ``regions`` (or None),
            ``rectangle``, ``rings``, ``geometry`` (the object as GeoJSON),
            ``certificate``, ``timings``, ``stats`` and the gripper options
            (``max_width``, ``finger_radius``, ``unreachable``, ``excluded``).
        """
        return {
            "schema_version": SCHEMA_VERSION,
            "icropt_version": __version__,
            "criterion": self.criterion,
            "half_angle_deg": float(self.half_angle_deg),
            "mu": float(self.mu),
            "mode": self.mode,
            "max_width": json_float(self.max_width),
            "finger_radius": json_float(self.finger_radius),
            "value": float(self.value),
            "kind": self.kind,
            "regions": None if self.regions is None else [r.to_dict() for r in self.regions],
            "rectangle": None if self.rectangle is None else self.rectangle.tolist(),
            "rings": [dict(r) for r in self.rings],
            "unreachable": [u.to_dict() for u in self.unreachable],
            "excluded": [u.to_dict() for u in self.excluded],
            "geometry": None if self.geometry is None else shapely.geometry.mapping(self.geometry),
            "certificate": None if self.certificate is None else self.certificate.to_dict(),
            "timings": {k: float(v) for k, v in self.timings.items()},
            "stats": dict(self.stats),
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ICR:
        """Rebuild a result from :meth:`to_dict`'s form (e.g. a parsed JSON document).

        Parameters
        ----------
        d : dict
            As written by :meth:`to_dict`; ``schema_version`` must name a
            version this icropt reads (same major version).

        Returns
        -------
        ICR
            Equal to the result that was written.

        Raises
        ------
        icropt.errors.ParseError
            When ``d`` is not such a document or has another major schema version.
        """
        from .errors import ParseError

        check_document(d, "ICR", SCHEMA_VERSION)
        try:
            missing = sorted({"criterion", "half_angle_deg", "mu", "mode", "value"} - set(d))
            if missing:
                raise KeyError(missing[0])
            return cls(
                criterion=str(d["criterion"]),
                mode=str(d["mode"]),
                value=float(d["value"]),
                rectangle=None if d.get("rectangle") is None else np.asarray(d["rectangle"]),
                kind=d.get("kind"),
                certificate=None
                if d.get("certificate") is None
                else Certificate.from_dict(d["certificate"]),
                max_width=None if d.get("max_width") is None else float(d["max_width"]),
                excluded=tuple(BoundaryInterval.from_dict(u) for u in d.get("excluded", ())),
                **read_common(d),
            )
        except (KeyError, TypeError, ValueError, AttributeError, shapely.errors.ShapelyError) as e:
            raise ParseError(f"not an ICR document: {type(e).__name__} {e}") from None

    @property
    def __geo_interface__(self) -> dict[str, Any]:
        """GeoJSON FeatureCollection: the object, then finger 1's and finger 2's regions.

        The object's feature carries the result's summary (criterion, friction,
        mode, value, kind, gripper options) in its properties; each region's
        feature is its :attr:`ContactRegion.__geo_interface__` with ``role``
        ``"finger 1"`` or ``"finger 2"`` and the grasp ``kind`` added.
        """
        summary = {
            "role": "object",
            "schema_version": SCHEMA_VERSION,
            "icropt_version": __version__,
            "criterion": self.criterion,
            "half_angle_deg": float(self.half_angle_deg),
            "mu": float(self.mu),
            "mode": self.mode,
            "value": float(self.value),
            "kind": self.kind,
            "max_width": json_float(self.max_width),
            "finger_radius": json_float(self.finger_radius),
        }
        features = [
            {
                "type": "Feature",
                "geometry": None
                if self.geometry is None
                else shapely.geometry.mapping(self.geometry),
                "properties": summary,
            }
        ]
        for k, reg in enumerate(self.regions or ()):
            f = reg.__geo_interface__
            f["properties"] = {"role": f"finger {k + 1}", "kind": self.kind, **f["properties"]}
            features.append(f)
        return {"type": "FeatureCollection", "features": features}
