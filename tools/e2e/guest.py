"""The part of the end-to-end runs that needs a real vcan: run a plan of jobs.

This runs where the vcan interfaces exist (inside the run-on-vcan VM on this
project's machines, or on a host that has vcan) and does only the CAN part:
start regd, start recorders (can-utils candump), inject candump logs with the
python-can injector (radsim.canio.replay), take links down and up, send
signals, sample RSS and the kernel's drop counters. Everything it measures
goes into a results JSON; the analysis (decoding, scoring against the truth)
happens afterwards on the host (tools/e2e/e2elib.py), where Python is fast.

    guest.py PLAN.json RESULTS.json

A plan is {"jobs": [{"name": ..., "dir": ..., "steps": [...]}, ...],
"sysctl": {name: minimum value}} (sysctl optional). Each
step is a JSON object with an "op" (see STEP_DOC below); processes and
background injections are named by "id". Times in the results are the
guest's CLOCK_REALTIME (time.time()), the clock candump stamps frames with,
so step times and recorded frames can be compared directly.

One Python process per VM boot: importing python-can costs several seconds in
the emulated guest, so the whole plan runs in this one process.
"""

from __future__ import annotations

import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from pathlib import Path
from typing import Any, Callable

STEP_DOC = """
regd        start a process: argv, [env], [ready: "running" (wait for that
            text in its stderr)], [timeout]; stdout -> ID.stdout, stderr -> ID.stderr
record      start candump -L on iface (all data frames and error frames,
            drop monitor on, survives link down) into out; waits until its
            socket is registered with the kernel
inject      replay log (candump -L) with radsim.canio.replay: [speed] (none:
            as fast as possible), [first, last] frame slice, [channel],
            [background: true] (then "wait" for it)
wait        join a background injection
sleep       s seconds, [since: label]: until s seconds after that step ended
link        ip link set iface up|down
wait_log    wait until text has appeared [count] times (default 1) in a
            process's stderr; timeout
wait_status SIGUSR1 the process until its status line's integer field key
            has grown by [more] (default 1) since the step began; timeout
wait_rx     SIGUSR1 the process until its status line says rx >= count (or
            the sum of sent frames of the injections in "sent"); timeout.
            [idle_s]: also stop once rx has not moved for idle_s (only where
            the kernel may drop frames: overload, link faults; a loaded
            guest can stall regd for seconds, so a clean job waits for the
            count)
signal      send sig (TERM, INT, KILL, USR1, HUP) to a process
wait_exit   wait for a process to exit (timeout); records the exit status
stop        SIGINT a recorder and wait for it
rss         record VmRSS / VmHWM of a process under label
copy        copy src to dst (missing src: recorded as missing)
sysctl      set name (e.g. net.core.rmem_max) to value
kill9       cycles of: start argv, [ready: wait for that text in its stderr],
            [saved: wait until it has replaced the state file once], run a
            random time in [min_s, max_s], SIGKILL; after each, snapshot the
            state file (state) into snap_dir
"""

ROOT = Path(__file__).resolve().parents[2]

_STATUS_RX = re.compile(r"status: state=\S+ rx=(\d+)")


# vcan delivers a frame through netif_rx() into the backlog of the CPU that
# sent it, and each CPU's backlog is processed on its own: a sender that the
# scheduler moves to another CPU between two frames can have the second
# delivered first, more often the more the (virtual) CPUs are preempted, i.e.
# under load (seen: two many.toml FD plots swapped, TimeBackwards 2 on clean
# input). A real bus has one order; so each sender stays on one CPU: the
# injectors on INJECT_CPU, every regd on REGD_CPU (its own frames keep their
# order too: corrected plots, Bias pages and heartbeats are compared by order).
CPUS = sorted(os.sched_getaffinity(0))
INJECT_CPU = CPUS[0]
REGD_CPU = CPUS[1 % len(CPUS)]


def pin(pid: int, cpu: int) -> None:
    """Keep a thread (pid 0: the calling one) or process on one CPU."""
    os.sched_setaffinity(pid, {cpu})


def _scratch_root() -> str:
    """A directory in the guest's memory if there is one (the VM's /dev/shm)."""
    return "/dev/shm" if os.access("/dev/shm", os.W_OK) else tempfile.gettempdir()


def now() -> float:
    return time.time()


def softnet_drops() -> int:
    """Frames the kernel dropped at the per-CPU input backlog (netif_rx), all
    CPUs: the second column of /proc/net/softnet_stat (hex)."""
    total = 0
    try:
        for line in Path("/proc/net/softnet_stat").read_text().splitlines():
            cols = line.split()
            if len(cols) > 1:
                total += int(cols[1], 16)
    except OSError:
        return -1
    return total


def link_stats(iface: str) -> dict[str, Any]:
    """rx/tx packets and drops of an interface (sysfs statistics)."""
    base = Path("/sys/class/net") / iface / "statistics"
    out: dict[str, Any] = {}
    for k in ("rx_packets", "tx_packets", "rx_dropped", "tx_dropped", "rx_errors", "tx_errors"):
        try:
            out[k] = int((base / k).read_text())
        except OSError:
            out[k] = None
    return out


def receivers(iface: str) -> int:
    """Sockets registered for frames of iface (/proc/net/can/rcvlist_all)."""
    n = 0
    try:
        text = Path("/proc/net/can/rcvlist_all").read_text()
    except OSError:
        return -1
    for line in text.splitlines():
        cols = line.split()
        if cols and cols[0] == iface:
            n += 1
    return n


def proc_status(pid: int) -> dict[str, int]:
    out: dict[str, int] = {}
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            k, _, v = line.partition(":")
            if k in ("VmRSS", "VmHWM", "VmSize"):
                out[k + "_kib"] = int(v.split()[0])
    except OSError:
        pass
    return out


def set_sysctls(values: dict[str, Any]) -> dict[str, Any]:
    """Raise kernel settings to at least the given values (e.g. the host's
    net.core.rmem_max, so that regd's configured receive buffer is not capped
    by the VM's smaller default). Returns {name: [before, after]}."""
    out: dict[str, Any] = {}
    for name, want in values.items():
        path = Path("/proc/sys") / name.replace(".", "/")
        try:
            before = int(path.read_text().split()[0])
            if before < int(want):
                path.write_text(str(int(want)))
            out[name] = [before, int(path.read_text().split()[0])]
        except (OSError, ValueError) as e:
            out[name] = [None, str(e)]
    return out


class Job:
    def __init__(self, spec: dict[str, Any], frames_cache: dict[str, list[Any]]) -> None:
        self.spec = spec
        self.dir = Path(spec["dir"])
        self.dir.mkdir(parents=True, exist_ok=True)
        self.procs: dict[str, subprocess.Popen[bytes]] = {}
        self.files: dict[str, Any] = {}
        self.threads: dict[str, threading.Thread] = {}
        self.inject: dict[str, dict[str, Any]] = {}
        self.frames_cache = frames_cache  # logs parsed once per guest run
        self.recordings: dict[str, tuple[Path, Path]] = {}
        self.result: dict[str, Any] = {"name": spec["name"], "steps": [], "procs": {},
                                       "inject": self.inject}

    # ---- helpers ----------------------------------------------------------
    def path(self, p: str) -> Path:
        q = Path(p)
        return q if q.is_absolute() else self.dir / q

    def frames(self, log: str) -> list[Any]:
        from radsim.canlog import read_log

        key = str(self.path(log))
        if key not in self.frames_cache:
            self.frames_cache[key] = read_log(key)
        return self.frames_cache[key]

    def proc_info(self, pid_id: str) -> dict[str, Any]:
        return self.result["procs"].setdefault(pid_id, {})

    # ---- ops --------------------------------------------------------------
    def op_regd(self, s: dict[str, Any]) -> dict[str, Any]:
        pid_id = s["id"]
        env = dict(os.environ)
        env.update({k: str(v) for k, v in s.get("env", {}).items()})
        out = open(self.dir / f"{pid_id}.stdout", "wb")
        err = open(self.dir / f"{pid_id}.stderr", "wb")
        self.files[pid_id] = (out, err)
        t0 = now()
        p = subprocess.Popen(s["argv"], cwd=self.path(s.get("cwd", ".")), stdout=out, stderr=err,
                             env=env)
        self.procs[pid_id] = p
        pin(p.pid, REGD_CPU)  # before it has opened its sockets: see INJECT_CPU
        info = self.proc_info(pid_id)
        info.update(argv=s["argv"], pid=p.pid, t_start=t0)
        ready = s.get("ready")
        if ready:
            deadline = t0 + float(s.get("timeout", 30))
            errf = self.dir / f"{pid_id}.stderr"
            while now() < deadline:
                if ready.encode() in errf.read_bytes():
                    info["t_ready"] = now()
                    break
                if p.poll() is not None:
                    break
                time.sleep(0.02)
            else:
                info["ready_timeout"] = True
        return {"pid": p.pid}

    def op_record(self, s: dict[str, Any]) -> dict[str, Any]:
        pid_id = s["id"]
        iface = s.get("iface", "vcan0")
        before = receivers(iface)
        # candump writes into the guest's own memory (/dev/shm): writing
        # through the 9p share of the VM is slow enough to leave it behind the
        # bus. "stop" copies the file to its destination.
        scratch = Path(tempfile.mkdtemp(prefix="e2e-rec-", dir=_scratch_root()))
        local = scratch / Path(s["out"]).name
        out = open(local, "wb")
        err = open(self.dir / f"{pid_id}.stderr", "wb")
        self.files[pid_id] = (out, err)
        self.recordings[pid_id] = (local, self.path(s["out"]))
        argv = ["candump", "-L", "-d", "-D", "-r", str(int(s.get("rcvbuf", 8 << 20))),
                f"{iface},0:0,#FFFFFFFF"]
        t0 = now()
        p = subprocess.Popen(argv, stdout=out, stderr=err)
        self.procs[pid_id] = p
        info = self.proc_info(pid_id)
        info.update(argv=argv, pid=p.pid, t_start=t0, iface=iface)
        deadline = t0 + 20.0
        while now() < deadline and receivers(iface) <= before and p.poll() is None:
            time.sleep(0.01)
        info["t_ready"] = now()
        return {"pid": p.pid, "receivers_before": before, "receivers_after": receivers(iface)}

    def _inject_run(self, inj_id: str, s: dict[str, Any]) -> None:
        from radsim.canio import open_bus, replay

        rec = self.inject[inj_id]
        was = os.sched_getaffinity(0)
        try:
            pin(0, INJECT_CPU)  # this thread: see INJECT_CPU
            t0 = now()
            frames = self.frames(s["log"])[s.get("first", 0):s.get("last")]
            rec["load_s"] = now() - t0
            fd = any(f.is_fd for f in frames) or bool(s.get("fd", False))
            bus = open_bus("socketcan", s.get("channel", "vcan0"), fd)
            try:
                rec["t_start"] = now()
                st = replay(frames, bus, speed=s.get("speed"), progress=False)
                rec["t_end"] = now()
            finally:
                bus.shutdown()
            rec.update(frames=len(frames), sent=st.sent, failed=st.failed, retries=st.retries,
                       errors=st.errors, wall_s=st.wall_s, late_max_s=st.late_max_s,
                       fps=(st.sent / st.wall_s) if st.wall_s > 0 else None)
        except Exception as e:  # reported in the results; the tests fail on it
            rec["exception"] = "".join(traceback.format_exception(e))
        finally:
            os.sched_setaffinity(0, was)  # a foreground injection runs in the main thread
        rec["cpu"] = INJECT_CPU

    def op_inject(self, s: dict[str, Any]) -> dict[str, Any]:
        inj_id = s.get("id", f"inject{len(self.inject)}")
        self.inject[inj_id] = {"log": s["log"], "speed": s.get("speed")}
        if s.get("background"):
            th = threading.Thread(target=self._inject_run, args=(inj_id, s), daemon=True)
            self.threads[inj_id] = th
            th.start()
            return {"background": True}
        self._inject_run(inj_id, s)
        return {k: v for k, v in self.inject[inj_id].items() if k != "errors"}

    def op_wait(self, s: dict[str, Any]) -> dict[str, Any]:
        th = self.threads.pop(s["id"])
        th.join(float(s.get("timeout", 600)))
        return {"alive": th.is_alive()}

    def op_sleep(self, s: dict[str, Any]) -> dict[str, Any]:
        if s.get("since"):
            # until s seconds after the end of the step labelled `since`
            # (nothing left if the steps in between took longer)
            t_mark = max(st["t_end"] for st in self.result["steps"]
                         if st.get("label") == s["since"])
            left = t_mark + float(s["s"]) - now()
            if left > 0:
                time.sleep(left)
            return {"slept": max(left, 0.0)}
        time.sleep(float(s["s"]))
        return {}

    def op_link(self, s: dict[str, Any]) -> dict[str, Any]:
        state = "up" if s["up"] else "down"
        r = subprocess.run(["ip", "link", "set", s.get("iface", "vcan0"), state],
                           capture_output=True, text=True)
        return {"rc": r.returncode, "stderr": r.stderr.strip()}

    def _last_rx(self, pid_id: str) -> int | None:
        text = (self.dir / f"{pid_id}.stderr").read_text(errors="replace")
        m = _STATUS_RX.findall(text)
        return int(m[-1]) if m else None

    def op_wait_rx(self, s: dict[str, Any]) -> dict[str, Any]:
        pid_id = s["id"]
        want = int(s.get("count", 0)) + sum(int(self.inject[i].get("sent", 0))
                                            for i in s.get("sent", []))
        p = self.procs[pid_id]
        deadline = now() + float(s.get("timeout", 300))  # a hang's ceiling, not a measure
        idle = float(s["idle_s"]) if s.get("idle_s") is not None else None
        got: int | None = None
        polls = 0
        last_change = now()
        while now() < deadline and p.poll() is None:
            os.kill(p.pid, signal.SIGUSR1)
            polls += 1
            time.sleep(0.1)
            cur = self._last_rx(pid_id)
            if cur != got:
                got, last_change = cur, now()
            if got is not None and got >= want:
                break
            if idle is not None and now() - last_change >= idle:
                break  # regd has read all it will ever read (the rest was dropped)
        return {"want": want, "rx": got, "polls": polls, "reached": got is not None and got >= want}

    def op_wait_log(self, s: dict[str, Any]) -> dict[str, Any]:
        pid_id, text = s["id"], s["text"].encode()
        want = int(s.get("count", 1))
        deadline = now() + float(s.get("timeout", 30))
        n = 0
        while now() < deadline:
            n = (self.dir / f"{pid_id}.stderr").read_bytes().count(text)
            if n >= want or self.procs[pid_id].poll() is not None:
                break
            time.sleep(0.02)
        return {"count": n, "reached": n >= want}

    def _status_field(self, pid_id: str, key: str) -> int | None:
        text = (self.dir / f"{pid_id}.stderr").read_text(errors="replace")
        m = re.findall(r"status: state=.*\b" + re.escape(key) + r"=(\d+)", text)
        return int(m[-1]) if m else None

    def op_wait_status(self, s: dict[str, Any]) -> dict[str, Any]:
        """Count-based waiting on regd's own counters (its SIGUSR1 status line)."""
        pid_id, key = s["id"], s["key"]
        p = self.procs[pid_id]
        deadline = now() + float(s.get("timeout", 30))
        start: int | None = None
        cur: int | None = None
        polls = 0
        while now() < deadline and p.poll() is None:
            os.kill(p.pid, signal.SIGUSR1)
            polls += 1
            time.sleep(0.05)
            cur = self._status_field(pid_id, key)
            if start is None:
                start = cur
            elif cur is not None and cur >= start + int(s.get("more", 1)):
                break
        reached = start is not None and cur is not None and cur >= start + int(s.get("more", 1))
        return {"start": start, "value": cur, "polls": polls, "reached": reached}

    def op_signal(self, s: dict[str, Any]) -> dict[str, Any]:
        p = self.procs[s["id"]]
        sig = getattr(signal, "SIG" + s["sig"])
        if p.poll() is None:
            os.kill(p.pid, sig)
            return {"sent": True}
        return {"sent": False, "already_exited": p.returncode}

    def op_wait_exit(self, s: dict[str, Any]) -> dict[str, Any]:
        pid_id = s["id"]
        p = self.procs[pid_id]
        try:
            rc = p.wait(float(s.get("timeout", 30)))
        except subprocess.TimeoutExpired:
            p.kill()
            rc = p.wait()
            self.proc_info(pid_id)["killed_after_timeout"] = True
        info = self.proc_info(pid_id)
        info.update(rc=rc, t_exit=now())
        for fh in self.files.pop(pid_id, ()):
            fh.close()
        return {"rc": rc}

    def op_stop(self, s: dict[str, Any]) -> dict[str, Any]:
        """Stop a recorder once it has caught up: candump may still be
        writing what its socket queued; SIGINT only when its output has not
        grown for idle_s (the traffic must be over by then)."""
        pid_id = s["id"]
        local, dest = self.recordings.pop(pid_id)
        idle = float(s.get("idle_s", 1.0))
        deadline = now() + float(s.get("timeout", 60))
        size, since = -1, now()
        while now() < deadline:
            cur = local.stat().st_size
            if cur != size:
                size, since = cur, now()
            elif now() - since >= idle:
                break
            time.sleep(0.05)
        p = self.procs[pid_id]
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
        r = self.op_wait_exit({"id": pid_id, "timeout": 10})
        shutil.copyfile(local, dest)
        shutil.rmtree(local.parent, ignore_errors=True)
        r["bytes"] = size
        return r

    def op_rss(self, s: dict[str, Any]) -> dict[str, Any]:
        p = self.procs[s["id"]]
        st = proc_status(p.pid)
        self.proc_info(s["id"]).setdefault("rss", {})[s["label"]] = st
        return st

    def op_copy(self, s: dict[str, Any]) -> dict[str, Any]:
        src, dst = self.path(s["src"]), self.path(s["dst"])
        if not src.exists():
            return {"missing": True}
        shutil.copyfile(src, dst)
        return {"bytes": dst.stat().st_size}

    def op_sysctl(self, s: dict[str, Any]) -> dict[str, Any]:
        path = Path("/proc/sys") / s["name"].replace(".", "/")
        before = int(path.read_text().split()[0])
        path.write_text(str(int(s["value"])))
        return {"before": before, "after": int(path.read_text().split()[0])}

    @staticmethod
    def _file_id(path: Path) -> tuple[int, int] | None:
        """(inode, mtime ns) of a file: a save (write then rename) changes it."""
        try:
            st = path.stat()
        except OSError:
            return None
        return (st.st_ino, st.st_mtime_ns)

    def op_kill9(self, s: dict[str, Any]) -> dict[str, Any]:
        rng = random.Random(int(s.get("seed", 1)))
        state = self.path(s["state"])
        snap = self.path(s["snap_dir"])
        snap.mkdir(parents=True, exist_ok=True)
        cycles = []
        env = dict(os.environ)
        env.update({k: str(v) for k, v in s.get("env", {}).items()})
        for k in range(int(s["count"])):
            err = open(snap / f"run{k}.stderr", "wb")
            t0 = now()
            before = self._file_id(state)
            p = subprocess.Popen(s["argv"], cwd=self.path(s.get("cwd", ".")),
                                 stdout=subprocess.DEVNULL, stderr=err, env=env)
            # The random moment counts from events, not from the start: a
            # loaded guest may take longer than max_s to start regd or to
            # complete its first save (count-based, load-independent).
            deadline = now() + float(s.get("timeout", 60))
            ready = saved = None
            if s.get("ready"):
                ready = False
                while now() < deadline and p.poll() is None:
                    if s["ready"].encode() in (snap / f"run{k}.stderr").read_bytes():
                        ready = True
                        break
                    time.sleep(0.01)
            if s.get("saved"):
                saved = False
                while now() < deadline and p.poll() is None:
                    cur = self._file_id(state)
                    if cur is not None and cur != before:
                        saved = True
                        break
                    time.sleep(0.005)
            t_armed = now()
            time.sleep(rng.uniform(float(s["min_s"]), float(s["max_s"])))
            p.kill()
            rc = p.wait()
            err.close()
            tmp = Path(str(state) + ".tmp")
            c: dict[str, Any] = {"run_s": now() - t0, "armed_s": t_armed - t0, "rc": rc,
                                 "ready": ready, "saved": saved, "tmp_left": tmp.exists(),
                                 "state": state.exists()}
            if state.exists():
                shutil.copyfile(state, snap / f"state{k}.bin")
            if tmp.exists():
                shutil.copyfile(tmp, snap / f"state{k}.tmp")
            cycles.append(c)
        return {"cycles": cycles}

    # ---- run --------------------------------------------------------------
    def run(self) -> dict[str, Any]:
        ops: dict[str, Callable[[dict[str, Any]], dict[str, Any]]] = {
            "regd": self.op_regd, "record": self.op_record, "inject": self.op_inject,
            "wait": self.op_wait, "sleep": self.op_sleep, "link": self.op_link,
            "wait_rx": self.op_wait_rx, "wait_log": self.op_wait_log,
            "wait_status": self.op_wait_status, "signal": self.op_signal, "wait_exit": self.op_wait_exit,
            "stop": self.op_stop, "rss": self.op_rss, "copy": self.op_copy, "kill9": self.op_kill9,
            "sysctl": self.op_sysctl,
        }
        ifaces = self.spec.get("ifaces", ["vcan0"])
        self.result["before"] = {"softnet_drops": softnet_drops(),
                                 "links": {i: link_stats(i) for i in ifaces}}
        self.result["t_start"] = now()
        try:
            for s in self.spec["steps"]:
                t0 = now()
                r = ops[s["op"]](s)
                self.result["steps"].append({"op": s["op"], "id": s.get("id"),
                                             "label": s.get("label"), "t": t0, "t_end": now(),
                                             **r})
        except Exception as e:
            self.result["exception"] = "".join(traceback.format_exception(e))
        finally:
            for th in self.threads.values():
                th.join(60)
            for pid_id, p in self.procs.items():
                if p.poll() is None:
                    p.kill()
                    p.wait()
                    self.proc_info(pid_id)["killed_at_end"] = True
                    self.proc_info(pid_id).setdefault("rc", p.returncode)
            for fhs in self.files.values():
                for fh in fhs:
                    fh.close()
            for i in ifaces:  # leave the links up for the next job
                subprocess.run(["ip", "link", "set", i, "up"], capture_output=True)
        self.result["t_end"] = now()
        self.result["after"] = {"softnet_drops": softnet_drops(),
                                "links": {i: link_stats(i) for i in ifaces}}
        return self.result


def main(argv: list[str]) -> int:
    if len(argv) != 2 or argv[0] in ("-h", "--help"):
        print(__doc__.strip() + "\n\nsteps:" + STEP_DOC)
        return 0 if argv and argv[0] in ("-h", "--help") else 2
    plan = json.loads(Path(argv[0]).read_text())
    t0 = now()
    import can  # noqa: F401  (the import is the slow part: time it once)
    import radsim.canio  # noqa: F401

    results: dict[str, Any] = {"import_s": now() - t0, "jobs": [], "kernel": os.uname().release,
                               "sysctl": set_sysctls(plan.get("sysctl", {}))}
    cache: dict[str, list[Any]] = {}
    only = os.environ.get("RADREG_E2E_ONLY")
    for spec in plan["jobs"]:
        if only and not re.search(only, spec["name"]):
            continue
        t = now()
        res = Job(spec, cache).run()
        res["wall_s"] = now() - t
        results["jobs"].append(res)
        print(f"guest: {spec['name']}: {res['wall_s']:.1f} s"
              + (" (exception)" if "exception" in res else ""), flush=True)
        Path(argv[1]).write_text(json.dumps(results, indent=1))
    results["wall_s"] = now() - t0
    Path(argv[1]).write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
