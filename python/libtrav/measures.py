"""The three traversability measures (trav/measures.h).

For a window of length tau (1 s) and target speed v, d = v tau:

    L = exp(-((d - d_tau)/d)^2 / (2 sigma^2))           sigma = 1/3
    E = clip(c W / (d_tau E0), 0, 1), E = 1 if d_tau < 0  E0 = 700 kJ/m
    A = clip(max|a| / A0, 0, 1)                           A0 = 100 m/s^2
    stuck: d_tau < 0.2 d for 5 consecutive observations

The formula functions accept scalars (giving a float) or numpy arrays
(broadcast together, giving a float64 array).  All numbers come from the C
library; see trav/measures.h for the decisions where the paper is silent
(direction of travel from rest, d_tau = 0, braking).
"""

from __future__ import annotations

import dataclasses
from ctypes import byref, c_double, c_int

import numpy as np

from . import _lib
from .errors import TravInvalidError, make_error

__all__ = [
    "MeasureParams",
    "locomotion",
    "energy",
    "acceleration",
    "travelled",
    "measure_window",
    "Meter",
]

# The paper's values; used only when the loaded library has no measures
# (then every call below raises TravUnsupportedError anyway).
_PAPER = dict(tau_s=1.0, obs_rate_hz=20.0, sigma=1.0 / 3.0, e0_j_per_m=700e3,
              a0_mps2=100.0, motor_efficiency=1.0, stuck_ratio=0.2, stuck_count=5,
              dir_min_speed_mps=0.02)


def _c_defaults() -> dict:
    if not _lib.has("trav_measure_params_default"):
        return dict(_PAPER)
    s = _lib.trav_measure_params_default()
    return {name: getattr(s, name) for name, _ in _lib.MeasureParamsStruct._fields_}


_DEFAULTS = _c_defaults()


@dataclasses.dataclass
class MeasureParams:
    """trav_measure_params, defaults from trav_measure_params_default()."""
    tau_s: float = _DEFAULTS["tau_s"]                  # window length (s)
    obs_rate_hz: float = _DEFAULTS["obs_rate_hz"]      # observation rate (Hz)
    sigma: float = _DEFAULTS["sigma"]                  # Gaussian width of L
    e0_j_per_m: float = _DEFAULTS["e0_j_per_m"]        # energy normalisation (J/m)
    a0_mps2: float = _DEFAULTS["a0_mps2"]              # acceleration normalisation
    motor_efficiency: float = _DEFAULTS["motor_efficiency"]  # c
    stuck_ratio: float = _DEFAULTS["stuck_ratio"]      # d_tau < ratio * d is slow
    stuck_count: int = _DEFAULTS["stuck_count"]        # consecutive slow records
    dir_min_speed_mps: float = _DEFAULTS["dir_min_speed_mps"]  # heading below this

    def _struct(self) -> _lib.MeasureParamsStruct:
        s = _lib.MeasureParamsStruct()
        for name, _ in _lib.MeasureParamsStruct._fields_:
            v = getattr(self, name)
            try:
                setattr(s, name, int(v) if name == "stuck_count" else float(v))
            except (TypeError, ValueError, OverflowError) as e:
                raise TravInvalidError(-1, f"MeasureParams.{name} = {v!r} is not a "
                                       "number") from e
        return s

    def check(self) -> "MeasureParams":
        """Validate every field (trav_measure_params_check); returns self."""
        err = _lib.new_error()
        _lib.check(_lib.trav_measure_params_check(byref(self._struct()), byref(err)), err,
                   "MeasureParams")
        return self

    @property
    def window_obs(self) -> int:
        """Observations per window, round(tau * rate) (20 for the paper)."""
        return int(round(self.tau_s * self.obs_rate_hz))


def _vectorised(fn, name, *args):
    """Apply a scalar C formula to scalars or broadcast arrays."""
    out = c_double()
    ref = byref(out)

    def one(*a):
        st = fn(*a, ref)
        if st != 0:
            argtxt = ", ".join(f"{v:.17g}" for v in a)
            _lib.check(st, None, f"{name}({argtxt})")
        return out.value

    if all(np.ndim(a) == 0 for a in args):
        return one(*(float(a) for a in args))
    arrs = np.broadcast_arrays(*(np.asarray(a, np.float64) for a in args))
    res = np.fromiter((one(*vals) for vals in zip(*(a.ravel().tolist() for a in arrs))),
                      dtype=np.float64, count=arrs[0].size)
    return res.reshape(arrs[0].shape)


def locomotion(d, d_tau, sigma: float = _DEFAULTS["sigma"]):
    """L from nominal distance d (> 0, m) and travelled distance d_tau (m):
    exp(-((d - d_tau)/d)^2 / (2 sigma^2)).  TravInvalidError for d <= 0."""
    return _vectorised(_lib.trav_measure_L, "locomotion", d, d_tau, sigma)


def energy(work, d_tau, e0: float = _DEFAULTS["e0_j_per_m"],
           c: float = _DEFAULTS["motor_efficiency"]):
    """E from motor work W (J) over the window and travelled distance d_tau
    (m): clip(c W / (d_tau E0), 0, 1); 1 for d_tau < 0; for d_tau == 0, 1 if
    W > 0 else 0."""
    return _vectorised(_lib.trav_measure_E, "energy", work, d_tau, e0, c)


def acceleration(a_peak, a0: float = _DEFAULTS["a0_mps2"]):
    """A from the peak acceleration magnitude (>= 0, m/s^2): clip(a/A0, 0, 1)."""
    return _vectorised(_lib.trav_measure_A, "acceleration", a_peak, a0)


def _vecs(**named):
    """The named vectors as ctypes 3-vectors: all 2-vectors [x, y] (planar,
    z = 0) or all 3-vectors [x, y, z]."""
    arrs = {k: np.asarray(v, dtype=np.float64).ravel() for k, v in named.items()}
    shapes = {a.shape for a in arrs.values()}
    if shapes not in ({(2,)}, {(3,)}):
        got = ", ".join(f"{k} {np.shape(v)}" for k, v in named.items())
        raise TravInvalidError(-1, f"{', '.join(named)} must all be 2-vectors [x, y] or all "
                               f"3-vectors [x, y, z], got {got}")
    return {k: (c_double * 3)(*(float(x) for x in a), *([0.0] if a.size == 2 else []))
            for k, a in arrs.items()}


def travelled(p0, p1, v0, heading0, min_speed: float = _DEFAULTS["dir_min_speed_mps"],
              pitch0: float = 0.0):
    """Travelled distance d_tau = (p1 - p0) . t along the start direction t:
    v0/|v0|, or the vehicle's forward axis (heading0, pitch0 in rad, pitch
    + = nose up) when |v0| < min_speed or v0 points backwards.  p0, p1, v0 are
    all 2-vectors (planar motion) or all 3-vectors [x, y, z] (d_tau in 3-D,
    along the ground on a slope)."""
    v = _vecs(p0=p0, p1=p1, v0=v0)
    out = c_double()
    st = _lib.trav_measure_travelled_3d(v["p0"], v["p1"], v["v0"], float(heading0),
                                        float(pitch0), float(min_speed), byref(out))
    _lib.check(st, None, f"travelled(p0={p0!r}, p1={p1!r}, v0={v0!r}, heading0={heading0!r}, "
               f"pitch0={pitch0!r})")
    return out.value


def _measures_dict(m) -> dict:
    return {"L": m.L, "E": m.E, "A": m.A, "d_m": m.d_m, "d_tau_m": m.d_tau_m}


def measure_window(target_speed, p0, p1, v0, heading0, work, a_peak,
                   params: MeasureParams | None = None, pitch0: float = 0.0) -> dict:
    """All three measures of one window (trav_measures_window).

    target_speed (m/s, > 0), p0/p1 the positions at the window's start and
    end, v0 the velocity at the start (all 2-vectors, or all 3-vectors for
    3-D motion), heading0 and pitch0 (rad, pitch + = nose up), work the motor
    work over the window (J), a_peak the peak |a| (m/s^2).  Returns
    {"L", "E", "A", "d_m", "d_tau_m"}."""
    p = (params or MeasureParams())._struct()
    w = _lib.WindowStruct()
    w.target_speed_mps = float(target_speed)
    v = _vecs(p0=p0, p1=p1, v0=v0)
    w.p0, w.p1, w.v0 = v["p0"], v["p1"], v["v0"]
    w.heading0_rad = float(heading0)
    w.pitch0_rad = float(pitch0)
    w.work_j = float(work)
    w.a_peak_mps2 = float(a_peak)
    out = _lib.MeasuresStruct()
    err = _lib.new_error()
    _lib.check(_lib.trav_measures_window(byref(p), byref(w), byref(out), byref(err)), err,
               "measure_window")
    return _measures_dict(out)


class Meter(_lib.Owned):
    """A trav_meter: the ring buffer of observations of one vehicle that emits
    one record per observation once its window (tau) has elapsed.

        m = Meter(target_speed=1.0)
        every simulation step:  m.step(dt, power_w, accel_mps2)
        every 1/obs_rate s:     rec = m.observe(t, x, y, vx, vy, heading)
                                if rec: ... rec["L"], rec["E"], rec["A"] of the
                                observation made tau seconds earlier ...

    Records are dicts: t_s, x_m, y_m, heading_rad (pose at the window start),
    target_speed_mps, L, E, A, d_m, d_tau_m, work_j, a_peak_mps2 and stuck
    (True when this record completes the stuck rule).  One thread at a time.
    """

    def __init__(self, target_speed: float, params: MeasureParams | None = None):
        self._h = None
        self.params = dataclasses.replace(params) if params else MeasureParams()
        h = _lib.METER_P()
        err = _lib.new_error()
        st = _lib.trav_meter_create(byref(self.params._struct()), float(target_speed),
                                    byref(h), byref(err))
        _lib.check(st, err, f"Meter(target_speed={target_speed!r})")
        self._h = h
        self.target_speed = float(target_speed)
        self._obs = _lib.MeterObsStruct()
        self._rec = _lib.MeterRecordStruct()
        self._ready = c_int(0)
        self._last_t = None

    def _handle(self):
        if not self._h:
            raise TravInvalidError(-1, "Meter is closed")
        return self._h

    _destroy_fn = "trav_meter_destroy"  # close(), closed, with, __del__: _lib.Owned

    def __repr__(self) -> str:
        return f"Meter(target_speed={self.target_speed:g}, {'closed' if self.closed else 'open'})"

    def reset(self, target_speed: float | None = None) -> None:
        """Forget all observations (e.g. after a respawn), optionally with a new
        target speed (> 0)."""
        v = self.target_speed if target_speed is None else float(target_speed)
        st = _lib.trav_meter_reset(self._handle(), v)
        if st != 0:
            raise make_error(st, f"Meter.reset: target speed {v!r} m/s must be positive "
                             "and finite")
        self.target_speed = v
        self._last_t = None

    def step(self, dt: float, power: float, accel: float) -> None:
        """One simulation step: total motor power (W, any sign) held over dt
        (s, > 0) and the accelerometer magnitude (m/s^2, >= 0) at its end."""
        st = _lib.trav_meter_step(self._handle(), float(dt), float(power), float(accel))
        if st != 0:
            why = ("a value is not finite" if st == -4 else
                   f"dt must be > 0 s, got {dt!r}" if not float(dt) > 0 else
                   f"accel must be >= 0 m/s^2, got {accel!r}" if float(accel) < 0 else "")
            raise make_error(st, f"Meter.step(dt={dt!r}, power={power!r}, accel={accel!r}): "
                             + (why or _lib.status_text(st)))

    def observe(self, t: float, x: float, y: float, vx: float, vy: float,
                heading: float, z: float = 0.0, vz: float = 0.0,
                pitch: float = 0.0) -> dict | None:
        """Add an observation (time strictly increasing); returns the record of
        the window that it completes, or None.  z, vz and pitch (+ = nose up)
        make d_tau 3-D; left 0 the motion is planar."""
        o = self._obs
        o.t_s, o.x_m, o.y_m = float(t), float(x), float(y)
        o.vx_mps, o.vy_mps, o.heading_rad = float(vx), float(vy), float(heading)
        o.z_m, o.vz_mps, o.pitch_rad = float(z), float(vz), float(pitch)
        st = _lib.trav_meter_observe(self._handle(), byref(o), byref(self._rec),
                                     byref(self._ready))
        if st != 0:
            why = ("a value is not finite" if st == -4 else
                   f"time must increase (previous observation at t={self._last_t!r} s)"
                   if self._last_t is not None and not o.t_s > self._last_t else "")
            raise make_error(st, f"Meter.observe(t={t!r}, x={x!r}, y={y!r}, vx={vx!r}, "
                             f"vy={vy!r}, heading={heading!r}): "
                             + (why or _lib.status_text(st)))
        self._last_t = o.t_s
        if not self._ready.value:
            return None
        r = self._rec
        rec = {"t_s": r.t_s, "x_m": r.x_m, "y_m": r.y_m, "heading_rad": r.heading_rad,
               "target_speed_mps": r.target_speed_mps}
        rec.update(_measures_dict(r.m))
        rec.update(work_j=r.work_j, a_peak_mps2=r.a_peak_mps2, stuck=bool(r.stuck))
        return rec

    @property
    def slow_count(self) -> int:
        """Consecutive records so far with d_tau < stuck_ratio * d."""
        return int(_lib.trav_meter_slow_count(self._handle()))
