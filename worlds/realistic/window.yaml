# The realistic variant of ../window.yaml (generated from it; keep the two in step):
# baked lighting (soft shadows, twelve diffuse bounces, glossy reflection), skirting
# boards, door architraves, ceiling light fixtures, glossy floor tiles.
# A corridor with windows in its south wall looking onto an outdoor backdrop.
# Windows are not frontiers (the robot cannot pass); their frames, the paint
# seam on the north wall, the end corners and a closed door are non-frontier
# vertical edges.
name: window

parameters:
  corridor_width: {value: 2.2, min: 1.8, max: 2.5}
  window_width: {value: 1.2, min: 1.0, max: 1.5}
  sill_height: {value: 0.9, min: 0.8, max: 1.0}
  window_spacing: {value: 3.5, min: 3.0, max: 3.8}

materials:
  skirting_paint: {kind: painted, color: [0.93, 0.93, 0.91], contrast: 0.02}
  fixture_white: {kind: painted, color: [1.0, 1.0, 1.0], contrast: 0.0}
  wall_paint: {kind: painted, color: [0.82, 0.80, 0.75], contrast: 0.03, scale: 2.0}
  wall_paint_green: {kind: painted, color: [0.74, 0.80, 0.72], contrast: 0.03, scale: 2.0}
  floor_tiles: {kind: tiles, color: [0.66, 0.64, 0.60], color2: [0.40, 0.38, 0.36], scale: 0.4, contrast: 0.1, specular: 0.12, shininess: 40}
  ceiling_paint: {kind: painted, color: [0.92, 0.92, 0.90], contrast: 0.02, scale: 2.0}
  outside: {kind: outdoor, color: [0.55, 0.70, 0.90], color2: [0.30, 0.45, 0.25], scale: 10.0, contrast: 0.5, emission: [1.2, 1.2, 1.2]}
  frame_paint: {kind: painted, color: [0.95, 0.95, 0.95], contrast: 0.02}
  door_wood: {kind: wood, color: [0.55, 0.38, 0.22], color2: [0.42, 0.28, 0.15], scale: 0.3, contrast: 0.3}

walls:
  - name: south                 # the window wall
    points: [[0, 0], [12, 0]]
    thickness: 0.2
    height: 2.5
    material: wall_paint
  - name: north_west
    points: [[0, corridor_width], [6, corridor_width]]
    thickness: 0.15
    height: 2.5
    material: wall_paint
  - name: north_east            # seam with north_west at x = 6
    points: [[6, corridor_width], [12, corridor_width]]
    thickness: 0.15
    height: 2.5
    material: wall_paint_green
  - name: west_end
    points: [[0, 0], [0, corridor_width]]
    thickness: 0.15
    height: 2.5
    material: wall_paint
  - name: east_end
    points: [[12, 0], [12, corridor_width]]
    thickness: 0.15
    height: 2.5
    material: wall_paint

doors:
  - {name: janitor_door, wall: north_east, segment: 0, offset: 3.0, width: 0.9, height: 2.05,
     open_deg: 0, material: door_wood, frame_material: frame_paint}

windows:
  - {name: window_1, wall: south, segment: 0, offset: 6 - window_spacing, width: window_width,
     sill: sill_height, height: 1.2, frame_width: 0.05, backdrop_distance: 3.0,
     material: outside, frame_material: frame_paint}
  - {name: window_2, wall: south, segment: 0, offset: 6, width: window_width,
     sill: sill_height, height: 1.2, frame_width: 0.05, backdrop_distance: 3.0,
     material: outside, frame_material: frame_paint}
  - {name: window_3, wall: south, segment: 0, offset: 6 + window_spacing, width: window_width,
     sill: sill_height, height: 1.2, frame_width: 0.05, backdrop_distance: 3.0,
     material: outside, frame_material: frame_paint}

skirting: {height: 0.1, depth: 0.015, material: skirting_paint}
architrave: {width: 0.07, depth: 0.015}

lighting:
  model: baked
  ambient: 0.0     # twelve bounces: the rest of the light is negligible (DESIGN §3.6)
  bounces: 12
  lights:
    - {type: point, position: [3, corridor_width / 2, 2.4], range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: point, position: [9, corridor_width / 2, 2.4], range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: directional, direction: [0.3, 0.6, -1], color: [1.0, 0.97, 0.9], intensity: 0.3}

floor: {material: floor_tiles}   # polygon: bounding box of the walls

ceiling: {enabled: true, height: 2.5, material: ceiling_paint}

start: {x: 1.0, y: corridor_width / 2, yaw_deg: -20}   # looking along the windows

poses:
  facing_window: {x: 6, y: corridor_width - 0.6, yaw_deg: -90}
