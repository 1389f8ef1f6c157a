name: t
start: {x: 1, y: 1}
walls:
  - {points: [[0, 0], [4, 0]], height: 1e-400}
