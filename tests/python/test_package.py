"""radsim as users install it: `pip install <repo>/tools` into a fresh virtual
environment, then every subcommand from a scratch directory outside the
checkout; the DBC shipped inside equals drivers/can/radreg.dbc; libradreg is
found through the install prefix (no RADREG_LIB) and the error names every
place tried; commands with nothing to do exit non-zero; the library API is
documented and its example runs.

The scratch environment gets its dependencies from the environment running
the tests (a .pth line), so no package index is needed; radsim itself is
built and installed from tools/ (`pip install --no-deps --no-build-isolation
--no-index`).

Needs the shared library (build/src/libradreg.so or $RADREG_LIB)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from conftest import DBC, REPO, SCENARIOS

import radsim
from radsim.cli import main


def _lib() -> Path:
    from radsim.core import load

    return Path(load().path).resolve()


@pytest.fixture(scope="module")
def venv(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A fresh venv with radsim installed (not editable) from <repo>/tools."""
    d = tmp_path_factory.mktemp("venv") / "env"
    subprocess.run([sys.executable, "-m", "venv", str(d)], check=True, timeout=300)
    py = d / "bin" / "python"
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()"
                           "['purelib'])"], check=True, capture_output=True, text=True
                          ).stdout.strip()
    # the dependencies (numpy, cantools, python-can, matplotlib, setuptools, wheel)
    # of the environment running this test; not its radsim (that is an editable
    # install whose finder only a site directory's .pth would activate)
    Path(site, "radreg-test-deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    shutil.rmtree(REPO / "tools" / "build", ignore_errors=True)  # no stale build/lib
    r = subprocess.run([str(py), "-m", "pip", "install", "-q", "--no-deps",
                        "--no-build-isolation", "--no-index", str(REPO / "tools")],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    return d


def _env(venv: Path, **extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items()
           if k not in ("RADREG_LIB", "RADREG_DBC", "PYTHONPATH", "VIRTUAL_ENV")}
    env.update(extra)
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    return env


def _radsim(venv: Path, cwd: Path, *args: str, env: dict[str, str] | None = None
            ) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(venv / "bin" / "radsim"), *args], cwd=cwd, capture_output=True,
                          text=True, timeout=600, env=env if env is not None else _env(venv))


def _site(venv: Path) -> Path:
    out = subprocess.run([str(venv / "bin" / "python"), "-c",
                          "import radsim, pathlib; print(pathlib.Path(radsim.__file__).parent)"],
                         capture_output=True, text=True, check=True, env=_env(venv),
                         cwd="/").stdout.strip()
    return Path(out)


def test_installed_package_is_not_the_checkout_and_ships_the_dbc(venv: Path) -> None:
    pkg = _site(venv)
    assert REPO not in pkg.parents, pkg  # the installed copy, not the editable one
    shipped = pkg / "data" / "radreg.dbc"
    assert not shipped.is_symlink()
    assert shipped.read_bytes() == DBC.read_bytes()
    assert (pkg / "py.typed").is_file()


def test_checkout_package_data_is_the_source_of_truth() -> None:
    from radsim.codec import PACKAGE_DBC

    assert PACKAGE_DBC.resolve() == DBC.resolve()


def test_library_lookup_error_names_every_place(venv: Path, tmp_path: Path) -> None:
    r = _radsim(venv, tmp_path, "evaluate", str(SCENARIOS / "paper.toml"), "--seeds", "1",
                "--duration", "20", "-q", "--jobs", "1")
    assert r.returncode == 2
    for place in ("$RADREG_LIB (not set)", "the install prefix", "the system loader"):
        assert place in r.stderr, r.stderr
    r = _radsim(venv, tmp_path, "evaluate", str(SCENARIOS / "paper.toml"), "--seeds", "1",
                "--duration", "20", "-q", env=_env(venv, RADREG_LIB=str(tmp_path / "no.so")))
    assert r.returncode == 2 and "no.so" in r.stderr


def test_every_subcommand_from_a_scratch_directory(venv: Path, tmp_path: Path) -> None:
    lib_dir = venv / "lib"
    shutil.copy2(_lib(), lib_dir / "libradreg.so")  # the install prefix: found without RADREG_LIB
    try:
        work = tmp_path / "scratch"
        work.mkdir()
        shutil.copy2(SCENARIOS / "paper.toml", work / "paper.toml")
        r = _radsim(venv, work, "--help")
        assert r.returncode == 0
        for sub in ("simulate", "inject", "record", "regd-config", "summary", "evaluate",
                    "reproduce", "tune"):
            h = _radsim(venv, work, sub, "--help")
            assert h.returncode == 0 and "usage:" in h.stdout, (sub, h.stderr)
        r = _radsim(venv, work, "simulate", "paper.toml", "--out", "sim", "--duration", "120")
        assert r.returncode == 0, r.stderr
        assert (work / "sim" / "plots.log").stat().st_size > 0
        r = _radsim(venv, work, "summary", "sim")
        assert r.returncode == 0 and "paper" in r.stdout
        r = _radsim(venv, work, "regd-config", "sim/scenario.json", "--out", "regd.ini")
        assert r.returncode == 0 and (work / "regd.ini").is_file(), r.stderr
        r = _radsim(venv, work, "evaluate", "paper.toml", "--seeds", "2", "--duration", "120",
                    "--figures", "fig", "--estimates-out", "est.csv")
        assert r.returncode == 0, r.stderr
        assert "| IGMSR |" in r.stdout
        assert (work / "fig" / "paper_r1_error.svg").is_file()
        assert (work / "est.csv").read_text().startswith("seed,radar,estimator")
        r = _radsim(venv, work, "tune", "paper.toml", "--train-seeds", "1000", "--duration",
                    "60", "--grid", "ls.window=32,64")
        assert r.returncode == 0, r.stderr
        # reproduce: nothing to do in a directory without scenarios/
        r = _radsim(venv, work, "reproduce", "--seeds", "1")
        assert r.returncode == 2 and "nothing to do" in r.stderr
        assert not (work / "results.md").exists()
        r = _radsim(venv, work, "reproduce", "--scenarios", "paper.toml", "--seeds", "2",
                    "--duration", "60", "--jobs", "1")
        assert r.returncode == 0, r.stderr
        doc = (work / "results.md").read_text()
        assert "### paper.toml" in doc and "| IGMSR |" in doc
        figs = sorted(p.name for p in (work / "figures").iterdir())
        assert "paper_r1_error.png" in figs and "paper_r1_error.svg" in figs
    finally:
        (lib_dir / "libradreg.so").unlink(missing_ok=True)


def test_nothing_to_do_exits_non_zero(tmp_path: Path) -> None:
    assert main(["reproduce", "--scenarios", "--out", str(tmp_path / "r.md")]) == 2
    assert not (tmp_path / "r.md").exists()
    empty = tmp_path / "empty.log"
    empty.write_text("")
    assert main(["inject", str(empty), "--interface", "virtual", "--channel", "t"]) == 2
    nothing = tmp_path / "nothing.log"
    nothing.write_text("(1700000000.000000) vcan0 123#00\n")
    sim = tmp_path / "sim"
    assert main(["simulate", str(SCENARIOS / "paper.toml"), "--out", str(sim), "-q",
                 "--duration", "20"]) == 0
    assert main(["evaluate", "--from-log", str(nothing), "--truth", str(sim)]) == 2


def test_api_is_documented_and_its_example_runs(tmp_path: Path) -> None:
    doc = (REPO / "docs" / "radsim-api.md").read_text()
    for name in radsim.__all__:
        if name != "__version__":
            assert re.search(rf"`{name}[`(]", doc), f"docs/radsim-api.md does not list {name}"
    assert radsim.__all__[1:] == list(radsim._API)
    blocks = re.findall(r"```python\n(.*?)```", doc, re.S)
    assert blocks, "no example in docs/radsim-api.md"
    r = subprocess.run([sys.executable, "-c", blocks[0]], cwd=REPO, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert "| IGMSR |" in r.stdout


def test_figures_without_matplotlib_fail_before_the_work(tmp_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch,
                                                         capsys: pytest.CaptureFixture[str]
                                                         ) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib -> ImportError
    rc = main(["evaluate", str(SCENARIOS / "paper.toml"), "--seeds", "1", "--duration", "30",
               "--figures", str(tmp_path / "fig")])
    cap = capsys.readouterr()
    assert rc == 2 and "radsim[plot]" in cap.err
    assert "evaluated" not in cap.out and not (tmp_path / "fig").exists()
    assert main(["reproduce", "--scenarios", str(SCENARIOS / "paper.toml"), "--seeds", "1",
                 "--out", str(tmp_path / "r.md")]) == 2
    assert not (tmp_path / "r.md").exists()
