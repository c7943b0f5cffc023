"""Offline replay: solution file written, headless raytraced frames of the rotating cam, GIF."""

import math
import os

import numpy as np
import pytest
from PIL import Image

import vtmodel
from vtmodel import engines, replay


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
