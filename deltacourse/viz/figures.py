"""The course's 2-D figures, drawn with matplotlib's object-oriented API.

The legs in side, front or top view, workspace slices coloured by the conditioning of the
Jacobian, planning scenes in the plate's plane (obstacles, roadmaps, clearances, paths, a zoomed
inset), and joint angles and torques against time. Every function draws into the axes it is
given, or into a new figure when given ``None``; none of them chooses a backend.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import patches, ticker
from matplotlib.collections import LineCollection

from .._checks import array, count, nonnegative, positive, reals
from ..robot import DeltaRobot
from .links import _T
from .obstacles import _obstacle_kind, _path_points, _radius, _xy


def _axes(ax):
    """``ax``, or the axes of a new pyplot figure when ``ax`` is None."""
    if ax is None:
        _, ax = plt.subplots()
    return ax


_VIEWS = {"side": (0, 2), "front": (1, 2), "top": (0, 1)}
_AXIS_NAMES = "xyz"
_LEG_COLORS = ("C0", "C1", "C2")


def plot_robot_2d(ax, robot: DeltaRobot, theta, view: str = "side", half_width: float = 0.025, **kw):
    """A line drawing of the robot at joint angles ``theta`` projected on a coordinate plane.

    Parameters
    ----------
    ax : matplotlib.axes.Axes or None
        Where to draw; a new figure when None.
    robot : DeltaRobot
    theta : array_like, shape (3,)
    view : {"side", "front", "top"}
        Projection on the x-z, y-z or x-y plane.
    half_width : float
        Half width of the forearm parallelograms in m.
    **kw
        Passed to the plot of the upper arms (e.g. ``alpha``).

    Returns
    -------
    matplotlib.axes.Axes
        ``ax``, or the new axes, with the base, the three legs and the plate drawn.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = plot_robot_2d(Figure().add_subplot(), DeltaRobot(), [0.1, 0.2, 0.3], view="top")
    >>> ax.get_xlabel()
    'x [m]'
    """
    if view not in _VIEWS:
        raise ValueError(f"view must be one of {sorted(_VIEWS)}, got {view!r}")
    ax = _axes(ax)
    a, b = _VIEWS[view]
    th = np.asarray(theta, dtype=float)
    p = robot.fk(th)
    f, j, pj = robot.motor_points(), robot.elbows(th), robot.plate_joints(p)
    # base: hexagon in top view, a bar at z = 0 otherwise
    if view == "top":
        ang = np.deg2rad(np.arange(30, 391, 60))
        rr = robot.ra + 0.055
        ax.fill(rr * np.cos(ang), rr * np.sin(ang), color="0.85", zorder=0)
    else:
        half = robot.ra + 0.055
        ax.plot([-half, half], [0.0, 0.0], color="0.3", lw=4, solid_capstyle="butt", zorder=1)
    for i in range(3):
        c = _LEG_COLORS[i]
        ax.plot([f[i, a], j[i, a]], [f[i, b], j[i, b]], color=c, lw=3, label=f"leg {i + 1}", **kw)
        for s in (-1.0, 1.0):
            q0 = j[i] + s * half_width * _T[i]
            q1 = pj[i] + s * half_width * _T[i]
            ax.plot([q0[a], q1[a]], [q0[b], q1[b]], color=c, lw=1)
        ax.plot([f[i, a]], [f[i, b]], "o", color="0.2", ms=5)
        ax.plot([j[i, a]], [j[i, b]], "o", color=c, ms=4)
    tri = np.vstack([pj, pj[:1]])
    ax.fill(tri[:, a], tri[:, b], color="0.45", alpha=0.6)
    ax.plot([p[a]], [p[b]], "+", color="k", ms=10, mew=2)
    ax.set_xlabel(f"{_AXIS_NAMES[a]} [m]")
    ax.set_ylabel(f"{_AXIS_NAMES[b]} [m]")
    ax.set_aspect("equal", adjustable="datalim")
    return ax


def plot_workspace_slice(
    ax,
    robot: DeltaRobot,
    z: float,
    n: int = 81,
    half_width: float | None = None,
    cond_max: float = 10.0,
    cmap: str = "viridis",
    show_box: bool = True,
    colorbar: bool = True,
):
    """The reachable region on the plane ``z`` coloured by the condition number of ``J``.

    Uses :meth:`DeltaRobot.workspace_slice`; unreachable points stay blank, the boundary of the
    reachable set is drawn black, the workspace box of Table 3.1 dashed.

    Parameters
    ----------
    ax : matplotlib.axes.Axes or None
    robot : DeltaRobot
    z : float
        Height of the slice in m.
    n : int
        Grid points per axis.
    half_width : float, optional
        Half width of the square sampled (default: the robot's full reach).
    cond_max : float
        Upper end of the colour scale (larger values are clipped).
    cmap : str
        Colour map.
    show_box : bool
        Draw the workspace box's x-y rectangle.
    colorbar : bool
        Add a colour bar.

    Returns
    -------
    matplotlib.axes.Axes
        ``ax`` with the colour map of ``cond(J)``, titled with the height ``z``.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = plot_workspace_slice(Figure().add_subplot(), DeltaRobot(), -0.4, n=11)
    >>> ax.get_title()
    'z = -0.400 m'
    """
    ax = _axes(ax)
    data = robot.workspace_slice(z, n, half_width)
    cond = np.ma.masked_invalid(data["cond"])
    mesh = ax.pcolormesh(data["x"], data["y"], cond, cmap=cmap, vmin=1.0, vmax=cond_max, shading="auto")
    if data["reachable"].any() and not data["reachable"].all():
        reach = data["reachable"].astype(float)
        ax.contour(data["x"], data["y"], reach, levels=[0.5], colors="k", linewidths=1)
    if show_box:
        (x0, x1), (y0, y1) = np.asarray(robot.workspace, dtype=float)[:2]
        ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], "k--", lw=1, label="workspace box")
    if colorbar:
        ax.figure.colorbar(mesh, ax=ax, label="cond(J)")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"z = {z:.3f} m")
    ax.set_aspect("equal")
    return ax


def plot_obstacles(ax, obstacles: Iterable[Any], color: str = "tab:red", alpha: float = 0.45, **kw):
    """Draw 2-D obstacles: rectangles (``.lower``, ``.upper``) and circles (``.center``, ``.radius``).

    Parameters
    ----------
    ax : matplotlib.axes.Axes or None
    obstacles : iterable
        Rectangles and circles, duck-typed (see :mod:`.obstacles`).
    color : str
        Fill colour of the patches.
    alpha : float
        Their opacity.
    **kw
        Passed to each patch (e.g. ``hatch``, ``zorder``).

    Returns
    -------
    matplotlib.axes.Axes
        ``ax`` with one patch per obstacle, its view scaled to show them.

    Examples
    --------
    >>> from types import SimpleNamespace as NS
    >>> from matplotlib.figure import Figure
    >>> obs = [NS(lower=(0, 0), upper=(0.02, 0.05)), NS(center=(-0.05, 0.0), radius=0.02)]
    >>> len(plot_obstacles(Figure().add_subplot(), obs).patches)
    2
    """
    ax = _axes(ax)
    for obs in obstacles:
        if _obstacle_kind(obs) == "box":
            lo, hi = _xy(obs, "lower")[:2], _xy(obs, "upper")[:2]
            patch = patches.Rectangle(tuple(lo), hi[0] - lo[0], hi[1] - lo[1], color=color, alpha=alpha, **kw)
        else:
            c = _xy(obs, "center")[:2]
            patch = patches.Circle(tuple(c), _radius(obs), color=color, alpha=alpha, **kw)
        ax.add_patch(patch)
    ax.set_aspect("equal")
    ax.autoscale_view()
    return ax


def plot_scene(
    ax,
    obstacles: Iterable[Any] = (),
    start=None,
    goal=None,
    bounds=None,
    *,
    lim: float | tuple = 0.115,
    title: str = "",
    labels: bool = False,
    ticks: float = 0.05,
):
    """A planning scene in the plate's plane: the workspace box, obstacles, start (circle), goal (star).

    Parameters
    ----------
    ax : matplotlib.axes.Axes or None
    obstacles : iterable
        Rectangles, circles or polygons of :mod:`deltacourse.planning`.
    start, goal : array_like, optional
        Only their x-y coordinates are drawn.
    bounds : ((xmin, xmax), (ymin, ymax)), optional
        Drawn as a dashed box.
    lim : float or ((x0, x1), (y0, y1))
        Half-width of a centred square window, or the window itself.
    title : str
    labels : bool
        Write "start" and "goal" beside the markers.
    ticks : float
        Distance of the major ticks (m).

    Returns
    -------
    matplotlib.axes.Axes
        ``ax``, showing the window ``lim`` at equal scales with ticks every ``ticks`` m.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from deltacourse.planning import Rectangle, WORKSPACE_XY
    >>> ax = plot_scene(Figure().add_subplot(), [Rectangle((0, 0), (0.02, 0.02))], (-0.05, 0), (0.05, 0),
    ...                 WORKSPACE_XY, title="Example")
    >>> len(ax.patches), ax.get_title()
    (2, 'Example')
    """
    ax = _axes(ax)
    if bounds is not None:
        (x0, x1), (y0, y1) = array(bounds, "bounds", (2, 2))
        ax.add_patch(patches.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ls="--", color="0.5", lw=1))
    plot_obstacles(ax, obstacles)
    if start is not None:
        start = _path_points([reals(start, "start").ravel()], "start")[0]
        ax.plot(*start[:2], "ko", mfc="white", ms=8, mew=2, zorder=5)
        if labels:
            ax.annotate("start", start[:2], xytext=(6, -12), textcoords="offset points")
    if goal is not None:
        goal = _path_points([reals(goal, "goal").ravel()], "goal")[0]
        ax.plot(*goal[:2], "k*", ms=13, zorder=5)
        if labels:
            ax.annotate("goal", goal[:2], xytext=(-30, 8), textcoords="offset points")
    (xl, yl) = ((-lim, lim), (-lim, lim)) if np.isscalar(lim) else lim
    ax.set(xlim=xl, ylim=yl, xlabel="x [m]", ylabel="y [m]", title=title)
    ax.set_aspect("equal")
    ax.xaxis.set_major_locator(ticker.MultipleLocator(ticks))
    ax.yaxis.set_major_locator(ticker.MultipleLocator(ticks))
    return ax


def plot_links(ax, a, b, **kw):
    """Draw the segments ``a[i]``–``b[i]`` (e.g. a roadmap's edges) as one line collection.

    >>> from matplotlib.figure import Figure
    >>> ax = plot_links(Figure().add_subplot(), [[0, 0], [1, 0]], [[1, 1], [1, 2]], colors="0.5")
    >>> len(ax.collections[0].get_segments())
    2
    """
    a, b = _path_points(a, "a", empty=True), _path_points(b, "b", empty=True)  # no links: nothing drawn
    if len(a) != len(b):
        raise ValueError(f"a and b must hold as many points, got {len(a)} and {len(b)}")
    ax = _axes(ax)
    segs = np.stack([a[:, :2], b[:, :2]], axis=1)
    ax.add_collection(LineCollection(segs, **kw))
    return ax


def plot_clearance(ax, obstacles: Iterable[Any], clearance: float, lim: float = 0.115, n: int = 461, **kw):
    """Outline of the obstacles grown by ``clearance``: the level set {signed distance = clearance}.

    >>> from matplotlib.figure import Figure
    >>> from deltacourse.planning import Circle
    >>> cs = plot_clearance(Figure().add_subplot(), [Circle((0, 0), 0.02)], 0.01, n=101)
    >>> [float(v) for v in cs.levels]
    [0.01]
    """
    obstacles = list(obstacles)
    if not obstacles:
        raise ValueError("plot_clearance needs at least one obstacle")
    clearance, lim = nonnegative(clearance, "clearance"), positive(lim, "lim")
    n = count(n, "n", 2, 2001, "a finer grid than the screen's pixels shows nothing more")
    ax = _axes(ax)
    u = np.linspace(-lim, lim, n)
    X, Y = np.meshgrid(u, u)
    pts = np.column_stack([X.ravel(), Y.ravel()])
    d = np.min([o.signed_distance(pts) for o in obstacles], axis=0).reshape(X.shape)
    kw.setdefault("colors", "tab:red")
    kw.setdefault("linewidths", 1)
    return ax.contour(X, Y, d, levels=[clearance], **kw)


def zoom_inset(ax, obstacles: Iterable[Any], margin: float = 0.02, loc=(0.56, 0.04, 0.42, 0.42), window=None):
    """A magnified copy of a scene around its obstacles, drawn as an inset of ``ax`` (lower right).

    The window is the obstacles' bounding box grown by ``margin`` (m) on every side, unless
    ``window`` gives it; a frame on ``ax`` marks it. Draw the paths into both axes
    (``for a in (ax, axi): a.plot(...)``).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The scene, e.g. from :func:`plot_scene`.
    obstacles : iterable
        Rectangles and circles of :mod:`deltacourse.planning`.
    margin : float
        Space around the obstacles, m.
    loc : (x0, y0, width, height)
        Place of the inset in axes coordinates.
    window : ((x0, x1), (y0, y1)), optional
        The part of the plane to magnify, m (e.g. the side of a disc that a path passes).

    Returns
    -------
    matplotlib.axes.Axes
        The inset.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from deltacourse.planning import Rectangle
    >>> axi = zoom_inset(Figure().add_subplot(), [Rectangle((0, 0), (0.02, 0.02))], margin=0.01)
    >>> [round(float(v), 3) for v in (*axi.get_xlim(), *axi.get_ylim())]
    [-0.01, 0.03, -0.01, 0.03]
    >>> [float(v) for v in zoom_inset(Figure().add_subplot(), [], window=((0, 1), (2, 3))).get_ylim()]
    [2.0, 3.0]
    """
    obstacles = list(obstacles)
    margin = nonnegative(margin, "margin")
    if window is None and not obstacles:
        raise ValueError("zoom_inset needs obstacles to zoom on, or a window")
    lo, hi = [], []
    for obs in obstacles if window is None else ():
        if _obstacle_kind(obs) == "box":
            lo.append(_xy(obs, "lower")[:2])
            hi.append(_xy(obs, "upper")[:2])
        else:
            c, r = _xy(obs, "center")[:2], _radius(obs)
            lo.append(c - r)
            hi.append(c + r)
    if window is None:
        (x0, y0), (x1, y1) = np.min(lo, axis=0) - margin, np.max(hi, axis=0) + margin
    else:
        (x0, x1), (y0, y1) = window
    axi = ax.inset_axes(loc)
    plot_obstacles(axi, obstacles)
    axi.set(xlim=(x0, x1), ylim=(y0, y1), xticks=[], yticks=[])
    axi.set_aspect("equal")
    ax.indicate_inset_zoom(axi, edgecolor="0.4")
    return axi


def plot_path_2d(ax, points, endpoints: bool = True, **kw):
    """Draw a planar path (the x-y columns of ``points``), with start and goal marked.

    Parameters
    ----------
    ax : matplotlib.axes.Axes or None
    points : array_like, shape (k, 2) or (k, 3)
    endpoints : bool
        Mark the start (circle) and goal (star).
    **kw
        Passed to ``ax.plot`` (e.g. ``color``, ``label``).

    Returns
    -------
    matplotlib.axes.Axes
        ``ax``; the path is drawn with ``kw``, its colour shared by the start and goal markers.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = plot_path_2d(Figure().add_subplot(), [[0, 0], [0.1, 0.05], [0.2, 0]], label="PRM")
    >>> ax.lines[0].get_label()
    'PRM'
    """
    pts = _path_points(points)
    ax = _axes(ax)
    kw.setdefault("lw", 2)
    (line,) = ax.plot(pts[:, 0], pts[:, 1], **kw)
    if endpoints and len(pts):
        c = line.get_color()
        ax.plot(pts[0, 0], pts[0, 1], "o", color=c, ms=7, mfc="white", mew=2)
        ax.plot(pts[-1, 0], pts[-1, 1], "*", color=c, ms=12)
    ax.set_aspect("equal", adjustable="datalim")
    return ax


def plot_joint_trajectory(
    axes,
    t,
    theta,
    tau=None,
    tau_max=None,
    theta_limits=None,
    degrees: bool = True,
):
    """Joint angles (and torques) against time, limits dashed.

    Parameters
    ----------
    axes : Axes, sequence of Axes, or None
        One axes for the angles, or two for angles and torques; a new figure when None (two
        rows if ``tau`` is given).
    t : array_like, shape (m,)
        Times in s.
    theta : array_like, shape (m, 3)
        Motor angles in rad.
    tau : array_like, shape (m, 3), optional
        Motor torques in N m.
    tau_max : float or array_like (3,), optional
        Torque limit, drawn dashed at ``+-tau_max``.
    theta_limits : (float, float), optional
        Angle limits in rad, drawn dashed.
    degrees : bool
        Plot angles in degrees.

    Returns
    -------
    list of matplotlib.axes.Axes
        The axes drawn into: the angles', then the torques' when ``tau`` is given.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> fig = Figure()
    >>> axs = fig.subplots(2, 1, sharex=True)
    >>> t = np.linspace(0, 1, 5)
    >>> out = plot_joint_trajectory(axs, t, np.zeros((5, 3)), tau=np.ones((5, 3)), tau_max=35.2)
    >>> [len(ax.lines) for ax in out]
    [3, 5]
    """
    tt = reals(t, "t").ravel()
    th = reals(theta, "theta")
    if not tt.size:
        raise ValueError("t is empty: there is nothing to draw")
    if th.shape != (tt.size, 3):
        raise ValueError(f"theta must have shape ({tt.size}, 3), got {th.shape}")
    rows = 2 if tau is not None else 1
    if axes is None:
        _, axs = plt.subplots(rows, 1, sharex=True, squeeze=False, figsize=(6.4, 2.4 * rows + 0.6))
        axes_list = list(axs[:, 0])
    elif hasattr(axes, "plot"):
        axes_list = [axes]
    else:
        axes_list = list(np.asarray(axes, dtype=object).ravel())
    if tau is not None and len(axes_list) < 2:
        raise ValueError("torques need a second axes")
    scale = 180.0 / np.pi if degrees else 1.0
    unit = "deg" if degrees else "rad"
    ax = axes_list[0]
    for i in range(3):
        ax.plot(tt, th[:, i] * scale, color=_LEG_COLORS[i], label=rf"$\theta_{i + 1}$")
    if theta_limits is not None:
        for lim in theta_limits:
            ax.axhline(lim * scale, color="0.3", ls="--", lw=1)
    ax.set_ylabel(f"angle [{unit}]")
    ax.legend(loc="best", fontsize="small", ncol=3)
    if tau is not None:
        tq = reals(tau, "tau")
        if tq.shape != (tt.size, 3):
            raise ValueError(f"tau must have shape ({tt.size}, 3), got {tq.shape}")
        ax2 = axes_list[1]
        for i in range(3):
            ax2.plot(tt, tq[:, i], color=_LEG_COLORS[i], label=rf"$\tau_{i + 1}$")
        if tau_max is not None:
            lims = np.unique(np.atleast_1d(reals(tau_max, "tau_max")))
            for lim in lims:
                ax2.axhline(lim, color="0.3", ls="--", lw=1)
                ax2.axhline(-lim, color="0.3", ls="--", lw=1)
        ax2.set_ylabel("torque [N m]")
        ax2.legend(loc="best", fontsize="small", ncol=3)
    axes_list[-1 if tau is not None else 0].set_xlabel("time [s]")
    return axes_list[: 2 if tau is not None else 1]
