"""The report's episode players in a real browser: a small experiment with all three dogs
recorded (a learned selector, drive-only, the Strömbom dog) is run and reported by the real
``shepherd`` binary, and its ``report.html`` is opened from the file in headless Chromium
(Debian's ``chromium``, which ``.ci/run`` installs, driven by Playwright with that
executable; no browser is downloaded). The test presses play and checks the clock moves,
seeks each player to chosen steps and checks that every lane draws the positions its cell's
``trajectories.mcap`` holds at that step, reads the canvas back at the dog's position, and
checks the page logged no error and fetched nothing. Skipped, saying why, where Chromium or
Playwright is missing.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

#: Push and mode selection at toy size, every evaluation recording its first two main-env
#: scenarios every 10th step.
SPEC = """
experiment = "pytest-player"

[eval_sets.push]
scenarios = 8

[eval_sets.herding]
scenarios = 3

[[stage]]
name = "push-train"
kind = "push-train"
grid = { seeds = 1, conditions = ["curriculum"] }
params = { episodes = 300 }

[[stage]]
name = "push-eval"
kind = "push-eval"
params = { eval_set = "push" }
[[stage.inputs]]
name = "policy"
from = "push-train"
each = true

[[stage]]
name = "mode-train"
kind = "mode-train"
grid = { seeds = 1, conditions = ["curriculum"] }
params = { simplified_episodes = 2, main_episodes = 2 }
[[stage.inputs]]
name = "push_policy"
from = "push-eval"
condition = "curriculum"
rank_by = "evaluation.success"
then_by = "evaluation.length"
top = 1

[[stage]]
name = "mode-eval"
kind = "mode-eval"
params = { eval_set = "herding", record = 2, main = { t_max_decisions = 60 }, simplified = { t_max_decisions = 30 } }
[[stage.inputs]]
name = "policy"
from = "mode-train"
each = true

[[stage]]
name = "selector-eval"
kind = "selector-eval"
grid = { params = { selector = ["drive-only"] } }
params = { eval_set = "herding", record = 2, main = { t_max_decisions = 60 } }
[[stage.inputs]]
name = "push_policy"
from = "push-eval"
condition = "curriculum"
rank_by = "evaluation.success"
then_by = "evaluation.length"
top = 1

[[stage]]
name = "strombom"
kind = "strombom-eval"
grid.params."env.preset" = ["main"]
params = { eval_set = "herding", record = 2 }
"""

#: Chromium's flags on this closed network (no background connections, no sandbox as root).
CHROMIUM_ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]


def chromium() -> str | None:
    given = os.environ.get("SHEPHERD_CHROMIUM")
    return given or shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory, shepherd_bin: Path) -> tuple[Path, Path]:
    """(report.html, the store's experiment directory)."""
    binary = shepherd_bin
    root = tmp_path_factory.mktemp("player")
    spec = root / "pytest-player.toml"
    spec.write_text(SPEC)
    artifacts, out = root / "artifacts", root / "report"
    for command in (
        ["run", str(spec), "--jobs", "2", "--artifacts", str(artifacts)],
        ["report", str(spec), "--artifacts", str(artifacts), "--out", str(out)],
    ):
        done = subprocess.run([str(binary), *command], capture_output=True, text=True,
                              timeout=900)
        assert done.returncode == 0, f"shepherd {command[0]} failed:\n{done.stdout}\n{done.stderr}"
    return out / "report.html", artifacts / "pytest-player"


def recorded(mcap_path: Path) -> dict[int, list[tuple[int, list, list]]]:
    """Per recorded scenario index: (step, sheep [[x, y]…], dog [x, y]) frames, in order."""
    from mcap.reader import make_reader

    with open(mcap_path, "rb") as f:
        reader = make_reader(f)
        index = {}
        for meta in reader.iter_metadata():
            if meta.name == "shepherd.scenario":
                index[int(meta.metadata["scenario"])] = int(meta.metadata["scenario_index"])
    sheep, dog = {}, {}
    with open(mcap_path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(topics=["/sheep", "/dog"]):
            body = json.loads(message.data)
            key = (index[body["scenario"]], body["step"])
            if channel.topic == "/sheep":
                sheep[key] = [[x, y] for x, y in zip(body["x"], body["y"])]
            else:
                dog[key] = [body["position"]["x"], body["position"]["y"]]
    out: dict[int, list] = {}
    for (k, step) in sorted(sheep):
        out.setdefault(k, []).append((step, sheep[(k, step)], dog[(k, step)]))
    return out


def at(frames: list, step: int) -> tuple[int, list, list]:
    """The last frame at or before `step`."""
    return [f for f in frames if f[0] <= step][-1] if step >= frames[0][0] else frames[0]


def test_the_players_play_and_draw_the_recorded_positions(report: tuple[Path, Path]) -> None:
    html, store = report
    text = html.read_text()
    assert text.count('<figure class="player" id=') == 2, "two scenarios recorded by all three"
    executable = chromium()
    if executable is None:
        pytest.skip("no Chromium (Debian's `chromium`; .ci/run installs it with apt-get)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="Playwright is not installed")

    errors: list[str] = []
    requests: list[str] = []
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=executable, args=CHROMIUM_ARGS)
        page = browser.new_page()
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.on("request", lambda r: requests.append(r.url))
        page.goto(html.as_uri())
        ids = page.evaluate("Object.keys(window.shepherdPlayers).sort()")
        assert ids == ["player-0", "player-1"]
        for pid in ids:
            scenario = int(pid.split("-")[1])
            figure = page.locator(f"#{pid}")
            # Play: the clock moves, then pause stops it.
            figure.locator("button.play").click()
            page.wait_for_function(f"window.shepherdPlayers['{pid}'].step > 0", timeout=10_000)
            figure.locator("button.play").click()
            assert page.evaluate(f"window.shepherdPlayers['{pid}'].playing") is False
            last = page.evaluate(f"window.shepherdPlayers['{pid}'].last")
            lanes = page.evaluate(
                f"JSON.parse(document.querySelector('#{pid} script.data').textContent).lanes"
            )
            assert [lane["label"] for lane in lanes] == [
                "learned selector", "drive-only", "Strömbom dog"]
            frames = [recorded(store / lane["cell"] / "trajectories.mcap")[scenario]
                      for lane in lanes]
            for step in sorted({0, 10, last // 3, last // 2 + 5, last}):
                # Seek with the slider, as a reader would.
                figure.locator("input.step").fill(str(step))
                drawn = page.evaluate(f"window.shepherdPlayers['{pid}'].drawn")
                for k, lane_frames in enumerate(frames):
                    want_step, want_sheep, want_dog = at(lane_frames, step)
                    got = drawn[k]
                    assert got["frameStep"] == want_step, (pid, k, step)
                    # The page carries tenths of a field unit.
                    assert got["dog"] == pytest.approx(want_dog, abs=0.05 + 1e-9)
                    assert len(got["sheep"]) == len(want_sheep)
                    for a, b in zip(got["sheep"], want_sheep):
                        assert a == pytest.approx(b, abs=0.05 + 1e-9), (pid, k, step)
                    # Canvas read-back: the dog (drawn last, red) is at its position.
                    pixel = page.evaluate(
                        """([pid, k, x, y]) => {
                            const c = document.querySelectorAll(`#${pid} canvas`)[k];
                            const field = JSON.parse(
                                document.querySelector(`#${pid} script.data`).textContent).field;
                            const m = c.width / field;
                            return Array.from(c.getContext('2d').getImageData(
                                Math.round(x * m), Math.round((field - y) * m), 1, 1).data);
                        }""",
                        [pid, k, *got["dog"]],
                    )
                    assert pixel[:3] == pytest.approx([214, 39, 40], abs=40), (pid, k, pixel)
        browser.close()
    assert errors == [], errors
    assert all(url.startswith("file://") for url in requests), requests
