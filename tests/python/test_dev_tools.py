"""The tuning and diagnosis tools of tools/dev refuse the reported seeds.

Seeds 0..999 are the ones docs/results.md reports; tuning or diagnosing on
them would leak the test set into the defaults (issue 12: "tune only on
training seeds (1000 and up)"). Each tool must say so and stop before it
simulates anything.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

DEV = Path(__file__).resolve().parents[2] / "tools" / "dev"


def _run(args: list[str], env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    e = dict(os.environ)
    e.update(env or {})
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=e,
                          timeout=120)


def test_tune_harness_refuses_a_reported_first_seed() -> None:
    p = _run([str(DEV / "tune_igmsra.py")], {"SEED0": "5", "NSEEDS": "1"})
    assert p.returncode != 0
    assert "SEED0 must be 1000 or more" in p.stderr


@pytest.mark.parametrize("tool,args", [
    ("segment_accuracy.py", ["outliers", "1", "igmsr"]),
    ("igmsra_weights.py", ["outliers", "1"]),
])
def test_diagnosis_tools_refuse_reported_seeds(tool: str, args: list[str]) -> None:
    p = _run([str(DEV / tool), *args, "--seed0", "0", "--seeds", "1"])
    assert p.returncode == 2
    assert "--seed0 must be 1000 or more" in p.stderr


@pytest.mark.parametrize("edges,message", [
    ("600", "at least two increasing values"),
    ("600,300", "at least two increasing values"),
    ("0,600,600", "at least two increasing values"),
    ("0,ten", "not a comma-separated list of numbers"),
])
def test_diagnosis_tools_refuse_bad_segment_edges(edges: str, message: str) -> None:
    p = _run([str(DEV / "segment_accuracy.py"), "outliers", "1", "igmsr", "--edges", edges])
    assert p.returncode == 2
    assert message in p.stderr
