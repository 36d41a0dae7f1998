"""Tables 5.1 and 5.2: time-optimal motion along the spiral and the helix, every method of chapter 5."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import examples
from .._checks import flag, instance
from ..robot import DeltaRobot, thesis_tables
from ..trajectory import dmoc, dp_joint, dp_path, phase_plane, select_reference_joint
from .report import Row, _num

__all__ = ["tables_5"]

_N_PATH = {1: 50, 2: 80}  # n of Tables 5.1 and 5.2 (DP grids n x n)
_TIME_NOTE_5 = "times ≈ ½ of the thesis': Table 3.1 as printed; see ch. 5"


@dataclass(frozen=True)
class _Chapter5Runs:
    """Every method of chapter 5 on one thesis path with ``n`` intervals."""

    n: int
    criterion_joint: int
    sums: np.ndarray
    by_reference: dict
    dp_path_time: float
    phase_plane_time: float
    dmoc_time: float | None


def _chapter5_runs(k: int, robot: DeltaRobot) -> _Chapter5Runs:
    n = _N_PATH[k]
    path = examples.spiral_path(robot) if k == 1 else examples.path2(robot)
    jp = path.joint_path(robot)
    crit, sums = select_reference_joint(robot, jp, n)
    dpj = dp_joint(robot, jp, n_s=n, n_v=n, reference="all")
    dm = dmoc(robot, jp, n=n)
    return _Chapter5Runs(
        n,
        crit,
        sums,
        dpj.info["by_reference"],
        dp_path(robot, jp, n_s=n, n_v=n).total_time,
        phase_plane(robot, jp, n=n).total_time,
        dm.total_time if dm.converged else None,
    )


def _joint_dp_rows(table: str, th: dict, runs: _Chapter5Runs, recon: str) -> list[Row]:
    """DP in joint space with each reference joint, the sums of criterion (5.44) and its choice."""
    dpj = th["dp_joint"]
    rows = [
        Row(table, f"DP joint space, reference joint {i}", dpj["cost_s"][i - 1], _num(runs.by_reference.get(i)), "s",
            f"{_TIME_NOTE_5}; {recon}" if i == 1 else "")
        for i in (1, 2, 3)
    ]  # fmt: skip
    rows += [
        Row(table, f"Σ|Δq| of joint {i}", dpj["sum_abs_dq"][i - 1], float(runs.sums[i - 1]), "rad",
            "the thesis gives no unit; the paths are reconstructions" if i == 1 else "")
        for i in (1, 2, 3)
    ]  # fmt: skip
    return rows + [
        Row(table, "criterion (5.44): reference joint", dpj["criterion_joint"], runs.criterion_joint, "index",
            "the smallest Σ|Δq|"),
        Row(table, "DP joint space, criterion's joint", dpj["cost_s"][dpj["criterion_joint"] - 1],
            _num(runs.by_reference.get(runs.criterion_joint)), "s", "the other joints by (5.42), as the thesis"),
    ]  # fmt: skip


def _method_rows(table: str, th: dict, runs: _Chapter5Runs) -> list[Row]:
    """DP with the path parameter, the phase-plane method, DMOC, and the mean and spread of the four."""
    n = runs.n
    four = [v for v in (_num(runs.by_reference.get(runs.criterion_joint)), runs.dp_path_time,
                        runs.phase_plane_time, runs.dmoc_time) if v is not None]  # fmt: skip
    return [
        Row(table, "DP path parameter", th["dp_path_s"], runs.dp_path_time, "s",
            f"{n} × {n} grid; ṡ grid up to the reachable peak, not 5 m/s"),
        Row(table, "phase-plane", th["phase_plane_s"], runs.phase_plane_time, "s",
            "bang-bang on its nodes (grid optimum: 5.7)"),
        Row(table, "DMOC", th["dmoc_s"], _num(runs.dmoc_time), "s",
            "torques and one time step h as the thesis; the nodes move along the path (ch. 5)"),
        Row(table, "mean of the four methods", th["mean_s"], float(np.mean(four)), "s",
            "DP joint (criterion's joint), DP path, phase-plane, DMOC"),
        Row(table, "std of the four methods (ddof = 0)", th["std_s"], float(np.std(four)), "s"),
    ]  # fmt: skip


def _table_5_example(k: int, quick: bool, robot: DeltaRobot) -> list[Row]:
    table, th = f"5.{k}", thesis_tables()[f"table_5_{k}"]
    recon = {1: "course: Archimedean spiral, 0.799 m (ch. 5)", 2: "course: helix in the workspace, 0.600 m (ch. 5)"}[k]
    runs = _chapter5_runs(k, robot)
    rows = _joint_dp_rows(table, th, runs, recon) + _method_rows(table, th, runs)
    if not quick:
        ref = phase_plane(robot, examples.spiral_path(robot) if k == 1 else examples.path2(robot), n=1000)
        rows.append(
            Row(table, "phase-plane, N = 1000 (≈ continuous optimum)", None, ref.total_time, "s", "not in the thesis")
        )
    return rows


def tables_5(quick: bool = False, robot: DeltaRobot | None = None) -> list[Row]:
    """Tables 5.1 and 5.2: every method of ch. 5 on the spiral (n = 50) and the helix (n = 80).

    DP in joint space with each reference joint (and the criterion's pick), the criterion's sums Σ|Δq|
    (rad), DP with the path parameter (n × n grid), the phase-plane method and DMOC, all on the thesis'
    discretization, and the mean and population standard deviation of the four methods as the thesis
    takes them.

    Parameters
    ----------
    quick : bool
        Leave out the phase-plane reference at n = 1000 (the thesis' grids are kept: they are cheap).
    robot : DeltaRobot, optional
        Default: the D4-500.

    Returns
    -------
    list of Row
    """
    quick = flag(quick, "quick")
    robot = DeltaRobot() if robot is None else instance(robot, "robot", DeltaRobot, "a DeltaRobot or None")
    return _table_5_example(1, quick, robot) + _table_5_example(2, quick, robot)
