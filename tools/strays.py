"""Processes a build left running: kernels and meshcat servers that carry this build's mark.

``make`` exports ``DELTACOURSE_BUILD_ID`` (one value per ``make`` command) to everything it starts;
a kernel or a meshcat server that the book build or the tests started inherits it. After a target has
run, ``python tools/strays.py`` lists the processes that still carry the same mark and exits with 1 if
there are any. A JupyterLab (or any kernel) started elsewhere carries no mark, or another one, and is
never counted.
"""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path

ENV = "DELTACOURSE_BUILD_ID"
KINDS = re.compile(r"meshcat-server|ipykernel_launcher")


def _environ(pid: str) -> dict[str, str]:
    try:
        raw = Path(f"/proc/{pid}/environ").read_bytes()
    except OSError:
        return {}
    pairs = (item.split(b"=", 1) for item in raw.split(b"\0") if b"=" in item)
    return {k.decode(errors="replace"): v.decode(errors="replace") for k, v in pairs}


def _cmdline(pid: str) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace").strip()
    except OSError:
        return ""


def strays(build_id: str) -> list[tuple[int, str]]:
    """``(pid, command line)`` of every kernel or meshcat server whose environment holds ``build_id``."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        cmd = _cmdline(entry.name)
        if cmd and KINDS.search(cmd) and _environ(entry.name).get(ENV) == build_id:
            found.append((int(entry.name), cmd))
    return found


def main() -> int:
    build_id = os.environ.get(ENV)
    if not build_id:
        print(f"{ENV} is not set: nothing to check (make sets it)")
        return 0
    left = strays(build_id)
    for pid, cmd in left:
        print(f"stray process left running by this build: {pid} {cmd}")
    return 1 if left else 0


if __name__ == "__main__":
    sys.exit(main())
