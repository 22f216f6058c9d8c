"""``tether view RUN_DIR --web`` in a real headless Chromium: the page's viewer holds the run's recording.

The check: rerun's served page keeps its viewer as ``window._handle``, whose ``save_recording()`` returns
the recording the viewer shows, as .rrd bytes. That recording must carry the run's recording id and every
entity path of every process's .rrd file (the viewer draws on one canvas: there is no DOM text to read).
A screenshot, saved to ``tmp_path``, must show the viewer drawn (coloured UI, legends, series), not the
blank page of a canvas that never rendered.
"""

from __future__ import annotations

import base64
import io
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from rerun.chunk import RrdReader

from actors.rerun_log.config import RerunConfig
from tests.rerun.helpers import rollout

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = "/usr/bin/chromium"  # Debian's (deploy/install_system_deps.sh); no `playwright install`
RECORDING = """() => {
  try { var bytes = window._handle.save_recording(); } catch (e) { return null; }  // none loaded yet
  let text = "";
  for (let i = 0; i < bytes.length; i += 8192) text += String.fromCharCode(...bytes.subarray(i, i + 8192));
  return btoa(text);
}"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _entities(path: Path) -> set[str]:
    return {c.entity_path for c in RrdReader(path).stream() if not c.is_static}


def _shown(page, path: Path, want: set[str], timeout_s: float) -> set[str]:
    """The entity paths of the viewer's recording once it holds ``want`` (or at the deadline)."""
    deadline, got = time.monotonic() + timeout_s, set[str]()
    while time.monotonic() < deadline and not want <= got:
        data = page.evaluate(RECORDING)
        if data is not None:
            path.write_bytes(base64.b64decode(data))
            got = _entities(path)
        time.sleep(0.5)
    return got


@pytest.mark.browser
@pytest.mark.timeout(90)
def test_view_web_serves_the_saved_recording_to_a_browser(tmp_path: Path) -> None:
    from playwright.sync_api import sync_playwright

    run_dir = tmp_path / "run"
    cfg = RerunConfig(mode="save", recording_id="web-view-test", rrd_dir=str(run_dir / "rerun"))
    for actor in ("Pendulum-v1-sim-0", "Pendulum-v1-sim-1"):  # two processes' files, one recording
        rollout("Pendulum-v1", actor, cfg, steps=120)
    want = set().union(*(_entities(f) for f in (run_dir / "rerun").glob("*.rrd")))
    assert {e.split("/")[2] for e in want} == {"Pendulum-v1-sim-0", "Pendulum-v1-sim-1"}

    grpc, web = _free_port(), _free_port()
    args = ["view", str(run_dir), "--web", "--port", str(grpc), "--web-port", str(web)]
    proc = subprocess.Popen(
        [sys.executable, "-m", "deploy.cli", *args], stdout=subprocess.PIPE, text=True, cwd=ROOT
    )
    assert proc.stdout is not None
    try:
        first = proc.stdout.readline()
        assert first.startswith(f"web viewer: open http://127.0.0.1:{web}/?url="), first
        url = first.split()[3]
        assert f"-L {web}:127.0.0.1:{web} -L {grpc}:127.0.0.1:{grpc}" in proc.stdout.readline()
        with sync_playwright() as p:
            # as root Chromium needs --no-sandbox; WebGL 2 runs on its SwiftShader software rasteriser
            browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            for _ in range(40):  # the server may take a moment to listen
                try:
                    page.goto(url)
                    break
                except Exception:  # playwright's Error: connection refused until rerun listens
                    time.sleep(0.25)
            page.wait_for_function("() => window._handle !== undefined", timeout=30_000)
            shown = _shown(page, tmp_path / "shown.rrd", want, timeout_s=40)
            time.sleep(1.0)  # a frame drawn after the last data arrived
            png = page.screenshot(path=str(tmp_path / "web-view.png"))
            browser.close()
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    with pytest.raises(ConnectionRefusedError):  # the signal stopped the server itself, no orphan
        socket.create_connection(("127.0.0.1", web), timeout=2).close()
    assert want <= shown, sorted(want - shown)
    (recording,) = RrdReader(tmp_path / "shown.rrd").recordings()
    assert (recording.application_id, recording.recording_id) == ("tether", "web-view-test")
    rgb = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    coloured = int((rgb.max(-1) - rgb.min(-1) > 80).sum())  # a canvas that never drew: 0 (all #0d1011)
    assert coloured > 2000, coloured


def test_view_web_points_at_a_live_serving_run_or_names_what_is_missing(tmp_path: Path, capsys) -> None:
    from deploy.cli import main
    from distributed.config import ExperimentConfig

    with socket.socket() as viewer:  # stands in for the web viewer a `--rerun serve` run started
        viewer.bind(("127.0.0.1", 0))
        viewer.listen()
        web = viewer.getsockname()[1]
        cfg = ExperimentConfig.model_validate(
            {"rerun": {"mode": "serve", "web_port": web, "grpc_port": 9999}}
        )
        (tmp_path / "config.json").write_text(cfg.model_dump_json())
        assert main(["view", str(tmp_path), "--web"]) == 0
    assert capsys.readouterr().out.strip() == (
        f"the run serves its live recording: open http://127.0.0.1:{web}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A9999%2Fproxy"
    )
    assert main(["view", str(tmp_path), "--web"]) == 2  # that viewer is gone, and nothing was saved
    assert f"no .rrd files in {tmp_path / 'rerun'}" in capsys.readouterr().err
