"""Start roscore and the bridge/publisher nodes as subprocesses (from the venv), and wait until ready."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import time
import xmlrpc.client
from pathlib import Path
from typing import Any

REPO_ROOT = Path(__file__).resolve().parents[2]
SYSTEM_PYTHON = "/usr/bin/python3"


def free_port() -> int:
    """A TCP/UDP port on 127.0.0.1 that nothing is bound to right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _stop(proc: subprocess.Popen[bytes], timeout: float = 5.0) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


class RosCore:
    """A private ``roscore`` on a free port; ``env`` points ROS clients at it (logs under ``home``)."""

    def __init__(self, home: Path, port: int | None = None) -> None:
        self.port = port or free_port()
        self.uri = f"http://127.0.0.1:{self.port}/"
        home.mkdir(parents=True, exist_ok=True)
        self.env = {
            **os.environ,
            "ROS_MASTER_URI": self.uri,
            "ROS_IP": "127.0.0.1",
            "ROS_HOME": str(home),
            "ROS_LOG_DIR": str(home / "log"),
            "PYTHONPATH": str(REPO_ROOT),
        }
        self._procs: list[subprocess.Popen[bytes]] = []
        self._home = home

    def start(self, timeout: float = 20.0) -> RosCore:
        """Launch roscore and block until the master answers; raises ``TimeoutError`` otherwise."""
        self._spawn(["roscore", "-p", str(self.port)], "roscore")
        master = xmlrpc.client.ServerProxy(self.uri)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                master.getSystemState("/tether")
                return self
            except OSError:
                time.sleep(0.05)
        self.stop()
        raise TimeoutError(f"roscore on port {self.port} did not come up in {timeout} s")

    def node(self, module: str, *args: str) -> subprocess.Popen[bytes]:
        """Run ``python3 -m module args`` under the system Python against this master."""
        return self._spawn([SYSTEM_PYTHON, "-m", module, *args], module.rsplit(".", 1)[-1])

    def wait_for_topics(self, publishers: list[str], subscribers: list[str], timeout: float = 15.0) -> None:
        """Block until each of ``publishers`` has a publisher and each of ``subscribers`` a subscriber."""
        master = xmlrpc.client.ServerProxy(self.uri)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            state: Any = master.getSystemState("/tether")  # XML-RPC: [code, message, [pubs, subs, srvs]]
            _, _, (pubs, subs, _) = state
            have_pub, have_sub = {t for t, _ in pubs}, {t for t, _ in subs}
            if set(publishers) <= have_pub and set(subscribers) <= have_sub:
                return
            for proc in self._procs:
                if proc.poll() is not None:
                    raise RuntimeError(f"{proc.args!r} exited with {proc.returncode}; logs in {self._home}")
            time.sleep(0.05)
        raise TimeoutError(
            f"topics not up in {timeout} s: publishers {publishers}, subscribers {subscribers}"
        )

    def stop(self) -> None:
        """Stop every node started here, then roscore (SIGINT to each process group, SIGKILL if stuck)."""
        for proc in reversed(self._procs):
            _stop(proc)
        self._procs.clear()

    def __enter__(self) -> RosCore:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def _spawn(self, cmd: list[str], name: str) -> subprocess.Popen[bytes]:
        log = open(self._home / f"{name}.out", "wb")  # the child keeps its own copy of the fd
        proc = subprocess.Popen(
            cmd, cwd=REPO_ROOT, env=self.env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True
        )
        log.close()
        self._procs.append(proc)
        return proc
