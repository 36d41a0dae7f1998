"""The Delta robot's 3-D scene in meshcat: the robot, the view, obstacles, paths, and animations.

:class:`DeltaScene` draws the robot into any meshcat visualizer, recorded or live;
:func:`pose_scene` and :func:`animate` build a whole recorded :class:`~.recording.Scene` (robot,
camera, obstacles, paths) in one call. In the scenes the meshcat root ``/meshcat`` is shifted up
so that the middle of the workspace sits at the viewer's orbit centre; every link transform is
sent in the base frame, relative to that root.

Examples
--------
>>> scene = pose_scene(DeltaRobot(), [0.2, 0.4, 0.3])
>>> html = scene.to_html()
>>> html.startswith("<!DOCTYPE html>") and "MeshCat.Viewer" in html
True
>>> scene._repr_html_().startswith("<iframe")
True
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import meshcat.animation as mca
import meshcat.geometry as g
import numpy as np

from .._checks import instance, nonnegative, number, point, positive, reals, work
from ..robot import DeltaRobot
from .links import _E, _ROT_X90, _T, _frame_y_to, _homogeneous, link_transforms
from .obstacles import _obstacle_kind, _path_points, _radius, _xy
from .recording import Scene

#: the most frames of an animation (some minutes of playback at 30 frames per second)
MAX_FRAMES = 20_000

#: colours of the scene (hex RGB)
COLORS = {
    "base": 0x4A4F57,
    "motor": 0x24272B,
    "upper_arm": 0xE07B00,
    "elbow": 0x6B6F76,
    "forearm": 0xB8BEC6,
    "plate": 0x2F6DB5,
    "tcp": 0xD62728,
    "path": 0x1B9E3A,
    "trace": 0x7B3FA0,
    "obstacle": 0xC8102E,
    "points": 0x111111,
}


# ====================================================================== the robot
class DeltaScene:
    """The D4-500 drawn in a meshcat visualizer: base, motors, arms, parallelograms, plate.

    Parameters
    ----------
    vis : meshcat.Visualizer
        Where to draw (recording or live). Objects go below ``vis[prefix]``.
    robot : DeltaRobot
        Geometry (``la``, ``lb``, ``ra``, ``rb``).
    theta : array_like, shape (3,), optional
        Initial pose; default all arms horizontal.
    prefix : str
        Sub-path of the robot in the scene tree.
    half_width : float
        Half width ``w`` of the forearm parallelograms in m.
    show_tcp : bool
        Draw a red sphere at the plate centre (the tool centre point).

    Examples
    --------
    >>> import meshcat
    >>> from deltacourse.viz.recording import RecordingWindow
    >>> win = RecordingWindow()
    >>> ds = DeltaScene(meshcat.Visualizer(window=win), DeltaRobot())
    >>> sorted({c["path"].split("/")[3] for c in win.commands})[:4]
    ['base', 'elbow_1', 'elbow_2', 'elbow_3']
    """

    def __init__(
        self,
        vis: Any,
        robot: DeltaRobot,
        theta=(0.0, 0.0, 0.0),
        prefix: str = "delta",
        half_width: float = 0.025,
        show_tcp: bool = True,
    ) -> None:
        self.vis = _visualizer(vis)
        self.robot = instance(robot, "robot", DeltaRobot, "a DeltaRobot")
        self.prefix = prefix
        self.half_width = positive(half_width, "half_width")
        self.root = vis[prefix]
        self._build(show_tcp)
        self.set_pose(theta)

    # -- construction
    def _build(self, show_tcp: bool) -> None:
        r = self.robot
        w = self.half_width

        def mat(name: str, **kw) -> Any:
            return g.MeshLambertMaterial(color=COLORS[name], **kw)

        # fixed base: a thin hexagonal plate just above z = 0
        base = g.Cylinder(0.012, r.ra + 0.055)
        base.radialSegments = 6
        self.root["base"].set_object(base, mat("base"))
        self.root["base"].set_transform(_homogeneous(_ROT_X90, [0.0, 0.0, 0.006]))
        # motors: cylinders on the motor axes t_i at F_i
        f = r.motor_points()
        for i in range(3):
            n = i + 1
            self.root[f"motor_{n}"].set_object(g.Cylinder(0.07, 0.028), mat("motor"))
            self.root[f"motor_{n}"].set_transform(_homogeneous(_frame_y_to(_T[i], _E[i]), f[i]))
            self.root[f"upper_arm_{n}"].set_object(g.Box([0.022, r.la, 0.014]), mat("upper_arm"))
            self.root[f"elbow_{n}"].set_object(g.Cylinder(2 * w + 0.012, 0.007), mat("elbow"))
            for side in "ab":
                self.root[f"forearm_{n}_{side}"].set_object(g.Cylinder(r.lb, 0.004), mat("forearm"))
        # travelling plate: hexagon with flats facing the legs, axles at the plate joints
        plate = self.root["plate"]
        disc = g.Cylinder(0.008, (r.rb + 0.009) / math.cos(math.pi / 6))
        disc.radialSegments = 6
        plate["disc"].set_object(disc, mat("plate"))
        plate["disc"].set_transform(_homogeneous(_ROT_X90, [0.0, 0.0, 0.0]))
        for i in range(3):
            plate[f"axle_{i + 1}"].set_object(g.Cylinder(2 * w + 0.012, 0.006), mat("elbow"))
            plate[f"axle_{i + 1}"].set_transform(_homogeneous(_frame_y_to(_T[i], _E[i]), r.rb * _E[i]))
        if show_tcp:
            plate["tcp"].set_object(g.Sphere(0.009), mat("tcp"))
            plate["tcp"].set_transform(_homogeneous(np.eye(3), [0.0, 0.0, -0.006]))

    # -- poses
    def transforms(self, theta) -> dict[str, np.ndarray]:
        """:func:`link_transforms` for this scene's robot and half width."""
        return link_transforms(self.robot, theta, self.half_width)

    def set_pose(self, theta) -> None:
        """Move the links to joint angles ``theta`` (one ``set_transform`` per moving link)."""
        for name, mat in self.transforms(theta).items():
            self.root[name].set_transform(mat)

    def set_frame(self, frame_vis: Any, theta) -> None:
        """Write the pose ``theta`` into an animation frame (``animation.at_frame(vis, k)``)."""
        for name, mat in self.transforms(theta).items():
            frame_vis[f"{self.prefix}/{name}"].set_transform(mat)


def set_pose(vis: Any, robot: DeltaRobot, theta, prefix: str = "delta", half_width: float = 0.025) -> None:
    """Move a robot drawn by :class:`DeltaScene` below ``vis[prefix]`` to joint angles ``theta``.

    Sends one ``set_transform`` per moving link, with the matrices of :func:`link_transforms`.
    """
    node = _visualizer(vis)[prefix]
    for name, mat in link_transforms(robot, theta, half_width).items():
        node[name].set_transform(mat)


# ====================================================================== view, obstacles, paths
def _visualizer(vis: Any) -> Any:
    """``vis`` if it is a meshcat visualizer (anything indexable by a path: a Visualizer, an animation frame)."""
    if isinstance(vis, (str, bytes)) or not callable(getattr(vis, "__getitem__", None)):
        raise TypeError(
            f"vis must be a meshcat Visualizer (Scene.new().vis or live_viewer()), got {type(vis).__name__}"
        )
    return vis


def _view_centre_z(robot: DeltaRobot) -> float:
    zmin = float(np.asarray(robot.workspace, dtype=float)[2, 0])
    return 0.5 * zmin


def configure_view(
    vis: Any,
    robot: DeltaRobot,
    camera: Sequence[float] | None = None,
    grid: bool = True,
) -> None:
    """Frame the robot: shift ``/meshcat`` so the workspace centre is the orbit centre, place the
    camera, put a fine grid on the floor below the workspace, hide meshcat's 0.5 m axes and its
    background (the page's own light gradient shows through the transparent canvas).

    Parameters
    ----------
    vis : meshcat.Visualizer
        Any visualizer of the window (only absolute paths are used).
    robot : DeltaRobot
    camera : sequence of 3 floats, optional
        Camera position in the base frame (z up), in m. Default: in front of the robot, off to
        the side of arm 1, at the height of the workspace centre.
    grid : bool
        Show the floor grid (5 cm cells).
    """
    _visualizer(vis)
    if camera is not None:
        camera = point(camera, "camera", 3)
    zc = _view_centre_z(robot)
    vis["/meshcat"].set_transform(_homogeneous(np.eye(3), [0.0, 0.0, -zc]))
    if grid:
        # meshcat's grid object (a 20 m GridHelper, 0.5 m cells) already lies in the x-y plane
        # below the node "/Grid"; scale it to 2 m with 5 cm cells and lower it to the floor
        floor = float(np.asarray(robot.workspace, dtype=float)[2, 0]) - 0.06
        vis["/Grid"].set_transform(_homogeneous(0.1 * np.eye(3), [0.0, 0.0, floor - zc]))
    else:
        vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)
    vis["/Background"].set_property("visible", False)
    reach = robot.ra + robot.la + robot.lb
    cam = np.asarray(camera if camera is not None else (0.62 * reach, -0.48 * reach, zc + 0.24), float)
    rel = cam - np.array([0.0, 0.0, zc])  # relative to the orbit centre
    # the camera lives in meshcat's y-up "rotated" frame: (x, y, z)_z-up -> (x, z, -y)_y-up
    vis["/Cameras/default/rotated/<object>"].set_property("position", [float(rel[0]), float(rel[2]), float(-rel[1])])


def draw_obstacles(
    vis: Any,
    obstacles: Iterable[Any],
    z: float,
    height: float = 0.08,
    name: str = "obstacles",
    color: int = COLORS["obstacle"],
    opacity: float = 0.55,
) -> None:
    """Draw 2-D obstacles of a planar planning problem as prisms around the plate height ``z``.

    Rectangles are duck-typed by ``.lower`` / ``.upper`` (corner points), circles by
    ``.center`` / ``.radius``. A prism spans ``z - height/2 .. z + height/2``; a rectangle whose
    corners have three coordinates keeps its own z-extent.

    Parameters
    ----------
    vis : meshcat.Visualizer
    obstacles : iterable
    z : float
        Height of the planning plane (plate centre) in m.
    height : float
        Height of the prisms in m.
    name : str
        Sub-path; obstacle ``k`` goes to ``vis[name][k]``.
    color, opacity
        Material of the prisms.
    """
    _visualizer(vis)
    z, height = number(z, "z"), positive(height, "height")
    material = g.MeshLambertMaterial(color=color, opacity=opacity, transparent=opacity < 1)
    for k, obs in enumerate(obstacles):
        node = vis[name][str(k)]
        if _obstacle_kind(obs) == "box":
            lo, hi = _xy(obs, "lower"), _xy(obs, "upper")
            if lo.size == 3 and hi.size == 3:
                z0, z1 = lo[2], hi[2]
            else:
                z0, z1 = z - height / 2, z + height / 2
            lo2, hi2 = lo[:2], hi[:2]
            size = [float(hi2[0] - lo2[0]), float(hi2[1] - lo2[1]), float(z1 - z0)]
            node.set_object(g.Box(size), material)
            centre = [(lo2[0] + hi2[0]) / 2, (lo2[1] + hi2[1]) / 2, (z0 + z1) / 2]
            node.set_transform(_homogeneous(np.eye(3), centre))
        else:
            c = _xy(obs, "center")
            node.set_object(g.Cylinder(height, _radius(obs)), material)
            node.set_transform(_homogeneous(_ROT_X90, [c[0], c[1], z]))


def _points3(points, z: float | None) -> np.ndarray:
    pts = _path_points(points)
    if pts.shape[1] == 2:
        if z is None:
            raise ValueError("2-D points need the plane height z")
        pts = np.column_stack([pts, np.full(len(pts), number(z, "z"))])
    return pts


def _tube(points: np.ndarray, radius: float, sides: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of a tube of ``radius`` around a polyline (parallel-transport frames).

    >>> v, f = _tube(np.array([[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0]]), 0.01, sides=6)
    >>> v.shape, f.shape
    ((18, 3), (24, 3))
    """
    pts = np.asarray(points, dtype=float)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-12])
    pts = pts[keep]
    if len(pts) < 2:
        raise ValueError("a tube needs at least two distinct points")
    tang = np.gradient(pts, axis=0)
    tang /= np.linalg.norm(tang, axis=1, keepdims=True)
    ref = np.eye(3)[int(np.argmin(np.abs(tang[0])))]
    normal = ref - (ref @ tang[0]) * tang[0]
    ang = 2 * np.pi * np.arange(sides) / sides
    rings = []
    for p, tk in zip(pts, tang):
        normal = normal - (normal @ tk) * tk
        normal /= np.linalg.norm(normal)
        binormal = np.cross(tk, normal)
        rings.append(p + radius * (np.cos(ang)[:, None] * normal + np.sin(ang)[:, None] * binormal))
    verts = np.concatenate(rings)
    faces = []
    for k in range(len(pts) - 1):
        for a in range(sides):
            b = (a + 1) % sides
            i0, i1, j0, j1 = k * sides + a, k * sides + b, (k + 1) * sides + a, (k + 1) * sides + b
            faces += [[i0, i1, j1], [i0, j1, j0]]
    return verts, np.asarray(faces, dtype=np.uint32)


def draw_path(
    vis: Any,
    points,
    z: float | None = None,
    name: str = "path",
    color: int = COLORS["path"],
    radius: float | None = 0.0025,
) -> None:
    """Draw a polyline: a thin tube mesh, or a ``meshcat.geometry.Line`` when ``radius`` is None.

    WebGL draws lines one pixel wide whatever their ``linewidth``, so paths are drawn as tubes by
    default; ``radius=None`` gives the plain ``Line`` of a ``PointsGeometry``.

    Parameters
    ----------
    vis : meshcat.Visualizer
    points : array_like, shape (k, 3) or (k, 2)
        Vertices in the base frame; 2-D points are put at height ``z``.
    z : float, optional
        Height of 2-D points.
    name : str
        Sub-path of the object.
    color : int
        Hex RGB colour.
    radius : float or None
        Tube radius in m.
    """
    pts = _points3(points, z)
    _visualizer(vis)
    if radius:
        verts, faces = _tube(pts, float(radius))
        vis[name].set_object(g.TriangularMeshGeometry(verts, faces), g.MeshLambertMaterial(color=color))
    else:
        vis[name].set_object(g.Line(g.PointsGeometry(pts.T.astype(np.float32)), g.LineBasicMaterial(color=color)))


def draw_points(
    vis: Any, points, z: float | None = None, name: str = "points", color: int = COLORS["points"], size: float = 0.012
) -> None:
    """Draw points (e.g. PRM nodes or via points) as a point cloud of world-size ``size`` m."""
    pts = _points3(points, z)
    _visualizer(vis)
    size = positive(size, "size")
    rgb = np.array([(color >> 16) & 255, (color >> 8) & 255, color & 255], dtype=np.float32) / 255
    colors = np.repeat(rgb[:, None], len(pts), axis=1)
    vis[name].set_object(g.PointsGeometry(pts.T.astype(np.float32), color=colors), g.PointsMaterial(size=size))


# ====================================================================== scenes
def _decorate(
    scene: Scene,
    path,
    obstacles,
    points,
    z: float,
    obstacle_height: float,
) -> None:
    if obstacles is not None:
        draw_obstacles(scene.vis, obstacles, z=z, height=obstacle_height)
    if path is not None:
        draw_path(scene.vis, path, z=z)
    if points is not None:
        draw_points(scene.vis, points, z=z)


def pose_scene(
    robot: DeltaRobot,
    theta,
    path=None,
    obstacles=None,
    points=None,
    z: float | None = None,
    obstacle_height: float = 0.08,
    camera: Sequence[float] | None = None,
    height: int = 400,
    title: str = "Delta robot",
    compress: bool = False,
) -> Scene:
    """A static scene of the robot at joint angles ``theta``.

    Parameters
    ----------
    robot : DeltaRobot
    theta : array_like, shape (3,)
        Motor angles in rad.
    path, obstacles, points : optional
        A polyline, 2-D obstacles and points to draw (see :func:`draw_path`,
        :func:`draw_obstacles`, :func:`draw_points`).
    z : float, optional
        Plane height for 2-D items; default the plate height ``fk(theta)[2]``.
    obstacle_height : float
        Height of the obstacle prisms in m.
    camera : sequence of 3 floats, optional
        Camera position (see :func:`configure_view`).
    height : int
        Height of the notebook iframe in px.
    title : str
        Title of the exported page.
    compress : bool
        Inline the viewer gzip-compressed in the exported page (see :func:`scene_html`).

    Returns
    -------
    Scene
    """
    scene = Scene.new(robot=robot, height=height, title=title, compress=compress)
    configure_view(scene.vis, robot, camera=camera)
    scene.delta = DeltaScene(scene.vis, robot, theta=theta)
    zz = float(robot.fk(theta)[2]) if z is None else float(z)
    _decorate(scene, path, obstacles, points, zz, obstacle_height)
    return scene


def animate(
    robot: DeltaRobot,
    t,
    theta,
    fps: float = 30,
    path=None,
    obstacles=None,
    points=None,
    slowdown: float = 1.0,
    hold: float = 0.0,
    trace: bool | None = None,
    z: float | None = None,
    obstacle_height: float = 0.08,
    repetitions: float = math.inf,
    camera: Sequence[float] | None = None,
    height: int = 400,
    title: str = "Delta robot",
    compress: bool = False,
) -> Scene:
    """An animated scene of a joint trajectory, played at real speed and looping.

    The trajectory is resampled at ``fps`` frames per second of playback (linear interpolation
    of the joint angles); with ``slowdown = s`` the motion takes ``s`` times as long as it does on
    the robot. meshcat's animation then interpolates between frames.

    Parameters
    ----------
    robot : DeltaRobot
    t : array_like, shape (m,)
        Increasing sample times in s.
    theta : array_like, shape (m, 3)
        Motor angles in rad at ``t``.
    fps : float
        Frames per second of the animation.
    path : array_like, shape (k, 3) or (k, 2), optional
        A planned path to draw as a line (2-D paths at height ``z``).
    obstacles : iterable, optional
        2-D obstacles (see :func:`draw_obstacles`).
    points : array_like, optional
        Points to draw (see :func:`draw_points`).
    slowdown : float
        Slow-motion factor (``2`` plays at half speed).
    hold : float
        Seconds of playback to hold the final pose before the loop restarts.
    trace : bool, optional
        Draw the plate's path ``fk(theta(t))`` as a line; default: when no ``path`` is given.
    z : float, optional
        Plane height for 2-D items; default the mean plate height along the motion.
    obstacle_height : float
        Height of obstacle prisms in m.
    repetitions : float
        Number of loops (``math.inf``: forever).
    camera, height, title, compress
        As in :func:`pose_scene`.

    Returns
    -------
    Scene
        With ``fps``, ``n_frames`` and ``duration`` (of one loop) set.

    Examples
    --------
    >>> robot = DeltaRobot()
    >>> t = np.linspace(0.0, 0.2, 11)
    >>> th = np.column_stack([np.linspace(0.0, 0.3, 11)] * 3)
    >>> sc = animate(robot, t, th, fps=30)
    >>> sc.n_frames, round(sc.duration, 12)
    (7, 0.2)
    """
    tt = reals(t, "t").ravel()
    th = reals(theta, "theta")
    if th.ndim != 2 or th.shape[1] != 3 or th.shape[0] != tt.size:
        raise ValueError(f"theta must have shape ({tt.size}, 3), got {th.shape}")
    if tt.size < 2 or np.any(np.diff(tt) <= 0):
        raise ValueError("t must hold at least two strictly increasing times")
    positive(fps, "fps"), positive(slowdown, "slowdown"), nonnegative(hold, "hold")  # as given: an int fps stays one
    play = (tt[-1] - tt[0]) * slowdown  # s of playback
    work(
        (play + hold) * fps,
        "the number of frames, (duration x slowdown + hold) x fps,",
        MAX_FRAMES,
        "take fewer frames per second or a shorter slow motion",
    )
    n_move = max(2, int(round(play * fps)) + 1)
    n_hold = int(round(hold * fps))
    tau = np.minimum(tt[0] + np.arange(n_move) / fps / slowdown, tt[-1])
    tau[-1] = tt[-1]
    frames = np.column_stack([np.interp(tau, tt, th[:, k]) for k in range(3)])
    frames = np.vstack([frames, np.repeat(frames[-1:], n_hold, axis=0)])

    scene = Scene.new(robot=robot, height=height, title=title, fps=float(fps), n_frames=len(frames), compress=compress)
    configure_view(scene.vis, robot, camera=camera)
    scene.delta = DeltaScene(scene.vis, robot, theta=frames[0])
    plate = robot.fk(th)
    zz = float(np.mean(plate[:, 2])) if z is None else float(z)
    _decorate(scene, path, obstacles, points, zz, obstacle_height)
    if trace or (trace is None and path is None):
        draw_path(scene.vis, robot.fk(frames[:n_move]), name="trace", color=COLORS["trace"])
    anim = mca.Animation(default_framerate=fps)
    for k, q in enumerate(frames):
        with anim.at_frame(scene.vis, k) as frame:
            scene.delta.set_frame(frame, q)
    scene.vis.set_animation(anim, play=True, repetitions=repetitions)
    return scene
