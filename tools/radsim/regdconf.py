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
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Mapping, Sequence

ESTIMATORS = ("igmsr", "msr", "ls", "rls", "kf", "igmsr-t", "cvkf", "igmsr-a")
FRAMES = ("same", "classic", "fd")

Overrides = Mapping[str, Mapping[str, Any]]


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
