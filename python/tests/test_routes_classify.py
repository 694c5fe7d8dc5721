"""The route benchmark's failure diagnosis (scripts/routes/diagnose.py,
docs/routes.md "Diagnosis"): classify() on synthetic inputs, the maps'
interpolation at a stop, and the distance to the planned line."""

import math
import os
import sys

import numpy as np
import pytest

from conftest import REPO

sys.path[:0] = [os.path.join(REPO, "scripts", "routes"), os.path.join(REPO, "scripts", "report")]
import diagnose as dg  # noqa: E402
import bench  # noqa: E402

NAN = float("nan")


def stop(**kw):
    d = {"map_L_stop": 0.9, "truth_L_stop": 0.9, "truth_L_around": [0.9, 0.9, 0.9, 0.9],
         "offline_m": 0.3, "steer_deg": 5.0}
    d.update(kw)
    return d


@pytest.mark.parametrize("kw, cls", [
    # the truth is poor at the stop where the maps say good, and poor at a map point too: the model
    ({"truth_L_stop": 0.1, "truth_L_around": [0.9, 0.2, 0.9, NAN]}, "model error"),
    # the truth is poor at the stop but good at every map point around it: the spacing
    ({"truth_L_stop": 0.1, "truth_L_around": [0.9, 0.8, NAN, 0.7]}, "between map points"),
    # no truth at any map point around: cannot blame the spacing
    ({"truth_L_stop": 0.1, "truth_L_around": [NAN] * 4}, "model error"),
    ({"offline_m": dg.OFFLINE_M + 0.5}, "off-line"),
    ({"steer_deg": 30.0}, "turning"),
    ({"steer_deg": 30.0, "offline_m": dg.OFFLINE_M + 0.5}, "off-line"),
    ({"map_L_stop": 0.2, "truth_L_stop": 0.1}, "planned on poor ground"),
    ({"truth_L_stop": NAN}, "no truth"),
    ({}, "unexplained"),
])
def test_classes(kw, cls):
    c, flags = dg.classify(stop(**kw))
    assert c == cls
    assert c in dg.CLASSES
    assert (flags[0] if flags else "unexplained") == c


def test_model_error_wins_over_turning_and_keeps_the_flags():
    c, flags = dg.classify(stop(truth_L_stop=0.0, truth_L_around=[0.1] * 4, steer_deg=40, offline_m=3))
    assert c == "model error"
    assert flags == ["model error", "off-line", "turning"]


def test_thresholds_are_inclusive_as_documented():
    assert dg.classify(stop(steer_deg=dg.TURN_DEG))[0] == "turning"
    assert dg.classify(stop(offline_m=dg.OFFLINE_M))[0] == "unexplained"     # more than the threshold
    assert dg.classify(stop(map_L_stop=dg.L_POOR, truth_L_stop=dg.L_POOR))[0] == "unexplained"


def test_map_L_at_interpolates_position_and_heading(tmp_path):
    # 8 headings, heading k has L = k / 10 + x / 100 on a 1 m grid: bilinear in x, linear in heading
    tifffile = pytest.importorskip("tifffile")
    ny, nx = 6, 8
    x = np.arange(nx) + 0.5
    bands, desc = [], []
    for k in range(8):
        for m in "LEA":
            bands.append(np.broadcast_to((k / 10 + x / 100) if m == "L" else np.zeros(nx), (ny, nx)))
            desc.append(f"{m} h={45 * k}deg v=1.30")
    meta = "<GDALMetadata>" + "".join(
        f'<Item name="DESCRIPTION" sample="{i}" role="description">{d}</Item>' for i, d in enumerate(desc)) \
        + "</GDALMetadata>"
    p = tmp_path / "maps.tif"
    tifffile.imwrite(p, np.stack(bands).astype(np.float32), planarconfig="separate",
                     extratags=[(33550, "d", 3, (1.0, 1.0, 0.0), True),
                                (33922, "d", 6, (0, 0, 0, 0.0, float(ny), 0), True),
                                (42112, "s", 0, meta, True)])
    v, pts = dg.map_L_at(p, 3.0, 2.5, 67.5)          # between x = 2.5 and 3.5, heading between k = 1 and 2
    assert v == pytest.approx(0.15 + 3.0 / 100, abs=1e-6)
    assert len(pts) == 4 and {round(q[0], 2) for q in pts} == {2.5, 3.5}
    v, _ = dg.map_L_at(p, 3.0, 2.5, 337.5)           # wraps from heading 7 to heading 0
    assert v == pytest.approx(0.35 + 3.0 / 100, abs=1e-6)


def test_dist_to_line():
    xy = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
    d = bench.dist_to_line([5.0, 12.0, 10.0, -3.0], [1.0, 5.0, 12.0, -4.0], xy)
    assert d == pytest.approx([1.0, 2.0, 2.0, 5.0])
    assert math.isclose(bench.dist_to_line(10.0, 0.0, xy)[0], 0.0)
