# The realistic variant of ../desk.yaml (generated from it; keep the two in step):
# baked lighting (soft shadows, twelve diffuse bounces, glossy reflection), skirting
# boards, door architraves, ceiling light fixtures, glossy floor tiles.
# A room with a row of desks and open space behind them. Desks occlude the
# floor behind them (frontier-like edges at the desk silhouettes) while the
# room's concave corners, the paint seams where the two walls meet and a
# closed door are non-frontier vertical edges.
name: desk

parameters:
  room_width: {value: 8.0, min: 7.0, max: 9.0}
  room_depth: {value: 6.0, min: 5.0, max: 7.0}
  desk_row_y: {value: 2.5, min: 2.2, max: 2.8}
  desk_yaw_deg: {value: 0, min: -10, max: 10}

materials:
  skirting_paint: {kind: painted, color: [0.93, 0.93, 0.91], contrast: 0.02}
  fixture_white: {kind: painted, color: [1.0, 1.0, 1.0], contrast: 0.0}
  wall_paint: {kind: painted, color: [0.82, 0.80, 0.75], contrast: 0.03, scale: 2.0}
  wall_paint_warm: {kind: painted, color: [0.86, 0.79, 0.66], contrast: 0.03, scale: 2.0}
  carpet_grey: {kind: carpet, color: [0.40, 0.41, 0.44], color2: [0.30, 0.31, 0.33], scale: 0.2, contrast: 0.15}
  ceiling_paint: {kind: painted, color: [0.92, 0.92, 0.90], contrast: 0.02, scale: 2.0}
  desk_wood: {kind: wood, color: [0.70, 0.55, 0.38], color2: [0.58, 0.44, 0.29], scale: 0.4, contrast: 0.25}
  desk_white: {kind: painted, color: [0.90, 0.90, 0.88], contrast: 0.02}
  door_wood: {kind: wood, color: [0.55, 0.38, 0.22], color2: [0.42, 0.28, 0.15], scale: 0.3, contrast: 0.3}
  frame_paint: {kind: painted, color: [0.95, 0.95, 0.95], contrast: 0.02}

walls:
  - name: south_east
    points: [[0, 0], [room_width, 0], [room_width, room_depth]]
    thickness: 0.15
    height: 2.5
    material: wall_paint
  - name: north_west            # meets south_east at two corners: paint seams
    points: [[room_width, room_depth], [0, room_depth], [0, 0]]
    thickness: 0.15
    height: 2.5
    material: wall_paint_warm

doors:
  - name: back_door
    wall: north_west
    segment: 0
    offset: 2.0
    width: 0.9
    height: 2.05
    open_deg: 0
    material: door_wood
    frame_material: frame_paint

desks:
  - name: desk_left
    center: [room_width / 2 - 1.5, desk_row_y]
    yaw_deg: desk_yaw_deg
    width: 1.4
    depth: 0.7
    height: 0.75
    top_thickness: 0.03
    style: legs
    material: desk_wood
  - name: desk_right
    center: [room_width / 2, desk_row_y]
    yaw_deg: desk_yaw_deg
    width: 1.4
    depth: 0.7
    height: 0.75
    top_thickness: 0.03
    style: panels
    material: desk_white
  - name: desk_side
    center: [room_width - 1.2, desk_row_y + 1.5]
    yaw_deg: 90
    width: 1.2
    depth: 0.6
    style: legs
    material: desk_wood

skirting: {height: 0.1, depth: 0.015, material: skirting_paint}
architrave: {width: 0.07, depth: 0.015}

lighting:
  model: baked
  ambient: 0.0     # twelve bounces: the rest of the light is negligible (DESIGN §3.6)
  bounces: 12
  lights:
    - {type: point, position: [room_width / 3, room_depth / 3, 2.4], range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: point, position: [2 * room_width / 3, room_depth / 3, 2.4], range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: point, position: [room_width / 2, 2 * room_depth / 3, 2.4], range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}

floor: {material: carpet_grey}   # polygon: bounding box of the walls

ceiling: {material: ceiling_paint}

start: {x: room_width / 2 - 0.75, y: 0.8, yaw_deg: 90}   # facing the desks

poses:
  behind_desks: {x: room_width / 2, y: room_depth - 1.0, yaw_deg: -90}
