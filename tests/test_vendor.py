"""The book's committed JavaScript (book/_vendor): every file the book serves is there, as the manifest says.

The manifest ``book/_vendor/VENDORED.json`` is checked against the files themselves (sha256 recomputed
here), against what ``book/_ext/offline_assets.py`` serves and ``_config.yml`` loads, and against the
versions pinned in ``book/_vendor/package.json`` and its lock file. ``tools/vendor.py``, which writes the
manifest after ``npm ci``, is run on a small stand-in for ``node_modules``.
"""

import hashlib
import json
import shutil
import sys
from pathlib import Path

import pytest
import yaml
from sphinx.errors import ExtensionError

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import editions  # noqa: E402
import vendor  # noqa: E402

oa = vendor.offline_assets
VENDOR = ROOT / "book" / "_vendor"
ASSETS = VENDOR / "assets"
MANIFEST = json.loads((VENDOR / "VENDORED.json").read_text())
FILES = MANIFEST["files"]
PACKAGES = {p["name"]: p for p in MANIFEST["packages"]}
# words every copy of the licence contains
LICENCE_WORDS = {
    "Apache-2.0": "Apache License",
    "MIT": "Permission is hereby granted, free of charge",
    "BSD-3-Clause": "Neither the name of",
}


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_the_paths_are_the_installed_ones():
    assert oa.ASSETS_DIR == ASSETS and oa.MANIFEST == VENDOR / "VENDORED.json"


def test_every_file_of_the_manifest_exists_with_its_sha256():
    assert len(FILES) > 100
    for path, entry in FILES.items():
        f = ASSETS / path
        assert f.is_file(), f"{path} is in the manifest but not committed"
        assert f.stat().st_size == entry["bytes"], path
        assert _sha(f) == entry["sha256"], f"{path} differs from the manifest: run make vendor"
        assert path.startswith(entry["package"] + "/") and entry["package"] in PACKAGES


def test_nothing_is_committed_that_the_manifest_does_not_list():
    committed = {p.relative_to(ASSETS).as_posix() for p in ASSETS.rglob("*") if p.is_file()}
    assert committed == set(FILES)
    assert not [p for p in committed if p.endswith(".map")], "source maps are not served"


def test_the_manifest_is_the_served_files_and_the_licences():
    served = {src for src, _ in oa.served_files()}
    licences = {f for p in PACKAGES.values() for f in p["licence_files"]}
    assert served <= set(FILES)
    assert set(FILES) == served | licences
    # each source of ASSETS is served (a directory: the files below it)
    for src, _ in oa.ASSETS:
        below = [s for s in served if s == src or s.startswith(src + "/")]
        assert below, src
    dist = "@jupyter-widgets/html-manager/dist/"
    fonts = [s for s in served if s.startswith(dist) and s.rsplit(".", 1)[-1] in ("woff2", "woff", "ttf", "eot", "svg")]
    assert len(fonts) == 15  # the widgets' three font families, five formats each
    destinations = [dst for _, dst in oa.served_files()]
    assert len(set(destinations)) == len(destinations)


def test_the_configuration_loads_served_files():
    config = yaml.safe_load((ROOT / "_config.yml").read_text())["sphinx"]["config"]
    served = {"vendor/" + dst for _, dst in oa.served_files()} | {"vendor/widgets-paths.js"}
    loaded = [config["mathjax_path"], *config["nb_ipywidgets_js"]]
    assert len(loaded) == 4
    for path in loaded:
        assert path in served, f"_config.yml loads {path}, which the book does not serve"


def test_each_package_has_its_licence():
    for name, p in PACKAGES.items():
        assert p["licence_files"], f"{name} has no licence file"
        for f in p["licence_files"]:
            assert f in FILES and f.startswith(name + "/")
        own = (ASSETS / p["licence_files"][0]).read_text()
        assert LICENCE_WORDS[p["licence"]] in own, f"{p['licence_files'][0]} is not the {p['licence']} licence"


def test_versions_are_the_pinned_ones():
    pins = json.loads((VENDOR / "package.json").read_text())["dependencies"]
    assert {n: p["version"] for n, p in PACKAGES.items()} == pins
    lock = json.loads((VENDOR / "package-lock.json").read_text())["packages"]
    for name, version in pins.items():
        assert lock[f"node_modules/{name}"]["version"] == version
    # the files themselves name these versions
    assert "RequireJS " + pins["requirejs"] in (ASSETS / "requirejs/require.js").read_text()[:300]
    mathjax = (ASSETS / "mathjax/es5/tex-mml-chtml.js").read_text()
    assert f'VERSION="{pins["mathjax"]}"' in mathjax or f"VERSION='{pins['mathjax']}'" in mathjax


def test_a_missing_asset_names_make_vendor(tmp_path, monkeypatch):
    monkeypatch.setattr(oa, "ASSETS_DIR", tmp_path / "assets")
    with pytest.raises(ExtensionError, match="make vendor") as err:
        oa._check(None, None)
    assert "mathjax/es5/tex-mml-chtml.js" in str(err.value)
    with pytest.raises(FileNotFoundError, match="tex-mml-chtml"):
        oa.served_files(tmp_path)


def test_the_students_edition_carries_the_assets(tmp_path):
    out = editions.write_student_book_source(tmp_path / "src")
    copied = out / "book" / "_vendor" / "assets"
    assert not copied.is_symlink()
    for src, _ in oa.served_files():
        assert _sha(copied / src) == FILES[src]["sha256"], src
    assert not (out / "book" / "_vendor" / "node_modules").exists()


# --------------------------------------------------------------------- tools/vendor.py on a stand-in


def _stand_in(tmp_path: Path, versions: dict[str, str]) -> tuple[Path, Path, Path]:
    """A node_modules with one small file per served file, the licences and the packages' versions."""
    modules = tmp_path / "node_modules"
    for src, _ in oa.served_files():
        f = modules / src
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text(f"stand-in for {src}\n")
    for src in ("mathjax/es5/unused.js.map", "@jupyter-widgets/html-manager/dist/embed.js.map"):
        (modules / src).write_text("not served\n")
    for name, version in versions.items():
        (modules / name / "package.json").write_text(json.dumps({"version": version, "license": "MIT"}))
        for f in vendor.LICENCES[name]:
            (modules / name / f).write_text(f"licence of {name}\n")
    package_json = tmp_path / "package.json"
    package_json.write_text(json.dumps({"dependencies": versions}))
    assets = tmp_path / "assets"
    (assets / "requirejs").mkdir(parents=True)
    (assets / "requirejs" / "LICENSE").write_text("upstream licence of requirejs\n")
    return modules, assets, package_json


def test_vendor_refresh_copies_what_is_served_and_hashes_it(tmp_path):
    pins = {n: p["version"] for n, p in PACKAGES.items()}
    modules, assets, package_json = _stand_in(tmp_path, pins)
    manifest = tmp_path / "VENDORED.json"
    result = vendor.refresh(modules, assets, manifest, package_json)
    assert json.loads(manifest.read_text()) == result
    assert set(result["files"]) == set(FILES)  # the same files as the committed ones, no source map
    for path, entry in result["files"].items():
        assert entry["sha256"] == hashlib.sha256((assets / path).read_bytes()).hexdigest()
    assert (assets / "requirejs/LICENSE").read_text() == "upstream licence of requirejs\n"
    assert not assets.with_name("assets.new").exists()
    # a second run (the files are there already) gives the same manifest
    assert vendor.refresh(modules, assets, manifest, package_json) == result


def test_vendor_refuses_other_versions_and_missing_files(tmp_path):
    pins = {n: p["version"] for n, p in PACKAGES.items()}
    modules, assets, package_json = _stand_in(tmp_path, pins)
    manifest = tmp_path / "VENDORED.json"
    vendor.refresh(modules, assets, manifest, package_json)
    before = manifest.read_text()
    # installed mathjax differs from its pin
    (modules / "mathjax" / "package.json").write_text(json.dumps({"version": "3.2.1"}))
    with pytest.raises(ValueError, match="mathjax 3.2.1 is installed, package.json pins"):
        vendor.refresh(modules, assets, manifest, package_json)
    (modules / "mathjax" / "package.json").write_text(json.dumps({"version": pins["mathjax"]}))
    # a served file is missing: nothing is changed
    (modules / "requirejs" / "require.js").unlink()
    with pytest.raises(ValueError, match="requirejs/require.js"):
        vendor.refresh(modules, assets, manifest, package_json)
    assert manifest.read_text() == before and (assets / "requirejs" / "require.js").is_file()
    (modules / "requirejs" / "require.js").write_text("new\n")
    # requirejs ships no licence: a new version needs its upstream licence checked
    newer = dict(pins, requirejs="2.3.8")
    package_json.write_text(json.dumps({"dependencies": newer}))
    (modules / "requirejs" / "package.json").write_text(json.dumps({"version": "2.3.8"}))
    with pytest.raises(ValueError, match=r"2\.3\.7 to 2\.3\.8.*blob/2\.3\.8/LICENSE"):
        vendor.refresh(modules, assets, manifest, package_json)
    result = vendor.refresh(modules, assets, manifest, package_json, licences_checked=True)
    assert {p["name"]: p["version"] for p in result["packages"]}["requirejs"] == "2.3.8"
    # without its licence the package is refused
    shutil.rmtree(assets / "requirejs")
    with pytest.raises(ValueError, match="ships no licence"):
        vendor.refresh(modules, assets, manifest, package_json)
