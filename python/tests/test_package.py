"""Library loading, version and pip installation."""

import os
import re
import shutil
import subprocess
import sys

import pytest

import libtrav as lt

PYDIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_py(code, env_update, cwd, path):
    env = {k: v for k, v in os.environ.items() if k not in ("TRAV_LIBRARY", "PYTHONPATH")}
    env.update(env_update)
    env["PYTHONPATH"] = path
    return subprocess.run([sys.executable, "-c", code], env=env, cwd=cwd,
                          capture_output=True, text=True, timeout=120)


def test_version():
    assert lt.__version__ == lt._lib.trav_version().decode()
    assert re.fullmatch(r"\d+\.\d+\.\d+", lt.__version__)
    with open(os.path.join(PYDIR, "pyproject.toml")) as f:
        toml = f.read()
    assert f'version = "{lt.__version__}"' in toml, "pyproject.toml version != trav_version()"
    assert os.path.exists(lt.library_path) or "/" not in lt.library_path


def test_trav_library_errors(tmp_path):
    r = run_py("import libtrav", {"TRAV_LIBRARY": str(tmp_path / "nope.so")}, tmp_path, PYDIR)
    assert r.returncode != 0 and "TRAV_LIBRARY=" in r.stderr and "does not exist" in r.stderr
    (tmp_path / "junk.so").write_text("not a library")
    r = run_py("import libtrav", {"TRAV_LIBRARY": str(tmp_path / "junk.so")}, tmp_path, PYDIR)
    assert r.returncode != 0 and "cannot load" in r.stderr and "junk.so" in r.stderr


def test_not_found_lists_where_it_looked(tmp_path):
    # a copy of the package outside any checkout, without a bundled library
    shutil.copytree(os.path.join(PYDIR, "libtrav"), tmp_path / "pkg" / "libtrav",
                    ignore=shutil.ignore_patterns("libtrav.so", "__pycache__"))
    r = run_py("import libtrav; print(libtrav.library_path)", {}, tmp_path, str(tmp_path / "pkg"))
    if r.returncode == 0:
        pytest.skip(f"a system libtrav is installed ({r.stdout.strip()})")
    for what in ("cannot find libtrav.so", "$TRAV_LIBRARY: not set", "package directory",
                 "source checkout", "system library path"):
        assert what in r.stderr, r.stderr


def test_package_directory_copy_is_found(tmp_path):
    shutil.copytree(os.path.join(PYDIR, "libtrav"), tmp_path / "pkg" / "libtrav",
                    ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(lt.library_path, tmp_path / "pkg" / "libtrav" / "libtrav.so")
    r = run_py("import libtrav; print(libtrav.library_path)", {}, tmp_path, str(tmp_path / "pkg"))
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == str(tmp_path / "pkg" / "libtrav" / "libtrav.so")


def test_pip_install(tmp_path):
    """pip install of a copy of python/ with libtrav.so bundled, offline."""
    setuptools = pytest.importorskip("setuptools")
    try:
        import wheel  # noqa: F401  (setuptools < 70.1 builds wheels with it)
    except ImportError:
        if tuple(int(x) for x in setuptools.__version__.split(".")[:2]) < (70, 1):
            pytest.skip("offline install needs the `wheel` package or setuptools >= 70.1")
    src = tmp_path / "src"
    shutil.copytree(PYDIR, src, ignore=shutil.ignore_patterns(
        "__pycache__", "*.egg-info", "build", ".pytest_cache", "tests"))
    shutil.copy(lt.library_path, src / "libtrav" / "libtrav.so")
    import libtrav.render as lr
    shutil.copy(lr.library_path(), src / "libtrav" / "libtrav-render.so")
    target = tmp_path / "site"
    r = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-index", "--no-deps",
                        "--no-build-isolation", "--disable-pip-version-check",
                        "--target", str(target), str(src)],
                       capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert (target / "libtrav" / "libtrav.so").exists()
    assert (target / "libtrav" / "hmap.py").exists()
    code = ("import libtrav, numpy as np; print(libtrav.library_path); "
            "hm = libtrav.HeightMap(np.zeros((101, 101)), 0.1); "
            "print(libtrav.sample_patches(hm, [[5, 5, 0]])[1][0])")
    r = run_py(code, {}, tmp_path, str(target))
    assert r.returncode == 0, r.stderr
    lines = r.stdout.split()
    assert lines[0] == str(target / "libtrav" / "libtrav.so") and lines[1] == "True"
    # the bundled pictures library, found in the package directory on first use
    code = ("import libtrav.render as lr, numpy as np; print(lr.loaded()); "
            "lr.render_map(np.zeros((3, 4))); print(lr.library_path())")
    r = run_py(code, {}, tmp_path, str(target))
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["False", str(target / "libtrav" / "libtrav-render.so")]
