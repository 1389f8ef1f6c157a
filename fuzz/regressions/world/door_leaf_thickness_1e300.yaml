name: t
start: {x: 1, y: 1}
walls:
  - {points: [[0, 0], [4, 0]]}
doors:
  - {wall: 0, offset: 1, leaf_thickness: 1e300}
