"""Offline replay: solution file written, headless raytraced frames of the rotating cam, GIF."""

import math
import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import vtmodel
from vtmodel import engines, replay
from vtmodel.solution_file import read_solution_file


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("replay")
    results = vtmodel.simulate(engines.get(), engine_speed_rpm=3600.0, revolutions=0.5,
                               solution_file=folder / "solution.sol", output_angle=math.radians(1.0))
    results.save(folder / "run.h5")
    return folder, vtmodel.load_results(folder / "run.h5")


def test_solution_file_is_written_and_loadable(run):
    folder, results = run
    solution = replay.load_solution(results)
    assert (folder / "solution.sol").exists()
    assert solution["nRows"] >= 150
    # one coordinate per chain body, and the driven cam coordinate last; rows follow the run's time
    chain = results.metadata["chain"]
    assert chain["cam_coordinate"] == len(chain["bodies"])
    assert solution["columnsExported"][0] == len(chain["bodies"]) + 1
    assert solution["data"][-1][0] == pytest.approx(results.time[-1], rel=1e-6)


def test_headless_frames_differ_where_the_cam_turns(run):
    folder, results = run
    paths = replay.render_frames(results, folder / "frames", frames=3, size=(320, 240), gif=folder / "replay.gif")
    assert len(paths) == 3 and all(p.exists() for p in paths)
    images = []
    for path in paths:
        with Image.open(path) as image:
            images.append(np.asarray(image.convert("RGB"), dtype=int))
    assert images[0].shape == (240, 320, 3)
    changed = np.any(images[0] != images[2], axis=2)  # base circle up (start) vs nose up (end)
    height = changed.shape[0]
    cam_band = changed[int(0.70 * height):, :]
    assert cam_band.sum() > 100, "the cam region did not change between base circle and nose"
    assert not changed[: int(0.05 * height), : int(0.1 * changed.shape[1])].any()  # background unchanged
    with Image.open(folder / "replay.gif") as gif:
        assert gif.n_frames == 3


def test_replay_command_renders_frames_from_the_results_file(run, capsys):
    folder, _ = run
    assert replay.main([str(folder / "run.h5"), "--frames", str(folder / "cli"), "-n", "2"]) == 0
    assert "2 frames" in capsys.readouterr().out
    assert len(list((folder / "cli").glob("frame_*.png"))) == 2


def test_viewer_needs_a_display(run, monkeypatch):
    _, results = run
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    if os.name == "nt":
        pytest.skip("display detection differs on Windows")
    with pytest.raises(vtmodel.ParameterError, match="display"):
        replay.view(results)


def test_cam_outline_touches_the_follower_face_at_the_contact_offset():
    params = engines.get()
    theta = np.linspace(-math.pi, math.pi, 720, endpoint=False)
    lift, slope, _ = params.cam.law.derivatives(theta)
    for angle in (-0.6, 0.0, 0.4):
        outline = replay.cam_outline(theta, lift, slope, params.cam.base_radius, angle, points=3600)
        s, ds, _ = params.cam.law.derivatives(np.array([angle]))
        top = outline[np.argmax(outline[:, 1])]
        assert top[1] == pytest.approx(params.cam.base_radius + s[0], abs=2e-6)  # highest point = follower face
        assert top[0] == pytest.approx(ds[0], abs=1e-4)  # at the contact offset e = s'


def copy_pair(source, folder):
    folder.mkdir()
    for name in ("run.h5", "solution.sol"):
        (folder / name).write_bytes((source / name).read_bytes())
    return folder


def test_the_run_id_and_checksum_tie_the_pair_together(run):
    folder, results = run
    solution = read_solution_file(folder / "solution.sol")
    assert results.metadata["solution_file"] == "solution.sol"  # a name, looked up beside the results file
    assert solution.run_id == results.metadata["run_id"] and len(solution.run_id) == 32
    assert solution.sha256 == results.metadata["solution_sha256"]
    assert sorted(p.name for p in folder.iterdir() if p.name.startswith(".")) == []  # no temporary left


def test_a_later_run_over_the_solution_file_makes_the_old_pair_refused(run, tmp_path):
    folder = copy_pair(run[0], tmp_path / "pair")
    vtmodel.simulate(engines.get(), engine_speed_rpm=3600.0, revolutions=0.1, solution_file=folder / "solution.sol",
                     output_angle=math.radians(2.0))  # its results never saved: the old run.h5 stays
    with pytest.raises(vtmodel.SolutionFileError, match="mismatched pair"):
        replay.main([str(folder / "run.h5"), "--frames", str(folder / "frames"), "-n", "2"])
    assert not (folder / "frames").exists()  # refused, not rendered with a warning


def test_a_failed_run_leaves_the_previous_solution_file(run, tmp_path):
    folder = copy_pair(run[0], tmp_path / "pair")
    before = (folder / "solution.sol").read_bytes()
    with pytest.raises(vtmodel.SimulationError):
        vtmodel.simulate(engines.get(), engine_speed_rpm=3600.0, revolutions=0.5, max_steps=5,
                         solution_file=folder / "solution.sol")
    assert (folder / "solution.sol").read_bytes() == before
    assert sorted(p.name for p in folder.iterdir()) == ["run.h5", "solution.sol"]
    assert replay.load_solution(vtmodel.load_results(folder / "run.h5"))["nRows"] >= 150


ROOT = Path(__file__).resolve().parents[2]
KILLED_RUN = """
import math, sys
import vtmodel
from vtmodel import engines
params = engines.get()
print("start", flush=True)
vtmodel.simulate(params, engine_speed_rpm=3600.0, revolutions=50, solution_file=sys.argv[1], symbolic_cam=False)
"""


def test_a_killed_run_leaves_the_previous_pair_replayable(run, tmp_path):
    import signal
    import subprocess
    import sys
    import time

    if os.name == "nt":
        pytest.skip("SIGKILL is POSIX")
    folder = copy_pair(run[0], tmp_path / "pair")
    before = (folder / "solution.sol").read_bytes()
    writer = subprocess.Popen([sys.executable, "-c", KILLED_RUN, str(folder / "solution.sol")],
                              stdout=subprocess.PIPE, text=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert writer.stdout.readline().strip() == "start"
    deadline = time.monotonic() + 20.0
    while not list(folder.glob(".solution.*.tmp.sol")) and time.monotonic() < deadline:
        time.sleep(0.02)  # until Exudyn writes its temporary solution file
    time.sleep(0.2)
    writer.send_signal(signal.SIGKILL)
    writer.wait()
    writer.stdout.close()
    assert (folder / "solution.sol").read_bytes() == before
    assert len(list(folder.glob(".solution.*.tmp.sol"))) == 1  # the killed run's partial file, under its own name
    assert replay.load_solution(vtmodel.load_results(folder / "run.h5"))["nRows"] >= 150
