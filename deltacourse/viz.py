"""Meshcat scenes and matplotlib figures for the Delta robot D4-500.

Two kinds of pictures are used in the course:

* **3-D scenes** built with `meshcat <https://github.com/meshcat-dev/meshcat-python>`_. They are
  *recorded*, not served: a :class:`RecordingWindow` stands in for meshcat's ZeroMQ connection
  and keeps every command. A :class:`Scene` then writes a self-contained HTML page -- meshcat's
  own viewer JavaScript inlined, the commands replayed from base64-encoded msgpack, the
  animation looping -- that needs neither a server nor the network. In a notebook, and in a
  Jupyter Book page built by myst-nb, a scene shows itself as an ``<iframe srcdoc=...>``, so any
  number of scenes can share a page and play offline.
* **2-D figures** with matplotlib's object-oriented API: the legs in side or top view,
  workspace slices with the conditioning of the Jacobian, obstacles and paths for planning in a
  plane, joint angles and torques against time.

:func:`live_viewer` starts a real meshcat server (bound to ``127.0.0.1``) for interactive work
on one's own machine. Notebooks executed in CI and in the book build never use it: they only
record scenes.

Geometry follows :mod:`deltacourse.robot`: base frame at the centre of the fixed base, ``z`` up,
the plate below. In the scenes the meshcat root ``/meshcat`` is shifted up so that the middle
of the workspace sits at the viewer's orbit centre; every link transform is sent in the base
frame, relative to that root.

Examples
--------
>>> import numpy as np
>>> from deltacourse.robot import DeltaRobot
>>> scene = pose_scene(DeltaRobot(), [0.2, 0.4, 0.3])
>>> html = scene.to_html()
>>> html.startswith("<!DOCTYPE html>") and "MeshCat.Viewer" in html
True
>>> scene._repr_html_().startswith("<iframe")
True
"""

from __future__ import annotations

import atexit
import base64
import contextlib
import copy
import gzip
import hashlib
import json
import math
import os
import re
import subprocess
import sys
import tempfile
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .robot import PHI, DeltaRobot

__all__ = [
    "RecordingWindow",
    "Scene",
    "DeltaScene",
    "link_transforms",
    "set_pose",
    "configure_view",
    "draw_obstacles",
    "draw_path",
    "draw_points",
    "pose_scene",
    "animate",
    "scene_html",
    "live_viewer",
    "plot_robot_2d",
    "plot_workspace_slice",
    "plot_obstacles",
    "plot_path_2d",
    "plot_joint_trajectory",
]

_E = np.stack([np.cos(PHI), np.sin(PHI), np.zeros(3)], axis=1)  # e_i, radial
_T = np.stack([-np.sin(PHI), np.cos(PHI), np.zeros(3)], axis=1)  # t_i, tangent = motor axis
_UUID_RE = re.compile(r"^[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}$")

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


# ====================================================================== recording window
def _canonical(obj: Any, uuids: dict[str, str]) -> Any:
    """Plain-Python copy of a lowered command: NumPy scalars/arrays to floats/lists and meshcat's
    random (time-based) UUIDs replaced by counters, so that recordings are deterministic."""
    if isinstance(obj, Mapping):
        return {str(k): _canonical(v, uuids) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_canonical(v, uuids) for v in obj]
    if isinstance(obj, np.ndarray):
        return _canonical(obj.tolist(), uuids)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        return float(obj)
    if isinstance(obj, str) and _UUID_RE.match(obj):
        if obj not in uuids:
            uuids[obj] = f"00000000-0000-4000-8000-{len(uuids) + 1:012d}"
        return uuids[obj]
    return obj  # str, bool, int, float, None, bytes, umsgpack.Ext


class RecordingWindow:
    """A meshcat "window" that records commands instead of sending them to a server.

    ``meshcat.Visualizer(window=RecordingWindow())`` accepts it because it has the two methods
    the visualizer calls, ``send(command)`` and ``get_scene()``. ``send`` receives meshcat command
    objects (``SetObject``, ``SetTransform``, ``SetProperty``, ``SetAnimation``, ``Delete``);
    their ``lower()`` gives the dict that meshcat's own window msgpack-packs for the viewer. The
    window keeps these dicts (with deterministic UUIDs) in order.

    Examples
    --------
    >>> import meshcat, meshcat.geometry as g
    >>> win = RecordingWindow()
    >>> vis = meshcat.Visualizer(window=win)
    >>> vis["box"].set_object(g.Box([0.1, 0.1, 0.1]))
    >>> vis["box"].set_transform(np.eye(4))
    >>> [c["type"] for c in win.commands]
    ['set_object', 'set_transform']
    >>> win.commands[1]["path"]
    '/meshcat/box'
    >>> win.get_scene().count("handle_command_bytearray") >= 1
    True
    """

    web_url = None  # there is no server

    def __init__(self) -> None:
        self._commands: list[dict] = []
        self._uuids: dict[str, str] = {}

    # -- the interface meshcat.Visualizer uses
    def send(self, command: Any) -> None:
        """Record one meshcat command (anything with a ``lower()`` method returning a dict)."""
        data = command.lower()
        if not isinstance(data, Mapping) or "type" not in data:
            raise TypeError(f"not a meshcat command: {command!r}")
        self._commands.append(_canonical(data, self._uuids))

    def get_scene(self) -> str:
        """The standalone HTML page of the recorded scene (what ``Visualizer.static_html`` returns)."""
        return scene_html(self.packed())

    def open(self) -> RecordingWindow:
        """Nothing to open: a recording has no browser tab (export it with :meth:`get_scene`)."""
        return self

    def close(self) -> None:
        """Nothing to close."""

    def wait(self) -> str:
        """Return at once: there is no browser to wait for."""
        return "ok"

    def get_image(self):
        raise NotImplementedError("a RecordingWindow renders nothing; export the HTML instead")

    # -- access to the recording
    @property
    def commands(self) -> list[dict]:
        """The recorded commands (lowered dicts, a deep copy) in the order they were sent."""
        return copy.deepcopy(self._commands)

    def __len__(self) -> int:
        return len(self._commands)

    def compacted(self) -> list[dict]:
        """The commands with superseded ones dropped; replaying them gives the same scene.

        A later ``set_transform`` of a path replaces an earlier one, a later ``set_property`` of
        the same path and property replaces an earlier one, and a later ``set_animation``
        replaces every earlier one (meshcat's animator clears itself on each load). Everything
        else is kept in order.
        """
        keep = [True] * len(self._commands)
        seen: set = set()
        for k in range(len(self._commands) - 1, -1, -1):
            c = self._commands[k]
            if c["type"] == "set_transform":
                key: tuple = ("T", c["path"])
            elif c["type"] == "set_property":
                key = ("P", c["path"], c["property"])
            elif c["type"] == "set_animation":
                key = ("A",)
            else:
                continue
            if key in seen:
                keep[k] = False
            seen.add(key)
        return [copy.deepcopy(c) for c, ok in zip(self._commands, keep) if ok]

    def packed(self, compact: bool = True) -> list[bytes]:
        """The commands msgpack-packed, exactly as meshcat sends them to its viewer."""
        import umsgpack

        cmds = self.compacted() if compact else self._commands
        return [umsgpack.packb(c) for c in cmds]

    def __repr__(self) -> str:
        return f"<RecordingWindow with {len(self)} commands>"


# ====================================================================== standalone HTML
def _viewer_js() -> str:
    """meshcat's bundled viewer (``meshcat/viewer/dist/main.min.js``), as shipped with meshcat."""
    import meshcat

    path = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
    js = path.read_text(encoding="utf-8")
    if "</script" in js.lower():  # cannot happen with meshcat 0.3.2; keep the page well-formed
        js = re.sub(r"</(script)", r"<\\/\1", js, flags=re.IGNORECASE)
    return js


def _viewer_js_gzip_base64() -> str:
    """The viewer gzip-compressed (deterministically: no time stamp) and base64-encoded."""
    return base64.b64encode(gzip.compress(_viewer_js().encode("utf-8"), 9, mtime=0)).decode("ascii")


_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>
html, body {{ margin: 0; padding: 0; height: 100%; overflow: hidden; }}
body {{ background: linear-gradient(#fbfcfe, #c9d3e0); }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
</style>
</head>
<body>
<div id="meshcat-pane" class="deltacourse-meshcat" data-meshcat-scene="{scene_id}"></div>
<script type="application/json" id="meshcat-commands">{commands}</script>
<script>
function deltacourseStartScene() {{
  "use strict";
  var pane = document.getElementById("meshcat-pane");
  var viewer = new MeshCat.Viewer(pane);
  var commands = JSON.parse(document.getElementById("meshcat-commands").textContent);
  for (var i = 0; i < commands.length; i++) {{
    var raw = atob(commands[i]);
    var bytes = new Uint8Array(raw.length);
    for (var j = 0; j < raw.length; j++) {{ bytes[j] = raw.charCodeAt(j); }}
    viewer.handle_command_bytearray(bytes);
  }}
  window.viewer = viewer;
  pane.setAttribute("data-meshcat-ready", String(commands.length));
}}
</script>
{viewer}
</body>
</html>
"""

_VIEWER_PLAIN = """<script>
{viewer_js}
</script>
<script>deltacourseStartScene();</script>"""

_VIEWER_GZIP = """<script type="application/octet-stream" id="meshcat-viewer-gzip">{viewer_gz}</script>
<script>
(function () {{
  "use strict";
  var raw = atob(document.getElementById("meshcat-viewer-gzip").textContent.trim());
  var bytes = new Uint8Array(raw.length);
  for (var i = 0; i < raw.length; i++) {{ bytes[i] = raw.charCodeAt(i); }}
  var stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
  new Response(stream).text().then(function (code) {{
    var script = document.createElement("script");
    script.textContent = code;
    document.head.appendChild(script);
    deltacourseStartScene();
  }});
}})();
</script>"""


def scene_html(packed_commands: Sequence[bytes], title: str = "Delta robot", compress: bool = False) -> str:
    """A self-contained HTML page replaying msgpack-packed meshcat commands.

    meshcat's own static export (``ZMQWebSocketBridge`` answering ``get_scene``) inlines
    ``main.min.js``, creates ``new MeshCat.Viewer(document.getElementById("meshcat-pane"))`` and
    feeds each packed command to ``viewer.handle_command_bytearray``. This page does the same, but
    decodes the base64 commands synchronously, in order, instead of through ``fetch`` of data
    URLs. It loads nothing from anywhere.

    Parameters
    ----------
    packed_commands : sequence of bytes
        msgpack-packed commands, e.g. :meth:`RecordingWindow.packed`.
    title : str
        Page title.
    compress : bool
        Inline the viewer gzip-compressed (about 0.29 MB instead of 0.85 MB) and unpack it in the
        browser with ``DecompressionStream`` (Chrome/Edge 80+, Firefox 113+, Safari 16.4+).

    Returns
    -------
    str
        The HTML page. ``#meshcat-pane`` carries ``data-meshcat-scene`` (a hash of the
        commands) and, once the commands are replayed, ``data-meshcat-ready``.
    """
    import html as _html

    digest = hashlib.sha256(b"".join(len(c).to_bytes(8, "big") + c for c in packed_commands))
    encoded = [base64.b64encode(c).decode("ascii") for c in packed_commands]
    if compress:
        viewer = _VIEWER_GZIP.format(viewer_gz=_viewer_js_gzip_base64())
    else:
        viewer = _VIEWER_PLAIN.format(viewer_js=_viewer_js())
    return _PAGE.format(
        title=_html.escape(title),
        scene_id=digest.hexdigest()[:16],
        viewer=viewer,
        commands=json.dumps(encoded, separators=(",", ":")),
    )


def _srcdoc_escape(text: str) -> str:
    """Escape a page for a double-quoted ``srcdoc`` attribute (``&`` and ``"`` suffice)."""
    return text.replace("&", "&amp;").replace('"', "&quot;")


@dataclass(eq=False)
class Scene:
    """A recorded meshcat scene that can be exported and displayed without a server.

    Attributes
    ----------
    vis : meshcat.Visualizer
        The visualizer writing into :attr:`window`; more objects may still be added.
    window : RecordingWindow
        The recording.
    robot : DeltaRobot or None
        The robot drawn, if any.
    fps : float
        Frame rate of the animation (0 for a static scene).
    n_frames : int
        Number of animation frames (0 for a static scene).
    height : int
        Height in pixels of the iframe used by :meth:`_repr_html_`.
    title : str
        Page title of the exported HTML.
    compress : bool
        Default for :meth:`to_html`: inline the viewer gzip-compressed (see :func:`scene_html`).
    """

    vis: Any
    window: RecordingWindow
    robot: DeltaRobot | None = None
    fps: float = 0.0
    n_frames: int = 0
    height: int = 400
    title: str = "Delta robot"
    compress: bool = False
    delta: DeltaScene | None = field(default=None, repr=False)

    @classmethod
    def new(cls, **kwargs) -> Scene:
        """An empty scene recording into a fresh :class:`RecordingWindow`."""
        import meshcat

        window = RecordingWindow()
        return cls(vis=meshcat.Visualizer(window=window), window=window, **kwargs)

    @property
    def duration(self) -> float:
        """Length of one animation loop in s (``(n_frames - 1) / fps``; 0 when static)."""
        if self.n_frames < 2 or self.fps <= 0:
            return 0.0
        return (self.n_frames - 1) / self.fps

    @property
    def commands(self) -> list[dict]:
        """The recorded commands (see :attr:`RecordingWindow.commands`)."""
        return self.window.commands

    def to_html(self, compress: bool | None = None) -> str:
        """The scene as a standalone HTML page (viewer inlined, no network, animation looping).

        ``compress`` (default :attr:`compress`) inlines the viewer gzip-compressed.
        """
        c = self.compress if compress is None else bool(compress)
        return scene_html(self.window.packed(), title=self.title, compress=c)

    def save(self, path: str | os.PathLike, compress: bool | None = None) -> Path:
        """Write :meth:`to_html` to ``path`` (UTF-8) and return the path."""
        p = Path(path)
        p.write_text(self.to_html(compress), encoding="utf-8")
        return p

    def iframe(self, height: int | None = None, compress: bool | None = None) -> str:
        """An ``<iframe srcdoc=...>`` holding the page: isolated, so many can share a page."""
        h = int(self.height if height is None else height)
        page = self.to_html(compress)
        scene_id = re.search(r'data-meshcat-scene="([0-9a-f]+)"', page).group(1)
        return (
            f'<iframe class="deltacourse-meshcat" data-meshcat-scene="{scene_id}" '
            f'data-meshcat-frames="{self.n_frames}" '
            f'title="{_srcdoc_escape(self.title)}" width="100%" height="{h}" '
            f'style="width: 100%; height: {h}px; border: none; display: block;" '
            f'srcdoc="{_srcdoc_escape(page)}"></iframe>'
        )

    def _repr_html_(self) -> str:
        return self.iframe()

    def __repr__(self) -> str:
        kind = f"{self.n_frames} frames at {self.fps:g} fps" if self.n_frames else "static"
        return f"<Scene ({kind}), {len(self.window)} commands>"


# ====================================================================== geometry of the links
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
    th = np.asarray(theta, dtype=float)
    if th.shape != (3,):
        raise ValueError(f"theta must have shape (3,), got {th.shape}")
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
        self.vis = vis
        self.robot = robot
        self.prefix = prefix
        self.half_width = float(half_width)
        self.root = vis[prefix]
        self._build(show_tcp)
        self.set_pose(theta)

    # -- construction
    def _build(self, show_tcp: bool) -> None:
        import meshcat.geometry as g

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
            plate[f"axle_{i + 1}"].set_transform(
                _homogeneous(_frame_y_to(_T[i], _E[i]), r.rb * _E[i])
            )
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
    node = vis[prefix]
    for name, mat in link_transforms(robot, theta, half_width).items():
        node[name].set_transform(mat)


# ====================================================================== view, obstacles, paths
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
    vis["/Cameras/default/rotated/<object>"].set_property(
        "position", [float(rel[0]), float(rel[2]), float(-rel[1])]
    )


def _xy(obj: Any, name: str) -> np.ndarray:
    a = np.asarray(getattr(obj, name), dtype=float).ravel()
    if a.size not in (2, 3):
        raise ValueError(f"{name} of {obj!r} must have 2 or 3 coordinates")
    return a


def _obstacle_kind(obj: Any) -> str:
    if hasattr(obj, "lower") and hasattr(obj, "upper"):
        return "box"
    if hasattr(obj, "center") and hasattr(obj, "radius"):
        return "circle"
    raise TypeError(
        f"obstacle {obj!r} has neither .lower/.upper (rectangle) nor .center/.radius (circle)"
    )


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
    import meshcat.geometry as g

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
            node.set_object(g.Cylinder(height, float(obs.radius)), material)
            node.set_transform(_homogeneous(_ROT_X90, [c[0], c[1], z]))


def _points3(points, z: float | None) -> np.ndarray:
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise ValueError(f"points must have shape (k, 2) or (k, 3), got {pts.shape}")
    if pts.shape[1] == 2:
        if z is None:
            raise ValueError("2-D points need the plane height z")
        pts = np.column_stack([pts, np.full(len(pts), float(z))])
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
    import meshcat.geometry as g

    pts = _points3(points, z)
    if radius:
        verts, faces = _tube(pts, float(radius))
        vis[name].set_object(g.TriangularMeshGeometry(verts, faces), g.MeshLambertMaterial(color=color))
    else:
        vis[name].set_object(
            g.Line(g.PointsGeometry(pts.T.astype(np.float32)), g.LineBasicMaterial(color=color))
        )


def draw_points(
    vis: Any,
    points,
    z: float | None = None,
    name: str = "points",
    color: int = COLORS["points"],
    size: float = 0.012,
) -> None:
    """Draw points (e.g. PRM nodes or via points) as a point cloud of world-size ``size`` m."""
    import meshcat.geometry as g

    pts = _points3(points, z)
    rgb = np.array([(color >> 16) & 255, (color >> 8) & 255, color & 255], dtype=np.float32) / 255
    colors = np.repeat(rgb[:, None], len(pts), axis=1)
    vis[name].set_object(
        g.PointsGeometry(pts.T.astype(np.float32), color=colors), g.PointsMaterial(size=size)
    )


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
    import meshcat.animation as mca

    tt = np.asarray(t, dtype=float).ravel()
    th = np.asarray(theta, dtype=float)
    if th.ndim != 2 or th.shape[1] != 3 or th.shape[0] != tt.size:
        raise ValueError(f"theta must have shape ({tt.size}, 3), got {th.shape}")
    if tt.size < 2 or np.any(np.diff(tt) <= 0):
        raise ValueError("t must hold at least two strictly increasing times")
    if not (fps > 0 and slowdown > 0 and hold >= 0):
        raise ValueError("fps and slowdown must be positive, hold non-negative")
    play = (tt[-1] - tt[0]) * slowdown  # s of playback
    n_move = max(2, int(round(play * fps)) + 1)
    n_hold = int(round(hold * fps))
    tau = np.minimum(tt[0] + np.arange(n_move) / fps / slowdown, tt[-1])
    tau[-1] = tt[-1]
    frames = np.column_stack([np.interp(tau, tt, th[:, k]) for k in range(3)])
    frames = np.vstack([frames, np.repeat(frames[-1:], n_hold, axis=0)])

    scene = Scene.new(
        robot=robot, height=height, title=title, fps=float(fps), n_frames=len(frames), compress=compress
    )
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


# ====================================================================== live viewer
_SERVER_CODE = """\
import tornado.web
_listen = tornado.web.Application.listen
def _listen_local(self, port, address="127.0.0.1", **kwargs):
    return _listen(self, port, address=address, **kwargs)
tornado.web.Application.listen = _listen_local
from meshcat.servers.zmqserver import main
main()
"""


def _stop_server(proc: subprocess.Popen) -> None:
    """Terminate the server process (SIGTERM, then SIGKILL) and reap it."""
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=5)
    for stream in (proc.stdout, proc.stderr):
        if stream is not None:
            stream.close()


def _start_local_server(timeout: float = 30.0) -> tuple[subprocess.Popen, str, str]:
    """Start ``meshcat.servers.zmqserver`` with its ZeroMQ socket and its web server on 127.0.0.1.

    meshcat's bridge binds ZeroMQ to 127.0.0.1 by default, but its tornado web server listens
    on all interfaces; the subprocess patches ``Application.listen`` to bind loopback only.
    Returns the process, the ZeroMQ URL and the web URL.
    """
    import select
    import time

    deadline = time.monotonic() + timeout
    with tempfile.TemporaryFile() as err:
        proc = subprocess.Popen(
            [sys.executable, "-u", "-c", _SERVER_CODE],
            bufsize=0,  # unbuffered, so that select() sees every line not yet read
            stdout=subprocess.PIPE,
            stderr=err,
            start_new_session=True,
        )
        urls: dict[str, str] = {}
        try:
            while len(urls) < 2:
                if os.name == "posix":  # wait for a line without blocking past the deadline
                    left = deadline - time.monotonic()
                    ready, _, _ = select.select([proc.stdout], [], [], max(left, 0.0))
                    if not ready:
                        raise RuntimeError(f"meshcat server did not start within {timeout} s")
                line = proc.stdout.readline().decode("utf-8", "replace").strip()
                if not line and proc.poll() is not None:
                    err.seek(0)
                    raise RuntimeError(
                        "meshcat server exited with code "
                        f"{proc.returncode}: {err.read().decode('utf-8', 'replace')}"
                    )
                for key in ("zmq_url", "web_url"):
                    if line.startswith(key + "="):
                        urls[key] = line[len(key) + 1 :]
        except BaseException:
            _stop_server(proc)
            raise
    return proc, urls["zmq_url"], urls["web_url"]


@contextlib.contextmanager
def live_viewer(open_browser: bool = False) -> Iterator[Any]:
    """A live meshcat viewer for interactive work; the server is always stopped on exit.

    Starts meshcat's server in a subprocess bound to ``127.0.0.1`` (ZeroMQ and web), connects a
    ``meshcat.Visualizer`` and yields it; its URL is printed and is ``vis.url()``. On leaving the
    block -- or at interpreter exit, should the block never be left -- the server is killed.
    Notebooks executed in CI and in the book build never call this; they record scenes with
    :func:`pose_scene` / :func:`animate` instead.

    Parameters
    ----------
    open_browser : bool
        Open the viewer in the default web browser.

    Yields
    ------
    meshcat.Visualizer

    Examples
    --------
    ::

        with live_viewer() as vis:
            scene = DeltaScene(vis, DeltaRobot())
            scene.set_pose([0.2, 0.4, 0.3])
            input("look, then press enter")
    """
    import meshcat

    proc, zmq_url, _ = _start_local_server()

    def cleanup() -> None:
        _stop_server(proc)

    atexit.register(cleanup)
    vis = None
    try:
        vis = meshcat.Visualizer(zmq_url=zmq_url)
        vis.window.server_proc = proc
        if open_browser:
            vis.open()
        yield vis
    finally:
        if vis is not None:
            with contextlib.suppress(Exception):
                vis.window.zmq_socket.close(linger=0)
        cleanup()
        atexit.unregister(cleanup)


# ====================================================================== matplotlib
def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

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
        rr = (robot.ra + 0.055)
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

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> from types import SimpleNamespace as NS
    >>> from matplotlib.figure import Figure
    >>> obs = [NS(lower=(0, 0), upper=(0.02, 0.05)), NS(center=(-0.05, 0.0), radius=0.02)]
    >>> len(plot_obstacles(Figure().add_subplot(), obs).patches)
    2
    """
    from matplotlib.patches import Circle as _Circle
    from matplotlib.patches import Rectangle as _Rect

    ax = _axes(ax)
    for obs in obstacles:
        if _obstacle_kind(obs) == "box":
            lo, hi = _xy(obs, "lower")[:2], _xy(obs, "upper")[:2]
            patch = _Rect(tuple(lo), hi[0] - lo[0], hi[1] - lo[1], color=color, alpha=alpha, **kw)
        else:
            c = _xy(obs, "center")[:2]
            patch = _Circle(tuple(c), float(obs.radius), color=color, alpha=alpha, **kw)
        ax.add_patch(patch)
    ax.set_aspect("equal")
    ax.autoscale_view()
    return ax


def plot_scene(ax, obstacles: Iterable[Any] = (), start=None, goal=None, bounds=None, *,
               lim: float | tuple = 0.115, title: str = "", labels: bool = False, ticks: float = 0.05):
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

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from deltacourse.planning import Rectangle, WORKSPACE_XY
    >>> ax = plot_scene(Figure().add_subplot(), [Rectangle((0, 0), (0.02, 0.02))], (-0.05, 0), (0.05, 0),
    ...                 WORKSPACE_XY, title="Example")
    >>> len(ax.patches), ax.get_title()
    (2, 'Example')
    """
    import matplotlib.pyplot as plt

    ax = _axes(ax)
    if bounds is not None:
        (x0, x1), (y0, y1) = bounds
        ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ls="--", color="0.5", lw=1))
    plot_obstacles(ax, obstacles)
    if start is not None:
        ax.plot(*np.asarray(start, float)[:2], "ko", mfc="white", ms=8, mew=2, zorder=5)
        if labels:
            ax.annotate("start", np.asarray(start, float)[:2], xytext=(6, -12), textcoords="offset points")
    if goal is not None:
        ax.plot(*np.asarray(goal, float)[:2], "k*", ms=13, zorder=5)
        if labels:
            ax.annotate("goal", np.asarray(goal, float)[:2], xytext=(-30, 8), textcoords="offset points")
    (xl, yl) = ((-lim, lim), (-lim, lim)) if np.isscalar(lim) else lim
    ax.set(xlim=xl, ylim=yl, xlabel="x [m]", ylabel="y [m]", title=title)
    ax.set_aspect("equal")
    ax.xaxis.set_major_locator(plt.MultipleLocator(ticks))
    ax.yaxis.set_major_locator(plt.MultipleLocator(ticks))
    return ax


def plot_links(ax, a, b, **kw):
    """Draw the segments ``a[i]``–``b[i]`` (e.g. a roadmap's edges) as one line collection.

    >>> from matplotlib.figure import Figure
    >>> ax = plot_links(Figure().add_subplot(), [[0, 0], [1, 0]], [[1, 1], [1, 2]], colors="0.5")
    >>> len(ax.collections[0].get_segments())
    2
    """
    from matplotlib.collections import LineCollection

    ax = _axes(ax)
    segs = np.stack([np.asarray(a, float)[:, :2], np.asarray(b, float)[:, :2]], axis=1)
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
    ``window`` gives it; a frame on ``ax`` marks it. Draw the paths into both axes (``for a in (ax, axi): a.plot(...)``).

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
    lo, hi = [], []
    for obs in obstacles if window is None else ():
        if _obstacle_kind(obs) == "box":
            lo.append(_xy(obs, "lower")[:2])
            hi.append(_xy(obs, "upper")[:2])
        else:
            c, r = _xy(obs, "center")[:2], float(obs.radius)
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

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = plot_path_2d(Figure().add_subplot(), [[0, 0], [0.1, 0.05], [0.2, 0]], label="PRM")
    >>> ax.lines[0].get_label()
    'PRM'
    """
    ax = _axes(ax)
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise ValueError(f"points must have shape (k, 2) or (k, 3), got {pts.shape}")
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
    tt = np.asarray(t, dtype=float).ravel()
    th = np.asarray(theta, dtype=float)
    if th.shape != (tt.size, 3):
        raise ValueError(f"theta must have shape ({tt.size}, 3), got {th.shape}")
    rows = 2 if tau is not None else 1
    if axes is None:
        import matplotlib.pyplot as plt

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
        tq = np.asarray(tau, dtype=float)
        if tq.shape != (tt.size, 3):
            raise ValueError(f"tau must have shape ({tt.size}, 3), got {tq.shape}")
        ax2 = axes_list[1]
        for i in range(3):
            ax2.plot(tt, tq[:, i], color=_LEG_COLORS[i], label=rf"$\tau_{i + 1}$")
        if tau_max is not None:
            lims = np.unique(np.atleast_1d(np.asarray(tau_max, dtype=float)))
            for lim in lims:
                ax2.axhline(lim, color="0.3", ls="--", lw=1)
                ax2.axhline(-lim, color="0.3", ls="--", lw=1)
        ax2.set_ylabel("torque [N m]")
        ax2.legend(loc="best", fontsize="small", ncol=3)
    axes_list[-1 if tau is not None else 0].set_xlabel("time [s]")
    return axes_list[: 2 if tau is not None else 1]
