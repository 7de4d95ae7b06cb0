"""The readable summary of a result: what ``icropt solve`` prints and ``str(result)`` is.

One formatter for the command line and the results' ``__str__``:
:func:`solve_text` (one :class:`~icropt.results.ICR`), :func:`top_text`
(``solve --top K``) and :func:`three_finger_text` (a
:class:`~icropt.three_finger.ThreeFingerICR`). Coordinates and arc lengths
that are 0 up to the inset (:data:`icropt.tolerances.PRINT_ZERO_RTOL`) are
printed as 0.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .tolerances import INSET_SHOWN, PRINT_ZERO_RTOL

__all__ = [
    "edge_ranges",
    "fmt_angle",
    "fmt_g",
    "fmt_xy",
    "header",
    "region_lines",
    "solve_text",
    "three_finger_text",
    "time_line",
    "top_text",
    "unreachable_summary",
    "value_text",
    "zero_of",
]


def fmt_g(x: float, digits: int = 6, zero: float = 0.0) -> str:
    """``x`` to ``digits`` significant digits; ``"0"`` when ``|x| <= zero``.

    Examples
    --------
    >>> fmt_g(18.19851234), fmt_g(1.81985e-09), fmt_g(1.81985e-09, zero=3.6e-09)
    ('18.1985', '1.81985e-09', '0')
    """
    x = float(x)
    if abs(x) <= zero:
        return "0"
    return f"{x:.{digits}g}"


def fmt_angle(deg: float) -> str:
    """A half-angle in degrees, to six digits unless that would show 90 (it is below)."""
    text = fmt_g(deg)
    return text if float(text) < 90 or deg >= 90 else f"{float(deg):.15g}"


def fmt_xy(p: Any, zero: float = 0.0) -> str:
    """A point ``(x, y)``, each coordinate as :func:`fmt_g` with ``zero``."""
    return f"({fmt_g(p[0], zero=zero)}, {fmt_g(p[1], zero=zero)})"


def edge_ranges(edges: Sequence[int]) -> str:
    """Edge numbers in the order given, runs of consecutive ones shown as ``a-b``.

    Parameters
    ----------
    edges : sequence of int
        Edge numbers along a region, e.g. ``ContactRegion.edges``; a region
        that wraps past a ring's last edge continues at edge 0.

    Returns
    -------
    str
        ``"3"``, ``"12-91"``, ``"3, 7-9"`` or ``"98-99, 0-3"`` (a wrap splits
        the run, so the numbers stay those of the input's vertices).

    Examples
    --------
    >>> edge_ranges([98, 99, 0, 1, 2, 3]), edge_ranges([3, 7, 8, 9]), edge_ranges([])
    ('98-99, 0-3', '3, 7-9', '')
    """
    runs: list[list[int]] = []
    for e in (int(e) for e in edges):
        if runs and e == runs[-1][1] + 1:
            runs[-1][1] = e
        else:
            runs.append([e, e])
    return ", ".join(str(a) if a == b else f"{a}-{b}" for a, b in runs)


def zero_of(res: Any) -> float:
    """What counts as 0 in ``res``'s coordinates and arc lengths: 0 up to the inset.

    Each end of a returned region lies inside the exact optimum by the inset,
    at most :data:`~icropt.tolerances.INSET_RTOL` of a side (and a few ulps),
    a side at most a ring long; so a coordinate or arc length within
    :data:`~icropt.tolerances.PRINT_ZERO_RTOL` times the longest ring's length
    of 0 is 0 up to the inset (``docs/certificates.md``).

    Parameters
    ----------
    res : ICR or ThreeFingerICR
        Its ``rings`` (their ``length``) are read.

    Returns
    -------
    float
        The largest magnitude printed as 0; 0.0 when ``res`` has no rings.
    """
    lengths = [float(r.get("length", 0.0)) for r in res.rings]
    longest = max((x for x in lengths if math.isfinite(x)), default=0.0)
    return PRINT_ZERO_RTOL * longest


def unreachable_summary(res: Any) -> str | None:
    """One line on the boundary a fingertip cannot reach, or None for point fingers.

    Parameters
    ----------
    res : ICR or ThreeFingerICR
        A result; its ``finger_radius``, ``unreachable`` and ``rings`` are read.

    Returns
    -------
    str or None
        ``"unreachable: 12.5 % of ring 0 (3 stretches), 100 % of ring 1 (1 stretch)"``,
        ``"unreachable: none"`` when the fingertip reaches everything.
    """
    if not res.finger_radius:
        return None
    lengths = {int(r["ring"]): float(r["length"]) for r in res.rings}
    per_ring: dict[int, list[float]] = {}
    for iv in res.unreachable:
        per_ring.setdefault(int(iv.ring), []).append(float(iv.length))
    if not per_ring:
        return "unreachable: none (the fingertip reaches the whole boundary)"
    parts = []
    for ring in sorted(per_ring):
        stretches = per_ring[ring]
        share = 100.0 * sum(stretches) / lengths[ring] if ring in lengths else float("nan")
        n = len(stretches)
        parts.append(f"{share:.3g} % of ring {ring} ({n} stretch{'es' if n != 1 else ''})")
    return "unreachable: " + ", ".join(parts)


def ring_label(info: Mapping[str, Any]) -> str:
    """``ring 0 (exterior of polygon 0)`` or ``ring 2 (a hole of polygon 1)``."""
    if info.get("kind") == "hole":
        return f"ring {info['ring']} (a hole of polygon {info['polygon']})"
    return f"ring {info['ring']} (exterior of polygon {info['polygon']})"


def _object_line(res: Any, spec: str | None) -> str:
    n_rings = res.stats.get("n_rings", len(res.rings))
    size = (
        f"{res.stats.get('n_vertices', '?')} vertices, {n_rings} ring{'s' if n_rings != 1 else ''}"
    )
    if spec is None:
        return f"object: {size}"
    shown = "standard input" if spec == "-" else spec
    return f"input: {shown} ({size})"


def _gripper_lines(res: Any, extra: Sequence[str] = (), after: Sequence[str] = ()) -> list[str]:
    gripper = list(extra)
    if getattr(res, "max_width", None) is not None:
        gripper.append(f"max width {fmt_g(res.max_width)}")
    if res.finger_radius:
        gripper.append(f"fingertip radius {fmt_g(res.finger_radius)}")
    gripper += after
    lines = ["gripper: " + ", ".join(gripper)] if gripper else []
    summary = unreachable_summary(res)
    if summary:
        lines.append(summary)
    return lines


def header(
    res: Any,
    spec: str | None = None,
    note: str | None = None,
    separation: float | None = None,
    units: str | None = None,
) -> list[str]:
    """The lines before the regions: input (``spec``; None: the object's size), the
    reader's ``note``, the ``units`` line (when the input gives its unit), the problem
    and the gripper (with the ``separation`` of ``--top``, when given)."""
    lines = [_object_line(res, spec)]
    if note:
        lines.append(note)
    if units:
        lines.append(units)
    lines.append(
        f"criterion: {res.criterion}, half-angle {fmt_angle(res.half_angle_deg)} deg "
        f"(mu {fmt_g(res.mu)}), mode {res.mode}"
    )
    extra = (
        []
        if separation is None
        else [f"sites at least {fmt_g(separation)} apart along the boundary"]
    )
    return lines + _gripper_lines(res, after=extra)


def value_text(res: Any) -> str:
    """``1.1 (a * b, squeeze grasps)``."""
    what = "a * b" if res.criterion == "area" else "min(a, b)"
    kind = f", {res.kind} grasps" if res.kind else ""
    return f"{res.value:.10g} ({what}{kind})"


def _finger_lines(res: Any, indent: str) -> list[str]:
    lines = []
    zero = zero_of(res)
    infos = {int(r["ring"]): r for r in res.rings}
    for k, reg in enumerate(res.regions):
        info = infos.get(reg.ring, {"ring": reg.ring, "polygon": "?", "kind": "?"})
        L = float(info.get("length", np.inf))
        end = reg.start + reg.length
        wrap = ""
        if end > L:
            end -= L
            wrap = " (runs past the ring's start)"
        pts = np.asarray(reg.points)
        lines.append(
            f"{indent}finger {k + 1}: {ring_label(info)}, start {fmt_g(reg.start, zero=zero)}, "
            f"end {fmt_g(end, zero=zero)}{wrap}, length {reg.length:.7g}"
        )
        lines.append(
            f"{indent}  path from {fmt_xy(pts[0], zero)} to {fmt_xy(pts[-1], zero)}, "
            f"edge{'s' if len(reg.edges) != 1 else ''} {edge_ranges(reg.edges)}"
        )
    return lines


def region_lines(res: Any, indent: str = "") -> list[str]:
    """Both fingers' regions and the certificate of a found result."""
    lines = _finger_lines(res, indent)
    cert = res.certificate
    if cert is None:
        lines.append(f"{indent}certificate: not computed (--no-certify)")
    else:
        progs = []
        for name, value in cert.values.items():
            if name == "combinatorial":
                continue
            gap = cert.gaps.get(name, float("nan"))
            status = cert.status.get(name, "?")
            progs.append(f"{name} {float(value):.10g} (gap {float(gap):.2g}, {status})")
        comb = float(cert.values.get("combinatorial", res.value))
        # the regions lie inside the optimum by the inset, a relative 1e-10 per
        # side: say so where that shows (sides of a few ulps of their ring)
        inset = "" if res.value >= comb * (1 - INSET_SHOWN) else " before the inset"
        lines.append(
            f"{indent}certificate: combinatorial {comb:.10g}{inset}; {'; '.join(progs)}; "
            f"solver {cert.solver}"
        )
    return lines


def time_line(results: Sequence[Any], keys: Sequence[str] | None = None) -> str:
    """Total seconds and seconds per stage (``keys``; default the two-finger
    stages), summed over ``results``."""
    if keys is None:
        keys = ("geometry", "cells", "optimise", "certificate")
    total = sum(r.timings.get("total", 0.0) for r in results)
    sums = {k: sum(r.timings.get(k, 0.0) for r in results) for k in keys}
    parts = ", ".join(f"{k} {sums[k]:.3f}" for k in keys if any(k in r.timings for r in results))
    return f"time: {total:.3f} s ({parts})"


def solve_text(
    res: Any, spec: str | None = None, note: str | None = None, units: str | None = None
) -> str:
    """``icropt solve``'s text: the problem, the value, both regions, the certificate, the time.

    Parameters
    ----------
    res : ICR
        The result.
    spec : str, optional
        INPUT as given on the command line; None (``str(res)``) names the
        object by its size instead.
    note : str, optional
        What the reader did (a line after the input's).
    units : str, optional
        The line on the input's unit of length, when the reader knows it.

    Returns
    -------
    str
        Lines without a final newline.
    """
    lines = header(res, spec, note, units=units)
    if res.regions is None:
        lines.append("value: 0")
        lines.append("no force-closure grasp exists (value 0)")
    else:
        lines.append(f"value: {value_text(res)}")
        lines.extend(region_lines(res))
    lines.append(time_line([res]))
    return "\n".join(lines)


def top_text(
    results: Sequence[Any],
    top: int,
    empty: Any,
    spec: str | None,
    note: str | None,
    separation: float | None = None,
    units: str | None = None,
) -> str:
    """``solve --top K`` as text: the alternatives numbered 1..n (``empty``: the value-0
    result, for the header when there are none; ``separation``: ``--separation``)."""
    lines = header(results[0] if results else empty, spec, note, separation, units)
    n = len(results)
    if n == 0:
        lines.append(f"alternatives: none found (asked for {top})")
        lines.append("value: 0")
        lines.append("no force-closure grasp exists (value 0)")
        lines.append(time_line([empty]))
        return "\n".join(lines)
    if n < top:
        keep = (
            "avoids the regions already chosen"
            if separation is None
            else f"keeps at least {fmt_g(separation)} from the regions already chosen"
        )
        lines.append(
            f"alternatives: {n} found (asked for {top}; no further force-closure grasp {keep})"
        )
    else:
        lines.append(f"alternatives: {n} found")
    for k, res in enumerate(results):
        lines.append(f"alternative {k + 1}: value {value_text(res)}")
        lines.extend(region_lines(res, indent="  "))
    lines.append(time_line(results))
    return "\n".join(lines)


#: The stages of a three-finger search, in the order of its time line.
THREE_FINGER_STAGES = (
    "geometry",
    "two_finger",
    "two_finger_certificate",
    "pieces",
    "search",
    "certificate",
)


def three_finger_text(
    res: Any, spec: str | None = None, note: str | None = None, units: str | None = None
) -> str:
    """``icropt solve --fingers 3``'s text, and ``str`` of a three-finger result.

    Parameters
    ----------
    res : ThreeFingerICR
    spec : str, optional
        INPUT as given on the command line; None (``str(res)``) names the
        object by its size instead.
    note : str, optional
        What the reader did (a line after the input's).
    units : str, optional
        The line on the input's unit of length, when the reader knows it.

    Returns
    -------
    str
        The problem, the search's options, the certified value, the upper bound,
        gap and status, the three regions, the certificate, the start and the
        time; lines without a final newline.
    """
    lines = [_object_line(res, spec)]
    if note:
        lines.append(note)
    if units:
        lines.append(units)
    lines.append(
        f"criterion: {res.criterion}, half-angle {fmt_angle(res.half_angle_deg)} deg "
        f"(mu {fmt_g(res.mu)}), 3 fingers"
    )
    lines += _gripper_lines(res)
    limit = "none" if res.time_limit is None else f"{fmt_g(res.time_limit)} s"
    lines.append(
        f"search: gap tolerance {fmt_g(res.gap_tol)}, time limit {limit}, "
        f"min separation {fmt_g(res.min_separation)}"
    )
    lines.append(
        f"value: {res.lower:.10g}"
        + (" (min(a, b, c), certified: the lower bound)" if res.found else "")
    )
    lines.append(
        f"upper bound: {res.upper:.10g} (no three regions are all longer); gap "
        f"{res.gap:.4g} ({100 * res.rel_gap:.3g} % of the upper bound)"
    )
    lines.append(f"status: {res.status}")
    if res.found:
        lines.extend(_finger_lines(res, ""))
        if res.certificate is not None:
            n = res.certificate.n_leaves
            lines.append(
                f"certificate: the corner-wrench test on {n} box{'es' if n != 1 else ''}: "
                "every contact triple of the three regions is force closure"
            )
        if res.incumbent > 0:
            lines.append(
                f"start: {res.incumbent:.10g} (the two-finger square ICR with a free third finger)"
            )
    elif res.upper == 0:
        lines.append("no three-finger force-closure regions exist (value 0)")
    else:
        lines.append(
            f"no regions certified before the search stopped ({res.status}); none is "
            "longer than the upper bound"
        )
    lines.append(time_line([res], THREE_FINGER_STAGES))
    return "\n".join(lines)
