"""The phase-plane method (Bobrow; Shin and McKay; thesis §5.1): integrate the bounds of the path dynamics.

The fastest motion along a path accelerates as hard as the torques allow and brakes as hard as they
allow, switching between the two at the switching points. On a grid of ``n + 1`` nodes with a
constant pseudo-acceleration per interval every step is a small linear program in ``(x, u) =
(sdot_k², sddot_k)``, solved in closed form: :func:`_interval_lines` writes the limits at both ends
of every interval as lines, :func:`_largest_x` finds the largest feasible ``x``, and
:func:`_switching_curve` sweeps backward from the end and forward from the start.
"""

from __future__ import annotations

import numpy as np

from ..path_dynamics import PathDynamics, time_from_nodes
from ..robot import DeltaRobot
from .result import Trajectory, assemble_trajectory, grid_dynamics

__all__ = ["phase_plane"]

_OFF_LO = (-np.inf, 0.0)  # an inactive line u >= -inf
_OFF_HI = (np.inf, 0.0)  # an inactive line u <= +inf


def _interval_lines(a_up, a_low, b, xcap, h):
    """The torque limits at both ends of every interval, as lines in the ``(x, u)`` plane.

    On interval ``k`` the pseudo-acceleration ``u`` is constant, ``x = sdot_k²`` and
    ``y = sdot_{k+1}² = x + 2 h_k u``. At node ``k`` the limits read ``aL_i + b_i x <= u <= aU_i + b_i x``;
    at node ``k + 1`` they read the same with ``y`` for ``x``, i.e. ``(1 - 2 h b_i) u`` between two lines
    in ``x``. Every constraint is thus ``u >= alpha + beta x`` (a lower line) or ``u <= alpha + beta x``
    (an upper line). A zero-inertia joint caps ``x`` (node k) or ``y`` (node k + 1) directly.

    Returns ``lo`` (n, P, 2) and ``hi`` (n, Q, 2) arrays of ``(alpha, beta)``; inactive lines are
    ``(-inf, 0)`` resp. ``(inf, 0)``.
    """
    n = len(h)
    h2 = (2.0 * h)[:, None]
    lo = [np.stack([a_low[:-1], b[:-1]], axis=-1)]
    hi = [np.stack([a_up[:-1], b[:-1]], axis=-1)]
    bn = b[1:]
    d = 1.0 - h2 * bn
    d = np.where(np.abs(d) < 1e-12, 1e-12, d)
    from_lower = np.stack([a_low[1:] / d, bn / d], axis=-1)
    from_upper = np.stack([a_up[1:] / d, bn / d], axis=-1)
    pos = (d > 0)[..., None]
    lo.append(np.where(pos, from_lower, _OFF_LO))
    hi.append(np.where(pos, _OFF_HI, from_lower))
    hi.append(np.where(pos, from_upper, _OFF_HI))
    lo.append(np.where(pos, _OFF_LO, from_upper))
    # y >= 0 and the zero-inertia cap at node k + 1
    lo.append(np.stack([np.zeros(n), -1.0 / h2[:, 0]], axis=-1)[:, None, :])
    cap_line = np.stack([xcap[1:] / h2[:, 0], -1.0 / h2[:, 0]], axis=-1)
    hi.append(np.where(np.isfinite(xcap[1:])[:, None], cap_line, _OFF_HI)[:, None, :])
    return np.concatenate(lo, axis=1), np.concatenate(hi, axis=1)


def _largest_x(lo, hi):
    """Largest ``x >= 0`` for which some ``u`` lies above every lower and below every upper line.

    ``(x, u) = (0, 0)`` is feasible (the robot can stand still), so the feasible ``x`` form an interval
    ``[0, x*]``; ``x*`` is the first crossing of a lower line rising faster than an upper line.
    """
    ap, bp = lo[:, :, None, 0], lo[:, :, None, 1]
    aq, bq = hi[:, None, :, 0], hi[:, None, :, 1]
    ok = (bp > bq) & np.isfinite(ap) & np.isfinite(aq)
    with np.errstate(divide="ignore", invalid="ignore"):
        cross = np.where(ok, (aq - ap) / (bp - bq), np.inf)
    return cross.reshape(len(lo), -1).min(axis=1)


def _switching_curve(lo, hi, xcap, h):
    """The switching curve on the grid: one backward and one forward integration (§5.1.3).

    *Backward*: integrate the maximal deceleration from ``(ell, 0)``; where the curve runs into the VLC
    it is continued along the VLC, and it leaves the VLC again at the next switching point on its
    left, from which it is the backward deceleration curve of that switching point (Step 2 of the
    thesis). The result ``K`` is the highest ``x = sdot²`` at each node from which the robot can
    still stop at the end: the envelope of the backward curves of the end point and of every
    switching point. One step solves "largest ``x_k`` with a constant ``u`` that meets the limits at
    both ends and arrives at most at ``K_{k+1}``", in closed form (:func:`_largest_x`).

    *Forward*: integrate the maximal acceleration from ``(0, 0)``; where it meets ``K`` it follows
    that deceleration curve through the switching point, then accelerates again.

    Returns ``x`` at the nodes, the constant ``u`` of every interval and which intervals decelerate
    along a backward curve.
    """
    n = len(h)
    h2 = 2.0 * h
    static = np.minimum(_largest_x(lo, hi), xcap[:-1])
    # the line u <= (K - x) / (2h) against every lower line: x <= A K + B
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = lo[:, :, 1] + 1.0 / h2[:, None]
        ok = (denom > 0) & np.isfinite(lo[:, :, 0])
        A = np.where(ok, (1.0 / h2[:, None]) / denom, 0.0)
        B = np.where(ok, -lo[:, :, 0] / denom, np.inf)
    # the sweeps run in plain Python on one list of floats per interval and coefficient (few objects for
    # the garbage collector); an inactive line (-inf, 0) or (inf, 0) evaluates to -inf or inf and never binds
    A_l, B_l, st = A.tolist(), B.tolist(), static.tolist()
    K = [0.0] * (n + 1)
    for k in range(n - 1, -1, -1):
        kn = K[k + 1]
        K[k] = max(0.0, min(st[k], min([a * kn + bb for a, bb in zip(A_l[k], B_l[k])])))
    # forward integration, clipped to K
    lo_a, lo_b, hi_a, hi_b = (lines[:, :, i].tolist() for lines in (lo, hi) for i in (0, 1))
    h2_l = h2.tolist()
    x = [0.0] * (n + 1)
    u = [0.0] * n
    decel = [False] * n
    worst = 0.0
    for k in range(n):
        xk = x[k]
        u_torque = min([a + bb * xk for a, bb in zip(hi_a[k], hi_b[k])])
        u_back = (K[k + 1] - xk) / h2_l[k]
        u_low = max([a + bb * xk for a, bb in zip(lo_a[k], lo_b[k])])
        uk = min(u_torque, u_back)
        decel[k] = u_back <= u_torque
        if uk < u_low:  # only by rounding: x_k <= K_k guarantees a feasible step
            worst = max(worst, u_low - uk)
            uk = u_low
        y = min(max(xk + h2_l[k] * uk, 0.0), K[k + 1])
        u[k] = (y - xk) / h2_l[k]
        x[k + 1] = y
    return np.array(x), np.array(u), np.array(decel), np.array(K), worst


def sweep(pd: PathDynamics):
    """The phase plane's two sweeps on the grid of ``pd``: ``(x, u, decelerating, K, slack)``.

    ``x = sdot²`` at the nodes, the constant ``u = sddot`` of every interval (5.11), thesis (5.29), which intervals
    brake along a backward curve, the envelope ``K`` of the braking curves and the largest slack a step
    needed by rounding (see :func:`_switching_curve`). :func:`phase_plane` turns it into a Trajectory;
    :func:`~deltacourse.trajectory.time_optimal` starts from it.
    """
    h = np.diff(pd.s)
    lo, hi = _interval_lines(*pd.lines, pd.zero_inertia_cap, h)
    return _switching_curve(lo, hi, pd.zero_inertia_cap, h)


def phase_plane(robot: DeltaRobot, path, n: int = 50, tau_max=None, dynamics=None) -> Trajectory:
    """Time-optimal timing by the phase-plane method (Bobrow; Shin and McKay; thesis §5.1).

    In the phase plane ``(s, sdot)`` the fastest motion accelerates as hard as the torques allow,
    ``sddot = beta`` (5.10), thesis (5.18), and brakes as hard as they allow, ``sddot = alpha`` (5.10), switching
    between the two at switching points (course §5.2, thesis §5.1.3, Figs. 5.1-5.2): where a braking curve meets
    the velocity limit curve tangentially, at a corner of the VLC, or where a joint's inertia along the path ``mu_i(s)``
    changes sign (frequent on a Delta robot). The result is bang-bang: at every instant some actuator
    is at its torque limit.

    Discretization: ``n + 1`` equally spaced nodes; on each interval the pseudo-acceleration is
    constant (5.11), and a step is admissible when the torques (5.3) meet their limits at *both* ends
    of the interval -- the same discrete model as :func:`dp_path`, so that the two can be compared.
    The time follows from the nodes with (5.11). See :func:`_switching_curve` for how the backward
    curves from the end and from all switching points are integrated in one sweep.

    The forward sweep is greedy: at every node it keeps the largest admissible pseudo-velocity. With the
    limits at both ends of an interval, the grid's optimum can need a lower speed at a node next to a
    zero-inertia point, which the sweep cannot find; its time is then a little above that optimum (the
    gap vanishes as ``n`` grows). :func:`~deltacourse.trajectory.convex_topp` solves the same discrete
    model exactly.

    Parameters
    ----------
    robot : DeltaRobot
    path : CartesianPath or JointPath
    n : int
        Number of intervals, ``2 <= n <=`` :data:`~deltacourse.path_dynamics.MAX_NODES`.
    tau_max : float or array_like (3,), optional
        Symmetric torque limit (default: the robot's).
    dynamics : object, optional
        A model of the robot's dynamics with an ``inverse_dynamics`` method to plan with instead of
        Codourey's (e.g. ``deltacourse.physics.MultibodyModel(robot, "rods")``); see
        :class:`~deltacourse.path_dynamics.PathDynamics`.

    Returns
    -------
    Trajectory
        ``method = "phase-plane"``. ``info`` holds ``vlc`` (the VLC at the nodes, m/s), ``controllable``
        (the envelope of the braking curves, m/s), ``decelerating`` (per interval: braking along such a
        curve), ``switching_s`` and ``switching_kind`` (the switching points on the VLC and what
        caused them: ``"tangent"``, ``"zero-inertia"`` or ``"discontinuity"``), ``meeting_s`` (where an
        accelerating curve meets a braking curve) and ``zero_inertia_s`` (where some ``mu_i`` changes
        sign).

    Raises
    ------
    ValueError
        If the torque limits cannot hold the robot against gravity somewhere on the path, or the
        path cannot be traversed at all.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> traj = phase_plane(DeltaRobot(), path, n=20)
    >>> float(traj.sdot[0]), float(traj.sdot[-1])
    (0.0, 0.0)
    >>> phase_plane(DeltaRobot(tau_max=0.5), path)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: the torque limits cannot hold the robot on this path: at s = 0.0000 m joint 2 needs -0.709 N m ...
    """
    return _on_grid(grid_dynamics(robot, path, n, tau_max, "phase_plane", dynamics))


def _on_grid(pd: PathDynamics) -> Trajectory:
    """:func:`phase_plane` on the nodes of ``pd`` (a grid that :func:`.result.grid_dynamics` has checked)."""
    s, xmax = pd.s, pd.vlc_squared
    x, u, decel, K, worst = sweep(pd)
    still = (x[:-1] <= 0) & (x[1:] <= 0)  # an interval that starts and ends at rest takes forever
    if np.any(still):
        k = int(np.argmax(still))
        raise ValueError(
            "the path cannot be traversed: the robot would have to stand still "
            f"from s = {s[k]:.4f} m to {s[k + 1]:.4f} m"
        )
    stops = s[1:-1][x[1:-1] <= 0]  # nodes where the grid's limits leave no speed: brake to rest, start again
    sdot = np.sqrt(x)
    tau = pd.torques(sdot, np.concatenate([u, u[-1:]]))
    info = {
        "vlc": np.sqrt(xmax),
        "controllable": np.sqrt(K),
        "decelerating": decel,
        "tau_max": pd.tau_max,
        **_switching_points(pd, decel),
    }
    msg = f"{len(info['switching_s'])} switching point(s) on the velocity limit curve"
    if len(stops):
        msg += f"; the robot comes to rest at s = {', '.join(f'{v:.4f}' for v in stops)} m"
    if worst > 1e-9 * max(1.0, float(np.max(np.abs(u)))):
        msg += f" (rounding: a step needed {worst:.2e} m/s^2 of slack)"
    return assemble_trajectory("phase-plane", pd, sdot, info, t=time_from_nodes(s, sdot), tau=tau, message=msg, sddot=u)


def _switching_points(pd: PathDynamics, decel: np.ndarray) -> dict:
    """Where the phase-plane solution switches, and why (for ``info``).

    Braking along a backward curve turns into accelerating on the VLC (a switching point: a tangent,
    a zero-inertia point where some ``mu_i`` changes sign, or a discontinuity of the VLC); an
    accelerating curve meets a braking one (a meeting point).
    """
    s, m, n = pd.s, pd.mu, len(pd.s) - 1
    h = np.diff(s)
    vlc = pd.vlc
    change = np.flatnonzero(decel[1:] != decel[:-1]) + 1
    on_vlc = change[decel[change - 1]]
    meeting = change[~decel[change - 1]]
    sign_change = np.flatnonzero(np.any(np.sign(m[1:]) != np.sign(m[:-1]), axis=1))
    zero_s = []
    for k in sign_change:
        for i in np.flatnonzero(np.sign(m[k + 1]) != np.sign(m[k])):
            zero_s.append(s[k] + h[k] * m[k, i] / (m[k, i] - m[k + 1, i]))
    kinds = []
    for k in on_vlc:
        near = np.any(np.abs(sign_change - k) <= 1) if len(sign_change) else False
        lo_k, hi_k = max(k - 1, 0), min(k + 1, n)
        jump = abs(vlc[hi_k] - vlc[lo_k]) > 0.1 * vlc[k]
        kinds.append("zero-inertia" if near else ("discontinuity" if jump else "tangent"))
    return {
        "switching_s": s[on_vlc],
        "switching_kind": kinds,
        "meeting_s": s[meeting],
        "zero_inertia_s": np.array(sorted(zero_s)),
    }
