"""The Delta robot as a MuJoCo model: its MJCF, the engine's settings, and the assembly of a pose.

The model is a kinematic tree cut open at the plate and closed again by constraints:

* three **arms**, each on a hinge ``motor<i>`` about its motor axis (the joint angle is the course's
  ``theta_i``), an upper arm of uniform mass ``m_a`` with the elbow's ``m_elbow`` at its end, and the motor
  inertia ``I_m`` as the joint's armature;
* per leg one **forearm** body on a universal joint at the elbow (hinges ``swing<i>`` about the elbow axis,
  parallel to the motor axis, and ``tilt<i>`` across it): it stands for the parallelogram's two rods, whose
  centres move alike and which turn alike, so that together they carry the kinetic energy of one body of mass
  ``2 m_b`` without spin about their own axis;
* the **plate** on three slides (a Delta robot's plate only translates), with ``m_c`` and the payload;
* three ``connect`` **equality constraints** that pull the site at each forearm's lower end onto the plate's
  joint ``Q_i = P + R_B e_i`` (1.4).

Twelve joints less nine constraint equations leave the three degrees of freedom of the robot. Two mass
distributions of the forearms are built:

``"lumped"``
    Codourey's hypothesis (App. A.1): each forearm's mass ``2 m_b`` as two points, the share ``rho`` at the
    elbow and ``1 - rho`` at the plate. A rigid body made of two points at the ends of the forearm has the
    kinetic energy ``rho 2 m_b |Edot|²/2 + (1 - rho) 2 m_b |Pdot_i|²/2`` of the lumped masses exactly, so
    this model must reproduce the course's equations. The masses sit on the forearm body itself (centre
    of mass at ``(1 - rho) L_B`` from the elbow, inertia ``2 m_b rho (1 - rho) L_B²`` across it) and not on
    near-massless bodies, which MuJoCo's soft constraints would see as almost no inertia.
``"rods"``
    The rods as they are: uniform, ``2 m_b`` per leg, centre of mass at mid-length, inertia
    ``2 m_b L_B² / 12`` across them: what the hypothesis neglects.

:func:`mjcf` writes the model as MJCF text (MuJoCo's XML), :func:`compiled` compiles it once per robot and
mass distribution, :func:`assemble` puts a pose's closed chain together in the model's coordinates, and
:class:`EngineSettings` holds, with their reasons, the time step, the integrator and the constraints'
softness that :func:`deltacourse.physics.simulate` runs with.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import mujoco
import numpy as np

from .._checks import flag, instance, number, option, positive
from ..control import _Evaluator
from ..kinematics import _E, PHI, _as_batch, fk_symbolic
from ..robot import DeltaRobot, UnreachableError

__all__ = ["FOREARMS", "EngineSettings", "Compiled", "mjcf", "compiled", "assemble", "forearm_inertia"]

#: the two mass distributions of the forearms
FOREARMS = ("lumped", "rods")

#: inertia (kg m²) about a rod's own axis and about an arm's length: MuJoCo needs a positive number; both are
#: zero for slender links, and an arm turns only about its motor axis (so its value there never enters)
_AXIAL = 1e-13


@dataclass(frozen=True)
class EngineSettings:
    """How MuJoCo integrates the robot (the defaults are the course's choice, and why).

    Attributes
    ----------
    timestep : float
        The largest step in s, 1e-4. :func:`~deltacourse.physics.simulate` ends the steps on the plan's nodes,
        where the reference acceleration jumps, and evaluates the control law at every stage of a step.
    integrator : str
        ``"RK4"``: the robot has no damping and no contact, so nothing is stiff for an explicit method, and
        MuJoCo's fourth-order Runge-Kutta method is the accurate one of its integrators (the Euler-type ones are
        of first order). It is also the only one that lets the control law change within a step.
    timeconst, dampratio : float
        ``solref``: a constraint's violation decays like a critically damped spring with this time constant
        (s). Twice the step is the stiffest value MuJoCo accepts (its ``refsafe`` rule); the chains then stay
        closed to a few hundredths of a micrometre along the course's fastest motions.
    impedance : float
        ``solimp``'s ``d0 = dwidth``: the share ``d`` of the constraint's own acceleration that the solver
        enforces, here MuJoCo's largest, 0.9999. The rest, ``1 - d``, lets the unconstrained acceleration
        through, so MuJoCo's accelerations differ from a rigid chain's by a few ``1e-4`` of them
        (:func:`~deltacourse.physics.engine_forward_dynamics`).
    diagexact : bool
        Compute the constraints' inertia ``A = J M^{-1} J^T`` (which scales the softness) exactly at every
        step instead of MuJoCo's estimate from the home pose. Off: on this robot the estimate makes the
        constraints a little stiffer, and the accelerations a little closer to the rigid chain's.

    Examples
    --------
    >>> EngineSettings().integrator, EngineSettings().timestep
    ('RK4', 0.0001)
    """

    timestep: float = 1e-4
    integrator: str = "RK4"
    timeconst: float = 2e-4
    dampratio: float = 1.0
    impedance: float = 0.9999
    diagexact: bool = False

    def __post_init__(self) -> None:
        for name in ("timestep", "timeconst", "dampratio"):
            positive(getattr(self, name), name)
        number(self.impedance, "impedance", 0.0, 1.0, low_open=True, high_open=True)
        option(self.integrator, "integrator", ("Euler", "RK4", "implicit", "implicitfast"))
        flag(self.diagexact, "diagexact")


def _model_arguments(robot: DeltaRobot, forearms: str, settings: EngineSettings | None) -> None:
    """The arguments that choose a model: a DeltaRobot, one of :data:`FOREARMS`, EngineSettings or None."""
    instance(robot, "robot", DeltaRobot, "a DeltaRobot")
    option(forearms, "forearms", FOREARMS)
    if settings is not None:
        instance(settings, "settings", EngineSettings, "an EngineSettings or None")


def forearm_inertia(robot: DeltaRobot, forearms: str) -> tuple[float, float, float]:
    """Mass (kg), centre of mass (m from the elbow) and inertia across the forearm (kg m², about that centre).

    ``"lumped"``: two points, ``2 rho m_b`` at the elbow and ``2 (1 - rho) m_b`` at the plate, so the centre
    lies at ``(1 - rho) L_B`` and the inertia is ``2 m_b rho (1 - rho) L_B²``; ``"rods"``: two uniform rods,
    ``L_B / 2`` and ``2 m_b L_B² / 12``.

    >>> [round(v, 6) for v in forearm_inertia(DeltaRobot(), "lumped")]
    [0.248, 0.133333, 0.008818]
    >>> [round(v, 6) for v in forearm_inertia(DeltaRobot(), "rods")]
    [0.248, 0.2, 0.003307]
    """
    _model_arguments(robot, forearms, None)
    m = 2 * robot.mb
    if forearms == "lumped":
        return m, (1 - robot.r) * robot.lb, m * robot.r * (1 - robot.r) * robot.lb**2
    return m, robot.lb / 2, m * robot.lb**2 / 12


def _rod_home(robot: DeltaRobot) -> np.ndarray:
    """The unit vector from elbow to plate joint at home (all ``theta_i = 0``), in a leg's frame (x out, y along
    the motor axis, z up)."""
    return np.array([robot.rb - robot.ra - robot.la, 0.0, robot.home_z]) / robot.lb


def _quat(axes: np.ndarray) -> str:
    """MJCF quaternion ``w x y z`` of the rotation whose columns are ``axes``."""
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(axes).ravel())
    return " ".join(f"{v:.17g}" for v in q)


def _vec(v) -> str:
    return " ".join(f"{float(x):.17g}" for x in v)


def mjcf(robot: DeltaRobot, forearms: str = "lumped", settings: EngineSettings | None = None) -> str:
    """The robot as MJCF text, MuJoCo's XML model format (see the module's description).

    Every frame is written so that the model's home configuration (all joint values zero) is the assembled
    robot with the arms horizontal. Each forearm body's z axis runs along its rods, from the elbow to the
    plate; the geoms only draw the robot (no contacts, no mass from them).

    Parameters
    ----------
    robot : DeltaRobot
    forearms : {"lumped", "rods"}
    settings : EngineSettings, optional
        Time step, integrator and constraint softness (default: :class:`EngineSettings`).

    Returns
    -------
    str

    Examples
    --------
    >>> text = mjcf(DeltaRobot(), "rods")
    >>> text.count("<connect"), text.count('type="hinge"'), text.count('type="slide"')
    (3, 9, 3)
    """
    _model_arguments(robot, forearms, settings)
    settings = EngineSettings() if settings is None else settings
    m_f, c_f, i_f = forearm_inertia(robot, forearms)
    la, lb = robot.la, robot.lb
    m_arm = robot.ma + robot.m_elbow  # the arm body: a uniform rod and the elbow at its end
    x_arm = (robot.ma * la / 2 + robot.m_elbow * la) / m_arm
    i_arm = robot.ma * la**2 / 12 + robot.ma * (la / 2 - x_arm) ** 2 + robot.m_elbow * (la - x_arm) ** 2
    ez = _rod_home(robot)
    ey = np.array([0.0, 1.0, 0.0])
    frame = np.column_stack([np.cross(ey, ez), ey, ez])  # the forearm's axes in its leg's frame
    solref = f'solref="{settings.timeconst:.17g} {settings.dampratio:.17g}"'
    d = f"{settings.impedance:.17g}"
    solimp = f'solimp="{d} {d} 0.001 0.5 2"'
    legs, sites, connects, motors = [], [], [], []
    for i, phi in enumerate(PHI):
        legs.append(
            f"""
    <body name="arm{i}" pos="{_vec(robot.ra * _E[i])}" quat="{np.cos(phi / 2):.17g} 0 0 {np.sin(phi / 2):.17g}">
      <joint name="motor{i}" type="hinge" axis="0 1 0" armature="{robot.im:.17g}"/>
      <inertial pos="{x_arm:.17g} 0 0" mass="{m_arm:.17g}" diaginertia="{_AXIAL} {i_arm:.17g} {i_arm:.17g}"/>
      <geom type="capsule" fromto="0 0 0 {la:.17g} 0 0" size="0.008" rgba="0.2 0.4 0.8 1"/>
      <body name="forearm{i}" pos="{la:.17g} 0 0" quat="{_quat(frame)}">
        <joint name="swing{i}" type="hinge" axis="0 1 0"/>
        <joint name="tilt{i}" type="hinge" axis="1 0 0"/>
        <inertial pos="0 0 {c_f:.17g}" mass="{m_f:.17g}" diaginertia="{i_f:.17g} {i_f:.17g} {_AXIAL}"/>
        <geom type="capsule" fromto="0 0 0 0 0 {lb:.17g}" size="0.005" rgba="0.8 0.5 0.2 1"/>
        <site name="rod_end{i}" pos="0 0 {lb:.17g}"/>
      </body>
    </body>"""
        )
        sites.append(f'<site name="plate_joint{i}" pos="{_vec(robot.rb * _E[i])}"/>')
        connects.append(f'<connect name="leg{i}" site1="rod_end{i}" site2="plate_joint{i}" {solref} {solimp}/>')
        motors.append(f'<motor name="tau{i}" joint="motor{i}"/>')
    flags = '<flag contact="disable"' + (' diagexact="enable"' if settings.diagexact else "") + "/>"
    return f"""<mujoco model="delta-{forearms}">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option gravity="0 0 {-robot.g:.17g}" timestep="{settings.timestep:.17g}" integrator="{settings.integrator}"
          jacobian="dense">
    {flags}
  </option>
  <default><geom contype="0" conaffinity="0"/></default>
  <worldbody>{"".join(legs)}
    <body name="plate" pos="0 0 {robot.home_z:.17g}">
      <joint name="plate_x" type="slide" axis="1 0 0"/>
      <joint name="plate_y" type="slide" axis="0 1 0"/>
      <joint name="plate_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="{robot.mc + robot.payload:.17g}" diaginertia="1e-6 1e-6 1e-6"/>
      <geom type="cylinder" size="{robot.rb:.17g} 0.004" rgba="0.3 0.3 0.3 1"/>
      {"".join(sites)}
    </body>
  </worldbody>
  <equality>
    {"".join(connects)}
  </equality>
  <actuator>{"".join(motors)}</actuator>
</mujoco>
"""


@dataclass(frozen=True, eq=False)
class Compiled:
    """A compiled model with its data and the indices the closed chain needs.

    Attributes
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
    motor : numpy.ndarray, shape (3,)
        The degrees of freedom of the three motor hinges.
    passive : numpy.ndarray, shape (9,)
        The other nine: the forearms' universal joints and the plate's slides.
    rod_end, plate_joint : numpy.ndarray, shape (3,)
        The sites that each ``connect`` pulls together.
    forearm, plate : numpy.ndarray (3,), int
        The bodies the sites belong to.
    """

    model: mujoco.MjModel
    data: mujoco.MjData
    motor: np.ndarray
    passive: np.ndarray
    rod_end: np.ndarray
    plate_joint: np.ndarray
    forearm: np.ndarray
    plate: int


def compiled(robot: DeltaRobot, forearms: str = "lumped", settings: EngineSettings | None = None) -> Compiled:
    """The model of :func:`mjcf` compiled by MuJoCo, once per robot, mass distribution and settings.

    Examples
    --------
    >>> c = compiled(DeltaRobot(), "lumped")
    >>> c.model.nq, c.model.nv, c.model.neq, c.motor.tolist()
    (12, 12, 3, [0, 3, 6])
    """
    _model_arguments(robot, forearms, settings)
    return _compiled(robot, forearms, settings)


@lru_cache(maxsize=16)
def _compiled(robot: DeltaRobot, forearms: str, settings: EngineSettings | None) -> Compiled:
    settings = EngineSettings() if settings is None else settings
    model = mujoco.MjModel.from_xml_string(mjcf(robot, forearms, settings))

    def ids(kind, names):
        return np.array([mujoco.mj_name2id(model, kind, n) for n in names])

    motor = model.jnt_dofadr[ids(mujoco.mjtObj.mjOBJ_JOINT, [f"motor{i}" for i in range(3)])]
    rod_end = ids(mujoco.mjtObj.mjOBJ_SITE, [f"rod_end{i}" for i in range(3)])
    return Compiled(
        model=model,
        data=mujoco.MjData(model),
        motor=motor,
        passive=np.setdiff1d(np.arange(model.nv), motor),
        rod_end=rod_end,
        plate_joint=ids(mujoco.mjtObj.mjOBJ_SITE, [f"plate_joint{i}" for i in range(3)]),
        forearm=model.site_bodyid[rod_end],
        plate=int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "plate")),
    )


def _assembly_expression(robot: DeltaRobot, theta) -> ca.SX:
    """The joint values of the assembled robot as a CasADi expression of the motor angles (see :func:`assemble`)."""
    p = fk_symbolic(robot, theta)
    home = _rod_home(robot)
    q = []
    for i in range(3):
        c, s = float(np.cos(PHI[i])), float(np.sin(PHI[i]))
        radial = robot.ra + robot.la * ca.cos(theta[i])
        elbow = ca.vertcat(radial * c, radial * s, -robot.la * ca.sin(theta[i]))
        u = (p + robot.rb * ca.DM(_E[i]) - elbow) / robot.lb
        x, y, z = c * u[0] + s * u[1], -s * u[0] + c * u[1], u[2]  # in leg i's frame
        turn = ca.atan2(-z, x) - float(np.arctan2(-home[2], home[0])) - theta[i]
        q += [theta[i], ca.atan2(ca.sin(turn), ca.cos(turn)), -ca.asin(y)]
    return ca.vertcat(*q, p - ca.DM([0.0, 0.0, robot.home_z]))


@lru_cache(maxsize=16)
def _assembly(robot: DeltaRobot) -> tuple[ca.Function, _Evaluator]:
    """:func:`_assembly_expression` as a Function, and an evaluator of it for one state (a few microseconds)."""
    theta, unused = ca.SX.sym("theta", 3), ca.SX.sym("unused", 1)
    function = ca.Function("assemble", [theta, unused], [_assembly_expression(robot, theta)])
    return function, _Evaluator(function, np.zeros(1))


def assemble(robot: DeltaRobot, theta) -> np.ndarray:
    """The model's joint values ``qpos`` of the assembled robot at the motor angles ``theta``.

    The plate is where the forward kinematics (2.6) puts it; forearm ``i`` must point from the elbow ``E_i``
    along ``u = (Q_i - E_i) / L_B``. In leg ``i``'s frame the hinge ``tilt`` turns the rod out of the leg's
    vertical plane, ``u_y = -sin(tilt)``, and the arm's and the swing's rotations about the same axis add up to
    the angle of ``(u_x, u_z)`` in that plane, ``theta_i + swing_i = angle(u) - angle(u_home)``. Evaluated as
    one CasADi function of the course's symbolic kinematics.

    Parameters
    ----------
    robot : DeltaRobot
    theta : array_like, shape (3,) or (n, 3)

    Returns
    -------
    numpy.ndarray, shape (12,) or (n, 12)
        Per leg ``(motor, swing, tilt)``, then the plate's displacement from home.

    Raises
    ------
    deltacourse.UnreachableError
        Where the angles have no assembly.

    Examples
    --------
    >>> bool(np.allclose(assemble(DeltaRobot(), [0.0, 0.0, 0.0]), 0.0, atol=1e-15))
    True
    """
    instance(robot, "robot", DeltaRobot, "a DeltaRobot")
    th, single = _as_batch(theta, "theta")
    function, one = _assembly(robot)
    if len(th) == 1:
        q = one(th[0])[0][None]
    else:
        q = np.array(function.map(len(th))(th.T, 0.0)).T
    bad = ~np.all(np.isfinite(q), axis=1)
    if np.any(bad):
        robot.fk(th[bad])  # raises the UnreachableError that names the angles
        raise UnreachableError(f"no assembly for theta {th[bad][0].tolist()}")
    return q[0] if single else q
