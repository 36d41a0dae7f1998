"""Checks of chapter 4, path planning: segment and rectangle, PRM edges, roulette wheel, distance,
and the steer and rewire steps of the tree planners.

The references are the package's obstacles (:meth:`Rectangle.intersects_segments
<deltacourse.planning.Rectangle.intersects_segments>`, ``segment_distance``), its roadmap
(``_roadmap_from_nodes``) and its trees (``planning.trees._steer``, ``planning.trees._rewire_mask``);
the roulette wheel, which the package's GA does not use (it selects by tournaments), has its own small
reference here.
"""

from __future__ import annotations

import numpy as np

from ..planning import WORKSPACE_XY, Rectangle, _roadmap_from_nodes, _sample_free
from ..planning.trees import _rewire_mask, _steer
from .runner import (
    CheckResult,
    _Case,
    _checked,
    _compare_arrays,
    _compare_bool,
    _fmt,
    _random_obstacles,
    _real_numbers,
    _run,
)

__all__ = [
    "check_segment_rectangle",
    "check_prm_edges",
    "check_roulette_selection",
    "check_min_distance",
    "check_steer",
    "check_rewire",
]


def _segment_cases(seed: int):
    rng = np.random.default_rng(seed)
    rect = ((0.25, 0.125), (0.5, 0.375))
    special = [  # (a, b, lower, upper): exact binary fractions, so "touching" is exact
        ((0.125, 0.25), (0.375, 0.5), *rect),  # through the upper-left corner only
        ((0.0, 0.375), (0.75, 0.375), *rect),  # along the top edge
        ((0.25, 0.0), (0.25, 0.25), *rect),  # along part of the left edge
        ((0.0, 0.25), (0.75, 0.25), *rect),  # straight through
        ((0.3125, 0.1875), (0.4375, 0.3125), *rect),  # entirely inside
        ((0.3125, 0.1875), (0.875, 0.875), *rect),  # from inside to outside
        ((0.0, 0.25), (0.25, 0.25), *rect),  # ends on the left edge
        ((0.0, 0.3125), (0.3125, 0.625), *rect),  # the bounding boxes overlap, the segment misses
        ((0.1875, 0.28125), (0.34375, 0.4375), *rect),  # cuts the corner, both ends outside
        ((-0.08, -0.08), (0.08, 0.08), (0.0, 0.0), (0.02, 0.02)),  # Example 1, the diagonal
        ((-0.08, -0.08), (0.0, 0.02), (0.0, 0.0), (0.02, 0.02)),  # ends at a corner of Example 1's square
    ]
    cases = list(special)
    for _ in range(8):
        lo = np.round(rng.uniform(-0.08, 0.05, 2), 4)
        hi = np.round(lo + rng.uniform(0.01, 0.06, 2), 4)
        for _ in range(40):
            a = np.round(rng.uniform(lo - 0.04, hi + 0.04), 4)
            b = np.round(rng.uniform(lo - 0.04, hi + 0.04), 4)
            cases.append((tuple(a.tolist()), tuple(b.tolist()), tuple(lo.tolist()), tuple(hi.tolist())))
    out = []
    for a, b, lo, hi in cases:
        r = Rectangle(lo, hi)
        hit = bool(r.intersects_segments([a], [b])[0])
        if hit:
            kind = "it passes through the interior"
        elif float(r.segment_distance([a], [b])[0]) == 0.0:
            kind = "it only touches the rectangle"
        else:
            kind = "it misses the rectangle"
        label = f"a = {_fmt(a)}, b = {_fmt(b)}, lower = {_fmt(lo)}, upper = {_fmt(hi)}"
        out.append(_Case((np.array(a), np.array(b), np.array(lo), np.array(hi)), label, hit, extra=kind))
    return out


@_checked
def check_segment_rectangle(segment_hits_rectangle, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``segment_hits_rectangle(a, b, lower, upper) -> bool``.

    True if the segment from ``a`` to ``b`` passes through the *interior* of the axis-aligned rectangle
    with corners ``lower``, ``upper``; False if it misses it or only touches it (through a corner, along
    an edge, ending on an edge). Hidden cases: 11 tricky segments and 320 random ones against 8 random
    rectangles; the answers must agree exactly.

    Examples
    --------
    >>> from deltacourse import planning as pl
    >>> def reference(a, b, lower, upper):
    ...     return bool(pl.Rectangle(lower, upper).intersects_segments([a], [b])[0])
    >>> print(check_segment_rectangle(reference))       # doctest: +ELLIPSIS
    Check passed: reference agrees with the reference on all 331 hidden cases ...
    >>> def ends_only(a, b, lower, upper):               # checks the end points, not the segment
    ...     return bool(pl.Rectangle(lower, upper).contains(np.array([a, b])).any())
    >>> print(check_segment_rectangle(ends_only))        # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: ... hidden cases are wrong. The first: for input a = (0, 0.25), b = (0.75, 0.25),
    lower = (0.25, 0.125), upper = (0.5, 0.375), expected True (it passes through the interior), got False.
    """

    def compare(got, case):
        return _compare_bool(got, case.expected, case.extra)

    return _run(
        segment_hits_rectangle,
        _segment_cases(seed),
        compare,
        what="11 tricky and 320 random segments against 8 rectangles; exact agreement",
        raise_on_failure=raise_on_failure,
        references=(Rectangle.intersects_segments,),
    )


def _edge_set(got, n: int) -> tuple[set | None, str | None]:
    """The student's edges as a set of sorted pairs (accepts pairs, an (m, 2) array or an n x n matrix)."""
    if got is None:
        return None, "got None (is a `return` missing?)"
    if hasattr(got, "tocoo") and getattr(got, "shape", None) == (n, n):  # a scipy.sparse matrix
        coo = got.tocoo()
        pairs = np.stack([coo.row[coo.data != 0], coo.col[coo.data != 0]], axis=1)
    else:
        try:
            arr = np.asarray(list(got) if isinstance(got, (set, frozenset)) else got)
        except Exception:  # noqa: BLE001
            return None, f"got {_fmt(got)}, which is not a list of index pairs"
        if arr.shape == (n, n):
            pairs = np.argwhere(arr)
        elif arr.size == 0:
            pairs = np.empty((0, 2), dtype=int)
        elif arr.ndim == 2 and arr.shape[1] == 2:
            pairs = arr
        else:
            return None, f"got an object of shape {arr.shape}; expected index pairs (i, j), shape (m, 2)"
    ints, why = _real_numbers(pairs)
    if ints is None:
        return None, f"got pairs that are not node indices ({why})"
    if ints.size and (np.any(ints != np.round(ints)) or ints.min() < 0 or ints.max() >= n):
        return None, f"got pairs with entries that are not node indices 0 ... {n - 1}"
    return {(int(min(i, j)), int(max(i, j))) for i, j in ints.astype(int) if i != j}, None


@_checked
def check_prm_edges(roadmap_edges, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``roadmap_edges(nodes, k, obstacles) -> edges``: the learning phase of the PRM.

    Node ``i`` is linked to its ``k`` nearest other nodes; a link ``(i, j)`` is an edge if either node
    is among the ``k`` nearest of the other and the segment between them is collision-free. The function
    may return index pairs (any order, duplicates allowed) or an ``n x n`` adjacency matrix. Hidden
    cases: 4 scenes of 30-50 random free nodes with 2-4 random rectangles and circles, ``k`` = 1-6.

    Examples
    --------
    >>> from deltacourse import planning as pl
    >>> from scipy.spatial import cKDTree
    >>> def edges(nodes, k, obstacles, check_collisions=True):
    ...     _, idx = cKDTree(nodes).query(nodes, k=k + 1)
    ...     pairs = {(min(i, j), max(i, j)) for i, row in enumerate(idx) for j in row[1:]}
    ...     pairs = np.array(sorted(pairs))
    ...     if not check_collisions:
    ...         return pairs
    ...     return pairs[pl.segments_collision_free(nodes[pairs[:, 0]], nodes[pairs[:, 1]], obstacles)]
    >>> print(check_prm_edges(edges))                     # doctest: +ELLIPSIS
    Check passed: edges agrees with the reference on all 4 hidden cases ...
    >>> print(check_prm_edges(lambda nodes, k, obstacles: edges(nodes, k, obstacles, False)))
    ... # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 3 of 4 hidden cases are wrong. The first: for input scene 2 (40 nodes, k = 3,
    obstacles [...]), expected 68 edges, got 74 (0 missing, 6 too many): (2, 33) should not be an edge:
    the link crosses Rectangle(...) (nodes[2] = ...).
    """
    rng = np.random.default_rng(seed + 4)
    bounds = np.asarray(WORKSPACE_XY, dtype=float)
    cases = []
    for scene, (n_nodes, k, n_obs) in enumerate(((30, 1, 2), (40, 3, 3), (50, 4, 4), (40, 6, 3)), start=1):
        obs = _random_obstacles(rng, n_obs)
        nodes = np.round(_sample_free(rng, n_nodes, tuple(obs), 0.0, bounds), 4)
        ok = np.ones(len(nodes), dtype=bool)
        for o in obs:
            ok &= ~o.contains(nodes)
        nodes = nodes[ok]
        rm = _roadmap_from_nodes(nodes, tuple(obs), bounds, k, 0.0)
        ref = {(int(i), int(j)) for i, j in np.array(rm.graph.nonzero()).T if i < j}
        label = f"scene {scene} ({len(nodes)} nodes, k = {k}, obstacles {_fmt(obs)})"
        cases.append(_Case((nodes, k, list(obs)), label, ref, extra=(nodes, k, obs)))

    def compare(got, case):
        nodes, k, obs = case.extra
        ref = case.expected
        edges, why = _edge_set(got, len(nodes))
        if edges is None:
            return f"expected {len(ref)} edges, {why}."
        if edges == ref:
            return None
        missing, extra = sorted(ref - edges), sorted(edges - ref)
        text = f"expected {len(ref)} edges, got {len(edges)} ({len(missing)} missing, {len(extra)} too many): "
        dist = np.linalg.norm(nodes[:, None] - nodes[None], axis=2)
        np.fill_diagonal(dist, np.inf)
        rank = np.argsort(np.argsort(dist, axis=1), axis=1)  # rank[i, j] = 0 for the nearest neighbour of i

        def where(i, j):
            return (
                f"(nodes[{i}] = {_fmt(nodes[i])}, nodes[{j}] = {_fmt(nodes[j])}; {j} is neighbour "
                f"no. {rank[i, j] + 1} of {i}, {i} is neighbour no. {rank[j, i] + 1} of {j})"
            )

        if missing:
            i, j = missing[0]
            text += (
                f"the edge ({i}, {j}) is missing: one node is among the {k} nearest of the other and the "
                f"link between them is collision-free {where(i, j)}."
            )
        else:
            i, j = extra[0]
            hits = [o for o in obs if o.intersects_segments(nodes[i][None], nodes[j][None])[0]]
            why = f"the link crosses {_fmt(hits[0])}" if hits else f"neither node is among the {k} nearest of the other"
            text += f"({i}, {j}) should not be an edge: {why} {where(i, j)}."
        return text

    return _run(
        roadmap_edges,
        cases,
        compare,
        what="4 scenes of random free nodes and obstacles with k = 1 to 6; the edge sets must be equal",
        raise_on_failure=raise_on_failure,
        references=(_roadmap_from_nodes,),
    )


def _wheel(lengths: np.ndarray) -> np.ndarray:
    """The right ends of the paths' slices of the wheel: cumulative shares of ``1 / length`` (0 for ``inf``)."""
    with np.errstate(divide="ignore"):
        w = np.where(np.isfinite(lengths), 1.0 / lengths, 0.0)
    return np.cumsum(w / w.sum())


def _roulette_reference(lengths: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The index of the slice that contains each ``u``: the first ``i`` with ``p_0 + ... + p_i > u``."""
    return np.minimum(np.searchsorted(_wheel(lengths), u, side="right"), len(lengths) - 1)


@_checked
def check_roulette_selection(roulette_wheel, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``roulette_wheel(lengths, u) -> indices``: roulette-wheel selection with given random numbers.

    Path ``i`` gets a slice of the wheel proportional to ``1 / lengths[i]`` (nothing for an infeasible
    path, ``length = inf``); for every ``u`` in ``[0, 1)`` the function returns the index whose slice
    contains ``u``: the first ``i`` with ``p_0 + ... + p_i > u``. Hidden cases: 7 populations of 1-20
    paths (some infeasible), 25 numbers ``u`` each; the indices must agree exactly.

    Examples
    --------
    >>> def wheel(lengths, u):
    ...     w = 1.0 / np.asarray(lengths)
    ...     return np.searchsorted(np.cumsum(w / w.sum()), u, side="right")
    >>> print(check_roulette_selection(wheel))               # doctest: +ELLIPSIS
    Check passed: wheel agrees with the reference on all 7 hidden cases ...
    >>> def longest_wins(lengths, u):                          # slices proportional to the length
    ...     w = np.where(np.isfinite(lengths), lengths, 0.0)
    ...     return np.searchsorted(np.cumsum(w / w.sum()), u, side="right")
    >>> print(check_roulette_selection(longest_wins))        # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: ... hidden cases are wrong. The first: for input lengths = [...], u = [...],
    at u[...] = ... expected index ... (its slice of the wheel is [..., ...)), got ...
    """
    rng = np.random.default_rng(seed + 5)
    cases = []
    populations = [np.array([0.25]), np.full(4, 0.3)]
    for size in (5, 8, 12, 15, 20):
        f = np.round(rng.uniform(0.22, 0.40, size), 4)
        f[rng.random(size) < 0.25] = np.inf
        f[rng.integers(size)] = round(float(rng.uniform(0.22, 0.40)), 4)  # at least one feasible
        populations.append(f)
    for f in populations:
        cum = _wheel(f)
        u = np.round(rng.uniform(0.0, 0.999, 25), 4)
        u = u[np.min(np.abs(u[:, None] - cum[None, :]), axis=1) > 1e-9]  # no u on a slice boundary
        cases.append(_Case((f, u), f"lengths = {_fmt(f)}, u = {_fmt(u)}", _roulette_reference(f, u), extra=cum))

    def compare(got, case):
        e, cum = case.expected, case.extra
        f, u = case.args
        if got is None:
            return f"expected the indices {_fmt(e)}, got None (is a `return` missing?)."
        a, why = _real_numbers(got)
        if a is None or a.size != e.size:
            return f"expected {len(e)} indices {_fmt(e)}, {why or f'got {_fmt(got)}'}."
        a = a.reshape(e.shape)
        bad = np.flatnonzero(a != e)
        if bad.size == 0:
            return None
        k = int(bad[0])
        lo = 0.0 if e[k] == 0 else cum[e[k] - 1]
        return (
            f"at u[{k}] = {_fmt(u[k])} expected index {e[k]} (its slice of the wheel is "
            f"[{_fmt(lo, 4)}, {_fmt(cum[e[k]], 4)})), got {_fmt(a[k])}; {bad.size} of {len(u)} indices differ."
        )

    return _run(
        roulette_wheel,
        cases,
        compare,
        what="7 populations with infeasible paths, 25 random numbers each; exact agreement",
        raise_on_failure=raise_on_failure,
        references=(_roulette_reference,),
    )


@_checked
def check_min_distance(min_distance, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``min_distance(path, obstacles) -> d``: the smallest distance (m) of a polyline to the obstacles.

    ``path`` is an ``(m, 2)`` array of nodes, ``obstacles`` a list of rectangles and circles; the result
    is 0 if the path meets an obstacle. Hidden cases: 12 random polylines of 2-6 nodes among 1-3 random
    obstacles. Tolerance 1e-9 m.

    Examples
    --------
    >>> def exact(path, obstacles):
    ...     return min(float(o.segment_distance(path[:-1], path[1:]).min()) for o in obstacles)
    >>> print(check_min_distance(exact))                # doctest: +ELLIPSIS
    Check passed: exact agrees with the reference on all 12 hidden cases ...
    >>> def nodes_only(path, obstacles):                  # the distance of the nodes alone
    ...     return min(float(o.distance(path).min()) for o in obstacles)
    >>> print(check_min_distance(nodes_only))           # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: ... hidden cases are wrong. The first: for input path = [...], obstacles = [...],
    expected d = ... m, got ... Hint: ...the closest point of a segment can lie between its nodes.
    """
    rng = np.random.default_rng(seed + 6)
    cases = []
    for _ in range(12):
        obs = _random_obstacles(rng, int(rng.integers(1, 4)), box=0.06)
        m = int(rng.integers(2, 7))
        path = np.round(rng.uniform(-0.1, 0.1, (m, 2)), 4)
        ref = min(float(o.segment_distance(path[:-1], path[1:]).min()) for o in obs)
        nodes = min(float(np.min(o.distance(path))) for o in obs)
        cases.append(_Case((path, list(obs)), f"path = {_fmt(path)}, obstacles = {_fmt(obs)}", ref, extra=nodes))

    def compare(got, case):
        return _compare_arrays(
            got,
            np.array(case.expected),
            name="d",
            unit="m",
            atol=1e-9,
            hints=(
                lambda a: (
                    "this is the smallest distance of the nodes; the closest point of a segment can lie "
                    "between its nodes."
                    if abs(a - case.extra) < 1e-9
                    else None
                ),
                lambda a: "a path that meets an obstacle has the distance 0, not a negative one." if a < 0 else None,
            ),
        )

    return _run(
        min_distance,
        cases,
        compare,
        what="12 random polylines among random rectangles and circles; tolerance 1e-9 m",
        raise_on_failure=raise_on_failure,
    )


def _steer_cases(seed: int) -> list[_Case]:
    special = [  # (node, sample, step): exact binary fractions
        ((0.0, 0.0), (0.375, 0.5), 0.125),  # far: a step of 0.125 along (0.6, 0.8)
        ((0.0, 0.0), (0.03125, 0.0), 0.0625),  # closer than the step: the sample itself
        ((0.25, -0.125), (0.25, -0.125), 0.0625),  # the sample is the node
        ((0.0, 0.0), (0.0375, 0.05), 0.0625),  # exactly one step away
        ((0.0625, 0.0625), (-0.0625, 0.0625), 0.03125),  # straight to the left
    ]
    rng = np.random.default_rng(seed + 7)
    cases = [tuple(np.array(v, dtype=float) for v in c[:2]) + (c[2],) for c in special]
    for _ in range(10):
        node = np.round(rng.uniform(-0.1, 0.1, 2), 4)
        sample = np.round(rng.uniform(-0.1, 0.1, 2), 4)
        step = round(float(rng.uniform(0.005, 0.08)), 4)
        cases.append((node, sample, step))
    out = []
    for node, sample, step in cases:
        label = f"x_near = {_fmt(node)}, x_rand = {_fmt(sample)}, step = {_fmt(step)}"
        out.append(_Case((node, sample, step), label, _steer(node, sample, step)))
    return out


@_checked
def check_steer(steer, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``steer(x_near, x_rand, step) -> x_new``: the steer step of RRT and RRT*.

    From the tree's node ``x_near`` towards the sample ``x_rand`` by at most ``step``: the sample itself
    if it is at most ``step`` away (also when it coincides with the node), otherwise the point at the
    distance ``step`` on the segment towards it. Hidden cases: 5 tricky and 10 random ones in the
    workspace box. Tolerance 1e-12 m.

    Examples
    --------
    >>> def steer(x_near, x_rand, step):
    ...     d = np.linalg.norm(x_rand - x_near)
    ...     return x_rand if d <= step else x_near + step * (x_rand - x_near) / d
    >>> print(check_steer(steer))                       # doctest: +ELLIPSIS
    Check passed: steer agrees with the reference on all 15 hidden cases ...
    >>> def full_step(x_near, x_rand, step):            # always a whole step
    ...     d = np.linalg.norm(x_rand - x_near)
    ...     return x_near + step * (x_rand - x_near) / d
    >>> print(check_steer(full_step))                   # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: ... hidden cases are wrong. The first: for input x_near = [0, 0], x_rand = [0.03125, 0],
    step = 0.0625, expected x_new = [0.03125, 0] m, got [0.0625, 0] ... Hint: the sample is closer than
    step: the new node is the sample itself ...
    """

    def compare(got, case):
        node, sample, step = case.args
        gap = float(np.linalg.norm(sample - node))

        def overshoots(a):
            if gap < step and abs(np.linalg.norm(a - node) - step) < 1e-9:
                return (
                    "the sample is closer than step: the new node is the sample itself (at most step, not always step)."
                )
            return None

        def jumps(a):
            if gap > step and np.allclose(a, sample, rtol=0, atol=1e-12):
                return "the sample is farther than step: go only step towards it, not all the way."
            return None

        def not_unit(a):
            if gap > step and np.allclose(a, node + step * (sample - node), rtol=0, atol=1e-12):
                return "the direction must be a unit vector: divide x_rand - x_near by its length."
            return None

        def coincident(a):
            if gap == 0.0 and not np.all(np.isfinite(a)):
                return "the sample can coincide with the node: return the node then (no division by zero)."
            return None

        def backwards(a):
            if gap > 0 and np.dot(a - node, sample - node) < 0:
                return "the new node lies on the far side of x_near: step towards the sample, not away from it."
            return None

        return _compare_arrays(
            got,
            case.expected,
            name="x_new",
            unit="m",
            atol=1e-12,
            hints=(coincident, overshoots, jumps, not_unit, backwards),
        )

    return _run(
        steer,
        _steer_cases(seed),
        compare,
        what="5 tricky and 10 random nodes, samples and steps; tolerance 1e-12 m",
        raise_on_failure=raise_on_failure,
        references=(_steer,),
    )


def _rewire_cases(seed: int) -> list[_Case]:
    special = [  # (cost_new, cost_near, dist_near, free): exact binary fractions, so ties are exact
        # a shorter route, a tie, a longer route that is cheaper than cost_new + dist_near only in one
        # of its terms, and one through a blocked segment: every typical mistake gets another mask
        (0.125, [0.25, 0.1875, 0.15, 0.1, 0.5], [0.0625, 0.0625, 0.0625, 0.03125, 0.0625], [True] * 4 + [False]),
        (0.25, [0.5, 0.375, 0.25, 0.75], [0.125, 0.125, 0.0625, 0.5], [True, False, True, True]),
        (0.0, [0.125, 0.0625], [0.125, 0.03125], [True, True]),  # the new node is the start
    ]
    rng = np.random.default_rng(seed + 8)
    cases = [(c, np.array(n), np.array(d), np.array(f)) for c, n, d, f in special]
    for _ in range(8):
        m = int(rng.integers(3, 13))
        cost_new = round(float(rng.uniform(0.05, 0.2)), 4)
        dist = np.round(rng.uniform(0.002, 0.04, m), 4)
        cost_near = np.round(cost_new + dist + rng.uniform(-0.03, 0.03, m), 4)
        free = rng.random(m) < 0.8
        cases.append((cost_new, cost_near, dist, free))
    out = []
    for c, n, d, f in cases:
        label = f"cost_new = {_fmt(c)}, cost_near = {_fmt(n)}, dist_near = {_fmt(d)}, free = {_fmt(f)}"
        out.append(_Case((c, n, d, f), label, _rewire_mask(c, n, d, f)))
    return out


def _as_mask(got, m: int) -> tuple[np.ndarray | None, str | None]:
    """The student's answer as a boolean mask of length ``m`` (or the reason it is none)."""
    if got is None:
        return None, "got None (is a `return` missing?)"
    try:
        a = np.asarray(got)
    except Exception:  # noqa: BLE001
        return None, f"got {_fmt(got)}, which is not an array"
    if a.dtype.kind != "b" or a.shape != (m,):
        return None, f"got {_fmt(got)}, which is not an array of {m} True / False values"
    return a, None


@_checked
def check_rewire(rewire, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``rewire(cost_new, cost_near, dist_near, free) -> mask``: the rewire step of RRT*.

    A new node, reached from the start by a route of length ``cost_new``, has neighbours with routes of
    lengths ``cost_near`` at distances ``dist_near``; ``free[j]`` says whether the segment to neighbour
    ``j`` is collision-free. The answer is a boolean array, True for every neighbour that the new node
    sees and whose route through it is strictly shorter than its own. Hidden cases: 3 tricky ones with
    exact ties and 8 random ones of 3-12 neighbours; the masks must agree exactly.

    Examples
    --------
    >>> def rewire(cost_new, cost_near, dist_near, free):
    ...     return free & (cost_new + dist_near < cost_near)
    >>> print(check_rewire(rewire))                     # doctest: +ELLIPSIS
    Check passed: rewire agrees with the reference on all 11 hidden cases ...
    >>> def no_edge(cost_new, cost_near, dist_near, free):      # forgets the edge to the neighbour
    ...     return free & (cost_new < cost_near)
    >>> print(check_rewire(no_edge))                    # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: ... hidden cases are wrong. The first: for input cost_new = 0.125, ..., expected the mask
    [True, False, False, False, False], got [True, True, True, False, False]: neighbour 1 ...
    should not be rewired. Hint: the route through the new node costs cost_new + dist_near, ...
    """

    def compare(got, case):
        c, n, d, f = case.args
        e = case.expected
        a, why = _as_mask(got, len(e))
        if a is None:
            return f"expected the mask {_fmt(e)}, {why}."
        if np.array_equal(a, e):
            return None
        j = int(np.flatnonzero(a != e)[0])
        text = (
            f"expected the mask {_fmt(e)}, got {_fmt(a)}: neighbour {j} (cost {_fmt(n[j])}, distance "
            f"{_fmt(d[j])}, free {bool(f[j])}) should {'' if e[j] else 'not '}be rewired."
        )
        hints = (
            (f & (c < n), "the route through the new node costs cost_new + dist_near, not cost_new alone."),
            (f & (d < n), "the route through the new node costs cost_new + dist_near, not dist_near alone."),
            (c + d < n, "a neighbour that the new node cannot see (free is False) cannot be rewired."),
            (f & (c + d <= n), "only a strictly shorter route is worth a rewire: on a tie, keep the old parent."),
            (f & (c + d > n), "rewire where the route through the new node is shorter, not longer."),
        )
        hint = next((h for mask, h in hints if np.array_equal(a, mask)), None)
        return text + (f" Hint: {hint}" if hint else "")

    return _run(
        rewire,
        _rewire_cases(seed),
        compare,
        what="3 tricky and 8 random neighbourhoods; exact agreement",
        raise_on_failure=raise_on_failure,
        references=(_rewire_mask,),
    )
