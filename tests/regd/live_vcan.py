"""regd live on real vcan interfaces (tools/vcan/run-on-vcan: the host's own
vcan where it can, else a QEMU VM), end to end:

  host: simulate paper.toml (120 s), write the INI (input vcan0, output vcan1)
  vcan: candump -L vcan1 records what regd publishes; regd runs live;
        canplayer sends the first half of the plots; vcan0 goes down and up
        again; canplayer sends the rest; SIGUSR1, SIGTERM; a second regd
        starts from the saved state and is stopped
  host: every frame was read (status line), one corrected plot per plot
        (= the plot minus the published bias), link down/up logged and the
        heartbeat Degraded meanwhile, the final burst Stopping with RxFrames
        = frames sent, the restart warm-started.

Exit status 0 pass, 1 fail, 77 skip (neither the host nor a VM can make vcan).
    REGD=build/tools/regd/regd .venv/bin/python tests/regd/live_vcan.py
"""

from __future__ import annotations

import os
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
SRC = Path(os.environ.get("RADREG_SOURCE_DIR", HERE.parents[1]))
REGD = os.environ.get("REGD", str(SRC / "build" / "tools" / "regd" / "regd"))
RUN_ON_VCAN = SRC / "tools" / "vcan" / "run-on-vcan"

# Runs inside (sh, can-utils): everything it needs is in the directory $1.
INSIDE = r"""
set -u
cd "$1"
candump -L vcan1 > rec.log 2> candump.err & CD=$!
"$REGD" --allow-root --config live.ini --estimates-out est.jsonl 2> regd.err & R=$!
i=0; until grep -q 'regd: info: running' regd.err; do
  i=$((i+1)); [ $i -gt 200 ] && { echo "regd did not start"; cat regd.err; exit 1; }; sleep 0.05; done
canplayer -t -g 2 -I part1.log
sleep 0.5
ip link set vcan0 down; sleep 1.2; ip link set vcan0 up; sleep 1.2
canplayer -t -g 2 -I part2.log
sleep 1.5
kill -USR1 $R; sleep 0.3
kill -TERM $R; wait $R; echo "regd exit $?" >> regd.err
"$REGD" --allow-root --config live.ini 2> regd2.err & R=$!
i=0; until grep -q 'regd: info: running' regd2.err; do
  i=$((i+1)); [ $i -gt 200 ] && break; sleep 0.05; done
sleep 0.3; kill -TERM $R; wait $R; echo "regd exit $?" >> regd2.err
sleep 0.3; kill $CD; wait $CD 2>/dev/null
exit 0
"""


def fail(msg: str) -> int:
    print(f"live_vcan: FAIL: {msg}", file=sys.stderr)
    return 1


def main() -> int:
    from radsim import regdconf
    from regdlog import Decoder, check_corrections, counters, plot_index, read_log, write_log

    mode = subprocess.run([sys.executable, str(RUN_ON_VCAN), "--print-mode",
                           "--ifaces", "vcan0,vcan1"], capture_output=True, text=True)
    if mode.returncode != 0:
        print(f"live_vcan: skipped: {mode.stderr.strip()}")
        return 77
    work = Path(tempfile.mkdtemp(prefix="regd-live-", dir="/tmp"))
    subprocess.run([sys.executable, "-m", "radsim", "simulate", str(SRC / "scenarios" / "paper.toml"),
                    "--out", str(work), "--duration", "120", "-q"], check=True)
    frames = read_log(work / "plots.log")
    half = len(frames) // 2
    write_log(work / "part1.log", frames[:half])
    write_log(work / "part2.log", frames[half:])
    state = work / "state.bin"
    regdconf.write_regd_ini(work / "scenario.json", work / "live.ini", interface="vcan0",
                            output="vcan1", state_file=str(state),
                            overrides={"status": {"valid_min_samples": 20}})
    cmd = [sys.executable, str(RUN_ON_VCAN), "--ifaces", "vcan0,vcan1", "--timeout", "240", "--",
           "sh", "-c", INSIDE, "inside", str(work)]
    env = dict(os.environ, REGD=str(Path(REGD).resolve()))
    print("live_vcan:", " ".join(shlex.quote(c) for c in cmd[:6]), "...", flush=True)
    p = subprocess.run(cmd, env=env, text=True, capture_output=True)
    print(p.stdout, end="")
    print(p.stderr, end="", file=sys.stderr)
    err = (work / "regd.err").read_text() if (work / "regd.err").exists() else ""
    print(err, end="")
    if p.returncode != 0:
        return fail(f"run-on-vcan exited {p.returncode}")

    if "regd exit 0" not in err:
        return fail("regd did not exit 0 on SIGTERM")
    status = [ln for ln in err.splitlines() if "info: status:" in ln]
    if not status or f"frames_read={len(frames)} frames_done={len(frames)} " not in status[0]:
        return fail(f"status line does not say all {len(frames)} frames were handled")
    for want in ("vcan0: link down", "vcan0: link up again", "vcan0: opened (input",
                 "vcan1: opened (output", "signal 15: stopping"):
        if want not in err:
            return fail(f"log lacks '{want}'")

    dec = Decoder(SRC / "drivers" / "can" / "radreg.dbc")
    rec = [f for f in read_log(work / "rec.log") if f.can_id >= 0x180]
    outs = list(dec.outputs(rec, same_time=False))
    corr = [c for k, c in outs if k == "corr"]
    want = sorted(k for k in plot_index(work) if k[0] == 1)
    if sorted((c.radar, c.track, c.timestamp_us) for c in corr) != want:
        return fail(f"{len(corr)} corrected plots recorded, {len(want)} plots of radar 1 sent")
    n = check_corrections(work, work / "rec.log", dec, same_time=False)
    bursts = [b for k, b in outs if k == "heartbeat"]
    first_run = [b for b in bursts if b.state != "Stopping" or b is bursts[0]]
    states = [b.state for b in bursts]
    if "Degraded" not in states:
        return fail(f"no Degraded heartbeat while vcan0 was down ({states})")
    stop = next(b for b in bursts if b.state == "Stopping")
    c = counters(stop)
    if c["RxFrames"] != len(frames) or any(v for k, v in c.items() if k != "RxFrames"):
        return fail(f"final counters {c}")
    err2 = (work / "regd2.err").read_text()
    print(err2, end="")
    if "radar 1 igmsr: warm start" not in err2 or "regd exit 0" not in err2:
        return fail("the restart did not warm-start from the saved state")
    print(f"live_vcan: ok: {len(frames)} frames in, {len(corr)} corrected plots out ({n} corrected),"
          f" {len(bursts)} heartbeat bursts ({len(first_run)} before the stop), states "
          f"{sorted(set(states))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
