#!/usr/bin/python3
"""Rendering frames/s through the Python module against `monofrontier bench
render` in the same run (README "Python"; a benchmark, never a timed test).

Both render the same poses of the same world (the start pose, the heading
swept by +-15 degrees, every buffer read back) after one warm-up frame; the
Python side also hands each frame over as four NumPy arrays. The two are
interleaved `--repeats` times so that both see the same machine load; the
medians are printed, last the line `python_vs_cli=<ratio>`.

  PYTHONPATH=build/python /usr/bin/python3 python/bench_render.py \\
      worlds/corridor_t.yaml --binary build/bin/monofrontier --frames 300
"""

import argparse
import math
import re
import statistics
import subprocess
import time

import monofrontier as mf


def cli_fps(binary, world, frames, gl):
    out = subprocess.run([binary, "bench", "render", world, "--frames", str(frames), "--gl", gl],
                         check=True, capture_output=True, text=True).stdout
    return float(re.findall(r"^frames_per_s=([0-9.]+)$", out, re.M)[-1])


def python_fps(world, frames, gl):
    renderer = mf.Renderer(mf.load_world(world), backend=gl)
    x, y, yaw = renderer.world.start
    renderer.render((x, y, yaw))  # warm-up, as the CLI's
    t0 = time.perf_counter()
    for i in range(frames):
        frame = renderer.render((x, y, yaw + 15.0 * math.sin(2.0 * math.pi * i / 120.0)))
        assert frame["rgb"].shape[2] == 3
    return frames / (time.perf_counter() - t0)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("world", help="world YAML, e.g. worlds/corridor_t.yaml")
    parser.add_argument("--binary", default="build/bin/monofrontier")
    parser.add_argument("--frames", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--gl", default="osmesa", choices=["osmesa", "egl"])
    args = parser.parse_args()

    cli, py = [], []
    for _ in range(args.repeats):
        cli.append(cli_fps(args.binary, args.world, args.frames, args.gl))
        py.append(python_fps(args.world, args.frames, args.gl))
        print(f"cli {cli[-1]:.1f} frames/s   python {py[-1]:.1f} frames/s", flush=True)
    c, p = statistics.median(cli), statistics.median(py)
    print(f"world={args.world} gl={args.gl} frames={args.frames} repeats={args.repeats}")
    print(f"cli_frames_per_s={c:.1f}")
    print(f"python_frames_per_s={p:.1f}")
    print(f"python_vs_cli={p / c:.3f}")


if __name__ == "__main__":
    main()
