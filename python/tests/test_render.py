"""libtrav.render: the pictures library is loaded only when used, and draws."""

import os
import subprocess
import sys

import numpy as np
import pytest

import libtrav as lt

PYDIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Mesa, GL and the LLVM that Mesa's software rasteriser brings in
HEAVY = ("libtrav-render", "libOSMesa", "libGL", "libglapi", "libLLVM")

PROBE = r"""
import sys
def mapped():
    with open("/proc/self/maps") as f:
        return sorted({l.split()[-1].rsplit("/", 1)[-1] for l in f if "/" in l})
def heavy():
    return [m for m in mapped() if m.startswith(tuple(sys.argv[1].split(",")))]
import numpy as np
import libtrav
import libtrav.render as lr
print("import", heavy(), lr.loaded())
hm = libtrav.HeightMap(np.zeros((101, 101)), 0.1)
libtrav.sample_patches(hm, [[5, 5, 0]])
print("core-use", heavy(), lr.loaded())
lr.render_map(np.zeros((4, 5)))
print("drawn", heavy(), lr.loaded())
"""


def test_core_import_loads_no_pictures():
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = PYDIR
    r = subprocess.run([sys.executable, "-c", PROBE, ",".join(HEAVY)], env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "import [] False", lines
    assert lines[1] == "core-use [] False", lines
    assert lines[2].startswith("drawn [") and lines[2].endswith("True"), lines
    assert "'libtrav-render.so" in lines[2], lines


def test_core_feature_query():
    assert lt.has_feature("osmesa") is False  # never the core's
    assert lt.has_feature("no-such-feature") is False
    assert isinstance(lt.has_feature("bullet"), bool)


def test_render_map(tmp_path):
    import libtrav.render as lr
    v = np.linspace(0, 1, 20 * 30, dtype=np.float32).reshape(20, 30)
    v[0, 0] = np.nan
    out = tmp_path / "m.png"
    rgba = lr.render_map(v, cell=0.5, cmap="gray", vmin=0, vmax=1, title="ramp", path=out)
    assert rgba.dtype == np.uint8 and rgba.ndim == 3 and rgba.shape[2] == 4
    assert rgba.shape[0] > 20 and rgba.shape[1] > 30  # map + title + colour bar
    with open(out, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    px = rgba.reshape(-1, 4)
    # the nodata cell in the default light grey, the ramp's two ends in black and white
    assert (px[:, :3] == (200, 200, 200)).all(axis=1).any()
    assert (px[:, :3] == 0).all(axis=1).any() and (px[:, :3] == 255).all(axis=1).any()
    # the same call again gives the same picture
    assert np.array_equal(rgba, lr.render_map(v, cell=0.5, cmap="gray", vmin=0, vmax=1,
                                              title="ramp"))


def test_render_map_bad_input(tmp_path):
    import libtrav.render as lr
    with pytest.raises(lt.TravInvalidError):
        lr.render_map(np.zeros(5))
    with pytest.raises(lt.TravInvalidError, match="viridis"):
        lr.render_map(np.zeros((3, 3)), cmap="rainbow")
    with pytest.raises(lt.TravIOError):
        lr.render_map(np.zeros((3, 3)), path=tmp_path / "no" / "dir" / "x.png")


def test_render_3d(tmp_path):
    import libtrav.render as lr
    y, x = np.mgrid[0:60, 0:80]
    z = np.exp(-((x - 40.0) ** 2 + (y - 30.0) ** 2) / 200.0) * 3
    with lt.HeightMap(z, 0.2) as hm:
        if not lr.has_feature("osmesa"):
            with pytest.raises(lt.TravUnsupportedError):
                lr.render_3d(hm, width=64, height=48)
            return
        rgba = lr.render_3d(hm, width=160, height=120, path=tmp_path / "h.png")
        assert rgba.shape == (120, 160, 4)
        assert (tmp_path / "h.png").stat().st_size > 0
        # not a blank picture: the terrain covers part of the white background
        assert (rgba[..., :3] != 255).any(axis=2).mean() > 0.1
        by_values = lr.render_3d(hm, z, width=160, height=120, cmap="viridis")
        assert by_values.shape == (120, 160, 4) and not np.array_equal(by_values, rgba)
        with pytest.raises(lt.TravInvalidError):
            lr.render_3d(hm, np.zeros((3, 3)))
