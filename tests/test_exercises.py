"""The exercise checks (deltacourse.exercises) and the exercise sections of notebooks 01-07.

For every check: the reference solution (as in the notebooks' solution cells) passes; plausible wrong
answers fail with a message that names the input and gives the expected and the returned value; a
function that raises is reported, not propagated; no message shows the reference's code. For every
notebook: at least three exercises and three checked ones, and every solution cell carries the skeleton
that the student edition puts in its place.
"""

from __future__ import annotations

import contextlib
import copy
import inspect
import io
import re
import time
from pathlib import Path

import nbformat
import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.spatial import cKDTree

import deltacourse as dc
from deltacourse import control as ctl
from deltacourse import dynamics as dyn
from deltacourse import exercises as ex
from deltacourse import path_dynamics as pdyn
from deltacourse import planning as pl
from deltacourse import sppto as sp
from deltacourse.kinematics import ik_symbolic
from deltacourse.trajectory import dynprog

PHI = np.deg2rad([0.0, 120.0, 240.0])
E = np.stack([np.cos(PHI), np.sin(PHI), np.zeros(3)], axis=1)


# ====================================================================== reference solutions
# (the same code as the solution cells of the notebooks)
def home_height(robot):
    gap = robot.ra - robot.rb + robot.la
    return -np.sqrt(robot.lb**2 - gap**2)


def lumped_masses(robot):
    tip = robot.m_elbow + 2 * robot.r * robot.mb
    ib = robot.im + robot.la**2 * (robot.ma / 3 + tip)
    m_nt = robot.mc + robot.payload + 6 * (1 - robot.r) * robot.mb
    m_arm = robot.ma + tip
    r_gb = robot.la * (robot.ma / 2 + tip) / m_arm
    return ib, m_nt, m_arm, r_gb


def axis_angle(robot, z):
    return brentq(lambda th: robot.fk([th, th, th])[2] - z, -0.5, 1.5, xtol=1e-13)


def _leg_roots(robot, p, leg, rotate=1.0):
    c, s = np.cos(rotate * PHI[leg]), np.sin(rotate * PHI[leg])
    x, y, z = p[0] * c + p[1] * s, -p[0] * s + p[1] * c, p[2]
    d = robot.ra - robot.rb - x
    a, b = 2 * robot.la * d, 2 * robot.la * z
    K = robot.lb**2 - robot.la**2 - d**2 - y**2 - z**2
    alpha, beta = np.arctan2(b, a), np.arccos(K / np.hypot(a, b))
    return np.array([alpha + beta, alpha - beta])


def ik(robot, p):
    theta = np.empty(3)
    for leg in range(3):
        roots = _leg_roots(robot, p, leg)
        theta[leg] = roots[np.argmax(np.cos(roots))]
    return theta


def _sphere_centres(robot, theta, rb=None):
    rb = robot.rb if rb is None else rb
    theta = np.asarray(theta, dtype=float)
    c = (robot.ra + robot.la * np.cos(theta) - rb)[:, None] * E
    c[:, 2] = -robot.la * np.sin(theta)
    return c


def _both_intersections(c, radius):
    A = 2 * (c[1:] - c[0])
    rhs = np.sum(c[1:] ** 2, axis=1) - np.sum(c[0] ** 2)
    n = np.cross(A[0], A[1])
    p0 = np.linalg.lstsq(A, rhs, rcond=None)[0]
    w = p0 - c[0]
    qa, qb, qc = n @ n, 2 * n @ w, w @ w - radius**2
    t = (-qb + np.array([1.0, -1.0]) * np.sqrt(qb**2 - 4 * qa * qc)) / (2 * qa)
    return p0 + t[:, None] * n


def fk(robot, theta):
    pts = _both_intersections(_sphere_centres(robot, theta), robot.lb)
    return pts[np.argmin(pts[:, 2])]


def jacobian(robot, theta):
    theta = np.asarray(theta, dtype=float)
    p = robot.fk(theta)
    elbows = (robot.ra + robot.la * np.cos(theta))[:, None] * E
    elbows[:, 2] = -robot.la * np.sin(theta)
    s = p + robot.rb * E - elbows
    b = (-robot.la * np.sin(theta))[:, None] * E
    b[:, 2] = -robot.la * np.cos(theta)
    return np.linalg.solve(s, np.diag(np.sum(s * b, axis=1)))


def gravity_torques(robot, theta):
    J = robot.jacobian(theta)
    return robot.m_nt * robot.g * J[2] - robot.g * robot.r_gb * robot.m_arm * np.cos(theta)


def mass_matrix(robot, theta):
    J = robot.jacobian(theta)
    return robot.ib * np.eye(3) + robot.m_nt * J.T @ J


def energies(robot, theta, dtheta):
    P = robot.fk(theta)
    Pdot = robot.jacobian(theta) @ dtheta
    T = 0.5 * robot.m_nt * Pdot @ Pdot + 0.5 * robot.ib * dtheta @ dtheta
    V = robot.m_nt * robot.g * P[2] - robot.m_arm * robot.g * robot.r_gb * np.sum(np.sin(theta))
    return T, V


def segment_hits_rectangle(a, b, lower, upper, tol=1e-12):
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    t0, t1 = 0.0, 1.0
    for i in range(2):
        for p, q in ((-d[i], a[i] - lower[i] - tol), (d[i], upper[i] - a[i] - tol)):
            if p == 0:
                if q < 0:
                    return False
            elif p < 0:
                t0 = max(t0, q / p)
            else:
                t1 = min(t1, q / p)
    return t0 < t1


def roadmap_edges(nodes, k, obstacles):
    _, idx = cKDTree(nodes).query(nodes, k=k + 1)
    pairs = np.array(sorted({(min(i, j), max(i, j)) for i, row in enumerate(idx) for j in row[1:]}))
    free = pl.segments_collision_free(nodes[pairs[:, 0]], nodes[pairs[:, 1]], obstacles)
    return pairs[free]


def roulette_wheel(lengths, u):
    lengths = np.asarray(lengths, dtype=float)
    w = np.where(np.isfinite(lengths), 1.0 / lengths, 0.0)
    return np.searchsorted(np.cumsum(w / w.sum()), u, side="right")


def min_distance(path, obstacles):
    path = np.asarray(path, dtype=float)
    return min(float(o.segment_distance(path[:-1], path[1:]).min()) for o in obstacles)


def steer(x_near, x_rand, step):
    d = np.linalg.norm(x_rand - x_near)
    if d <= step:
        return x_rand
    return x_near + step * (x_rand - x_near) / d


def rewire(cost_new, cost_near, dist_near, free):
    return free & (cost_new + dist_near < cost_near)


def vlc_point(m, c, g, tau_max):
    b = -c / m
    a_hi, a_lo = (tau_max - g) / m, (-tau_max - g) / m
    aU = np.where(m > 0, a_hi, a_lo)
    aL = np.where(m > 0, a_lo, a_hi)
    caps = [(aU[j] - aL[i]) / (b[i] - b[j]) for i in range(3) for j in range(3) if i != j and b[i] > b[j]]
    return np.sqrt(min(caps)) if caps else np.inf


def bellman_step(cost_next, stage):
    total = stage + cost_next[None, :]
    best_next = np.argmin(total, axis=1)
    return total[np.arange(len(cost_next)), best_next], best_next


def rest_to_rest(mass, distance, f_acc, f_brake):
    U, B = f_acc / mass, f_brake / mass
    s_switch = B * distance / (U + B)
    v_peak = np.sqrt(2 * U * s_switch)
    return v_peak / U + v_peak / B, s_switch, v_peak


def velocity_cap(dq, qdot_max):
    with np.errstate(divide="ignore"):
        return np.min(np.asarray(qdot_max) / np.abs(dq), axis=1)


def _forces_from(mass, q, h, u0):
    """The recursion of the DEL equations from a given first force."""
    v = np.diff(q) / h
    u = [u0]
    for k in range(1, len(h)):
        u.append((2 * mass * (v[k] - v[k - 1]) - h[k - 1] * u[-1]) / h[k])
    return np.array(u), mass * v[-1] + h[-1] * u[-1] / 2


def interval_forces(mass, q, h):
    return _forces_from(mass, q, h, 2 * mass * (q[1] - q[0]) / h[0] ** 2)


def interval_feasible(m, c, g, ds, tau_max, b):
    a = (b[1] - b[0]) / (2 * ds)
    tau = m * a + c * np.array(b)[:, None] + g
    return bool(min(b) >= 0 and np.all(np.abs(tau) <= tau_max))


def generalized_force(robot, p, tau):
    J = robot.jacobian(robot.ik(p))
    return np.linalg.solve(J.T, tau)


def unknown_count(n, n_obstacles):
    unknowns = 3 * (n - 1) + 3 * n + n + 2 * n * n_obstacles
    equalities = 3 * (n + 1)
    line_inequalities = n_obstacles * n * (2 + 4)
    return unknowns, equalities, line_inequalities


def separates(a, b, segment, obstacle, clearance):
    a = np.asarray(a, dtype=float)
    near = np.min(np.asarray(segment, dtype=float) @ a) - b
    if isinstance(obstacle, pl.Circle):
        far = a @ np.asarray(obstacle.center) + obstacle.radius - b
    else:
        far = np.max(obstacle.corners @ a) - b
    return bool(near >= clearance and far <= 0)


def path_cost(points, h, weight_length=1.0, weight_time=1.0):
    points = np.asarray(points, dtype=float)
    n = len(points) - 1
    length = np.linalg.norm(np.diff(points, axis=0), axis=1).sum()
    total_time = n * h if np.ndim(h) == 0 else np.sum(h)
    return weight_length * length + weight_time * total_time


def computed_torque(M, h, ref, theta, dtheta, kp, kd):
    theta_ref, dtheta_ref, ddtheta_ref = ref
    e, edot = theta - theta_ref, dtheta - dtheta_ref
    return M @ (ddtheta_ref - kd @ edot - kp @ e) + h


def gains(omega_n, zeta):
    return omega_n**2, 2 * zeta * omega_n


def saturation_share(t, tau, tau_max):
    over = np.any(np.abs(tau[:-1]) > tau_max, axis=1)
    return np.sum(np.diff(t)[over]) / (t[-1] - t[0])


REFERENCE = {
    ex.check_home_height: home_height,
    ex.check_lumped_masses: lumped_masses,
    ex.check_axis_angle: axis_angle,
    ex.check_ik: ik,
    ex.check_fk: fk,
    ex.check_jacobian: jacobian,
    ex.check_gravity_vector: gravity_torques,
    ex.check_mass_matrix: mass_matrix,
    ex.check_energies: energies,
    ex.check_segment_rectangle: segment_hits_rectangle,
    ex.check_prm_edges: roadmap_edges,
    ex.check_roulette_selection: roulette_wheel,
    ex.check_min_distance: min_distance,
    ex.check_steer: steer,
    ex.check_rewire: rewire,
    ex.check_vlc_point: vlc_point,
    ex.check_bellman_step: bellman_step,
    ex.check_double_integrator: rest_to_rest,
    ex.check_joint_velocity_cap: velocity_cap,
    ex.check_interval_forces: interval_forces,
    ex.check_interval_feasible_set: interval_feasible,
    ex.check_generalized_force: generalized_force,
    ex.check_unknown_count: unknown_count,
    ex.check_separating_line: separates,
    ex.check_path_cost: path_cost,
    ex.check_computed_torque: computed_torque,
    ex.check_gains: gains,
    ex.check_saturation_share: saturation_share,
}

#: the package's own implementations pass too (they are what the checks compare with)
PACKAGE = {
    ex.check_home_height: lambda robot: robot.home_z,
    ex.check_lumped_masses: lambda robot: (robot.ib, robot.m_nt, robot.m_arm, robot.r_gb),
    ex.check_axis_angle: lambda robot, z: robot.ik([0.0, 0.0, z])[0],
    ex.check_ik: lambda robot, p: robot.ik(p),
    ex.check_fk: lambda robot, theta: robot.fk(theta),
    ex.check_jacobian: lambda robot, theta: robot.jacobian(theta),
    ex.check_gravity_vector: dyn.gravity_vector,
    ex.check_mass_matrix: dyn.mass_matrix,
    ex.check_energies: dyn.energies,
    ex.check_segment_rectangle: lambda a, b, lo, hi: bool(pl.Rectangle(lo, hi).intersects_segments([a], [b])[0]),
    ex.check_min_distance: lambda path, obs: float(min(o.segment_distance(path[:-1], path[1:]).min() for o in obs)),
    ex.check_steer: pl.trees._steer,
    ex.check_rewire: pl.trees._rewire_mask,
    ex.check_generalized_force: lambda robot, p, tau: sp.generalized_force(robot, p, p, tau),
    ex.check_interval_forces: lambda m, q, h: _package_interval_forces(m, q, h),
    ex.check_gains: ctl.gains,
    ex.check_saturation_share: ctl.saturation_share,
}


def _package_interval_forces(mass, q, h):
    """The package's DMOC residuals: solve the first n conditions for u, report the last one's residual."""
    from deltacourse import dmoc

    carriage = dmoc.discretize(lambda qq, vv: 0.5 * mass * vv[0] ** 2, 1)
    n = len(h)
    zero = dmoc.del_residuals(carriage, q[:, None], np.zeros((n, 1)), h)[:, 0]
    # every residual is linear in u: row k holds (h_{k-1} u_{k-1} + h_k u_k) / 2
    A = np.zeros((n + 1, n))
    for k in range(n):
        unit = np.zeros((n, 1))
        unit[k] = 1.0
        A[:, k] = dmoc.del_residuals(carriage, q[:, None], unit, h)[:, 0] - zero
    u = np.linalg.solve(A[:n], -zero[:n])
    return u, float(zero[n] + A[n] @ u)


# ====================================================================== plausible wrong answers
def _other_root_ik(robot, p):
    out = np.empty(3)
    for leg in range(3):
        roots = _leg_roots(robot, p, leg)
        out[leg] = roots[np.argmin(np.cos(roots))]
    return out


def _no_rotation_ik(robot, p):
    out = np.empty(3)
    for leg in range(3):
        roots = _leg_roots(robot, p, 0)
        out[leg] = roots[np.argmax(np.cos(roots))]
    return out


def _mirrored_ik(robot, p):
    out = np.empty(3)
    for leg in range(3):
        roots = _leg_roots(robot, p, leg, rotate=-1.0)
        out[leg] = roots[np.argmax(np.cos(roots))]
    return out


def _axis_other_root(robot, z):
    roots = _leg_roots(robot, [0.0, 0.0, z], 0)
    return roots[np.argmin(np.cos(roots))]


def _axis_no_rb(robot, z):
    return brentq(lambda th: _upper_or_lower_fk(robot, [th] * 3, rb=0.0)[2] - z, -0.5, 1.5)


def _upper_or_lower_fk(robot, theta, rb=None, upper=False):
    pts = _both_intersections(_sphere_centres(robot, theta, rb), robot.lb)
    return pts[np.argmax(pts[:, 2])] if upper else pts[np.argmin(pts[:, 2])]


def _forward_difference_jacobian(robot, theta, h=1e-3):
    p0 = robot.fk(theta)
    return np.stack([(robot.fk(theta + h * np.eye(3)[k]) - p0) / h for k in range(3)], axis=1)


def _edges_without_collisions(nodes, k, obstacles):
    _, idx = cKDTree(nodes).query(nodes, k=k + 1)
    return np.array(sorted({(min(i, j), max(i, j)) for i, row in enumerate(idx) for j in row[1:]}))


def _edges_off_by_one(nodes, k, obstacles):  # the query's first hit is the node itself
    _, idx = cKDTree(nodes).query(nodes, k=k)
    idx = idx.reshape(len(nodes), -1)
    pairs = {(min(i, j), max(i, j)) for i, row in enumerate(idx) for j in row if i != j}
    if not pairs:
        return []
    pairs = np.array(sorted(pairs))
    return pairs[pl.segments_collision_free(nodes[pairs[:, 0]], nodes[pairs[:, 1]], obstacles)]


def _edges_mutual(nodes, k, obstacles):  # only links that both nodes choose
    _, idx = cKDTree(nodes).query(nodes, k=k + 1)
    near = [set(row[1:].tolist()) for row in idx]
    pairs = np.array(sorted({(i, j) for i in range(len(nodes)) for j in near[i] if i < j and i in near[j]}))
    return pairs[pl.segments_collision_free(nodes[pairs[:, 0]], nodes[pairs[:, 1]], obstacles)]


def _steer_not_unit(x_near, x_rand, step):  # a step of step * |x_rand - x_near|
    return x_rand if np.linalg.norm(x_rand - x_near) <= step else x_near + step * (x_rand - x_near)


def _steer_backwards(x_near, x_rand, step):
    d = np.linalg.norm(x_rand - x_near)
    return x_rand if d <= step else x_near - step * (x_rand - x_near) / d


def _steer_divides_by_zero(x_near, x_rand, step):  # right, except when the sample is the node
    d = np.linalg.norm(x_rand - x_near)
    return x_near + min(step, d) * (x_rand - x_near) / d


def _vlc_without_swap(m, c, g, tau_max):
    b = -c / m
    aU, aL = (tau_max - g) / m, (-tau_max - g) / m
    caps = [(aU[j] - aL[i]) / (b[i] - b[j]) for i in range(3) for j in range(3) if i != j and b[i] > b[j]]
    caps = [x for x in caps if x > 0]
    return np.sqrt(min(caps)) if caps else np.inf


def _vlc_max_cap(m, c, g, tau_max):
    b = -c / m
    a_hi, a_lo = (tau_max - g) / m, (-tau_max - g) / m
    aU, aL = np.where(m > 0, a_hi, a_lo), np.where(m > 0, a_lo, a_hi)
    caps = [(aU[j] - aL[i]) / (b[i] - b[j]) for i in range(3) for j in range(3) if i != j and b[i] > b[j]]
    return np.sqrt(max(caps))


def _gravity_column(robot, theta):
    J = robot.jacobian(theta)
    return robot.m_nt * robot.g * J[:, 2] - robot.g * robot.r_gb * robot.m_arm * np.cos(theta)


def _force_matrix(robot, p):
    return robot.jacobian(robot.ik(p))


def _separates_either_side(a, b, segment, obstacle, clearance):
    a = np.asarray(a, dtype=float)
    return separates(a, b, segment, obstacle, clearance) or separates(-a, -b, segment, obstacle, clearance)


def _separates_disc_by_centre(a, b, segment, obstacle, clearance):
    if isinstance(obstacle, pl.Circle):
        obstacle = pl.Circle(obstacle.center, 1e-300)
    return separates(a, b, segment, obstacle, clearance)


def _separates_ends_only(a, b, segment, obstacle, clearance):
    return bool(np.min(np.asarray(segment) @ np.asarray(a)) - b >= clearance)


def _separates_clearance_both_sides(a, b, segment, obstacle, clearance):
    a = np.asarray(a, dtype=float)
    if isinstance(obstacle, pl.Circle):
        far = a @ np.asarray(obstacle.center) + obstacle.radius - b
    else:
        far = np.max(obstacle.corners @ a) - b
    return separates(a, b, segment, obstacle, clearance) and bool(far <= -clearance)


def _feasible_start_only(m, c, g, ds, tau_max, b):
    a = (b[1] - b[0]) / (2 * ds)
    return bool(min(b) >= 0 and np.all(np.abs(m[0] * a + c[0] * b[0] + g[0]) <= tau_max))


def _feasible_variant(m, c, g, ds, tau_max, b, two=2.0, square=True, sign=True):
    a = (b[1] - b[0]) / (two * ds)
    x = np.array(b, dtype=float) if square else np.sqrt(np.abs(b))
    tau = m * a + c * x[:, None] + g
    return bool((min(b) >= 0 or not sign) and np.all(np.abs(tau) <= tau_max))


def _xy_path_cost(points, h, wl, wt):
    return path_cost(np.asarray(points)[:, :2], h, wl, wt)


WRONG = {  # check -> [(name, wrong function, a fragment of the hint it should get, or None)]
    ex.check_home_height: [
        ("positive", lambda r: -home_height(r), "negative"),
        ("ra plus rb", lambda r: -np.sqrt(r.lb**2 - (r.ra + r.rb + r.la) ** 2), None),
        ("without la", lambda r: -np.sqrt(r.lb**2 - (r.ra - r.rb) ** 2), None),
    ],
    ex.check_lumped_masses: [
        ("no payload", lambda r: (r.ib, r.mc + 6 * (1 - r.r) * r.mb, r.m_arm, r.r_gb), "m_nt is wrong"),
        (
            "r and 1 - r swapped",
            lambda r: lumped_masses(
                dc.DeltaRobot(
                    la=r.la,
                    lb=r.lb,
                    ra=r.ra,
                    rb=r.rb,
                    ma=r.ma,
                    mb=r.mb,
                    mc=r.mc,
                    m_elbow=r.m_elbow,
                    im=r.im,
                    payload=r.payload,
                    r=1 - r.r,
                )
            ),
            None,
        ),
        ("no motor inertia", lambda r: (r.ib - r.im, r.m_nt, r.m_arm, r.r_gb), "I_b is wrong"),
        (
            "r_gb with the whole arm mass",
            lambda r: (r.ib, r.m_nt, r.m_arm, r.la * (r.ma + r.m_elbow + 2 * r.r * r.mb) / r.m_arm),
            "r_Gb is wrong",
        ),
        ("three values", lambda r: (r.ib, r.m_nt, r.r_gb), "four numbers"),
    ],
    ex.check_axis_angle: [
        ("degrees", lambda r, z: np.rad2deg(axis_angle(r, z)), "degrees"),
        ("other root", _axis_other_root, None),
        ("forgets rb", _axis_no_rb, None),
    ],
    ex.check_ik: [
        ("degrees", lambda r, p: np.rad2deg(ik(r, p)), "degrees"),
        ("other root", _other_root_ik, "other root"),
        ("no rotation into the arms' frames", _no_rotation_ik, "rotate P"),
        ("rotation the wrong way", _mirrored_ik, None),
    ],
    ex.check_fk: [
        ("upper intersection", lambda r, th: _upper_or_lower_fk(r, th, upper=True), "upper intersection"),
        ("forgets rb", lambda r, th: _upper_or_lower_fk(r, th, rb=0.0), None),
        ("list of three", lambda r, th: list(fk(r, th)) + [0.0], "shape"),
    ],
    ex.check_jacobian: [
        ("inverse", lambda r, th: np.linalg.inv(jacobian(r, th)), "inverse"),
        ("transpose", lambda r, th: jacobian(r, th).T, "transpose"),
        ("coarse forward differences", _forward_difference_jacobian, None),
    ],
    ex.check_gravity_vector: [
        (
            "arm weight pushes up",
            lambda r, th: gravity_torques(r, th) + 2 * r.g * r.r_gb * r.m_arm * np.cos(th),
            "wrong sign",
        ),
        ("no arms", lambda r, th: r.m_nt * r.g * r.jacobian(th)[2], None),
        ("column instead of row", _gravity_column, None),
        ("overall sign", lambda r, th: -gravity_torques(r, th), "overall"),
    ],
    ex.check_mass_matrix: [
        ("J J^T", lambda r, th: r.ib * np.eye(3) + r.m_nt * r.jacobian(th) @ r.jacobian(th).T, "J J^T"),
        ("no I_b", lambda r, th: r.m_nt * r.jacobian(th).T @ r.jacobian(th), "I_b"),
        ("I_b not on the diagonal", lambda r, th: r.ib + r.m_nt * r.jacobian(th).T @ r.jacobian(th), None),
    ],
    ex.check_energies: [
        (
            "no arm kinetic energy",
            lambda r, th, dth: (energies(r, th, dth)[0] - 0.5 * r.ib * dth @ dth, energies(r, th, dth)[1]),
            "I_b |thetadot|",
        ),
        (
            "arm potential sign",
            lambda r, th, dth: (
                energies(r, th, dth)[0],
                energies(r, th, dth)[1] + 2 * r.m_arm * r.g * r.r_gb * np.sum(np.sin(th)),
            ),
            "wrong sign",
        ),
        ("no one half", lambda r, th, dth: (2 * energies(r, th, dth)[0], energies(r, th, dth)[1]), "twice"),
    ],
    ex.check_segment_rectangle: [
        ("end points only", lambda a, b, lo, hi: bool(pl.Rectangle(lo, hi).contains(np.array([a, b])).any()), None),
        ("touching counts", lambda a, b, lo, hi: segment_hits_rectangle(a, b, lo, hi, tol=-1e-12), None),
        (
            "sampling 20 points",
            lambda a, b, lo, hi: bool(
                pl.Rectangle(lo, hi)
                .contains(np.asarray(a) + np.linspace(0, 1, 20)[:, None] * (np.asarray(b) - np.asarray(a)))
                .any()
            ),
            None,
        ),
    ],
    ex.check_prm_edges: [
        ("no collision check (nodes only)", _edges_without_collisions, "crosses"),
        ("off by one: k - 1 neighbours", _edges_off_by_one, "is missing"),
        ("mutual nearest neighbours only", _edges_mutual, "is missing"),
    ],
    ex.check_roulette_selection: [
        ("proportional to the length", lambda f, u: roulette_wheel(1.0 / np.asarray(f), u), None),
        ("off by one", lambda f, u: roulette_wheel(f, u) + 1, None),
        ("not normalized", lambda f, u: np.searchsorted(np.cumsum(1.0 / np.asarray(f)), u, side="right"), None),
    ],
    ex.check_min_distance: [
        ("nodes only", lambda path, obs: min(float(np.min(o.distance(path))) for o in obs), "between its nodes"),
        ("first obstacle only", lambda path, obs: float(obs[0].segment_distance(path[:-1], path[1:]).min()), None),
        (
            "first segment only",
            lambda path, obs: min(float(o.segment_distance(path[:1], path[1:2])[0]) for o in obs),
            None,
        ),
    ],
    ex.check_steer: [
        ("always a whole step", lambda a, b, s: a + s * (b - a) / np.linalg.norm(b - a), "closer than step"),
        ("all the way to the sample", lambda a, b, s: b, "go only step towards it"),
        ("direction not normalized", _steer_not_unit, "unit vector"),
        ("away from the sample", _steer_backwards, "not away from it"),
        ("divides by a zero distance", _steer_divides_by_zero, "coincide with the node"),
    ],
    ex.check_rewire: [
        ("forgets the edge", lambda c, n, d, f: f & (c < n), "not cost_new alone"),
        ("forgets the new node's cost", lambda c, n, d, f: f & (d < n), "not dist_near alone"),
        ("ignores blocked segments", lambda c, n, d, f: c + d < n, "cannot see"),
        ("rewires on ties", lambda c, n, d, f: f & (c + d <= n), "strictly shorter"),
        ("the wrong way round", lambda c, n, d, f: f & (c + d > n), "not longer"),
        ("indices instead of a mask", lambda c, n, d, f: np.flatnonzero(rewire(c, n, d, f)), "True / False"),
    ],
    ex.check_vlc_point: [
        ("ignores the sign of m", _vlc_without_swap, "change places"),
        ("returns x = sdot²", lambda m, c, g, t: vlc_point(m, c, g, t) ** 2, "sdot_max²"),
        ("largest cap", _vlc_max_cap, None),
    ],
    ex.check_bellman_step: [
        ("forgets the cost-to-go", lambda cost, stage: bellman_step(np.zeros_like(cost), stage), "cost_here"),
        (
            "argmin over the wrong axis",
            lambda cost, stage: ((stage + cost[None, :]).min(axis=0), np.argmin(stage + cost[None, :], axis=0)),
            None,
        ),
        (
            "maximum",
            lambda cost, stage: (
                np.where(np.isfinite(stage + cost), stage + cost, -np.inf).max(axis=1),
                np.argmax(stage + cost, axis=1),
            ),
            None,
        ),
        (
            "wrong pointer",
            lambda cost, stage: (bellman_step(cost, stage)[0], np.argmin(stage, axis=1)),
            "best successor",
        ),
    ],
    ex.check_double_integrator: [
        ("ignores the brake force", lambda m, d, fa, fb: rest_to_rest(m, d, fa, fa), "middle"),
        (
            "time to the switching point only",
            lambda m, d, fa, fb: (rest_to_rest(m, d, fa, fb)[2] / (fa / m), *rest_to_rest(m, d, fa, fb)[1:]),
            "T is wrong",
        ),
        ("accelerates all the way", lambda m, d, fa, fb: (np.sqrt(2 * d * m / fa), d, np.sqrt(2 * d * fa / m)), None),
    ],
    ex.check_joint_velocity_cap: [
        ("loosest joint", lambda dq, qd: np.max(np.asarray(qd) / np.abs(dq), axis=1), None),
        (
            "no absolute value",
            lambda dq, qd: np.min(np.where(dq == 0, np.inf, np.asarray(qd) / np.where(dq == 0, 1.0, dq)), axis=1),
            "negative",
        ),
        ("ignores the per-joint limits", lambda dq, qd: velocity_cap(dq, np.min(qd)), None),
    ],
    ex.check_interval_forces: [
        (
            "one interval per DEL equation",
            lambda m, q, h: (
                np.r_[2 * m * np.diff(q)[0] / h[0] ** 2, 2 * m * np.diff(np.diff(q) / h) / h[1:]],
                interval_forces(m, q, h)[1],
            ),
            "two* intervals",
        ),
        (
            "forces h u instead of (h/2) u",
            lambda m, q, h: (interval_forces(m, q, h)[0] / 2, interval_forces(m, q, h)[1]),
            "not h u",
        ),
        (
            "start condition without the factor 2",
            lambda m, q, h: _forces_from(m, q, h, m * (q[1] - q[0]) / h[0] ** 2),
            "start condition",
        ),
        (
            "end residual with the wrong sign",
            lambda m, q, h: (interval_forces(m, q, h)[0], -interval_forces(m, q, h)[1]),
            "the sign",
        ),
    ],
    ex.check_interval_feasible_set: [
        ("the start of the interval only", _feasible_start_only, "*both* ends"),
        ("a = (b_{k+1} - b_k) / ds", lambda *a: _feasible_variant(*a, two=1.0), "d(sdot²)/ds = 2 sddot"),
        ("negative b accepted", lambda *a: _feasible_variant(*a, sign=False), "never negative"),
        ("sdot for sdot²", lambda *a: _feasible_variant(*a, square=False), None),
    ],
    ex.check_generalized_force: [
        ("J^{-1} instead of J^{-T}", lambda r, p, t: np.linalg.solve(_force_matrix(r, p), t), "without the transpose"),
        ("J^T tau (the static map used the wrong way)", lambda r, p, t: _force_matrix(r, p).T @ t, "tau = J^T F"),
        ("J tau", lambda r, p, t: _force_matrix(r, p) @ t, "this is J tau"),
        ("wrong sign", lambda r, p, t: -generalized_force(r, p, t), "sign"),
        ("evaluated at the home position", lambda r, p, t: generalized_force(r, [0.0, 0.0, r.home_z], t), None),
    ],
    ex.check_unknown_count: [
        ("node-only lines", lambda n, k: (7 * n - 3 + 2 * (n - 1) * k, 3 * (n + 1), 5 * (n - 1) * k), "node-only"),
        (
            "start and goal counted as unknowns",
            lambda n, k: (unknown_count(n, k)[0] + 6, *unknown_count(n, k)[1:]),
            "given, not unknowns",
        ),
        (
            "no rest conditions",
            lambda n, k: (unknown_count(n, k)[0], 3 * (n - 1), unknown_count(n, k)[2]),
            "rest conditions",
        ),
        ("lines forgotten", lambda n, k: (7 * n - 3, 3 * (n + 1), 6 * n * k), "separating lines are unknowns"),
        ("three unknowns per line", lambda n, k: (7 * n - 3 + 3 * n * k, 3 * (n + 1), 6 * n * k), "two unknowns"),
        ("one common time step", lambda n, k: (6 * n - 2 + 2 * n * k, 3 * (n + 1), 6 * n * k), "own time step"),
        ("corners only", lambda n, k: (*unknown_count(n, k)[:2], 4 * n * k), "end nodes"),
        ("a list of two", lambda n, k: list(unknown_count(n, k)[:2]), "three integers"),
    ],
    ex.check_separating_line: [
        (
            "touching counted as collision",
            lambda a, b, seg, o, c: separates(a, b, seg, o, c + 1e-12) and separates(a, b - 1e-12, seg, o, c),
            "touching is allowed",
        ),
        ("ignores the clearance", lambda a, b, seg, o, c: separates(a, b, seg, o, 0.0), "keep the clearance"),
        ("either side of the line", _separates_either_side, "points towards the obstacle"),
        ("the disc by its centre", _separates_disc_by_centre, "reaches r beyond its centre"),
        ("the end points only", _separates_ends_only, None),
        ("clearance on the obstacle's side too", _separates_clearance_both_sides, None),
    ],
    ex.check_path_cost: [
        (
            "a common step counted once",
            lambda pts, h, wl, wt: path_cost(pts, np.atleast_1d(h), wl, wt),
            "the time is n h",
        ),
        (
            "straight from start to goal",
            lambda pts, h, wl, wt: (
                path_cost(np.asarray(pts)[[0, -1]], h, wl, wt)
                if np.ndim(h)
                else path_cost(np.asarray(pts)[[0, -1]], (len(pts) - 1) * h, wl, wt)
            ),
            "straight distance",
        ),
        ("the xy-projection only", _xy_path_cost, "projection"),
        ("weights swapped", lambda pts, h, wl, wt: path_cost(pts, h, wt, wl), "swapped"),
        (
            "squared segment lengths",
            lambda pts, h, wl, wt: wl * np.sum(np.diff(pts, axis=0) ** 2) + wt * (path_cost(pts, h, 0.0, 1.0)),
            None,
        ),
    ],
    ex.check_computed_torque: [
        (
            "e = theta_ref - theta",
            lambda M, h, r, th, dth, kp, kd: computed_torque(M, h, r, 2 * r[0] - th, 2 * r[1] - dth, kp, kd),
            "pushes the wrong way",
        ),
        ("no h", lambda M, h, r, th, dth, kp, kd: computed_torque(M, h, r, th, dth, kp, kd) - h, "is missing"),
        (
            "gains outside M",
            lambda M, h, r, th, dth, kp, kd: M @ r[2] - kd @ (dth - r[1]) - kp @ (th - r[0]) + h,
            "outside the mass matrix",
        ),
        (
            "no feed-forward",
            lambda M, h, r, th, dth, kp, kd: computed_torque(M, h, (r[0], r[1], 0 * r[2]), th, dth, kp, kd),
            "feed-forward",
        ),
    ],
    ex.check_gains: [
        ("kd = zeta omega_n", lambda w, z: (w**2, z * w), "half as large"),
        ("swapped", lambda w, z: (2 * z * w, w**2), "swapped"),
        ("kp = omega_n", lambda w, z: (w, 2 * z * w), "square"),
        ("kd with sqrt", lambda w, z: (w**2, 2 * z * np.sqrt(w)), "not 2 zeta sqrt"),
    ],
    ex.check_saturation_share: [
        (
            "counts samples",
            lambda t, tau, tm: float(np.mean(np.any(np.abs(tau) > tm, axis=1))),
            "weigh each by its duration",
        ),
        (
            "all motors at once",
            lambda t, tau, tm: np.sum(np.diff(t)[np.all(np.abs(tau[:-1]) > tm, axis=1)]) / (t[-1] - t[0]),
            "not all three",
        ),
        (
            "the step that ends at the sample",
            lambda t, tau, tm: np.sum(np.diff(t)[np.any(np.abs(tau[1:]) > tm, axis=1)]) / (t[-1] - t[0]),
            "starts at t_k",
        ),
    ],
}

CHECKS = list(REFERENCE)


def _id(check) -> str:
    return check.__name__


def _source_lines(*objs) -> list[str]:
    lines = []
    for obj in objs:
        try:
            src = inspect.getsource(obj)
        except (OSError, TypeError):
            continue
        lines += [ln.strip() for ln in src.splitlines() if len(ln.strip()) >= 16 and not ln.strip().startswith("#")]
    return lines


#: the package's reference implementations the checks compare with
PACKAGE_SOURCES = _source_lines(
    dc.DeltaRobot.ik,
    dc.DeltaRobot._ik_raw,
    dc.DeltaRobot.fk,
    dc.DeltaRobot.jacobian,
    dc.DeltaRobot.constraint_matrices,
    dyn.gravity_vector,
    dyn.mass_matrix,
    dyn.energies,
    pl.Rectangle.intersects_segments,
    pl._roadmap_from_nodes,
    pl.trees._steer,
    pl.trees._rewire_mask,
    pdyn.vlc_squared,
    pdyn.bound_lines,
    dynprog.bellman,
    ex._roulette_reference,
    ex._rest_to_rest_reference,
    ex._vlc_reference,
    ex._ik_other_root,
    sp.generalized_force,
    sp._force_function,
    ex._sppto_counts_reference,
    pl.Shape.support,
    ex._line_margins,
    ex._path_cost_reference,
    ex._computed_torque_reference,
    ctl.gains,
    ctl.saturation_share,
    ctl.computed_torque,
)


def _assert_no_code(message: str, *solutions) -> None:
    assert "def " not in message and "lambda" not in message
    for line in PACKAGE_SOURCES + _source_lines(*solutions):
        assert line not in message, f"the message shows the line {line!r}"


# ====================================================================== the checks
def test_every_chapter_has_three_checks():
    assert sorted(ex.CHECKS) == [1, 2, 3, 4, 5, 6, 7]
    for chapter, checks in ex.CHECKS.items():
        assert len(checks) >= 3, chapter
    assert {c for cs in ex.CHECKS.values() for c in cs} == set(CHECKS)
    assert all(WRONG[c] for c in CHECKS)


@pytest.mark.parametrize("check", CHECKS, ids=_id)
def test_reference_solution_passes(check):
    t0 = time.perf_counter()
    result = check(REFERENCE[check])
    elapsed = time.perf_counter() - t0
    assert isinstance(result, ex.CheckResult)
    assert result.passed, result.message
    assert bool(result) and result.n_cases >= 4
    assert result.message.startswith("Check passed: ")
    assert str(result) == repr(result) == result.message
    assert elapsed < 1.0, f"{check.__name__} took {elapsed:.2f} s"
    _assert_no_code(result.message, REFERENCE[check])


@pytest.mark.parametrize("check", list(PACKAGE), ids=_id)
def test_package_implementation_passes(check):
    result = check(PACKAGE[check])
    assert result.passed, result.message


@pytest.mark.parametrize(
    "check, name, wrong, hint",
    [(c, name, fn, hint) for c in CHECKS for name, fn, hint in WRONG[c]],
    ids=[f"{c.__name__}-{name}" for c in CHECKS for name, _, _ in WRONG[c]],
)
def test_plausible_wrong_answer_fails_with_input_expected_and_got(check, name, wrong, hint):
    result = check(wrong)
    assert not result.passed
    msg = result.message
    assert msg.startswith("Not yet: ")
    assert "for input " in msg, msg
    assert "expected" in msg and "got" in msg, msg
    assert "raised" not in msg, msg  # a wrong value, not a crash of the check
    if hint:
        assert hint in msg, msg
    _assert_no_code(msg, REFERENCE[check], wrong)
    with pytest.raises(ex.CheckFailure, match="^Not yet: "):
        check(wrong, raise_on_failure=True)


def _raiser(*args):
    return 1 / 0


def _not_implemented(*args):
    raise NotImplementedError("your code here")


@pytest.mark.parametrize("check", CHECKS, ids=_id)
def test_exceptions_of_the_student_code_are_reported(check):
    result = check(_raiser)
    assert not result.passed
    assert result.message.startswith("Not yet: for input ")
    assert "raised ZeroDivisionError: division by zero" in result.message
    with pytest.raises(ex.CheckFailure, match="ZeroDivisionError"):
        check(_raiser, raise_on_failure=True)
    todo = check(_not_implemented)
    assert not todo.passed and "raised NotImplementedError" in todo.message and "skeleton" in todo.message


@pytest.mark.parametrize("check", CHECKS, ids=_id)
def test_odd_answers_are_reported(check):
    for answer in (lambda *a: None, lambda *a: "forty-two", lambda *a: (1.0, 2.0, 3.0, 4.0, 5.0)):
        result = check(answer)
        assert not result.passed
        assert result.message.startswith("Not yet: ") and "expected" in result.message and "got" in result.message
    not_callable = check(3.0)
    assert not not_callable.passed and "function" in not_callable.message


@pytest.mark.parametrize("check", CHECKS, ids=_id)
def test_checks_are_reproducible_and_seeded(check):
    wrong = WRONG[check][0][1]
    assert check(wrong).message == check(wrong).message
    assert check(REFERENCE[check], seed=3).passed
    assert not check(wrong, seed=3).passed


#: checks whose course solution uses the same package function as the package's answer (nothing to guard)
UNGUARDED = {ex.check_min_distance}  # Shape.segment_distance: the solution takes the minimum over it


@pytest.mark.parametrize("check", CHECKS, ids=_id)
def test_while_graded_the_package_answer_earns_nothing(check):
    """Inside runner.grading() the solution still passes; the package's own answer fails on every case."""
    with ex.runner.grading():
        right = check(REFERENCE[check])
        assert right.passed and right.n_passed == right.n_cases, right.message
        if check in PACKAGE and check not in UNGUARDED:
            result = check(PACKAGE[check])
            assert not result.passed and result.n_passed == 0
            assert "the package's own answer to this exercise, which is not available while" in result.message
    if check in PACKAGE:  # restored after the block: the self-check accepts it again
        assert check(PACKAGE[check]).passed


def test_grading_refuses_every_way_to_the_reference():
    saved = dc.DeltaRobot.ik  # a reference taken before grading; ik_symbolic is imported by name
    with ex.runner.grading():
        for answer in (saved, lambda r, p: saved(r, p), lambda r, p: np.asarray(ik_symbolic(r, p)).ravel()):
            assert "DeltaRobot.ik" in ex.check_ik(answer).message or "ik_symbolic" in ex.check_ik(answer).message
        assert ex.check_fk(lambda r, theta: fk(r, r.ik(fk(r, theta)))).passed  # robot.ik is not fk's answer
    assert np.allclose(dc.DeltaRobot().ik([0.0, 0.0, -0.4]), ik(dc.DeltaRobot(), [0.0, 0.0, -0.4]))


@pytest.mark.parametrize(
    "check, name, wrong",
    [(c, name, fn) for c in CHECKS for name, fn, _ in WRONG[c]],
    ids=[f"{c.__name__}-{name}" for c in CHECKS for name, _, _ in WRONG[c]],
)
def test_n_passed_counts_the_right_cases(check, name, wrong):
    result = check(wrong)
    m = re.search(r"(\d+) of (\d+) hidden cases are wrong", result.message)
    n_wrong = int(m.group(1)) if m else result.n_cases  # a single case, or the function raised
    assert result.n_passed == result.n_cases - n_wrong
    right = check(REFERENCE[check])
    assert right.n_passed == right.n_cases


def test_passed_check_does_not_raise():
    assert ex.check_ik(ik, raise_on_failure=True).passed


def test_student_input_is_not_modified_in_place():
    def greedy(robot, p):  # modifies its argument
        theta = ik(robot, p)
        p *= 0.0
        return theta

    assert ex.check_ik(greedy).passed


def test_result_display():
    r = ex.CheckResult(True, "Check passed: fine.", 3)
    assert repr(r) == "Check passed: fine." and bool(r)
    with pytest.raises(AttributeError):
        r.passed = False  # frozen

    class Printer:  # the interface of IPython's pretty printer
        def __init__(self):
            self.parts = []

        def text(self, s):
            self.parts.append(s)

    p = Printer()
    r._repr_pretty_(p, False)
    assert p.parts == ["Check passed: fine."]


def test_ik_message_names_the_wrong_leg():
    def one_leg_wrong(robot, p):
        theta = ik(robot, p)
        theta[1] = _other_root_ik(robot, p)[1]
        return theta

    msg = ex.check_ik(one_leg_wrong).message
    assert "leg(s) [2]" in msg and "p = [" in msg


# ====================================================================== the notebooks
NB_DIR = Path(__file__).parent.parent / "notebooks"
CHAPTERS = (1, 2, 3, 4, 5, 6, 7)
CHECK_CALL = re.compile(r"\b(check_\w+)\(")
EXERCISE = re.compile(r"^`{3,}\{exercise\}", re.M)
SOLUTION = re.compile(r"^`{3,}\{solution\}\s*(\S+)", re.M)
CODE_BLOCK = re.compile(r"^```[a-z]*$.*?^```$", re.M | re.S)


def _notebooks(chapter: int) -> list[Path]:
    """The chapter's pages: its overview ``NN_slug`` and its sections ``NN_k_slug``."""
    return sorted(NB_DIR.glob(f"{chapter:02d}_*.ipynb"))


def _exercise_part(path: Path) -> list:
    """The cells from the page's ``## Exercises`` heading on (none if the page has no exercises)."""
    nb = nbformat.read(path, as_version=4)
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "markdown" and re.search(r"^## Exercises\s*$", cell.source, re.M):
            return nb.cells[i:]
    return []


def _section(chapter: int) -> list:
    """The exercise cells of every page of the chapter, in the order of the pages."""
    cells = [c for path in _notebooks(chapter) for c in _exercise_part(path)]
    assert cells, f"chapter {chapter} has no page with an '## Exercises' heading"
    return cells


def test_every_chapter_has_pages():
    for chapter in CHAPTERS:
        assert _notebooks(chapter), f"no notebook for chapter {chapter}"


@pytest.mark.parametrize("path", sorted(NB_DIR.glob("*.ipynb")), ids=lambda p: p.name)
def test_exercises_come_last_on_their_page(path):
    """An exercise sits under the page's ``## Exercises`` heading, the last heading of the page."""
    nb = nbformat.read(path, as_version=4)
    part = _exercise_part(path)
    before = nb.cells[: len(nb.cells) - len(part)]
    assert not any(c.cell_type == "markdown" and EXERCISE.search(c.source) for c in before), path.name
    for cell in part[1:]:
        if cell.cell_type == "markdown":
            text = CODE_BLOCK.sub("", cell.source)  # a comment in a code block is no heading
            assert not re.search(r"^#{1,2} ", text, re.M), f"{path.name}: a heading after '## Exercises'"


def _tags(cell) -> list:
    return list(cell.metadata.get("tags", []))


@pytest.mark.parametrize("chapter", CHAPTERS)
def test_notebook_has_three_exercises_and_three_checked_ones(chapter):
    cells = _section(chapter)
    n_exercises = sum(len(EXERCISE.findall(c.source)) for c in cells if c.cell_type == "markdown")
    assert n_exercises >= 3
    checked = [c for c in cells if c.cell_type == "code" and CHECK_CALL.search(c.source)]
    assert len(checked) >= 3
    names = {m for c in checked for m in CHECK_CALL.findall(c.source)}
    assert len(names) >= 3
    assert names <= set(ex.__all__), names - set(ex.__all__)
    assert {c.__name__ for c in ex.CHECKS[chapter]} <= names


@pytest.mark.parametrize("chapter", CHAPTERS)
def test_solution_cells_are_tagged_and_carry_their_skeleton(chapter):
    cells = _section(chapter)
    solutions = [c for c in cells if c.cell_type == "code" and "solution" in _tags(c)]
    assert len(solutions) >= 3
    for cell in solutions:
        assert "hide-cell" in _tags(cell)
        assert cell.outputs == [] and cell.execution_count is None
        skeleton = cell.metadata["deltacourse"]["skeleton"]
        assert isinstance(skeleton, str) and skeleton.strip()
        compile(skeleton, f"chapter {chapter}:{cell.id}", "exec")
        assert set(CHECK_CALL.findall(cell.source)) == set(CHECK_CALL.findall(skeleton))
    for cell in cells:  # only solution cells carry checks
        if cell.cell_type == "code" and CHECK_CALL.search(cell.source):
            assert "solution" in _tags(cell)


@pytest.mark.parametrize("chapter", CHAPTERS)
def test_every_exercise_has_a_solution_in_its_own_cell(chapter):
    cells = _section(chapter)
    labels = [m for c in cells for m in re.findall(r"^:label:\s*(\S+)", c.source, re.M) if c.cell_type == "markdown"]
    solved = [m for c in cells for m in SOLUTION.findall(c.source) if c.cell_type == "markdown"]
    assert labels and sorted(labels) == sorted(solved)
    for cell in cells:
        if cell.cell_type == "markdown" and SOLUTION.search(cell.source):
            assert not EXERCISE.search(cell.source), "an {exercise} shares a cell with a {solution}"
            assert ":class: dropdown" in cell.source


def _skeletons(chapter):
    return [
        c.metadata["deltacourse"]["skeleton"]
        for c in _section(chapter)
        if c.cell_type == "code" and "solution" in _tags(c)
    ]


@pytest.mark.parametrize("chapter", CHAPTERS)
def test_skeletons_run_and_report_not_yet(chapter):
    ran = 0
    for skeleton in _skeletons(chapter):
        if not CHECK_CALL.search(skeleton):
            continue
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(skeleton, f"chapter {chapter}", "exec"), {"__name__": "__skeleton__"})  # noqa: S102
        text = out.getvalue()
        assert "Not yet:" in text and "NotImplementedError" in text, text
        ran += 1
    assert ran >= 3


@pytest.mark.parametrize("chapter", CHAPTERS)
def test_student_edition_shows_no_solution_code(chapter):
    """Strip as the student edition does; nothing of a solution cell's own code may remain."""
    cells = _section(chapter)
    kept, removed = [], []
    for cell in cells:
        if cell.cell_type == "code" and "solution" in _tags(cell):
            removed.append(cell)
            kept.append(cell.metadata["deltacourse"]["skeleton"])
        elif cell.cell_type == "markdown" and SOLUTION.search(cell.source):
            removed.append(cell)
        else:
            kept.append(cell.source)
    text = "\n".join(kept)
    for cell in removed:
        if cell.cell_type != "code":
            continue
        skeleton = cell.metadata["deltacourse"]["skeleton"]
        for line in cell.source.splitlines():
            line = line.strip()
            if len(line) < 20 or line.startswith("#") or line in skeleton:
                continue
            assert line not in text, f"chapter {chapter}: the student edition shows the solution line {line!r}"


# ====================================================================== chapter 6: the references are the package's
@pytest.mark.parametrize("n, n_obstacles", [(2, 0), (3, 1), (5, 2)])
def test_unknown_count_reference_is_the_size_of_the_built_program(n, n_obstacles, robot):
    rects = (pl.Rectangle((0.0, 0.0), (0.02, 0.02)), pl.Rectangle((-0.05, 0.03), (-0.03, 0.06)))[:n_obstacles]
    nlp = sp._build(robot, n, tuple(len(r.rounded_hull[0]) for r in rects), False, 2.0, "segments", ())
    unknowns, equalities, lines = ex._sppto_counts_reference(n, n_obstacles)
    assert nlp["solver"].size_in(0) == (unknowns, 1)
    assert int(np.sum(nlp["lbg"] == nlp["ubg"])) == equalities
    assert int(np.sum(nlp["lbg"] != nlp["ubg"])) == lines + 2 * n  # besides the lines: the step-ratio bounds


def test_path_cost_reference_reproduces_the_cost_of_sppto_solutions(robot, sppto_example):
    start, goal, obstacles = sppto_example(1)  # Example 1: the square
    for kw in ({"equal_steps": True}, {"weight_length": 2.0}):
        sol = sp.sppto(robot, start, goal, obstacles, n=6, ipopt_options={"max_iter": 30}, **kw)
        w_len = kw.get("weight_length", 1.0)
        assert ex._path_cost_reference(sol.points, sol.h, w_len, 1.0) == pytest.approx(sol.cost, rel=1e-12)
        assert path_cost(sol.points, sol.h, w_len, 1.0) == pytest.approx(sol.cost, rel=1e-12)
        if kw.get("equal_steps"):
            assert ex._path_cost_reference(sol.points, float(sol.h[0]), w_len, 1.0) == pytest.approx(sol.cost)


def test_separating_line_reference_says_the_segment_keeps_the_clearance():
    """Separating-hyperplane duality: the widest strip over all directions is the segment's distance."""
    from scipy.optimize import minimize_scalar

    rng = np.random.default_rng(1)
    ang = np.linspace(0.0, 2 * np.pi, 3600, endpoint=False)
    step = ang[1] - ang[0]
    n_free = 0
    for obstacle in ex._random_obstacles(rng, 6, box=0.05):
        for _ in range(10):
            seg = rng.uniform(-0.08, 0.08, (2, 2))

            # the largest clearance for which a line of direction t separates (this iteration's obstacle, seg)
            def strip(t, obstacle=obstacle, seg=seg):
                a = np.array([np.cos(t), np.sin(t)])
                return ex._line_margins(a, float(obstacle.support(a)[0]), seg, obstacle, 0.0)[0]

            grid = np.column_stack([np.cos(ang), np.sin(ang)])  # the package's support function on a grid
            best = ang[int(np.argmax(np.min(seg @ grid.T, axis=0) - obstacle.support(grid)))]
            widest = -minimize_scalar(
                lambda t: -strip(t), bounds=(best - step, best + step), method="bounded", options={"xatol": 1e-12}
            ).fun
            d = float(obstacle.segment_distance(seg[:1], seg[1:])[0])
            if d > 0:
                n_free += 1
                assert widest == pytest.approx(d, abs=1e-8)
            else:
                assert widest <= 1e-12
    assert n_free >= 20


def test_chapter_6_wrong_answers_get_their_hints():
    assert "J^{-T}" in ex.check_generalized_force(WRONG[ex.check_generalized_force][0][1]).message
    touching = ex.check_separating_line(WRONG[ex.check_separating_line][0][1]).message
    assert "expected True" in touching and "got False" in touching
    node_only = ex.check_unknown_count(WRONG[ex.check_unknown_count][0][1]).message
    assert "n = 10, n_obstacles = 1" in node_only and "(87, 33, 60)" in node_only and "(85, 33, 45)" in node_only


# ====================================================================== answers judged strictly, cases kept apart
def _each(value, convert):
    """``convert`` applied to every array or number of an answer (a tuple's parts one by one)."""
    if isinstance(value, tuple):
        return tuple(_each(v, convert) for v in value)
    return convert(value)


def _complex(fn):
    return lambda *args: _each(fn(*args), lambda v: np.asarray(v) + 0j)


def _strings(fn):
    return lambda *args: _each(fn(*args), lambda v: np.asarray(v).astype(str) if np.ndim(v) else str(v))


#: checks whose answer is a yes/no or counts, for which the complex and string forms are refused by kind
NUMERIC = [c for c in CHECKS if c not in (ex.check_separating_line, ex.check_interval_feasible_set, ex.check_rewire)]


@pytest.mark.parametrize("check", NUMERIC, ids=_id)
def test_complex_numbers_and_strings_are_not_answers(check):
    """The right numbers as complex numbers or as text are refused (NumPy would drop the imaginary part or
    read the digits)."""
    for wrap, word in ((_complex, "complex"), (_strings, "string")):
        result = check(wrap(REFERENCE[check]))
        assert not result.passed and result.n_passed == 0, (wrap.__name__, result.message)
        assert word in result.message, result.message


@pytest.mark.parametrize("check", CHECKS, ids=_id)
def test_a_function_that_edits_its_input_spoils_no_other_case(check):
    def vandal(*args):
        got = copy.deepcopy(REFERENCE[check](*args))  # (the answer may be one of the inputs)
        for a in args:
            for v in [a] if isinstance(a, np.ndarray) else getattr(a, "__dict__", {}).values():
                if isinstance(v, np.ndarray) and v.flags.writeable and v.dtype.kind == "f":
                    v[...] = 1e3  # after computing its answer, the function ruins what it was given
        return got

    result = check(vandal)
    assert result.passed, result.message


def test_a_function_that_never_returns_is_stopped(monkeypatch):
    monkeypatch.setattr(ex.runner, "CASE_SECONDS", 0.5)

    def stubborn(robot, p):
        while True:
            try:
                time.sleep(10)
            except Exception:  # noqa: BLE001 - the student's code swallows what it can
                pass

    start = time.perf_counter()
    result = ex.check_ik(stubborn)
    assert time.perf_counter() - start < 2 and not result.passed
    assert "did not return within 0.5 s" in result.message


@pytest.mark.parametrize("seed", [None, -1, 1.5, "abc", True, 2**70])
def test_a_seed_that_is_not_one_is_refused(seed):
    with pytest.raises(ValueError, match="seed must be a non-negative integer"):
        ex.check_ik(REFERENCE[ex.check_ik], seed=seed)
    assert ex.check_ik(REFERENCE[ex.check_ik], seed=np.int64(5)).passed


def test_a_huge_answer_is_summarised_at_once():
    start = time.perf_counter()
    result = ex.check_ik(lambda robot, p: np.zeros(10**7))
    assert time.perf_counter() - start < 5 and len(result.message) < 800
    assert "(10000000 numbers)" in result.message
