"""Result types: frozen dataclasses for contact regions, certificates and ICRs.

A flag never changes the return type: :func:`icropt.optimal_icr` always
returns an :class:`ICR`; when no force-closure grasp exists its value is 0,
``regions`` is None and so is the certificate.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from shapely.geometry import LineString

__all__ = ["ContactRegion", "Certificate", "ICR"]


@dataclass(frozen=True)
class ContactRegion:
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
        passed included.
    edges : tuple of int
        The ring's edges the interval runs along, in order.
    """

    ring: int
    start: float
    length: float
    points: np.ndarray = field(repr=False)
    edges: tuple[int, ...] = ()

    @property
    def end(self) -> float:
        """Arc length where the interval ends (may exceed the ring length)."""
        return self.start + self.length

    @property
    def linestring(self) -> LineString:
        """The interval as a shapely LineString."""
        return LineString(self.points)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (DESIGN.md)."""
        return {
            "ring": self.ring,
            "start": self.start,
            "length": self.length,
            "points": self.points.tolist(),
            "edges": list(self.edges),
        }


@dataclass(frozen=True)
class Certificate:
    """Convex cross-check of a combinatorial optimum.

    For the returned rectangle's cell range the containment constraints are
    linear in the two corners (DESIGN fact 3), so the best rectangle of that
    range is a convex program: an LP for the square criterion, and for the
    area both a geometric-mean (second-order cone) and a log (exponential
    cone) program. They are solved with Clarabel and must agree with the
    combinatorial value.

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
        Wall time of building and solving the programs.
    """

    cell_range: tuple[int, int, int, int]
    values: dict[str, float]
    gaps: dict[str, float]
    status: dict[str, str]
    solver: str
    n_constraints: int
    solve_seconds: float

    @property
    def max_gap(self) -> float:
        """Largest relative gap over the programs."""
        return float(max(self.gaps.values())) if self.gaps else 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "cell_range": list(self.cell_range),
            "values": dict(self.values),
            "gaps": dict(self.gaps),
            "max_gap": self.max_gap,
            "status": dict(self.status),
            "solver": self.solver,
            "n_constraints": self.n_constraints,
            "solve_seconds": self.solve_seconds,
        }


@dataclass(frozen=True)
class ICR:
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
        ``L`` when the region runs past the ring's first vertex.
    kind : {"squeeze", "stretch"} or None
        Whether the region's grasps squeeze or stretch the object.
    certificate : Certificate or None
        None when no grasp exists or when ``certify=False``.
    timings : dict of str to float
        Seconds spent per stage.
    stats : dict of str to int
        Sizes: vertices, ring pairs, pieces, candidate ranges.
    geometry : shapely geometry
        The object, for plotting.
    rings : tuple of dict
        One dict per ring of the object: ``ring`` (its number), ``polygon``
        (the part it belongs to), ``kind`` (``"exterior"`` or ``"hole"``) and
        ``length`` (its arc length L).

    Examples
    --------
    >>> import icropt
    >>> res = icropt.optimal_icr("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", 20, certify=False)
    >>> res.found, res.kind, [r.edges for r in res.regions]
    (True, 'squeeze', [(1,), (3,)])
    >>> sorted(res.to_dict())[:4]
    ['certificate', 'criterion', 'half_angle_deg', 'kind']
    """

    criterion: str
    half_angle_deg: float
    mu: float
    mode: str
    value: float
    regions: tuple[ContactRegion, ContactRegion] | None
    rectangle: np.ndarray | None = field(repr=False)
    kind: str | None = None
    certificate: Certificate | None = field(default=None, repr=False)
    timings: dict[str, float] = field(default_factory=dict, repr=False)
    stats: dict[str, int] = field(default_factory=dict, repr=False)
    geometry: Any = field(default=None, repr=False, compare=False)
    rings: tuple[dict[str, Any], ...] = field(default=(), repr=False)

    @property
    def found(self) -> bool:
        """Whether a force-closure grasp exists (``regions`` is not None)."""
        return self.regions is not None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (the CLI's ``--format json``, DESIGN.md)."""
        return {
            "criterion": self.criterion,
            "half_angle_deg": self.half_angle_deg,
            "mu": self.mu,
            "mode": self.mode,
            "value": self.value,
            "kind": self.kind,
            "regions": None if self.regions is None else [r.to_dict() for r in self.regions],
            "rectangle": None if self.rectangle is None else self.rectangle.tolist(),
            "rings": [dict(r) for r in self.rings],
            "certificate": None if self.certificate is None else self.certificate.to_dict(),
            "timings": dict(self.timings),
            "stats": dict(self.stats),
        }
