"""load_world, Renderer, world_from_camera, Camera and Mount."""
import math
import threading

import cv2
import numpy as np
import pytest

import monofrontier as mf
from conftest import cli, cli_error, counted_during, source

CORRIDOR = source("worlds", "corridor_t.yaml")
POSE = (1.0, 0.2, 10.0)


@pytest.fixture(scope="module")
def world():
    return mf.load_world(CORRIDOR)


@pytest.fixture(scope="module")
def renderer(world):
    return mf.Renderer(world)


def test_load_world(world):
    assert world.name == "corridor_t"
    assert len(world.start) == 3
    assert "corridor_width" in world.parameters
    wide = mf.load_world(CORRIDOR, set={"corridor_width": 2.3})
    assert wide.parameters["corridor_width"] == 2.3
    assert repr(world) == "World('corridor_t')"
    assert mf.CLASS_NAMES[1] == "floor" and len(mf.CLASS_NAMES) == 10


def test_load_world_errors_are_the_cli_messages(tmp_path):
    missing = str(tmp_path / "missing.yaml")
    with pytest.raises(mf.Error) as e:
        mf.load_world(missing)
    assert str(e.value) == "cannot read " + missing + ": No such file or directory"
    assert str(e.value) == cli_error("render", missing, "--out", str(tmp_path / "r"))

    with pytest.raises(mf.Error) as e:
        mf.load_world(CORRIDOR, set={"corridor_width": 99})
    assert str(e.value) == cli_error("render", CORRIDOR, "--set", "corridor_width=99",
                                     "--out", str(tmp_path / "r"))
    assert str(e.value) == (CORRIDOR + ":9:3: parameter override 'corridor_width': must be in "
                            "[1.8, 2.4], got 99")

    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nwalls: 3\n")
    with pytest.raises(mf.Error) as e:
        mf.load_world(str(bad))
    assert str(e.value) == str(bad) + ":2:8: walls: must be a list, got '3'"


def test_render_arrays(renderer):
    frame = renderer.render(POSE)
    assert sorted(frame) == ["class", "depth", "instance", "rgb"]
    assert frame["rgb"].shape == (480, 640, 3) and frame["rgb"].dtype == np.uint8
    assert frame["depth"].shape == (480, 640) and frame["depth"].dtype == np.float32
    assert frame["class"].shape == (480, 640) and frame["class"].dtype == np.uint8
    assert frame["instance"].shape == (480, 640) and frame["instance"].dtype == np.uint16
    # Floor depth of a level camera 0.30 m above the floor: z = fy h / (v - cy).
    v = 470
    floor = frame["class"][v] == 1
    assert floor.sum() > 100
    expected = 525.0 * 0.30 / (v - 239.5)
    assert np.allclose(frame["depth"][v][floor], expected, rtol=0.01)
    ids = {i["id"] for i in renderer.instances}
    assert set(np.unique(frame["instance"])) - {0} <= ids


def test_render_shares_one_buffer_without_copies(renderer):
    frame = renderer.render(POSE)
    owner = frame["depth"].base
    assert owner is not None
    assert all(frame[k].base is owner for k in ("rgb", "class", "instance"))
    # RGB is a view of the renderer's BGR pixels: channel stride -1.
    assert frame["rgb"].strides == (640 * 3, 3, -1)
    assert frame["depth"].flags["C_CONTIGUOUS"]
    # Buffers are reused only once no array of their frame is left.
    kept = frame["rgb"].copy()
    other = renderer.render((1.5, 0.2, -20.0))
    assert not np.shares_memory(frame["rgb"], other["rgb"])
    assert np.array_equal(frame["rgb"], kept) and not np.array_equal(other["rgb"], kept)
    del frame, owner
    again = renderer.render(POSE)
    assert np.array_equal(again["rgb"], kept)


def test_render_matches_render_command(renderer, tmp_path):
    status, _, err = cli("render", CORRIDOR, "--pose", "1,0.2,10", "--out", str(tmp_path))
    assert status == 0, err
    frame = renderer.render(POSE)
    bgr = cv2.imread(str(tmp_path / "rgb.png"), cv2.IMREAD_UNCHANGED)
    assert np.array_equal(frame["rgb"][..., ::-1], bgr)
    assert np.array_equal(frame["class"], cv2.imread(str(tmp_path / "class.png"),
                                                     cv2.IMREAD_UNCHANGED))
    assert np.array_equal(frame["instance"], cv2.imread(str(tmp_path / "instance.png"),
                                                        cv2.IMREAD_UNCHANGED))
    tum = cv2.imread(str(tmp_path / "depth.png"), cv2.IMREAD_UNCHANGED).astype(np.float64)
    valid = (frame["depth"] > 0) & (frame["depth"] < 13.0)
    assert np.abs(frame["depth"][valid] * 5000.0 - tum[valid]).max() <= 0.5 + 1e-3


def test_render_from_matrix_equals_render_from_pose(renderer):
    matrix = mf.world_from_camera(POSE)
    assert matrix.shape == (4, 4)
    assert np.allclose(matrix[:3, 3], [1.0, 0.2, 0.30])
    # Optical z (third column) points along the heading, 10 degrees.
    assert np.allclose(matrix[:3, 2], [math.cos(math.radians(10)), math.sin(math.radians(10)), 0])
    a, b = renderer.render(POSE), renderer.render(matrix)
    for k in a:
        assert np.array_equal(a[k], b[k])
    pitched = mf.Mount(pitch_deg=5.0)
    assert np.allclose(mf.world_from_camera(POSE, pitched), mf.world_from_camera(
        np.array(POSE), mount=pitched))


def test_camera_and_mount():
    c = mf.Camera(width=320, height=240, fx=262.5, fy=262.5, cx=159.5, cy=119.5)
    assert (c.width, c.height, c.fx, c.cx) == (320, 240, 262.5, 159.5)
    assert c.distortion == [0, 0, 0, 0, 0]
    c.distortion = (0.1, 0, 0, 0, 0)
    assert c.distortion[0] == 0.1
    m = mf.Mount(height=0.5, pitch_deg=10)
    assert m.height == 0.5 and abs(m.pitch_deg - 10) < 1e-12
    with pytest.raises(mf.Error) as e:
        mf.Camera(width=0).check()
    assert str(e.value) == "camera size: must be within 1..8192 pixels, got 0x480"


def test_render_small_camera(world):
    r = mf.Renderer(world, camera=mf.Camera(width=320, height=240, fx=262.5, fy=262.5,
                                            cx=159.5, cy=119.5))
    frame = r.render(world.start)
    assert frame["rgb"].shape == (240, 320, 3)
    assert r.camera.width == 320 and r.backend == "osmesa"


def test_renderer_errors(world, renderer):
    with pytest.raises(mf.Error) as e:
        mf.Renderer(world, backend="vulkan")
    assert str(e.value) == "--gl: must be one of: osmesa, egl; got 'vulkan'"
    with pytest.raises(mf.Error) as e:
        mf.Renderer(world, camera=mf.Camera(width=0))
    assert str(e.value) == "camera size: must be within 1..8192 pixels, got 0x480"
    with pytest.raises(mf.Error) as e:
        renderer.render((1.0, 2.0))
    assert str(e.value) == ("pose: expected (x, y, yaw_deg) or a 4x4 world_from_camera, "
                            "got shape (2,)")
    with pytest.raises(mf.Error) as e:
        renderer.render((1.0, math.nan, 0.0))
    assert str(e.value) == "pose: must be finite, got nan"
    with pytest.raises(mf.Error) as e:
        renderer.render("start")
    assert str(e.value) == ("pose: expected (x, y, yaw_deg) or a 4x4 world_from_camera, "
                            "got str")
    with pytest.raises(mf.Error) as e:
        renderer.render(2.0 * np.eye(4))
    assert str(e.value) == ("pose: a 4x4 world_from_camera must be a rigid transform "
                            "(orthonormal rotation with determinant 1, last row 0 0 0 1)")
    assert issubclass(mf.Error, Exception)


def test_renderer_belongs_to_its_thread(renderer):
    errors = []

    def use():
        try:
            renderer.render(POSE)
        except mf.Error as e:
            errors.append(str(e))

    t = threading.Thread(target=use)
    t.start()
    t.join()
    assert errors == ["Renderer.render: called from another thread than the one that created "
                      "the renderer (make one Renderer per thread)"]


def test_render_releases_the_gil(world):
    big = mf.Renderer(world, camera=mf.Camera(width=1280, height=960, fx=1050, fy=1050,
                                              cx=639.5, cy=479.5))
    assert counted_during(lambda: big.render(POSE)) > 50


def test_one_renderer_per_thread_in_parallel(world, renderer):
    expected = renderer.render(POSE)["rgb"].copy()
    results = []

    def own():
        r = mf.Renderer(world)
        results.append(r.render(POSE)["rgb"].copy())

    threads = [threading.Thread(target=own) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 2
    assert all(np.array_equal(r, expected) for r in results)
    # Back on this thread, the first renderer's context is made current again.
    assert np.array_equal(renderer.render(POSE)["rgb"], expected)
