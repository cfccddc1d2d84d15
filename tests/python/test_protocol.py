"""The protocol constants come from the DBC (radsim.protocol): estimator kinds,
status names, heartbeat tables, frame ids; the library agrees with them; and
a kind added to the DBC appears everywhere in radsim without a Python edit."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import DBC

from radsim import protocol as P


def _dbc_table(text: str, msg_id: int, signal: str) -> dict[int, str]:
    """A value table read from the DBC text itself (not through cantools)."""
    m = re.search(rf"^VAL_ {msg_id} {signal} (.*);$", text, re.M)
    assert m, f"no VAL_ {msg_id} {signal}"
    return {int(k): v for k, v in re.findall(r'(\d+) "([^"]*)"', m.group(1))}


def test_kinds_statuses_and_heartbeat_are_the_dbc_value_tables() -> None:
    text = DBC.read_text()
    est = _dbc_table(text, 512, "Estimator")
    assert P.KINDS == tuple(est[k].lower().replace("_", "-") for k in sorted(est))
    assert P.KIND_IDS == {est[k].lower().replace("_", "-"): k for k in est}
    assert P.LABELS["igmsr-t"] == "IGMSR-T" and P.LABELS["igmsr"] == "IGMSR"
    st = _dbc_table(text, 512, "Status")
    assert P.STATUS_NAMES == {k: v.lower() for k, v in st.items()}
    pr = P.protocol()
    pages = _dbc_table(text, 1792, "Page")
    assert pr.hb_counters == {k: v for k, v in pages.items() if k > 0}
    assert pr.hb_pages == len(pages)
    assert pr.hb_states == {k: v.lower() for k, v in _dbc_table(text, 1792, "State").items()}
    ids = {int(i): n for i, n in re.findall(r"^BO_ (\d+) (\w+):", text, re.M)}
    assert pr.heartbeat_id == next(i for i, n in ids.items() if n == "Heartbeat")
    assert pr.bias == {i: int(n[len("Bias_R"):]) for i, n in ids.items()
                       if n.startswith("Bias_R")}
    assert pr.corr_fd == {i: int(n[len("CorrPlotFD_R"):]) for i, n in ids.items()
                          if n.startswith("CorrPlotFD_R")}


def test_the_library_numbers_and_names_its_kinds_as_the_dbc() -> None:
    from radsim import core

    lib = core.load()
    for name, k in P.KIND_IDS.items():
        assert lib.lib.rr_estimator_name(k).decode() == name
    assert lib.lib.rr_estimator_name(len(P.KINDS)).decode() == "?"


def _dbc_with_extra_kind(tmp_path: Path) -> Path:
    text = DBC.read_text()
    new_id = len(P.KINDS)
    text2 = re.sub(r'^(VAL_ \d+ Estimator .*?) ;$', rf'\1 {new_id} "NEW_KIND" ;', text,
                   flags=re.M)
    assert text2 != text
    out = tmp_path / "extra.dbc"
    out.write_text(text2)
    return out


def test_a_kind_added_to_the_dbc_is_a_kind_of_radsim(tmp_path: Path) -> None:
    extra = _dbc_with_extra_kind(tmp_path)
    pr = P.protocol(extra)
    assert pr.kinds == P.KINDS + ("new-kind",)
    assert pr.labels["new-kind"] == "NEW-KIND"
    assert pr.kind_of_id(len(P.KINDS)) == "new-kind"
    # the whole toolkit takes its list from there: the CLI's choices too
    env = dict(os.environ, RADREG_DBC=str(extra))
    r = subprocess.run([sys.executable, "-c",
                        "from radsim import cli, evaluate, protocol; "
                        "print(evaluate.KINDS[-1], protocol.LABELS['new-kind'], "
                        "cli._estimators('new-kind'))"],
                       env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["new-kind", "NEW-KIND", "['new-kind']"]


def test_a_library_that_disagrees_with_the_dbc_is_refused(tmp_path: Path) -> None:
    extra = _dbc_with_extra_kind(tmp_path)
    env = dict(os.environ, RADREG_DBC=str(extra))
    r = subprocess.run([sys.executable, "-c", "from radsim import core; core.load()"],
                       env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode != 0
    assert "differ from the DBC's" in r.stderr and "new-kind" in r.stderr


def test_inconsistent_estimator_tables_are_an_error(tmp_path: Path) -> None:
    text = DBC.read_text()
    bad = re.sub(r'^(VAL_ 513 Estimator .*?) ;$', r'\1 9 "ONLY_HERE" ;', text, flags=re.M)
    p = tmp_path / "bad.dbc"
    p.write_text(bad)
    with pytest.raises(ValueError, match="Bias_R1"):
        P.protocol(p)
