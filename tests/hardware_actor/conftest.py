"""Fixtures for the hardware actor tests: the firmware built once per session (host library and AVR)."""

from __future__ import annotations

from pathlib import Path

import pytest

from hardware_actor.firmware.host import build


@pytest.fixture(scope="session")
def firmware_build(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A build folder holding both the host shared library and the AVR firmware."""
    out = tmp_path_factory.mktemp("firmware")
    build(out, "host")
    build(out, "avr")
    return out


@pytest.fixture(scope="session")
def firmware_lib(firmware_build: Path) -> Path:
    """Path of the host-built ``librigcore.so``."""
    return firmware_build / "librigcore.so"
