"""The rig emulator fixtures of the hardware actor tests, with a host-only firmware build (no AVR)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.hardware_actor.conftest import emulated  # noqa: F401  (re-used fixture)


@pytest.fixture(scope="session")
def firmware_lib(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The host-built ``librigcore.so`` (what ``emulated`` runs)."""
    from hardware_actor.firmware.host import build

    out = tmp_path_factory.mktemp("firmware")
    build(out, "host")
    return out / "librigcore.so"
