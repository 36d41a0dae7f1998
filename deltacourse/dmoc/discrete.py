"""The discretization of DMOC (thesis §5.3.1-5.3.3): discrete Lagrangian, forces, DEL equations, momenta.

Everything here is the mechanics of one system, independent of any optimization: the midpoint
discrete Lagrangian (5.20), thesis (5.60) and forces (5.21), the forced discrete Euler-Lagrange equations (5.22)
with the boundary conditions (5.27), the discrete Legendre transforms (5.25), and
their numeric use: residuals of a given motion, node velocities, the discrete inverse dynamics and
a forward integrator. :class:`DiscreteMechanics` compiles them once per Lagrangian.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Any

import casadi as ca
import numpy as np

from .._checks import count, positive, reals, shown

__all__ = [
    "Lagrangian",
    "DiscreteMechanics",
    "discretize",
    "discrete_lagrangian",
    "discrete_forces",
    "discrete_forces_trapezoid",
    "del_residual",
    "start_residual",
    "end_residual",
    "discrete_momenta",
    "node_velocities",
    "del_residuals",
    "discrete_inverse_dynamics",
    "integrate_del",
]

#: a Lagrangian ``L(q, qdot)`` written with CasADi-compatible operations
Lagrangian = Callable[[Any, Any], Any]


# ============================================================================ the discretization
def discrete_lagrangian(lagrangian: Lagrangian, qk, qk1, h):
    """Midpoint-rule discrete Lagrangian ``ℒ_d = h ℒ((q_k + q_{k+1})/2, (q_{k+1} - q_k)/h)`` (5.20), thesis (5.60).

    It approximates the action ``int ℒ dt`` over one time step ``[t_k, t_k + h]`` (5.20).

    Parameters
    ----------
    lagrangian : callable ``lagrangian(q, qdot)``
        The continuous Lagrangian ``ℒ = T - V``.
    qk, qk1 : numbers, arrays or CasADi expressions
        Configurations at the two ends of the step.
    h : float or CasADi expression
        The time step.

    Returns
    -------
    Whatever ``lagrangian`` returns for these arguments (a number or a CasADi expression).

    Examples
    --------
    A free particle of mass 2 moving 0.1 in 0.1 s: ``ℒ_d = h m v^2 / 2 = 0.1``.

    >>> round(discrete_lagrangian(lambda q, v: 0.5 * 2.0 * v**2, 0.0, 0.1, 0.1), 12)
    0.1
    """
    qk, qk1, h = _value(qk, "qk"), _value(qk1, "qk1"), _step(h, "h")
    return h * lagrangian((qk + qk1) / 2, (qk1 - qk) / h)


def discrete_forces(u, h) -> tuple:
    """Left and right discrete forces ``F^-_k = F^+_k = (h/2) u_k`` of a constant control (5.21), thesis (5.61).

    They approximate the virtual work ``int u . dq dt ~ F^-_k . dq_k + F^+_k . dq_{k+1}`` (5.21),
    splitting the impulse ``h u_k`` of the step equally between its two end nodes.

    Examples
    --------
    >>> discrete_forces(4.0, 0.5)
    (1.0, 1.0)
    """
    half = _step(h, "h") / 2 * _value(u, "u")
    return half, half


def discrete_forces_trapezoid(u_k, u_k1, h) -> tuple:
    """Discrete forces of a control given at the nodes, by the trapezoidal rule.

    A variant of (5.21), thesis (5.61) (the thesis mentions the trapezoidal rule as an alternative, §5.3.4):
    with ``u`` linear between the node values ``u_k`` and ``u_{k+1}``, the trapezoidal rule
    gives ``F^-_k = (h/2) u_k`` and ``F^+_k = (h/2) u_{k+1}``, so the DEL equation at node ``k``
    involves only ``u_k``: ``... + ((h_{k-1} + h_k)/2) u_k = 0``. Unlike interval controls this
    has no alternating ("checkerboard") control mode (see :func:`solve_fixed_nodes`).

    Examples
    --------
    >>> discrete_forces_trapezoid(2.0, 4.0, 0.5)
    (0.5, 1.0)
    """
    h = _step(h, "h")
    return h / 2 * _value(u_k, "u_k"), h / 2 * _value(u_k1, "u_k1")


@dataclass(frozen=True, eq=False)
class DiscreteMechanics:
    """A Lagrangian system and its midpoint discretization as CasADi functions.

    Built by :func:`discretize`; every function takes and returns column vectors of length
    ``dof`` (``h`` is a scalar). ``D1`` and ``D2`` denote derivatives with respect to the first
    and second argument, as in the thesis.

    Attributes
    ----------
    dof : int
        Number of generalized coordinates.
    L : casadi.Function
        ``ℒ(q, qdot)``, the continuous Lagrangian.
    D2L : casadi.Function
        ``dL/dqdot (q, qdot)``, the continuous momentum.
    mass : casadi.Function
        ``d^2L/dqdot^2 (q, qdot)``, the mass matrix.
    Ld : casadi.Function
        ``ℒ_d(q_k, q_{k+1}, h)``, the discrete Lagrangian (5.20), thesis (5.60).
    D1Ld, D2Ld : casadi.Function
        Its gradients with respect to ``q_k`` and ``q_{k+1}``.
    D1Ld_jac : casadi.Function
        ``d/dq_{k+1} D1Ld(q_k, q_{k+1}, h)`` (the Newton matrix of :func:`integrate_del`).
    """

    dof: int
    L: ca.Function
    D2L: ca.Function
    mass: ca.Function
    Ld: ca.Function
    D1Ld: ca.Function
    D2Ld: ca.Function
    D1Ld_jac: ca.Function

    def _sym(self, name: str, n: int | None = None) -> ca.SX:
        return ca.SX.sym(name, self.dof if n is None else n)

    @cached_property
    def interval_function(self) -> ca.Function:
        """``(D1 ℒ_d, D2 ℒ_d)(q_k, q_{k+1}, h)`` of one interval in one function: one reverse sweep gives
        both gradients, and common subexpressions are merged."""
        qa, qb, h = self._sym("qa"), self._sym("qb"), ca.SX.sym("h")
        grad = ca.cse(ca.gradient(self.Ld(qa, qb, h), ca.vertcat(qa, qb)))
        return ca.Function("DLd", [qa, qb, h], [grad[: self.dof], grad[self.dof :]])

    @cached_property
    def del_function(self) -> ca.Function:
        """``r(q_{k-1}, q_k, q_{k+1}, h_{k-1}, h_k, u_{k-1}, u_k)``: the forced DEL residual (5.22), thesis (5.52)."""
        qa, qb, qc = self._sym("q_prev"), self._sym("q"), self._sym("q_next")
        ha, hb = ca.SX.sym("h_prev"), ca.SX.sym("h")
        ua, ub = self._sym("u_prev"), self._sym("u")
        r = del_residual(self, qa, qb, qc, ha, hb, ua, ub)
        return ca.Function("del", [qa, qb, qc, ha, hb, ua, ub], [r])

    @cached_property
    def start_function(self) -> ca.Function:
        """``r(q_0, q_1, h_0, u_0, qdot_0)``: the boundary condition at the start (5.27), thesis (5.57)."""
        q0, q1, u0, v0 = self._sym("q0"), self._sym("q1"), self._sym("u0"), self._sym("qdot0")
        h0 = ca.SX.sym("h0")
        return ca.Function("start", [q0, q1, h0, u0, v0], [start_residual(self, q0, q1, h0, u0, v0)])

    @cached_property
    def end_function(self) -> ca.Function:
        """``r(q_{n-1}, q_n, h_{n-1}, u_{n-1}, qdot_n)``: the boundary condition at the end (5.27), thesis (5.58)."""
        qa, qn, ua, vn = self._sym("q_prev"), self._sym("qn"), self._sym("u_last"), self._sym("qdotn")
        ha = ca.SX.sym("h_last")
        return ca.Function("end", [qa, qn, ha, ua, vn], [end_residual(self, qa, qn, ha, ua, vn)])

    def residual_matrix(self, Q, U, H, qdot0=None, qdotn=None):
        """All DMOC equality constraints at once, a ``dof x (n+1)`` matrix (the thesis' (5.64)-(5.67)).

        Column 0 is the start condition, columns ``1 .. n-1`` the DEL equations at the interior
        nodes (one mapped CasADi function), column ``n`` the end condition.

        Parameters
        ----------
        Q : ``dof x (n+1)`` matrix (DM or SX) of nodes
        U : controls, ``dof x n`` (one per interval, the forces (5.21), thesis (5.61)) or
            ``dof x (n+1)`` (one per node, trapezoidal forces, see :func:`discrete_forces_trapezoid`)
        H : ``1 x n`` row of time steps
        qdot0, qdotn : velocities at the ends (zero: rest to rest)
        """
        Q, U, H = (_matrix(x, name) for x, name in ((Q, "Q"), (U, "U"), (H, "H")))
        n = H.shape[1]
        z = ca.DM.zeros(self.dof)
        v0 = z if qdot0 is None else ca.DM(qdot0)
        vn = z if qdotn is None else ca.DM(qdotn)
        # each interval's D1 Ld and D2 Ld once (both of its nodes' equations use them)
        d1, d2 = self.interval_function.map(n)(Q[:, :-1], Q[:, 1:], H)
        return self.residuals_from_gradients(d1, d2, U, H, self.D2L(Q[:, 0], v0), self.D2L(Q[:, n], vn))

    def residuals_from_gradients(self, d1, d2, U, H, p_start, p_end):
        """The matrix of :meth:`residual_matrix` from the gradients of the discrete Lagrangian.

        ``d1`` and ``d2`` (``dof x n``) hold ``D1 ℒ_d`` and ``D2 ℒ_d`` of every interval, ``p_start``
        and ``p_end`` the continuous momenta ``dL/dqdot`` at the two ends; ``U`` and ``H`` as there.
        The solvers that compute the gradients their own way (from fitted coefficients on fixed
        nodes, on local interpolants of a curve) assemble the equations here.
        """
        d1, d2, U, H = (_matrix(x, name) for x, name in ((d1, "d1"), (d2, "d2"), (U, "U"), (H, "H")))
        n = H.shape[1]
        if U.shape[1] not in (n, n + 1):
            raise ValueError(f"U must have n = {n} or n + 1 columns, got {U.shape[1]}")
        half = ca.repmat(H, self.dof, 1) / 2
        if U.shape[1] == n + 1:
            # trapezoid: F+_{k-1} = (h_{k-1}/2) u_k and F-_k = (h_k/2) u_k, i.e. (5.22) with
            # u_{k-1} and u_k both replaced by the node control u_k
            f_minus, f_plus = half * U[:, :n], half * U[:, 1:]
        else:
            f_minus = f_plus = half * U  # (5.21)
        first = p_start + d1[:, 0] + f_minus[:, 0]  # (5.27)
        last = -p_end + d2[:, n - 1] + f_plus[:, n - 1]  # (5.27)
        if n < 2:
            return ca.horzcat(first, last)
        mid = d2[:, : n - 1] + d1[:, 1:] + f_plus[:, : n - 1] + f_minus[:, 1:]  # (5.22)
        return ca.horzcat(first, mid, last)


def discretize(lagrangian: Lagrangian, dof: int) -> DiscreteMechanics:
    """Differentiate a Lagrangian and its midpoint discretization symbolically (CasADi SX).

    Parameters
    ----------
    lagrangian : callable ``lagrangian(q, qdot)``
        Builds the scalar ``ℒ = T - V`` from two CasADi column vectors of length ``dof`` with
        CasADi-compatible operations (``ca.sin``, ``ca.dot``, indexing ``q[0]``, ...).
    dof : int
        Number of generalized coordinates.

    Returns
    -------
    DiscreteMechanics
        Cached: the same ``(lagrangian, dof)`` gives the same object.

    Examples
    --------
    >>> sys = discretize(lambda q, v: 0.5 * v[0] ** 2 - 0.5 * q[0] ** 2, 1)
    >>> float(sys.Ld(0.0, 0.2, 0.1))   # h (v^2 - qbar^2) / 2 with v = 2, qbar = 0.1
    0.1995
    """
    if not callable(lagrangian):
        raise ValueError(f"lagrangian must be a callable lagrangian(q, qdot), got {lagrangian!r}")
    if isinstance(dof, bool) or not isinstance(dof, (int, np.integer)) or dof < 1:
        raise ValueError(f"dof must be a positive integer, got {dof!r}")
    return _discretize(lagrangian, int(dof))


@lru_cache(maxsize=64)
def _discretize(lagrangian: Lagrangian, dof: int) -> DiscreteMechanics:
    q, v = ca.SX.sym("q", dof), ca.SX.sym("qdot", dof)
    lag = lagrangian(q, v)
    if not isinstance(lag, (ca.SX, ca.MX, ca.DM)):
        lag = ca.SX(lag)
    if isinstance(lag, ca.MX):
        raise ValueError("lagrangian must be built from SX-compatible operations, got an MX expression")
    if lag.shape != (1, 1):
        raise ValueError(f"lagrangian must return a scalar, got shape {lag.shape}")
    p = ca.gradient(lag, v)
    L = ca.Function("L", [q, v], [lag])
    D2L = ca.Function("D2L", [q, v], [p])
    mass = ca.Function("mass", [q, v], [ca.jacobian(p, v)])

    qa, qb, h = ca.SX.sym("qa", dof), ca.SX.sym("qb", dof), ca.SX.sym("h")
    ld = discrete_lagrangian(lambda qq, vv: L(qq, vv), qa, qb, h)
    d1 = ca.gradient(ld, qa)
    d2 = ca.gradient(ld, qb)
    return DiscreteMechanics(
        dof=dof,
        L=L,
        D2L=D2L,
        mass=mass,
        Ld=ca.Function("Ld", [qa, qb, h], [ld]),
        D1Ld=ca.Function("D1Ld", [qa, qb, h], [d1]),
        D2Ld=ca.Function("D2Ld", [qa, qb, h], [d2]),
        D1Ld_jac=ca.Function("D1Ld_jac", [qa, qb, h], [ca.jacobian(d1, qb)]),
    )


def _mechanics(system, dof_hint) -> DiscreteMechanics:
    """Accept a :class:`DiscreteMechanics` or a Lagrangian callable (then ``dof`` from the data)."""
    if isinstance(system, DiscreteMechanics):
        return system
    return discretize(system, int(dof_hint))


def _dof_of(x) -> int:
    if isinstance(x, (ca.SX, ca.MX, ca.DM)):
        return int(x.numel())
    return int(np.asarray(x).size)


def _cas(x):
    """CasADi objects pass through; numbers and arrays become a DM column."""
    if isinstance(x, (ca.SX, ca.MX, ca.DM)):
        return x
    return ca.DM(np.asarray(x, dtype=float).ravel())


def _matrix(x, name: str):
    """A CasADi matrix as it is; numbers as a finite DM (a 1-D array as a row)."""
    if isinstance(x, (ca.SX, ca.MX, ca.DM)):
        return x
    a = reals(x, name)
    return ca.DM(np.atleast_2d(a))


def _value(x, name: str):
    """A CasADi expression as it is; numbers as finite floats (a float, or a float array)."""
    if isinstance(x, (ca.SX, ca.MX, ca.DM)):
        return x
    a = reals(x, name)
    return float(a) if a.ndim == 0 else a


def _step(h, name: str):
    """Time steps: a CasADi expression as it is, numbers positive and finite (a float, or a float array)."""
    if isinstance(h, (ca.SX, ca.MX, ca.DM)):
        return h
    if np.ndim(h) == 0:
        return positive(h, name)
    a = reals(h, name)
    if not np.all(a > 0):
        raise ValueError(f"{name} must be positive finite numbers, got {shown(h)}")
    return a


def _result(x):
    """Numbers in, NumPy out; symbols in, symbols out."""
    if isinstance(x, ca.DM):
        return np.array(x).ravel()
    return x


def del_residual(system, q_prev, q, q_next, h_prev, h, u_prev, u):
    """Forced discrete Euler-Lagrange equation at an interior node ``k`` (5.22), thesis (5.52).

    ``D2 ℒ_d(q_{k-1}, q_k) + D1 ℒ_d(q_k, q_{k+1}) + F^+_{k-1} + F^-_k``, zero along a discrete
    motion. ``h_prev``, ``u_prev`` belong to the interval ``[t_{k-1}, t_k]``, ``h``, ``u`` to
    ``[t_k, t_{k+1}]``.

    Parameters
    ----------
    system : DiscreteMechanics or callable ``lagrangian(q, qdot)``
    q_prev, q, q_next : configurations ``q_{k-1}, q_k, q_{k+1}``
    h_prev, h : time steps of the two intervals
    u_prev, u : controls (generalized forces) on the two intervals

    Returns
    -------
    numpy.ndarray (numeric input) or CasADi expression (symbolic input), length ``dof``.

    Examples
    --------
    For the double integrator ``ℒ = qdot^2/2`` the equation reads
    ``(q_{k+1} - 2 q_k + q_{k-1}) / h^2 = (u_{k-1} + u_k) / 2``; ``q = t^2/2`` with ``u = 1``
    satisfies it:

    >>> L = lambda q, v: 0.5 * v[0] ** 2
    >>> h = 0.1
    >>> bool(abs(del_residual(L, [0.005], [0.02], [0.045], h, h, [1.0], [1.0])).max() < 1e-15)
    True
    """
    sys = _mechanics(system, _dof_of(q))
    _, f_plus_prev = discrete_forces(_cas(u_prev), h_prev)
    f_minus, _ = discrete_forces(_cas(u), h)
    return _result(sys.D2Ld(q_prev, q, h_prev) + sys.D1Ld(q, q_next, h) + f_plus_prev + f_minus)


def start_residual(system, q0, q1, h0, u0, qdot0=None):
    """Boundary condition at the start, ``D2 ℒ(q_0, qdot_0) + D1 ℒ_d(q_0, q_1) + F^-_0`` (5.27), thesis (5.57).

    It says that the discrete momentum ``p_0 = -D1 ℒ_d(q_0, q_1) - F^-_0`` of the left Legendre
    transform (5.25) equals the continuous momentum ``dL/dqdot`` at the prescribed initial
    velocity (zero by default: the motion starts at rest).

    Examples
    --------
    Double integrator started at rest with ``u = 1``: ``q_1 = h^2 / 2``.

    >>> bool(abs(start_residual(lambda q, v: 0.5 * v[0] ** 2, [0.0], [0.005], 0.1, [1.0])).max() < 1e-15)
    True
    """
    sys = _mechanics(system, _dof_of(q0))
    v0 = ca.DM.zeros(sys.dof) if qdot0 is None else qdot0
    f_minus, _ = discrete_forces(_cas(u0), h0)
    return _result(sys.D2L(q0, v0) + sys.D1Ld(q0, q1, h0) + f_minus)


def end_residual(system, q_prev, qn, h, u, qdotn=None):
    """Boundary condition at the end, ``-D2 ℒ(q_n, qdot_n) + D2 ℒ_d(q_{n-1}, q_n) + F^+_{n-1}`` (5.27), thesis (5.58).

    The discrete momentum ``p_n = D2 ℒ_d(q_{n-1}, q_n) + F^+_{n-1}`` of the right Legendre
    transform (5.25) must equal ``dL/dqdot`` at the final velocity (zero: the motion ends at rest).

    Examples
    --------
    >>> bool(abs(end_residual(lambda q, v: 0.5 * v[0] ** 2, [0.995], [1.0], 0.1, [-1.0])).max() < 1e-15)
    True
    """
    sys = _mechanics(system, _dof_of(qn))
    vn = ca.DM.zeros(sys.dof) if qdotn is None else qdotn
    _, f_plus = discrete_forces(_cas(u), h)
    return _result(-sys.D2L(qn, vn) + sys.D2Ld(q_prev, qn, h) + f_plus)


# ============================================================================ numeric helpers
def _as_motion(q, u, h, need_u: bool = True):
    qa = np.asarray(q, dtype=float)
    if qa.ndim == 1:
        qa = qa[:, None]
    if qa.ndim != 2 or qa.shape[0] < 2:
        raise ValueError(f"q must have shape (n+1, dof) with n >= 1, got {np.shape(q)}")
    n, dof = qa.shape[0] - 1, qa.shape[1]
    ha = np.asarray(h, dtype=float)
    ha = np.full(n, float(ha)) if ha.ndim == 0 else ha.ravel()
    if ha.shape != (n,):
        raise ValueError(f"h must be a scalar or have shape ({n},), got {np.shape(h)}")
    if not (np.all(np.isfinite(ha)) and np.all(ha > 0)):
        raise ValueError("time steps h must be positive and finite")
    ua = None
    if need_u:
        ua = np.asarray(u, dtype=float)
        if ua.ndim == 1 and dof == 1:
            ua = ua[:, None]
        if ua.ndim != 2 or ua.shape[1] != dof or ua.shape[0] not in (n, n + 1):
            raise ValueError(
                f"u must have shape ({n}, {dof}) (interval controls) or ({n + 1}, {dof}) (node controls), "
                f"got {np.shape(u)}"
            )
    for name, a in (("q", qa), ("u", ua)):
        if a is not None and not np.all(np.isfinite(a)):
            raise ValueError(f"{name} contains non-finite values")
    return qa, ua, ha


def del_residuals(system, q, u, h, qdot0=None, qdotn=None) -> np.ndarray:
    """Evaluate every DMOC equality constraint along a discrete motion, shape ``(n+1, dof)``.

    Row 0 is the start condition (5.27), thesis (5.57), rows ``1 .. n-1`` the forced DEL equations (5.22) at the
    interior nodes, row ``n`` the end condition (5.27). All zero for a DMOC solution.

    Parameters
    ----------
    system : DiscreteMechanics or callable ``lagrangian(q, qdot)``
    q : (n+1, dof) nodes
    u : (n, dof) interval controls, or (n+1, dof) node controls (trapezoidal forces)
    h : scalar or (n,) time steps
    qdot0, qdotn : velocities at the ends, default zero (rest to rest)

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> q = np.where(t <= 0.5, t**2 / 2, 0.25 - (1 - t) ** 2 / 2)[:, None]   # bang-bang, d = 0.25
    >>> r = del_residuals(lambda q, v: 0.5 * v[0] ** 2, q, [[1.0], [1.0], [-1.0], [-1.0]], 0.25)
    >>> float(abs(r).max()) < 1e-15
    True
    """
    qa, ua, ha = _as_motion(q, u, h)
    sys = _mechanics(system, qa.shape[1])
    r = sys.residual_matrix(ca.DM(qa.T), ca.DM(ua.T), ca.DM(ha).T, qdot0, qdotn)
    return np.array(r).T


def discrete_momenta(system, q, u, h) -> np.ndarray:
    """Momenta at the nodes from the discrete Legendre transforms (5.25), thesis (5.55), (5.56), shape ``(n+1, dof)``.

    ``p_0 = -D1 ℒ_d(q_0, q_1) - F^-_0`` and ``p_k = D2 ℒ_d(q_{k-1}, q_k) + F^+_{k-1}`` for
    ``k >= 1``; at an interior node the two transforms agree exactly when the DEL equation holds.
    Node controls (``u`` of shape (n+1, dof)) use the trapezoidal forces ``F^-_k = (h_k/2) u_k``,
    ``F^+_{k-1} = (h_{k-1}/2) u_k``.

    Examples
    --------
    >>> p = discrete_momenta(lambda q, v: 0.5 * v[0] ** 2, [[0.0], [0.005], [0.02]], [[1.0], [1.0]], 0.1)
    >>> (p[:, 0].round(12) + 0.0).tolist()   # = velocity t for m = 1
    [0.0, 0.1, 0.2]
    """
    qa, ua, ha = _as_motion(q, u, h)
    sys = _mechanics(system, qa.shape[1])
    n = len(ha)
    if len(ua) == n + 1:  # node controls
        f_minus0, f_plus = ha[0] / 2 * ua[0], (ha[:, None] / 2) * ua[1:]
    else:
        f_minus0, f_plus = ha[0] / 2 * ua[0], (ha[:, None] / 2) * ua
    d1 = np.array(sys.D1Ld(qa[0], qa[1], ha[0])).ravel()
    d2 = np.array(sys.D2Ld.map(n)(qa[:-1].T, qa[1:].T, ha[None, :])).T
    return np.vstack([-d1 - f_minus0, d2 + f_plus])


def node_velocities(system, q, u, h) -> np.ndarray:
    """Velocities at the nodes: solve ``dL/dqdot (q_k, qdot_k) = p_k`` for the discrete momenta.

    For a natural mechanical system (``T`` quadratic in ``qdot``) this is ``qdot_k = M(q_k)^{-1} p_k``;
    a few Newton steps handle the general case.

    Returns
    -------
    numpy.ndarray, shape (n+1, dof)

    Examples
    --------
    >>> v = node_velocities(lambda q, v: v[0] ** 2, [[0.0], [0.005], [0.02]], [[2.0], [2.0]], 0.1)
    >>> (v[:, 0].round(12) + 0.0).tolist()
    [0.0, 0.1, 0.2]
    """
    qa, ua, ha = _as_motion(q, u, h)
    sys = _mechanics(system, qa.shape[1])
    p = discrete_momenta(sys, qa, ua, ha)
    m = len(qa)
    v = np.zeros_like(qa)
    d2l = sys.D2L.map(m)
    mass = sys.mass.map(m)
    dof = qa.shape[1]
    for _ in range(4):
        res = p - np.array(d2l(qa.T, v.T)).T
        mm = np.array(mass(qa.T, v.T)).T.reshape(m, dof, dof)  # symmetric per node
        dv = np.linalg.solve(mm, res[..., None])[..., 0]
        v = v + dv
        if np.max(np.abs(dv)) <= 1e-14 * (1 + np.max(np.abs(v))):
            break
    return v


def discrete_inverse_dynamics(system, q, h, qdot0=None, qdotn=None, controls: str = "interval") -> np.ndarray:
    """Controls that make a given discrete motion satisfy the DMOC constraints.

    With the nodes ``q`` and the steps ``h`` fixed, (5.22), (5.27), thesis (5.52), (5.57) and (5.58) are linear in the
    controls. For interval controls ((5.21), the thesis' (5.61)) there are ``n + 1`` equations per
    coordinate for ``n`` unknowns,
    ``(h_{k-1}/2) u_{k-1} + (h_k/2) u_k = -(D2 ℒ_d(q_{k-1}, q_k) + D1 ℒ_d(q_k, q_{k+1}))``,
    solved in the least-squares sense (exactly when the motion is consistent). For node controls
    (trapezoidal forces) each node's equation gives its control directly,
    ``((h_{k-1} + h_k)/2) u_k = -(D2 ℒ_d + D1 ℒ_d)``.

    Used for warm starts and to compare the discrete torques with the continuous inverse dynamics:
    node controls and the node averages ``(u_{k-1} + u_k)/2`` of interval controls converge with
    order 2; the interval controls themselves carry an alternating error of order 1 that the
    boundary conditions leave behind (measured in the tests).

    Parameters
    ----------
    system : DiscreteMechanics or callable ``lagrangian(q, qdot)``
    q : (n+1, dof) nodes;  h : scalar or (n,) time steps
    qdot0, qdotn : velocities at the ends, default zero
    controls : {"interval", "node"}

    Returns
    -------
    numpy.ndarray, shape (n, dof) or (n+1, dof) for node controls

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> q = np.where(t <= 0.5, t**2 / 2, 0.25 - (1 - t) ** 2 / 2)[:, None]
    >>> L = lambda q, v: 0.5 * v[0] ** 2
    >>> discrete_inverse_dynamics(L, q, 0.25)[:, 0].round(9).tolist()
    [1.0, 1.0, -1.0, -1.0]
    >>> (discrete_inverse_dynamics(L, q, 0.25, controls="node")[:, 0].round(9) + 0.0).tolist()
    [1.0, 1.0, 0.0, -1.0, -1.0]
    """
    if controls not in ("interval", "node"):
        raise ValueError(f"controls must be 'interval' or 'node', got {controls!r}")
    qa, _, ha = _as_motion(q, None, h, need_u=False)
    sys = _mechanics(system, qa.shape[1])
    n = len(ha)
    b = -del_residuals(sys, qa, np.zeros((n, qa.shape[1])), ha, qdot0, qdotn)  # residual without forces
    if controls == "node":
        weight = np.concatenate([[ha[0] / 2], (ha[:-1] + ha[1:]) / 2, [ha[-1] / 2]])
        return b / weight[:, None]
    a = np.zeros((n + 1, n))
    idx = np.arange(n)
    a[idx, idx] += ha / 2  # F^-_k enters node k
    a[idx + 1, idx] += ha / 2  # F^+_k enters node k+1
    u, *_ = np.linalg.lstsq(a, b, rcond=None)
    return u


def integrate_del(lagrangian, q0, q1, h: float, n: int, forces=None) -> np.ndarray:
    """March the forced DEL equations (5.22), thesis (5.52): a variational integrator.

    Given ``q_{k-1}`` and ``q_k``, Newton's method solves
    ``D2 ℒ_d(q_{k-1}, q_k) + D1 ℒ_d(q_k, q_{k+1}) + (h/2)(u_{k-1} + u_k) = 0`` for ``q_{k+1}``.

    Parameters
    ----------
    lagrangian : callable ``lagrangian(q, qdot)`` or DiscreteMechanics
    q0, q1 : array_like (dof,)
        The first two nodes.
    h : float
        Time step.
    n : int
        Number of steps; nodes ``q_0 .. q_n`` are returned.
    forces : array_like (n, dof), optional
        Control ``u_k`` on each interval ``[t_k, t_{k+1}]`` (zero if omitted).

    Returns
    -------
    numpy.ndarray, shape (n+1, dof)

    Examples
    --------
    A harmonic oscillator ``ℒ = (qdot^2 - q^2)/2`` started on ``cos t``: after 100 steps of 0.01 s
    the error is of order ``h^2``.

    >>> h = 0.01
    >>> q = integrate_del(lambda q, v: 0.5 * v[0] ** 2 - 0.5 * q[0] ** 2, [1.0], [np.cos(h)], h, 100)
    >>> bool(abs(q[-1, 0] - np.cos(1.0)) < 1e-5)
    True
    """
    q0a = np.atleast_1d(np.asarray(q0, dtype=float))
    q1a = np.atleast_1d(np.asarray(q1, dtype=float))
    if q0a.ndim != 1 or q1a.shape != q0a.shape:
        raise ValueError(f"q0 and q1 must be vectors of equal length, got {np.shape(q0)} and {np.shape(q1)}")
    if not (np.all(np.isfinite(q0a)) and np.all(np.isfinite(q1a))):
        raise ValueError("q0 and q1 must be finite")
    h = positive(h, "h")
    n = count(n, "n", 1, 10_000_000, "integrate in pieces")
    dof = len(q0a)
    if forces is None:
        ua = np.zeros((n, dof))
    else:
        ua = np.asarray(forces, dtype=float).reshape(n, dof) if np.size(forces) == n * dof else None
        if ua is None or not np.all(np.isfinite(ua)):
            raise ValueError(f"forces must be finite with shape ({n}, {dof})")
    sys = _mechanics(lagrangian, dof)
    out = np.empty((n + 1, dof))
    out[0], out[1] = q0a, q1a
    for k in range(1, n):
        qp, qc = out[k - 1], out[k]
        known = np.array(sys.D2Ld(qp, qc, h)).ravel() + h / 2 * (ua[k - 1] + ua[k])
        x = 2 * qc - qp  # extrapolated guess
        for _ in range(50):
            res = np.array(sys.D1Ld(qc, x, h)).ravel() + known
            jac = np.array(sys.D1Ld_jac(qc, x, h)).reshape(dof, dof)
            dx = np.linalg.solve(jac, -res)
            x = x + dx
            if np.max(np.abs(dx)) <= 1e-15 * (1 + np.max(np.abs(x))):
                break
        out[k + 1] = x
    return out
