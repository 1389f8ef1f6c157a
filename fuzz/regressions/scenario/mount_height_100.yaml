name: slow
world: ../worlds/corridor_t.yaml
seed: 1
trajectory:
  approach:
    target: {kind: wall_end, owner: north_west, near: [5.1, 1.8]}
    angle_deg: 30
    distance: 2.0
mount: {height: 100}
