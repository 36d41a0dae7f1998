"""Where the links of the Delta robot are: one homogeneous transform per moving link.

Geometry follows :mod:`deltacourse.robot`: base frame at the centre of the fixed base, ``z`` up,
the plate below. Each leg ``i`` has a radial unit vector ``e_i`` and a tangent ``t_i`` (the motor
axis). meshcat (three.js) cylinders lie along their local y-axis, so a link from ``A`` to ``B``
gets a frame whose y-axis points from ``A`` to ``B``. The 3-D scenes (:mod:`.scene3d`) send these
transforms; the side and top views (:mod:`.figures`) use the same ``t_i``.
"""

from __future__ import annotations

import numpy as np

from .._checks import point
from ..robot import PHI, DeltaRobot

_E = np.stack([np.cos(PHI), np.sin(PHI), np.zeros(3)], axis=1)  # e_i, radial
_T = np.stack([-np.sin(PHI), np.cos(PHI), np.zeros(3)], axis=1)  # t_i, tangent = motor axis


def _frame_y_to(d: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Rotation whose y-axis is ``d`` and whose x-axis is ``ref`` made orthogonal to ``d``.

    meshcat (three.js) cylinders are along their local y-axis; a link from A to B gets this
    rotation with ``d = (B - A)/|B - A|``.
    """
    y = d / np.linalg.norm(d)
    x = ref - (ref @ y) * y
    nx = np.linalg.norm(x)
    if nx < 1e-9:  # ref parallel to d: any perpendicular will do
        x = np.cross(y, [0.0, 0.0, 1.0] if abs(y[2]) < 0.9 else [1.0, 0.0, 0.0])
        nx = np.linalg.norm(x)
    x = x / nx
    z = np.cross(x, y)
    return np.stack([x, y, z], axis=1)


def _homogeneous(rot: np.ndarray, pos) -> np.ndarray:
    """The 4 x 4 homogeneous transform with rotation ``rot`` and translation ``pos``."""
    out = np.eye(4)
    out[:3, :3] = rot
    out[:3, 3] = pos
    return out


def _link(a: np.ndarray, b: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Transform of a y-axis link (cylinder or box) centred between ``a`` and ``b``."""
    return _homogeneous(_frame_y_to(b - a, ref), (a + b) / 2)


_ROT_X90 = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])  # local y -> world z


def link_transforms(robot: DeltaRobot, theta, half_width: float = 0.025) -> dict[str, np.ndarray]:
    """Homogeneous transforms (base frame) of the moving links for joint angles ``theta``.

    Keys are paths below the robot's prefix: ``upper_arm_i`` (local y from ``F_i`` to ``E_i``,
    local x along the motor axis ``t_i``), ``elbow_i`` (at ``E_i``, local y along ``t_i``),
    ``forearm_i_a`` / ``forearm_i_b`` (local y from ``E_i -/+ w t_i`` to ``P_i -/+ w t_i``) and
    ``plate`` (a pure translation to the plate centre ``P = fk(theta)``), for ``i = 1, 2, 3``.

    Parameters
    ----------
    robot : DeltaRobot
    theta : array_like, shape (3,)
        Motor angles in rad.
    half_width : float
        Half the width ``w`` of the forearm parallelograms in m.

    Returns
    -------
    dict of str to numpy.ndarray (4, 4)

    Examples
    --------
    >>> robot = DeltaRobot()
    >>> T = link_transforms(robot, [0.0, 0.0, 0.0])
    >>> np.allclose(T["plate"][:3, 3], robot.fk([0.0, 0.0, 0.0]))
    True
    >>> arm = T["upper_arm_1"]  # centre of the arm, y-axis along it
    >>> np.allclose(arm[:3, 3] + arm[:3, 1] * robot.la / 2, robot.elbows([0, 0, 0])[0])
    True
    """
    th = point(theta, "theta", 3, "three joint angles")
    p = robot.fk(th)
    f = robot.motor_points()
    j = robot.elbows(th)
    pj = robot.plate_joints(p)
    out: dict[str, np.ndarray] = {}
    for i in range(3):
        n = i + 1
        t = _T[i]
        out[f"upper_arm_{n}"] = _link(f[i], j[i], t)
        out[f"elbow_{n}"] = _homogeneous(_frame_y_to(t, _E[i]), j[i])
        for side, s in (("a", -1.0), ("b", 1.0)):
            a = j[i] + s * half_width * t
            b = pj[i] + s * half_width * t
            out[f"forearm_{n}_{side}"] = _link(a, b, t)
    out["plate"] = _homogeneous(np.eye(3), p)
    return out
