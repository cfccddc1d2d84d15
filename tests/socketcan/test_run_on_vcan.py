#!/usr/bin/env python3
"""Tests of tools/vcan/run-on-vcan (standard library unittest; pytest collects it too).

VM boots are few and batched: one boot checks most of the contract from the
inside (a probe script writes what it sees to a JSON file through the shared
file system), then two boots run at the same time (the CAN FD + python-can
one and the --timeout one), which also shows that concurrent runs do not
collide. Where neither the host nor a VM can provide vcan (e.g. no QEMU), the
run is skipped (exit 77 when run as a script).

    python3 tests/socketcan/test_run_on_vcan.py -v
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import textwrap
import threading
import time
import unittest
from pathlib import Path

REPO = Path(os.environ.get("RADREG_REPO") or Path(__file__).resolve().parents[2])
TOOL = REPO / "tools" / "vcan" / "run-on-vcan"
VENV_PY = REPO / ".venv" / "bin" / "python"
BOOT_S = 120  # generous bound for one boot + small command under emulation


def run_tool(*args: str, env: dict[str, str] | None = None, cwd: str | None = None,
             timeout: float = BOOT_S * 2) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(TOOL), *args], capture_output=True,
                          env=env, cwd=cwd, timeout=timeout, stdin=subprocess.DEVNULL)


def mode() -> str | None:
    r = run_tool("--print-mode", timeout=60)
    return r.stdout.decode().strip() if r.returncode == 0 else None


MODE = mode()

# Runs inside: host python3 (stdlib only). Records what it sees, then writes
# distinct markers on stdout and stderr and exits with a chosen status.
PROBE = textwrap.dedent(r'''
    import json, os, socket, subprocess, sys
    out = {"argv": sys.argv[1:], "cwd": os.getcwd(), "uid": os.getuid(),
           "env": {k: os.environ.get(k) for k in
                   ("RADREG_PROBE_VALUE", "PATH", "HOME", "PYTHONPATH", "VIRTUAL_ENV")}}
    def can_bind(name):
        s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
        try:
            s.bind((name,))
            return True
        finally:
            s.close()
    out["bind"] = {n: can_bind(n) for n in ("vcan0", "vcan1")}
    out["mtu"] = {n: int(open(f"/sys/class/net/{n}/mtu").read()) for n in ("vcan0", "vcan1")}
    out["operstate_up"] = {n: "UP" in subprocess.run(["ip", "link", "show", n],
                           capture_output=True, text=True).stdout for n in ("vcan0", "vcan1")}
    # A frame really crosses vcan0 between two sockets.
    a = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW); a.bind(("vcan0",))
    b = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW); b.bind(("vcan0",))
    b.settimeout(5)
    a.send(bytes([0x23, 0x01, 0, 0, 2, 0, 0, 0]) + bytes([0xAB, 0xCD]) + bytes(6))
    out["frame"] = b.recv(16).hex()
    tmpname = f"/tmp/run-on-vcan-probe-{os.getpid()}"
    with open(tmpname, "w") as f:
        f.write("tmp works")
    out["tmp"] = open(tmpname).read()
    os.unlink(tmpname)
    with open("/dev/shm/probe", "w") as f:
        f.write("shm works")
    out["shm"] = open("/dev/shm/probe").read()
    lo = socket.socket(); lo.bind(("127.0.0.1", 0)); lo.listen(1)
    c = socket.create_connection(lo.getsockname(), timeout=5)
    out["loopback"] = True
    c.close(); lo.close()
    out["netdevs"] = sorted(os.listdir("/sys/class/net"))
    with open(os.environ["RADREG_PROBE_OUT"], "w") as f:
        json.dump(out, f)
    sys.stdout.write("OUT-MARKER\n")
    sys.stderr.write("ERR-MARKER\n")
    sys.exit(int(os.environ["RADREG_PROBE_STATUS"]))
''')

# Runs inside with the project's venv: python-can on vcan0 (the injector's path).
PYCAN = textwrap.dedent(r'''
    import can
    tx = can.Bus(interface="socketcan", channel="vcan0")
    rx = can.Bus(interface="socketcan", channel="vcan0", fd=True)
    tx.send(can.Message(arbitration_id=0x18FF50E5, is_extended_id=True, data=[1, 2, 3, 4]))
    m = rx.recv(5.0)
    assert m is not None, "no frame"
    assert m.arbitration_id == 0x18FF50E5 and m.is_extended_id and bytes(m.data) == b"\x01\x02\x03\x04", m
    tx.shutdown(); rx.shutdown()
    print("PYCAN-OK")
''')


@unittest.skipIf(MODE is None, "run-on-vcan --print-mode: neither host nor VM can provide vcan")
class RunOnVcan(unittest.TestCase):
    tmp: Path

    @classmethod
    def setUpClass(cls) -> None:
        # A temporary directory whose name has a space: the cwd test uses it.
        cls.tmp = Path(tempfile.mkdtemp(prefix="run on vcan test."))

    @classmethod
    def tearDownClass(cls) -> None:
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_probe_inside(self) -> None:
        """Status, stdout/stderr, cwd, env, argv, interfaces, /tmp, /dev/shm, lo."""
        probe = self.tmp / "probe.py"
        probe.write_text(PROBE)
        result = self.tmp / "probe.json"
        workdir = self.tmp / "work dir"
        workdir.mkdir()
        env = dict(os.environ)
        tricky = "two  spaces 'single' \"double\" $HOME `x` \\ back\nnew line"
        env.update(RADREG_PROBE_VALUE=tricky, RADREG_PROBE_OUT=str(result),
                   RADREG_PROBE_STATUS="42", PYTHONPATH="/nonexistent/p y")
        args = ["a b", "", "it's", '"q"', "$PATH", "*", "--", "-v"]
        r = run_tool("--ifaces", "vcan0,vcan1", "--", sys.executable, str(probe), *args,
                     env=env, cwd=str(workdir))
        self.assertEqual(r.returncode, 42, r.stderr.decode(errors="replace"))
        self.assertEqual(r.stdout, b"OUT-MARKER\n")  # nothing else: no console noise
        self.assertIn(b"ERR-MARKER\n", r.stderr)
        self.assertNotIn(b"OUT-MARKER", r.stderr)
        got = json.loads(result.read_text())
        self.assertEqual(got["argv"], args)
        self.assertEqual(got["cwd"], str(workdir))
        self.assertEqual(got["uid"], 0)
        self.assertEqual(got["env"]["RADREG_PROBE_VALUE"], tricky)
        for k in ("PATH", "HOME", "PYTHONPATH", "VIRTUAL_ENV"):
            self.assertEqual(got["env"][k], env.get(k), k)
        self.assertEqual(got["bind"], {"vcan0": True, "vcan1": True})
        self.assertEqual(got["mtu"], {"vcan0": 16, "vcan1": 16})
        self.assertEqual(got["operstate_up"], {"vcan0": True, "vcan1": True})
        # can_frame: id 0x123 little-endian, len 2, data ab cd
        self.assertEqual(got["frame"][:10], "2301000002")
        self.assertEqual(got["frame"][16:20], "abcd")
        self.assertEqual(got["tmp"], "tmp works")
        self.assertEqual(got["shm"], "shm works")
        self.assertTrue(got["loopback"])
        if MODE == "vm":
            # No network device besides loopback and ours.
            self.assertEqual(got["netdevs"], ["lo", "vcan0", "vcan1"])

    def test_fd_python_can_and_timeout_concurrently(self) -> None:
        """--fd sets MTU 72; host path (nested); python-can; --timeout gives 124; runs overlap."""
        results: dict[str, object] = {}

        def timeout_run() -> None:
            t0 = time.monotonic()
            r = run_tool("--timeout", "4", "--", "sh", "-c", "echo started; exec sleep 600")
            results["timeout"] = (r, time.monotonic() - t0)

        th = threading.Thread(target=timeout_run)
        th.start()
        script = self.tmp / "pycan.py"
        script.write_text(PYCAN)
        py = str(VENV_PY) if VENV_PY.exists() else None
        tool = shlex.quote(str(TOOL))
        mtus_sh = self.tmp / "mtus.sh"
        mtus_sh.write_text("for n in $(ls /sys/class/net | grep vcan); do "
                           "printf '%s=%s ' $n $(cat /sys/class/net/$n/mtu); done\n")
        mtus = f"sh {shlex.quote(str(mtus_sh))}"
        nested = 'echo "nested: $(' + mtus + ')"; exit 3'
        inner = "\n".join([
            f"echo \"before: $({mtus})\"",
            # Inside the VM, root with vcan: a nested run takes the host path. It
            # reconfigures vcan0 (FD -> classic), creates vcan5, and undoes both.
            f"echo \"nested-mode: $({tool} --print-mode)\"",
            f"{tool} --ifaces vcan0,vcan5 -- sh -c {shlex.quote(nested)}",
            "echo \"nested-status: $?\"",
            f"echo \"after: $({mtus})\"",
            f"exec {shlex.quote(py)} {shlex.quote(str(script))}" if py else "echo PYCAN-SKIPPED"])
        r = run_tool("--fd", "--ifaces", "vcan0,vcan1", "--", "sh", "-c", inner)
        th.join()
        self.assertEqual(r.returncode, 0, r.stderr.decode(errors="replace"))
        out = r.stdout.decode()
        self.assertIn("before: vcan0=72 vcan1=72 \n", out)
        if MODE == "vm":
            self.assertIn("nested-mode: host\n", out)
            self.assertIn("nested: vcan0=16 vcan1=72 vcan5=16 \n", out)
            self.assertIn("nested-status: 3\n", out)
            self.assertIn("after: vcan0=72 vcan1=72 \n", out)
        if py:
            self.assertIn("PYCAN-OK", out)
        else:
            self.skipTest(f"{VENV_PY} missing (RADREG_NO_APT=1 tools/bootstrap.sh): python-can not checked")
        tr, elapsed = results["timeout"]  # type: ignore[misc]
        self.assertEqual(tr.returncode, 124, tr.stderr.decode(errors="replace"))
        self.assertIn(b"timed out", tr.stderr)
        self.assertLess(elapsed, 4 + 30)


class Options(unittest.TestCase):
    """What needs no vcan at all."""

    def test_help(self) -> None:
        r = run_tool("--help", timeout=30)
        self.assertEqual(r.returncode, 0)
        for opt in (b"--ifaces", b"--fd", b"--mem", b"--cpus", b"--timeout", b"--force-vm",
                    b"--print-mode", b"--prepare", b"-v"):
            self.assertIn(opt, r.stdout)

    def test_usage_errors(self) -> None:
        self.assertEqual(run_tool(timeout=30).returncode, 2)            # no command
        self.assertEqual(run_tool("--", timeout=30).returncode, 2)      # empty command
        self.assertEqual(run_tool("--timeout", "0", "--", "true", timeout=30).returncode, 2)
        r = run_tool("--ifaces", "vcan0,bad/name", "--", "true", timeout=30)
        self.assertEqual(r.returncode, 125)
        self.assertIn(b"bad interface name", r.stderr)
        r = run_tool("--ifaces", "vcan0:xl", "--", "true", timeout=30)
        self.assertEqual(r.returncode, 125)

    def test_print_mode(self) -> None:
        r = run_tool("--print-mode", timeout=30)
        if r.returncode == 0:
            self.assertIn(r.stdout.strip(), (b"host", b"vm"))
        r = run_tool("--print-mode", "--force-vm", timeout=30)
        if shutil.which("qemu-system-x86_64"):
            self.assertEqual(r.stdout.strip(), b"vm")
        else:
            self.assertNotEqual(r.returncode, 0)
            self.assertIn(b"qemu-system-x86_64 not found: apt-get install qemu-system-x86", r.stderr)

    def test_missing_qemu_is_named(self) -> None:
        # A PATH without qemu: the message names the package to install.
        env = dict(os.environ, PATH="/nonexistent")
        r = subprocess.run([sys.executable, str(TOOL), "--force-vm", "--", "true"],
                           capture_output=True, env=env, timeout=60, stdin=subprocess.DEVNULL)
        self.assertEqual(r.returncode, 125)
        self.assertIn(b"qemu-system-x86_64 not found: apt-get install qemu-system-x86", r.stderr)


if __name__ == "__main__":
    result = unittest.main(exit=False).result
    if not result.wasSuccessful():
        sys.exit(1)
    # For ctest (SKIP_RETURN_CODE 77): the vcan part could not run at all.
    sys.exit(77 if MODE is None else 0)
