"""Initial guesses of SPPTO: the path, the torques, the time steps and the separating lines.

The thesis gives one torque for every joint and interval and one time step (Tables 6.1 and 6.4,
:data:`THESIS_GUESSES`, :func:`thesis_guesses`) but does not print its path guess. Here:

* :func:`initial_path` -- the default path: the straight line bent sideways by a sine bump;
* :func:`path_guesses` -- paths from the planners of ch. 4 (exact shortest path, GA), timed by the
  phase-plane method;
* :func:`resample_polyline` -- any polyline as ``n + 1`` nodes;
* :func:`_make_guess` -- what :func:`~deltacourse.sppto.sppto` starts from: nodes, torques and steps
  from its arguments (or a warm start), checked and clipped to the bounds;
* :func:`_init_lines` -- the separating lines that best fit the guess;
* :func:`_interpolate` -- a solution carried over to more intervals (for :func:`~deltacourse.sppto.refine`).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .._checks import array, count, instance, mapping, option, reals
from ..dmoc import discrete_inverse_dynamics
from ..paths import CartesianPath
from ..planning import _as_obstacles, ga, is_collision_free, shortest_path
from ..robot import DeltaRobot
from ..trajectory import phase_plane
from .common import _GA_TABLE_4_1, _distinct, _frozen, _point3
from .model import _torques_from_forces, cartesian_mechanics
from .problem import SPPTOGuess, SPPTOProblem, SPPTOSolution

#: The thesis' initial sets (torque on every joint and interval in N m, time step in s):
#: Example 1, Table 6.1, and Example 2, Table 6.4. Set 2 was the thesis' best in both.
THESIS_GUESSES: dict[int, tuple[tuple[float, float], ...]] = {
    1: ((20.0, 0.1), (20.0, 0.25), (20.0, 0.5), (30.0, 0.25), (25.0, 0.25)),
    2: ((10.0, 0.02), (15.0, 0.02), (10.0, 0.04), (15.0, 0.07), (30.0, 0.25)),
}

_N_ANGLES = 360  # candidate directions when initializing the separating lines


# ============================================================================ paths
def resample_polyline(points, n: int) -> np.ndarray:
    """``n + 1`` nodes on a polyline, equally spaced in arc length, keeping its vertices when possible.

    When the polyline has at most ``n`` pieces every vertex is kept (so a path that touches an
    obstacle's corner keeps the corner as a node) and the ``n`` intervals are shared among the
    pieces in proportion to their lengths; otherwise (e.g. arcs sampled finely) the nodes are equally
    spaced along the whole polyline.

    Parameters
    ----------
    points : array_like (m, d)
        Polyline vertices, ``m >= 2``.
    n : int
        Number of intervals wanted.

    Returns
    -------
    numpy.ndarray (n + 1, d)

    Examples
    --------
    >>> resample_polyline([[0.0, 0.0], [1.0, 0.0], [1.0, 3.0]], 4).tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [1.0, 2.0], [1.0, 3.0]]
    """
    p = array(points, "points", (None, None), 2, "points")
    n = count(n, "n", 1, 1_000_000, "a polyline that fine is a curve already")
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    keep = seg > 1e-12
    p = np.vstack([p[0], p[1:][keep]])
    seg = seg[keep]
    if len(seg) == 0:
        raise ValueError("the polyline has zero length")
    if len(seg) <= n:
        counts = np.ones(len(seg), dtype=int)
        for _ in range(n - len(seg)):  # give the next interval to the piece with the longest sub-intervals
            counts[np.argmax(seg / counts)] += 1
        out = [p[0]]
        for k, c in enumerate(counts):
            w = np.linspace(0.0, 1.0, c + 1)[1:, None]
            out.extend(p[k] + w * (p[k + 1] - p[k]))
        return np.array(out)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    st = np.linspace(0.0, s[-1], n + 1)
    return np.stack([np.interp(st, s, p[:, j]) for j in range(p.shape[1])], axis=1)


def initial_path(
    start, goal, obstacles, n: int = 10, side: str = "left", clearance: float = 0.0, margin: float = 0.002, bounds=None
) -> np.ndarray:
    """The default path guess: the straight line start -> goal bent around the obstacles by a sine bump.

    ``P(s) = start + s (goal - start) + A sin(pi s) nu`` at ``s = k / n``, with ``nu`` the horizontal
    unit normal of ``goal - start`` on the chosen side and the smallest amplitude ``A`` (1 mm steps)
    for which the polyline of the ``n + 1`` nodes clears every obstacle by ``clearance + margin``
    (``A = 0`` if the straight line is already free). The thesis prints no path guess (Figs. 6.3,
    6.6 only draw one); this is the course's documented choice.

    Parameters
    ----------
    start, goal : array_like (3,)
    obstacles : obstacles of :mod:`deltacourse.planning` (2-D, in the plate's plane)
    n : int
        Number of intervals.
    side : {"left", "right"}
        Side of the direction start -> goal the bump goes to.
    clearance, margin : float
        The polyline keeps ``clearance + margin`` from the obstacles.
    bounds : ((xmin, xmax), (ymin, ymax)), optional
        The nodes must stay inside (default: the D4-500's workspace box).

    Returns
    -------
    numpy.ndarray (n + 1, 3)

    Raises
    ------
    ValueError
        If no bump up to 0.3 m clears the obstacles.

    Examples
    --------
    >>> from deltacourse.planning import Rectangle
    >>> sq = Rectangle((0.0, 0.0), (0.02, 0.02))
    >>> p = initial_path([-0.08, -0.08, -0.34], [0.08, 0.08, -0.34], [sq], n=10)
    >>> p.shape, is_collision_free(p[:, :2], [sq], clearance=0.002), bool(p[5, 1] > p[5, 0])
    ((11, 3), True, True)
    """
    s0, g0 = _point3(start, "start"), _point3(goal, "goal")
    obs = _as_obstacles(obstacles)
    n = count(n, "n", 1, 1_000_000, "a polyline that fine is a curve already")
    option(side, "side", ("left", "right"))
    b = np.asarray(DeltaRobot().workspace[:2] if bounds is None else bounds, dtype=float)
    d = g0[:2] - s0[:2]
    dist = float(np.hypot(*d))
    nu = np.array([-d[1], d[0], 0.0]) / dist if dist > 0 else np.array([0.0, 1.0, 0.0])
    if side == "right":
        nu = -nu
    s = np.linspace(0.0, 1.0, n + 1)[:, None]
    line = s0 + s * (g0 - s0)
    bump = np.sin(np.pi * s)
    for amp in np.arange(0.0, 0.3001, 0.001):
        pts = line + amp * bump * nu
        inside = np.all((pts[:, :2] >= b[:, 0]) & (pts[:, :2] <= b[:, 1]))
        if inside and is_collision_free(pts[:, :2], obs, clearance=clearance + margin):
            return pts
    raise ValueError(f"no sine bump to the {side} of the straight line clears the obstacles; give path0")


def _as_guess_points(path0, start: np.ndarray, goal: np.ndarray, n: int) -> np.ndarray:
    """``path0`` as ``n + 1`` nodes from start to goal (a 2-D polyline gets ``z`` interpolated by arc length)."""
    p = reals(path0, "path0")
    if p.ndim != 2 or p.shape[1] not in (2, 3) or len(p) < 2:
        raise ValueError(f"path0 must be a polyline of shape (m, 2) or (m, 3), got shape {p.shape}")
    if p.shape[1] == 2:
        seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
        w = np.concatenate([[0.0], np.cumsum(seg)])
        w = w / w[-1] if w[-1] > 0 else np.linspace(0, 1, len(p))
        p = np.column_stack([p, start[2] + w * (goal[2] - start[2])])
    if len(p) != n + 1:
        p = resample_polyline(p, n)
    p = p.copy()
    p[0], p[-1] = start, goal
    return p


def _timing_guess(robot: DeltaRobot, points: np.ndarray) -> np.ndarray:
    """Time steps of the guess from a phase-plane timing of a spline through its nodes (h0=None)."""
    pts = _distinct(points)
    path = CartesianPath.from_waypoints(pts, robot)
    traj = phase_plane(robot, path, n=200)
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s_nodes = np.concatenate([[0.0], np.cumsum(seg)]) * path.length / max(seg.sum(), 1e-12)
    t_nodes = np.interp(s_nodes, traj.s, traj.t)
    h = np.diff(t_nodes)
    return np.maximum(h, 0.05 * max(float(np.mean(h)), 1e-6))


# ============================================================================ sets of guesses (multi-start)
def thesis_guesses(example: int) -> list[dict]:
    """The thesis' initial sets as guesses for :func:`multi_start`: Table 6.1 (``example=1``) or 6.4 (2).

    >>> [g["label"] for g in thesis_guesses(1)][:2]
    ['set 1 (20 N m, 0.1 s)', 'set 2 (20 N m, 0.25 s)']
    """
    option(example, "example", tuple(THESIS_GUESSES))
    return [
        {"tau0": t, "h0": h, "label": f"set {i + 1} ({t:g} N m, {h:g} s)"}
        for i, (t, h) in enumerate(THESIS_GUESSES[example])
    ]


def path_guesses(
    robot: DeltaRobot,
    start,
    goal,
    obstacles,
    clearance: float = 0.0,
    ga_seed: int | None = 0,
    ga_options: Mapping | None = None,
) -> list[dict]:
    """Better guesses: paths from the planners of ch. 4, timed by the phase-plane method.

    * ``"shortest path"`` -- the exact shortest path (:func:`deltacourse.planning.shortest_path`);
    * ``"GA path"`` -- a genetic-algorithm path (Table 4.1's parameters unless ``ga_options``);
    * ``"detour left"`` / ``"detour right"`` -- :func:`initial_path` on either side.

    Each guess has ``h0=None`` (time steps from a phase-plane timing of the guess) and ``tau0=None``
    (torques from the discrete inverse dynamics of that motion).
    """
    instance(robot, "robot", DeltaRobot, "a DeltaRobot")
    s0, g0 = _point3(start, "start"), _point3(goal, "goal")
    obs = _as_obstacles(obstacles)
    ga_options = mapping(ga_options, "ga_options")
    bounds = tuple(tuple(b) for b in robot.workspace[:2])
    out = []
    exact = shortest_path(s0[:2], g0[:2], obs, bounds, clearance=clearance)
    if exact.converged:
        out.append({"path0": exact.points, "tau0": None, "h0": None, "label": "shortest path"})
    opts = {**_GA_TABLE_4_1, **(ga_options or {})}
    gr = ga(s0[:2], g0[:2], obs, bounds, seed=ga_seed, clearance=clearance, **opts)
    if gr.converged:
        out.append({"path0": gr.points, "tau0": None, "h0": None, "label": "GA path"})
    for side in ("left", "right"):
        out.append({"side": side, "tau0": None, "h0": None, "label": f"detour {side}"})
    return out


# ============================================================================ the guess of one solve
def _make_guess(
    problem: SPPTOProblem, n: int, tau0=20.0, h0=0.25, path0=None, warm_start=None, side: str = "left", label: str = ""
) -> SPPTOGuess:
    """The initial guess of :func:`~deltacourse.sppto.sppto` (its arguments of the same names).

    Nodes from ``warm_start``, ``path0`` or :func:`initial_path` on ``side``; steps from ``h0`` (or
    the warm start, or a phase-plane timing when None), clipped to ``h_bounds`` and averaged with
    ``equal_steps``; torques from ``tau0`` (or the warm start, or the discrete inverse dynamics of
    the guessed motion when None), clipped to ``|tau| <= tau_max``.
    """
    if warm_start is not None:
        points, tau, h = _warm_start_parts(warm_start, problem, n)
        label = label or (_field(warm_start, "label") or "warm start")
    else:
        points, tau, h = _guess_points(problem, n, path0, side), tau0, h0
        label = label or _default_label(tau0, h0, path0, side)
    inside = problem.robot.in_workspace_box(points)
    if not np.all(inside):
        k = int(np.argmin(inside))
        raise ValueError(f"node {k} of the path guess {points[k].round(5).tolist()} lies outside the workspace box")
    h = _guess_steps(problem, points, h, n)
    tau = _guess_torques(problem.robot, points, tau, h, n)
    return SPPTOGuess(_frozen(points), _frozen(tau), _frozen(h), label, warm=warm_start is not None)


def _field(warm_start, key: str):
    """``warm_start[key]`` of a mapping, ``warm_start.key`` of a solution (None if absent)."""
    if isinstance(warm_start, Mapping):
        return warm_start.get(key)
    return getattr(warm_start, key, None)


def _warm_start_parts(warm_start, problem: SPPTOProblem, n: int) -> tuple:
    """Nodes (ends set to start and goal), torques and steps of a warm start (torques, steps may be None)."""
    pts = _field(warm_start, "points")
    if pts is None:
        raise ValueError("warm_start needs 'points'")
    pts = np.asarray(pts, dtype=float)
    if pts.shape != (n + 1, 3) or not np.all(np.isfinite(pts)):
        raise ValueError(f"warm_start points must be finite with shape ({n + 1}, 3), got {pts.shape}")
    pts = pts.copy()
    pts[0], pts[-1] = problem.start, problem.goal
    return pts, _field(warm_start, "tau"), _field(warm_start, "h")


def _guess_points(problem: SPPTOProblem, n: int, path0, side: str) -> np.ndarray:
    if path0 is None:
        return initial_path(
            problem.start,
            problem.goal,
            problem.obstacles,
            n,
            side=side,
            clearance=problem.clearance,
            bounds=problem.robot.workspace[:2],
        )
    return _as_guess_points(path0, problem.start, problem.goal, n)


def _default_label(tau0, h0, path0, side: str) -> str:
    t_txt = "fitted" if tau0 is None else (f"{float(tau0):g} N m" if np.ndim(tau0) == 0 else "given")
    h_txt = "phase-plane" if h0 is None else (f"{float(h0):g} s" if np.ndim(h0) == 0 else "given")
    return f"{'path0' if path0 is not None else 'detour ' + side}, tau {t_txt}, h {h_txt}"


def _guess_steps(problem: SPPTOProblem, points: np.ndarray, h0, n: int) -> np.ndarray:
    """``h0`` (None: a phase-plane timing of the nodes) as ``(n,)`` steps within ``h_bounds``."""
    h = _timing_guess(problem.robot, points) if h0 is None else reals(h0, "h0")
    h = np.full(n, float(h)) if h.ndim == 0 else h.ravel()
    if h.shape != (n,) or not (np.all(np.isfinite(h)) and np.all(h > 0)):
        raise ValueError(f"h0 must be positive and finite, a scalar or shape ({n},), got {np.shape(h)}")
    h = np.clip(h, *problem.h_bounds)
    return np.full(n, float(np.mean(h))) if problem.equal_steps else h


def _guess_torques(robot: DeltaRobot, points: np.ndarray, tau0, h: np.ndarray, n: int) -> np.ndarray:
    """``tau0`` (None: the discrete inverse dynamics of the guessed motion) as ``(n, 3)`` torques within the limits."""
    if tau0 is None:
        forces = discrete_inverse_dynamics(cartesian_mechanics(robot), points, h)
        tau0 = _torques_from_forces(robot, points, forces)
    tau = reals(tau0, "tau0")
    if tau.ndim == 0 or tau.shape == (3,):
        tau = np.broadcast_to(tau, (n, 3)).copy()
    if tau.shape != (n, 3) or not np.all(np.isfinite(tau)):
        raise ValueError(f"tau0 must be finite, a scalar, shape (3,) or ({n}, 3), got {np.shape(tau)}")
    tmax = float(robot.tau_max)
    return np.clip(tau, -tmax, tmax)


def _init_lines(points: np.ndarray, obstacles: tuple, clearance: float, avoid: str) -> tuple[np.ndarray, np.ndarray]:
    """Angles and offsets of the separating lines that best separate the guess from each obstacle.

    For each segment (``avoid="segments"``) or interior node (``"nodes"``) and each obstacle, of
    ``_N_ANGLES`` candidate normals the one with the largest gap between the guess and the obstacle's
    support line is taken. Returns ``(phi, d)``, each of shape ``(n_obstacles, n_lines)``.
    """
    if avoid == "none":
        return np.zeros((0, 0)), np.zeros((0, 0))
    ang = np.linspace(0.0, 2 * np.pi, _N_ANGLES, endpoint=False)
    A = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    proj = points[:, :2] @ A.T  # (n+1, angles)
    near = np.minimum(proj[:-1], proj[1:]) if avoid == "segments" else proj[1:-1]
    phis = np.zeros((len(obstacles), len(near)))
    bs = np.zeros_like(phis)
    for j, o in enumerate(obstacles):
        sup = o.support(A)  # (angles,)
        margin = near - sup[None, :]
        best = np.argmax(margin, axis=1)
        rows = np.arange(len(near))
        phis[j] = ang[best]
        nb, sb = near[rows, best], sup[best]
        # split the gap; with clearance the obstacle side stays at the support line
        bs[j] = np.where(nb - sb > clearance, (nb - clearance + sb) / 2, (nb + sb) / 2)
    return phis, bs


# ============================================================================ more intervals (continuation)
def _interpolate(solution: SPPTOSolution, n_new: int) -> dict:
    """Nodes, torques and steps of ``solution`` on ``n_new`` intervals (for warm starts)."""
    n = solution.n
    t_old = solution.t
    x_new = np.linspace(0.0, n, n_new + 1)  # fractional old node index of the new nodes
    idx = np.arange(n + 1)
    t_new = np.interp(x_new, idx, t_old)
    # nodes on the old polyline: the geometry (and its obstacle clearance) is kept exactly
    pts = np.stack([np.interp(x_new, idx, solution.points[:, j]) for j in range(3)], axis=1)
    mid = np.clip(np.floor((x_new[:-1] + x_new[1:]) / 2).astype(int), 0, n - 1)
    tau = solution.tau[mid]
    h = np.diff(t_new)
    return {"points": pts, "tau": tau, "h": h, "label": f"refined from n = {n}"}
