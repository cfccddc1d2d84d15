"""radsim: scenario simulator, CAN replay tools and estimator evaluator for radreg.

The library API is the names in __all__ (docs/radsim-api.md); they are
imported on first use, so that `import radsim.canlog` stays cheap.

    import radsim
    sc = radsim.load_scenario("scenarios/paper.toml")
    results = radsim.evaluate_seeds(radsim.EvalSpec(Path("scenarios/paper.toml")), [0, 1])
    print(radsim.tables(radsim.aggregate(results), sc.name))
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

# name -> (module, attribute): the public API
_API: dict[str, tuple[str, str]] = {
    # scenarios and simulation
    "Scenario": ("scenario", "Scenario"),
    "ScenarioError": ("scenario", "ScenarioError"),
    "load_scenario": ("scenario", "load_scenario"),
    "parse_scenario": ("scenario", "parse_scenario"),
    "with_overrides": ("scenario", "with_overrides"),
    "SimResult": ("sim", "SimResult"),
    "simulate": ("sim", "simulate"),
    "simulate_to_dir": ("sim", "run"),
    # protocol and logs
    "KINDS": ("protocol", "KINDS"),
    "LABELS": ("protocol", "LABELS"),
    "protocol_tables": ("protocol", "protocol"),
    "load_dbc": ("codec", "load_dbc"),
    "Frame": ("canlog", "Frame"),
    "read_frames": ("canlog", "read_frames"),
    "write_log": ("canlog", "write_log"),
    # the library
    "Estimator": ("core", "Estimator"),
    "PairingEngine": ("core", "PairingEngine"),
    "RadregError": ("core", "RadregError"),
    "load_library": ("core", "load"),
    # evaluation
    "EvaluationError": ("runs", "EvaluationError"),
    "RunData": ("runs", "RunData"),
    "load_run": ("runs", "load_run"),
    "parse_params": ("runs", "parse_params"),
    "EvalSpec": ("montecarlo", "EvalSpec"),
    "SeedResult": ("montecarlo", "SeedResult"),
    "evaluate_run": ("montecarlo", "evaluate_run"),
    "evaluate_seed": ("montecarlo", "evaluate_seed"),
    "evaluate_seeds": ("montecarlo", "evaluate_seeds"),
    "aggregate": ("scoring", "aggregate"),
    "mean_error_curves": ("scoring", "mean_error_curves"),
    "score_published": ("scoring", "score_published"),
    # regd's output
    "decode_output": ("published", "decode_output"),
    "read_output": ("published", "read_output"),
    "decode_bias_log": ("published", "decode_bias_log"),
    "decode_json": ("published", "decode_json"),
    "cross_radar_residuals": ("residuals", "residuals"),
    "geometry_from_ini": ("residuals", "geometry_from_ini"),
    # reports and exports
    "tables": ("report", "tables"),
    "figures": ("report", "figures"),
    "error_figures": ("report", "error_figures"),
    "residual_table": ("residuals", "residual_table"),
    "write_estimates": ("export", "write_estimates"),
    "estimate_rows": ("export", "estimate_rows"),
}

__all__ = [
    "__version__",
    "Scenario", "ScenarioError", "load_scenario", "parse_scenario", "with_overrides",
    "SimResult", "simulate", "simulate_to_dir", "KINDS", "LABELS", "protocol_tables",
    "load_dbc", "Frame", "read_frames", "write_log", "Estimator", "PairingEngine",
    "RadregError", "load_library", "EvaluationError", "RunData", "load_run", "parse_params",
    "EvalSpec", "SeedResult", "evaluate_run", "evaluate_seed", "evaluate_seeds", "aggregate",
    "mean_error_curves", "score_published", "decode_output", "read_output", "decode_bias_log",
    "decode_json", "cross_radar_residuals", "geometry_from_ini", "tables", "figures",
    "error_figures", "residual_table", "write_estimates", "estimate_rows",
]  # the keys of _API (tests/python/test_package.py checks)

if TYPE_CHECKING:  # the same names, eagerly, for type checkers
    from .canlog import Frame, read_frames, write_log
    from .codec import load_dbc
    from .core import Estimator, PairingEngine, RadregError
    from .core import load as load_library
    from .export import estimate_rows, write_estimates
    from .montecarlo import EvalSpec, SeedResult, evaluate_run, evaluate_seed, evaluate_seeds
    from .protocol import KINDS, LABELS
    from .protocol import protocol as protocol_tables
    from .published import decode_bias_log, decode_json, decode_output, read_output
    from .report import error_figures, figures, tables
    from .residuals import geometry_from_ini, residual_table
    from .residuals import residuals as cross_radar_residuals
    from .runs import EvaluationError, RunData, load_run, parse_params
    from .scenario import Scenario, ScenarioError, load_scenario, parse_scenario, with_overrides
    from .scoring import aggregate, mean_error_curves, score_published
    from .sim import SimResult, simulate
    from .sim import run as simulate_to_dir


def __getattr__(name: str) -> Any:
    try:
        module, attr = _API[name]
    except KeyError:
        raise AttributeError(f"module 'radsim' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(f".{module}", __name__), attr)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_API))
