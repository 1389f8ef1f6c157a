name: s
base: corridor_base.yaml
override: {trajectory.approach.speed: 0.5}
matrix:
  trajectory.approach.speed: [0.3, 0.4]
  seeds: [1]
