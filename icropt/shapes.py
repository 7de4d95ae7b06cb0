"""Example objects: analytic test shapes, seeded star polygons, smooth shapes, letters.

Used by the demo, the tests, the benchmarks and the documentation gallery, so
that every picture and figure can be regenerated from here. Every function
returns a shapely ``Polygon`` (or ``MultiPolygon``) that
:func:`icropt.optimal_icr` accepts as it is.

:data:`EXAMPLES` maps the names of the command line's ``example:NAME`` inputs
(``rectangle``, ``triangle``, ``star``, ``ellipse``, ``superellipse``,
``letter-a``, ``letter-o``, ``two-parts``) to functions without arguments;
:func:`example` looks one up.

Examples
--------
>>> from icropt import shapes
>>> shapes.rectangle().bounds
(0.0, 0.0, 2.0, 1.0)
>>> len(shapes.star(62, seed=1).exterior.coords) - 1
62
"""

from __future__ import annotations

import numpy as np
from shapely.geometry import MultiPolygon, Polygon

__all__ = [
    "rectangle",
    "triangle",
    "regular_polygon",
    "star",
    "ellipse",
    "superellipse",
    "letter_a",
    "letter_o",
    "two_parts",
    "EXAMPLES",
    "example",
]


def rectangle(width: float = 2.0, height: float = 1.0) -> Polygon:
    """Axis-parallel rectangle with its lower-left corner at the origin.

    Parameters
    ----------
    width, height : float
        Side lengths.

    Returns
    -------
    shapely.Polygon
        Vertices ``(0, 0), (width, 0), (width, height), (0, height)``,
        counter-clockwise. For ``alpha < 45`` degrees the optimal square side
        is ``min(width * tan(alpha), height)`` (fingers on the two edges of
        length ``height``) or ``min(height * tan(alpha), width)``, whichever
        is larger.
    """
    return Polygon([(0, 0), (width, 0), (width, height), (0, height)])


def triangle(side: float = 1.0) -> Polygon:
    """Equilateral triangle (no two-finger force closure for alpha <= 30 deg).

    Parameters
    ----------
    side : float
        Side length.

    Returns
    -------
    shapely.Polygon
        Base from ``(0, 0)`` to ``(side, 0)``, apex above it. Its normals are
        120 degrees apart, so :func:`icropt.optimal_icr` answers value 0 for
        half-angles up to 30 degrees.
    """
    return Polygon([(0, 0), (side, 0), (side / 2, side * np.sqrt(3) / 2)])


def regular_polygon(n: int, radius: float = 1.0) -> Polygon:
    """Regular n-gon centred at the origin, first vertex on the x axis.

    Parameters
    ----------
    n : int
        Number of vertices (>= 3).
    radius : float
        Distance of the vertices from the origin.

    Returns
    -------
    shapely.Polygon
    """
    t = 2 * np.pi * np.arange(n) / n
    return Polygon(np.column_stack([radius * np.cos(t), radius * np.sin(t)]))


def star(n: int, seed: int = 0, r_min: float = 0.5, r_max: float = 1.0) -> Polygon:
    """Seeded random star polygon with n vertices.

    Vertices at sorted random angles around the origin with random radii in
    ``[r_min, r_max]``; star-shaped about the origin, hence simple.

    Parameters
    ----------
    n : int
        Number of vertices (>= 3).
    seed : int
        Seed of ``numpy.random.default_rng``.
    r_min, r_max : float
        Range of the vertices' distances from the origin.

    Returns
    -------
    shapely.Polygon
        The gallery uses ``star(n, seed=1)`` for n = 62, 128 and 256, the
        sizes of the paper's Fig. 5 and 6; ``example:star`` is
        ``star(62, seed=1)``.
    """
    rng = np.random.default_rng(seed)
    gaps = rng.uniform(0.5, 1.5, n)
    t = 2 * np.pi * np.cumsum(gaps) / gaps.sum()
    r = rng.uniform(r_min, r_max, n)
    return Polygon(np.column_stack([r * np.cos(t), r * np.sin(t)]))


def ellipse(n: int, a: float = 2.0, b: float = 1.0) -> Polygon:
    """Ellipse with semi-axes a, b tessellated by n vertices.

    Parameters
    ----------
    n : int
        Number of vertices, at equal steps of the parametric angle.
    a, b : float
        Semi-axes along x and y.

    Returns
    -------
    shapely.Polygon
        A smooth-looking outline whose optimal regions run across many short
        edges.
    """
    t = 2 * np.pi * np.arange(n) / n
    return Polygon(np.column_stack([a * np.cos(t), b * np.sin(t)]))


def superellipse(n: int, a: float = 2.0, b: float = 1.0, p: float = 4.0) -> Polygon:
    """Superellipse ``|x/a|^p + |y/b|^p = 1`` tessellated by n vertices.

    Parameters
    ----------
    n : int
        Number of vertices, at equal steps of the parametric angle.
    a, b : float
        Semi-axes along x and y.
    p : float
        Exponent; 2 is an ellipse, larger values approach a rectangle.

    Returns
    -------
    shapely.Polygon
    """
    t = 2 * np.pi * np.arange(n) / n
    c, s = np.cos(t), np.sin(t)
    x = a * np.sign(c) * np.abs(c) ** (2 / p)
    y = b * np.sign(s) * np.abs(s) ** (2 / p)
    return Polygon(np.column_stack([x, y]))


def letter_a() -> Polygon:
    """A letter-like "A" with a triangular hole (8 + 3 vertices).

    Returns
    -------
    shapely.Polygon
        4 wide and 5 high, with its cross-bar at height 1.2; the same object
        as ``examples/letter-a.wkt``, which ``make demo`` solves.
    """
    shell = [
        (0.0, 0.0), (1.0, 0.0), (1.45, 1.2), (2.55, 1.2), (3.0, 0.0), (4.0, 0.0),
        (2.5, 5.0), (1.5, 5.0),
    ]  # fmt: skip
    hole = [(1.8, 2.0), (2.2, 2.0), (2.0, 3.2)]
    return Polygon(shell, [hole])


def letter_o(n: int = 48) -> Polygon:
    """A letter-like "O": an elliptic ring with an elliptic hole.

    Parameters
    ----------
    n : int
        Number of vertices of each ring.

    Returns
    -------
    shapely.Polygon
        Outer semi-axes 1.6 (x) and 2.2 (y), hole semi-axes 0.9 and 1.5;
        2n vertices on 2 rings.
    """
    t = 2 * np.pi * np.arange(n) / n
    outer = np.column_stack([1.6 * np.cos(t), 2.2 * np.sin(t)])
    inner = np.column_stack([0.9 * np.cos(t), 1.5 * np.sin(t)])
    return Polygon(outer, [inner[::-1]])


def two_parts() -> MultiPolygon:
    """Two disjoint parts: a rectangle and a square with a square hole.

    Returns
    -------
    shapely.MultiPolygon
        Rings 0 (the 2 x 1 rectangle), 1 (the 2 x 2 square) and 2 (its hole).
        The parts are taken as one rigid object, so the fingers may touch
        different parts.
    """
    a = rectangle(2.0, 1.0)
    b = Polygon(
        [(3, 0), (5, 0), (5, 2), (3, 2)],
        [[(3.5, 0.5), (3.5, 1.5), (4.5, 1.5), (4.5, 0.5)]],
    )
    return MultiPolygon([a, b])


EXAMPLES = {
    "rectangle": rectangle,
    "triangle": triangle,
    "star": lambda: star(62, seed=1),
    "ellipse": lambda: ellipse(250),
    "superellipse": lambda: superellipse(250),
    "letter-a": letter_a,
    "letter-o": letter_o,
    "two-parts": two_parts,
}


def example(name: str) -> Polygon | MultiPolygon:
    """A bundled example object by name (one of :data:`EXAMPLES`).

    Parameters
    ----------
    name : str
        One of ``rectangle``, ``triangle``, ``star`` (``star(62, seed=1)``),
        ``ellipse`` (250 vertices), ``superellipse`` (250 vertices),
        ``letter-a``, ``letter-o``, ``two-parts``.

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon

    Raises
    ------
    icropt.errors.ParameterError
        For an unknown name; the message lists the known ones.
    """
    from .errors import ParameterError

    if name not in EXAMPLES:
        raise ParameterError(f"unknown example {name!r}; choose one of {', '.join(EXAMPLES)}")
    return EXAMPLES[name]()
