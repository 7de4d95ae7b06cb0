"""The result of :func:`icropt.three_finger_icr`: a frozen value with an exact JSON round trip.

:class:`ThreeFingerICR` holds three :class:`~icropt.results.ContactRegion`
values (one per finger), the certified lower bound ``lower`` (the side of the
returned cube of regions), a valid upper bound ``upper`` on the optimum, the
gap between them, why the search stopped, and the certificate that proves the
regions force closure (:class:`ThreeFingerCertificate`, re-checked by
:func:`icropt.three_finger.check_certificate`). ``to_dict`` / ``from_dict``
round-trip it exactly (``icropt/schemas/three-finger.schema.json``) and
``__geo_interface__`` is a GeoJSON FeatureCollection of the object and the
three regions, each with the friction cone at its middle for plotting.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from .._typing import ThreeFingerCriterion
from .._version import __version__
from ..results import (
    BoundaryInterval,
    ContactRegion,
    FrozenDict,
    ValueRecord,
    check_document,
    geometry_key,
    json_float,
    read_common,
)
from ._certify import BoxCertificate

__all__ = ["THREE_FINGER_SCHEMA_VERSION", "STATUSES", "ThreeFingerCertificate", "ThreeFingerICR"]

#: Version of the documents :meth:`ThreeFingerICR.to_dict` writes.
THREE_FINGER_SCHEMA_VERSION = "1.0"

#: Why a search stops.
STATUSES = (
    "gap_tol reached",
    "time_limit",
    "box limit",
    "resolution limit",
    "no force-closure grasp",
)


@dataclass(frozen=True)
class ThreeFingerCertificate(BoxCertificate):
    """The proof that every contact triple of the returned regions is force closure.

    A :class:`~icropt.three_finger._certify.BoxCertificate` of the box the
    three regions make (``lo``, ``hi``: finger m's region in its ring's arc
    length, unrolled, so ``hi`` may exceed the ring length), with the friction
    cone it is for.

    Attributes
    ----------
    half_angle_deg : float
        The friction cone the proof is for.
    """

    half_angle_deg: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (``n_leaves`` is derived)."""
        return {
            "rings": list(self.rings),
            "lo": list(self.lo),
            "hi": list(self.hi),
            "splits": self.splits,
            "up": self.up,
            "down": self.down,
            "half_angle_deg": float(self.half_angle_deg),
            "n_leaves": int(self.n_leaves),
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ThreeFingerCertificate:
        """Inverse of :meth:`to_dict`."""
        return cls(
            rings=tuple(int(r) for r in d["rings"]),
            lo=tuple(float(x) for x in d["lo"]),
            hi=tuple(float(x) for x in d["hi"]),
            splits=str(d["splits"]),
            up=str(d["up"]),
            down=str(d["down"]),
            half_angle_deg=float(d["half_angle_deg"]),
        )


def _cone(region: ContactRegion, alpha: float) -> dict[str, Any]:
    """The friction cone at a region's middle path point (for plots)."""
    pts = region.points
    seg = np.diff(pts, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    half = 0.5 * float(lengths.sum())
    k = int(min(np.searchsorted(np.cumsum(lengths), half), len(seg) - 1))
    before = float(np.sum(lengths[:k]))
    t = seg[k] / lengths[k] if lengths[k] > 0 else np.array([1.0, 0.0])
    apex = pts[k] + (half - before) * t
    # the material is on the left of the path (rings are oriented so)
    n = np.array([-t[1], t[0]])
    c, s = math.cos(alpha), math.sin(alpha)
    rays = [[c * n[0] - s * n[1], s * n[0] + c * n[1]], [c * n[0] + s * n[1], -s * n[0] + c * n[1]]]
    return {"apex": apex.tolist(), "normal": n.tolist(), "rays": rays}


@dataclass(frozen=True, eq=False)
class ThreeFingerICR(ValueRecord):
    """Three-finger independent contact regions, certified, with an upper bound on the optimum.

    Attributes
    ----------
    criterion : {"cube"}
        The objective: the shortest of the three regions.
    half_angle_deg, mu : float
        Friction.
    lower : float
        The certified value: every region is this long and every contact
        triple of the three regions is force closure; 0 when none was found.
    upper : float
        No three-finger ICR has all three regions longer (in exact
        arithmetic, see ``docs/three-finger.md``).
    gap, rel_gap : float
        ``upper - lower`` and ``gap / upper`` (0 when ``upper`` is 0).
    status : str
        Why the search stopped, one of :data:`STATUSES`.
    regions : (ContactRegion, ContactRegion, ContactRegion) or None
        The regions, in ring order then boundary order; None when ``lower`` is 0.
    certificate : ThreeFingerCertificate or None
    incumbent : float
        The two-finger square ICR's side with a free third finger, where the
        search started (0 when there is none).
    gap_tol : float
        The relative gap asked for.
    time_limit : float or None
    min_separation : float
        Least distance along the boundary between two regions on one ring.
    finger_radius : float or None
    unreachable : tuple of BoundaryInterval
    timings : dict of str to float
        Seconds (not part of the value).
    stats : dict of str to int
    history : tuple of (float, float, float)
        ``(seconds, lower, upper)`` as the search went (not part of the value).
    geometry : shapely Polygon or MultiPolygon
    rings : tuple of dict
        ``ring``, ``polygon``, ``kind`` and ``length`` of every ring.
    """

    criterion: ThreeFingerCriterion
    half_angle_deg: float
    mu: float
    lower: float
    upper: float
    gap: float
    rel_gap: float
    status: str
    regions: tuple[ContactRegion, ContactRegion, ContactRegion] | None
    certificate: ThreeFingerCertificate | None = field(default=None, repr=False)
    incumbent: float = 0.0
    gap_tol: float = 0.02
    time_limit: float | None = None
    min_separation: float = 0.0
    finger_radius: float | None = None
    unreachable: tuple[BoundaryInterval, ...] = field(default=(), repr=False)
    timings: dict[str, float] = field(default_factory=dict, repr=False)
    stats: dict[str, int] = field(default_factory=dict, repr=False)
    history: tuple[tuple[float, float, float], ...] = field(default=(), repr=False)
    geometry: Polygon | MultiPolygon | None = field(default=None, repr=False)
    rings: tuple[dict[str, Any], ...] = field(default=(), repr=False)

    def __post_init__(self) -> None:
        if self.regions is not None:
            object.__setattr__(self, "regions", tuple(self.regions))
        object.__setattr__(self, "rings", tuple(FrozenDict(r) for r in self.rings))
        object.__setattr__(self, "timings", FrozenDict(self.timings))
        object.__setattr__(self, "stats", FrozenDict(self.stats))
        object.__setattr__(self, "unreachable", tuple(self.unreachable))
        object.__setattr__(self, "history", tuple(tuple(float(x) for x in h) for h in self.history))

    def _key(self) -> tuple:
        return (
            self.criterion,
            self.half_angle_deg,
            self.mu,
            self.lower,
            self.upper,
            self.gap,
            self.rel_gap,
            self.status,
            self.regions,
            self.certificate,
            self.incumbent,
            self.gap_tol,
            self.time_limit,
            self.min_separation,
            self.finger_radius,
            self.unreachable,
            tuple(sorted(self.stats.items())),
            geometry_key(self.geometry),
            tuple(tuple(sorted(r.items())) for r in self.rings),
        )

    @property
    def found(self) -> bool:
        """Whether force-closure regions were returned."""
        return self.regions is not None

    @property
    def value(self) -> float:
        """The certified value, ``lower`` (the shortest region)."""
        return self.lower

    def __str__(self) -> str:
        """A readable summary: bounds, gap, status, the three regions, the certificate."""
        from .._text import three_finger_text

        return three_finger_text(self)

    def __repr__(self) -> str:
        """Short and exact: the problem, the bounds, the status and the regions."""
        return (
            f"ThreeFingerICR(criterion={self.criterion!r}, "
            f"half_angle_deg={self.half_angle_deg!r}, lower={self.lower!r}, "
            f"upper={self.upper!r}, status={self.status!r}, regions={self.regions!r})"
        )

    def _repr_svg_(self) -> str:
        """Jupyter: a small SVG of the object, the three regions and the bounds."""
        from .._repr import svg

        return svg(self)

    def _repr_html_(self) -> str:
        """Jupyter: the picture beside a table of bounds, regions and certificate."""
        from .._repr import html_table

        return html_table(self)

    def _summary(self) -> dict[str, Any]:
        return {
            "schema_version": THREE_FINGER_SCHEMA_VERSION,
            "icropt_version": __version__,
            "fingers": 3,
            "criterion": self.criterion,
            "half_angle_deg": float(self.half_angle_deg),
            "mu": float(self.mu),
            "lower": float(self.lower),
            "upper": float(self.upper),
            "gap": float(self.gap),
            "rel_gap": float(self.rel_gap),
            "status": self.status,
            "min_separation": float(self.min_separation),
            "finger_radius": json_float(self.finger_radius),
        }

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form; :meth:`from_dict` reads it back exactly."""
        return {
            **self._summary(),
            "regions": None if self.regions is None else [r.to_dict() for r in self.regions],
            "certificate": None if self.certificate is None else self.certificate.to_dict(),
            "incumbent": float(self.incumbent),
            "gap_tol": float(self.gap_tol),
            "time_limit": json_float(self.time_limit),
            "unreachable": [u.to_dict() for u in self.unreachable],
            "rings": [dict(r) for r in self.rings],
            "geometry": None if self.geometry is None else shapely.geometry.mapping(self.geometry),
            "timings": {k: float(v) for k, v in self.timings.items()},
            "stats": dict(self.stats),
            "history": [list(h) for h in self.history],
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ThreeFingerICR:
        """Rebuild a result from :meth:`to_dict`'s form.

        Raises
        ------
        icropt.errors.ParseError
            When ``d`` is not such a document or has another major schema version.
        """
        from ..errors import ParseError

        check_document(d, "ThreeFingerICR", THREE_FINGER_SCHEMA_VERSION)
        try:
            cert = d.get("certificate")
            return cls(
                criterion=str(d["criterion"]),
                lower=float(d["lower"]),
                upper=float(d["upper"]),
                gap=float(d["gap"]),
                rel_gap=float(d["rel_gap"]),
                status=str(d["status"]),
                certificate=None if cert is None else ThreeFingerCertificate.from_dict(cert),
                incumbent=float(d.get("incumbent", 0.0)),
                gap_tol=float(d.get("gap_tol", 0.02)),
                time_limit=None if d.get("time_limit") is None else float(d["time_limit"]),
                min_separation=float(d.get("min_separation", 0.0)),
                history=tuple(tuple(h) for h in d.get("history", ())),
                **read_common(d),
            )
        except (KeyError, TypeError, ValueError, AttributeError, shapely.errors.ShapelyError) as e:
            raise ParseError(f"not a three-finger ICR document: {type(e).__name__} {e}") from None

    @property
    def __geo_interface__(self) -> dict[str, Any]:
        """GeoJSON FeatureCollection: the object, then fingers 1, 2 and 3's regions.

        The object's feature carries the summary (friction, lower, upper, gap,
        status); each region's is its :attr:`ContactRegion.__geo_interface__`
        with ``role`` (``"finger k"``) and ``cone``: the friction cone at the
        region's middle (``apex``, inward ``normal`` and its two ``rays``).
        """
        summary = {"role": "object", **self._summary()}
        features = [
            {
                "type": "Feature",
                "geometry": None
                if self.geometry is None
                else shapely.geometry.mapping(self.geometry),
                "properties": summary,
            }
        ]
        alpha = math.radians(self.half_angle_deg)
        for k, reg in enumerate(self.regions or ()):
            f = reg.__geo_interface__
            f["properties"] = {
                "role": f"finger {k + 1}",
                **f["properties"],
                "cone": _cone(reg, alpha),
            }
            features.append(f)
        return {"type": "FeatureCollection", "features": features}
