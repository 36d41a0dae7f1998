"""Dynamic programming in joint space (Singh and Leu, with the thesis' modification; §5.2.2, App. A.3.2).

One reference joint is the clock: its velocity at the nodes is the DP state and it moves with
constant acceleration between nodes (5.16), thesis (5.40)-(5.41); the other joints cover their steps in the same
time, either by (5.17) (``other_joints="thesis"``) or staying on the path. The reference is chosen
by the joint selection criterion (5.18), :func:`select_reference_joint`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .._checks import fraction, option
from ..dynamics import inverse_dynamics
from ..path_dynamics import _FEWER_NODES, MAX_NODES, PathDynamics, as_joint_path
from ..robot import DeltaRobot
from .dynprog import MAX_TRANSITIONS, _reachable_peak, bellman, grid_size, velocity_grid, velocity_ok
from .result import Trajectory, assemble_trajectory, check_count

__all__ = ["dp_joint", "select_reference_joint"]


def select_reference_joint(robot: DeltaRobot, path, n: int = 50) -> tuple[int, np.ndarray]:
    """The thesis' joint selection criterion (5.18), thesis (5.44) for Singh and Leu's dynamic programming.

    Among the non-stationary joints take the one with the smallest sum of absolute differences
    between successive joint angles at the ``n + 1`` nodes, ``Σ_k |q_i[k+1] - q_i[k]|`` -- provided
    the sums are comparable (the thesis' proviso: a joint whose sum is far below the others' moves so
    little that its velocity is a poor clock). A joint counts as stationary if it stands still (moves
    less than 1e-9 rad) over some interval while the robot moves.

    Parameters
    ----------
    robot : DeltaRobot
    path : CartesianPath or JointPath
    n : int
        Number of intervals.

    Returns
    -------
    (joint, sums)
        ``joint`` in 1..3; ``sums`` the three sums in rad (the thesis' Tables 5.1-5.2 list theirs
        without a unit).

    Raises
    ------
    ValueError
        If every joint is stationary somewhere.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> joint, sums = select_reference_joint(DeltaRobot(), path, n=50)
    >>> joint == int(np.argmin(sums)) + 1
    True
    """
    n = check_count(n, "n", 1, MAX_NODES, _FEWER_NODES)
    jp = as_joint_path(robot, path)
    return _criterion(jp.q(np.linspace(0.0, jp.length, n + 1)))


def _criterion(q: np.ndarray) -> tuple[int, np.ndarray]:
    """(5.18), thesis (5.44) on the joint angles ``q`` at the nodes: the reference joint (1-based) and the sums."""
    steps = np.abs(np.diff(q, axis=0))
    sums = steps.sum(axis=0)
    moving = ~np.any(steps < 1e-9, axis=0)
    if not np.any(moving):
        raise ValueError("every joint is stationary somewhere on the path; no reference joint qualifies")
    candidates = np.flatnonzero(moving)
    return int(candidates[np.argmin(sums[candidates])]) + 1, sums


def dp_joint(
    robot: DeltaRobot,
    path,
    n_s: int = 50,
    n_v: int = 50,
    reference: int | str | None = None,
    qdot_max=None,
    sdot_max: float | None = None,
    at_turning: str = "path",
    clock_tol: float = 0.05,
    tau_max=None,
    other_joints: str = "thesis",
) -> Trajectory:
    """Dynamic programming in joint space (Singh and Leu, with the thesis' modification; §5.2.2, Algorithm 5).

    One reference joint ``i`` is the clock. At the ``n_s + 1`` nodes its angles ``q_i[k]`` are known
    from the path and its velocity is the DP state; between two nodes it moves with constant
    acceleration (5.16), thesis (5.40), so a step takes (5.16)

        Δt_k = 2 (q_i[k+1] - q_i[k]) / (qdot_i[k] + qdot_i[k+1]).

    Every other joint must cover its own step in the same ``Δt_k``. Two ways to make it do so
    (``other_joints``):

    * ``"thesis"`` (default), the thesis' rule (5.17), its (5.42): every joint moves with constant acceleration in
      ``Δt_k``. It arrives at node ``k + 1`` with its velocity on the path, ``f_m' sdot_{k+1}``
      (``sdot = qdot_i / f_i'``), so it must leave node ``k`` with
      ``qdot_m[k] = 2 (q_m[k+1] - q_m[k]) / Δt_k - qdot_m[k+1]`` and accelerate by
      ``(qdot_m[k+1] - qdot_m[k]) / Δt_k`` (5.16). The torques (the thesis' (5.37)) follow from the inverse
      dynamics with these velocities and accelerations. In the first interval (5.17) would let the
      other joints leave the start with a velocity although the robot is at rest; there they stay
      on the path as with ``"path"``. Elsewhere ``qdot_m[k]`` is in general not the velocity
      ``f_m' sdot_k`` with which the joint arrived at node ``k`` from the interval before: the motion
      has small velocity jumps at the nodes (``info["velocity_jump"]``: the largest, as a fraction of
      the peak joint speed; they shrink like the grid spacing), which make the DP slightly optimistic.
    * ``"path"``: the other joints stay on the path. As long as ``q_i`` is monotone the path is a
      function of it, so their velocities follow from it, ``qdot_m = f_m' sdot``, and so do their
      accelerations, ``qddot = f'' sdot² + f' sddot`` with ``sddot = (qddot_i - f_i'' sdot²) / f_i'``.
      No jumps, but where ``f_i'`` changes quickly the constant ``qddot_i`` forces a poor profile of
      ``sdot`` (chapter 5: +6.4 % on the spiral at 50 x 50 against +2.9 % for ``"thesis"``).
    * ``"thesis-literal"``: (5.17) in every interval, the first one included, as the formula reads.
      The other joints then leave the start with a velocity although the robot is at rest: a
      relaxation that breaks the rest condition, offered only to study the thesis' numbers (with
      it the DP can come out below the phase-plane time on the same nodes). ``info["start_jump"]``
      is the largest velocity at the start, as a fraction of the peak joint speed.

    The thesis' modification: the torques of *all* joints are checked at both ends of the interval,
    and the velocities of all joints against ``qdot_max``. The cost is the time; Bellman's recursion
    (5.15) is vectorized over each stage's ``n_v x n_v`` transitions.

    The velocity grid of the reference joint at node ``k`` spans the range the path allows there,
    ``qdot_i = f_i'(s_k) sdot`` for ``n_v`` values of ``sdot`` in ``[0, sdot_max]`` (a grid uniform in
    ``qdot_i`` would leave almost no resolution where the joint nearly stands still).

    Where the reference joint turns round inside an interval (``f_i'`` changes sign) the path is no
    function of ``q_i`` and (5.16) is meaningless; where it nearly stands still,
    ``sddot = (qddot_i - f_i'' sdot²) / f_i'`` is so ill-conditioned that the grid hardly contains an
    admissible transition and the method crawls (times many times the optimum). The reference joint
    is no clock there -- the failure the joint selection criterion (5.18) is meant to avoid. Such an
    interval (turning round, or ``|f_i'| < clock_tol max |f_i'|`` at one of its ends) is handled as
    ``at_turning`` says: ``"path"`` (default) times it by the path parameter like :func:`dp_path`
    (constant ``sddot``, ``Δt = 2 Δs / (sdot_k + sdot_{k+1})``) and lists it in ``info["turning_s"]``;
    ``"reject"`` makes all its transitions inadmissible (the method then fails on any path on which
    the reference joint turns round, which on a Delta robot means most paths).

    Parameters
    ----------
    robot : DeltaRobot
    path : CartesianPath or JointPath
    n_s, n_v : int
        Intervals along the path and velocity values per node.
    reference : int, "all" or None
        The reference joint (1, 2, 3); None: :func:`select_reference_joint`; ``"all"``: solve with
        each joint and return the fastest (the times of all three in ``info["by_reference"]``).
    qdot_max : float or array_like (3,), optional
        Joint velocity limits in rad/s (the thesis' (5.35)); none by default.
    sdot_max : float, "vlc" or None
        Top of the pseudo-velocity range, as in :func:`dp_path`.
    at_turning : {"path", "reject"}
    clock_tol : float
        Below this fraction of its largest speed along the path the reference joint counts as
        standing still (``clock_tol=0`` only flags intervals where it turns round).
    tau_max : float or array_like (3,), optional
        Symmetric torque limit (default: the robot's).
    other_joints : {"thesis", "path", "thesis-literal"}
        How the other joints cover their steps, see above. The velocity jumps of ``"thesis"`` relax
        the problem, so its time is not bound to stay above the phase-plane time on the same nodes
        (the thesis' own Table 5.2 has its DP with joint 1 below its phase-plane method).

    Returns
    -------
    Trajectory
        ``method = "dp-joint"``, ``reference`` the joint used; ``t`` from the steps (5.16).
        ``info``: ``velocity_jump`` and ``velocity_jumps`` (``"thesis"`` only: the largest jump as a
        fraction of the peak joint speed, and every joint's jump at every node in rad/s),
        ``sums`` (criterion 5.44, rad), ``turning_s`` (centres of the intervals where the
        reference joint turns round or nearly stands still).

    Raises
    ------
    ValueError
        Bad arguments or no admissible motion on the grid (e.g. ``at_turning="reject"`` and the
        reference joint turns round).

    Examples
    --------
    >>> from deltacourse.trajectory import phase_plane
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> robot = DeltaRobot()
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> traj = dp_joint(robot, path, n_s=30, n_v=80, reference="all")
    >>> sorted(traj.info["by_reference"])
    [1, 2, 3]
    >>> bool(traj.total_time < 1.1 * phase_plane(robot, path, n=30).total_time)
    True

    (5.17) taken literally from the start lets the other joints leave the start moving:

    >>> literal = dp_joint(robot, path, n_s=30, n_v=80, reference=3, other_joints="thesis-literal")
    >>> bool(literal.info["start_jump"] > 0.01)
    True
    """
    n_s, n_v = grid_size(n_s, n_v, MAX_TRANSITIONS / 10)
    option(reference, "reference", (1, 2, 3, "all", None))
    option(at_turning, "at_turning", ("path", "reject"))
    option(other_joints, "other_joints", ("path", "thesis", "thesis-literal"))
    clock_tol = fraction(clock_tol, "clock_tol", high_open=True)
    jp = as_joint_path(robot, path)
    pd = PathDynamics.on_grid(robot, jp, n_s, tau_max)
    v = velocity_grid(sdot_max, pd.vlc, n_v, _reachable_peak(robot, jp, n_s, pd.tau_max))
    grid = _JointGrid(
        pd=pd,
        v=v,
        vel_ok=velocity_ok(pd.dq, v, qdot_max, "qdot_max"),
        other_joints=other_joints,
        clock_tol=float(clock_tol),
        at_turning=at_turning,
        qdot_max=None if qdot_max is None else np.broadcast_to(np.asarray(qdot_max, dtype=float), (3,)),
        quadratic=_quadratic_dynamics(robot, pd.q) if other_joints != "path" else None,
    )
    if reference == "all":
        return _fastest_reference(grid)
    if reference is None:
        reference = _criterion(pd.q)[0]
    return _dp_joint_one(int(reference), grid)


@dataclass(frozen=True, eq=False)
class _JointGrid:
    """What the runs of :func:`dp_joint` with the three reference joints share.

    ``pd`` the path dynamics at the nodes, ``v`` the grid of ``sdot``, ``vel_ok`` (nodes x n_v) where
    the path's joint velocities ``f' v`` respect ``qdot_max``, and ``quadratic`` the coefficients
    ``(M, K, G)`` of the inverse dynamics at the nodes (for the other joints by (5.17), thesis (5.42)).
    """

    pd: PathDynamics
    v: np.ndarray
    vel_ok: np.ndarray
    other_joints: str
    clock_tol: float
    at_turning: str
    qdot_max: np.ndarray | None
    quadratic: tuple | None

    @property
    def sums(self) -> np.ndarray:
        """The sums of criterion (5.18), thesis (5.44) on these nodes."""
        return np.abs(np.diff(self.pd.q, axis=0)).sum(axis=0)

    @property
    def limits(self) -> tuple[np.ndarray, np.ndarray]:
        """The torque limits with a little slack, shaped (3, 1, 1) to compare with a stage's torques."""
        slack = 1e-9 * self.pd.tau_max
        return (self.pd.tau_min - slack)[:, None, None], (self.pd.tau_max + slack)[:, None, None]


def _fastest_reference(grid: _JointGrid) -> Trajectory:
    """``reference="all"``: solve with each joint as the clock and return the fastest."""
    results, errors = {}, {}
    for i in (1, 2, 3):
        try:
            results[i] = _dp_joint_one(i, grid)
        except ValueError as err:
            errors[i] = str(err)
    if not results:
        raise ValueError("dp_joint found no admissible motion with any reference joint: " + "; ".join(errors.values()))
    best = min(results, key=lambda i: results[i].total_time)
    by_ref = {i: (results[i].total_time if i in results else None) for i in (1, 2, 3)}
    return replace(results[best], info=dict(results[best].info, by_reference=by_ref, by_reference_errors=errors))


def _no_clock(grid: _JointGrid, i: int) -> np.ndarray:
    """Intervals where joint ``i`` turns round or nearly stands still: it is no clock there."""
    fi, dqi = grid.pd.dq[:, i], np.diff(grid.pd.q[:, i])
    tiny = max(grid.clock_tol, 1e-12) * np.max(np.abs(fi))
    turning = (np.sign(fi[:-1]) != np.sign(fi[1:])) | (np.minimum(np.abs(fi[:-1]), np.abs(fi[1:])) <= tiny)
    return turning | (np.sign(dqi) != np.sign(fi[:-1]))


def _stage(grid: _JointGrid, i: int, turning: np.ndarray, k: int):
    """Interval ``k`` with reference joint ``i``: step times, admissibility and the torques at both ends.

    Returns ``(dt, ok, ta, tb)``: ``dt`` and ``ok`` are (n_v, n_v) over the transitions from
    ``v[a]`` at node ``k`` to ``v[b]`` at node ``k + 1``, ``ta`` and ``tb`` (3, n_v, n_v).
    """
    pd, v = grid.pd, grid.v
    s, q, dq, ddq, m, c, g = pd.s, pd.q, pd.dq, pd.ddq, pd.mu, pd.nu, pd.gamma
    ds, v2 = s[k + 1] - s[k], v**2
    lo, hi = grid.limits
    if turning[k]:  # timed by the path parameter, constant sddot
        with np.errstate(divide="ignore"):
            dt = 2 * ds / (v[:, None] + v[None, :])
        if grid.at_turning == "reject":
            dt = np.full((len(v), len(v)), np.inf)
        sdd_a = sdd_b = (v2[None, :] - v2[:, None]) / (2 * ds)
    else:
        dqi = q[k + 1, i] - q[k, i]
        qa, qb = dq[k, i] * v, dq[k + 1, i] * v  # the reference joint's velocities on the two grids
        with np.errstate(divide="ignore", invalid="ignore"):
            dt = 2 * dqi / (qa[:, None] + qb[None, :])  # (5.16)
        dt = np.where(np.isfinite(dt) & (dt > 0), dt, np.inf)
        qdd_i = (qb[None, :] ** 2 - qa[:, None] ** 2) / (2 * dqi)  # (5.16)
        literal = grid.other_joints == "thesis-literal"  # (5.17) from the start, breaking the rest condition
        if literal or (grid.other_joints == "thesis" and k > 0):  # from rest: the first interval stays on the path
            return _thesis_stage(grid, k, dt, lo, hi)
        # the path's acceleration that makes joint i accelerate so, at either end
        sdd_a = (qdd_i - ddq[k, i] * v2[:, None]) / dq[k, i]
        sdd_b = (qdd_i - ddq[k + 1, i] * v2[None, :]) / dq[k + 1, i]
    # tau = M qddot + C qdot + G with qddot = f'' sdot² + f' sddot, i.e. (5.3)
    ta = m[k][:, None, None] * sdd_a[None] + (c[k][:, None] * v2[None, :] + g[k][:, None])[:, :, None]
    tb = m[k + 1][:, None, None] * sdd_b[None] + (c[k + 1][:, None] * v2[None, :] + g[k + 1][:, None])[:, None, :]
    ok = np.isfinite(dt) & grid.vel_ok[k][:, None] & grid.vel_ok[k + 1][None, :]
    ok &= np.all((ta >= lo) & (ta <= hi) & (tb >= lo) & (tb <= hi), axis=0)
    return dt, ok, ta, tb


def _thesis_stage(grid: _JointGrid, k: int, dt: np.ndarray, lo, hi):
    """Interval ``k`` with every joint at constant acceleration, (5.16)-(5.17), thesis (5.40)-(5.42).

    Returns ``(dt, ok, ta, tb)`` like :func:`_stage`: ``ta``, ``tb`` are the torques (3, n_v, n_v)
    at both nodes from the inverse dynamics with the velocities of (5.17) and the accelerations.
    """
    q, dq, v = grid.pd.q, grid.pd.dq, grid.v
    M, K, G = grid.quadratic
    good = np.isfinite(dt)
    step = np.where(good, dt, 1.0)
    qb = dq[k + 1][None, :] * v[:, None]  # every joint's path velocity at node k+1, per b
    vk = 2 * (q[k + 1] - q[k])[None, None, :] / step[..., None] - qb[None, :, :]  # (5.17), (n_v, n_v, 3)
    acc = (qb[None, :, :] - vk) / step[..., None]
    ta = (
        np.einsum("lj,abj->lab", M[k], acc)
        + np.einsum("lij,abi,abj->lab", K[k], vk, vk, optimize=True)
        + G[k][:, None, None]
    )
    tb = (
        np.einsum("lj,abj->lab", M[k + 1], acc)
        + np.einsum("lij,bi,bj->lb", K[k + 1], qb, qb)[:, None, :]
        + G[k + 1][:, None, None]
    )
    ok = good & grid.vel_ok[k + 1][None, :]
    if grid.qdot_max is not None:
        ok &= np.all(np.abs(vk) <= grid.qdot_max * (1 + 1e-12), axis=2)
    ok &= np.all((ta >= lo) & (ta <= hi) & (tb >= lo) & (tb <= hi), axis=0)
    return np.where(good, dt, np.inf), ok, ta, tb


def _dp_joint_one(ref: int, grid: _JointGrid) -> Trajectory:
    """Singh and Leu's DP with reference joint ``ref`` (1-based): Bellman's recursion (5.15), thesis (5.43) and its
    result."""
    pd, v, i = grid.pd, grid.v, ref - 1
    s, n_s = pd.s, len(pd.s) - 1
    turning = _no_clock(grid, i)

    def stage_cost(k):
        dt, ok, _, _ = _stage(grid, i, turning, k)
        return np.where(ok, dt, np.inf)

    idx, cost = bellman(stage_cost, n_s, len(v))
    turning_s = s[:-1][turning] + 0.5 * np.diff(s)[turning]
    if idx is None:
        where = f"; it turns round near s = {np.round(turning_s, 3).tolist()} m" if turning.any() else ""
        raise ValueError(
            f"dp_joint found no admissible motion with reference joint {ref} on the {n_s + 1} x {len(v)} grid{where}"
        )
    sdot = v[idx]
    dts = np.empty(n_s)
    tau = np.empty((n_s + 1, 3))
    for k in range(n_s):
        dt, _, ta, tb = _stage(grid, i, turning, k)
        a, b = idx[k], idx[k + 1]
        dts[k] = dt[a, b]
        tau[k] = ta[:, a, b]
        tau[k + 1] = tb[:, a, b]  # overwritten by the next interval's own torque except at the end
    t = np.concatenate([[0.0], np.cumsum(dts)])
    info = {
        "cost": cost,
        "sums": grid.sums,
        "turning_s": turning_s,
        "at_turning": grid.at_turning,
        "grid": v,
        "vlc": pd.vlc,
        "sdot_max": float(v[-1]),
    }
    if grid.other_joints != "path":
        info.update(_velocity_jumps(grid, sdot, dts, turning))
    msg = (
        f"reference joint {ref}"
        + {
            "thesis": ", other joints by (5.42)",
            "path": "",
            "thesis-literal": ", other joints by (5.42) from the start",
        }[grid.other_joints]
    )
    if turning.any():
        verb = "timed by the path parameter" if grid.at_turning == "path" else "rejected"
        msg += f"; {int(turning.sum())} interval(s) where it turns round {verb}"
    return assemble_trajectory("dp-joint", pd, sdot, info, t=t, tau=tau, reference=ref, message=msg)


def _velocity_jumps(grid: _JointGrid, sdot: np.ndarray, dts: np.ndarray, turning: np.ndarray) -> dict:
    """(5.17), thesis (5.42): the velocities with which the joints leave node k, against those they arrived with."""
    q, dq, n_s = grid.pd.q, grid.pd.dq, len(dts)
    leave = 2 * np.diff(q, axis=0) / dts[:, None] - dq[1:] * sdot[1:, None]
    on_path = turning | (np.arange(n_s) == 0)
    jump = np.where(on_path[:, None], 0.0, np.abs(leave - dq[:-1] * sdot[:-1, None]))
    peak = max(float(np.max(np.abs(dq * sdot[:, None]))), 1e-300)
    out = {"velocity_jump": float(jump.max() / peak), "velocity_jumps": jump}
    if grid.other_joints == "thesis-literal":
        out["start_jump"] = 0.0 if turning[0] else float(np.max(np.abs(leave[0])) / peak)
    return out


def _quadratic_dynamics(robot: DeltaRobot, q: np.ndarray):
    """``tau = M qddot + qdot^T K qdot + G`` at every node: ``M`` (n, 3, 3), ``K`` (n, 3, 3, 3), ``G`` (n, 3).

    The inverse dynamics (3.5), thesis (A.13) is linear in ``qddot`` and exactly quadratic in ``qdot`` (``C qdot``
    with ``C`` linear in ``qdot``), so seven evaluations per node give its coefficients;
    ``tau_l = sum_j M_lj qddot_j + sum_ij K_lij qdot_i qdot_j + G_l`` (``K`` symmetric in ``i, j``).
    """
    n = len(q)
    z = np.zeros_like(q)
    G = inverse_dynamics(robot, q, z, z)
    eye = np.eye(3)
    M = np.stack([inverse_dynamics(robot, q, z, np.broadcast_to(eye[j], q.shape)) - G for j in range(3)], axis=2)
    quad = {}
    for i in range(3):
        for j in range(i, 3):
            a = np.broadcast_to(eye[i] + eye[j] if i != j else eye[i], q.shape)
            quad[i, j] = inverse_dynamics(robot, q, a, z) - G
    K = np.empty((n, 3, 3, 3))
    for i in range(3):
        K[:, :, i, i] = quad[i, i]
        for j in range(i + 1, 3):
            K[:, :, i, j] = K[:, :, j, i] = 0.5 * (quad[i, j] - quad[i, i] - quad[j, j])
    return M, K, G
