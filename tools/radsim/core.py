"""Python bindings to the shared libradreg (ctypes).

The big state structs (estimators, the pairing engine, their configurations)
are opaque byte buffers sized by the library itself (rr_abi_sizeof), and
configured through its own key/value setters, so nothing here mirrors their
layout. Only the small value types (rr_sph, rr_vec3, rr_plot, rr_estimate,
rr_pair_event) are mirrored, and their sizes are checked against the
library when it is loaded.

Where the library comes from (library_candidates): $RADREG_LIB; else the
install prefix (lib/ under the Python environment's prefix, where
`cmake --install build --prefix "$VIRTUAL_ENV"` puts it); else, when the
package runs from a checkout, build/src/libradreg.so there; else the system
loader (ldconfig's libradreg.so.0). The error names every place tried.

    from radsim.core import Estimator, PairingEngine, load
    est = Estimator("igmsr", noise=(141.4, 0.0074, 0.0074), window=128)
    est.push((300.0, 0.017, 0.01), t_us=0)
    print(est.get().value)
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

from .protocol import KIND_IDS

REPO = Path(__file__).resolve().parents[2]

# Estimator kinds and their numbers come from the DBC (radsim.protocol); load()
# checks that the library numbers and names them alike.
KINDS = dict(KIND_IDS)
KIND_NAMES = {v: k for k, v in KINDS.items()}
STATUS = {0: "ok", -1: "bad argument", -2: "non-finite input", -3: "range not positive",
          -4: "ill-conditioned", -5: "implausible sample", -6: "invalid configuration",
          -7: "capacity exhausted", -8: "timestamp out of order", -9: "no pair",
          -10: "no estimate yet", -11: "inconsistent state"}
RR_OK, RR_E_EMPTY = 0, -10
PLATFORM_NPARAM = 6
PLATFORM_PARAMS = ("site_x", "site_y", "site_z", "pitch", "roll", "clock")
PLATFORM_UNITS = ("m", "m", "m", "rad", "rad", "s")
PARAM_STATUS = {0: "off", 1: "unobservable", 2: "estimated", 3: "zero"}
PAIR_SAMPLE, PAIR_UNPAIRED = 0, 1


class RadregError(RuntimeError):
    """A libradreg call returned an error status."""

    def __init__(self, what: str, status: int) -> None:
        super().__init__(f"{what}: {STATUS.get(status, 'unknown status')} ({status})")
        self.what = what
        self.status = status

    def __reduce__(self) -> tuple[type["RadregError"], tuple[str, int]]:
        # picklable, so that an error in a worker process reaches the parent
        return (RadregError, (self.what, self.status))


LIB_NAMES = ("libradreg.so", "libradreg.so.0")


def library_candidates() -> list[tuple[str, Path | None]]:
    """Where libradreg is looked for, in order: (what, path); path None for
    the system loader."""
    out: list[tuple[str, Path | None]] = []
    env = os.environ.get("RADREG_LIB")
    if env:
        out.append(("$RADREG_LIB", Path(env)))
    for prefix in dict.fromkeys((sys.prefix, sys.exec_prefix)):
        for name in LIB_NAMES:
            out.append(("the install prefix", Path(prefix) / "lib" / name))
    if (REPO / "include" / "radreg").is_dir():
        out.append(("the checkout's build", REPO / "build" / "src" / "libradreg.so"))
    out.append(("the system loader", None))
    return out


def library_path() -> Path:
    """The first existing candidate; raises FileNotFoundError naming every
    place tried. (A library found by the system loader is returned by its
    soname.)"""
    tried: list[str] = [] if os.environ.get("RADREG_LIB") else ["$RADREG_LIB (not set)"]
    for what, path in library_candidates():
        if path is None:
            found = ctypes.util.find_library("radreg")
            if found:
                return Path(found)
            tried.append("the system loader (ldconfig -p: no libradreg)")
            continue
        if path.exists():
            return path
        tried.append(f"{what} ({path})")
        if what == "$RADREG_LIB":
            break  # an explicit choice that does not exist is an error, not a hint
    raise FileNotFoundError(
        "libradreg not found; tried " + ", ".join(tried) + ". Set RADREG_LIB to the "
        "libradreg.so to use, install it into this environment's prefix "
        "(cmake --install build --prefix \"$VIRTUAL_ENV\"), or into the system "
        "(cmake --install build; ldconfig)")


class _Lib:
    """The loaded library with its ctypes types (rr_real depends on the build)."""

    def __init__(self, path: Path) -> None:
        if path.is_absolute() and not path.exists():
            raise FileNotFoundError(f"libradreg not found at {path}")
        lib = ctypes.CDLL(str(path))
        self.path = path
        self.lib = lib
        lib.rr_real_is_float.restype = ctypes.c_int
        lib.rr_version.restype = ctypes.c_char_p
        lib.rr_abi_sizeof.restype = ctypes.c_size_t
        lib.rr_abi_sizeof.argtypes = [ctypes.c_char_p]
        lib.rr_abi_limit.restype = ctypes.c_size_t
        lib.rr_abi_limit.argtypes = [ctypes.c_char_p]
        self.is_float = bool(lib.rr_real_is_float())
        self.version = lib.rr_version().decode()
        real = ctypes.c_float if self.is_float else ctypes.c_double
        self.real = real

        class Sph(ctypes.Structure):
            _fields_ = [("r", real), ("az", real), ("el", real)]

        class Vec3(ctypes.Structure):
            _fields_ = [("x", real), ("y", real), ("z", real)]

        class Plot(ctypes.Structure):
            _fields_ = [("t", ctypes.c_int64), ("m", Sph), ("track", ctypes.c_uint16),
                        ("radar", ctypes.c_uint8), ("quality", ctypes.c_uint8)]

        class Estimate(ctypes.Structure):
            _fields_ = [("value", Sph), ("std_error", Sph), ("quality", real),
                        ("count", ctypes.c_uint32), ("window", ctypes.c_uint32),
                        ("iterations", ctypes.c_uint32), ("t", ctypes.c_int64)]

        class PairEvent(ctypes.Structure):
            _fields_ = [("plot", Plot), ("sample", Sph), ("chi2", real),
                        ("main_track", ctypes.c_uint16), ("kind", ctypes.c_uint8),
                        ("forced", ctypes.c_uint8), ("wide", ctypes.c_uint8),
                        ("status", ctypes.c_int)]

        class SampleConfig(ctypes.Structure):
            _fields_ = [("method", ctypes.c_int), ("min_cos_el", real), ("max_abs", Sph)]

        class PlatformParams(ctypes.Structure):
            _fields_ = [("site_offset", Vec3), ("pitch", real), ("roll", real),
                        ("clock", real)]

        class PlatformEstimate(ctypes.Structure):
            _fields_ = [("value", PlatformParams), ("std_error", PlatformParams),
                        ("status", ctypes.c_uint8 * PLATFORM_NPARAM),
                        ("updates", ctypes.c_uint32), ("refused", ctypes.c_uint32)]

        class PlatformGeom(ctypes.Structure):
            _fields_ = [("site", Vec3), ("m", Sph), ("ref", Vec3), ("vel", Vec3),
                        ("clock_sens_var", real)]

        self.Sph, self.Vec3, self.Plot, self.Estimate, self.PairEvent = (
            Sph, Vec3, Plot, Estimate, PairEvent)
        self.SampleConfig = SampleConfig
        self.PlatformParams, self.PlatformEstimate, self.PlatformGeom = (
            PlatformParams, PlatformEstimate, PlatformGeom)
        for name, t in (("rr_sph", Sph), ("rr_vec3", Vec3), ("rr_plot", Plot),
                        ("rr_estimate", Estimate), ("rr_pair_event", PairEvent),
                        ("rr_sample_config", SampleConfig),
                        ("rr_platform_estimate", PlatformEstimate),
                        ("rr_platform_geom", PlatformGeom)):
            want = lib.rr_abi_sizeof(name.encode())
            if want != ctypes.sizeof(t):
                raise RuntimeError(f"{path}: sizeof({name}) is {want}, the binding has "
                                   f"{ctypes.sizeof(t)}: library and binding disagree")
        lib.rr_estimator_name.restype = ctypes.c_char_p
        lib.rr_estimator_name.argtypes = [ctypes.c_int]
        lib_kinds = {}
        for k in range(64):
            name = lib.rr_estimator_name(k).decode()
            if name == "?":
                break
            lib_kinds[name] = k
        if lib_kinds != KINDS:
            raise RuntimeError(
                f"{path}: the library's estimator kinds {lib_kinds} differ from the DBC's "
                f"Estimator value table {KINDS}: add a kind to both, with one number")
        self.max_events = lib.rr_abi_limit(b"RR_PAIRING_MAX_EVENTS")
        self.max_radars = lib.rr_abi_limit(b"RR_MAX_RADARS")
        P = ctypes.POINTER
        vp = ctypes.c_void_p
        sigs = {
            "rr_estimator_config_default": ([vp, ctypes.c_int, P(Sph)], ctypes.c_int),
            "rr_estimator_config_set": ([vp, ctypes.c_char_p, ctypes.c_double], ctypes.c_int),
            "rr_estimator_init": ([vp, vp], ctypes.c_int),
            "rr_estimator_push": ([vp, P(Sph), ctypes.c_int64], ctypes.c_int),
            "rr_estimator_get": ([vp, P(Estimate)], ctypes.c_int),
            "rr_estimator_reset": ([vp], None),
            "rr_estimator_mode_name": ([vp], ctypes.c_char_p),
            "rr_pairing_config_default": ([vp, ctypes.c_uint32, ctypes.c_uint8, P(Vec3), P(Sph),
                                           ctypes.c_int], ctypes.c_int),
            "rr_pairing_config_set": ([vp, ctypes.c_char_p, ctypes.c_double], ctypes.c_int),
            "rr_pairing_config_set_estimator": ([vp, ctypes.c_uint8, ctypes.c_char_p,
                                                 ctypes.c_double], ctypes.c_int),
            "rr_pairing_init": ([vp, vp], ctypes.c_int),
            "rr_pairing_push": ([vp, P(Plot), P(PairEvent), ctypes.c_size_t,
                                 P(ctypes.c_size_t)], ctypes.c_int),
            "rr_pairing_flush": ([vp, P(PairEvent), ctypes.c_size_t, P(ctypes.c_size_t)],
                                 ctypes.c_int),
            "rr_pairing_correct": ([vp, P(Plot), P(Plot)], ctypes.c_int),
            "rr_pairing_estimate": ([vp, ctypes.c_uint8, P(Estimate)], ctypes.c_int),
            "rr_bias_sample": ([P(SampleConfig), P(Vec3), P(Sph), P(Vec3), P(Sph), P(Sph)],
                               ctypes.c_int),
            "rr_sample_config_default": ([P(SampleConfig)], None),
            "rr_pairing_platform": ([vp, ctypes.c_uint8, P(PlatformEstimate)], ctypes.c_int),
            "rr_platform_model": ([P(PlatformGeom), P(PlatformParams), real, P(Sph),
                                   P((real * PLATFORM_NPARAM) * 3)], ctypes.c_int),
        }
        for name, (args, res) in sigs.items():
            fn = getattr(lib, name)
            fn.argtypes = args
            fn.restype = res

    def sizeof(self, name: str) -> int:
        return int(self.lib.rr_abi_sizeof(name.encode()))

    def buffer(self, name: str) -> ctypes.Array[ctypes.c_char]:
        """Zeroed storage for an opaque struct, 16-byte aligned by ctypes' allocator."""
        n = self.sizeof(name)
        if n == 0:
            raise RuntimeError(f"libradreg does not know {name}")
        return ctypes.create_string_buffer(n)


_loaded: _Lib | None = None


def load(path: Path | None = None) -> _Lib:
    """Load libradreg once (later calls return the same handle)."""
    global _loaded
    if _loaded is None or (path is not None and path != _loaded.path):
        _loaded = _Lib(path or library_path())
    return _loaded


def _check(what: str, st: int) -> None:
    if st != RR_OK:
        raise RadregError(what, st)


@dataclass(frozen=True)
class EstimateValue:
    """An estimate read from the library, in SI units (metres, radians)."""

    value: tuple[float, float, float]
    std_error: tuple[float, float, float]
    quality: float
    count: int
    window: int
    iterations: int
    t_us: int


def _estimate(e: object) -> EstimateValue:
    v, s = e.value, e.std_error  # type: ignore[attr-defined]
    return EstimateValue((v.r, v.az, v.el), (s.r, s.az, s.el), float(e.quality),  # type: ignore
                         int(e.count), int(e.window), int(e.iterations), int(e.t))  # type: ignore


def _configure(lib: _Lib, set_fn: object, cfg: object, params: dict[str, float],
               what: str) -> None:
    for key, value in params.items():
        st = set_fn(cfg, key.encode(), float(value))  # type: ignore[operator]
        if st != RR_OK:
            raise RadregError(f"{what}: parameter {key}={value}", st)


class Estimator:
    """One libradreg estimator (rr_estimator): kind, the sample noise it is
    configured for (m, rad, rad; None: the library's default), and any
    rr_estimator_config_set parameters as keywords."""

    def __init__(self, kind: str, noise: Sequence[float] | None = None, **params: float) -> None:
        self.lib = load()
        if kind not in KINDS:
            raise ValueError(f"unknown estimator {kind!r}; choose from {', '.join(KINDS)}")
        self.kind = kind
        self.cfg = self.lib.buffer("rr_estimator_config")
        self.state = self.lib.buffer("rr_estimator")
        n = self.lib.Sph(*noise) if noise is not None else None
        _check("rr_estimator_config_default",
               self.lib.lib.rr_estimator_config_default(self.cfg, KINDS[kind],
                                                        ctypes.byref(n) if n else None))
        _configure(self.lib, self.lib.lib.rr_estimator_config_set, self.cfg, params, kind)
        _check(f"rr_estimator_init({kind})", self.lib.lib.rr_estimator_init(self.state, self.cfg))

    def push(self, sample: Sequence[float], t_us: int) -> int:
        """Push one sample; returns the library's status (0 accepted)."""
        s = self.lib.Sph(*sample)
        return int(self.lib.lib.rr_estimator_push(self.state, ctypes.byref(s), int(t_us)))

    def get(self) -> EstimateValue | None:
        e = self.lib.Estimate()
        st = self.lib.lib.rr_estimator_get(self.state, ctypes.byref(e))
        if st == RR_E_EMPTY:
            return None
        _check("rr_estimator_get", st)
        return _estimate(e)

    def reset(self) -> None:
        self.lib.lib.rr_estimator_reset(self.state)

    def mode(self) -> str | None:
        """The dominant mode of an adaptive estimator (igmsr-a: its bank's still,
        level, trend, fast, or the dominant member's window, line, velocity,
        walk); None for the other kinds and before the first sample."""
        m = self.lib.lib.rr_estimator_mode_name(self.state)
        return None if m is None else m.decode()


@dataclass(frozen=True)
class PairEventValue:
    """A decided plot of a registered radar (rr_pair_event)."""

    kind: int  # PAIR_SAMPLE or PAIR_UNPAIRED
    radar: int
    track: int
    t_us: int
    plot: tuple[float, float, float]
    sample: tuple[float, float, float]
    chi2: float
    main_track: int
    forced: bool
    wide: bool  # taken in the wide (bias_prior) gate: re-acquisition
    status: int


@dataclass(frozen=True)
class RadarSetup:
    site: tuple[float, float, float]  # the site given to the estimator, ENU m
    noise: tuple[float, float, float]  # measurement sigma (m, rad, rad)


class PairingEngine:
    """The libradreg plot pairing engine (rr_pairing) with one estimator of
    `kind` per registered radar. `engine` takes rr_pairing_config_set keys,
    `estimator` rr_estimator_config_set keys (applied to every radar)."""

    def __init__(self, radars: dict[int, RadarSetup], main: int, kind: str = "igmsr",
                 engine: dict[str, float] | None = None,
                 estimator: dict[str, float] | None = None) -> None:
        self.lib = load()
        lib = self.lib
        if kind not in KINDS:
            raise ValueError(f"unknown estimator {kind!r}")
        if main not in radars:
            raise ValueError(f"main radar {main} not among {sorted(radars)}")
        nr = lib.max_radars
        sites = (lib.Vec3 * nr)()
        noises = (lib.Sph * nr)()
        mask = 0
        for rid, setup in radars.items():
            if not 0 <= rid < nr:
                raise ValueError(f"radar id {rid} outside 0..{nr - 1}")
            sites[rid] = lib.Vec3(*setup.site)
            noises[rid] = lib.Sph(*setup.noise)
            mask |= 1 << rid
        for rid in range(nr):
            if not mask >> rid & 1:
                noises[rid] = lib.Sph(1.0, 1.0, 1.0)
        self.main = main
        self.radars = dict(radars)
        self.cfg = lib.buffer("rr_pairing_config")
        self.state = lib.buffer("rr_pairing")
        _check("rr_pairing_config_default",
               lib.lib.rr_pairing_config_default(self.cfg, mask, main, sites, noises, KINDS[kind]))
        _configure(lib, lib.lib.rr_pairing_config_set, self.cfg, engine or {}, "pairing")
        for key, value in (estimator or {}).items():
            st = lib.lib.rr_pairing_config_set_estimator(self.cfg, 0xFF, key.encode(),
                                                         float(value))
            if st != RR_OK:
                raise RadregError(f"estimator parameter {key}={value}", st)
        _check("rr_pairing_init", lib.lib.rr_pairing_init(self.state, self.cfg))
        self._events = (lib.PairEvent * lib.max_events)()
        self._n = ctypes.c_size_t(0)

    def _collect(self) -> list[PairEventValue]:
        out = []
        for i in range(self._n.value):
            e = self._events[i]
            p = e.plot
            out.append(PairEventValue(int(e.kind), int(p.radar), int(p.track), int(p.t),
                                      (p.m.r, p.m.az, p.m.el),
                                      (e.sample.r, e.sample.az, e.sample.el), float(e.chi2),
                                      int(e.main_track), bool(e.forced), bool(e.wide),
                                      int(e.status)))
        return out

    def push(self, radar: int, track: int, t_us: int, m: Sequence[float],
             quality: int = 0) -> tuple[int, list[PairEventValue]]:
        """Push a plot; returns (status, events decided by this push)."""
        p = self.lib.Plot(int(t_us), self.lib.Sph(*m), int(track), int(radar), int(quality))
        st = self.lib.lib.rr_pairing_push(self.state, ctypes.byref(p), self._events,
                                          self.lib.max_events, ctypes.byref(self._n))
        return int(st), self._collect()

    def flush(self) -> list[PairEventValue]:
        _check("rr_pairing_flush", self.lib.lib.rr_pairing_flush(
            self.state, self._events, self.lib.max_events, ctypes.byref(self._n)))
        return self._collect()

    def estimate(self, radar: int) -> EstimateValue | None:
        e = self.lib.Estimate()
        st = self.lib.lib.rr_pairing_estimate(self.state, radar, ctypes.byref(e))
        if st == RR_E_EMPTY:
            return None
        _check("rr_pairing_estimate", st)
        return _estimate(e)

    def platform(self, radar: int) -> "PlatformValue":
        """Radar j's extended-model parameters (rr_pairing_platform)."""
        e = self.lib.PlatformEstimate()
        _check("rr_pairing_platform",
               self.lib.lib.rr_pairing_platform(self.state, radar, ctypes.byref(e)))
        return _platform(e)

    def correct(self, radar: int, track: int, t_us: int,
                m: Sequence[float]) -> tuple[int, tuple[float, float, float]]:
        """(status, corrected measurement); status RR_E_EMPTY: not yet corrected."""
        p = self.lib.Plot(int(t_us), self.lib.Sph(*m), int(track), int(radar), 0)
        out = self.lib.Plot()
        st = self.lib.lib.rr_pairing_correct(self.state, ctypes.byref(p), ctypes.byref(out))
        return int(st), (out.m.r, out.m.az, out.m.el)


@dataclass(frozen=True)
class PlatformValue:
    """Extended-model parameters in SI units (m, rad, s), in PLATFORM_PARAMS
    order, with standard errors and status names (PARAM_STATUS)."""

    value: tuple[float, ...]
    std_error: tuple[float, ...]
    status: tuple[str, ...]
    updates: int
    refused: int

    def as_dict(self) -> dict[str, dict[str, float | str]]:
        return {n: {"value": v, "std_error": s, "status": st, "unit": u}
                for n, v, s, st, u in zip(PLATFORM_PARAMS, self.value, self.std_error,
                                          self.status, PLATFORM_UNITS)}


def _params6(p: object) -> tuple[float, ...]:
    s = p.site_offset  # type: ignore[attr-defined]
    return (float(s.x), float(s.y), float(s.z), float(p.pitch),  # type: ignore[attr-defined]
            float(p.roll), float(p.clock))  # type: ignore[attr-defined]


def _platform(e: object) -> PlatformValue:
    return PlatformValue(_params6(e.value), _params6(e.std_error),  # type: ignore[attr-defined]
                         tuple(PARAM_STATUS.get(int(x), "?") for x in e.status),  # type: ignore
                         int(e.updates), int(e.refused))  # type: ignore[attr-defined]


def platform_model(site: Sequence[float], m: Sequence[float], ref: Sequence[float],
                   vel: Sequence[float], theta: Sequence[float] | None = None,
                   min_cos_el: float = 0.08715574274765817
                   ) -> tuple[tuple[float, float, float], list[list[float]]]:
    """rr_platform_model: the sample corrected by theta (6 values in
    PLATFORM_PARAMS order, None: zero) and the sensitivity H (3 x 6)."""
    lib = load()
    g = lib.PlatformGeom(lib.Vec3(*site), lib.Sph(*m), lib.Vec3(*ref), lib.Vec3(*vel))
    th = lib.PlatformParams(lib.Vec3(0.0, 0.0, 0.0), 0.0, 0.0, 0.0)
    if theta is not None:
        th = lib.PlatformParams(lib.Vec3(*theta[:3]), theta[3], theta[4], theta[5])
    d = lib.Sph()
    sens = ((lib.real * PLATFORM_NPARAM) * 3)()
    _check("rr_platform_model", lib.lib.rr_platform_model(
        ctypes.byref(g), ctypes.byref(th), min_cos_el, ctypes.byref(d), ctypes.byref(sens)))
    return (d.r, d.az, d.el), [[float(sens[k][i]) for i in range(PLATFORM_NPARAM)]
                               for k in range(3)]


def bias_sample(site_j: Sequence[float], m_j: Sequence[float], site_ref: Sequence[float],
                m_ref: Sequence[float], exact: bool = True) -> tuple[float, float, float]:
    """rr_bias_sample with the default rejection bounds; raises on rejection."""
    lib = load()
    cfg = lib.SampleConfig()
    lib.lib.rr_sample_config_default(ctypes.byref(cfg))
    cfg.method = 1 if exact else 0
    d = lib.Sph()
    _check("rr_bias_sample", lib.lib.rr_bias_sample(
        ctypes.byref(cfg), ctypes.byref(lib.Vec3(*site_j)), ctypes.byref(lib.Sph(*m_j)),
        ctypes.byref(lib.Vec3(*site_ref)), ctypes.byref(lib.Sph(*m_ref)), ctypes.byref(d)))
    return (d.r, d.az, d.el)


def run_estimators(kinds: Iterable[str], samples: Sequence[tuple[int, Sequence[float]]],
                   noise: Sequence[float],
                   params: dict[str, dict[str, float]] | None = None
                   ) -> dict[str, list[tuple[int, tuple[float, float, float]]]]:
    """Feed identical (t_us, sample) pairs to several estimators; returns per
    kind the list of (t_us, estimate) after every accepted sample."""
    out: dict[str, list[tuple[int, tuple[float, float, float]]]] = {}
    for kind in kinds:
        est = Estimator(kind, noise, **(params or {}).get(kind, {}))
        series = []
        for t, s in samples:
            if est.push(s, t) == RR_OK:
                v = est.get()
                assert v is not None
                series.append((t, v.value))
        out[kind] = series
    return out
