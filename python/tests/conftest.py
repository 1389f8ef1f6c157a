"""Shared fixtures of the monofrontier module's tests (python/tests/).

Paths come from the environment ctest sets (python/CMakeLists.txt):
MF_SOURCE_DIR, MF_BINARY_DIR, and PYTHONPATH holding the built module.
"""
import os
import subprocess
import threading

import pytest

import monofrontier as mf

SOURCE = os.environ["MF_SOURCE_DIR"]
BINARY = os.environ["MF_BINARY_DIR"]
CLI = os.path.join(BINARY, "bin", "monofrontier")
SCENARIO = os.path.join(SOURCE, "scenarios", "corridor_30deg_2m.yaml")
FRAMES = 12  # frames of the scenario the tests stream


def source(*parts):
    return os.path.join(SOURCE, *parts)


def cli(*args):
    """Runs the monofrontier binary; returns (status, stdout, stderr)."""
    p = subprocess.run([CLI, *args], capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout, p.stderr


def cli_error(*args):
    """The message the CLI prints after 'error: ' (status 1)."""
    status, _, err = cli(*args)
    assert status == 1, err
    lines = [l for l in err.splitlines() if l.startswith("error: ")]
    assert len(lines) == 1, err
    return lines[0][len("error: "):]


def counted_during(call, repeats=3):
    """Iterations a Python thread makes while `call` runs on this thread:
    far above zero only when `call` releases the GIL."""
    state = {"count": 0, "stop": False}

    def spin():
        while not state["stop"]:
            state["count"] += 1

    t = threading.Thread(target=spin)
    t.start()
    best = 0
    try:
        for _ in range(repeats):
            before = state["count"]
            call()
            best = max(best, state["count"] - before)
    finally:
        state["stop"] = True
        t.join()
    return best


@pytest.fixture(scope="session")
def resolved():
    return mf.load_scenario(SCENARIO).resolve()


@pytest.fixture(scope="session")
def dataset(tmp_path_factory):
    """The scenario's first FRAMES frames as `monofrontier dataset` writes them
    (ideal sensor, so the images are the renderer's own)."""
    out = tmp_path_factory.mktemp("dataset")
    status, _, err = cli("dataset", SCENARIO, "--out", str(out), "--max-frames", str(FRAMES),
                         "--no-sensor-effects")
    assert status == 0, err
    return out / "corridor_30deg_2m"
