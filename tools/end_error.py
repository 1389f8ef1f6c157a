#!/usr/bin/env python3
"""Error of detected lines' lower ends against the oracle's edge bases.

usage: tools/end_error.py DATASET TRACKS [DATASET TRACKS ...]

DATASET is an exported run (`monofrontier dataset`: its edges.jsonl holds
the oracle's visible candidate edges per frame); TRACKS is the
tracks.jsonl that `monofrontier detect --dataset DATASET` wrote. A line is
compared with the edge whose base column is nearest to its lower end's,
within 4 px; the base row is clipped to the last image row (from the
run's calibration.yaml; an edge whose foot is below the image). Prints, for frontier edges and for the others,
the line-frames compared, the median signed error in pixels (negative: the
end is above the base) and the shares within 8 px, more than 8 px above
and more than 8 px below. Standard library only.
"""

import json
import statistics
import sys


def image_height(calibration):
    """camera.height of a calibration.yaml (the first `height:` under `camera:`)."""
    in_camera = False
    with open(calibration) as f:
        for line in f:
            if line.startswith("camera:"):
                in_camera = True
            elif in_camera and line.strip().startswith("height:"):
                return int(line.split(":")[1])
            elif line and not line[0].isspace() and not line.startswith("#"):
                in_camera = False
    raise SystemExit(f"{calibration}: no camera.height")


def main(argv):
    if len(argv) < 2 or len(argv) % 2:
        sys.stderr.write(__doc__)
        return 2
    errors = {"frontier": [], "other": []}
    for dataset, tracks in zip(argv[0::2], argv[1::2]):
        with open(dataset + "/edges.jsonl") as f:
            edges = [json.loads(line) for line in f]
        last_row = image_height(dataset + "/calibration.yaml") - 0.5
        with open(tracks) as f:
            records = [json.loads(line) for line in f][1:]
        for r in records:
            if "id" not in r or "line" not in r:
                continue
            frame = r["frame"]
            if frame >= len(edges):
                sys.stderr.write(f"{tracks}: frame {frame} has no ground truth in {dataset}\n")
                return 1
            (u, v), _ = r["line"]
            best = None
            for e in edges[frame]["edges"]:
                (eu, ev), _ = e["image"]
                if abs(eu - u) < 4 and (best is None or abs(eu - u) < abs(best[0] - u)):
                    best = (eu, min(ev, last_row), e["label"])
            if best is not None:
                errors["frontier" if best[2] == "frontier" else "other"].append(v - best[1])
    for kind, e in errors.items():
        if not e:
            print(f"{kind}: no line-frames")
            continue
        n = len(e)
        within = sum(abs(x) <= 8 for x in e) / n
        above = sum(x < -8 for x in e) / n
        below = sum(x > 8 for x in e) / n
        print(f"{kind}: {n} line-frames, median error {statistics.median(e):+.1f} px, "
              f"within 8 px {within:.2f}, above {above:.2f}, below {below:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
