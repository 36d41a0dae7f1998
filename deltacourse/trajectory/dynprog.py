"""Dynamic programming over the path parameter (Shin and McKay; thesis §5.2.1, App. A.3.1).

The state is the pseudo-velocity at each node, on a grid of ``n_v`` values; a transition between
neighbouring nodes moves with constant pseudo-acceleration and is admissible when the torques meet
their limits at both ends. Bellman's recursion (5.15), thesis (5.31) runs backward from rest at the end.
:func:`bellman` and :func:`velocity_grid` are shared with :func:`~deltacourse.trajectory.dp_joint`.
"""

from __future__ import annotations

import numpy as np

from .._checks import fraction, function, limits, work
from ..path_dynamics import _FEWER_NODES, MAX_NODES, PathDynamics, as_joint_path
from ..robot import DeltaRobot
from .phaseplane import phase_plane
from .result import Trajectory, assemble_trajectory, check_count

__all__ = ["dp_path", "bellman", "velocity_grid", "velocity_ok", "MAX_TRANSITIONS"]

#: the most transitions ``n_s n_v²`` of :func:`dp_path` (some seconds); :func:`~deltacourse.trajectory.dp_joint`,
#: which solves more per transition, allows a tenth of them
MAX_TRANSITIONS = 100_000_000


def grid_size(n_s, n_v, limit: float) -> tuple[int, int]:
    """The checked sizes of a dynamic program: ``2 <= n_s <= MAX_NODES`` (on one interval a motion from rest to rest
    never moves), ``n_v >= 2``, ``n_s n_v² <= limit``."""
    n_s = check_count(n_s, "n_s", 2, MAX_NODES, _FEWER_NODES)
    n_v = check_count(n_v, "n_v", 2)
    work(
        n_s * float(n_v) ** 2,
        f"the number of transitions n_s x n_v x n_v = {n_s} x {n_v} x {n_v}",
        limit,
        "take fewer velocity values n_v (the time converges like the square of the grid's step, and the phase "
        "plane gives the grid's optimum of time on far more nodes)",
    )
    return n_s, n_v


def velocity_grid(sdot_max, vlc: np.ndarray, n_v: int, reachable=None) -> np.ndarray:
    """The pseudo-velocity grid ``[0, sdot_max]`` with ``n_v`` values.

    ``sdot_max=None``: the peak ``reachable()`` returns (+1 %); ``"vlc"``: the VLC's maximum (+1 %).
    """
    if sdot_max is None or (isinstance(sdot_max, str) and sdot_max == "vlc"):
        finite = vlc[np.isfinite(vlc)]
        top = float(np.max(finite)) if finite.size else np.inf
        if sdot_max is None and reachable is not None:
            top = min(top, reachable())
        if not np.isfinite(top):
            raise ValueError("the velocity limit curve is unbounded on the whole path; give sdot_max")
        sdot_max = 1.01 * top
    elif isinstance(sdot_max, str):
        raise ValueError(f"sdot_max must be a number, 'vlc' or None, got {sdot_max!r}")
    sdot_max = float(sdot_max)
    if not (np.isfinite(sdot_max) and sdot_max > 0):
        raise ValueError(f"sdot_max must be positive and finite, got {sdot_max!r}")
    return np.linspace(0.0, sdot_max, n_v)


def _reachable_peak(robot, jp, n, tmax):
    """The highest pseudo-velocity any admissible rest-to-rest motion reaches on the ``n``-interval grid.

    The time-optimal profile lies above every admissible one at every node (it is the upper edge of
    the set of states that can be reached from rest and still be braked to rest), so its peak bounds
    every DP grid usefully; the VLC's maximum can be far higher where the robot can never get that fast.
    """
    return lambda: float(np.max(phase_plane(robot, jp, n=n, tau_max=tmax).sdot))


def bellman(stage_cost, n_s: int, n_v: int):
    """Backward Bellman recursion (5.15), thesis (5.31) over the stages; ``stage_cost(k)`` is the (n_v, n_v) cost of
    going from velocity index a at node k to b at node k + 1 (``inf``: inadmissible). Rest at the end
    (index 0) and at the start. Returns the optimal index sequence or None."""
    function(stage_cost, "stage_cost", "stage_cost(k) -> (n_v, n_v) array")
    n_s, n_v = check_count(n_s, "n_s", 1, MAX_NODES), check_count(n_v, "n_v", 1)
    cost_to_go = np.full(n_v, np.inf)
    cost_to_go[0] = 0.0
    pointer = np.zeros((n_s, n_v), dtype=int)
    for k in range(n_s - 1, -1, -1):
        total = stage_cost(k) + cost_to_go[None, :]
        pointer[k] = np.argmin(total, axis=1)
        cost_to_go = total[np.arange(n_v), pointer[k]]
    if not np.isfinite(cost_to_go[0]):
        return None, np.inf
    idx = np.zeros(n_s + 1, dtype=int)
    for k in range(n_s):
        idx[k + 1] = pointer[k, idx[k]]
    return idx, float(cost_to_go[0])


def velocity_ok(dq: np.ndarray, v: np.ndarray, joint_velocity_max, name: str = "joint_velocity_max") -> np.ndarray:
    """(n_nodes, n_v) mask: joint velocities ``f' sdot`` within their limits (the argument called ``name``)."""
    if joint_velocity_max is None:
        return np.ones((len(dq), len(v)), dtype=bool)
    qd_max = limits(joint_velocity_max, name)
    return np.all(np.abs(dq[:, None, :] * v[None, :, None]) <= qd_max * (1 + 1e-12), axis=2)


def dp_path(
    robot: DeltaRobot,
    path,
    n_s: int = 50,
    n_v: int = 50,
    sdot_max: float | None = None,
    weight: float = 1.0,
    joint_velocity_max=None,
    tau_max=None,
) -> Trajectory:
    """Dynamic programming over the path parameter (Shin and McKay; thesis §5.2.1, Algorithm 4).

    The path is cut into ``n_s`` intervals (``n_s + 1`` nodes) and the pseudo-velocity into ``n_v``
    values ``0 = sdot[1] < ... < sdot[n_v] = sdot_max`` (the thesis' (5.28)). Between neighbouring nodes the
    pseudo-acceleration is constant, ``sddot_k = (sdot_{k+1}² - sdot_k²) / (2 Δs)`` (5.11), thesis (5.29), and the
    step takes ``Δt_k = 2 Δs / (sdot_k + sdot_{k+1})`` (5.11). A transition is admissible when the
    torques (5.3) meet their limits at both ends of the interval (and the joint velocities theirs, if
    given). The cost (5.14) is ``∫ (λ + (1 - λ) Σ_i u_i²) dt`` with ``u_i = tau_i / tau_max_i``
    (dimensionless torques; per interval ``Δt`` times ``λ`` plus ``(1 - λ)`` times the mean of
    ``Σ u²`` at the two ends). Bellman's recursion (5.15) runs backward from rest at the end and is
    vectorized over the ``n_v x n_v`` transitions of each stage.

    Rest at both ends: the first and the last interval start resp. end at ``sdot = 0`` (a step from
    rest to rest would take infinite time and is inadmissible).

    Parameters
    ----------
    robot : DeltaRobot
    path : CartesianPath or JointPath
    n_s : int
        Number of intervals along the path.
    n_v : int
        Number of pseudo-velocity values (including 0 and ``sdot_max``); ``n_s n_v²`` at most
        :data:`MAX_TRANSITIONS`.
    sdot_max : float, "vlc" or None
        Top of the velocity grid in m/s. None (default): the highest pseudo-velocity that an admissible
        motion from rest to rest reaches on these nodes (the peak of the phase-plane solution; no
        admissible profile exceeds it anywhere), +1 %. ``"vlc"``: the maximum of the VLC on the
        nodes, +1 % -- safe too, but much coarser where the VLC soars above anything reachable (on
        nearly straight stretches). The thesis' 5 m/s would cut off this model's optimum, which
        peaks at about 6 m/s on the examples.
    weight : float
        ``λ`` in (5.14): 1 time-optimal, 0 minimal effort.
    joint_velocity_max : float or array_like (3,), optional
        Limit of ``|qdot_i|`` in rad/s (the thesis' (5.23)); none by default.
    tau_max : float or array_like (3,), optional
        Symmetric torque limit (default: the robot's).

    Returns
    -------
    Trajectory
        ``method = "dp-path"``; ``info`` holds ``cost``, ``effort`` (``∫ Σ u² dt`` of the solution),
        ``grid`` (the velocity values), ``weight``, ``vlc`` (the VLC at the nodes).

    Raises
    ------
    ValueError
        Bad arguments, torque limits that cannot hold the robot, or no admissible sequence on the grid.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> robot = DeltaRobot()
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> fast = dp_path(robot, path, n_s=30, n_v=100)
    >>> best = phase_plane(robot, path, n=30)
    >>> bool(best.total_time <= fast.total_time < 1.05 * best.total_time)
    True
    >>> gentle = dp_path(robot, path, n_s=30, n_v=100, weight=0.2)
    >>> bool(gentle.info["effort"] < fast.info["effort"] and gentle.total_time > fast.total_time)
    True
    """
    n_s, n_v = grid_size(n_s, n_v, MAX_TRANSITIONS)
    weight = fraction(weight, "weight")
    jp = as_joint_path(robot, path)
    pd = PathDynamics.on_grid(robot, jp, n_s, tau_max)
    m, c, g, tmin, tmax, dq = pd.mu, pd.nu, pd.gamma, pd.tau_min, pd.tau_max, pd.dq
    vlc = pd.vlc
    v = velocity_grid(sdot_max, vlc, n_v, _reachable_peak(robot, jp, n_s, tmax))
    x = v**2
    ds = jp.length / n_s
    vel_ok = velocity_ok(dq, v, joint_velocity_max)
    slack = 1e-9 * tmax
    u = (x[None, :] - x[:, None]) / (2 * ds)  # (a, b): constant sddot from v[a] to v[b]
    with np.errstate(divide="ignore"):
        dt = 2 * ds / (v[:, None] + v[None, :])

    def torques(k):
        """Torques at both ends of interval k for every transition, two (3, n_v, n_v) arrays."""
        ta = m[k][:, None, None] * u[None] + (c[k][:, None] * x[None, :] + g[k][:, None])[:, :, None]
        tb = m[k + 1][:, None, None] * u[None] + (c[k + 1][:, None] * x[None, :] + g[k + 1][:, None])[:, None, :]
        return ta, tb

    def admissible(ta, tb, k):
        lo, hi = (tmin - slack)[:, None, None], (tmax + slack)[:, None, None]
        ok = np.all((ta >= lo) & (ta <= hi) & (tb >= lo) & (tb <= hi), axis=0)
        return ok & vel_ok[k][:, None] & vel_ok[k + 1][None, :] & np.isfinite(dt)

    def effort(ta, tb):
        ua = np.sum((ta / tmax[:, None, None]) ** 2, axis=0)
        ub = np.sum((tb / tmax[:, None, None]) ** 2, axis=0)
        return 0.5 * (ua + ub)

    def stage_cost(k):
        ta, tb = torques(k)
        per_time = weight if weight == 1.0 else weight + (1 - weight) * effort(ta, tb)
        return np.where(admissible(ta, tb, k), dt * per_time, np.inf)

    idx, cost = bellman(stage_cost, n_s, n_v)
    if idx is None:
        raise ValueError(
            f"dp_path found no admissible motion on the {n_s + 1} x {n_v} grid up to sdot_max = {v[-1]:.3f} m/s; "
            "refine the velocity grid (n_v) or the path grid (n_s)"
        )
    info = {"cost": cost, "grid": v, "weight": weight, "vlc": vlc, "sdot_max": float(v[-1])}
    return assemble_trajectory("dp-path", pd, v[idx], info)
