"""load_scenario, ResolvedScenario and Oracle."""
import json

import numpy as np
import pytest

import monofrontier as mf
from conftest import FRAMES, SCENARIO, cli_error, source


def read_poses(path):
    """timestamp tx ty tz qx qy qz qw lines (groundtruth.txt, odometry.txt)."""
    rows = [l.split() for l in path.read_text().splitlines() if l and not l.startswith("#")]
    return np.array(rows, dtype=np.float64)


def test_load_scenario():
    s = mf.load_scenario(SCENARIO)
    assert s.name == "corridor_30deg_2m"
    assert s.world.endswith("corridor_t.yaml")
    assert (s.fps, s.seed, s.sensor, s.frontier_type) == (30.0, 1, "kinect_v1", "corridor")
    assert s.camera.width == 640 and abs(s.mount.height - 0.30) < 1e-12
    assert repr(s) == "Scenario('corridor_30deg_2m')"


def test_resolve_arrays(resolved):
    n = len(resolved)
    assert n > 30
    assert resolved.timestamps.shape == (n,)
    assert resolved.poses.shape == (n, 3) and resolved.odometry.shape == (n, 3)
    assert np.allclose(np.diff(resolved.timestamps), 1.0 / 30.0)
    assert resolved.timestamps[0] == 0.0
    # Odometry starts at the true pose and drifts away from it.
    assert np.array_equal(resolved.odometry[0], resolved.poses[0])
    assert 0 < np.abs(resolved.odometry[-1] - resolved.poses[-1])[:2].max() < 0.2
    assert resolved.target_edge is not None
    assert abs(resolved.approach_angle_deg - 30.0) < 1.0
    assert abs(resolved.initial_distance_m - 2.0) < 0.05
    assert resolved.stop_reason == "stop_distance"
    assert resolved.world.name == "corridor_t"
    assert 2.2 <= resolved.world.parameters["corridor_width"] <= 2.4
    assert resolved.scenario.name == resolved.name == "corridor_30deg_2m"


def test_resolve_is_what_a_run_records(resolved, dataset):
    """poses and odometry as `monofrontier dataset` writes them (camera frame)."""
    truth = read_poses(dataset / "groundtruth.txt")
    odometry = read_poses(dataset / "odometry.txt")
    assert len(truth) == len(odometry) == FRAMES
    for i in range(FRAMES):
        assert abs(truth[i, 0] - resolved.timestamps[i]) < 1e-5
        t = mf.world_from_camera(resolved.poses[i], resolved.mount)[:3, 3]
        o = mf.world_from_camera(resolved.odometry[i], resolved.mount)[:3, 3]
        assert np.allclose(truth[i, 1:4], t, atol=1e-5)
        assert np.allclose(odometry[i, 1:4], o, atol=1e-5)


def test_scenario_errors_are_the_cli_messages(tmp_path):
    missing = str(tmp_path / "none.yaml")
    with pytest.raises(mf.Error) as e:
        mf.load_scenario(missing)
    assert str(e.value) == "cannot read " + missing + ": No such file or directory"

    bad = tmp_path / "bad.yaml"
    bad.write_text(open(SCENARIO).read().replace("fps: 30", "fps: -30").replace(
        "../worlds/", source("worlds") + "/"))
    with pytest.raises(mf.Error) as e:
        mf.load_scenario(str(bad))
    assert str(e.value) == str(bad) + ":13:6: fps: must be > 0, got -30"
    assert str(e.value) == cli_error("oracle", str(bad), "--out", str(tmp_path / "o.png"))

    blocked = tmp_path / "blocked.yaml"
    blocked.write_text(open(SCENARIO).read().replace("distance: 2.0", "distance: 40.0").replace(
        "../worlds/", source("worlds") + "/"))
    s = mf.load_scenario(str(blocked))
    with pytest.raises(mf.Error) as e:
        s.resolve()
    assert str(e.value) == cli_error("oracle", str(blocked), "--out", str(tmp_path / "o.png"))
    assert str(e.value).startswith(str(blocked) + ":23:1: trajectory: frame 0 leaves the building")


def test_oracle_matches_the_dataset_edges(resolved, dataset):
    oracle = mf.Oracle(resolved.world, camera=resolved.camera, mount=resolved.mount)
    lines = (dataset / "edges.jsonl").read_text().splitlines()
    assert len(lines) == FRAMES
    for i in range(FRAMES):
        truth = oracle.observe(resolved.poses[i])
        assert truth["frame"] == i
        recorded = json.loads(lines[i])["edges"]
        assert [e["id"] for e in truth["edges"]] == [e["id"] for e in recorded]
        assert [("frontier" if e["frontier"] else "non_frontier") for e in truth["edges"]] == \
            [e["label"] for e in recorded]
        for mine, theirs in zip(truth["edges"], recorded):
            assert mine["kind"] == theirs["kind"] and mine["owner"] == theirs["owner"]
    assert any(e["frontier"] for e in truth["edges"])
    assert oracle.frames_observed == FRAMES
    assert int((oracle.known == 255).sum()) == truth["known_cells"]
    assert int((oracle.frontier_mask == 255).sum()) == truth["frontier_cells"] > 0
    assert oracle.occupancy.shape == oracle.known.shape == oracle.traversable.shape
    assert oracle.cell_m == 0.05 and len(oracle.grid_origin) == 2
    ids = {e["id"] for e in oracle.candidate_edges}
    assert resolved.target_edge in ids
    edge = truth["edges"][0]
    assert set(edge) == {"id", "kind", "owner", "base", "frontier", "frontier_v1", "frontier_v2",
                         "silhouette", "distance_m", "image_bottom", "image_top"}
    oracle.reset()
    assert oracle.frames_observed == 0
    assert oracle.observe(resolved.poses[0])["frame"] == 0


def test_oracle_errors(resolved):
    with pytest.raises(mf.Error) as e:
        mf.Oracle(resolved.world, cell_m=0.0)
    assert str(e.value) == "oracle.cell_m: must be > 0 metres, got 0"
    with pytest.raises(mf.Error) as e:
        mf.Oracle(resolved.world, label_version=3)
    assert str(e.value) == "oracle.label_version: must be 1 or 2, got 3"
    oracle = mf.Oracle(resolved.world)
    with pytest.raises(mf.Error) as e:
        oracle.observe(np.eye(4))
    assert str(e.value) == "pose: expected (x, y, yaw_deg), got shape (4, 4)"
