"""Protocol constants read from the DBC's value tables and message names:
estimator kinds, status names, heartbeat states and counters, frame ids.

Nothing here is a copy of the protocol: every table is built from the DBC
(drivers/can/radreg.dbc, shipped with the package as radsim/data/radreg.dbc),
so a new estimator kind or status appears here when it is added to the DBC.

Estimator kinds: the Bias_R<n> frames' `Estimator` value table, e.g.
``5 "IGMSR_T"``. The library name of a kind is its DBC name in lower case
with ``_`` spelled ``-`` (IGMSR_T -> igmsr-t, the names rr_estimator_name
returns); the label in tables and figures is the DBC name with ``-``
(IGMSR-T). radsim.core checks at load time that libradreg numbers and names
its kinds exactly so.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

__all__ = ["Protocol", "protocol", "kind_from_dbc_name", "KINDS", "KIND_IDS", "LABELS",
           "STATUS_NAMES", "STATUS_BY_NAME"]


def kind_from_dbc_name(choice: str) -> str:
    """DBC choice name -> library name: IGMSR_T -> igmsr-t."""
    return choice.strip().lower().replace("_", "-")


def _choices(db: Any, message: str, signal: str) -> dict[int, str]:
    sig = db.get_message_by_name(message).get_signal_by_name(signal)
    if not sig.choices:
        raise ValueError(f"DBC: {message}.{signal} has no value table")
    return {int(k): str(v) for k, v in sig.choices.items()}


@dataclass(frozen=True)
class Protocol:
    """The value tables and frame ids of one DBC."""

    kinds: tuple[str, ...]            # library names, in bus id order
    kind_ids: dict[str, int]          # library name -> Estimator value
    labels: dict[str, str]            # library name -> label (IGMSR-T)
    status_names: dict[int, str]      # Bias Status value -> lower-case name
    hb_states: dict[int, str]         # Heartbeat State value -> lower-case name
    hb_counters: dict[int, str]       # Heartbeat Page -> counter signal name (pages 1..)
    hb_pages: int                     # pages per heartbeat burst
    heartbeat_id: int
    plot_a: dict[int, int]            # frame id -> radar, per message family
    plot_b: dict[int, int]
    plot_fd: dict[int, int]
    corr_a: dict[int, int]
    corr_b: dict[int, int]
    corr_fd: dict[int, int]
    bias: dict[int, int]
    platform: dict[int, int] = field(default_factory=dict)   # Platform_R<n> (issue 13)
    param_status_names: dict[int, str] = field(default_factory=dict)  # ParamStatus value -> name
    platform_pages: dict[int, str] = field(default_factory=dict)      # Page value -> signal name

    def kind_of_id(self, value: int) -> str | None:
        for k, v in self.kind_ids.items():
            if v == value:
                return k
        return None

    @property
    def status_by_name(self) -> dict[str, int]:
        return {v: k for k, v in self.status_names.items()}


def _family(db: Any, prefix: str) -> dict[int, int]:
    out: dict[int, int] = {}
    for m in db.messages:
        if m.name.startswith(prefix) and m.name[len(prefix):].isdigit():
            out[int(m.frame_id)] = int(m.name[len(prefix):])
    return out


@lru_cache(maxsize=8)
def _protocol(path: str) -> Protocol:
    from .codec import load_dbc

    db = load_dbc(path)
    names = {m.name for m in db.messages}
    est = _choices(db, "Bias_R0", "Estimator")
    for rid in _family(db, "Bias_R").values():
        if _choices(db, f"Bias_R{rid}", "Estimator") != est:
            raise ValueError(f"DBC: Bias_R{rid}.Estimator's value table differs from Bias_R0's")
    kinds = tuple(kind_from_dbc_name(est[i]) for i in sorted(est))
    kind_ids = {kind_from_dbc_name(v): k for k, v in est.items()}
    labels = {kind_from_dbc_name(v): v.replace("_", "-") for v in est.values()}
    status = {k: v.lower() for k, v in _choices(db, "Bias_R0", "Status").items()}
    states = {k: v.lower() for k, v in _choices(db, "Heartbeat", "State").items()}
    pages = _choices(db, "Heartbeat", "Page")
    hb = db.get_message_by_name("Heartbeat")
    counters = {k: v for k, v in pages.items() if k > 0}
    return Protocol(kinds, kind_ids, labels, status, states, counters, len(pages),
                    int(hb.frame_id), _family(db, "PlotA_R"), _family(db, "PlotB_R"),
                    _family(db, "PlotFD_R"), _family(db, "CorrPlotA_R"),
                    _family(db, "CorrPlotB_R"), _family(db, "CorrPlotFD_R"),
                    _family(db, "Bias_R"), _family(db, "Platform_R"),
                    {k: v.lower() for k, v in _choices(db, "Platform_R0", "ParamStatus").items()}
                    if "Platform_R0" in names else {},
                    _choices(db, "Platform_R0", "Page") if "Platform_R0" in names else {})


def protocol(dbc: str | os.PathLike[str] | None = None) -> Protocol:
    """The protocol tables of a DBC (default: radsim.codec.dbc_path()), cached."""
    from .codec import dbc_path

    return _protocol(str(dbc_path(dbc)))


_DEFAULT = protocol()

# The estimator kinds, in bus id order: THE list of kinds for all of radsim
# and the e2e harness. To add a kind, add it to the Estimator value table of
# every Bias_R<n> message in drivers/can/radreg.dbc (and to the C core with the
# same number and name); nothing in Python changes unless the kind scores
# with its own window (radsim.scoring.OWN_WINDOW).
KINDS: tuple[str, ...] = _DEFAULT.kinds
KIND_IDS: dict[str, int] = dict(_DEFAULT.kind_ids)
LABELS: dict[str, str] = dict(_DEFAULT.labels)
STATUS_NAMES: dict[int, str] = dict(_DEFAULT.status_names)
STATUS_BY_NAME: dict[str, int] = _DEFAULT.status_by_name
