"""Small builders shared by the distributed tests."""

from __future__ import annotations

import ipaddress
import os
import socket
from typing import NamedTuple

import numpy as np

from learner.batch import TransitionBatch


def make_batch(
    n: int,
    *,
    start: int = 0,
    source: str = "sim",
    actor_id: str = "a0",
    obs_dim: int = 3,
    act_dim: int = 2,
    version: int = 1,
) -> TransitionBatch:
    """``n`` transitions whose reward equals a running id ``start .. start + n - 1`` (to track rows)."""
    ids = np.arange(start, start + n, dtype=np.float32)
    return TransitionBatch(
        obs=np.repeat(ids[:, None], obs_dim, 1),
        action=np.zeros((n, act_dim), np.float32),
        reward=ids,
        next_obs=np.repeat(ids[:, None] + 1, obs_dim, 1),
        terminated=np.zeros(n, bool),
        truncated=np.zeros(n, bool),
        discount=np.full(n, 0.99, np.float32),
        source=source,
        actor_id=actor_id,
        policy_version=np.full(n, version, np.int64),
    )


class Listener(NamedTuple):
    """A listening TCP socket and the process that holds it."""

    ip: str
    port: int
    pid: int
    name: str

    def loopback(self) -> bool:
        """127.0.0.0/8, ::1, or ::ffff:127.x (a dual-stack socket bound to an IPv4 loopback address)."""
        addr = ipaddress.ip_address(self.ip)
        if isinstance(addr, ipaddress.IPv6Address) and addr.ipv4_mapped is not None:
            addr = addr.ipv4_mapped
        return addr.is_loopback


def process_tree(root: int) -> set[int]:
    """``root`` and all its descendants (from ``/proc/*/stat``)."""
    children: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(entry))
    tree, todo = set(), [root]
    while todo:
        pid = todo.pop()
        if pid not in tree:
            tree.add(pid)
            todo.extend(children.get(pid, []))
    return tree


def _socket_inodes(pids: set[int]) -> dict[int, int]:
    """Socket inode -> pid, over the open fds of ``pids``."""
    inodes: dict[int, int] = {}
    for pid in pids:
        try:
            fds = os.listdir(f"/proc/{pid}/fd")
        except OSError:
            continue
        for fd in fds:
            try:
                link = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if link.startswith("socket:["):
                inodes[int(link[8:-1])] = pid
    return inodes


def _decode(hex_addr: str, v6: bool) -> tuple[str, int]:
    ip_hex, port_hex = hex_addr.split(":")
    raw = bytes.fromhex(ip_hex)
    if v6:  # four host-order 32-bit words
        raw = b"".join(raw[i : i + 4][::-1] for i in range(0, 16, 4))
        return socket.inet_ntop(socket.AF_INET6, raw), int(port_hex, 16)
    return socket.inet_ntop(socket.AF_INET, raw[::-1]), int(port_hex, 16)


def listening_sockets(pids: set[int], net_dir: str = "/proc/net") -> list[Listener]:
    """The TCP sockets in LISTEN state (``/proc/net/tcp`` and ``tcp6``) held by ``pids``.

    ``net_dir`` is the network namespace to read: ``/proc/net`` is this process's, ``/proc/PID/net`` the
    one ``PID`` lives in."""
    inodes = _socket_inodes(pids)
    found = []
    for table, v6 in (("tcp", False), ("tcp6", True)):
        try:
            with open(f"{net_dir}/{table}") as f:
                rows = f.readlines()[1:]
        except OSError:
            continue
        for row in rows:
            fields = row.split()
            if fields[3] != "0A":  # TCP_LISTEN
                continue
            pid = inodes.get(int(fields[9]))
            if pid is None:
                continue
            try:
                with open(f"/proc/{pid}/comm") as f:
                    name = f.read().strip()
            except OSError:
                name = "?"
            found.append(Listener(*_decode(fields[1], v6), pid, name))
    return found


def held(shard) -> dict[str, tuple[int, int]]:
    """``(rows held, env transitions ever inserted)`` per task of an in-process shard."""
    return {task: (c.size, c.env_inserted) for task, c in shard.counts().items()}
