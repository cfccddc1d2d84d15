"""regd configuration from a simulated scenario: scenario.json -> regd INI.

The INI names the scenario's radars (ids, the sites the estimator is to be
given: `site_estimator_m`, noise), its main radar, the CAN channel and the
estimator set, so that `regd --replay plots.log` (and a live regd on the
injected bus) registers exactly the scenario that was simulated. The format
is tools/regd/regd.ini's; keys not written here keep regd's defaults.

    python -m radsim.regdconf out/paper/scenario.json --out out/paper/regd.ini
    python -m radsim.regdconf scenario.json --compare msr,ls,rls,kf,igmsr-t \\
        --set status.valid_min_samples=20 --state-file "" --out regd.ini

As a library: `regd_ini(scenario)` returns the text, `write_regd_ini(path,
out)` writes it. `main(argv)` is the command line (for a `radsim
regd-config` subcommand: `return regdconf.main(argv)`).

The estimator, [pairing] and radar keys, and their domains, are not listed
here: they are read from the core's parameter table (radreg/params.h, through
libradreg with ctypes: `parameters()`), the same table regd's loader and
`regd --help` are generated from. A key or value the table refuses raises
ValueError here, before regd sees the file.
"""

from __future__ import annotations

import argparse
import ctypes
import json
import math
import sys
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping, Sequence

from radsim import core
from radsim.protocol import KINDS

ESTIMATORS = KINDS  # the DBC's Estimator value table (radsim.protocol)
FRAMES = ("same", "classic", "fd")

Overrides = Mapping[str, Mapping[str, Any]]

# radreg/params.h
SCOPE_PAIRING = 1 << 16
SCOPE_RADAR = 1 << 17
TYPE_REAL, TYPE_UINT, TYPE_BOOL, TYPE_CHOICE = 0, 1, 2, 3
MIN_OPEN, MAX_OPEN, NO_MIN, NO_MAX = 0x1, 0x2, 0x4, 0x8


class _CParam(ctypes.Structure):
    _fields_ = [("name", ctypes.c_char_p), ("scope", ctypes.c_uint32),
                ("type", ctypes.c_uint8), ("is_angle", ctypes.c_uint8),
                ("bounds", ctypes.c_uint8), ("min", ctypes.c_double),
                ("max", ctypes.c_double), ("unit", ctypes.c_char_p),
                ("note", ctypes.c_char_p), ("doc", ctypes.c_char_p)]


@dataclass(frozen=True)
class Param:
    """One row of the core's parameter table."""

    name: str
    scope: int
    type: int
    is_angle: bool
    bounds: int
    min: float
    max: float
    unit: str
    note: str
    doc: str

    def applies_to(self, kind: str) -> bool:
        """For an estimator kind name (ESTIMATORS), "pairing" or "radar"."""
        if kind == "pairing":
            return bool(self.scope & SCOPE_PAIRING)
        if kind == "radar":
            return bool(self.scope & SCOPE_RADAR)
        return bool(self.scope & (1 << core.KINDS[kind]))

    def domain_text(self) -> str:
        """The domain as regd writes it (regd_param_domain: messages, --help)."""
        def num(v: float) -> str:
            return f"{v:g}" if self.type == TYPE_REAL else f"{v:.0f}"
        lo, hi = not self.bounds & NO_MIN, not self.bounds & NO_MAX
        lo_open, hi_open = bool(self.bounds & MIN_OPEN), bool(self.bounds & MAX_OPEN)
        if self.type == TYPE_BOOL:
            text = "on or off"
        elif lo and hi and not lo_open and not hi_open:
            text = f"{num(self.min)} .. {num(self.max)}"
        else:
            text = ""
            if lo:
                text = ("> " if lo_open else ">= ") + num(self.min)
            if hi:
                text += ((" and < " if hi_open else " and <= ") if lo
                         else ("< " if hi_open else "<= ")) + num(self.max)
        if self.unit and self.type != TYPE_BOOL:
            text += (" " if text else "") + self.unit
        if self.note:
            text += ("; " if text else "") + self.note
        return text

    def contains(self, v: float) -> bool:
        """v in the domain (as rr_param_in_domain, in double precision)."""
        if not math.isfinite(v):
            return False
        if self.type != TYPE_REAL and v != int(v):
            return False
        if not self.bounds & NO_MIN and not (v > self.min if self.bounds & MIN_OPEN
                                             else v >= self.min):
            return False
        if not self.bounds & NO_MAX and not (v < self.max if self.bounds & MAX_OPEN
                                             else v <= self.max):
            return False
        return True


@lru_cache(maxsize=1)
def parameters() -> tuple[Param, ...]:
    """The core's parameter table, read from libradreg (radsim.core.library_path())."""
    lib = core.load().lib
    lib.rr_param_count.restype = ctypes.c_size_t
    lib.rr_param_at.restype = ctypes.POINTER(_CParam)
    lib.rr_param_at.argtypes = [ctypes.c_size_t]
    rows = []
    for i in range(lib.rr_param_count()):
        c = lib.rr_param_at(i).contents
        rows.append(Param(c.name.decode(), int(c.scope), int(c.type), bool(c.is_angle),
                          int(c.bounds), float(c.min), float(c.max), c.unit.decode(),
                          c.note.decode(), c.doc.decode()))
    return tuple(rows)


def find_param(name: str, kind: str) -> Param | None:
    """The row of `name` for `kind` (an estimator name, "pairing" or "radar")."""
    for p in parameters():
        if p.name == name and p.applies_to(kind):
            return p
    return None


def _number(value: Any) -> float | None:
    if isinstance(value, bool):
        return float(value)
    if isinstance(value, (int, float)):
        return float(value)
    text = str(value).strip().lower()
    if text in ("on", "yes", "true"):
        return 1.0
    if text in ("off", "no", "false"):
        return 0.0
    try:
        return float(text)
    except ValueError:
        return None


def _check_key(section: str, key: str, value: Any, estimator: str) -> None:
    """Raise ValueError if the table refuses [section] key = value."""
    if section == "pairing":
        kind = "pairing"
    elif section == "estimator" or (section.startswith("radar.") and
                                    section.endswith(".estimator")):
        if key in ("kind", "compare"):
            return
        kind = estimator
    elif section.startswith("estimator."):
        kind = section.split(".", 1)[1]
        if kind not in ESTIMATORS:
            raise ValueError(f"[{section}]: unknown estimator {kind!r}")
    elif section.startswith("radar.") and key == "site":
        p = find_param("site", "radar")
        coords = value if isinstance(value, (list, tuple)) else str(value).split(",")
        if p is None or len(coords) != 3 or not all(
                (c := _number(x)) is not None and p.contains(c) for x in coords):
            raise ValueError(f"[{section}] site: {value!r} is not three numbers in "
                             f"{p.domain_text() if p else '?'}")
        return
    elif section.startswith("radar.") and key in ("noise_r", "noise_az", "noise_el",
                                                  "noise_az_deg", "noise_el_deg"):
        kind = "radar"
    else:
        return  # regd's own sections ([regd], [can], [output], [status]): regd checks them
    base = key[:-4] if key.endswith("_deg") else key
    p = find_param(base, kind)
    if p is None or (base != key and not p.is_angle):
        raise ValueError(f"[{section}] {key}: not a parameter of {kind} "
                         f"(radreg/params.h; see regd --help)")
    if key == "sample_method" and str(value) in ("linearised", "linearized", "exact"):
        return
    v = _number(value)
    if v is not None and base != key:
        v = v * math.pi / 180.0
    if v is None or not p.contains(v):
        raise ValueError(f"[{section}] {key}: {value!r} is out of range ({p.domain_text()}"
                         f"{', in radians' if p.is_angle else ''})")


def _value(v: Any) -> str:
    """An INI value: floats in full precision (repr), booleans on/off."""
    if isinstance(v, bool):
        return "on" if v else "off"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return ", ".join(_value(x) for x in v)
    return str(v)


def _load(scenario: Mapping[str, Any] | str | Path) -> dict[str, Any]:
    if isinstance(scenario, Mapping):
        return dict(scenario)
    data: dict[str, Any] = json.loads(Path(scenario).read_text())
    return data


def regd_ini(scenario: Mapping[str, Any] | str | Path, *,
             interface: str | None = None,
             output: str | None = None,
             estimator: str = "igmsr",
             compare: Sequence[str] = (),
             state_file: str = "state.bin",
             bias_period_s: float = 1.0,
             corrected_frames: str = "same",
             overrides: Overrides | None = None) -> str:
    """The regd INI text for a resolved scenario (scenario.json's content or path).

    interface: the input channel (default: the scenario's `bus.channel`);
    output: the channel regd publishes on (default: the input);
    estimator / compare: primary and comparison estimator names (ESTIMATORS);
    state_file: "" for none; overrides: {section: {key: value}} written last,
    replacing generated keys of the same name (e.g. {"status":
    {"valid_min_samples": 20}}, {"radar.1.estimator": {"window": 64}}).
    Raises ValueError for an unknown estimator or frame form, or a scenario
    without a main radar among its radars.
    """
    sj = _load(scenario)
    if estimator not in ESTIMATORS:
        raise ValueError(f"unknown estimator {estimator!r} (known: {', '.join(ESTIMATORS)})")
    for c in compare:
        if c not in ESTIMATORS:
            raise ValueError(f"unknown estimator {c!r} (known: {', '.join(ESTIMATORS)})")
    if corrected_frames not in FRAMES:
        raise ValueError(f"corrected_frames must be one of {', '.join(FRAMES)}")
    main_radar = int(sj["main_radar"])
    radars = sorted(sj["radars"], key=lambda r: int(r["id"]))
    if main_radar not in {int(r["id"]) for r in radars}:
        raise ValueError(f"main radar {main_radar} is not one of the scenario's radars")
    channel = interface if interface is not None else str(sj.get("bus", {}).get("channel", "can0"))

    sections: dict[str, dict[str, Any]] = {
        "regd": {"main_radar": main_radar, "state_file": state_file},
    }
    for r in radars:
        noise = r["noise"]
        sections[f"radar.{int(r['id'])}"] = {
            "name": str(r.get("name", f"radar {r['id']}")).replace(";", ","),
            "site": [float(x) for x in r["site_estimator_m"]],
            "noise_r": float(noise["range_m"]),
            "noise_az": float(noise["azimuth_rad"]),
            "noise_el": float(noise["elevation_rad"]),
        }
    sections["can"] = {"input": channel, "output": output if output is not None else channel,
                       "fd": True}
    sections["output"] = {"bias_period_s": float(bias_period_s),
                          "corrected_frames": corrected_frames}
    est: dict[str, Any] = {"kind": estimator}
    if compare:
        est["compare"] = list(compare)
    sections["estimator"] = est
    for name, keys in (overrides or {}).items():
        sections.setdefault(name, {}).update(keys)
    for name, keys in sections.items():
        for key, v in keys.items():
            if v is not None:
                _check_key(name, key, v, estimator)

    lines = [
        "; regd configuration written by radsim.regdconf",
        f"; scenario {sj.get('name', '?')} ({sj.get('source', '?')}, "
        f"sha256 {str(sj.get('source_sha256', '?'))[:16]}...), seed {sj.get('seed', '?')}",
        "; sites: the scenario's site_estimator_m; noise: its configured sigmas (radians)",
    ]
    for name, keys in sections.items():
        lines.append("")
        lines.append(f"[{name}]")
        for k, v in keys.items():
            if v is None:
                continue
            lines.append(f"{k} = {_value(v)}")
    return "\n".join(lines) + "\n"


def write_regd_ini(scenario_json: str | Path, out: str | Path, **kwargs: Any) -> Path:
    """Write regd_ini(scenario_json, **kwargs) to `out`; returns the path."""
    path = Path(out)
    path.write_text(regd_ini(scenario_json, **kwargs))
    return path


def _overrides(items: Sequence[str]) -> dict[str, dict[str, str]]:
    out: dict[str, dict[str, str]] = {}
    for item in items:
        key, sep, value = item.partition("=")
        section, dot, name = key.strip().rpartition(".")
        if not sep or not dot or not section or not name:
            raise argparse.ArgumentTypeError(f"--set wants SECTION.KEY=VALUE, not {item!r}")
        out.setdefault(section, {})[name] = value.strip()
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Command line; returns the exit status (0, or 2 for a usage or input error)."""
    p = argparse.ArgumentParser(
        prog="radsim regd-config",
        description="Write a regd INI configuration for a simulated scenario (scenario.json).")
    p.add_argument("scenario", type=Path, metavar="scenario.json")
    p.add_argument("--out", type=Path, metavar="FILE", help="output file (default: stdout)")
    p.add_argument("--interface", metavar="IF", help="input channel (default: the scenario's)")
    p.add_argument("--output", metavar="IF", help="output channel (default: the input)")
    p.add_argument("--estimator", default="igmsr", choices=ESTIMATORS)
    p.add_argument("--compare", default="", metavar="LIST",
                   help="comparison estimators, comma-separated (e.g. msr,ls,rls,kf,igmsr-t)")
    p.add_argument("--state-file", default="state.bin", metavar="PATH",
                   help="[regd] state_file ('' for none; default state.bin)")
    p.add_argument("--bias-period", type=float, default=1.0, metavar="S")
    p.add_argument("--corrected-frames", default="same", choices=FRAMES)
    p.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="any other key (repeatable), e.g. status.valid_min_samples=20")
    args = p.parse_args(argv)
    try:
        compare = [c.strip() for c in args.compare.split(",") if c.strip()]
        text = regd_ini(args.scenario, interface=args.interface, output=args.output,
                        estimator=args.estimator, compare=compare, state_file=args.state_file,
                        bias_period_s=args.bias_period, corrected_frames=args.corrected_frames,
                        overrides=_overrides(args.set))
    except (OSError, ValueError, KeyError, argparse.ArgumentTypeError) as e:
        print(f"radsim regd-config: error: {e}", file=sys.stderr)
        return 2
    if args.out is None:
        sys.stdout.write(text)
    else:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
