"""The Delta robot D4-500: parameters, kinematics and singularities (course chapters 1-2, thesis ch. 3).

Conventions (the course's, stated once on the notation page and used everywhere):

* base frame at the centre of the fixed base, ``z`` up, the travelling plate below (``z < 0``);
* arm ``i`` (``i = 1, 2, 3``) sits at azimuth ``phi_i = (i - 1) * 120 deg``;
* the motor angle ``theta_i`` is measured from the horizontal, positive when the arm points down;
* of the two inverse-kinematics solutions the one with the elbow farther from the central axis
  (larger ``R_A + L_A cos theta_i``) is taken: the usual working mode.

Geometry of leg ``i`` with the unit vector ``e_i = (cos phi_i, sin phi_i, 0)``:

* hinge ``H_i = R_A e_i`` on the motor axis, elbow ``E_i = (R_A + L_A cos theta_i) e_i + (0, 0, -L_A sin theta_i)``
  and plate joint ``Q_i = P + R_B e_i``, (1.4) of the course;
* closure ``|Q_i - E_i|^2 = L_B^2`` (three equations, one per leg), (2.1), thesis (3.13)-(3.15).

Equation numbers are the course's, with the thesis' beside: "(2.4), thesis (3.1)-(3.4)".

Every function accepts one configuration of shape ``(3,)`` or a batch of shape ``(n, 3)``.

Examples
--------
>>> import numpy as np
>>> robot = DeltaRobot()
>>> p = robot.fk(np.zeros(3))
>>> np.allclose(p, [0.0, 0.0, -0.340441], atol=1e-6)
True
>>> np.allclose(robot.ik(p), 0.0, atol=1e-12)
True
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import cached_property
from importlib import resources

import numpy as np

from . import dynamics
from ._checks import array, count, fraction, nonnegative, number, positive
from ._checks import seed as check_seed
from .kinematics import _E, PHI, _as_batch, _roots, _trilaterate, fk_symbolic, ik_coefficients, ik_roots, ik_symbolic

__all__ = [
    "UnreachableError",
    "DeltaRobot",
    "PHI",
    "thesis_tables",
    # the kinematic equations of deltacourse.kinematics, importable from here too
    "fk_symbolic",
    "ik_coefficients",
    "ik_roots",
    "ik_symbolic",
]


#: the most points :meth:`DeltaRobot.sample_workspace` draws in one call
MAX_SAMPLES = 1_000_000
#: the finest grid of :meth:`DeltaRobot.workspace_slice`, points per side
MAX_GRID = 1001


class UnreachableError(ValueError):
    """A Cartesian point (or a set of joint angles) for which the Delta robot has no assembly."""


def thesis_tables() -> dict:
    """The thesis' tables as printed (SI units), shipped with the package.

    Returns
    -------
    dict
        Keys ``table_3_1``, ``table_4_1`` ... ``table_6_4`` and the examples' geometry.

    Examples
    --------
    >>> thesis_tables()["table_3_1"]["L_A_m"]
    0.15
    """
    text = resources.files("deltacourse").joinpath("data/thesis_tables.json").read_text()
    return json.loads(text)


@dataclass(frozen=True)
class DeltaRobot:
    """A Delta robot with rotary actuators; defaults are the D4-500 of Table 3.1.

    Parameters
    ----------
    la, lb : float
        Upper-arm length ``L_A`` and forearm (parallelogram rod) length ``L_B`` in m.
    ra, rb : float
        Distance from the base centre to a motor axis ``R_A`` and from the plate centre to a
        forearm joint ``R_B`` in m.
    ma, mb, mc, m_elbow : float
        Masses in kg of one upper arm, one forearm rod (two per leg), the plate and one elbow.
    im : float
        Motor inertia ``I_m`` in kg m^2.
    payload : float
        Mass carried by the plate in kg.
    tau_max : float
        Symmetric torque limit in N m (``-tau_max <= tau_i <= tau_max``).
    g : float
        Gravity in m/s^2. The course uses 9.81; the thesis rounds to 9.8.
    r : float
        The share ``rho`` (2/3 by default) of a forearm rod's mass lumped at the elbow; the rest,
        ``1 - rho``, moves with the plate (Codourey's hypothesis, App. A.1).
    workspace : tuple
        The box of Table 3.1, ``((xmin, xmax), (ymin, ymax), (zmin, zmax))`` in m.

    Examples
    --------
    >>> robot = DeltaRobot()
    >>> robot.tau_max
    35.2
    >>> DeltaRobot(payload=0.05).m_nt > robot.m_nt
    True
    """

    la: float = 0.15
    lb: float = 0.40
    ra: float = 0.10
    rb: float = 0.04
    ma: float = 0.140
    mb: float = 0.124
    mc: float = 0.222
    m_elbow: float = 0.042
    im: float = 3.96e-5
    payload: float = 0.0
    tau_max: float = 35.2
    g: float = 9.81
    r: float = 2.0 / 3.0
    workspace: tuple = field(default=((-0.11074, 0.11074), (-0.11074, 0.11074), (-0.5054, -0.2839)))

    def __post_init__(self) -> None:
        for name in ("la", "lb", "ra", "rb", "tau_max", "g"):
            positive(getattr(self, name), name)
        for name in ("ma", "mb", "mc", "m_elbow", "im", "payload"):
            nonnegative(getattr(self, name), name)
        fraction(self.r, "r")
        if self.lb <= abs(self.ra - self.rb):
            raise ValueError("lb must exceed |ra - rb|, otherwise the plate cannot hang below the base")
        ws = array(self.workspace, "workspace", (3, 2))
        if not np.all(ws[:, 0] < ws[:, 1]):
            raise ValueError(
                f"workspace must be ((xmin, xmax), (ymin, ymax), (zmin, zmax)) with min < max, got {ws.tolist()}"
            )

    # ------------------------------------------------------------------ lumped masses (1.1)-(1.3), thesis App. A.1
    @property
    def ib(self) -> float:
        """Arm inertia about the motor axis ``I_b = I_m + L_A^2 (m_a/3 + m_elbow + 2 rho m_b)``, (1.1), thesis (A.3)."""
        return self.im + self.la**2 * (self.ma / 3 + self.m_elbow + 2 * self.r * self.mb)

    @property
    def m_nt(self) -> float:
        """Mass moving with the plate ``m_nt = m_c + m_payload + 6 (1 - rho) m_b``, (1.2), thesis (A.8)."""
        return self.mc + self.payload + 6 * (1 - self.r) * self.mb

    @property
    def m_arm(self) -> float:
        """Mass of one arm with its elbow and lumped forearm share, ``m_arm = m_a + m_elbow + 2 rho m_b`` (1.3)."""
        return self.ma + self.m_elbow + 2 * self.r * self.mb

    @property
    def r_gb(self) -> float:
        """Distance ``r_Gb = L_A (m_a/2 + m_elbow + 2 rho m_b) / m_arm`` of the arm's centre of mass from the motor
        axis, (1.3), thesis (A.1)."""
        return self.la * (self.ma / 2 + self.m_elbow + 2 * self.r * self.mb) / self.m_arm

    @property
    def home_z(self) -> float:
        """Plate height with all arms horizontal: ``z_home = -sqrt(L_B^2 - (R_A - R_B + L_A)^2)`` (1.5).

        >>> round(DeltaRobot().home_z, 6)
        -0.340441
        """
        return -float(np.sqrt(self.lb**2 - (self.ra - self.rb + self.la) ** 2))

    # ------------------------------------------------------------------ geometry of the legs
    def elbows(self, theta) -> np.ndarray:
        """Elbow points ``E_i`` (1.4) for joint angles ``theta``; shape ``(3, 3)`` or ``(n, 3, 3)``, row i = leg i.

        >>> DeltaRobot().elbows([0, 0, 0])[0].round(6).tolist()
        [0.25, 0.0, -0.0]
        """
        th, single = _as_batch(theta, "theta")
        radial = self.ra + self.la * np.cos(th)  # (n, 3)
        j = radial[:, :, None] * _E[None, :, :]
        j[:, :, 2] = -self.la * np.sin(th)
        return j[0] if single else j

    def motor_points(self) -> np.ndarray:
        """The hinges ``H_i = R_A e_i`` of the arms on their motor axes (1.4), shape ``(3, 3)``."""
        return self.ra * _E.copy()

    def plate_joints(self, p) -> np.ndarray:
        """Plate joints ``Q_i = P + R_B e_i`` (1.4); shape ``(3, 3)`` or ``(n, 3, 3)``."""
        pb, single = _as_batch(p, "p")
        out = pb[:, None, :] + self.rb * _E[None, :, :]
        return out[0] if single else out

    # ------------------------------------------------------------------ inverse kinematics (2.2)-(2.5), thesis §3.2
    def ik(self, p) -> np.ndarray:
        """Inverse kinematics: plate position ``P`` -> motor angles ``theta`` (closed form, course §2.1).

        In the frame of arm ``i`` (rotated by ``-phi_i``, (2.2)) the plate position is ``(x, y, z)`` and the
        closure becomes ``kappa_1 cos(theta) + kappa_2 sin(theta) = kappa_3`` (2.4) with
        ``kappa_1 = 2 L_A (R_A - R_B - x)``, ``kappa_2 = 2 L_A z`` and
        ``kappa_3 = L_B^2 - L_A^2 - (R_A - R_B - x)^2 - y^2 - z^2``; hence
        ``theta = atan2(kappa_2, kappa_1) +- acos(kappa_3 / sqrt(kappa_1^2 + kappa_2^2))`` (2.5), thesis
        (3.1)-(3.4), of which the working mode (larger ``cos theta``) is taken.

        Parameters
        ----------
        p : array_like, shape (3,) or (n, 3)
            Plate centre position(s) in m.

        Returns
        -------
        numpy.ndarray, same shape as ``p``
            Motor angles in rad, in ``(-pi, pi]``.

        Raises
        ------
        UnreachableError
            If some point has no real solution (out of reach).

        Examples
        --------
        >>> robot = DeltaRobot()
        >>> np.round(robot.ik([0.05, -0.02, -0.40]), 4)
        array([0.2178, 0.5292, 0.416 ])
        >>> robot.ik([0, 0, -0.7])
        Traceback (most recent call last):
        ...
        deltacourse.robot.UnreachableError: point [0.0, 0.0, -0.7] is out of reach (leg 1)
        """
        pb, single = _as_batch(p, "p")
        theta, ok = self._ik_raw(pb)
        if not np.all(ok):
            row, leg = np.argwhere(~ok)[0]
            raise UnreachableError(f"point {pb[row].tolist()} is out of reach (leg {leg + 1})")
        return theta[0] if single else theta

    def _ik_raw(self, pb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Closed-form IK of a batch without raising: angles (NaN where none) and a mask per leg. A point far out
        (say at 1e300 m) overflows to infinity, hence NaN: out of reach, without a warning."""
        with np.errstate(over="ignore", invalid="ignore"):
            a, b, k = (np.stack(parts, axis=1) for parts in zip(*(ik_coefficients(self, pb.T, i) for i in range(3))))
            theta, _ = _roots(a, b, k)
        ok = np.isfinite(theta)
        return np.angle(np.exp(1j * theta)), ok  # wrap to (-pi, pi]

    def is_reachable(self, p) -> np.ndarray:
        """Boolean mask: can the robot, as assembled, put its plate at ``p``?

        True where inverse kinematics has a real solution *and* the forward kinematics of that
        solution (the lower assembly) returns ``p``: close under the base the plate could sit in
        the other assembly mode, which the robot cannot reach without crossing a parallel
        singularity.

        >>> DeltaRobot().is_reachable([[0, 0, -0.4], [0, 0, -0.7]]).tolist()
        [True, False]
        """
        pb, single = _as_batch(p, "p")
        theta, ok = self._ik_raw(pb)
        good = np.all(ok, axis=1)
        if np.any(good):
            centres = self.elbows(theta[good]).reshape(-1, 3, 3) - self.rb * _E[None]
            back, disc = _trilaterate(centres, self.lb, np)
            same = (disc >= 0) & (np.linalg.norm(back - pb[good], axis=1) < 1e-9)
            good[np.flatnonzero(good)] = same
        return good[0] if single else good

    # ------------------------------------------------------------------ forward kinematics (2.6), thesis (3.5)
    def fk(self, theta) -> np.ndarray:
        """Forward kinematics: motor angles -> plate position (intersection of three spheres, course §2.1).

        Each leg confines the plate centre to a sphere of radius ``L_B`` about
        ``S_i = E_i - R_B e_i`` (2.6), thesis (3.5); of the two intersections of the three spheres the lower
        one is the assembly mode of a Delta robot.

        Parameters
        ----------
        theta : array_like, shape (3,) or (n, 3)
            Motor angles in rad.

        Returns
        -------
        numpy.ndarray, same shape as ``theta``
            Plate position(s) in m.

        Raises
        ------
        UnreachableError
            If the spheres do not intersect (no assembly).

        Examples
        --------
        >>> robot = DeltaRobot()
        >>> np.round(robot.fk([0.2178, 0.5292, 0.416]), 4)
        array([ 0.05, -0.02, -0.4 ])
        >>> robot.fk([0.86, -1.45, -2.88])  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        deltacourse.robot.UnreachableError: no assembly for theta [0.86, -1.45, -2.88]: the three spheres do not ...
        """
        th, single = _as_batch(theta, "theta")
        centres = self.elbows(th).reshape(-1, 3, 3) - self.rb * _E[None]
        with np.errstate(divide="ignore", invalid="ignore"):
            p, disc = _trilaterate(centres, self.lb, np)
        bad = ~(disc >= 0)
        if np.any(bad):
            row = int(np.argmax(bad))
            raise UnreachableError(f"no assembly for theta {th[row].tolist()}: the three spheres do not intersect")
        return p[0] if single else p

    # ------------------------------------------------------------------ Jacobian (2.7)-(2.9), thesis §3.3
    def constraint_matrices(self, theta) -> tuple[np.ndarray, np.ndarray]:
        """Codourey's ``A`` and ``B`` with ``A Pdot = B thetadot``, (2.8), thesis (3.20).

        Row ``i`` of ``A`` is ``(Q_i - E_i)^T``, the forearm as a vector (the thesis' ``s_i``);
        ``B = diag((Q_i - E_i)^T v_i)`` with the elbow's velocity per unit motor speed
        ``v_i = dE_i/dtheta_i`` (2.7) (the thesis' ``b_i``). ``det A = 0`` is a parallel singularity,
        ``B_ii = 0`` a serial one.

        Returns
        -------
        (A, B) : each of shape (3, 3) or (n, 3, 3)
        """
        th, single = _as_batch(theta, "theta")
        p = self.fk(th)
        s = (p[:, None, :] + self.rb * _E[None]) - self.elbows(th).reshape(-1, 3, 3)
        bvec = self._db(th)
        a = s
        b = np.zeros_like(s)
        idx = np.arange(3)
        b[:, idx, idx] = np.einsum("nij,nij->ni", s, bvec)
        return (a[0], b[0]) if single else (a, b)

    def _db(self, th: np.ndarray) -> np.ndarray:
        """``v_i = dE_i/dtheta_i`` (2.7) for a batch, shape (n, 3, 3)."""
        out = (-self.la * np.sin(th))[:, :, None] * _E[None]
        out[:, :, 2] = -self.la * np.cos(th)
        return out

    def _ddb(self, th: np.ndarray) -> np.ndarray:
        """``d^2 E_i / dtheta_i^2`` for a batch, shape (n, 3, 3)."""
        out = (-self.la * np.cos(th))[:, :, None] * _E[None]
        out[:, :, 2] = self.la * np.sin(th)
        return out

    def jacobian(self, theta) -> np.ndarray:
        """Jacobian ``J = A^{-1} B`` with ``Pdot = J thetadot``, (2.9), thesis (3.21).

        Parameters
        ----------
        theta : array_like, shape (3,) or (n, 3)

        Returns
        -------
        numpy.ndarray, shape (3, 3) or (n, 3, 3)

        Examples
        --------
        >>> robot = DeltaRobot()
        >>> J = robot.jacobian([0.1, 0.2, 0.3])
        >>> h = 1e-6
        >>> col = (robot.fk([0.1 + h, 0.2, 0.3]) - robot.fk([0.1 - h, 0.2, 0.3])) / (2 * h)
        >>> np.allclose(J[:, 0], col, atol=1e-8)
        True
        """
        a, b = self.constraint_matrices(theta)
        return np.linalg.solve(a, b)

    def kinematics_state(self, theta, dtheta) -> dict:
        """Position, velocity and the velocity-product term of the plate in one pass.

        Returns a dict with ``p`` (plate position), ``J`` (Jacobian), ``Jdot_thetadot``
        (``Jdot @ thetadot``, so that ``Pddot = J thetaddot + Jdot thetadot``) and ``Jdot``
        (the full time derivative of ``J``). Shapes carry a leading batch axis when the input
        does. The formulas follow from differentiating ``A Pdot = B thetadot`` once more:
        ``Jdot thetadot`` solves ``A x = w`` with
        ``w_i = -|d(Q_i - E_i)/dt|^2 + thetadot_i^2 (Q_i - E_i) . d^2E_i/dtheta_i^2``.
        """
        th, single = _as_batch(theta, "theta")
        dth, _ = _as_batch(dtheta, "dtheta")
        if dth.shape != th.shape:
            raise ValueError(f"theta and dtheta must have the same shape, got {th.shape} and {dth.shape}")
        p = self.fk(th)
        s = (p[:, None, :] + self.rb * _E[None]) - self.elbows(th).reshape(-1, 3, 3)
        bv = self._db(th)
        bb = self._ddb(th)
        idx = np.arange(3)
        bdiag = np.einsum("nij,nij->ni", s, bv)
        bmat = np.zeros_like(s)
        bmat[:, idx, idx] = bdiag
        jac = np.linalg.solve(s, bmat)
        pdot = np.einsum("nij,nj->ni", jac, dth)
        sdot = pdot[:, None, :] - bv * dth[:, :, None]
        # s = Q - E (rows of A), bv = v = dE/dtheta: Adot rows = sdot_i ; Bdot_ii = sdot_i.v_i + s_i.bb_i thetadot_i
        bdot = np.zeros_like(s)
        bdot[:, idx, idx] = np.einsum("nij,nij->ni", sdot, bv) + np.einsum("nij,nij->ni", s, bb) * dth
        jdot = np.linalg.solve(s, bdot - np.einsum("nij,njk->nik", sdot, jac))
        w = -np.einsum("nij,nij->ni", sdot, sdot) + dth**2 * np.einsum("nij,nij->ni", s, bb)
        jdt = np.linalg.solve(s, w[..., None])[..., 0]
        out = {"p": p, "pdot": pdot, "J": jac, "Jdot": jdot, "Jdot_thetadot": jdt}
        if single:
            out = {k: v[0] for k, v in out.items()}
        return out

    # ------------------------------------------------------------------ singularities (course §2.2)
    def singularity_measures(self, theta) -> dict:
        """Measures of closeness to a singularity at ``theta``.

        Returns a dict with ``cond`` (2-norm condition number of ``J``), ``det_a`` and ``det_b``
        (of Codourey's matrices, each normalised by ``L_B^3`` resp. ``(L_A L_B)^3``, so that they
        are dimensionless): ``det_a -> 0`` is a parallel (assembly) singularity, ``det_b -> 0`` a
        serial one (an arm aligned with its forearm); and ``legs``, the three factors of ``det_b``,
        ``B_ii / (L_A L_B)``: the sine of the angle between leg ``i``'s forearm and the line of its arm.

        >>> m = DeltaRobot().singularity_measures([0.0, 0.0, 0.0])
        >>> bool(1.0 <= m["cond"] < 3.0), bool(np.isclose(np.prod(m["legs"]), m["det_b"]))
        (True, True)
        """
        a, b = self.constraint_matrices(theta)
        jac = np.linalg.solve(a, b)
        legs, det_a = self._margins(a, b)
        return {"cond": np.linalg.cond(jac), "det_a": det_a, "det_b": np.prod(legs, axis=-1), "legs": legs}

    def _margins(self, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``B_ii / (L_A L_B)`` of every leg and ``det A / L_B^3`` from Codourey's matrices (see
        :meth:`singularity_measures`)."""
        return np.einsum("...ii->...i", b) / (self.la * self.lb), np.linalg.det(a) / self.lb**3

    # ------------------------------------------------------------------ workspace (Table 3.1)
    @cached_property
    def _ws(self) -> np.ndarray:
        return np.asarray(self.workspace, dtype=float)

    def in_workspace_box(self, p) -> np.ndarray:
        """Boolean mask: does ``p`` lie in the workspace box of Table 3.1?"""
        pb, single = _as_batch(p, "p")
        ws = self._ws
        ok = np.all((pb >= ws[:, 0] - 1e-12) & (pb <= ws[:, 1] + 1e-12), axis=1)
        return ok[0] if single else ok

    def sample_workspace(self, n: int, seed: int = 0, box: bool = True) -> np.ndarray:
        """``n`` random reachable plate positions, uniform in the workspace box.

        Parameters
        ----------
        n : int
            Number of points wanted, at most :data:`MAX_SAMPLES`.
        seed : int
            Seed of the random generator.
        box : bool
            Sample inside the workspace box of Table 3.1 (True) or inside a box enclosing the
            whole reachable set (False).

        Examples
        --------
        >>> pts = DeltaRobot().sample_workspace(5, seed=1)
        >>> pts.shape
        (5, 3)
        >>> bool(DeltaRobot().is_reachable(pts).all())
        True
        """
        n = count(n, "n", 1, MAX_SAMPLES, "sample in batches")
        rng = np.random.default_rng(check_seed(seed))
        if box:
            lo, hi = self._ws[:, 0], self._ws[:, 1]
        else:
            reach = self.la + self.lb + self.ra
            lo = np.array([-reach, -reach, -(self.la + self.lb)])
            hi = np.array([reach, reach, 0.0])
        out = []
        for _ in range(100):
            cand = rng.uniform(lo, hi, size=(max(4 * n, 64), 3))
            out.append(cand[self.is_reachable(cand)])
            if sum(len(o) for o in out) >= n:
                return np.concatenate(out)[:n]
        raise ValueError(f"the box {np.stack([lo, hi], axis=1).tolist()} holds almost no reachable point")

    def workspace_slice(self, z: float, n: int = 101, half_width: float | None = None) -> dict:
        """Reachability and conditioning on the horizontal plane ``z`` (for maps and plots).

        The grid has ``n x n`` points (``2 <= n <=`` :data:`MAX_GRID`) on the square of half-width
        ``half_width`` (default: the reach of an arm and its forearm).

        Returns a dict with grids ``x``, ``y`` (n x n), ``reachable`` (bool), ``cond`` (condition
        number of J, NaN where unreachable) and ``theta`` ((n, n, 3), NaN where unreachable).
        """
        z = number(z, "z")
        n = count(n, "n", 2, MAX_GRID, "a finer grid than the screen's pixels shows nothing more")
        hw = positive(half_width, "half_width") if half_width is not None else self.la + self.lb + self.ra - self.rb
        xs = np.linspace(-hw, hw, n)
        x, y = np.meshgrid(xs, xs)
        pts = np.stack([x.ravel(), y.ravel(), np.full(x.size, z)], axis=1)
        th = np.full_like(pts, np.nan)
        cond = np.full(len(pts), np.nan)
        reach = self.is_reachable(pts)
        if np.any(reach):
            th[reach] = self.ik(pts[reach])
            cond[reach] = np.linalg.cond(self.jacobian(th[reach]))
        return {
            "x": x,
            "y": y,
            "reachable": reach.reshape(x.shape),
            "cond": cond.reshape(x.shape),
            "theta": th.reshape(*x.shape, 3),
        }

    # ------------------------------------------------------------------ dynamics (App. A.1)
    def inverse_dynamics(self, theta, dtheta, ddtheta) -> np.ndarray:
        """Joint torques from Codourey's virtual-work model, ``tau = M thetaddot + C thetadot + G`` (3.5), thesis
        (A.13).

        See :func:`deltacourse.dynamics.inverse_dynamics`.
        """
        return dynamics.inverse_dynamics(self, theta, dtheta, ddtheta)

    def inverse_dynamics_lagrangian(self, theta, dtheta, ddtheta) -> np.ndarray:
        """Joint torques from the Euler-Lagrange equations of ``L = T - V`` (CasADi AD).

        See :func:`deltacourse.dynamics.inverse_dynamics_lagrangian`.
        """
        return dynamics.inverse_dynamics_lagrangian(self, theta, dtheta, ddtheta)

    def energies(self, theta, dtheta) -> tuple:
        """Kinetic and potential energy ``(T, V)`` in J. See :func:`deltacourse.dynamics.energies`."""
        return dynamics.energies(self, theta, dtheta)
