"""The README's cluster commands ("Laptop or cluster") across real nodes: a head, a worker and a rig laptop,
each a separate ``ray start`` in its own network namespace, then ``tether train --address HEAD:6379``.

Topology (made and removed by the test; nothing routes out of it):

    ns SWITCH: bridge br0 -- veth -- ns HEAD  10.77.0.1  ray start --head, the driver (tether train)
                          -- veth -- ns WORK  10.77.0.2  ray start --address (sim actors)
                          -- veth -- ns RIG   10.77.0.3  ray start --address --resources='{"rig": 1}'
                          -- veth -- ns ROGUE 10.77.0.4  ray start --address without the cluster's token

Each node has its own HOME (so its own ``~/.ray/auth_token``, copied from the head as the README says) and
``RAY_AUTH_MODE=token``. Beyond the README's flags every ``ray start`` gets ``--temp-dir`` (the nodes share
one file system and /tmp/ray belongs to whatever other Ray runs here), ``--object-store-memory`` (each node
would take 30 % of RAM) and ``--disable-usage-stats``. Each namespace has a default route into the bridge,
as a LAN host has a gateway: Ray picks its node IP by routing towards a public address (no packet is sent),
and the bridge has no uplink, so all traffic stays on the veths.

Teardown kills the processes of each namespace by pid (``ip netns pids``), then deletes the namespaces:
``ray stop`` matches Ray's processes by name machine-wide (one PID namespace), so it would also stop every
other Ray on this machine.

Where namespaces cannot be made (not root, no ``ip``, no netns support), ``[netns]`` skips with the reason
and ``[loopback]`` runs the same nodes on loopback aliases in this network namespace (127.0.0.2 ... .5 with
``--node-ip-address``, a free GCS port; those nodes listen on all of this machine's interfaces, guarded by
the token only); where they can, ``[loopback]`` skips. ``TETHER_NETNS_FALLBACK=1`` forces the fallback.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import pytest

from tests.distributed.helpers import process_tree

pytestmark = [pytest.mark.ray, pytest.mark.slow, pytest.mark.timeout(600)]

ROOT = Path(__file__).resolve().parents[2]
VENV_BIN = Path(sys.executable).parent
ROLES = ("head", "work", "rig", "rogue")
SUBNET = "10.77.0"
README_PORT = 6379
STORE = str(128 * 2**20)
RAY_START = 120  # s per `ray start`
TRAIN_S = 35

# Reads the GCS tables from a driver on the head: alive nodes and, for every actor of the finished run
# (they stay in the table as DEAD, with their address), the IP of the node it ran on. The head runs
# without a dashboard (README: --include-dashboard=false), so ray.util.state is not available.
PLACEMENT = textwrap.dedent(
    """
    import json, sys, ray
    from ray._private import state

    ray.init(address=sys.argv[1], log_to_driver=False)
    ips = {n["NodeID"]: n["NodeManagerAddress"] for n in ray.nodes()}
    actors = [{"class": a["ActorClassName"], "name": a.get("Name"), "state": a["State"],
               "ip": ips.get(a["Address"].get("NodeID"), a["Address"].get("IPAddress"))}
              for a in state.actors().values()]
    print(json.dumps({"alive": sorted(n["NodeManagerAddress"] for n in ray.nodes() if n["Alive"]),
                      "actors": actors}))
    ray.shutdown()
    """
)


def _run(argv: list[str], **kw) -> subprocess.CompletedProcess:
    return subprocess.run(argv, capture_output=True, text=True, check=True, timeout=30, **kw)


def _netns_unavailable() -> str | None:
    """Why this machine cannot make network namespaces with veth pairs and a bridge (None: it can)."""
    if os.environ.get("TETHER_NETNS_FALLBACK") == "1":
        return "TETHER_NETNS_FALLBACK=1"
    if os.geteuid() != 0:
        return "not root (ip netns needs CAP_SYS_ADMIN and CAP_NET_ADMIN)"
    if shutil.which("ip") is None:
        return "no `ip` command (Debian package iproute2)"
    probe = f"tnnprobe{os.getpid()}"
    try:
        _run(["ip", "netns", "add", probe])
        _run(["ip", "-n", probe, "link", "add", "br0", "type", "bridge"])
        _run(["ip", "-n", probe, "link", "add", "p0", "type", "veth", "peer", "name", "p1"])
    except (subprocess.CalledProcessError, subprocess.TimeoutExpired) as e:
        return f"`{' '.join(e.cmd)}` failed: {(e.stderr or '').strip()[:200]}"
    finally:
        subprocess.run(["ip", "netns", "del", probe], capture_output=True)
    return None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _pids_mentioning(text: str) -> set[int]:
    """Processes whose command line holds ``text`` (each node's own --temp-dir)."""
    pids = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/cmdline", "rb") as f:
                    if text.encode() in f.read():
                        pids.add(int(entry))
            except OSError:
                continue
    return pids


def _kill(pids: set[int], grace_s: float = 8.0) -> None:
    """SIGTERM, then SIGKILL what is left after ``grace_s`` (what ``ray stop`` does, for these pids only)."""
    for sig, wait in ((signal.SIGTERM, grace_s), (signal.SIGKILL, 2.0)):
        alive = set()
        for pid in pids:
            try:
                os.kill(pid, sig)
                alive.add(pid)
            except ProcessLookupError:
                pass
        deadline = time.monotonic() + wait
        while alive and time.monotonic() < deadline:
            alive = {p for p in alive if Path(f"/proc/{p}").exists() and not _zombie(p)}
            time.sleep(0.2)
        pids = alive


def _zombie(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] == "Z"
    except OSError:
        return True


class Nodes:
    """Four machines on one box: a netns each on a bridge, or (fallback) loopback aliases."""

    def __init__(self, base: Path, fallback: str | None) -> None:
        self.base, self.fallback = base, fallback
        tag = f"tnn{os.getpid() % 100000}"
        self.ns = {role: f"{tag}-{role}" for role in (*ROLES, "sw")}
        self.veth = {role: (f"{tag}v{i}", f"{tag}b{i}") for i, role in enumerate(ROLES, 1)}
        if fallback is None:
            self.ip = {role: f"{SUBNET}.{i}" for i, role in enumerate(ROLES, 1)}
            self.port = README_PORT
        else:
            self.ip = {role: f"127.0.0.{i + 1}" for i, role in enumerate(ROLES, 1)}
            self.port = _free_port()
        self.made: list[str] = []
        for role in ROLES:
            (base / role / "home").mkdir(parents=True)

    @property
    def head_address(self) -> str:
        return f"{self.ip['head']}:{self.port}"

    def home(self, role: str) -> Path:
        return self.base / role / "home"

    def up(self) -> None:
        if self.fallback is not None:
            return
        sw = self.ns["sw"]
        for name in self.ns.values():
            _run(["ip", "netns", "add", name])
            self.made.append(name)
            _run(["ip", "-n", name, "link", "set", "lo", "up"])
        _run(["ip", "-n", sw, "link", "add", "br0", "type", "bridge"])
        _run(["ip", "-n", sw, "link", "set", "br0", "up"])
        for role in ROLES:
            ns, (veth, port) = self.ns[role], self.veth[role]
            _run(["ip", "link", "add", veth, "netns", ns, "type", "veth", "peer", "name", port, "netns", sw])
            _run(["ip", "-n", sw, "link", "set", port, "master", "br0", "up"])
            _run(["ip", "-n", ns, "addr", "add", f"{self.ip[role]}/24", "dev", veth])
            _run(["ip", "-n", ns, "link", "set", veth, "up"])
            _run(["ip", "-n", ns, "route", "add", "default", "dev", veth])

    def env(self, role: str, home: Path | None = None) -> dict[str, str]:
        """The node's shell: its own HOME, RAY_AUTH_MODE=token (README), this venv first on PATH."""
        env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_")}
        env |= {"HOME": str(home or self.home(role)), "RAY_AUTH_MODE": "token", "RAY_DEDUP_LOGS": "0",
                "PATH": f"{VENV_BIN}{os.pathsep}{os.environ.get('PATH', '')}"}  # fmt: skip
        return env

    def argv(self, role: str, argv: list[str]) -> list[str]:
        return argv if self.fallback is not None else ["ip", "netns", "exec", self.ns[role], *argv]

    def run(self, role: str, argv: list[str], timeout: float, home: Path | None = None, **kw):
        return subprocess.run(
            self.argv(role, argv), capture_output=True, text=True, timeout=timeout, env=self.env(role, home),
            **kw,
        )  # fmt: skip

    def popen(
        self, role: str, argv: list[str], log: Path, home: Path | None = None, **kw
    ) -> subprocess.Popen:
        with open(log, "w") as out:
            return subprocess.Popen(
                self.argv(role, argv), stdout=out, stderr=subprocess.STDOUT, env=self.env(role, home), **kw
            )

    def ray_start(self, role: str, *args: str) -> list[str]:
        """``ray start ARGS`` as the README writes it, plus what four nodes on one box need."""
        extra = [f"--temp-dir={self.base / role / 'ray'}", f"--object-store-memory={STORE}",
                 "--disable-usage-stats"]  # fmt: skip
        if self.fallback is not None:
            extra.append(f"--node-ip-address={self.ip[role]}")
        return ["ray", "start", *args, *extra]

    def down(self) -> None:
        """Kill every process of every node (by pid), then delete the namespaces (and so the veths)."""
        pids: set[int] = set()
        for role in ROLES:
            for pid in _pids_mentioning(str(self.base / role / "ray")):
                pids |= process_tree(pid)
        for name in self.made:
            out = subprocess.run(["ip", "netns", "pids", name], capture_output=True, text=True)
            pids |= {int(p) for p in out.stdout.split()}
        pids.discard(os.getpid())
        _kill(pids)
        for name in reversed(self.made):
            subprocess.run(["ip", "netns", "del", name], capture_output=True)
        self.made.clear()


@pytest.fixture(params=["netns", "loopback"])
def nodes(request):
    """The four nodes: in network namespaces, or on loopback aliases where namespaces cannot be made."""
    missing = _netns_unavailable()
    if request.param == "netns" and missing is not None:
        pytest.skip(
            f"network namespaces cannot be made here ({missing}): [loopback] runs the nodes on aliases"
        )
    if request.param == "loopback" and missing is None:
        pytest.skip("network namespaces work here: [netns] runs the nodes in them")
    # short: Ray's unix sockets live under --temp-dir and a socket path has at most 107 bytes
    base = Path(tempfile.mkdtemp(prefix="tnn", dir="/tmp"))
    net = Nodes(base, missing)
    try:
        net.up()
        yield net
    finally:
        net.down()
        shutil.rmtree(base, ignore_errors=True)


def _check(out: subprocess.CompletedProcess, what: str) -> str:
    text = out.stdout + out.stderr
    assert out.returncode == 0, f"{what} failed ({out.returncode}):\n{text[-4000:]}"
    return text


def test_readme_cluster_across_nodes(nodes: Nodes, tmp_path: Path) -> None:
    t0 = time.monotonic()
    head = nodes.head_address
    # --- the head: a token, then the head node (README) ---------------------------------------------------
    _check(nodes.run("head", ["ray", "get-auth-token", "--generate"], 60), "ray get-auth-token --generate")
    token = nodes.home("head") / ".ray" / "auth_token"
    assert token.stat().st_mode & 0o077 == 0
    _check(
        nodes.run("head", nodes.ray_start("head", "--head", f"--port={nodes.port}", "--num-cpus=2",
                                          "--include-dashboard=false"), RAY_START),
        "ray start --head",
    )  # fmt: skip
    # --- the token goes to the worker and the rig laptop (README: scp ~/.ray/auth_token) -----------------
    for role in ("work", "rig"):
        (nodes.home(role) / ".ray").mkdir(mode=0o700)
        shutil.copy2(token, nodes.home(role) / ".ray" / "auth_token")
    joins = {
        "work": nodes.ray_start("work", f"--address={head}", "--num-cpus=2"),
        "rig": nodes.ray_start("rig", f"--address={head}", """--resources={"rig": 1}""", "--num-cpus=0"),
    }
    started = {r: nodes.popen(r, argv, tmp_path / f"start-{r}.log") for r, argv in joins.items()}
    for role, proc in started.items():
        assert proc.wait(RAY_START) == 0, (tmp_path / f"start-{role}.log").read_text()[-4000:]
    t_nodes = time.monotonic() - t0

    # --- a node without the token is refused; one with another token too (by the head's GCS) ------------
    no_token = nodes.run("rogue", nodes.ray_start("rogue", f"--address={head}", "--num-cpus=1"), RAY_START)
    assert no_token.returncode != 0
    assert "AuthenticationError" in no_token.stderr + no_token.stdout
    assert "no authentication token was found" in no_token.stderr + no_token.stdout
    other = tmp_path / "other-home"
    other.mkdir()
    _check(nodes.run("rogue", ["ray", "get-auth-token", "--generate"], 60, home=other), "another token")
    assert (other / ".ray" / "auth_token").read_text() != token.read_text()
    wrong_token = nodes.popen(
        "rogue",
        nodes.ray_start("rogue", f"--address={head}", "--num-cpus=1"),
        tmp_path / "rogue.log",
        home=other,
    )  # its retries run while the run trains

    # --- the run: the driver on the head, the hardware actor pinned to the rig laptop ---------------------
    run_dir, spool = tmp_path / "run", tmp_path / "rig-spool"
    train = nodes.run(
        "head",
        ["tether", "train", "--config", "mav_sim_real", "--address", head, "--run-dir", str(run_dir),
         "--max-seconds", str(TRAIN_S), "--rerun", "off",
         "--set", "rig.emulate=true", "--set", "rig.max_episode_steps=10", "--set", f"rig.spool_dir={spool}",
         "--set", "actors.num_actors=2", "--set", "actors.envs_per_actor=2", "--set", "replay.min_size=100",
         "--set", "actors.cpus_per_actor=1"],
        TRAIN_S + 240, cwd=ROOT,
    )  # fmt: skip
    (tmp_path / "train.log").write_text(train.stdout + train.stderr)
    _check(train, "tether train --address")
    t_train = time.monotonic() - t0 - t_nodes

    assert wrong_token.wait(RAY_START) != 0
    refused = (tmp_path / "rogue.log").read_text()
    assert "AuthenticationError" in refused and "InvalidAuthToken" in refused, refused[-3000:]

    # --- where everything ran ------------------------------------------------------------------------------
    where = nodes.run("head", [sys.executable, "-c", PLACEMENT, head], 120)
    _check(where, "placement query")
    placed = json.loads(where.stdout.strip().splitlines()[-1])
    ip = nodes.ip
    assert placed["alive"] == sorted([ip["head"], ip["work"], ip["rig"]])  # the rogue never joined
    by_class: dict[str, list[str]] = {}
    for actor in placed["actors"]:
        by_class.setdefault(actor["class"], []).append(actor["ip"])
    assert by_class["RigActor"] == [ip["rig"]], by_class
    assert len(by_class["SimActor"]) == 2 and set(by_class["SimActor"]) <= {ip["head"], ip["work"]}, by_class

    # --- weights and real transitions crossed the nodes ----------------------------------------------------
    rows = [json.loads(line) for line in (run_dir / "metrics.jsonl").read_text().splitlines()]
    last = [r for r in rows if "rig" in r][-1]
    rig, task = last["rig"], last["tasks"]["MAV-StringClimb-v0"]
    assert rig["dead"] is None and rig["error"] is None, rig
    assert rig["sent"] > 0, rig  # spooled batches the rig laptop delivered to replay
    assert rig["version"] > 1, rig  # weights the learner on the head published reached the rig
    assert task["replay_size"]["real"] > 0 and task["sampled"]["real"] > 0, task  # and the learner used them
    assert task["replay_size"]["sim"] > 0, task
    episodes = (spool / "episodes.jsonl").read_text().splitlines()
    assert episodes, "the rig flew no episode"
    print(
        f"cluster test ({'netns' if nodes.fallback is None else 'loopback aliases: ' + nodes.fallback}): "
        f"nodes up {t_nodes:.0f}s, train+refusals {t_train:.0f}s; placement {by_class}; "
        f"rig sent {rig['sent']} version {rig['version']}, replay {task['replay_size']}, "
        f"episodes {len(episodes)}"
    )
