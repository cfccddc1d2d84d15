"""Same seed -> byte-identical files; a different seed -> different files."""

from __future__ import annotations

import hashlib
from pathlib import Path

from conftest import simulate

FILES = ("plots.log", "plots.csv", "truth.csv", "scenario.json")


def _digests(out: Path) -> dict[str, str]:
    return {f: hashlib.sha256((out / f).read_bytes()).hexdigest() for f in FILES}


def test_same_seed_same_files(tmp_path: Path) -> None:
    simulate("many", tmp_path / "a", "--duration", "120")
    simulate("many", tmp_path / "b", "--duration", "120")
    assert _digests(tmp_path / "a") == _digests(tmp_path / "b")


def test_other_seed_other_files(tmp_path: Path) -> None:
    a = simulate("many", tmp_path / "a", "--duration", "120")
    b = simulate("many", tmp_path / "b", "--duration", "120", "--seed", "99")
    da, db = _digests(tmp_path / "a"), _digests(tmp_path / "b")
    assert da["plots.log"] != db["plots.log"]
    assert da["plots.csv"] != db["plots.csv"]
    assert da["truth.csv"] != db["truth.csv"]  # many.toml has random-walk biases
    assert a.scenario["seed"] == 4242 and b.scenario["seed"] == 99


def test_noise_free_keeps_the_schedule_tracks_and_biases(tmp_path: Path) -> None:
    noisy = simulate("outliers", tmp_path / "n", "--duration", "300")
    clean = simulate("outliers", tmp_path / "c", "--duration", "300", "--noise-free")
    for col in ("time_us", "radar", "track", "target", "counter"):
        assert (noisy.plots[col] == clean.plots[col]).all(), col
    assert noisy.plots["outlier"].sum() > 0 and clean.plots["outlier"].sum() == 0
    assert (noisy.plots["range_m"] != clean.plots["range_m"]).mean() > 0.9
    assert (tmp_path / "n" / "truth.csv").read_bytes() == \
        (tmp_path / "c" / "truth.csv").read_bytes()
