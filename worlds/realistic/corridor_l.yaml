# The realistic variant of ../corridor_l.yaml (generated from it; keep the two in step):
# baked lighting (soft shadows, twelve diffuse bounces, glossy reflection), skirting
# boards, door architraves, ceiling light fixtures, glossy floor tiles.
# L corridor: a leg along +x that turns left (+y) at its far end. Frontier:
# the convex inner corner hiding the second leg. Non-frontier vertical edges:
# the concave outer corner, the end-wall corners, the paint seam on the
# outer wall at x = 5 and a closed door in the second leg.
name: corridor_l

parameters:
  corridor_width: {value: 1.8, min: 1.6, max: 2.2}
  leg1_length: {value: 10.0, min: 8.0, max: 12.0}
  leg2_length: {value: 8.0, min: 6.0, max: 10.0}

materials:
  skirting_paint: {kind: painted, color: [0.93, 0.93, 0.91], contrast: 0.02}
  fixture_white: {kind: painted, color: [1.0, 1.0, 1.0], contrast: 0.0}
  wall_paint: {kind: painted, color: [0.82, 0.80, 0.75], contrast: 0.03, scale: 2.0}
  wall_paint_blue: {kind: painted, color: [0.70, 0.76, 0.82], contrast: 0.04, scale: 2.0}
  floor_wood: {kind: wood, color: [0.60, 0.45, 0.30], color2: [0.48, 0.34, 0.21], scale: 0.25, contrast: 0.2}
  ceiling_paint: {kind: painted, color: [0.92, 0.92, 0.90], contrast: 0.02, scale: 2.0}
  door_wood: {kind: wood, color: [0.55, 0.38, 0.22], color2: [0.42, 0.28, 0.15], scale: 0.3, contrast: 0.3}
  frame_paint: {kind: painted, color: [0.95, 0.95, 0.95], contrast: 0.02}

walls:
  - name: outer_west
    points: [[0, 0], [5, 0]]
    thickness: 0.15
    height: 2.5
    material: wall_paint
  - name: outer_east            # seam with outer_west at (5, 0)
    points: [[5, 0], [leg1_length, 0], [leg1_length, leg2_length]]
    thickness: 0.15
    height: 2.5
    material: wall_paint_blue
  - name: inner                 # its vertex is the convex corner
    points: [[0, corridor_width], [leg1_length - corridor_width, corridor_width],
             [leg1_length - corridor_width, leg2_length]]
    thickness: 0.15
    height: 2.5
    material: wall_paint
  - name: west_end
    points: [[0, 0], [0, corridor_width]]
    thickness: 0.15
    height: 2.5
    material: wall_paint
  - name: north_end
    points: [[leg1_length - corridor_width, leg2_length], [leg1_length, leg2_length]]
    thickness: 0.15
    height: 2.5
    material: wall_paint

doors:
  - name: closet_door
    wall: outer_east
    segment: 1
    offset: leg2_length / 2
    width: 0.9
    height: 2.05
    open_deg: 0
    hinge: end
    material: door_wood
    frame_material: frame_paint

skirting: {height: 0.1, depth: 0.015, material: skirting_paint}
architrave: {width: 0.07, depth: 0.015}

lighting:
  model: baked
  ambient: 0.0     # twelve bounces: the rest of the light is negligible (DESIGN §3.6)
  bounces: 12
  lights:
    - {type: point, position: [3, corridor_width / 2, 2.4], range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: point, position: [leg1_length - corridor_width / 2, corridor_width / 2, 2.4], range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}
    - {type: point, position: [leg1_length - corridor_width / 2, leg2_length - 2, 2.4], range: 8, radius: 0.1,
       fixture: {size: [0.6, 0.6], depth: 0.04, material: fixture_white}}

floor:
  polygon: [[0, 0], [leg1_length, 0], [leg1_length, leg2_length],
            [leg1_length - corridor_width, leg2_length],
            [leg1_length - corridor_width, corridor_width], [0, corridor_width]]
  material: floor_wood

ceiling: {material: ceiling_paint}

start: {x: 1.0, y: corridor_width / 2, yaw_deg: 0}   # looking at the turn

poses:
  corner: {x: leg1_length - corridor_width / 2, y: corridor_width / 2, yaw_deg: 90}
