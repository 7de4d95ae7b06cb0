"""The rows of a batch: :class:`BatchItem` (one object, read), :class:`BatchRecord`
(one row) and :func:`record_key` (what identifies a row for resuming).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from .._typing import Criterion, Mode, ThreeFingerCriterion
from .._version import __version__
from ..results import ICR, SCHEMA_VERSION

if TYPE_CHECKING:  # pragma: no cover
    from ..three_finger import ThreeFingerICR

#: Keys of a row that identify it for resuming (:func:`record_key`).
KEY_FIELDS = ("source", "feature", "criterion", "half_angle_deg", "mu", "mode", "certify")
#: The gripper's options: in a row (and its key) only when given.
GRIPPER_FIELDS = ("max_width", "finger_radius")
#: The three-finger search's options: in every three-finger row and its key, after
#: ``fingers`` (two-finger rows have none of them).
THREE_FINGER_FIELDS = ("gap_tol", "time_limit", "min_separation")
#: The bounds of a three-finger row's result (``value`` is ``lower``).
THREE_FINGER_BOUNDS = ("lower", "upper", "gap", "rel_gap", "status")


@dataclass(frozen=True)
class BatchItem:
    """One object of a batch, read and validated (or the reason it could not be).

    Attributes
    ----------
    source : str or None
        The file it came from (as found: a path, ``"-"`` or ``example:NAME``);
        None for objects given in memory.
    feature : int or None
        Its index in the source's FeatureCollection, or in the sequence given
        to :func:`solve_many`; None for a file holding one object.
    id : str or None
        The feature's ``id`` or ``properties.name``, or the key of a mapping
        given to :func:`solve_many`.
    geometry : shapely Polygon or MultiPolygon or None
        The validated object; None when it could not be read.
    error : str or None
        Why it could not be read (one line), else None.
    error_type : str or None
        The exception's class name, e.g. ``"SelfIntersectionError"``.
    read_seconds : float
        Time spent reading and validating it.
    """

    source: str | None
    feature: int | None
    id: str | None
    geometry: Any = field(default=None, repr=False)
    error: str | None = None
    error_type: str | None = None
    read_seconds: float = field(default=0.0, compare=False)


@dataclass(frozen=True)
class BatchRecord:
    """One row of a batch: an object at one friction for one criterion.

    Attributes
    ----------
    source, feature, id : str or None, int or None, str or None
        Where the object came from (see :class:`BatchItem`).
    criterion : {"area", "square", "cube"}
        ``"cube"`` for three fingers.
    half_angle_deg : float
        Friction-cone half-angle in degrees (as asked for, or ``atan(mu)``).
    mu : float
        Friction coefficient (as asked for, or ``tan(half_angle)``).
    mode : {"both", "squeeze", "stretch"} or None
        None for three fingers (every force-closure grasp counts).
    certify : bool
        Whether the optimum was cross-checked by its convex program; always
        True for three fingers (the regions are certified: that is ``lower``).
    result : ICR or ThreeFingerICR or None
        The optimal ICR (the three-finger result for ``fingers=3``); None when
        the row is an error.
    error : str or None
        None, or the one-line reason the row failed (bad object, time limit,
        solver trouble, a worker that kept dying).
    error_type : str or None
        The exception's class name, or ``"TaskTimeout"``, ``"KilledWorker"``.
    max_width, finger_radius : float or None
        The gripper's options (:func:`icropt.optimal_icr`), None when not given.
    fingers : {2, 3}
        Two fingers (:func:`icropt.optimal_icr`) or three
        (:func:`icropt.three_finger_icr`).
    gap_tol, time_limit, min_separation : float or None
        The three-finger search's options (``time_limit`` None: none); all
        None for two fingers.
    timings : dict of str to float
        Seconds: the result's stages (``geometry``, ``cells``, ``optimise``,
        ``certificate``, ``total``), ``worker`` (this object at this friction
        on its worker, all criteria) and ``read`` (reading and validating the
        object).
        Not part of the value.
    """

    source: str | None
    feature: int | None
    id: str | None
    criterion: Criterion | ThreeFingerCriterion
    half_angle_deg: float
    mu: float
    mode: Mode | None
    certify: bool
    result: ICR | ThreeFingerICR | None = None
    error: str | None = None
    error_type: str | None = None
    max_width: float | None = None
    finger_radius: float | None = None
    fingers: int = 2
    gap_tol: float | None = None
    time_limit: float | None = None
    min_separation: float | None = None
    timings: dict[str, float] = field(default_factory=dict, compare=False, repr=False)

    @property
    def ok(self) -> bool:
        """Whether the row holds a result (``error`` is None)."""
        return self.error is None

    @property
    def value(self) -> float | None:
        """The optimal value (for three fingers the certified ``lower``), or None for an
        error row."""
        return None if self.result is None else float(self.result.value)

    @property
    def key(self) -> tuple:
        """What identifies the row for resuming: source, feature, criterion,
        friction, mode, certify, the gripper's options and, for three fingers,
        the finger count and the search's options (see :func:`record_key`)."""
        return record_key(self.to_dict(with_result=False))

    def to_dict(self, with_result: bool = True) -> dict[str, Any]:
        """The row as written by ``icropt batch`` (one JSON line).

        Parameters
        ----------
        with_result : bool
            Include ``value``, ``kind`` and ``regions`` (else only the
            identifying fields and the parameters).

        Returns
        -------
        dict
            ``schema_version``, ``icropt_version``, ``source``, ``feature``,
            ``id`` (then ``fingers`` for three fingers), ``criterion``,
            ``half_angle_deg``, ``mu``, ``mode``, ``certify`` (then
            ``max_width`` and ``finger_radius`` when given; for three fingers
            ``gap_tol``, ``time_limit`` and ``min_separation``), ``value`` (for
            three fingers then ``lower``, ``upper``, ``gap``, ``rel_gap`` and
            ``status``), ``kind``, ``regions`` (each
            :meth:`ContactRegion.to_dict`, or None), ``timings``, ``error``
            and ``error_type``. Plain Python values, strict JSON. A
            two-finger row has no ``fingers`` key.
        """
        three = self.fingers == 3
        d: dict[str, Any] = {
            "schema_version": SCHEMA_VERSION,
            "icropt_version": __version__,
            "source": self.source,
            "feature": None if self.feature is None else int(self.feature),
            "id": self.id,
            **({"fingers": 3} if three else {}),
            "criterion": self.criterion,
            "half_angle_deg": float(self.half_angle_deg),
            "mu": float(self.mu),
            "mode": self.mode,
            "certify": bool(self.certify),
        }
        for name in GRIPPER_FIELDS:
            if getattr(self, name) is not None:
                d[name] = float(getattr(self, name))
        if three:
            for name in THREE_FINGER_FIELDS:
                v = getattr(self, name)
                d[name] = None if v is None else float(v)
        if not with_result:
            return d
        res = self.result
        d["value"] = None if res is None else float(res.value)
        if three:
            for name in THREE_FINGER_BOUNDS:
                v = None if res is None else getattr(res, name)
                d[name] = v if v is None or isinstance(v, str) else float(v)
        d["kind"] = None if res is None else getattr(res, "kind", None)
        d["regions"] = (
            None if res is None or res.regions is None else [r.to_dict() for r in res.regions]
        )
        d["timings"] = {k: float(v) for k, v in self.timings.items() if math.isfinite(v)}
        d["error"] = self.error
        d["error_type"] = self.error_type
        return d


def record_key(row: Mapping[str, Any]) -> tuple:
    """The resume key of a row (a dict from :meth:`BatchRecord.to_dict` or a parsed line).

    Parameters
    ----------
    row : mapping
        Holds at least :data:`KEY_FIELDS`.

    Returns
    -------
    tuple
        ``(source, feature, criterion, half_angle_deg, mu, mode, certify,
        max_width, finger_radius)``, the last two None when absent; for a
        three-finger row (``fingers`` 3) followed by ``(3, gap_tol,
        time_limit, min_separation)``, so that two- and three-finger rows
        never share a key. Floats compare exactly, which JSON's shortest
        round-trip form keeps.

    Raises
    ------
    KeyError
        When a field is missing.
    """
    src, feat, crit, deg, mu, mode, cert = (row[k] for k in KEY_FIELDS)
    key = (
        None if src is None else str(src),
        None if feat is None else int(feat),
        str(crit),
        float(deg),
        float(mu),
        None if mode is None else str(mode),
        bool(cert),
        *(None if row.get(k) is None else float(row[k]) for k in GRIPPER_FIELDS),
    )
    fingers = row.get("fingers", 2)
    if fingers == 2:
        return key
    return (
        *key,
        int(fingers),
        *(None if row[k] is None else float(row[k]) for k in THREE_FINGER_FIELDS),
    )
