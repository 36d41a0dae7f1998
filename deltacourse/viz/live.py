"""A live meshcat viewer for interactive work on one's own machine.

:func:`live_viewer` starts a real meshcat server, bound to ``127.0.0.1`` only, and stops it
again. Notebooks executed in CI and in the book build never use it: they only record scenes
(:mod:`.recording`).
"""

from __future__ import annotations

import atexit
import contextlib
import os
import select
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from typing import Any

import meshcat

from .._checks import flag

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
                        f"meshcat server exited with code {proc.returncode}: {err.read().decode('utf-8', 'replace')}"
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
    open_browser = flag(open_browser, "open_browser")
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
