"""Mocap in: the UDP source under fuzzing and the real ROS 1 path (the datagram: test_hw_mocap_wire)."""

from __future__ import annotations

import math
import random
import socket
import time
from pathlib import Path

import msgpack
import pytest

from hardware_actor.mocap.udp_source import UdpMocapSource
from hardware_actor.mocap.wire import MocapFrame, encode
from hardware_actor.ros_bridge.common import load_config
from hardware_actor.ros_bridge.launch import RosCore, free_port
from tests.hardware_actor.manual_clock import ManualClock


def frame(seq: int, stamp: float | None = None) -> MocapFrame:
    """A frame whose values encode its seq, so order and content can both be checked."""
    return MocapFrame(
        seq, 100.0 + 0.01 * seq if stamp is None else stamp, tuple(seq + i / 100 for i in range(19))
    )


def _send_until(source: UdpMocapSource, datagrams: list[bytes], want: int, timeout: float = 10.0) -> None:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    for d in datagrams:
        sock.sendto(d, source.address)
    deadline = time.monotonic() + timeout
    while source.accepted + sum(source.dropped.values()) < want and time.monotonic() < deadline:
        time.sleep(0.005)
    sock.close()


def _invalid_datagrams(rng: random.Random, n: int) -> list[bytes]:
    """Datagrams that are each invalid for a known reason: truncated, trailing junk, never-valid first
    byte, NaN in a random slot, a wrong value count, or oversize."""
    good = encode(frame(0))
    out = []
    for i in range(n):
        kind = i % 6
        if kind == 0:
            out.append(good[: rng.randrange(len(good))])
        elif kind == 1:
            out.append(good + bytes([rng.randrange(256)]))
        elif kind == 2:
            out.append(b"\xc1" + rng.randbytes(rng.randrange(40)))
        elif kind == 3:
            x = [0.0] * 19
            x[rng.randrange(19)] = rng.choice([math.nan, math.inf, -math.inf])
            out.append(msgpack.packb({"v": 1, "seq": i, "t": float(i), "x": x}))
        elif kind == 4:
            out.append(msgpack.packb({"v": 1, "seq": i, "t": float(i), "x": [0.0] * rng.choice([0, 18, 20])}))
        else:
            out.append(rng.randbytes(rng.randrange(513, 1400)))
    return out


def test_udp_source_rejects_100k_fuzzed_datagrams_and_keeps_going() -> None:
    fuzz = _invalid_datagrams(random.Random(2), 100_000)
    with UdpMocapSource() as source:
        # Localhost UDP drops what overflows the socket buffer: send in bursts the reader keeps up with.
        for start in range(0, len(fuzz), 100):
            _send_until(source, fuzz[start : start + 100], want=start + 100)
        assert source.accepted == 0 and sum(source.dropped.values()) == 100_000
        assert set(source.dropped) == {"undecodable", "too_large", "non_finite", "schema"}
        _send_until(source, [encode(frame(5, 200.0)), encode(frame(6, 199.0))], want=100_002)
        assert source.latest().frame.seq == 5 and source.dropped["not_monotonic"] == 1


ROS_TOPICS = ("pose_topic", "twist_topic", "accel_topic")


@pytest.mark.ros
def test_real_roscore_bridge_merges_three_topics_into_ordered_udp_frames(tmp_path: Path) -> None:
    listen, config = free_port(), tmp_path / "bridge.yaml"
    with UdpMocapSource() as source, RosCore(tmp_path / "ros") as ros:
        cfg = load_config(None, udp_port=source.address[1], listen_port=listen)
        config.write_text("\n".join(f"{k}: {v}" for k, v in cfg.items()))
        topics = [cfg[k] for k in ROS_TOPICS]
        ros.node("hardware_actor.ros_bridge.publisher", "--config", str(config))
        ros.node("hardware_actor.ros_bridge.node", "--config", str(config))
        ros.wait_for_topics(publishers=topics, subscribers=topics)
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        seq = 0
        while source.wait_for(0, timeout=0.05) is None:  # subscriber connections come up asynchronously
            assert seq < 400, "no merged frame within 20 s of the topics being registered"
            sock.sendto(encode(frame(seq)), ("127.0.0.1", listen))
            seq += 1
        first = source.latest().frame
        sent = list(range(seq, seq + 50))
        got = []
        for s in sent:
            sock.sendto(encode(frame(s)), ("127.0.0.1", listen))
            r = source.wait_for(first.seq + len(got) + 1, timeout=5.0)
            assert r is not None, f"frame {s} did not come back through ROS"
            got.append(r.frame)
        assert [round(f.values[0]) for f in got] == sent  # in order, none lost at this pace
        for f in got:
            expected = frame(round(f.values[0]))
            assert f.stamp == pytest.approx(expected.stamp, abs=1e-6)
            assert f.values == pytest.approx(expected.values)
        assert [f.seq for f in got] == list(range(first.seq + 1, first.seq + 51))
        assert not source.dropped


def _stream(first_seq: int, n: int, t0: float) -> list[bytes]:
    return [encode(frame(first_seq + i, t0 + 0.01 * i)) for i in range(n)]


def test_one_future_stamped_datagram_is_dropped_and_the_stream_goes_on() -> None:
    with UdpMocapSource() as source:
        _send_until(source, _stream(0, 10, 100.0), want=10)
        _send_until(source, [encode(frame(10, 100.1 + 1000.0))], want=11)  # one datagram from the future
        assert source.dropped["clock_jump"] == 1 and source.latest().frame.seq == 9
        _send_until(source, _stream(11, 5, 100.11), want=16)  # not locked out: the next frames are taken
        assert source.latest().frame.seq == 15 and source.accepted == 15 and source.resyncs == 0


@pytest.mark.parametrize(("step_s", "reason"), [(-5.0, "not_monotonic"), (5.0, "clock_jump")])
def test_a_stepped_clock_is_followed_after_three_consistent_frames(step_s: float, reason: str) -> None:
    with UdpMocapSource() as source:
        _send_until(source, _stream(0, 10, 100.0), want=10)
        _send_until(source, _stream(10, 5, 100.1 + step_s), want=15)  # the Vicon's clock was set
        assert source.dropped[reason] == 2 and source.resyncs == 1  # two held back, the third re-syncs
        assert source.latest().frame.seq == 14 and source.accepted == 13


def test_scattered_outliers_never_resync() -> None:
    with UdpMocapSource() as source:
        good = _stream(0, 20, 100.0)
        bad = [encode(frame(100 + i, 500.0 + i)) for i in range(3)]  # three far-future frames, apart
        mixed = good[:5] + bad[:1] + good[5:10] + bad[1:2] + good[10:15] + bad[2:] + good[15:]
        _send_until(source, mixed, want=23)
        assert source.resyncs == 0 and source.dropped["clock_jump"] == 3 and source.latest().frame.seq == 19


def test_the_clock_offset_is_judged_on_the_sources_clock() -> None:
    """A 5 Hz stream whose stamps advance with the source's rig clock is one stream; one whose stamps
    advance 3 s per rig second (an emulator at 3 x against an actor at 1 x) is 400 ms off its predecessor
    at each frame: dropped, never re-synced. (Judged on the wall, where the frames arrive ms apart, both
    streams would be dropped.)"""
    for rate, accepted in ((1.0, 10), (3.0, 1)):
        clock = ManualClock()
        with UdpMocapSource(clock=clock) as source:
            for i in range(10):
                clock.sleep(0.2)  # the frame arrives at this rig time: the clock waits for the source
                _send_until(source, [encode(frame(i, 500.0 + rate * clock.now()))], want=i + 1)
            assert source.accepted == accepted and source.resyncs == 0
