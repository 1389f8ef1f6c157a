# The realistic variant of ../door_open.yaml (generated from it; keep the two in step):
# baked lighting (soft shadows, twelve diffuse bounces, glossy reflection), skirting
# boards, door architraves, ceiling light fixtures, glossy floor tiles.
# A corridor along +x with an office behind its north wall; the office door
# stands open (door_angle_deg, ~90 degrees) into the office. Frontiers: the
# door opening and what it reveals of the office. Non-frontier vertical
# edges: the door leaf's edges, a closed closet door, the corridor's end
# corners and the T-joins where the office walls meet the corridor wall.
name: door_open

parameters:
  corridor_width: {value: 2.0, min: 1.8, max: 2.4}
  door_angle_deg: {value: 90, min: 60, max: 110}
  door_offset: {value: 5.5, min: 5.0, max: 6.0}
  room_depth: {value: 4.0, min: 3.5, max: 5.0}

materials:
  skirting_paint: {kind: painted, color: [0.93, 0.93, 0.91], contrast: 0.02}
  fixture_white: {kind: painted, color: [1.0, 1.0, 1.0], contrast: 0.0}
  wall_paint: {kind: painted, color: [0.82, 0.80, 0.75], contrast: 0.03, scale: 2.0}
  room_paint: {kind: painted, color: [0.78, 0.82, 0.76], contrast: 0.04, scale: 2.0}
  floor_tiles: {kind: tiles, color: [0.62, 0.60, 0.57], color2: [0.36, 0.35, 0.33], scale: 0.5, contrast: 0.1, specular: 0.12, shininess: 40}
  ceiling_paint: {kind: painted, color: [0.92, 0.92, 0.90], contrast: 0.02, scale: 2.0}
  door_wood: {kind: wood, color: [0.55, 0.38, 0.22], color2: [0.42, 0.28, 0.15], scale: 0.3, contrast: 0.3}
  frame_paint: {kind: painted, color: [0.95, 0.95, 0.95], contrast: 0.02}

walls:
  - name: corridor_south
    points: [[0, 0], [10, 0]]
    thickness: 0.15
    height: 2.5
    material: wall_paint
  - name: corridor_north        # holds the office door
    points: [[0, corridor_width], [10, corridor_width]]
    thickness: 0.15
    height: 2.5
    material: wall_paint
  - name: west_end
    points: [[0, 0], [0, corridor_width]]
    thickness: 0.15
    height: 2.5
    material: wall_paint
  - name: east_end
    points: [[10, 0], [10, corridor_width]]
    thickness: 0.15
    height: 2.5
    material: wall_paint
  - name: office
    points: [[3, corridor_width], [3, corridor_width + room_depth],
             [8, corridor_width + room_depth], [8, corridor_width]]
    thickness: 0.15
    height: 2.5
    material: room_paint

doors:
  - name: office_door
    wall: corridor_north
    segment: 0
    offset: door_offset
    width: 0.9
    height: 2.05
    open_deg: door_angle_deg
    hinge: start
    swing: left                 # left of walking +x: into the office
    leaf_thickness: 0.04
    frame_width: 0.05
    material: door_wood
    frame_material: frame_paint
  - name: closet_door           # closed, nothing behind: never a frontier
    wall: corridor_south
    offset: 8.0
    height: 2.05
    open_deg: 0
    swing: right
    material: door_wood
    frame_material: frame_paint

skirting: {height: 0.1, depth: 0.015, material: skirting_paint}
architrave: {width: 0.07, depth: 0.015}

lighting:
  model: baked
  ambient: 0.0     # twelve bounces: the rest of the light is negligible (DESIGN §3.6)
  bounces: 12
  lights:
    - {type: point, position: [2.5, corridor_width / 2, 2.4], range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: point, position: [7.5, corridor_width / 2, 2.4], range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: point, position: [5.5, corridor_width + room_depth / 2, 2.4], intensity: 0.8, range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}

floor:
  polygon: [[0, 0], [10, 0], [10, corridor_width], [8, corridor_width],
            [8, corridor_width + room_depth], [3, corridor_width + room_depth],
            [3, corridor_width], [0, corridor_width]]
  material: floor_tiles

ceiling: {enabled: true, material: ceiling_paint}

start: {x: door_offset, y: 0.6, yaw_deg: 90}   # facing the open door

poses:
  corridor_west: {x: 1.0, y: corridor_width / 2, yaw_deg: 0}
  in_office: {x: 5.5, y: corridor_width + room_depth / 2, yaw_deg: -90}
