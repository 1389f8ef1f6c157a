# Bounds of the example external detector (examples/lsd_frontier.py) on the
# ci suite, for its ctest test (tests/CMakeLists.txt) and as an example of
# `monofrontier suite --bounds` (scoring/bounds.h, DESIGN §5.9).
# Measured 2026-12-24 on the realistic worlds as the bake of twelve bounces
# renders them (filtering decisions; the example's two constants were not
# changed):
#   monofrontier suite scenarios/ci.yaml --methods crf,sparse_map \
#     --external lsd_floor="/usr/bin/python3 $PWD/examples/lsd_frontier.py --dataset {dataset} --out {out}"
# pooled FP 14/59, FN 23/39, line recall 0.641, median latency 0.42 m
# (before, the bake of one bounce plus ambient: FP 39/113, FN 23/47, 0.660,
# 0.39 m; on the vertex-lit worlds: FP 44/97, FN 16/45, 0.608, 0.57 m); the
# bounds are two more errors than measured, a little below the recall and
# above the latency.
methods:
  lsd_floor:
    pooled: {max_fp_rate: 16/59, max_fn_rate: 25/39, min_line_recall: 0.61, max_latency_m: 0.6}
