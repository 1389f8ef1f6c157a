# The realistic variant of ../office.yaml (generated from it; keep the two in step):
# baked lighting (soft shadows, twelve diffuse bounces, glossy reflection), skirting
# boards, door architraves, ceiling light fixtures, glossy floor tiles.
# An office floor: a corridor along +x between three south rooms and two
# north rooms, with open, half-open and closed doors, windows in the outer
# wall, desks and mesh props (OBJ, PLY and glTF). The floor polygon is left
# to its default, the bounding box of the outer wall.
name: office

parameters:
  corridor_width: {value: 2.0, min: 1.8, max: 2.4}
  room_depth: {value: 4.0, min: 3.6, max: 4.4}
  door_angle_deg: {value: 80, min: 60, max: 110}

materials:
  skirting_paint: {kind: painted, color: [0.93, 0.93, 0.91], contrast: 0.02}
  fixture_white: {kind: painted, color: [1.0, 1.0, 1.0], contrast: 0.0}
  wall_paint: {kind: painted, color: [0.82, 0.80, 0.75], contrast: 0.03, scale: 2.0}
  corridor_paint: {kind: painted, color: [0.75, 0.78, 0.80], contrast: 0.03, scale: 2.0}
  poster_wall: {kind: image, image: ../textures/poster.png, scale: 1.0}
  carpet_blue: {kind: carpet, color: [0.30, 0.34, 0.42], color2: [0.22, 0.25, 0.31], scale: 0.2, contrast: 0.15}
  ceiling_paint: {kind: painted, color: [0.92, 0.92, 0.90], contrast: 0.02, scale: 2.0}
  door_wood: {kind: wood, color: [0.55, 0.38, 0.22], color2: [0.42, 0.28, 0.15], scale: 0.3, contrast: 0.3}
  frame_paint: {kind: painted, color: [0.95, 0.95, 0.95], contrast: 0.02}
  desk_wood: {kind: wood, color: [0.70, 0.55, 0.38], color2: [0.58, 0.44, 0.29], scale: 0.4, contrast: 0.25}
  outside: {kind: outdoor, color: [0.55, 0.70, 0.90], color2: [0.30, 0.45, 0.25], scale: 10.0, contrast: 0.5, emission: [1.2, 1.2, 1.2]}

walls:
  - name: outer                 # building outline, counter-clockwise
    points: [[0, 0], [16, 0], [16, 2 * room_depth + corridor_width],
             [0, 2 * room_depth + corridor_width]]
    closed: true
    thickness: 0.2
    height: 2.5
    material: wall_paint
  - name: corridor_south
    points: [[0, room_depth], [16, room_depth]]
    thickness: 0.15
    height: 2.5
    material: corridor_paint
  - name: corridor_north
    points: [[0, room_depth + corridor_width], [16, room_depth + corridor_width]]
    thickness: 0.15
    height: 2.5
    material: corridor_paint
  - name: partition_south_1
    points: [[6, 0], [6, room_depth]]
    thickness: 0.1
    height: 2.5
    material: wall_paint
  - name: partition_south_2     # papered with the poster image
    points: [[11, 0], [11, room_depth]]
    thickness: 0.1
    height: 2.5
    material: poster_wall
  - name: partition_north
    points: [[8, room_depth + corridor_width], [8, 2 * room_depth + corridor_width]]
    thickness: 0.1
    height: 2.5
    material: wall_paint

doors:
  - {name: room_sw_door, wall: corridor_south, offset: 3.0, open_deg: 90, swing: right,
     material: door_wood, frame_material: frame_paint}
  - {name: room_s_door, wall: corridor_south, offset: 8.5, open_deg: door_angle_deg, swing: right,
     hinge: end, material: door_wood, frame_material: frame_paint}
  - {name: room_se_door, wall: corridor_south, offset: 13.5, open_deg: 0, swing: right,
     material: door_wood, frame_material: frame_paint}
  - {name: room_nw_door, wall: corridor_north, offset: 4.0, open_deg: 45, swing: left,
     material: door_wood, frame_material: frame_paint}
  - {name: room_ne_door, wall: corridor_north, offset: 12.0, open_deg: 0, swing: left,
     material: door_wood, frame_material: frame_paint}

windows:
  - {wall: outer, segment: 0, offset: 3.0, width: 1.5, material: outside, frame_material: frame_paint}
  - {wall: outer, segment: 0, offset: 8.5, width: 1.5, material: outside, frame_material: frame_paint}
  - {wall: outer, segment: 0, offset: 13.5, width: 1.5, material: outside, frame_material: frame_paint}
  - {wall: outer, segment: 2, offset: 4.0, width: 1.5, material: outside, frame_material: frame_paint}
  - {wall: outer, segment: 2, offset: 12.0, width: 1.5, material: outside, frame_material: frame_paint}

desks:
  - {center: [2.0, 1.2], width: 1.4, depth: 0.7, style: legs, material: desk_wood}
  - {center: [8.5, 1.2], width: 1.6, depth: 0.8, style: panels, material: desk_wood}
  - {center: [3.0, 2 * room_depth + corridor_width - 1.2], width: 1.2, depth: 0.6, material: desk_wood}
  - {center: [5.5, 2 * room_depth + corridor_width - 1.2], yaw_deg: 15, width: 1.2, depth: 0.6,
     style: panels, material: desk_wood}
  - {center: [14.5, 2.0], yaw_deg: 90, width: 1.4, depth: 0.7, material: desk_wood}

props:
  - {name: cabinet, mesh: ../meshes/cabinet.obj, position: [15.5, 2 * room_depth + corridor_width - 0.5, 0],
     yaw_deg: 0, scale: 1.0, z_up: true}
  - {name: waste_bin, mesh: ../meshes/bin.ply, position: [15.5, 3.5, 0], scale: [1, 1, 1.2]}
  - {name: planter, mesh: ../meshes/plant.gltf, position: [0.5, 2 * room_depth + corridor_width - 0.5, 0],
     yaw_deg: 30, z_up: false}

skirting: {height: 0.1, depth: 0.015, material: skirting_paint}
architrave: {width: 0.07, depth: 0.015}

lighting:
  model: baked
  ambient: 0.0     # twelve bounces: the rest of the light is negligible (DESIGN §3.6)
  bounces: 12
  lights:
    - {type: point, position: [4, room_depth + corridor_width / 2, 2.4], range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: point, position: [12, room_depth + corridor_width / 2, 2.4], range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: point, position: [3, room_depth / 2, 2.4], intensity: 0.8, range: 6, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: point, position: [8.5, room_depth / 2, 2.4], intensity: 0.8, range: 6, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: point, position: [13.5, room_depth / 2, 2.4], intensity: 0.8, range: 6, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: point, position: [4, 1.5 * room_depth + corridor_width, 2.4], intensity: 0.8, range: 6, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: point, position: [12, 1.5 * room_depth + corridor_width, 2.4], intensity: 0.8, range: 6, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}

floor: {material: carpet_blue}

ceiling: {material: ceiling_paint}   # height: the highest wall, 2.5 m

start: {x: 1.0, y: room_depth + corridor_width / 2, yaw_deg: 0}   # down the corridor

poses:
  room_sw: {x: 3.0, y: room_depth - 0.6, yaw_deg: -90}
  room_nw: {x: 4.0, y: room_depth + corridor_width + 0.6, yaw_deg: 90}
  corridor_east: {x: 15.0, y: room_depth + corridor_width / 2, yaw_deg: 180}
