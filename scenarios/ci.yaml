# A small subset of `paper` for CI (about a minute end to end): each
# frontier type at 0 and 30 degrees from 2 m, plus one closed-door
# (non-frontier) scene; driven at 0.5 m/s to keep the runs short (~100
# frames). 7 runs.
name: ci
description: paper subset for CI, 7 short runs
override: {trajectory.approach.speed: 0.5}
matrix:
  - frontier_type: {corridor: corridor_base.yaml, door: door_base.yaml, desk: desk_base.yaml}
    angle_deg: [0, 30]
    distance: [2]
    seeds: [2000]
  - scenario: {door_closed: door_closed_base.yaml}
    angle_deg: [15]
    distance: [2]
    seeds: [2000]
