"""Optimal paths on traversability maps from Python: the C planner (trav/plan.h).

    r = libtrav.sweep(hm, net, speeds=1.3, headings=8, spacing=1.0)
    path = libtrav.plan(r, start=(7, 7), goal=(33, 33), cost="paper")
    path.xy, path.cost, path.L           # (n, 2) map coordinates, total cost, L per step

One call of trav_plan_run, the function `trav plan` runs, on the same maps: the
same path, cost and statistics as the CLI on the GeoTIFF `trav sweep` wrote.
"""

from __future__ import annotations

import ctypes
import math
import os
from collections.abc import Mapping
from ctypes import byref, c_double

import numpy as np

from . import _lib
from .errors import TravInvalidError, TravShapeError
from .hmap import Grid, _grid_struct, _number
from .sweep import SweepResult

__all__ = ["plan", "Path", "COSTS", "PLAN_HEADINGS", "vehicle_turn_radius"]

#: cost names -> trav_cost_kind
COSTS = {"paper": 0, "locomotion": 1, "weighted": 2}
_COST_NAMES = {v: k for k, v in COSTS.items()}
#: the planner's headings: k * 45 deg, k = 0 (east) .. 7 (south-east), counter-clockwise
PLAN_HEADINGS = 8


def _vehicle(path):
    path = os.fsdecode(path)
    buf = ctypes.create_string_buffer(_lib.VEHICLE_BYTES)
    err = _lib.new_error()
    _lib.check(_lib.trav_vehicle_load(path.encode(), buf, byref(err)), err,
               f"loading the vehicle {path}")
    return path, buf


def vehicle_turn_energy(path) -> float:
    """The route energy's turning term (J per radian of heading change) for
    the vehicle description `path`: trav_vehicle_turn_energy, as `trav plan
    --vehicle` sets it (31 kJ/rad for vehicles/forwarder.ini)."""
    path, buf = _vehicle(path)
    j = c_double()
    if _lib.trav_vehicle_turn_energy(buf, byref(j)) != 0:
        raise TravInvalidError(-1, f"{path}: no turning energy for this vehicle (friction, mass "
                               "and bogie and tyre sizes must be positive)")
    return float(j.value)


def vehicle_turn_radius(path) -> float:
    """Turning radius (m) of the articulation joint for the vehicle
    description `path` (an .ini such as vehicles/forwarder.ini; 6.73 m for
    it): trav_vehicle_load + trav_vehicle_turn_radius, as `trav plan
    --vehicle` computes it."""
    path, buf = _vehicle(path)
    r = c_double()
    st = _lib.trav_vehicle_turn_radius(buf, byref(r))
    if st != 0:
        _lib.check(st, None, f"{path}: the vehicle cannot turn (no articulation angle)")
    return float(r.value)


class _Maps:
    """trav_plan_maps and the arrays it points into (kept alive here)."""

    def __init__(self, maps, speed=None):
        if isinstance(maps, SweepResult):
            s = maps.speed_index(speed)
            order = []
            for k in range(PLAN_HEADINGS):
                try:
                    order.append(maps.heading_index(45.0 * k))
                except TravInvalidError:
                    raise TravInvalidError(
                        -1, f"plan: the maps for heading {45 * k} deg are missing (the sweep "
                        f"has {', '.join('%g' % h for h in maps.headings_deg)} deg); the "
                        "planner needs L, E and A for the 8 headings 0, 45, ..., 315: sweep "
                        "with headings=8") from None
            arrays = [maps.L[s, order], maps.E[s, order], maps.A[s, order]]
            grid = maps.grid
            v = float(maps.speeds[s])
        elif isinstance(maps, Mapping):
            missing = [k for k in ("L", "E", "A") if k not in maps]
            if missing:
                raise TravInvalidError(-1, f"plan: maps lacks {', '.join(missing)} (a mapping "
                                       "needs L, E, A of shape (8, ny, nx) and grid or "
                                       "transform)")
            arrays = [maps["L"], maps["E"], maps["A"]]
            stds = [maps.get(k) for k in ("L_std", "E_std", "A_std")]
            if any(x is not None for x in stds) and not all(x is not None for x in stds):
                raise TravInvalidError(-1, "plan: give all of L_std, E_std, A_std or none")
            if stds[0] is not None:
                arrays += stds
            shp = np.shape(arrays[0])
            if len(shp) != 3:
                raise TravShapeError(-10, f"plan: maps L has shape {shp}; expected (8, ny, nx)")
            if "grid" in maps:
                g = maps["grid"]
                try:
                    grid = Grid(*g)
                except TypeError as e:
                    raise TravInvalidError(-1, f"plan: grid must be a Grid (nx, ny, cell_m, "
                                           f"x0_m, y0_m), not {g!r}") from e
            elif "transform" in maps:
                grid = Grid.from_transform(maps["transform"], shp[1:])
            else:
                raise TravInvalidError(-1, "plan: maps needs a 'grid' or a 'transform' "
                                       "(GDAL geotransform of the maps' pixel corners)")
            v = _number(speed if speed is not None else maps.get("speed", 1.3), "speed")
        else:
            raise TravInvalidError(-1, f"plan: maps must be a SweepResult or a mapping with L, "
                                   f"E, A, not {type(maps).__name__}")
        want = (PLAN_HEADINGS, grid.ny, grid.nx)
        out = []
        for name, a in zip(("L", "E", "A", "L_std", "E_std", "A_std"), arrays):
            a = np.asarray(a)
            if a.shape != want:
                raise TravShapeError(-10, f"plan: the {name} maps have shape {a.shape}; "
                                     f"expected {want} (8 headings k * 45 deg, ny, nx)")
            out.append(np.ascontiguousarray(a, dtype=np.float32))
        self.L, self.E, self.A = out[:3]
        self.std = out[3:]  # kept alive: the struct points into them
        self.grid = grid
        self.speed = v
        fp = _lib.c_float_p
        self.struct = _lib.PlanMapsStruct(_grid_struct(grid), self.L.ctypes.data_as(fp),
                                          self.E.ctypes.data_as(fp), self.A.ctypes.data_as(fp),
                                          v)
        if self.std:
            self.struct.L_std, self.struct.E_std, self.struct.A_std = (
                a.ctypes.data_as(fp) for a in self.std)


def _weights(weights):
    if weights is None:
        return None
    if isinstance(weights, Mapping):
        keys = {"time": "time", "energy": "energy", "wear": "wear",
                "w_time": "time", "w_energy": "energy", "w_wear": "wear"}
        bad = [k for k in weights if k not in keys]
        if bad:
            raise TravInvalidError(-1, f"plan: unknown weight {bad[0]!r} (time, energy, wear)")
        w = {"time": 1.0, "energy": 1.0, "wear": 1.0}
        for k, val in weights.items():
            w[keys[k]] = _number(val, f"weight {k}")
        return w["time"], w["energy"], w["wear"]
    try:
        t = tuple(weights)
    except TypeError:
        t = ()
    if len(t) != 3:
        raise TravInvalidError(-1, f"plan: weights must be (w_time, w_energy, w_wear) or a dict "
                               f"with keys time, energy, wear, not {weights!r}")
    return tuple(_number(x, "weight") for x in t)


SPEED_CHANGES = {"step": 0, "free": 1, "fixed": 2}


def _params(cost, weights, clip, astar, turn_radius, start_heading, risk=0.0, min_l=0.0,
            speed_change="step", turn_energy=None):
    p = _lib.trav_plan_params_default()
    if turn_energy is not None:
        p.turn_j_per_rad = _number(turn_energy, "turn_energy")
    p.risk_k = _number(risk, "risk")
    p.min_l = _number(min_l, "min_l")
    if speed_change not in SPEED_CHANGES:
        raise TravInvalidError(-1, f"plan: unknown speed_change {speed_change!r} "
                               "(step, free, fixed)")
    p.speed_change = SPEED_CHANGES[speed_change]
    if not isinstance(cost, str) or cost not in COSTS:
        raise TravInvalidError(-1, f"plan: unknown cost {cost!r} (paper, locomotion, weighted)")
    p.cost = COSTS[cost]
    w = _weights(weights)
    if w is not None:
        if cost != "weighted":
            raise TravInvalidError(-1, f"plan: weights are only used with cost='weighted', "
                                   f"not cost={cost!r}")
        p.w_time, p.w_energy, p.w_wear = w
    p.clip_min = _number(clip, "clip")
    p.astar = 1 if astar else 0
    p.turn_radius_m = _number(turn_radius, "turn_radius") if turn_radius is not None else 0.0
    if start_heading is not None:
        k = int(start_heading)
        if k != start_heading or not 0 <= k < PLAN_HEADINGS:
            raise TravInvalidError(-1, f"plan: start_heading must be a heading index 0..7 "
                                   f"(k * 45 deg), not {start_heading!r}")
        p.start_heading = k
    return p


def _xy(v, what):
    try:
        x, y = (float(c) for c in v)
    except (TypeError, ValueError) as e:
        raise TravInvalidError(-1, f"plan: {what} must be (x, y) in map metres, not {v!r}") from e
    return x, y


def _stats(s) -> dict:
    return {"total_cost": float(s.total_cost), "max_cost": float(s.max_cost),
            "min_L": float(s.min_L), "length_m": float(s.length_m),
            "energy_J": float(s.energy_j), "time_s": float(s.time_s),
            "turns": int(s.n_turns), "expanded": int(s.expanded),
            "energy_turns_J": float(s.energy_turn_j), "heading_change_rad": float(s.turn_rad)}


class Path(_lib.Owned):
    """A planned path (a trav_path, copied into numpy arrays).

    Attributes (n = number of points, start and goal included):
        xy:        (n, 2) float64, map coordinates of the sweep points visited
        ij:        (n, 2) int64, their (column, row) in the maps (row 0 = north)
        heading:   (n,) int, heading index k (k * 45 deg) of the move reaching
                   each point (the start: of the first move)
        heading_deg, heading_rad: the same as angles
        L, E, A:   (n,) float32, the maps' values at each point for that heading
        step_cost: (n,) float64, the per-point cost c_k there
        cum_cost:  (n,) float64, accumulated path cost
        speeds:    (n,) float64, target speed (m/s) of the segment that starts
                   at each point, the last repeated (GeoJSON speed_mps)
        cost:      total cost (= cum_cost[-1])
        stats:     dict total_cost, max_cost, min_L, length_m, energy_J, time_s,
                   turns, expanded (the properties `trav plan` writes)
        cost_kind, planner ("dijkstra", "astar", "heading-aware"), turn_radius_m,
        weights (w_time, w_energy, w_wear) for the weighted cost, speed_mps
    """

    _destroy_fn = "trav_path_destroy"

    def __init__(self, handle, params, speed):
        self._h = handle
        n = int(_lib.trav_path_size(handle))
        pts = _lib.trav_path_points(handle)
        dt = np.dtype({"names": ["i", "j", "x", "y", "heading", "L", "E", "A", "cost",
                                 "cum_cost", "speed", "L_bound"],
                       "formats": ["<i8", "<i8", "<f8", "<f8", "<i4", "<f4", "<f4", "<f4",
                                   "<f8", "<f8", "<f8", "<f4"],
                       "offsets": [getattr(_lib.PathPointStruct, f).offset for f in
                                   ("i", "j", "x_m", "y_m", "heading", "L", "E", "A",
                                    "cost", "cum_cost", "speed_mps", "L_bound")],
                       "itemsize": ctypes.sizeof(_lib.PathPointStruct)})
        if n:
            raw = ctypes.string_at(pts, n * ctypes.sizeof(_lib.PathPointStruct))
            rec = np.frombuffer(raw, dtype=dt).copy()
        else:
            rec = np.zeros(0, dt)
        self.ij = np.column_stack([rec["i"], rec["j"]]).astype(np.int64)
        self.xy = np.column_stack([rec["x"], rec["y"]]).astype(np.float64)
        self.heading = rec["heading"].astype(np.int64)
        self.L = rec["L"].copy()
        self.E = rec["E"].copy()
        self.A = rec["A"].copy()
        self.step_cost = rec["cost"].copy()
        self.cum_cost = rec["cum_cost"].copy()
        self.L_bound = rec["L_bound"].copy()  # L - K sL (= L without risk)
        # the target speed of the segment starting at each point (the last repeats)
        sp = rec["speed"].astype(np.float64)
        self.speeds = np.append(sp[1:], sp[-1:]) if n else sp
        self.stats = _stats(_lib.trav_path_get_stats(handle).contents)
        self.cost = self.stats["total_cost"]
        self.cost_kind = _COST_NAMES[int(params.cost)]
        self.turn_radius_m = float(params.turn_radius_m)
        self.risk_k = float(params.risk_k)
        self.min_l = float(params.min_l)
        if self.risk_k > 0:
            self.stats["min_L_bound"] = float(
                _lib.trav_path_get_stats(handle).contents.min_L_bound)
        self.speed_choice = None  # "step", "free" or "fixed" when the speed was chosen
        self.planner = ("heading-aware" if params.turn_radius_m > 0
                        else ("astar" if params.astar else "dijkstra"))
        self.weights = ((params.w_time, params.w_energy, params.w_wear)
                        if self.cost_kind == "weighted" else None)
        self.speed_mps = float(speed)

    def __len__(self) -> int:
        return len(self.xy)

    @property
    def heading_deg(self) -> np.ndarray:
        return self.heading * 45.0

    @property
    def heading_rad(self) -> np.ndarray:
        return self.heading * (np.pi / 4)

    def evaluate(self, maps, cost: str = "paper", weights=None, *, speed=None,
                 clip: float = 0.1) -> dict:
        """This path's statistics under other maps or another cost
        (trav_path_evaluate), e.g. the locomotion path judged by the paper's
        cost, as ``trav plan --compare`` prints it.  TravShapeError when a
        point lies outside these maps' grid."""
        if self.closed:
            raise TravInvalidError(-1, "Path is closed")
        m = _Maps(maps, speed)
        p = _params(cost, weights, clip, False, None, None)
        out = _lib.PathStatsStruct()
        err = _lib.new_error()
        _lib.check(_lib.trav_path_evaluate(byref(m.struct), byref(p), self._h, byref(out),
                                           byref(err)), err, "Path.evaluate")
        return _stats(out)

    def to_geojson(self) -> dict:
        """A GeoJSON Feature (LineString) with the properties `trav plan` writes
        (cost_kind, planner, total_cost, ..., and the per-point lists L, E, A,
        step_cost, cum_cost, heading_deg), in full precision."""
        coords = self.xy.tolist()
        if len(coords) == 1:
            coords = coords * 2
        props = {"cost_kind": self.cost_kind, "planner": self.planner}
        if self.turn_radius_m > 0:
            props["turn_radius_m"] = self.turn_radius_m
        if self.speed_choice is not None:
            props["speed_choice"] = self.speed_choice
        if self.risk_k > 0:
            props["risk_k"] = self.risk_k
        if self.min_l > 0:
            props["min_l"] = self.min_l
        if self.weights is not None:
            props.update(w_time=self.weights[0], w_energy=self.weights[1],
                         w_wear=self.weights[2])
        props.update(self.stats)
        props.update(L=self.L.astype(float).tolist(), E=self.E.astype(float).tolist(),
                     A=self.A.astype(float).tolist(), step_cost=self.step_cost.tolist(),
                     cum_cost=self.cum_cost.tolist(), heading_deg=self.heading_deg.tolist(),
                     speed_mps=(self.speeds.tolist() * (2 if len(self.speeds) == 1 else 1)))
        if self.risk_k > 0:
            props["L_bound"] = self.L_bound.astype(float).tolist()

        def finite(v):  # JSON has no inf or nan: null, as trav plan writes
            if isinstance(v, list):
                return [finite(x) for x in v]
            return None if isinstance(v, float) and not math.isfinite(v) else v
        props = {k: finite(v) for k, v in props.items()}
        return {"type": "Feature", "geometry": {"type": "LineString", "coordinates": coords},
                "properties": props}

    def __repr__(self) -> str:
        s = self.stats
        return (f"Path({len(self)} points, {self.cost_kind} cost {s['total_cost']:.6g}, "
                f"{s['length_m']:.1f} m, {s['turns']} turns, {self.planner})")


def plan(maps, start, goal, cost: str = "paper", weights=None, vehicle=None, *,
         speed=None, astar: bool = False, turn_radius=None, clip: float = 0.1,
         start_heading=None, risk: float = 0.0, min_l: float = 0.0,
         speed_change: str = "step", turn_energy=None) -> Path:
    """The optimal path from `start` to `goal` on traversability maps, through
    the C planner (trav_plan_run): the path `trav plan` finds on the same maps.

    maps:     a SweepResult with the 8 headings 0, 45, ..., 315 deg (sweep(...,
              headings=8)); or a mapping with "L", "E", "A" arrays (8, ny, nx)
              (heading k * 45 deg first), "grid" (a Grid of the points) or
              "transform" (GDAL geotransform / affine.Affine of the maps'
              pixel corners), and optionally "speed" (m/s, default 1.3)
    start, goal: (x, y) in map metres, snapped to the nearest sweep point
    cost:     "paper" (E~/L~ + A), "locomotion" (1/L~) or "weighted"
              (w_time/L~ + w_energy E~ + w_wear A); see docs/planning.md
    weights:  for cost="weighted": (w_time, w_energy, w_wear) or a dict with
              keys time, energy, wear (missing ones 1); each in [0, 1e12], not
              all 0
    vehicle:  path of a vehicle description (.ini): plan heading-aware with its
              turning radius (the CLI's --vehicle; 6.73 m for
              vehicles/forwarder.ini)
    speed:    which speed's maps of a multi-speed SweepResult (default: the
              first), or the maps' speed of a mapping (for the time statistic);
              "auto": every speed of the SweepResult, the planner picks the speed
              of each move (trav plan --speed auto; Path.speeds holds them)
    speed_change: with speed="auto": "step" (at most one step up or down the
              speeds between moves, the default), "free" or "fixed"
    risk:     K >= 0: plan on the bounds L - K sL, E + K sE, A + K sA (--risk;
              the maps need "L_std", "E_std", "A_std" arrays, an ensemble's
              spread, e.g. read from the std bands of trav sweep --uncertainty)
    min_l:    poses whose L bound is below it are no-go (--min-l); no route
              above it: TravRefusedError, whose message names the best route's
              lowest bound and where it is
    astar:    A* (the same optimal cost, fewer expansions)
    turn_radius: heading-aware planner with this radius in metres (--turn-radius)
    clip:     lower clip of L and E (0.1, the paper)
    start_heading: heading-aware only: fix the start heading index k (k * 45 deg)
    turn_energy: the route energy's turning term, J per radian of heading
              change (--turn-energy; 0 = the maps' straight windows alone);
              default: the vehicle's (vehicle_turn_energy) with vehicle=,
              else the built-in forwarder's 31 kJ/rad (docs/planning.md)

    Returns a Path.  Errors: TravRangeError (start or goal outside the maps),
    TravNonFiniteError (on a point without map data), TravUnreachableError,
    TravRefusedError (min_l),
    TravInvalidError (unknown cost, bad weights, maps without the 8 headings),
    TravShapeError (maps of the wrong shape).
    """
    x0, y0 = _xy(start, "start")
    x1, y1 = _xy(goal, "goal")
    if vehicle is not None:
        if turn_radius is not None:
            raise TravInvalidError(-1, "plan: give vehicle or turn_radius, not both")
        if not isinstance(vehicle, (str, bytes, os.PathLike)):
            raise TravInvalidError(-1, f"plan: vehicle must be the path of a vehicle .ini "
                                   f"(for a radius use turn_radius=), not {vehicle!r}")
        turn_radius = vehicle_turn_radius(vehicle)
        if turn_energy is None:
            turn_energy = vehicle_turn_energy(vehicle)
    p = _params(cost, weights, clip, astar, turn_radius, start_heading, risk, min_l,
                speed_change, turn_energy)
    h = _lib.PATH_P()
    err = _lib.new_error()
    if isinstance(speed, str) and speed == "auto":
        if not isinstance(maps, SweepResult):
            raise TravInvalidError(-1, "plan: speed='auto' needs a SweepResult with several "
                                   "speeds (sweep(..., speeds=[0.5, 1.3, 2.0]))")
        ms = [_Maps(maps, v) for v in maps.speeds]
        arr = (_lib.PlanMapsStruct * len(ms))(*(m.struct for m in ms))
        _lib.check(_lib.trav_plan_run_speeds(arr, len(ms), byref(p), x0, y0, x1, y1, byref(h),
                                             byref(err)), err, "plan")
        path = Path(h, p, ms[0].speed)
        path.speed_choice = speed_change
        return path
    m = _Maps(maps, speed)
    _lib.check(_lib.trav_plan_run(byref(m.struct), byref(p), x0, y0, x1, y1, byref(h), byref(err)),
               err, "plan")
    return Path(h, p, m.speed)
