"""regd live with an input interface that does not exist yet (at boot, before
systemd-networkd or a USB adapter made it), in the VM (tools/vcan/run-on-vcan):

  host: simulate paper.toml (60 s), the INI with input vcan1, output vcan0
  vcan: only vcan0 exists; candump -L vcan0 records what regd publishes; a
        Python AF_UNIX datagram socket is regd's NOTIFY_SOCKET; regd starts,
        runs 2.5 s without vcan1, then `ip link add vcan1 type vcan`, up;
        canplayer sends the plots on vcan1; SIGTERM
  host: regd did not exit (it waited: "no such interface yet"), READY=1
        came before vcan1 existed with a STATUS= "degraded", the heartbeat
        was Degraded before vcan1 appeared and not after, "vcan1: appeared"
        was logged, every frame was read, one corrected plot per plot.

Exit status 0 pass, 1 fail, 77 skip (neither the host nor a VM can make vcan).
    REGD=build/tools/regd/regd .venv/bin/python tests/regd/live_missing_vcan.py
"""

from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

HERE = Path(__file__).resolve().parent
SRC = Path(os.environ.get("RADREG_SOURCE_DIR", HERE.parents[1]))
REGD = os.environ.get("REGD", str(SRC / "build" / "tools" / "regd" / "regd"))
RUN_ON_VCAN = SRC / "tools" / "vcan" / "run-on-vcan"

# The notify socket lives in the VM's own /run (a socket cannot be bound on
# the 9p share); each datagram becomes one JSON line of notify.log.
LISTEN = r"""
import json, os, signal, socket, sys
path, out = sys.argv[1], sys.argv[2]
s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
s.bind(path)
signal.signal(signal.SIGTERM, lambda *a: sys.exit(0))
with open(out, "w") as fp:
    fp.write("listening\n"); fp.flush()
    while True:
        fp.write(json.dumps(s.recv(4096).decode()) + "\n"); fp.flush()
"""

INSIDE = r"""
set -u
cd "$1"
ip link show vcan1 > /dev/null 2>&1 && { echo "vcan1 exists already"; exit 1; }
"$PY" -c "$LISTEN" /run/regd-notify.sock notify.log & NL=$!
i=0; until grep -q listening notify.log 2> /dev/null; do
  i=$((i+1)); [ $i -gt 200 ] && { echo "no notify listener"; exit 1; }; sleep 0.05; done
candump -L vcan0 > rec.log 2> candump.err & CD=$!
NOTIFY_SOCKET=/run/regd-notify.sock "$REGD" --allow-root --config live.ini 2> regd.err & R=$!
i=0; until grep -q 'regd: info: running' regd.err; do
  i=$((i+1)); [ $i -gt 200 ] && { echo "regd did not start"; cat regd.err; exit 1; }; sleep 0.05; done
sleep 2.5
cp regd.err before-add.err
ip link add dev vcan1 type vcan && ip link set vcan1 up
i=0; until grep -q 'vcan1: appeared' regd.err; do
  i=$((i+1)); [ $i -gt 100 ] && { echo "vcan1 not picked up"; cat regd.err; break; }; sleep 0.05; done
canplayer -t -g 2 -I plots1.log
sleep 1.5
kill -TERM $R; wait $R; echo "regd exit $?" >> regd.err
sleep 0.3; kill $CD $NL; wait $CD $NL 2> /dev/null
exit 0
"""


def fail(msg: str) -> int:
    print(f"live_missing_vcan: FAIL: {msg}", file=sys.stderr)
    return 1


def main() -> int:
    from radsim import regdconf
    from regdlog import Decoder, check_corrections, counters, plot_index, read_log, write_log

    mode = subprocess.run([sys.executable, str(RUN_ON_VCAN), "--print-mode",
                           "--ifaces", "vcan0"], capture_output=True, text=True)
    if mode.returncode != 0:
        print(f"live_missing_vcan: skipped: {mode.stderr.strip()}")
        return 77
    work = Path(tempfile.mkdtemp(prefix="regd-missing-", dir="/tmp"))
    subprocess.run([sys.executable, "-m", "radsim", "simulate",
                    str(SRC / "scenarios" / "paper.toml"), "--out", str(work), "--duration", "60",
                    "-q"], check=True)
    frames = [replace(f, ifname="vcan1") for f in read_log(work / "plots.log")]
    write_log(work / "plots1.log", frames)
    regdconf.write_regd_ini(work / "scenario.json", work / "live.ini", interface="vcan1",
                            output="vcan0", state_file="",
                            overrides={"status": {"valid_min_samples": 20}})
    cmd = [sys.executable, str(RUN_ON_VCAN), "--ifaces", "vcan0", "--timeout", "240", "--",
           "sh", "-c", INSIDE, "inside", str(work)]
    env = dict(os.environ, REGD=str(Path(REGD).resolve()), PY=sys.executable, LISTEN=LISTEN)
    print("live_missing_vcan:", " ".join(shlex.quote(c) for c in cmd[:6]), "...", flush=True)
    p = subprocess.run(cmd, env=env, text=True, capture_output=True)
    print(p.stdout, end="")
    print(p.stderr, end="", file=sys.stderr)
    err = (work / "regd.err").read_text() if (work / "regd.err").exists() else ""
    print(err, end="")
    if p.returncode != 0:
        return fail(f"run-on-vcan exited {p.returncode}")
    if "regd exit 0" not in err:
        return fail("regd did not run until SIGTERM and exit 0")
    lines = err.splitlines()
    for want in ("vcan1: no such interface yet: Degraded, waiting for it to appear",
                 "vcan0: opened (output", "vcan1: appeared", "vcan1: opened (input"):
        if not any(want in ln for ln in lines):
            return fail(f"log lacks '{want}'")
    before = (work / "before-add.err").read_text()
    if "vcan1: no such interface yet" not in before or "vcan1: appeared" in before \
            or "regd: info: running" not in before:
        return fail("regd was not running and waiting for vcan1 before it was added")
    status = [ln for ln in lines if "info: status:" in ln]
    if not status or f"frames_read={len(frames)} frames_done={len(frames)} " not in status[-1]:
        return fail(f"the last status line does not say all {len(frames)} frames were handled")

    # sd_notify: READY=1 while vcan1 was missing, its STATUS= degraded.
    notes = [json.loads(ln) for ln in (work / "notify.log").read_text().splitlines()[1:]]
    ready = [n for n in notes if "READY=1" in n.split("\n")]
    if not ready or "STATUS=degraded" not in ready[0]:
        return fail(f"no READY=1 with STATUS=degraded first: {notes[:3]}")

    dec = Decoder(SRC / "drivers" / "can" / "radreg.dbc")
    rec = [f for f in read_log(work / "rec.log") if f.can_id >= 0x180]
    outs = list(dec.outputs(rec, same_time=False))
    bursts = [b for k, b in outs if k == "heartbeat"]
    states = [b.state for b in bursts]
    if not states or states[0] != "Degraded":
        return fail(f"heartbeat states {states}: want Degraded first (vcan1 missing)")
    first_ok = next((i for i, s in enumerate(states) if s != "Degraded"), None)
    if first_ok is None or "Degraded" in states[first_ok:]:
        return fail(f"heartbeat states {states}: Degraded after vcan1 appeared")
    if "Running" not in states:
        return fail(f"heartbeat never Running: {states}")
    corr = [c for k, c in outs if k == "corr"]
    want = sorted(k for k in plot_index(work) if k[0] == 1)
    if sorted((c.radar, c.track, c.timestamp_us) for c in corr) != want:
        return fail(f"{len(corr)} corrected plots recorded, {len(want)} plots of radar 1 sent")
    n = check_corrections(work, work / "rec.log", dec, same_time=False)
    stop = next(b for b in bursts if b.state == "Stopping")
    c = counters(stop)
    if c["RxFrames"] != len(frames):
        return fail(f"final counters {c}")
    print(f"live_missing_vcan: ok: {len(frames)} frames in after vcan1 appeared, {len(corr)} "
          f"corrected plots ({n} corrected), heartbeat states {states[:first_ok + 1]}...")
    return 0


if __name__ == "__main__":
    sys.exit(main())
