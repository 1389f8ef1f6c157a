# The paper's experiment (DESIGN §6, Tables 1 and 2): corridor, door and desk
# frontiers approached at 0-30 degrees from 2 and 3 m, 10 seeds per cell
# (geometry jitter, textures, lighting, odometry noise): 3 x 4 x 2 x 10 = 240
# runs, e.g. paper/corridor_a10_d2_s1003.
name: paper
description: corridor, door, desk x {0, 10, 20, 30} deg x {2, 3} m x 10 seeds
matrix:
  frontier_type: {corridor: corridor_base.yaml, door: door_base.yaml, desk: desk_base.yaml}
  angle_deg: [0, 10, 20, 30]
  distance: [2, 3]
  seeds: {count: 10, first: 1000}
