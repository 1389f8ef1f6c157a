# Test world of the sparse-map baseline (tests/sparse_map_gl_test.cc): a
# corridor with a branch opening north, like worlds/corridor_t.yaml but
# shorter. The walls are "carpet"-textured with contrast wall_contrast:
# 0.6 gives a richly textured wallpaper that a sparse mapper can track;
# 0 gives uniformly painted walls (the carpet shade is color * (1 +
# 2 contrast n)), so nothing on them is trackable. The floor is a carpet
# (trackable) in both cases: the wall texture is the only difference.
name: sparse_map_corridor

parameters:
  wall_contrast: {value: 0.6, min: 0.0, max: 1.0}
  corridor_width: {value: 2.0, min: 1.8, max: 2.4}
  main_length: {value: 8.0, min: 4.0, max: 10.0}
  branch_width: {value: 1.8, min: 1.6, max: 2.2}
  branch_length: {value: 3.0, min: 2.0, max: 5.0}

materials:
  wall_paper: {kind: carpet, color: [0.78, 0.72, 0.62], contrast: wall_contrast, scale: 1.0}
  floor_carpet: {kind: carpet, color: [0.55, 0.55, 0.60], contrast: 0.8, scale: 1.0}
  ceiling_paint: {kind: painted, color: [0.92, 0.92, 0.90], contrast: 0.02, scale: 2.0}

walls:
  - name: south_east
    points: [[0, 0], [main_length, 0], [main_length, corridor_width],
             [main_length / 2 + branch_width / 2, corridor_width]]
    thickness: 0.15
    height: 2.5
    material: wall_paper
  - name: branch
    points: [[main_length / 2 + branch_width / 2, corridor_width],
             [main_length / 2 + branch_width / 2, corridor_width + branch_length],
             [main_length / 2 - branch_width / 2, corridor_width + branch_length],
             [main_length / 2 - branch_width / 2, corridor_width]]
    thickness: 0.15
    height: 2.5
    material: wall_paper
  - name: north_west
    points: [[main_length / 2 - branch_width / 2, corridor_width], [0, corridor_width], [0, 0]]
    thickness: 0.15
    height: 2.5
    material: wall_paper

lighting:
  ambient: 0.35
  lights:
    - {type: point, position: [2, corridor_width / 2, 2.4], intensity: 1.0, range: 8}
    - {type: point, position: [main_length / 2, corridor_width / 2, 2.4], intensity: 1.0, range: 8}
    - {type: point, position: [main_length - 2, corridor_width / 2, 2.4], intensity: 1.0, range: 8}
    - {type: point, position: [main_length / 2, corridor_width + branch_length / 2, 2.4], intensity: 1.0, range: 8}

floor:
  polygon: [[0, 0], [main_length, 0], [main_length, corridor_width],
            [main_length / 2 + branch_width / 2, corridor_width],
            [main_length / 2 + branch_width / 2, corridor_width + branch_length],
            [main_length / 2 - branch_width / 2, corridor_width + branch_length],
            [main_length / 2 - branch_width / 2, corridor_width], [0, corridor_width]]
  material: floor_carpet

ceiling: {enabled: true, height: 2.5, material: ceiling_paint}

start: {x: 0.8, y: corridor_width / 2, yaw_deg: 0}
