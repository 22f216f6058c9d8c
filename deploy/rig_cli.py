"""``tether rig ...``: commands for the rig laptop (emulator, e-stop, demonstrations)."""

from __future__ import annotations

import argparse
from typing import Any


def add_rig_commands(sub: Any) -> None:
    """Register the ``rig`` subcommand and its actions on the ``tether`` parser."""
    rig = sub.add_parser("rig", help="the real rig: emulator, e-stop, demonstrations")
    actions = rig.add_subparsers(dest="rig_command", required=True)
    del actions  # each action is added below as it is built
    rig.set_defaults(func=_no_action)


def _no_action(args: argparse.Namespace) -> int:
    raise SystemExit("tether rig: choose an action (see --help)")
