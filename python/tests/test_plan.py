"""libtrav.plan: the C planner from Python, against `trav plan` on the maps
`trav sweep` wrote for the same terrain, and on hand-made maps; bad input."""

import json
import os
import re

import numpy as np
import pytest

import libtrav as lt
from conftest import REPO, smooth_random_terrain, write_asc

GOLDEN = os.path.join(REPO, "tests", "data", "cnn", "golden.trvw")
VEHICLE = os.path.join(REPO, "vehicles", "forwarder.ini")
WEST, NORTH, CELL = 1000.0, 5040.0, 0.2
START, GOAL = (1008.0, 5015.0), (1032.0, 5033.0)


@pytest.fixture(scope="module")
def dem():
    return smooth_random_terrain(np.random.default_rng(11), 161, 201, amp=0.8)


@pytest.fixture(scope="module")
def maps(dem):
    with lt.HeightMap.from_transform(dem, (WEST, CELL, 0.0, NORTH, 0.0, -CELL)) as hm:
        return lt.sweep(hm, GOLDEN, speeds=[1.3, 2.0], headings=8, spacing=1.0)


@pytest.fixture
def cli_maps(trav, tmp_path, dem):
    write_asc(tmp_path / "t.asc", dem, WEST, NORTH, CELL)
    trav("sweep", "--terrain", tmp_path / "t.asc", "--weights", GOLDEN, "--speed", "1.3,2",
         "--spacing", "1", "--quiet", "-o", tmp_path / "maps.tif")
    return tmp_path / "maps.tif"


def cli_plan(trav, tmp_path, maps_tif, *args, start=START, goal=GOAL):
    out = tmp_path / "p.geojson"
    p = trav("plan", "--maps", maps_tif, "--from", "%r,%r" % start, "--to", "%r,%r" % goal,
             *args, "-o", out)
    return json.loads(out.read_text())["features"], p


def same_as_cli(path, feature):
    """The Python path equals the CLI's to the precision the GeoJSON holds."""
    props = feature["properties"]
    xy = np.array(feature["geometry"]["coordinates"])
    assert xy.shape == path.xy.shape
    np.testing.assert_allclose(path.xy, xy, atol=6e-4)            # %.3f
    for k in ("L", "E", "A"):
        np.testing.assert_allclose(getattr(path, k), props[k], rtol=1e-4, atol=1e-9)  # %.5g
    np.testing.assert_allclose(path.step_cost, props["step_cost"], rtol=1e-4, atol=1e-9)
    np.testing.assert_allclose(path.cum_cost, props["cum_cost"], rtol=1e-4, atol=1e-9)
    assert path.heading_deg.tolist() == props["heading_deg"]
    for k in ("total_cost", "max_cost", "min_L", "length_m", "energy_J", "time_s", "energy_turns_J",
              "heading_change_rad"):
        assert path.stats[k] == pytest.approx(props[k], rel=1e-5, abs=1e-9), k   # %.6g
    assert path.stats["turns"] == props["turns"]
    assert path.stats["expanded"] == props["expanded"]
    assert path.cost_kind == props["cost_kind"] and path.planner == props["planner"]
    mine = path.to_geojson()["properties"]
    assert set(mine) == set(props)


@pytest.mark.parametrize("args, kw", [
    ([], {}),
    (["--cost", "locomotion"], dict(cost="locomotion")),
    (["--cost", "weighted", "--w-time", "1", "--w-energy", "0", "--w-wear", "5"],
     dict(cost="weighted", weights=(1, 0, 5))),
    (["--cost", "weighted", "--w-energy", "3"], dict(cost="weighted", weights={"energy": 3})),
    (["--astar"], dict(astar=True)),
    (["--turn-radius", "5"], dict(turn_radius=5.0)),
    (["--vehicle", VEHICLE], dict(vehicle=VEHICLE)),
    (["--turn-energy", "0"], dict(turn_energy=0)),
    (["--vehicle", VEHICLE, "--turn-energy", "1000"], dict(vehicle=VEHICLE, turn_energy=1000)),
    (["--speed", "2", "--clip", "0.2"], dict(speed=2.0, clip=0.2)),
    (["--speed", "auto"], dict(speed="auto")),
    (["--speed", "auto", "--speed-change", "free", "--astar"],
     dict(speed="auto", speed_change="free", astar=True)),
    (["--speed", "auto", "--vehicle", VEHICLE], dict(speed="auto", vehicle=VEHICLE)),
])
def test_plan_equals_trav_plan(trav, tmp_path, cli_maps, maps, args, kw):
    feats, _ = cli_plan(trav, tmp_path, cli_maps, *args)
    path = lt.plan(maps, START, GOAL, **kw)
    same_as_cli(path, feats[0])
    assert path.xy[0] == pytest.approx(START, abs=0.5)
    assert path.xy[-1] == pytest.approx(GOAL, abs=0.5)
    assert path.cost == path.cum_cost[-1] == path.stats["total_cost"]


def test_vehicle_turn_radius(trav, tmp_path, cli_maps):
    _, p = cli_plan(trav, tmp_path, cli_maps, "--vehicle", VEHICLE)
    r = lt.vehicle_turn_radius(VEHICLE)
    assert ("%.2f m" % r) in p.stderr and r == pytest.approx(6.73, abs=0.005)


def test_vehicle_turn_energy(tmp_path):
    """The route energy's turning term of a vehicle: the built-in forwarder's
    31 kJ/rad, scaled by Coulomb's scrub bound mu m g (d + w/2)."""
    assert lt.vehicle_turn_energy(VEHICLE) == pytest.approx(31e3)
    v = tmp_path / "mu08.ini"
    v.write_text("[wheel]\nfriction = 0.8\n")
    assert lt.vehicle_turn_energy(v) == pytest.approx(31e3 * 0.8 / 0.5)


def test_compare_matches_the_cli_table(trav, tmp_path, cli_maps, maps):
    feats, p = cli_plan(trav, tmp_path, cli_maps, "--compare")
    paper = lt.plan(maps, START, GOAL)
    loco = lt.plan(maps, START, GOAL, cost="locomotion")
    same_as_cli(loco, feats[1])
    judged = loco.evaluate(maps, cost="paper")
    row = re.search(r"max cost\s+([\d.]+)\s+([\d.]+)", p.stdout)
    assert float(row.group(1)) == pytest.approx(paper.stats["max_cost"], abs=0.006)
    assert float(row.group(2)) == pytest.approx(judged["max_cost"], abs=0.006)
    assert judged["total_cost"] >= paper.cost - 1e-9      # the paper path is optimal for it


def test_sweep_result_written_by_rasterio_is_read_by_trav_plan(trav, tmp_path, maps):
    pytest.importorskip("rasterio")
    maps.to_rasterio(tmp_path / "py.tif")
    feats, _ = cli_plan(trav, tmp_path, tmp_path / "py.tif")
    same_as_cli(lt.plan(maps, START, GOAL), feats[0])


def uniform_maps(nx=10, ny=8, L=1.0, E=0.5, A=0.1):
    shape = (8, ny, nx)
    return {"L": np.full(shape, L, np.float32), "E": np.full(shape, E, np.float32),
            "A": np.full(shape, A, np.float32),
            "transform": (0.0, 2.0, 0.0, 2.0 * ny, 0.0, -2.0), "speed": 1.0}


def test_plan_on_uniform_maps():
    m = uniform_maps()
    # points at x = 1, 3, ..., 19 and y = 15, 13, ..., 1 (pixel centres of 2 m cells)
    p = lt.plan(m, (1.2, 7.1), (14.9, 6.8))
    assert p.xy.tolist() == [[x, 7.0] for x in range(1, 17, 2)]
    assert p.ij[:, 1].tolist() == [4] * 8 and p.ij[0, 0] == 0
    assert p.cost == pytest.approx(7 * 0.6)               # E/L + A per unit step
    assert p.stats["length_m"] == pytest.approx(14.0)
    assert p.stats["time_s"] == pytest.approx(14.0)       # 14 m at 1 m/s, L = 1
    assert p.stats["energy_J"] == pytest.approx(0.5 * 700e3 * 14.0)
    assert (p.heading == 0).all() and p.stats["turns"] == 0
    assert len(p) == 8 and "paper cost" in repr(p)
    p2 = lt.plan(dict(m, grid=lt.Grid(10, 8, 2.0, 1.0, 15.0)), (1, 7), (15, 7))
    assert p2.xy.tolist() == p.xy.tolist()
    diag = lt.plan(m, (1, 15), (7, 9))                     # three steps north-west -> south-east
    assert diag.heading.tolist() == [7] * 4 and diag.cost == pytest.approx(3 * np.sqrt(2) * 0.6)
    loc = lt.plan(m, (1, 7), (15, 7), cost="locomotion")
    assert loc.cost == pytest.approx(7.0)
    assert p.evaluate(m, cost="locomotion")["total_cost"] == pytest.approx(7.0)


def test_unreachable_and_nodata():
    m = uniform_maps()
    for k in ("L", "E", "A"):
        m[k][:, :, 5] = np.nan                              # a wall of nodata, all headings
    with pytest.raises(lt.TravUnreachableError):
        lt.plan(m, (1, 7), (17, 7))
    with pytest.raises(lt.TravNonFiniteError, match="start .* without map data"):
        lt.plan(m, (11, 7), (17, 7))


def test_bad_input(maps):
    with pytest.raises(lt.TravInvalidError,
                       match=r"unknown cost 'fastest' \(paper, locomotion, weighted\)"):
        lt.plan(maps, START, GOAL, cost="fastest")
    with pytest.raises(lt.TravInvalidError, match="unknown cost 2"):
        lt.plan(maps, START, GOAL, cost=2)
    with pytest.raises(lt.TravInvalidError, match="only used with cost='weighted'"):
        lt.plan(maps, START, GOAL, weights=(1, 1, 1))
    with pytest.raises(lt.TravInvalidError, match="not all 0"):
        lt.plan(maps, START, GOAL, cost="weighted", weights=(0, 0, 0))
    with pytest.raises(lt.TravInvalidError, match="unknown weight 'speed'"):
        lt.plan(maps, START, GOAL, cost="weighted", weights={"speed": 1})
    with pytest.raises(lt.TravInvalidError, match="weights must be"):
        lt.plan(maps, START, GOAL, cost="weighted", weights=(1, 2))
    with pytest.raises(lt.TravRangeError, match="start .* is outside the maps"):
        lt.plan(maps, (0.0, 0.0), GOAL)
    with pytest.raises(lt.TravRangeError, match="goal .* is outside the maps"):
        lt.plan(maps, START, (2000.0, 5020.0))
    with pytest.raises(lt.TravNonFiniteError, match="without map data"):
        g = maps.grid                                         # the corner point: no patch fits
        lt.plan(maps, (g.x0_m - 0.4 * g.cell_m, g.y0_m + 0.4 * g.cell_m), GOAL)
    with pytest.raises(lt.TravInvalidError, match="start must be"):
        lt.plan(maps, (1.0,), GOAL)
    with pytest.raises(lt.TravInvalidError, match="clip minimum"):
        lt.plan(maps, START, GOAL, clip=1.5)
    with pytest.raises(lt.TravInvalidError, match="no maps at 1.7 m/s"):
        lt.plan(maps, START, GOAL, speed=1.7)
    with pytest.raises(lt.TravInvalidError, match="start_heading"):
        lt.plan(maps, START, GOAL, turn_radius=5, start_heading=8)
    with pytest.raises(lt.TravIOError):
        lt.plan(maps, START, GOAL, vehicle="/nonexistent/v.ini")
    with pytest.raises(lt.TravInvalidError, match="not both"):
        lt.plan(maps, START, GOAL, vehicle=VEHICLE, turn_radius=3)
    with pytest.raises(lt.TravInvalidError, match="turn_radius="):
        lt.plan(maps, START, GOAL, vehicle=6.7)
    with pytest.raises(lt.TravInvalidError, match="SweepResult or a mapping"):
        lt.plan(np.zeros((8, 3, 3)), START, GOAL)


def test_bad_maps():
    m = uniform_maps()
    with pytest.raises(lt.TravShapeError, match=r"L maps have shape \(7, 8, 10\)"):
        lt.plan(dict(m, L=m["L"][:7]), (1, 7), (15, 7))
    with pytest.raises(lt.TravShapeError, match="E maps have shape"):
        lt.plan(dict(m, E=m["E"][:, :, :9]), (1, 7), (15, 7))
    with pytest.raises(lt.TravShapeError, match=r"expected \(8, ny, nx\)"):
        lt.plan(dict(m, L=m["L"][0]), (1, 7), (15, 7))
    with pytest.raises(lt.TravInvalidError, match="lacks A"):
        lt.plan({k: v for k, v in m.items() if k != "A"}, (1, 7), (15, 7))
    with pytest.raises(lt.TravInvalidError, match="'grid' or a 'transform'"):
        lt.plan({k: v for k, v in m.items() if k != "transform"}, (1, 7), (15, 7))
    with pytest.raises(lt.TravInvalidError, match="rotated"):
        lt.plan(dict(m, transform=(0.0, 2.0, 0.5, 16.0, 0.0, -2.0)), (1, 7), (15, 7))
    with pytest.raises(lt.TravInvalidError, match="map speed"):
        lt.plan(dict(m, speed=0.0), (1, 7), (15, 7))


def test_sweep_without_the_8_headings(tmp_path):
    z = smooth_random_terrain(np.random.default_rng(1), 121, 121, amp=0.5)
    with lt.HeightMap(z, 0.25) as hm:
        r = lt.sweep(hm, GOLDEN, headings=4, spacing=2.0)
    with pytest.raises(lt.TravInvalidError, match="heading 45 deg are missing"):
        lt.plan(r, (10, 10), (20, 20))


def test_risk_and_floor_on_hand_made_maps():
    """--risk and --min-l from Python: a band of uncertain ground across the
    direct line, with a certain gap at the north end; the risk-aware route
    goes through the gap, the floor refuses when no gap is left."""
    m = uniform_maps(nx=15, ny=9, L=0.9, E=0.2, A=0.05)
    sd = np.zeros((8, 9, 15), np.float32)
    sd[:, 1:, 7] = 0.3                           # column x = 15 m uncertain but for row 0
    with_std = dict(m, L_std=sd, E_std=np.zeros_like(sd), A_std=np.zeros_like(sd))
    start, goal = (1.0, 9.0), (29.0, 9.0)        # row 4, across the band
    plain = lt.plan(with_std, start, goal)
    assert 4 in plain.ij[:, 1].tolist() and plain.stats["min_L"] == pytest.approx(0.9)
    safe = lt.plan(with_std, start, goal, risk=2.0, min_l=0.5)
    cross = [j for (i, j) in safe.ij.tolist() if i == 7]
    assert cross == [0]                          # through the certain gap only
    assert (safe.L - 2.0 * sd[0][safe.ij[:, 1], safe.ij[:, 0]] >= 0.5 - 1e-6).all()
    assert safe.cost > plain.cost                # safety costs length
    sd[:, 0, 7] = 0.3                            # the gap closes
    with pytest.raises(lt.TravRefusedError, match="refused: no route .* floor 0.5"):
        lt.plan(with_std, start, goal, risk=2.0, min_l=0.5)
    with pytest.raises(lt.TravInvalidError, match="standard deviations"):
        lt.plan(m, start, goal, risk=1.0)
    with pytest.raises(lt.TravInvalidError, match="L_std, E_std, A_std or none"):
        lt.plan(dict(m, L_std=sd), start, goal)
    with pytest.raises(lt.TravInvalidError, match="speed_change"):
        lt.plan(m, start, goal, speed_change="sometimes")
    with pytest.raises(lt.TravInvalidError, match="several speeds"):
        lt.plan(m, start, goal, speed="auto")


def test_speed_auto_picks_from_the_sweep_speeds(maps):
    p = lt.plan(maps, START, GOAL, speed="auto", speed_change="free")
    assert set(np.round(p.speeds, 6).tolist()) <= {1.3, 2.0}
    fixed = [lt.plan(maps, START, GOAL, speed=v) for v in (1.3, 2.0)]
    # free speed choice can always do what a one-speed route does
    assert p.cost <= min(f.cost for f in fixed) + 1e-9


def test_floor_holds_at_the_start():
    """--min-l holds at every pose of the route, the start included (a route
    that never leaves a no-go start is refused too)."""
    m = uniform_maps(nx=10, ny=8, L=0.9)
    m["L"][:, 4, 0] = 0.3                       # the start point (1, 7) is poor in every heading
    with pytest.raises(lt.TravRefusedError, match=r"lowest L, 0.300, at \(1.000, 7.000\)"):
        lt.plan(m, (1, 7), (15, 7), min_l=0.5)
    with pytest.raises(lt.TravRefusedError, match=r"starts at \(1.000, 7.000\).* below the floor 0.5"):
        lt.plan(m, (1, 7), (1, 7), min_l=0.5)
    ok = lt.plan(m, (3, 7), (15, 7), min_l=0.5)  # from a good point: fine
    assert ok.stats["min_L"] == pytest.approx(0.9)
    one = lt.plan(m, (3, 7), (3, 7), min_l=0.5)  # a one-point route on good ground
    assert len(one) == 1
    assert all(v is not None for v in one.to_geojson()["properties"]["step_cost"])
