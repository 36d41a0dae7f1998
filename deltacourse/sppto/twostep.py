"""The conventional method for comparison (thesis §6.3, Tables 6.2-6.3): plan a path, make it traversable, time it.

* :func:`fillet_polyline` -- round a polyline's corners with circular arcs (a sharp corner cannot be
  traversed: the speed must drop to zero there);
* :func:`two_step` -- plan in the plate's plane (exact shortest path or GA, ch. 4), round the corners,
  time the C² path optimally (ch. 5: :func:`~deltacourse.trajectory.time_optimal`, whose torques hold
  between the nodes too, or the phase-plane method); :class:`TwoStepSolution`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import array, count, instance, mapping, number, option, positive, work
from ..paths import CartesianPath
from ..planning import _as_obstacles, ga, is_collision_free, path_length, shortest_path
from ..planning.visibility import MIN_ARC_STEP
from ..robot import DeltaRobot
from ..trajectory import phase_plane, time_optimal
from ..trajectory.convex import MAX_CONVEX_NODES
from .common import _GA_TABLE_4_1, _check_endpoint, _finite_nonneg, _frozen, _point3

_SAFETY = 1e-6  # m: extra clearance of the two-step plans, so that a touching path stays outside after smoothing
_TIMINGS = {"time-optimal": time_optimal, "phase-plane": phase_plane}


def fillet_polyline(points, radius: float, step: float = math.radians(2.0)) -> np.ndarray:
    """Round every interior corner of a 2-D polyline with a circular arc of ``radius`` (G1 path).

    The arc is tangent to both segments; near short segments the radius shrinks so that the
    tangent points stay within half of each adjacent segment. The arc lies inside the bend, i.e. it
    cuts the corner (check collisions afterwards; :func:`two_step` does).

    Examples
    --------
    >>> p = fillet_polyline([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], 0.1)
    >>> bool(np.isclose(np.linalg.norm(np.diff(p, axis=0), axis=1).sum(), 2 - 0.2 + np.pi * 0.1 / 2, atol=1e-3))
    True
    """
    p = array(points, "points", (None, 2), 2, "points")
    r = _finite_nonneg(radius, "radius")
    step = number(step, "step", MIN_ARC_STEP, math.pi / 4)
    if r == 0 or len(p) == 2:
        return p.copy()
    out = [p[0]]
    for k in range(1, len(p) - 1):
        a, v, b = p[k - 1], p[k], p[k + 1]
        la, lb = np.linalg.norm(a - v), np.linalg.norm(b - v)
        if la < 1e-12 or lb < 1e-12:
            continue
        u1, u2 = (a - v) / la, (b - v) / lb
        cosang = float(np.clip(u1 @ u2, -1.0, 1.0))
        alpha = math.acos(cosang)  # interior angle between the two segments
        if alpha > math.pi - 1e-9:  # straight through
            out.append(v)
            continue
        t = r / math.tan(alpha / 2)
        t = min(t, 0.5 * la, 0.5 * lb)
        rr = t * math.tan(alpha / 2)
        bis = u1 + u2
        centre = v + bis / np.linalg.norm(bis) * rr / math.sin(alpha / 2)
        t1, t2 = v + t * u1, v + t * u2
        a1, a2 = math.atan2(*(t1 - centre)[::-1]), math.atan2(*(t2 - centre)[::-1])
        sweep = (a2 - a1 + math.pi) % (2 * math.pi) - math.pi
        m = max(2, int(math.ceil(abs(sweep) / step)))
        ang = a1 + sweep * np.linspace(0.0, 1.0, m + 1)
        out.extend(centre + rr * np.stack([np.cos(ang), np.sin(ang)], axis=1))
    out.append(p[-1])
    return np.array(out)


@dataclass(frozen=True, eq=False)
class TwoStepSolution:
    """Result of :func:`two_step`: a planned, made-traversable path and its time-optimal timing.

    Attributes
    ----------
    points : (m, 3) waypoints of the traversable path (densely sampled, at the start's height).
    path : CartesianPath through them.
    trajectory : Trajectory from :func:`deltacourse.trajectory.time_optimal` (or ``phase_plane``, see ``timing``).
    plan : PlanResult of the 2-D planner.
    length, total_time, cost : path length (m), time-optimal time (s), ``w_len length + w_time time``.
    planner : ``"shortest"`` or ``"ga"``.
    fillet : the corner radius used, m.
    collision_free : the sampled path keeps ``clearance`` from every obstacle.
    converged : True when every step succeeded.
    message : str
    solve_time : float, s.
    """

    points: np.ndarray = field(repr=False)
    path: Any = field(repr=False)
    trajectory: Any = field(repr=False)
    plan: Any = field(repr=False)
    length: float
    total_time: float
    cost: float
    planner: str
    fillet: float
    collision_free: bool
    converged: bool
    message: str
    solve_time: float
    obstacles: tuple = field(default=(), repr=False)
    clearance: float = 0.0
    weight_length: float = 1.0
    weight_time: float = 1.0

    @classmethod
    def no_path(cls, plan, fillet: float, solve_time: float, **setting) -> TwoStepSolution:
        """The result when the planner found no path: ``converged=False``, infinite length, time and cost."""
        inf = math.inf
        return cls(
            np.zeros((0, 3)),
            None,
            None,
            plan,
            inf,
            inf,
            inf,
            fillet=fillet,
            collision_free=False,
            converged=False,
            message=f"no path: {plan.message}",
            solve_time=solve_time,
            **setting,
        )


def two_step(
    robot: DeltaRobot,
    start,
    goal,
    obstacles,
    planner: str = "shortest",
    fillet: float = 0.005,
    n: int = 1000,
    clearance: float = 0.0,
    weight_length: float = 1.0,
    weight_time: float = 1.0,
    ga_options: Mapping | None = None,
    seed: int | None = 0,
    spacing: float = 0.001,
    timing: str = "time-optimal",
) -> TwoStepSolution:
    """The conventional method for comparison: plan a 2-D path, make it traversable, time it optimally.

    1. Plan in the plate's plane: ``planner="shortest"`` -- the exact shortest path, computed for the
       obstacles inflated by ``fillet`` (with circles first shrunk by ``fillet``, so they keep their
       size): every polygon corner the path wraps is rounded by an arc of radius ``fillet`` *around*
       it, which keeps the path collision-free; ``planner="ga"`` -- the genetic algorithm of ch. 4
       (Table 4.1's parameters unless ``ga_options``), its corners rounded by
       :func:`fillet_polyline` (the radius halved until the path is collision-free).
    2. The polyline at the start's height (``z`` interpolated to the goal's), resampled every
       ``spacing`` m, becomes a C² path (:meth:`deltacourse.paths.CartesianPath.from_waypoints`).
    3. Time-optimal timing with ``n`` intervals (the thesis used GA + DP, Tables 6.2-6.3):
       ``timing="time-optimal"`` -- :func:`deltacourse.trajectory.time_optimal`, the torques within
       1.001 tau_max between the nodes too; ``timing="phase-plane"`` --
       :func:`deltacourse.trajectory.phase_plane`, the limits at the nodes only (what the thesis' tables
       compare; the reproduction of them uses it).

    A path with a sharp corner cannot be traversed (the speed must drop to zero there), hence the
    fillet.

    Returns
    -------
    TwoStepSolution
        ``converged=False`` (with the reason) if the planner found no path.
    """
    t0 = time.perf_counter()
    instance(robot, "robot", DeltaRobot, "a DeltaRobot")
    s0, g0 = _point3(start, "start"), _point3(goal, "goal")
    obs = _as_obstacles(obstacles)
    c = _finite_nonneg(clearance, "clearance")
    r = _finite_nonneg(fillet, "fillet")
    _check_endpoint(robot, s0, "start", obs, c)
    _check_endpoint(robot, g0, "goal", obs, c)
    option(planner, "planner", ("shortest", "ga"))
    spacing = positive(spacing, "spacing")
    n = count(n, "n", 2, MAX_CONVEX_NODES, "a thousand intervals resolve the path")
    weight_length, weight_time = (_finite_nonneg(w, k) for k, w in (("weight_length", weight_length),
                                                                     ("weight_time", weight_time)))  # fmt: skip
    ga_options = mapping(ga_options, "ga_options")
    option(timing, "timing", tuple(_TIMINGS))
    bounds = tuple(tuple(b) for b in robot.workspace[:2])
    if planner == "shortest":
        plan, xy, used = _plan_shortest(s0, g0, obs, bounds, c, r)
    else:
        plan, xy, used = _plan_ga(s0, g0, obs, bounds, c, r, ga_options, seed)
    setting = dict(planner=planner, obstacles=obs, clearance=c, weight_length=weight_length, weight_time=weight_time)
    if xy is None:
        return TwoStepSolution.no_path(plan, r, time.perf_counter() - t0, **setting)
    work(
        path_length(xy) / spacing,
        "the number of waypoints, the path's length / spacing,",
        100_000,
        "take a larger spacing",
    )
    pts = _at_height(_densify(xy, spacing), s0[2], g0[2])
    path = CartesianPath.from_waypoints(pts, robot, name=f"two-step ({planner})")
    traj = _TIMINGS[timing](robot, path, n=n)
    dense = path.position(np.linspace(0.0, path.length, 4001))
    free = bool(is_collision_free(dense[:, :2], obs, clearance=max(c - 1e-6, 0.0)))
    cost = float(weight_length * path.length + weight_time * traj.total_time)
    message = "ok" if free else "the smoothed path touches an obstacle"
    if not traj.converged:
        message = f"the timing did not converge: {traj.message}"
    return TwoStepSolution(
        _frozen(pts),
        path,
        traj,
        plan,
        float(path.length),
        float(traj.total_time),
        cost,
        fillet=float(used),
        collision_free=free,
        converged=bool(traj.converged),
        message=message,
        solve_time=time.perf_counter() - t0,
        **setting,
    )


def _plan_shortest(s0, g0, obs: tuple, bounds, c: float, r: float) -> tuple:
    """Step 1, exact: the shortest path around the obstacles grown by the fillet radius ``r``.

    Circles are first shrunk by ``r`` (:meth:`~deltacourse.planning.Shape.shrunk_for_fillet`), so they keep
    their size; every corner the path wraps is then rounded by an arc of radius ``r`` around it.
    Returns ``(plan, xy or None, radius used)``.
    """
    shrunk = tuple(o.shrunk_for_fillet(r) for o in obs)
    plan = shortest_path(s0[:2], g0[:2], shrunk, bounds, clearance=c + r + _SAFETY)
    return plan, (plan.points if plan.converged else None), r


def _plan_ga(s0, g0, obs: tuple, bounds, c: float, r: float, ga_options: Mapping | None, seed) -> tuple:
    """Step 1, GA: a genetic-algorithm path, its corners rounded by :func:`fillet_polyline`, the radius
    halved until the rounded path is collision-free. Returns ``(plan, xy or None, radius used)``."""
    opts = {**_GA_TABLE_4_1, **(ga_options or {})}
    plan = ga(s0[:2], g0[:2], obs, bounds, seed=seed, clearance=c + _SAFETY, **opts)
    used = r
    if plan.converged:
        for _ in range(30):
            cand = fillet_polyline(plan.points, used)
            if is_collision_free(cand, obs, clearance=c):
                return plan, cand, used
            used /= 2
    return plan, None, used


def _at_height(xy: np.ndarray, z_start: float, z_goal: float) -> np.ndarray:
    """The planar path in 3-D: ``z`` interpolated from start to goal along the arc length."""
    w = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
    z = z_start + (w / w[-1]) * (z_goal - z_start)
    return np.column_stack([xy, z])


def _densify(xy: np.ndarray, spacing: float) -> np.ndarray:
    """Every vertex kept (the arcs stay resolved), segments longer than ``spacing`` split evenly."""
    out = [xy[0]]
    for a, b in zip(xy[:-1], xy[1:]):
        k = max(1, int(math.ceil(np.linalg.norm(b - a) / spacing)))
        w = np.linspace(0.0, 1.0, k + 1)[1:, None]
        out.extend(a + w * (b - a))
    return np.array(out)
