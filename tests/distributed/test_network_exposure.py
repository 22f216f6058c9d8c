"""What a run exposes on the network: a local Ray listens on loopback only, a driver never joins a cluster
with token auth off unless told to, and the Rerun viewers the driver starts bind 127.0.0.1."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from tests.distributed.helpers import Listener, listening_sockets, process_tree

pytestmark = pytest.mark.ray

ROOT = Path(__file__).resolve().parents[2]

# A driver that starts Ray the way `tether train` does (start_ray with the project's ClusterConfig
# defaults, the rig resource of an emulated rig), runs a task and an actor so worker processes exist,
# prints what the test needs and waits until the test has looked at its sockets.
LOCAL_DRIVER = textwrap.dedent(
    """
    import json, os, sys
    import ray
    from distributed.cluster import start_ray
    from distributed.config import ClusterConfig

    start_ray(ClusterConfig(num_cpus=1), {"rig": 1.0})

    @ray.remote(num_cpus=0)
    class Probe:
        def pid(self):
            return os.getpid()

    @ray.remote(num_cpus=0)
    def task_pid():
        return os.getpid()

    worker_pids = ray.get([Probe.remote().pid.remote(), task_pid.remote()], timeout=120)
    node = ray._private.worker.global_worker.node
    print(json.dumps({"pid": os.getpid(), "workers": worker_pids, "node_ip": node.node_ip_address,
                      "session": os.path.basename(node.get_session_dir_path())}), flush=True)
    sys.stdin.readline()
    ray.shutdown()
    """
)


def _session_pids(session: str) -> set[int]:
    """Processes whose command line names the Ray session (workers and agents carry it)."""
    pids = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/cmdline", "rb") as f:
                    if session.encode() in f.read():
                        pids.add(int(entry))
            except OSError:
                continue
    return pids


def test_local_ray_listens_on_loopback_only(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT), "RAY_DEDUP_LOGS": "0"}
    env.pop("RAY_ADDRESS", None)
    proc = subprocess.Popen(
        [sys.executable, "-c", LOCAL_DRIVER], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, cwd=tmp_path, env=env,
    )  # fmt: skip
    try:
        line = proc.stdout.readline()
        assert line, proc.communicate(timeout=60)[1][-3000:]
        info = json.loads(line)
        # the driver's process tree, the session's processes, and the workers Ray reports (a worker's
        # title is rewritten to ray::..., so it may be found neither way)
        pids = process_tree(info["pid"]) | _session_pids(info["session"]) | set(info["workers"])
        listeners = listening_sockets(pids)
        proc.stdin.write("\n")
        proc.stdin.flush()
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    names = {s.name for s in listeners}
    assert {"gcs_server", "raylet"} <= names, listeners  # Ray's own servers were seen
    assert any(s.pid in info["workers"] for s in listeners), listeners  # and a core worker's
    exposed = [s for s in listeners if not s.loopback()]
    assert exposed == [], f"listening beyond loopback: {exposed}"
    assert info["node_ip"] == "127.0.0.1"


@pytest.fixture
def auth_env(monkeypatch):
    """Fakes ``ray.init`` (records its kwargs) and restores ``RAY_AUTH_MODE`` and Ray's cached config."""
    from ray._raylet import Config

    from distributed import cluster

    calls: list[dict] = []
    monkeypatch.setattr(cluster.ray, "is_initialized", lambda: False)
    monkeypatch.setattr(cluster.ray, "init", lambda **kw: calls.append(kw))
    before = os.environ.get("RAY_AUTH_MODE")
    yield calls
    if before is None:
        os.environ.pop("RAY_AUTH_MODE", None)
    else:
        os.environ["RAY_AUTH_MODE"] = before
    Config.initialize("")


@pytest.mark.parametrize("address", ["auto", "127.0.0.1:6379"])
def test_joining_by_address_with_auth_disabled_is_refused(auth_env, monkeypatch, address):
    from distributed.cluster import ClusterAuthError, start_ray
    from distributed.config import ClusterConfig

    monkeypatch.setenv("RAY_AUTH_MODE", "disabled")
    with pytest.raises(ClusterAuthError, match="allow_no_auth"):
        start_ray(ClusterConfig(address=address))
    assert auth_env == []  # refused before Ray was asked to connect
    assert isinstance(ClusterAuthError("x"), ValueError)  # what the CLI prints as one line


def test_the_opt_out_joins_without_auth(auth_env, monkeypatch):
    from distributed.cluster import start_ray
    from distributed.config import ClusterConfig

    monkeypatch.setenv("RAY_AUTH_MODE", "disabled")
    start_ray(ClusterConfig(address="127.0.0.1:6379", allow_no_auth=True))
    assert [c["address"] for c in auth_env] == ["127.0.0.1:6379"]
    assert os.environ["RAY_AUTH_MODE"] == "disabled"


def test_joining_by_address_turns_token_mode_on_in_this_process(auth_env, monkeypatch):
    """Ray reads RAY_AUTH_MODE when imported and an explicit HOST:PORT never turns token mode on: setting
    the variable alone would leave this driver without its token."""
    from ray._raylet import AuthenticationMode, get_authentication_mode

    from distributed.cluster import start_ray
    from distributed.config import ClusterConfig

    monkeypatch.delenv("RAY_AUTH_MODE", raising=False)
    start_ray(ClusterConfig(address="127.0.0.1:6379"))
    assert os.environ["RAY_AUTH_MODE"] == "token"
    assert get_authentication_mode() == AuthenticationMode.TOKEN
    assert len(auth_env) == 1


def test_cli_prints_the_refusal_as_one_line(tmp_path):
    address = f"127.0.0.1:{_free_port()}"  # nothing listens there (and nothing leaves this machine)
    env = {**os.environ, "RAY_AUTH_MODE": "disabled"}
    out = subprocess.run(
        [str(Path(sys.executable).with_name("tether")), "train", "--config", "pendulum", "--address", address,
         "--run-dir", str(tmp_path / "run"), "--max-seconds", "1", "--rerun", "off"],
        capture_output=True, text=True, timeout=90, cwd=ROOT, env=env,
    )  # fmt: skip
    assert out.returncode == 2, out.stderr[-3000:]
    last = out.stderr.strip().splitlines()[-1]
    assert last.startswith(f"tether: error: cluster.address={address}: RAY_AUTH_MODE=disabled"), last
    assert "cluster.allow_no_auth=true" in last


# --- rerun viewers ----------------------------------------------------------------------------------------


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_spawned_viewer_binds_loopback(monkeypatch, tmp_path):
    """``rr.spawn`` has no bind argument (its viewer listens on 0.0.0.0); the driver's launch adds one."""
    import rerun_bindings

    from actors.rerun_log.config import RerunConfig
    from actors.rerun_log.viewer import resolve

    calls: list[dict] = []
    monkeypatch.setattr(rerun_bindings, "spawn", lambda **kw: calls.append(kw))
    resolved = resolve(RerunConfig(mode="spawn", grpc_port=19876), tmp_path)
    assert len(calls) == 1
    args = calls[0]["extra_args"]
    assert args[args.index("--bind") + 1] == "127.0.0.1"
    assert calls[0]["port"] == 19876
    assert (resolved.mode, resolved.address) == ("connect", "127.0.0.1:19876")


def _listeners_on(ports: set[int], timeout_s: float) -> list[Listener]:
    """Every process's LISTEN sockets on ``ports``, once all of them are up (or at ``timeout_s``)."""
    deadline = time.monotonic() + timeout_s
    while True:
        pids = {int(p) for p in os.listdir("/proc") if p.isdigit()}
        found = [s for s in listening_sockets(pids) if s.port in ports]
        if {s.port for s in found} == ports or time.monotonic() > deadline:
            return found
        time.sleep(0.2)


def test_served_viewer_binds_loopback(tmp_path):
    from actors.rerun_log.config import RerunConfig
    from actors.rerun_log.viewer import resolve

    grpc_port, web_port = _free_port(), _free_port()
    resolved = resolve(RerunConfig(mode="serve", grpc_port=grpc_port, web_port=web_port), tmp_path)
    try:
        found = _listeners_on({grpc_port, web_port}, 120.0)  # a loaded machine starts it slowly
        assert {s.port for s in found} == {grpc_port, web_port}, found
        assert all(s.loopback() for s in found), found
        assert resolved.address == f"127.0.0.1:{grpc_port}"
    finally:  # the server runs in its own session (start_new_session): end that group
        for pgid in {
            os.getpgid(pid) for pid in _pids_with_args("--serve-web", f"--web-viewer-port\0{web_port}")
        }:
            os.killpg(pgid, signal.SIGTERM)


def _pids_with_args(*parts: str) -> set[int]:
    """Processes whose NUL-separated command line holds every one of ``parts``."""
    pids = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/cmdline") as f:
                    cmd = f.read()
            except OSError:
                continue
            if all(p in cmd for p in parts):
                pids.add(int(entry))
    return pids
