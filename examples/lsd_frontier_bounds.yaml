# Bounds of the example external detector (examples/lsd_frontier.py) on the
# ci suite, for its ctest test (tests/CMakeLists.txt) and as an example of
# `monofrontier suite --bounds` (scoring/bounds.h, DESIGN §5.9).
# Measured 2026-12-17 (filtering decisions):
#   monofrontier suite scenarios/ci.yaml --methods crf,sparse_map \
#     --external lsd_floor="/usr/bin/python3 $PWD/examples/lsd_frontier.py --dataset {dataset} --out {out}"
# pooled FP 44/97, FN 16/45, line recall 0.608, median latency 0.57 m; the
# bounds are two more errors than measured, a little below the recall and
# above the latency.
methods:
  lsd_floor:
    pooled: {max_fp_rate: 46/97, max_fn_rate: 18/45, min_line_recall: 0.58, max_latency_m: 0.8}
