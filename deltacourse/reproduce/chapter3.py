"""Table 3.1: the D4-500's parameters, thesis beside :class:`~deltacourse.robot.DeltaRobot`."""

from __future__ import annotations

from .._checks import instance
from ..robot import DeltaRobot, thesis_tables
from .report import Row

__all__ = ["table_3_1"]


def table_3_1(robot: DeltaRobot | None = None) -> list[Row]:
    """Table 3.1: the D4-500's parameters as printed beside the fields of :class:`DeltaRobot`.

    Also the plate height with all arms horizontal (the chapter-6 examples' height, which the thesis writes
    −0.34042 m), gravity and the lumped quantities of App. A.1 the dynamics use.

    Parameters
    ----------
    robot : DeltaRobot, optional
        Default: the D4-500.

    Returns
    -------
    list of Row

    Examples
    --------
    >>> home = [r for r in table_3_1() if r.quantity.startswith("home")][0]
    >>> home.thesis, round(home.course, 6)
    (-0.34042, -0.340441)
    """
    robot = DeltaRobot() if robot is None else instance(robot, "robot", DeltaRobot, "a DeltaRobot or None")
    th = thesis_tables()
    t = th["table_3_1"]
    rows = [
        Row("3.1", "L_A (upper arm)", t["L_A_m"], robot.la, "m"),
        Row("3.1", "L_B (forearm)", t["L_B_m"], robot.lb, "m"),
        Row("3.1", "R_A (base centre to motor axis)", t["R_A_m"], robot.ra, "m"),
        Row("3.1", "R_B (plate centre to forearm joint)", t["R_B_m"], robot.rb, "m"),
        Row("3.1", "τ_min", t["tau_min_Nm"], -robot.tau_max, "N m"),
        Row("3.1", "τ_max", t["tau_max_Nm"], robot.tau_max, "N m"),
        Row("3.1", "m_a (upper arm)", t["m_a_kg"], robot.ma, "kg"),
        Row("3.1", "m_b (one forearm rod)", t["m_b_kg"], robot.mb, "kg"),
        Row("3.1", "m_c (travelling plate)", t["m_c_kg"], robot.mc, "kg"),
        Row("3.1", "m_elbow", t["m_elbow_kg"], robot.m_elbow, "kg"),
        Row("3.1", "I_m (motor inertia)", t["I_m_kgm2"], robot.im, "kg m²"),
    ]
    for axis, (lo, hi) in zip("xyz", robot.workspace):
        tl, thi = t[f"workspace_{axis}_mm"]
        rows.append(Row("3.1", f"workspace {axis} min", tl, 1e3 * lo, "mm"))
        rows.append(Row("3.1", f"workspace {axis} max", thi, 1e3 * hi, "mm"))
    rows += [
        Row("3.1", "g", 9.8, robot.g, "m/s²", "not in the table; the thesis' text rounds to 9.8"),
        Row(
            "3.1",
            "home height z (all arms horizontal)",
            th["examples"]["ch6_ex1"]["start"][2],
            robot.home_z,
            "m",
            "−√(L_B² − (R_A − R_B + L_A)²); the thesis writes −0.34042 (ch. 6)",
        ),
        Row(
            "3.1",
            "I_b (arm inertia, App. A.1)",
            None,
            robot.ib,
            "kg m²",
            "derived: I_m + L_A²(m_a/3 + m_elbow + 2r m_b)",
        ),
        Row("3.1", "m_nt (mass moving with the plate)", None, robot.m_nt, "kg", "derived: m_c + 6(1 − r) m_b"),
    ]
    return rows
