#!/usr/bin/python3
"""Streams a scenario's frames into NumPy arrays through the `monofrontier`
Python module and plots P(frontier) of the detector's tracks (README "Python").

Per frame: the renderer's rgb/depth/class/instance arrays at the true pose,
the oracle's labelled edges, and the CRF detector on the rgb array and the
noisy odometry, as a harness run does (ideal sensor: no noise or blur). At
the end: P(frontier) over time of the longest tracks (matplotlib, Agg
backend, no display), beside the first and last rgb frames and the depth.

  make python
  PYTHONPATH=build/python /usr/bin/python3 examples/stream_scenario.py \\
      scenarios/corridor_30deg_2m.yaml --out out/stream/p_frontier.png
"""

import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import monofrontier as mf  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", help="scenario YAML, e.g. scenarios/corridor_30deg_2m.yaml")
    parser.add_argument("--frames", type=int, default=0, help="first N frames only (0 = all)")
    parser.add_argument("--tracks", type=int, default=8, help="longest tracks to plot")
    parser.add_argument("--out", default="out/stream/p_frontier.png", help="PNG to write")
    args = parser.parse_args()

    run = mf.load_scenario(args.scenario).resolve()
    frames = len(run) if args.frames <= 0 else min(args.frames, len(run))
    renderer = mf.Renderer(run.world, camera=run.camera, mount=run.mount, seed=run.texture_seed)
    oracle = mf.Oracle(run.world, camera=run.camera, mount=run.mount)
    detector = mf.Detector(camera=run.camera, mount=run.mount)

    first = last = None
    frontier_edges = []
    for i in range(frames):
        frame = renderer.render(run.poses[i])          # ground truth drives the camera
        truth = oracle.observe(run.poses[i])
        detector.process(frame["rgb"], run.odometry[i], float(run.timestamps[i]))
        frontier_edges.append(sum(e["frontier"] for e in truth["edges"]))
        if first is None:
            first = frame
        last = frame
    tracks = detector.finish()
    print(f"{run.name}: {frames} frames, {len(tracks)} tracks, "
          f"{max(frontier_edges)} frontier edges visible at most")

    fig = plt.figure(figsize=(12, 7))
    grid = fig.add_gridspec(2, 3, height_ratios=[1, 1.2])
    for col, (image, title) in enumerate([(first["rgb"], "frame 0"),
                                          (last["rgb"], f"frame {frames - 1}")]):
        ax = fig.add_subplot(grid[0, col])
        ax.imshow(image)
        ax.set_title(title)
        ax.axis("off")
    ax = fig.add_subplot(grid[0, 2])
    shown = ax.imshow(np.where(last["depth"] > 0, last["depth"], np.nan), cmap="turbo")
    fig.colorbar(shown, ax=ax, label="depth (m)")
    ax.set_title(f"depth, frame {frames - 1}")
    ax.axis("off")

    ax = fig.add_subplot(grid[1, :])
    for t in sorted(tracks, key=lambda t: -len(t["frames"]))[:args.tracks]:
        times = run.timestamps[np.array(t["frames"])]
        decided = "frontier" if t["p_filtered"][-1] >= 0.5 else "non-frontier"
        ax.plot(times, t["p_filtered"], label=f"track {t['track']} ({decided})")
    ax.axhline(0.5, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("P(frontier), filtered")
    ax.set_ylim(0, 1)
    ax.set_title(f"{run.name}: P(frontier) of the {min(args.tracks, len(tracks))} longest tracks")
    ax.legend(loc="upper left", fontsize=8, ncol=2)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    fig.savefig(args.out, dpi=90)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
