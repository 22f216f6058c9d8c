"""Fixtures for the hardware actor tests: the firmware built once per session (host library and AVR), a
running emulator with the laptop side attached, and a deadline-bounded wait."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from hardware_actor.emulator.rig import EmulatorConfig, RigEmulator
from hardware_actor.firmware.host import build
from hardware_actor.mocap.udp_source import UdpMocapSource
from hardware_actor.serial_link import SerialLink


@pytest.fixture(scope="session")
def firmware_build(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A build folder holding both the host shared library and the AVR firmware."""
    out = tmp_path_factory.mktemp("firmware")
    build(out, "host")
    build(out, "avr")
    return out


@pytest.fixture(scope="session")
def simavr_harness(firmware_build: Path) -> Path:
    """Path of ``rig_simavr``, the simavr harness, built next to the ``rig_firmware.elf`` it runs."""
    return build(firmware_build, "simavr")


@pytest.fixture(scope="session")
def firmware_lib(firmware_build: Path) -> Path:
    """Path of the host-built ``librigcore.so``."""
    return firmware_build / "librigcore.so"


def _wait_until(cond: Callable[[], object], timeout: float) -> float:
    start = time.monotonic()
    while not cond():
        assert time.monotonic() - start < timeout, "condition not met in time"
        time.sleep(0.001)
    return time.monotonic() - start


@pytest.fixture
def wait_until() -> Callable[[Callable[[], object], float], float]:
    """``wait_until(cond, timeout)``: seconds until ``cond()`` held; fails the test after ``timeout``."""
    return _wait_until


@pytest.fixture
def emulated(firmware_lib: Path) -> Iterator[tuple[RigEmulator, SerialLink, UdpMocapSource]]:
    """A running rig emulator with the laptop's serial link and mocap source attached (mocap flowing)."""
    with UdpMocapSource() as mocap, RigEmulator(EmulatorConfig(mocap.address), firmware_lib) as emu:
        link = SerialLink(emu.arduino.slave_path)
        assert mocap.wait_for(0, timeout=5.0) is not None
        yield emu, link, mocap
        link.close()
