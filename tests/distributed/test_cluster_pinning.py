"""Two Ray nodes on this machine (``ray.cluster_utils.Cluster``); an actor asking for ``rig: 1`` lands on the
node that offers it. Runs in a child process because a Cluster needs its own Ray driver."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

pytestmark = [pytest.mark.ray, pytest.mark.slow]

SCRIPT = textwrap.dedent(
    """
    import json, ray
    from ray.cluster_utils import Cluster

    store = 100 * 2**20
    cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 1, "object_store_memory": store})
    rig = cluster.add_node(num_cpus=1, resources={"rig": 1}, object_store_memory=store)
    cluster.wait_for_nodes()
    ray.init(address=cluster.address)

    @ray.remote(num_cpus=0, resources={"rig": 1})
    class RigProbe:
        def node(self):
            return ray.get_runtime_context().get_node_id()

    probe = RigProbe.remote()
    node = ray.get(probe.node.remote(), timeout=60)
    second = RigProbe.remote()  # the rig resource is a mutex: a second one stays pending
    ready, _ = ray.wait([second.node.remote()], timeout=2)
    print(json.dumps({"actor_node": node, "rig_node": rig.node_id, "second_scheduled": bool(ready),
                      "nodes": len(ray.nodes())}))
    ray.shutdown()
    cluster.shutdown()
    """
)


def test_actor_is_pinned_to_the_node_with_the_rig_resource(tmp_path):
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=240, cwd=tmp_path
    )
    assert out.returncode == 0, out.stderr[-2000:]
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result["nodes"] == 2
    assert result["actor_node"] == result["rig_node"]
    assert result["second_scheduled"] is False
