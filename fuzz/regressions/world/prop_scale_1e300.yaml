name: t
start: {x: 1, y: 1}
walls:
  - {points: [[0, 0], [4, 0]]}
props:
  - {mesh: meshes/cabinet.obj, scale: 1e300}
