# The realistic variant of ../corridor_t.yaml (generated from it; keep the two in step):
# baked lighting (soft shadows, twelve diffuse bounces, glossy reflection), skirting
# boards, door architraves, ceiling light fixtures, glossy floor tiles.
# T-junction: a main corridor along +x with a branch leaving north from its
# middle. Frontiers: the branch opening and the convex corners of the
# junction. Non-frontier vertical edges: the concave corners at both ends and
# at the branch end, the paint seam at x = main_length / 2 on the south wall,
# and a closed door.
name: corridor_t

parameters:
  corridor_width: {value: 2.0, min: 1.8, max: 2.4}
  branch_width: {value: 1.8, min: 1.6, max: 2.2}
  main_length: {value: 12.0, min: 10.0, max: 14.0}
  branch_length: {value: 6.0, min: 5.0, max: 8.0}

materials:
  skirting_paint: {kind: painted, color: [0.93, 0.93, 0.91], contrast: 0.02}
  fixture_white: {kind: painted, color: [1.0, 1.0, 1.0], contrast: 0.0}
  wall_paint: {kind: painted, color: [0.82, 0.80, 0.75], contrast: 0.03, scale: 2.0}
  wall_paint_warm: {kind: painted, color: [0.86, 0.79, 0.66], contrast: 0.03, scale: 2.0}
  floor_tiles: {kind: tiles, color: [0.62, 0.60, 0.57], color2: [0.36, 0.35, 0.33], scale: 0.5, contrast: 0.1, specular: 0.12, shininess: 40}
  ceiling_paint: {kind: painted, color: [0.92, 0.92, 0.90], contrast: 0.02, scale: 2.0}
  door_wood: {kind: wood, color: [0.55, 0.38, 0.22], color2: [0.42, 0.28, 0.15], scale: 0.3, contrast: 0.3}
  frame_paint: {kind: painted, color: [0.95, 0.95, 0.95], contrast: 0.02}

walls:
  - name: south_west
    points: [[0, 0], [main_length / 2, 0]]
    thickness: 0.15
    height: 2.5
    material: wall_paint
  - name: south_east           # meets south_west: a paint seam, not a frontier
    points: [[main_length / 2, 0], [main_length, 0], [main_length, corridor_width],
             [main_length / 2 + branch_width / 2, corridor_width]]
    thickness: 0.15
    height: 2.5
    material: wall_paint_warm
  - name: branch
    points: [[main_length / 2 + branch_width / 2, corridor_width],
             [main_length / 2 + branch_width / 2, corridor_width + branch_length],
             [main_length / 2 - branch_width / 2, corridor_width + branch_length],
             [main_length / 2 - branch_width / 2, corridor_width]]
    thickness: 0.15
    height: 2.5
    material: wall_paint
  - name: north_west
    points: [[main_length / 2 - branch_width / 2, corridor_width], [0, corridor_width], [0, 0]]
    thickness: 0.15
    height: 2.5
    material: wall_paint

doors:
  - name: storage_door          # closed: its edges are not frontiers
    wall: south_west
    segment: 0
    offset: 3.0
    width: 0.9
    height: 2.05
    open_deg: 0
    material: door_wood
    frame_material: frame_paint

skirting: {height: 0.1, depth: 0.015, material: skirting_paint}
architrave: {width: 0.07, depth: 0.015}

lighting:
  model: baked
  ambient: 0.0     # twelve bounces: the rest of the light is negligible (DESIGN §3.6)
  bounces: 12
  lights:
    - {type: point, position: [3, corridor_width / 2, 2.4], intensity: 1.0, range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: point, position: [main_length / 2, corridor_width / 2, 2.4], intensity: 1.0, range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: point, position: [main_length - 3, corridor_width / 2, 2.4], intensity: 1.0, range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: point, position: [main_length / 2, corridor_width + branch_length / 2, 2.4], intensity: 1.0, range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}

floor:
  polygon: [[0, 0], [main_length, 0], [main_length, corridor_width],
            [main_length / 2 + branch_width / 2, corridor_width],
            [main_length / 2 + branch_width / 2, corridor_width + branch_length],
            [main_length / 2 - branch_width / 2, corridor_width + branch_length],
            [main_length / 2 - branch_width / 2, corridor_width], [0, corridor_width]]
  material: floor_tiles

ceiling: {enabled: true, height: 2.5, material: ceiling_paint}

start: {x: 1.0, y: corridor_width / 2, yaw_deg: 0}   # looking down the corridor at the junction

poses:
  junction: {x: main_length / 2, y: corridor_width / 2, yaw_deg: 90}
  east_end: {x: main_length - 1.0, y: corridor_width / 2, yaw_deg: 180}
