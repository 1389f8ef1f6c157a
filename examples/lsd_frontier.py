#!/usr/bin/python3
"""A deliberately simple external frontier detector for MonoFrontier's harness.

It reads a run in the dataset layout (rgb.txt, rgb/, calibration.yaml; the
odometry is ignored) and writes {out}/tracks.jsonl (format: scoring/tracks_file.h,
DESIGN §5.9):

  1. vertical lines: OpenCV's LSD on the grey image, segments within 5 degrees
     of the image vertical and at least 40 px long;
  2. tracks: each line joins the nearest track of the previous frame whose
     lower end is within 15 px (greedy, one to one), else starts a new one;
     a track ends the first frame it is not matched;
  3. a single cue: the floor fraction, the share of pixels in two boxes beside
     the line just above its lower end whose colour is near the floor colour
     (the median of the image's bottom rows, the floor right in front of the
     robot); the larger of the two sides. Floor seen beside an edge above its
     base lies beyond it: frontier-like. P(frontier) is a logistic function of
     the running mean of the cue over the track.

Needs only Python 3 and Debian's python3-numpy and python3-opencv. Run it by
hand on a dataset exported with `monofrontier dataset`:
  python3 examples/lsd_frontier.py --dataset out/data/ci/door_a0_d2_s2000 --out /tmp/lsd
or as an external method of the harness:
  monofrontier suite scenarios/ci.yaml --methods crf \\
    --external lsd_floor="python3 $PWD/examples/lsd_frontier.py --dataset {dataset} --out {out}"
"""

import argparse
import json
import math
import os
import sys

import cv2
import numpy as np

MAX_ANGLE_DEG = 5.0      # from the image vertical
MIN_LENGTH_PX = 40.0
MATCH_PX = 15.0          # largest move of a line's lower end between frames
BOX_W, BOX_H = 12, 30    # the boxes beside the line, pixels
BOX_GAP = 4              # between the line and a box, pixels
FLOOR_ROWS = 20          # bottom rows that give the floor colour
COLOUR_TOL = 15.0        # colour distance (BGR) counted as floor
GAIN, CENTRE = 8.0, 0.8  # P = 1 / (1 + exp(-GAIN * (mean cue - CENTRE)))
MIN_TRACK_FRAMES = 3     # shorter tracks are not reported


def read_frames(dataset):
    frames = []
    with open(os.path.join(dataset, "rgb.txt")) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            stamp, path = line.split()[:2]
            frames.append((float(stamp), os.path.join(dataset, path)))
    return frames


def vertical_lines(lsd, grey):
    segments = lsd.detect(grey)[0]
    lines = []
    if segments is None:
        return lines
    for x1, y1, x2, y2 in segments.reshape(-1, 4):
        length = math.hypot(x2 - x1, y2 - y1)
        if length < MIN_LENGTH_PX:
            continue
        if math.degrees(math.atan2(abs(x2 - x1), abs(y2 - y1))) > MAX_ANGLE_DEG:
            continue
        bottom, top = ((x1, y1), (x2, y2)) if y1 > y2 else ((x2, y2), (x1, y1))
        lines.append((float(bottom[0]), float(bottom[1]), float(top[0]), float(top[1])))
    lines.sort()
    return lines


def floor_fraction(image, floor_colour, line):
    h, w = image.shape[:2]
    xb, yb = int(round(line[0])), int(round(line[1]))
    y0, y1 = max(0, yb - BOX_H), max(0, yb - 2)
    best = 0.0
    for x0 in (xb - BOX_GAP - BOX_W, xb + BOX_GAP):
        xa, xz = max(0, x0), min(w, x0 + BOX_W)
        if xz <= xa or y1 <= y0:
            continue
        box = image[y0:y1, xa:xz].reshape(-1, 3).astype(np.float32)
        near = np.linalg.norm(box - floor_colour, axis=1) < COLOUR_TOL
        best = max(best, float(np.mean(near)))
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", required=True, help="a run folder in the dataset layout")
    parser.add_argument("--out", required=True, help="where tracks.jsonl is written")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)

    lsd = cv2.createLineSegmentDetector()
    out_lines = [json.dumps({"format": "monofrontier-tracks", "version": 1})]
    live = {}   # id -> {"line", "frames", "p", "cue_sum"}
    ended = []
    next_id = 1
    for index, (stamp, path) in enumerate(read_frames(args.dataset)):
        image = cv2.imread(path, cv2.IMREAD_COLOR)
        if image is None:
            sys.exit("cannot read image " + path)
        grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        floor_colour = np.median(image[-FLOOR_ROWS:].reshape(-1, 3), axis=0).astype(np.float32)
        lines = vertical_lines(lsd, grey)
        # Nearest-neighbour association on the lower end, greedy by distance.
        pairs = sorted((abs(l[0] - t["line"][0]) + abs(l[1] - t["line"][1]) * 0.25, i, tid)
                       for i, l in enumerate(lines) for tid, t in live.items())
        taken_lines, taken_tracks, assigned = set(), set(), {}
        for distance, i, tid in pairs:
            if distance > MATCH_PX or i in taken_lines or tid in taken_tracks:
                continue
            taken_lines.add(i)
            taken_tracks.add(tid)
            assigned[i] = tid
        for tid in [t for t in live if t not in taken_tracks]:
            ended.append((tid, live.pop(tid)))
        for i, line in enumerate(lines):
            tid = assigned.get(i)
            if tid is None:
                tid = next_id
                next_id += 1
                live[tid] = {"frames": [], "p": [], "cue_sum": 0.0}
            track = live[tid]
            track["line"] = line
            track["cue_sum"] += floor_fraction(image, floor_colour, line)
            mean = track["cue_sum"] / (len(track["frames"]) + 1)
            p = 1.0 / (1.0 + math.exp(-GAIN * (mean - CENTRE)))
            track["frames"].append(index)
            track["p"].append(p)
            out_lines.append(json.dumps({
                "frame": index, "timestamp": stamp, "id": tid,
                "line": [[line[0], line[1]], [line[2], line[3]]],
                "p": p, "label": "frontier" if p >= 0.5 else "non_frontier", "detected": True}))
    ended.extend(live.items())
    for tid, track in sorted(ended):
        if len(track["frames"]) >= MIN_TRACK_FRAMES:
            out_lines.append(json.dumps({"track": tid, "frames": track["frames"],
                                         "p_filtered": track["p"]}))
    tmp = os.path.join(args.out, "tracks.jsonl.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(out_lines) + "\n")
    os.replace(tmp, os.path.join(args.out, "tracks.jsonl"))  # complete or absent
    print("lsd_frontier: %d frames, %d tracks" % (index + 1, len(ended)))


if __name__ == "__main__":
    main()
