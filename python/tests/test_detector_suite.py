"""Detector and run_suite."""
import json
import os

import numpy as np
import pytest

import monofrontier as mf
from conftest import FRAMES, SCENARIO, cli_error, counted_during, source


@pytest.fixture(scope="module")
def frames(resolved):
    """The scenario's first frames rendered as a run renders them (ideal sensor)."""
    r = mf.Renderer(resolved.world, camera=resolved.camera, mount=resolved.mount,
                    seed=resolved.texture_seed)
    return [r.render(resolved.poses[i]) for i in range(FRAMES)]


def run_detector(resolved, images, **kwargs):
    d = mf.Detector(camera=resolved.camera, mount=resolved.mount, **kwargs)
    outputs = [d.process(images[i], resolved.odometry[i], float(resolved.timestamps[i]))
               for i in range(len(images))]
    return d, outputs


def test_frames_are_the_runs_frames(frames, dataset):
    """Renderer(world, camera, mount, seed=texture_seed) at the true poses
    renders what a run renders (`monofrontier dataset`, ideal sensor)."""
    import cv2
    names = [l.split()[1] for l in (dataset / "rgb.txt").read_text().splitlines()
             if l and not l.startswith("#")]
    assert len(names) == FRAMES
    for i in (0, FRAMES - 1):
        bgr = cv2.imread(str(dataset / names[i]), cv2.IMREAD_UNCHANGED)
        assert np.array_equal(frames[i]["rgb"][..., ::-1], bgr), i


def test_detector_streams_tracks(resolved, frames):
    d, outputs = run_detector(resolved, [f["rgb"] for f in frames])
    assert [o["frame"] for o in outputs] == list(range(FRAMES))
    assert d.frames == FRAMES
    live = outputs[-1]["tracks"]
    assert len(live) > 0
    for t in live:
        assert t["frame"] == FRAMES - 1
        assert 0.0 <= t["p"] <= 1.0
        assert len(t["line"]) == 2 and t["line"][0][1] >= t["line"][1][1]
        assert t["label"] in ("frontier", "non_frontier")
    tracks = d.finish()
    assert len(tracks) > 0
    ended = [t for o in outputs for t in o["ended"]]
    assert tracks[:len(ended)] == ended
    for t in tracks:
        assert set(t) >= {"track", "frames", "p_filtered", "p_smoothed"}
        assert len(t["frames"]) == len(t["p_filtered"]) == len(t["p_smoothed"]) >= 3
        assert t["frames"] == sorted(t["frames"])
    assert d.finish() == tracks  # finish() again: the same tracks
    with pytest.raises(mf.Error) as e:
        d.process(frames[0]["rgb"], resolved.odometry[0], 10.0)
    assert str(e.value) == "Detector.process: finish() was called; make a new Detector"


def test_detector_inputs_are_equivalent(resolved, frames):
    """The zero-copy RGB view, a contiguous RGB copy and 4x4 camera poses agree."""
    n = 6
    _, a = run_detector(resolved, [f["rgb"] for f in frames[:n]])
    _, b = run_detector(resolved, [np.ascontiguousarray(f["rgb"]) for f in frames[:n]])
    assert a == b
    d = mf.Detector(camera=resolved.camera, mount=resolved.mount)
    c = [d.process(frames[i]["rgb"], mf.world_from_camera(resolved.odometry[i], resolved.mount),
                   float(resolved.timestamps[i])) for i in range(n)]
    assert c == a
    # The channel order matters: BGR given as RGB is another image.
    _, swapped = run_detector(resolved, [np.ascontiguousarray(f["rgb"][..., ::-1])
                                         for f in frames[:n]])
    assert swapped != a


def test_detector_releases_the_gil(resolved, frames):
    d = mf.Detector(camera=resolved.camera, mount=resolved.mount)
    i = iter(range(FRAMES))

    def step():
        k = next(i)
        d.process(frames[k]["rgb"], resolved.odometry[k], float(resolved.timestamps[k]))

    assert counted_during(step, repeats=4) > 50


def test_detector_errors(resolved, frames, tmp_path):
    missing = str(tmp_path / "model.yaml")
    with pytest.raises(mf.Error) as e:
        mf.Detector(model=missing)
    assert str(e.value) == "cannot read " + missing + ": No such file or directory"
    with pytest.raises(mf.Error) as e:
        mf.Detector(flow="sift")
    assert str(e.value) == ("unknown flow method 'sift'; expected one of: dis, deepflow, "
                            "dualtvl1, farneback")
    d = mf.Detector(model=source("detector", "models", "default.yaml"))
    with pytest.raises(mf.Error) as e:
        d.process(frames[0]["depth"], resolved.odometry[0], 0.0)
    assert str(e.value) == ("image: expected a uint8 NumPy array (H, W, 3) RGB or (H, W) grey, "
                            "got float32 (480, 640)")
    with pytest.raises(mf.Error) as e:
        d.process([[0]], resolved.odometry[0], 0.0)
    assert str(e.value) == ("image: expected a uint8 NumPy array (H, W, 3) RGB or (H, W) grey, "
                            "got list")
    with pytest.raises(mf.Error) as e:
        d.process(np.zeros((240, 320, 3), np.uint8), resolved.odometry[0], 0.0)
    assert str(e.value) == "detector: image is 320x240, the calibration says 640x480"
    with pytest.raises(mf.Error) as e:
        d.process(frames[0]["rgb"], (0.0, 0.0), 0.0)
    assert str(e.value) == ("camera_pose: expected (x, y, yaw_deg) or a 4x4 world_from_camera, "
                            "got shape (2,)")
    d.process(frames[0]["rgb"], resolved.odometry[0], 0.5)
    with pytest.raises(mf.Error) as e:
        d.process(frames[1]["rgb"], resolved.odometry[1], 0.1)
    assert str(e.value) == ("detector: timestamp 0.100000 is not after the previous frame's "
                            "0.500000")


def test_run_suite_returns_results_json(tmp_path):
    out = tmp_path / "suite"
    results = mf.run_suite(SCENARIO, methods=["crf"], jobs=1, out=str(out), max_frames=FRAMES,
                           overlays=0, reports=False)
    with open(out / "results.json") as f:
        assert results == json.load(f)
    assert results["methods_requested"] == ["crf"]
    assert results["max_frames"] == FRAMES
    assert [(m["name"], m["mode"]) for m in results["methods"]] == [("crf", "filtering"),
                                                                    ("crf", "smoothing")]
    assert [(r["name"], r["frames"]) for r in results["runs"]] == [("corridor_30deg_2m", FRAMES)]
    assert (out / "runs" / "corridor_30deg_2m" / "run.json").exists()


def test_run_suite_of_a_suite_with_workers(tmp_path):
    out = tmp_path / "ci"
    run = "ci/corridor_a0_d2_s2000"
    results = mf.run_suite(source("scenarios", "ci.yaml"), methods=["crf"], jobs=2,
                           out=str(out), runs=[run], max_frames=6, overlays=0, reports=False)
    with open(out / "results.json") as f:
        assert results == json.load(f)
    assert results["suite"] == "ci"
    assert [(r["name"], r["frames"]) for r in results["runs"]] == [(run, 6)]
    assert (out / "runs" / "ci" / "corridor_a0_d2_s2000" / "run.json").exists()


def test_run_suite_errors_are_the_cli_messages(tmp_path):
    out = str(tmp_path / "x")
    with pytest.raises(mf.Error) as e:
        mf.run_suite(SCENARIO, methods=["nope"], out=out)
    assert str(e.value).startswith('--methods: unknown method "nope" (known: ')
    assert str(e.value) == cli_error("suite", SCENARIO, "--methods", "nope", "--out", out)
    with pytest.raises(mf.Error) as e:
        mf.run_suite(SCENARIO, jobs=0, out=out)
    assert str(e.value) == "--jobs: must be within 1..64, got 0"
    missing = str(tmp_path / "none.yaml")
    with pytest.raises(mf.Error) as e:
        mf.run_suite(missing, out=out)
    assert str(e.value) == "cannot read " + missing + ": No such file or directory"
    with pytest.raises(mf.Error) as e:
        mf.run_suite(SCENARIO, out=out, gl="vulkan")
    assert str(e.value) == "--gl: must be one of: osmesa, egl; got 'vulkan'"
