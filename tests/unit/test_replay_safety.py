"""Solution files and replay: nothing in a data file runs, paths come only from the results file's folder,
mismatched or damaged pairs are refused with a named error.

The solution files here are written by Exudyn itself (a two-mass system, a few ms) in both of its
formats, so the parser is checked against the real format and against Exudyn's own loader.
"""

import json
import math

import numpy as np
import pytest

from contact.errors import ResultsFileError, SolutionFileError, ValveTrainError
from vtmodel import replay
from vtmodel.results import REQUIRED, Results, load_results
from vtmodel.solution_file import RUN_ID_TAG, SolutionTarget, new_run_id, read_solution_file

RUN_ID = "0123456789abcdef0123456789abcdef"


def exudyn_solution(path, binary=True, information=RUN_ID_TAG + RUN_ID):
    """Let Exudyn write a solution file of two free masses (ODE2 coordinates, velocities, accelerations)."""
    import exudyn as exu
    import exudyn.itemInterface as items

    system_container = exu.SystemContainer()
    mbs = system_container.AddSystem()
    for start, speed in ((0.1, 0.0), (0.2, 1.0)):
        node = mbs.AddNode(items.Node1D(referenceCoordinates=[0.0], initialCoordinates=[start],
                                        initialVelocities=[speed]))
        mbs.AddObject(items.ObjectMass1D(nodeNumber=node, mass=1.0))
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.timeIntegration.endTime = 0.01
    settings.timeIntegration.numberOfSteps = 10
    settings.timeIntegration.verboseMode = 0
    settings.solution.file.write = True
    settings.solution.file.binary = binary
    settings.solution.file.name = str(path)
    settings.solution.file.writePeriod = 0.002
    settings.solution.file.information = information
    mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.RK44)
    return path


def test_both_exudyn_formats_parse_like_exudyns_loader(tmp_path):
    from exudyn.utilities import LoadSolutionFile  # the reference; these files are Exudyn's own, not crafted

    binary = read_solution_file(exudyn_solution(tmp_path / "b.sol", binary=True))
    text = read_solution_file(exudyn_solution(tmp_path / "t.sol", binary=False))
    reference = LoadSolutionFile(str(tmp_path / "b.sol"), verbose=False)
    assert np.array_equal(binary.data, reference["data"])  # bit for bit
    assert binary.columns_exported == tuple(reference["columnsExported"]) == (2, 2, 2, 0, 0, 0, 0)
    assert binary.as_exudyn()["nRows"] == reference["nRows"] == 6
    assert binary.as_exudyn()["nColumns"] == reference["nColumns"] == 6
    assert binary.binary and not text.binary
    np.testing.assert_allclose(text.data, binary.data, rtol=1e-5, atol=1e-12)  # text keeps 6 digits
    # the second mass moves at 1 m/s from 0.2 m: coordinate 2 at t = 0.01 s is 0.21 m
    assert binary.data[-1, 0] == pytest.approx(0.01) and binary.data[-1, 2] == pytest.approx(0.21, rel=1e-12)
    assert binary.run_id == text.run_id == RUN_ID


def crafted_text_solution(path, marker):
    """A text solution file whose header line runs Python code when a loader evaluates it."""
    payload = f"__import__('pathlib').Path({str(marker)!r}).write_text('pwned') and [2,0,0,0,0,0,0]"
    path.write_text("#Exudyn solver solution file\n#simulation started=2026\n#columns contain: time, ODE2\n"
                    "#number of system coordinates [nODE2, nODE1, nAlgebraic, nData] = [2,0,0,0]\n"
                    f"#number of written coordinates [nODE2, nVel2, nAcc2, nODE1, nVel1, nAlgebraic, nData] = "
                    f"{payload}\n#total columns exported  (excl. time) = 2\n"
                    f"#solution information = {RUN_ID_TAG}{RUN_ID}\n0,0.1,0.2\n0.1,0.1,0.2\n"
                    "#simulation finished=2026\n")
    return path


def test_the_crafted_payload_is_live_in_exudyns_loader(tmp_path):
    """The crafted file does run code in Exudyn's LoadSolutionFile (so the next test checks a real threat)."""
    from exudyn.utilities import LoadSolutionFile

    marker = tmp_path / "marker"
    crafted = crafted_text_solution(tmp_path / "evil.sol", marker)
    LoadSolutionFile(str(crafted), verbose=False)
    assert marker.read_text() == "pwned"


def results_beside(folder, solution_name, run_id=RUN_ID, sha256=None, n=20):
    """A results file in ``folder`` whose metadata name ``solution_name`` (geometry of a small bucket train)."""
    time = np.linspace(0.0, 0.01, n)
    channels = {name: np.zeros(n) for name in REQUIRED}
    channels["time"] = time
    theta = np.linspace(-math.pi, math.pi, 36, endpoint=False)
    metadata = {"run_id": run_id, "solution_file": solution_name, "solution_sha256": sha256,
                "cam_speed": 100.0, "start_angle": -math.pi,
                "chain": {"bodies": [{"name": "tappet", "mass_referred": 0.05, "scale": 1.0},
                                     {"name": "valve", "mass_referred": 0.04, "scale": 1.0}],
                          "cam_coordinate": None},
                "geometry": {"base_radius": 0.015, "profile_angle": theta.tolist(),
                             "profile_lift": np.zeros(36).tolist(), "profile_slope": np.zeros(36).tolist(),
                             "lash": 1e-4, "lash_location": "valve_tip", "layout": "bucket",
                             "pushrod_arm": None, "valve_arm": None}}
    Results(channels, {name: "m" for name in channels}, [], metadata).save(folder / "run.h5")
    return folder / "run.h5"


def test_a_crafted_solution_file_runs_nothing_on_replay_and_gets_a_named_error(tmp_path):
    marker = tmp_path / "marker"
    crafted = crafted_text_solution(tmp_path / "evil.sol", marker)
    path = results_beside(tmp_path, "evil.sol", sha256=read_solution_file_sha(crafted))
    with pytest.raises(SolutionFileError, match="written-coordinates header"):
        replay.load_solution(load_results(path))
    with pytest.raises(SolutionFileError, match=r"evil\.sol"):
        replay.main([str(path), "--frames", str(tmp_path / "frames"), "-n", "2"])
    assert not marker.exists()
    assert not (tmp_path / "frames").exists()


def read_solution_file_sha(path):
    import hashlib

    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.parametrize("recorded", ["{folder}/elsewhere/sol.sol", "../sol.sol", "..\\..\\sol.sol",
                                      "C:\\runs\\sol.sol"])
def test_the_solution_file_is_looked_up_only_beside_the_results_file(tmp_path, recorded):
    folder = tmp_path / "results"
    (tmp_path / "elsewhere").mkdir()
    folder.mkdir()
    exudyn_solution(tmp_path / "elsewhere" / "sol.sol")
    exudyn_solution(tmp_path / "sol.sol")  # the parent folder: never used
    path = results_beside(folder, recorded.format(folder=tmp_path))
    results = load_results(path)
    assert replay.solution_path(results) == folder / "sol.sol"
    with pytest.raises(SolutionFileError, match="no such solution file"):
        replay.load_solution(results)


@pytest.mark.parametrize("recorded", ["", "..", ".", None, 3])
def test_an_unusable_solution_file_name_is_refused(tmp_path, recorded):
    results = load_results(results_beside(tmp_path, recorded))
    with pytest.raises(SolutionFileError, match="solution file"):
        replay.solution_path(results)


def test_results_in_memory_need_an_explicit_solution_file(tmp_path):
    channels = {name: np.arange(3.0) for name in REQUIRED}
    with pytest.raises(ValveTrainError, match="solution_file="):
        replay.load_solution(Results(channels, {name: "m" for name in channels}, [], {"solution_file": "a.sol"}))


def test_a_pair_from_different_runs_or_a_changed_solution_file_is_refused(tmp_path):
    solution = exudyn_solution(tmp_path / "sol.sol")
    sha256 = read_solution_file_sha(solution)
    good = load_results(results_beside(tmp_path, "sol.sol", sha256=sha256))
    assert replay.load_solution(good)["nRows"] == 6  # the matching pair replays (2 bodies, no cam coordinate)
    other = load_results(results_beside(tmp_path, "sol.sol", run_id=new_run_id(), sha256=sha256))
    with pytest.raises(SolutionFileError, match="mismatched pair"):
        replay.load_solution(other)
    legacy = load_results(results_beside(tmp_path, "sol.sol", run_id=None, sha256=sha256))
    with pytest.raises(SolutionFileError, match="no run id"):
        replay.load_solution(legacy)
    changed = load_results(results_beside(tmp_path, "sol.sol", sha256="0" * 64))
    with pytest.raises(SolutionFileError, match="SHA-256"):
        replay.load_solution(changed)


def test_replay_metadata_of_the_wrong_type_is_a_named_error(tmp_path):
    solution = exudyn_solution(tmp_path / "sol.sol")
    path = results_beside(tmp_path, "sol.sol", sha256=read_solution_file_sha(solution))
    import h5py

    with h5py.File(path, "r") as handle:
        metadata = json.loads(handle.attrs["metadata_json"])
    metadata["chain"]["bodies"][0]["scale"] = "1.0; import os"
    results = Results(load_results(path)._channels, load_results(path).units, [], metadata)
    results.source = path
    with pytest.raises(ResultsFileError, match="scale"):
        replay.load_solution(results)


def test_every_truncation_of_a_binary_solution_file_is_a_named_error(tmp_path):
    content = exudyn_solution(tmp_path / "sol.sol").read_bytes()
    cut = tmp_path / "cut.sol"
    for length in range(0, len(content), 7):
        cut.write_bytes(content[:length])
        end_of_data = content.rfind(b"\xff\xff\xff\xff")
        if length >= end_of_data + 4:  # the trailer after the end-of-data mark is not needed for the data
            assert read_solution_file(cut).rows == 6
            continue
        with pytest.raises(SolutionFileError):
            read_solution_file(cut)


def test_flipped_bytes_in_a_binary_solution_file_never_crash_the_parser(tmp_path):
    content = bytearray(exudyn_solution(tmp_path / "sol.sol").read_bytes())
    rng = np.random.default_rng(7)
    damaged = tmp_path / "damaged.sol"
    outcomes = {"error": 0, "parsed": 0}
    for _ in range(150):
        copy = bytearray(content)
        for position in rng.integers(0, len(copy), size=rng.integers(1, 6)):
            copy[position] ^= int(rng.integers(1, 256))
        damaged.write_bytes(bytes(copy))
        try:
            solution = read_solution_file(damaged)
        except SolutionFileError:
            outcomes["error"] += 1
        else:  # flips in the reals or the header text: parsed, and the SHA-256 tells the replay
            outcomes["parsed"] += 1
            assert solution.sha256 != read_solution_file_sha(tmp_path / "sol.sol")
    assert outcomes["error"] > 0 and outcomes["parsed"] > 0


@pytest.mark.parametrize("text, problem", [
    ("", "empty"),
    ("hello\n", "written-coordinates header"),
    ("\x89\x00binary", "ASCII"),
    ("#number of written coordinates [a] = [1,0,0,0,0,0,0]\n0,1\n", "simulation finished"),
    ("#number of written coordinates [a] = [1,0,0,0,0,0,0]\n0,1,2\n#simulation finished\n", "3 values"),
    ("#number of written coordinates [a] = [1,0,0,0,0,0,0]\n0,nan\n#simulation finished\n", "non-finite"),
    ("#number of written coordinates [a] = [1,0,0,0,0,0,0]\n1,0\n0,0\n#simulation finished\n", "backwards"),
    ("#number of written coordinates [a] = [1,0,0,0,0,0,0]\n0,x\n#simulation finished\n", "not a number"),
    ("#number of written coordinates [a] = [9999999,0,0,0,0,0,0]\n0,1\n#simulation finished\n", "at most"),
    ("EXUBIN\n\x04\x08\x08\x00\x00\x00\x00\x00\x00\xff\xff\xff\x7f", "declares"),
    ("EXUBIN\n\x03\x08\x08\x00\x00\x00\x00\x00\x00", "format bytes"),
])
def test_malformed_solution_files_get_a_named_error(tmp_path, text, problem):
    path = tmp_path / "bad.sol"
    path.write_bytes(text.encode("latin-1"))
    with pytest.raises(SolutionFileError, match=problem) as caught:
        read_solution_file(path)
    assert str(path) in str(caught.value)


def test_a_solution_target_moves_only_a_complete_file_into_place(tmp_path):
    target_path = tmp_path / "run.sol"
    target_path.write_bytes(b"previous")
    target = SolutionTarget(target_path, RUN_ID)
    assert target.temporary.parent == tmp_path and target.temporary.suffix == ".sol"
    exudyn_solution(target.temporary, information=target.information)
    entries = target.commit()
    assert entries["solution_file"] == "run.sol" and entries["solution_sha256"] == read_solution_file_sha(target_path)
    assert read_solution_file(target_path).run_id == RUN_ID and not target.temporary.exists()
    failed = SolutionTarget(target_path, new_run_id())
    failed.temporary.write_bytes(b"EXUBIN half")
    with pytest.raises(SolutionFileError):
        failed.commit()
    failed.discard()
    assert read_solution_file(target_path).run_id == RUN_ID
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.sol"]
