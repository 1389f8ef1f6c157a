name: t
start: {x: 1, y: 1}
walls:
  - {points: [[-1e5, -1e5], [1e5, 1e5]]}
