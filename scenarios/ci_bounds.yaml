# Bounds of the ci suite (scenarios/ci.yaml), in the format of
# `monofrontier suite --bounds` (scoring/bounds.h, DESIGN §5.9); the CI
# scenario tests (tests/ci_scenarios_gl_test.cc, DESIGN §6.5) hold the shipped
# crf to them, and show that labellers which know nothing break them.
#
# Measured 2026-12-24 (evening) with the shipped model (six named features,
# the parallax over a baseline of 8 frames measured at every 4th frame, 30
# histogram bins, a lambda per segment of a track's steps [0, 10), [10, 25),
# [25, inf) (--lambda-steps 10,25), vedge
# lines with the floor test at P(floor) 0.3, DIS at full resolution, the
# geometric floor model at 320x240 without segment support: dense ground
# consistency, column boundary and shading normalisation, colour model off;
# every track weighing the same in the fit; lost tracks re-identified, oracle
# labels version 2) on the realistic worlds (baked light) at 15 frames/s,
# filtering decisions:
#   monofrontier suite scenarios/ci.yaml --out out/ci --methods crf,always_frontier,random_labels
# pooled FP 13/114, FN 3/26; always-frontier FP 114/114; random labels FP
# 66/114, FN 11/26. Before (one lambda per cue): pooled FP 13/114, FN 5/26;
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
    pooled: {max_fp_rate: 15/114, max_fn_rate: 5/26}      # measured 13/114, 3/26
    cells:
      - {frontier_type: corridor, angle_deg: 0, distance_m: 2, max_fp_rate: 2/14, max_fn_rate: 1}  # FP 1/14, FN 0/1
      - {frontier_type: corridor, angle_deg: 30, distance_m: 2, max_fp_rate: 3/14, max_fn_rate: 2/3}  # FP 2/14, FN 1/3
      - {frontier_type: door, angle_deg: 0, distance_m: 2, max_fp_rate: 7/27, max_fn_rate: 1}  # FP 6/27, FN 0/1
      - {frontier_type: door, angle_deg: 30, distance_m: 2, max_fp_rate: 2/16, max_fn_rate: 2/4}  # FP 1/16, FN 1/4
      - {frontier_type: desk, angle_deg: 0, distance_m: 2, max_fp_rate: 1/2, max_fn_rate: 2/5}  # FP 0/2, FN 1/5
      - {frontier_type: desk, angle_deg: 30, distance_m: 2, max_fp_rate: 2/9, max_fn_rate: 1/12}  # FP 1/9, FN 0/12
      - {frontier_type: door_closed, angle_deg: 15, distance_m: 2, max_fp_rate: 3/32, max_fn_rate: 1}  # FP 2/32, FN 0/0
