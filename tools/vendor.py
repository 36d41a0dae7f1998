"""Refresh the book's committed JavaScript (``book/_vendor/assets``) from its pinned npm packages.

Usage (``make vendor`` runs ``npm ci`` in ``book/_vendor`` first, then this)::

    python tools/vendor.py                     # copy the files, write book/_vendor/VENDORED.json
    python tools/vendor.py --licences-checked  # the same, after a package without a licence of its
                                               # own changed version (see UPSTREAM_LICENCES)

The files copied are those the book serves (``served_files`` of ``book/_ext/offline_assets.py``:
its ``ASSETS`` and the widgets' fonts) and each package's licence files; below ``book/_vendor/assets``
they keep their paths below ``node_modules``. The manifest names each package, its version (which must
be the one pinned in ``book/_vendor/package.json``) and licence, and the sha256 of every committed file.
Building the book needs only the committed files, not npm.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib.util
import json
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
VENDOR = ROOT / "book" / "_vendor"
NODE_MODULES = VENDOR / "node_modules"

_spec = importlib.util.spec_from_file_location("offline_assets", ROOT / "book" / "_ext" / "offline_assets.py")
offline_assets = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(offline_assets)

#: licence files each npm package ships (paths below the package): copied with the assets
LICENCES = {
    "mathjax": ["LICENSE"],
    "requirejs": [],
    # the package's own licence, and those of the libraries bundled into its builds
    "@jupyter-widgets/html-manager": ["LICENSE", "dist/embed.js.LICENSE.txt"],
}
#: packages whose npm package ships no licence file: the committed ``<package>/LICENSE`` is the
#: upstream file of that version (at this address), kept as it is while the version stays the same
UPSTREAM_LICENCES = {"requirejs": "https://github.com/requirejs/requirejs/blob/{version}/LICENSE"}
ABOUT = (
    "The JavaScript the built book serves offline, committed below assets/ (paths as below node_modules), "
    "with each package's licence. Written by tools/vendor.py (make vendor, after npm ci); do not edit."
)


def sha256(path: Path) -> str:
    """The sha256 of a file's bytes, as hex.

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     (Path(d) / "a").write_bytes(b"abc")
    ...     sha256(Path(d) / "a")[:16]
    3
    'ba7816bf8f01cfea'
    """
    return hashlib.sha256(path.read_bytes()).hexdigest()


def pinned(package_json: Path = VENDOR / "package.json") -> dict[str, str]:
    """The packages and exact versions that ``package.json`` pins (its ``dependencies``)."""
    return dict(json.loads(package_json.read_text())["dependencies"])


def _package_of(path: str, names) -> str:
    """The package a path below the assets belongs to (the longest name that prefixes it)."""
    owners = [n for n in names if path.startswith(n + "/")]
    if not owners:
        raise ValueError(f"{path} belongs to none of the pinned packages {sorted(names)}")
    return max(owners, key=len)


def refresh(
    modules: Path = NODE_MODULES,
    assets: Path = offline_assets.ASSETS_DIR,
    manifest: Path = offline_assets.MANIFEST,
    package_json: Path = VENDOR / "package.json",
    licences_checked: bool = False,
) -> dict:
    """Copy the served files and licences from ``modules`` into ``assets``; write and return the manifest.

    Raises ``ValueError`` when an installed version differs from its pin (run ``npm ci``), when a
    served file or a licence is missing, or when a package without a licence of its own changed
    version and ``licences_checked`` is not set.
    """
    pins = pinned(package_json)
    old = json.loads(manifest.read_text()) if manifest.is_file() else {"packages": []}
    old_versions = {p["name"]: p["version"] for p in old["packages"]}
    packages = []
    for name, version in sorted(pins.items()):
        meta = modules / name / "package.json"
        if not meta.is_file():
            raise ValueError(f"{name} is not installed in {modules}: run 'make vendor' (npm ci in {VENDOR.name})")
        info = json.loads(meta.read_text())
        if info["version"] != version:
            raise ValueError(f"{name} {info['version']} is installed, package.json pins {version}: run npm ci")
        if name not in LICENCES:
            raise ValueError(f"{name}: no licence files listed in tools/vendor.py LICENCES")
        files = [f"{name}/{f}" for f in LICENCES[name]]
        source = f"the npm package {name}@{version}"
        if name in UPSTREAM_LICENCES:
            files.append(f"{name}/LICENSE")
            source = UPSTREAM_LICENCES[name].format(version=version)
            if not (assets / name / "LICENSE").is_file():
                raise ValueError(f"{name} ships no licence: save {source} as {assets / name / 'LICENSE'}")
            if old_versions.get(name) not in (None, version) and not licences_checked:
                raise ValueError(
                    f"{name} moved from {old_versions[name]} to {version} and ships no licence: replace "
                    f"{assets / name / 'LICENSE'} by {source}, then run tools/vendor.py --licences-checked"
                )
        packages.append(
            {
                "name": name,
                "version": version,
                "licence": info.get("license", ""),
                "licence_files": files,
                "licence_source": source,
            }
        )

    try:
        served = offline_assets.served_files(modules)
    except FileNotFoundError as err:
        raise ValueError(f"{err.args[0]}, which the book serves, is not in {modules}") from err
    staging = assets.with_name(assets.name + ".new")
    shutil.rmtree(staging, ignore_errors=True)
    try:
        for p in packages:
            for f in p["licence_files"]:
                origin = assets / f if p["name"] in UPSTREAM_LICENCES else modules / f
                if not origin.is_file():
                    raise ValueError(f"licence file {f} not found in {origin.parent}")
                (staging / f).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(origin, staging / f)
        for src, _ in served:
            (staging / src).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(modules / src, staging / src)
        names = [p["name"] for p in packages]
        paths = sorted({src for src, _ in served} | {f for p in packages for f in p["licence_files"]})
        files = {
            path: {
                "package": _package_of(path, names),
                "bytes": (staging / path).stat().st_size,
                "sha256": sha256(staging / path),
            }
            for path in paths
        }
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    shutil.rmtree(assets, ignore_errors=True)
    staging.rename(assets)
    result = {"about": ABOUT, "packages": packages, "files": files}
    manifest.write_text(json.dumps(result, indent=1) + "\n")
    return result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--licences-checked",
        action="store_true",
        help="the upstream licence of a package that ships none was replaced for its new version",
    )
    args = parser.parse_args(argv)
    try:
        result = refresh(licences_checked=args.licences_checked)
    except ValueError as err:
        print(f"tools/vendor.py: {err}", file=sys.stderr)
        return 1
    total = sum(f["bytes"] for f in result["files"].values())
    for p in result["packages"]:
        print(f"{p['name']} {p['version']} ({p['licence']})")
    print(f"{len(result['files'])} files, {total / 1e6:.1f} MB, in {offline_assets.ASSETS_DIR.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
