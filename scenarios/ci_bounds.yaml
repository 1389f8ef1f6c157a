# Bounds of the ci suite (scenarios/ci.yaml), in the format of
# `monofrontier suite --bounds` (scoring/bounds.h, DESIGN §5.9); the CI
# scenario tests (tests/ci_scenarios_gl_test.cc, DESIGN §6.5) hold the shipped
# crf to them, and show that labellers which know nothing break them.
#
# Measured 2026-12-25 (night) with the parallax found by a sweep along the
# epipolar direction instead of from DIS (DESIGN §2.5) and the shipped model
# refitted with it, otherwise as below:
#   monofrontier suite scenarios/ci.yaml --out out/ci --methods crf,always_frontier,random_labels
# pooled FP 6/102, FN 4/25; always-frontier FP 102/102; random labels FP
# 58/102, FN 10/25. Before:
# Measured 2026-12-25 (later) with the cue top_height (the height of a line's
# upper end above the floor, DESIGN §2.4) and the shipped model refitted with
# it, otherwise as below:
#   monofrontier suite scenarios/ci.yaml --out out/ci --methods crf,always_frontier,random_labels
# pooled FP 5/102, FN 3/25; always-frontier FP 102/102; random labels FP
# 58/102, FN 10/25. Before:
# Measured 2026-12-25 (evening) with the floor segmenter's non-floor belief
# no longer carried from frame to frame (DESIGN §2.3) and the shipped model
# refitted on it, otherwise as below:
#   monofrontier suite scenarios/ci.yaml --out out/ci --methods crf,always_frontier,random_labels
# pooled FP 10/102, FN 2/25; always-frontier FP 102/102; random labels FP
# 58/102, FN 10/25. Before:
# Measured 2026-12-24 (late evening) on the renders of the bake with 12
# diffuse bounces and glossy reflection of the surroundings (DESIGN §3.6),
# with the shipped model refitted on them (six named features,
# the parallax over a baseline of 8 frames measured at every 4th frame, 30
# histogram bins, a lambda per segment of a track's steps [0, 10), [10, 25),
# [25, inf) (--lambda-steps 10,25), vedge
# lines with the floor test at P(floor) 0.3, DIS at full resolution, the
# geometric floor model at 320x240 without segment support: dense ground
# consistency, column boundary and shading normalisation, colour model off;
# every track weighing the same in the fit; lost tracks re-identified, oracle
# labels version 2) on the realistic worlds at 15 frames/s,
# filtering decisions:
#   monofrontier suite scenarios/ci.yaml --out out/ci --methods crf,always_frontier,random_labels
# pooled FP 6/100, FN 8/27; always-frontier FP 100/100; random labels FP
# 59/100, FN 9/27. Before (the bake of one bounce plus ambient, its model):
# pooled FP 13/114, FN 3/26; always-frontier FP 114/114; random labels FP
# 66/114, FN 11/26. Before that (one lambda per cue): pooled FP 13/114, FN 5/26;
# before that (20 bins): pooled FP 15/114, FN 5/26; before that
# (earlier on 2026-12-24, the parallax over one frame): pooled FP 11/114, FN 5/26. Before (2026-12-22, segment support on, floor test 0.5):
# pooled FP 4/117, FN 11/27; before that (no shading normalisation): pooled FP 5/119, FN
# 8/26; before that (the colour floor model): pooled FP 8/117, FN 12/26; before that (vertex-lit worlds, LSD
# lines): FP 6/69, FN 14/27. Each cell's bound is one more error than measured over the
# measured denominator, (errors + 1) / tracks, at most 1; pooled: two more.
# The margin absorbs a decision flipping on another machine. A cell whose
# bound is 1 (every track already wrong, or one track) checks nothing by
# itself; the pooled bound covers it. Re-measure and update when the
# detector, its model or the oracle's labels change.
methods:
  crf:
    pooled: {max_fp_rate: 8/102, max_fn_rate: 6/25}      # measured 6/102, 4/25
    cells:
      - {frontier_type: corridor, angle_deg: 0, distance_m: 2, max_fp_rate: 1/13, max_fn_rate: 1}  # FP 0/13, FN 0/1
      - {frontier_type: corridor, angle_deg: 30, distance_m: 2, max_fp_rate: 2/20, max_fn_rate: 1}  # FP 1/20, FN 2/3
      - {frontier_type: door, angle_deg: 0, distance_m: 2, max_fp_rate: 2/26, max_fn_rate: 1}  # FP 1/26, FN 0/1
      - {frontier_type: door, angle_deg: 30, distance_m: 2, max_fp_rate: 1/13, max_fn_rate: 1}  # FP 0/13, FN 2/3
      - {frontier_type: desk, angle_deg: 0, distance_m: 2, max_fp_rate: 1/2, max_fn_rate: 1/5}  # FP 0/2, FN 0/5
      - {frontier_type: desk, angle_deg: 30, distance_m: 2, max_fp_rate: 4/7, max_fn_rate: 1/12}  # FP 3/7, FN 0/12
      - {frontier_type: door_closed, angle_deg: 15, distance_m: 2, max_fp_rate: 2/21, max_fn_rate: 1}  # FP 1/21, FN 0/0
