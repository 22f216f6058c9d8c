"""Driver side of the modes: draw the recording id, start a viewer (spawn/serve), say how to open a run."""

from __future__ import annotations

import importlib.util
import json
import shutil
import socket
import subprocess
import sys
import uuid
from pathlib import Path
from urllib.parse import quote

from actors.rerun_log.config import RerunConfig

RRD_SUBDIR = "rerun"
LOOPBACK = "127.0.0.1"


def rerun_executable() -> str:
    """The ``rerun`` CLI next to this Python (the venv's), else the one on ``PATH``."""
    local = Path(sys.executable).with_name("rerun")
    return str(local) if local.exists() else shutil.which("rerun") or "rerun"


def rerun_binary() -> str:
    """The viewer binary itself: a venv's ``rerun`` is a Python script that runs it as a child, which a
    signal to the script leaves running; else :func:`rerun_executable`."""
    spec = importlib.util.find_spec("rerun_cli")
    binary = None if spec is None or spec.origin is None else Path(spec.origin).with_name("rerun")
    return str(binary) if binary is not None and binary.is_file() else rerun_executable()


def spawn_viewer(port: int, bind: str = LOOPBACK) -> None:
    """Start a native viewer whose gRPC server listens on ``bind:port``; returns once it accepts connections.

    ``rr.spawn`` has no bind argument and its ``rerun --port PORT`` listens on 0.0.0.0 (the CLI's default,
    no auth); this is the same launch (``rerun_bindings.spawn``, which ``rr.spawn`` calls) plus ``--bind``.
    If a viewer already listens on ``port`` it is used as it is.
    """
    import rerun_bindings

    rerun_bindings.spawn(
        port=port,
        executable_path=rerun_executable(),
        extra_args=["--bind", bind],
        extra_env=[("RERUN_APP_ONLY", "true")],  # what rr.spawn passes: the viewer skips analytics prompts
    )


def resolve(cfg: RerunConfig, run_dir: Path) -> RerunConfig:
    """The config every process of the run gets: one recording id; spawn/serve become connect.

    ``spawn`` starts a native viewer listening on 127.0.0.1:``grpc_port``; ``serve`` starts a gRPC + web
    viewer server bound to ``address`` (default 127.0.0.1). Both are started here, once, by the driver.
    """
    if cfg.mode == "off":
        return cfg
    update: dict[str, object] = {"recording_id": cfg.recording_id or str(uuid.uuid4())}
    if cfg.mode == "save":
        update["rrd_dir"] = str(Path(run_dir) / RRD_SUBDIR)
    elif cfg.mode == "spawn":
        spawn_viewer(cfg.grpc_port)
        update |= {"mode": "connect", "address": f"{LOOPBACK}:{cfg.grpc_port}"}
    elif cfg.mode == "serve":
        bind = cfg.address or LOOPBACK
        subprocess.Popen(
            [rerun_executable(), "--serve-web", "--bind", bind, "--port", str(cfg.grpc_port),
             "--web-viewer-port", str(cfg.web_port)],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
        )  # fmt: skip
        host = LOOPBACK if bind in ("0.0.0.0", "::") else bind
        update |= {"mode": "connect", "address": f"{host}:{cfg.grpc_port}"}
    elif cfg.address is None:
        raise ValueError("rerun.address: mode 'connect' needs HOST:PORT of a running viewer")
    return cfg.model_copy(update=update)


def how_to_open(requested: RerunConfig, resolved: RerunConfig, run_dir: Path) -> str:
    """One line telling the user where the recording is and how to look at it."""
    if resolved.mode == "off":
        return "rerun: off"
    if requested.mode == "save":
        return f"rerun: recording {resolved.recording_id}; open it with: tether view {run_dir}"
    if requested.mode == "serve":
        host = requested.address or "127.0.0.1"
        return f"rerun: web viewer at {web_url(requested.web_port, requested.grpc_port, host)}"
    return f"rerun: streaming recording {resolved.recording_id} to {resolved.address}"


def _rrd_files(run_dir: Path) -> list[str]:
    files = sorted((Path(run_dir) / RRD_SUBDIR).glob("*.rrd"))
    if not files:
        raise FileNotFoundError(f"no .rrd files in {Path(run_dir) / RRD_SUBDIR}")
    return [str(f) for f in files]


def view_command(run_dir: Path) -> list[str]:
    """The command that opens a finished run's recording (all its .rrd files as one recording)."""
    return [rerun_executable(), *_rrd_files(run_dir)]


def web_url(web_port: int, grpc_port: int, host: str = LOOPBACK) -> str:
    """The page of a web viewer on ``host:web_port`` that reads the gRPC server on ``host:grpc_port``."""
    source = quote(f"rerun+http://{host}:{grpc_port}/proxy", safe="")
    return f"http://{host}:{web_port}/?url={source}"


def web_view_command(run_dir: Path, grpc_port: int, web_port: int) -> list[str]:
    """Serve a run's saved recording (all its .rrd files, as far as they are written) to a browser: a
    gRPC server holding them and rerun's web viewer, both on 127.0.0.1 (reach them through a tunnel)."""
    return [
        rerun_binary(), "--serve-web", "--bind", LOOPBACK, "--port", str(grpc_port),
        "--web-viewer-port", str(web_port), *_rrd_files(run_dir),
    ]  # fmt: skip


def live_web_url(run_dir: Path) -> str | None:
    """The web viewer a live ``--rerun serve`` run in ``run_dir`` serves, if it answers; else None."""
    config = Path(run_dir) / "config.json"
    if not config.is_file():
        return None
    rerun = RerunConfig.model_validate(json.loads(config.read_text()).get("rerun", {}))
    if rerun.mode != "serve":
        return None
    try:
        socket.create_connection((LOOPBACK, rerun.web_port), timeout=0.5).close()
    except OSError:
        return None
    return web_url(rerun.web_port, rerun.grpc_port)


def tunnel_hint(*ports: int) -> str:
    """How to reach ports on 127.0.0.1 of this machine from another one."""
    forwards = " ".join(f"-L {p}:{LOOPBACK}:{p}" for p in ports)
    return f"from another machine: ssh -N {forwards} THIS_HOST, then open the URL there"


def cli_overrides(tokens: list[str]) -> list[str]:
    """``--rerun`` tokens -> ``--set`` overrides: ``save``, ``spawn``, ``off``, ``connect HOST:PORT``
    (or ``connect=HOST:PORT``), ``serve`` / ``serve=BIND``. Raises ``ValueError`` on anything else."""
    mode, _, address = tokens[0].partition("=")
    rest = tokens[1:]
    if rest and not address:
        address, rest = rest[0], rest[1:]
    if rest or mode not in ("save", "spawn", "connect", "serve", "off"):
        raise ValueError(
            f"--rerun {' '.join(tokens)}: expected save|spawn|connect HOST:PORT|serve[=BIND]|off"
        )
    if mode == "connect" and not address:
        raise ValueError("--rerun connect: needs HOST:PORT of the viewer")
    if address and mode not in ("connect", "serve"):
        raise ValueError(f"--rerun {mode}: takes no address")
    return [f"rerun.mode={mode}", *([f"rerun.address={address}"] if address else [])]
