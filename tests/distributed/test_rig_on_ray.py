"""The rig actor on a real local Ray that offers ``rig: 1``, flying the emulator (real firmware C core, pty
serial, UDP mocap): its transitions reach replay under ``real`` exactly once across a replay-shard restart
and a rig-laptop crash between a store and its ack, and it picks up newer weights between episodes. It
flies at three times real time (``rig.time_scale``), so the emulator and the actor must share the clock.

Runs as a child process: it needs its own ``ray.init`` with the ``rig`` resource (the session's Ray has none).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

pytestmark = [pytest.mark.ray, pytest.mark.firmware]
ROOT = Path(__file__).resolve().parents[2]

SCRIPT = textwrap.dedent(
    """
    import json, sys, time
    from pathlib import Path
    import numpy as np, ray
    from actors.policy import LocalPolicy
    from distributed.config import ExperimentConfig
    from distributed.replay_config import ReplayConfig
    from distributed.rig_actor import RigHandle
    from distributed.rig_config import RigConfig
    from distributed.run import RemoteShard, RemoteWeightStore
    from distributed.weights import publish
    from hardware_actor.spool import SpoolSender, TransitionSpool
    from learner.batch import PolicyWeights

    tmp = Path(sys.argv[1])
    ray.init(address="local", num_cpus=2, resources={"rig": 1}, include_dashboard=False,
             object_store_memory=128 * 2**20, log_to_driver=False, namespace="rig-test")
    rig = RigConfig(emulate=True, max_episode_steps=4, chunk_size=2, spool_dir=str(tmp / "spool"),
                    call_timeout_s=2.0, weights_timeout_s=1.0, time_scale=3.0)  # emulator and actor both
    cfg = ExperimentConfig(env={"id": "tether/MAV-StringClimb-v0"}, agent={"actor_hidden": [16]}, rig=rig)
    task = cfg.all_tasks()[0].task_name
    replay = ReplayConfig(capacity=1000, min_size=1, persist_interval_s=0.1)
    shard = RemoteShard.options(num_cpus=0, max_restarts=-1, max_task_retries=0).remote(
        {task: (23, 4)}, replay, persist_dir=str(tmp / "replay"))
    store = RemoteWeightStore.options(num_cpus=0).remote()
    net = LocalPolicy(23, 4, (16,)).net.state_dict()
    weights = lambda v: PolicyWeights(v, {k: x.numpy().copy() for k, x in net.items()})
    publish(store, task, weights(1), timeout_s=30)

    def wait(cond, timeout, what):
        deadline = time.monotonic() + timeout
        while not cond():
            assert time.monotonic() < deadline, f"timed out waiting for {what}: {handle.poll()}"
            time.sleep(0.05)

    handle = RigHandle(cfg, shard, store)
    wait(lambda: handle.poll().get("episodes", 0) >= 1, 60, "the first episode")
    first = handle.poll()
    publish(store, task, weights(2), timeout_s=30)
    pid = ray.get(shard.__ray_call__.remote(lambda s: __import__("os").getpid()), timeout=30)
    ray.kill(shard, no_restart=False)  # the replay restarts while the rig keeps flying and spooling
    wait(lambda: handle.poll().get("episodes", 0) >= first["episodes"] + 2, 60, "two more episodes")
    final = handle.stop(20.0)
    new_pid = ray.get(shard.__ray_call__.remote(lambda s: __import__("os").getpid()), timeout=30)

    spool = TransitionSpool(tmp / "spool", "rig0")
    assert not spool.pending()  # drained: every record acknowledged
    records = list(spool.records())
    spooled = [r.batch for r in records]
    # the laptop crashed after the replay stored the newest half but before their acks reached disk
    resend = [r.key for r in records[len(records) // 2:]]
    kept = [r.key for r in records if r.key not in resend]
    spool.close()
    (tmp / "spool" / "acks.log").write_text("".join(f"{k}\\n" for k in kept))
    spool = TransitionSpool(tmp / "spool", "rig0")
    send = lambda rec: ray.get(shard.insert.remote(task, rec.batch, key=rec.key), timeout=10)
    sender = SpoolSender(spool, send, retry_s=0.1)
    resent_ok = sender.drain(timeout=30)
    sender.close()
    stats = ray.get(shard.stats.remote(), timeout=30)[task]
    ring = ray.get(shard.__ray_call__.remote(lambda s: s.tables[task].rings["real"].data), timeout=30)
    n = stats["size"]["real"]
    print(json.dumps({
        "first_version": first["version"], "first_episode_version": first["last_episode"]["policy_version"],
        "final": final, "restarted": new_pid != pid, "resent": len(resend), "resent_ok": resent_ok,
        "real_rows": n, "sim_rows": stats["size"]["sim"], "duplicates": stats["duplicates"],
        "spooled_rows": sum(len(b) for b in spooled),
        "rewards_match": sorted(np.concatenate([b.reward for b in spooled]).tolist())
                         == sorted(ring["reward"][:n].tolist()),
        "versions": sorted(set(ring["policy_version"][:n].tolist())),
        "episode_log": [json.loads(x) for x in (tmp / "spool" / "episodes.jsonl").read_text().splitlines()],
    }))
    ray.shutdown()
    """
)


def test_rig_actor_flies_the_emulator_into_replay_exactly_once(tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "RAY_DEDUP_LOGS": "0"}
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(tmp_path)], capture_output=True, text=True, timeout=150, cwd=ROOT,
        env=env,
    )  # fmt: skip
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-4000:]
    r = json.loads(out.stdout.strip().splitlines()[-1])
    assert r["first_version"] >= 1 and r["first_episode_version"] == 1  # weights pulled before flying
    final = r["final"]
    assert final["episodes"] >= 3 and final["error"] is None and final["drained"] is True
    assert final["version"] == 2 and 2 in r["versions"]  # v2 picked up between episodes, and flown
    assert r["restarted"] and r["sim_rows"] == 0
    assert r["resent"] >= 1 and r["resent_ok"]
    assert r["real_rows"] == r["spooled_rows"] == final["steps"]  # every real step, exactly once
    assert r["duplicates"] >= r["resent"] and r["rewards_match"]
    episodes = r["episode_log"]  # one line per episode, on the rig machine, as the status counted them
    assert [e["episode"] for e in episodes] == list(range(1, final["episodes"] + 1))
    assert episodes[-1]["real_steps"] == sum(e["steps"] for e in episodes) == final["steps"]
    assert {"reward", "policy_version", "safety"} <= set(episodes[-1])
