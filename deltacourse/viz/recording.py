"""Recorded meshcat scenes and their standalone HTML pages.

The 3-D scenes of the course are *recorded*, not served: a :class:`RecordingWindow` stands in for
meshcat's ZeroMQ connection and keeps every command. A :class:`Scene` then writes a
self-contained HTML page -- meshcat's own viewer JavaScript inlined, the commands replayed from
base64-encoded msgpack, the animation looping -- that needs neither a server nor the network. In
a notebook, and in a Jupyter Book page built by myst-nb, a scene shows itself as an
``<iframe srcdoc=...>``, so any number of scenes can share a page and play offline.
"""

from __future__ import annotations

import base64
import copy
import gzip
import hashlib
import html
import json
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import meshcat
import numpy as np
import umsgpack

from .._checks import count, flag, nonnegative
from ..robot import DeltaRobot

if TYPE_CHECKING:  # only for the type hint of Scene.delta (scene3d imports this module)
    from .scene3d import DeltaScene

_UUID_RE = re.compile(r"^[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}$")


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
        data = command.lower() if callable(getattr(command, "lower", None)) and not isinstance(command, str) else None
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
        cmds = self.compacted() if flag(compact, "compact") else self._commands
        return [umsgpack.packb(c) for c in cmds]

    def __repr__(self) -> str:
        return f"<RecordingWindow with {len(self)} commands>"


# ====================================================================== standalone HTML
def _viewer_js() -> str:
    """meshcat's bundled viewer (``meshcat/viewer/dist/main.min.js``), as shipped with meshcat."""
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
    if isinstance(packed_commands, (str, bytes)) or not all(isinstance(c, (bytes, bytearray)) for c in packed_commands):
        raise TypeError("packed_commands must be a sequence of msgpack-packed commands (bytes), e.g. window.packed()")
    digest = hashlib.sha256(b"".join(len(c).to_bytes(8, "big") + c for c in packed_commands))
    encoded = [base64.b64encode(c).decode("ascii") for c in packed_commands]
    if compress:
        viewer = _VIEWER_GZIP.format(viewer_gz=_viewer_js_gzip_base64())
    else:
        viewer = _VIEWER_PLAIN.format(viewer_js=_viewer_js())
    return _PAGE.format(
        title=html.escape(title),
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

    def __post_init__(self) -> None:
        self.fps, self.height = nonnegative(self.fps, "fps"), count(self.height, "height", 1, 10_000)
        self.n_frames = count(self.n_frames, "n_frames", 0)

    @classmethod
    def new(cls, **kwargs) -> Scene:
        """An empty scene recording into a fresh :class:`RecordingWindow`."""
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
        c = self.compress if compress is None else flag(compress, "compress")
        return scene_html(self.window.packed(), title=self.title, compress=c)

    def save(self, path: str | os.PathLike, compress: bool | None = None) -> Path:
        """Write :meth:`to_html` to ``path`` (UTF-8) and return the path."""
        if not isinstance(path, (str, os.PathLike)) or not str(path).strip():
            raise ValueError(f"path must be the name of a file, got {path!r}")
        p = Path(path)
        p.write_text(self.to_html(compress), encoding="utf-8")
        return p

    def iframe(self, height: int | None = None, compress: bool | None = None) -> str:
        """An ``<iframe srcdoc=...>`` holding the page: isolated, so many can share a page."""
        h = self.height if height is None else count(height, "height", 1, 10_000)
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
