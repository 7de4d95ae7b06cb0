"""Convex cross-checks of the combinatorial optimum, with cvxpy and Clarabel.

For a fixed cell range ``[a..b] x [c..d]`` a rectangle ``(x0, y0, x1, y1)``
lies in G exactly when every cell of the range contains the part of the
rectangle inside it: the cell's lower line holds at that part's lower-left
corner and its upper line at its upper-right corner (``docs/algorithms.md``). Those
corners are ``(x0 or the cell's left edge, y0 or its bottom edge)`` and
likewise for the upper-right one, so every constraint is affine in the four
unknowns (or a constant that must hold). Maximising ``min(a, b)`` over them is
an LP; maximising ``a * b`` is concave as a geometric mean (second-order cone)
or as a sum of logs (exponential cone). :func:`certify` solves these programs
for the optimum's range, in a window around it. Everything here serves
:func:`certify`; the same programs solved from scratch for every feasible range
of a small configuration space, the ground truth of the tests, are in
:mod:`icropt.testing.range_programs`, which takes :func:`presolve`,
:data:`MAX_ROWS` and :data:`SOLVER` from here.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from ._messages import one_line
from .cspace import ConfigurationSpace
from .errors import CertificateError, SolverError
from .results import Certificate
from .tolerances import CERTIFICATE_RTOL

__all__ = [
    "MAX_ROWS",
    "SOLVER",
    "WINDOW",
    "certificate_ok",
    "certify",
    "presolve",
    "solve_program",
    "windowed_constraints",
]

#: The convex solver cvxpy is asked for (the certificates and the range programs of
#: :mod:`icropt.testing.range_programs`); a certificate records it.
SOLVER = "CLARABEL"


def presolve(G: np.ndarray, h: np.ndarray, box: np.ndarray):
    """Fold rows with one unknown into the bounds; keep the others.

    Most rows of a range constrain one corner coordinate alone (a threshold of
    the first or last column or row); only the corner cells' lines involve two
    unknowns. Folding is exact and leaves a program of four unknowns, eight
    bounds and at most :data:`MAX_ROWS` rows, which Clarabel solves accurately
    at any size. The certificate's programs (:func:`windowed_constraints`) and
    the tests' range programs (:mod:`icropt.testing.range_programs`) both use it.

    Parameters
    ----------
    G : (k, 4) ndarray
    h : (k,) ndarray
        The rows ``G z + h >= 0``.
    box : (8,) ndarray
        Bounds ``(lo0, hi0, lo1, hi1, ...)`` of the four unknowns (not changed).

    Returns
    -------
    G, h : ndarray
        The rows with two or more unknowns.
    box : (8,) ndarray
        The bounds tightened by the rows with one; a lower bound above its upper
        one means the program is infeasible.
    """
    box = box.copy()
    nnz = np.count_nonzero(G, axis=1)
    single = nnz == 1
    for k in range(4):
        rows = single & (G[:, k] != 0)
        if not np.any(rows):
            continue
        bound = -h[rows] / G[rows, k]
        up = G[rows, k] < 0  # g x + h >= 0 with g < 0 is an upper bound
        if np.any(~up):
            box[2 * k] = max(box[2 * k], float(bound[~up].max()))
        if np.any(up):
            box[2 * k + 1] = min(box[2 * k + 1], float(bound[up].min()))
    keep = nnz > 1
    return G[keep], h[keep], box


#: Rows with two unknowns left after :func:`presolve` at most: only the lines of
#: the range's corner cells (lower-left and upper-right) have two; the
#: parametrised programs are compiled once with this many rows.
MAX_ROWS = 4


#: Half-width of the window around the combinatorial optimum, in units of its sides.
WINDOW = 0.25
_WINDOWED: dict[str, tuple] = {}


def _build_windowed(program: str):
    """A parametrised program in normalised variables around a known rectangle.

    ``z = (xi0, eta0, xi1, eta1)``: the corners' offsets from the known ones in
    units of its width and height, so the sides are ``1 + xi1 - xi0`` and
    ``1 + eta1 - eta0`` times the known ones. Bounds ``lo <= z <= hi`` and
    rows ``G z + h >= 0`` (at most two, see :func:`windowed_constraints`).
    """
    import cvxpy as cp

    z = cp.Variable(4)
    lo, hi = cp.Parameter(4), cp.Parameter(4)
    Gp, hp = cp.Parameter((MAX_ROWS, 4)), cp.Parameter(MAX_ROWS)
    wdt, hgt = 1 + z[2] - z[0], 1 + z[3] - z[1]
    cons = [z >= lo, z <= hi, Gp @ z + hp >= 0]
    if program == "lp":
        rw, rh = cp.Parameter(nonneg=True), cp.Parameter(nonneg=True)
        t = cp.Variable()
        prob = cp.Problem(cp.Maximize(t), cons + [rw * wdt >= t, rh * hgt >= t])
        params = (lo, hi, Gp, hp, rw, rh)
    elif program == "geo_mean":
        prob = cp.Problem(cp.Maximize(cp.geo_mean(cp.hstack([wdt, hgt]))), cons)
        params = (lo, hi, Gp, hp)
    else:
        prob = cp.Problem(cp.Maximize(cp.log(wdt) + cp.log(hgt)), cons)
        params = (lo, hi, Gp, hp)
    return prob, params


def windowed_constraints(sp: ConfigurationSpace, cell_range, local: np.ndarray):
    """The range's containment constraints around a known rectangle, normalised.

    Parameters
    ----------
    sp : ConfigurationSpace
    cell_range : (a, b, c, d)
    local : (4,) ndarray
        The known rectangle: its lower-left corner in the local coordinates of
        cell ``(a, c)``, its upper-right one in those of ``(b, d)``.

    Returns
    -------
    G : (k, 4) ndarray
    h : (k,) ndarray
    box : (8,) ndarray
        ``(lo0, hi0, lo1, hi1, ...)`` bounds of the normalised variables.
    sides : (2,) ndarray
        The known rectangle's width and height (the units).
    Returns None when a cell of the range is empty or a constant constraint
    fails.

    Notes
    -----
    Every cell's constraint is written in that cell's own coordinates, where
    the corner of the rectangle's part in it is a variable (first or last
    column or row) or the cell's own edge; each row is scaled to unit size.
    A row with one unknown becomes a bound. The variables are the corners'
    offsets in units of the rectangle's sides and are kept within
    :data:`WINDOW` of it: the program is concave, so the rectangle is optimal
    over the whole range exactly when it is optimal within the window, and
    everything is of order one however small the rectangle and its cells are
    next to the arc lengths around them.
    """
    a, b, c, d = (int(x) for x in cell_range)
    s0, t0, s1, t1 = (float(x) for x in local)
    W = float(sp.col_span(np.array([a]), np.array([b]))[0]) + s1 - s0
    H = float(sp.row_span(np.array([c]), np.array([d]))[0]) + t1 - t0
    if not (W > 0 and H > 0):
        return None
    cc, rr = np.meshgrid(np.arange(a, b + 1), np.arange(c, d + 1), indexing="ij")
    cc, rr = cc.ravel(), rr.ravel()
    idx = sp.lookup(cc, rr)
    if np.any((idx < 0) & ~sp.full_at(cc, rr)):
        return None
    ex = idx >= 0
    cc, rr, idx = cc[ex], rr[ex], idx[ex]
    lw, lh = sp.col_size(cc), sp.row_size(rr)
    tol = sp.tol
    rows_G, rows_h = [], []
    for h, corner_lo in ((sp.lower_of(idx), True), (sp.upper_of(idx), False)):
        A, B, C = h[:, 0], h[:, 1], h[:, 2]
        if corner_lo:
            vx, vy = cc == a, rr == c
            fx, fy = np.zeros_like(lw), np.zeros_like(lh)
            ox, oy, kx = s0, t0, 0
        else:
            vx, vy = cc == b, rr == d
            fx, fy = lw, lh
            ox, oy, kx = s1, t1, 2
        # the corner's x: the variable (ox + W z_kx) or the cell's own edge fx
        g = np.zeros((idx.shape[0], 4))
        g[:, kx] = np.where(vx, A * W, 0.0)
        g[:, kx + 1] = np.where(vy, B * H, 0.0)
        const = C + np.where(vx, A * ox, A * fx) + np.where(vy, B * oy, B * fy)
        fixed = ~vx & ~vy
        if np.any(const[fixed] < -tol):
            return None
        norm = np.maximum(np.abs(g).max(axis=1), 1e-300)
        rows_G.append(g[~fixed] / norm[~fixed, None])
        rows_h.append(const[~fixed] / norm[~fixed])
    G = np.vstack(rows_G)
    hvec = np.concatenate(rows_h)
    bounds = np.array(
        [
            (0.0 - s0) / W,
            (sp.col_size(a) - s0) / W,
            (0.0 - t0) / H,
            (sp.row_size(c) - t0) / H,
            (0.0 - s1) / W,
            (sp.col_size(b) - s1) / W,
            (0.0 - t1) / H,
            (sp.row_size(d) - t1) / H,
        ]
    )
    box = bounds.copy()
    box[0::2] = np.maximum(bounds[0::2], -WINDOW)
    box[1::2] = np.minimum(bounds[1::2], WINDOW)
    return G, hvec, box, np.array([W, H])


def solve_program(prob, program: str, cell_range) -> str:
    """Solve a certificate program with :data:`SOLVER`, its warnings silenced; its status.

    Returns ``"optimal"`` or ``"optimal_inaccurate"`` (the program has a value: an
    inaccurate optimum is for the gap check to judge), or ``"infeasible"`` /
    ``"infeasible_inaccurate"``.

    Raises
    ------
    icropt.errors.SolverError
        When the solver fails or reports any other status, naming the program and
        the cell range and what to try next.
    """
    import cvxpy as cp

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            prob.solve(solver=SOLVER)
    except cp.error.SolverError as exc:
        raise SolverError(
            f"{SOLVER} failed on the {program} certificate of cell range {cell_range}: "
            f"{one_line(exc)}; retry with certify=False (the exact optimum does not need it) "
            "and report the input"
        ) from exc
    status = str(prob.status)
    if status in ("infeasible", "infeasible_inaccurate"):
        return status
    if status not in ("optimal", "optimal_inaccurate") or prob.value is None:
        raise SolverError(
            f"{SOLVER} returned status {status!r} on the {program} certificate of cell "
            f"range {cell_range}; retry with certify=False (the exact optimum does not need "
            "it) and report the input"
        )
    return status


def _solve_unscaled(prob, program: str, sides, cell_range) -> tuple[float, str]:
    """Solve a windowed certificate program; its value in the range's own units.

    The programs work in units of the rectangle's sides ``(W, H)``: the LP's
    ``t`` in units of ``min(W, H)``, the geometric mean of the unit sides, the
    log of their product. Infeasible gives 0; any other non-optimal status
    raises :class:`SolverError` (:func:`solve_program`).
    """
    status = solve_program(prob, program, cell_range)
    if status.startswith("infeasible"):
        return 0.0, status
    v = float(prob.value)
    W, H = sides
    if program == "lp":
        return v * min(W, H), status
    if program == "geo_mean":
        return v * v * W * H, status
    return float(np.exp(v)) * W * H, status


def _solve_windowed(program: str, box, G, h, sides, cell_range) -> tuple[float, str]:
    if G.shape[0] > MAX_ROWS:  # cannot happen after presolve: only corner cells have two
        raise SolverError(
            f"the {program} certificate of cell range {cell_range} has {G.shape[0]} rows "
            "with two unknowns; retry with certify=False and report the input"
        )
    if program not in _WINDOWED:
        _WINDOWED[program] = _build_windowed(program)
    prob, params = _WINDOWED[program]
    lo, hi, Gp, hp = params[:4]
    lo.value, hi.value = box[0::2].copy(), box[1::2].copy()
    Gfull = np.zeros((MAX_ROWS, 4))
    hfull = np.ones(MAX_ROWS)  # padding rows read 1 >= 0
    Gfull[: G.shape[0]], hfull[: G.shape[0]] = G, h
    Gp.value, hp.value = Gfull, hfull
    W, H = sides
    m = min(W, H)
    if program == "lp":
        params[4].value, params[5].value = W / m, H / m
    return _solve_unscaled(prob, program, sides, cell_range)


def _width_rows(sp: ConfigurationSpace, cell_range, local, sides, z):
    """cvxpy constraints: every binding point of the rectangle within the width limit.

    Written afresh from the rings (not with the optimiser's width module): the
    four corners and the grid vertices on the sides, each ``|p - p'| <= W``,
    in the windowed variables ``z`` of :func:`_build_windowed`. Each is a
    rotated cone in the frame of one of its two edges (:func:`_cone_in_frame`):
    near tangency ``W - |p - p'|`` is a relative 1e-9 of ``W`` or less, and
    ``norm(p - p') <= W`` would leave it to the solver's rounding.
    """
    import cvxpy as cp

    a, b, c, d = (int(x) for x in cell_range)
    s0, t0, s1, t1 = (float(x) for x in local)
    Wx, Hy = (float(x) for x in sides)
    r1, r2 = sp.cells.ring1, sp.cells.ring2
    limit = float(sp.cells.max_width)
    unit = max(Wx, Hy)

    # a contact: its edge (start and end vertex, tangent, normal, length), its
    # offset along the edge and, when free, (unit step, z index)
    def contact(ring, k, off, free):
        e = k % ring.n
        edge = (ring.vertices[e], ring.vertices[(e + 1) % ring.n], ring.tangents[e],
                ring.normals[e], float(ring.edge_lengths[e]))  # fmt: skip
        return (*edge, off, free)

    def point1(col, off, var):
        return contact(r1, col, off, (Wx, var))

    def point2(row, off, var):
        return contact(r2, row, off, (Hy, var))

    def vertex1(col):
        return contact(r1, col, 0.0, None)

    def vertex2(row):
        return contact(r2, row, 0.0, None)

    def within(p, q):
        u, w, v = _cone_in_frame(p, q, limit)
        # u, w, v: (constant, [(coefficient, z index)]) in lengths; scaled to the unit
        expr = []
        for const, terms in (u, w, v):
            e = const / unit
            for coef, var in terms:
                e = e + (coef / unit) * z[var]
            expr.append(e)
        beta = max(w[0], 1e-300) / max(abs(v[0]), unit)
        ue, we, ve = expr
        return cp.SOC(beta * ue + we / beta, cp.hstack([beta * ue - we / beta, 2 * ve]))

    cons = []
    corners1 = {"x0": point1(a, s0, 0), "x1": point1(b, s1, 2)}
    corners2 = {"y0": point2(c, t0, 1), "y1": point2(d, t1, 3)}
    for p in corners1.values():
        for q in corners2.values():
            cons.append(within(p, q))
    for j in range(c + 1, d + 1):  # vertices on the left and right sides
        q = vertex2(j)
        cons += [within(corners1["x0"], q), within(corners1["x1"], q)]
    for i in range(a + 1, b + 1):  # vertices on the bottom and top sides
        p = vertex1(i)
        cons += [within(p, corners2["y0"]), within(p, corners2["y1"])]
    return cons


def _cone_in_frame(p, q, limit: float):
    """``|p - q| <= limit`` as ``u w >= v^2`` (``u, w >= 0``) in an edge's frame.

    ``p`` and ``q`` are contacts ``start + (offset + step z_k) tangent`` on
    their edges. With ``n`` the unit normal and ``m`` the tangent of the edge
    along which ``p - q`` moves least (at ``z = 0``), ``|p - q|^2 =
    (n.(p - q))^2 + (m.(p - q))^2``, ``u = limit - sigma n.(p - q)``,
    ``w = limit + sigma n.(p - q)`` and ``v = m.(p - q)``. ``n.(p - q)`` does
    not move along that edge; the other contact is measured from its edge's
    end nearer to it, so ``u``'s constant is ``limit`` minus that end's
    distance from the frame edge's line and a small term, and near tangency
    both come from the vertices in exact arithmetic
    (:func:`icropt.geometry.gap_to_line`, :func:`~icropt.geometry.sine_between`):
    ``limit - |p - q|`` would lose them to rounding. Returns ``u, w, v`` as
    ``(constant, [(coefficient, z index)])``.
    """
    from .geometry import gap_to_line, sine_between

    def position(c):  # the contact at z = 0
        start, _, t, _, _, off, _ = c
        return start + off * t

    d0 = position(p) - position(q)
    # the frame contact f (sign sf in p - q) and the other one o (sign so = -sf)
    f, o, sf = (p, q, 1.0) if abs(d0 @ p[2]) <= abs(d0 @ q[2]) else (q, p, -1.0)
    so = -sf
    (A, B, tf, n, _, of, ff), (O0, O1, to, _, lo, oo, fo) = f, o
    Ob, ob = (O1, lo) if oo > 0.5 * lo else (O0, 0.0)  # the other's nearer end
    cn = sf * (n @ (A - Ob))  # n.(p - q) with the other contact at Ob
    k = so * (n @ to)  # n.(p - q) per unit of the other's offset from Ob
    dn = cn + k * (oo - ob)
    sigma = 1.0 if dn >= 0 else -1.0
    base_gap = limit - sigma * cn
    if abs(base_gap) < 1e-6 * limit and sigma * cn > 0:  # near tangency
        base_gap = gap_to_line(limit, A, B, Ob)
        k = so * sine_between(A, B, O0, O1)
    n_terms, m_terms = [], []
    if fo is not None:
        step, var = fo
        n_terms.append((step * k, var))
        m_terms.append((so * step * (tf @ to), var))
    if ff is not None:
        step, var = ff
        m_terms.append((sf * step * (tf @ tf), var))
    u = (base_gap - sigma * k * (oo - ob), [(-sigma * c, var) for c, var in n_terms])
    w = (limit + sigma * dn, [(sigma * c, var) for c, var in n_terms])
    v = (tf @ (sf * A + so * Ob) + sf * of * (tf @ tf) + so * (oo - ob) * (tf @ to), m_terms)
    return u, w, v


def _solve_windowed_width(program, box, G, h, sides, cell_range, sp, local):
    """:func:`_solve_windowed` with the width limit's cones (built afresh each time)."""
    import cvxpy as cp

    z = cp.Variable(4)
    wdt, hgt = 1 + z[2] - z[0], 1 + z[3] - z[1]
    cons = [z >= box[0::2], z <= box[1::2]]
    if G.shape[0]:
        cons.append(G @ z + h >= 0)
    cons += _width_rows(sp, cell_range, local, sides, z)
    W, H = sides
    m = min(W, H)
    if program == "lp":
        t = cp.Variable()
        prob = cp.Problem(cp.Maximize(t), cons + [W / m * wdt >= t, H / m * hgt >= t])
    elif program == "geo_mean":
        prob = cp.Problem(cp.Maximize(cp.geo_mean(cp.hstack([wdt, hgt]))), cons)
    else:
        prob = cp.Problem(cp.Maximize(cp.log(wdt) + cp.log(hgt)), cons)
    return _solve_unscaled(prob, program, sides, cell_range)


def certify(
    sp: ConfigurationSpace,
    cell_range: tuple[int, int, int, int],
    value: float,
    criterion: str,
    local: np.ndarray,
) -> Certificate:
    """Cross-check a combinatorial optimum with the convex program(s) of its range.

    Parameters
    ----------
    sp : ConfigurationSpace
    cell_range : (a, b, c, d)
    value : float
        The combinatorial optimum of that range.
    criterion : {"area", "square"}
    local : (4,) ndarray
        The optimum's rectangle, its corners in their cells' local coordinates
        (:attr:`icropt.two_finger.optimum.Optimum.local`); the programs are centred on it
        and scaled by it (:func:`windowed_constraints`).

    Returns
    -------
    Certificate

    Raises
    ------
    icropt.errors.CertificateError
        When a program's value differs from ``value`` by more than
        :data:`~icropt.tolerances.CERTIFICATE_RTOL` (relative).
    icropt.errors.SolverError
        When Clarabel fails or reports anything but an optimal solution.

    Notes
    -----
    One program of four unknowns (two for the area): its rows come from the
    explicit pieces of the range, O(w h) for a range of w by h cells, and all
    but at most two become bounds. With a width limit, one second-order cone
    per corner and per grid vertex on the rectangle's sides is added.
    """
    t0 = time.perf_counter()
    programs = ("lp",) if criterion == "square" else ("geo_mean", "log")
    values = {"combinatorial": float(value)}
    gaps, status = {}, {}
    built = windowed_constraints(sp, cell_range, local)
    n_cons = 0
    if built is None:
        for prog in programs:
            values[prog], status[prog] = 0.0, "infeasible range"
    else:
        G, h, box, sides = built
        n_cons = int(G.shape[0])
        G, h, box = presolve(G, h, box)
        for prog in programs:
            if np.any(box[0::2] > box[1::2]):
                values[prog], status[prog] = 0.0, "infeasible range"
            elif sp.cells.max_width is not None:
                values[prog], status[prog] = _solve_windowed_width(
                    prog, box, G, h, sides, cell_range, sp, local
                )
            else:
                values[prog], status[prog] = _solve_windowed(prog, box, G, h, sides, cell_range)
    for prog in programs:
        gaps[prog] = float(abs(values[prog] - value) / max(abs(value), 1e-300))
    cert = Certificate(
        cell_range=tuple(int(x) for x in cell_range),
        values=values,
        gaps=gaps,
        status=status,
        solver=SOLVER,
        n_constraints=n_cons,
        solve_seconds=time.perf_counter() - t0,
    )
    if not certificate_ok(cert):
        worst = max(gaps, key=gaps.get)
        raise CertificateError(
            f"the {worst} certificate of cell range {cert.cell_range} gives "
            f"{values[worst]:.12g}, the exact optimiser {value:.12g} (relative gap "
            f"{gaps[worst]:.2g} > {CERTIFICATE_RTOL:g}); this is a bug: please report the "
            "input; certify=False returns the optimiser's answer unchecked"
        )
    return cert


def certificate_ok(cert: Certificate) -> bool:
    """Whether a certificate confirms its optimum.

    Parameters
    ----------
    cert : Certificate

    Returns
    -------
    bool
        True when every program's relative gap to the combinatorial value is at
        most :data:`icropt.tolerances.CERTIFICATE_RTOL`.
    """
    return cert.max_gap <= CERTIFICATE_RTOL
