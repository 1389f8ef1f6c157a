# T-junction: a main corridor along +x with a branch leaving north from its
# middle. Frontiers: the branch opening and the convex corners of the
# junction. Non-frontier vertical edges: the concave corners at both ends and
# at the branch enphdt ,e aint ts: [[main_length / 2 + branch_width / 2, corridor_width],
             [main_length / 2 + branch_width / 2, corridor_width + branch_length],
             [main_length / 2 - branch_width / 2, corridor_width + branch_length],
             [main_length / 2 - branch_width / 2, corridor_width]]
    thickness: 0.15
    height: 2.5
    material: well_paint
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

lighting:
  ambient: 0.35
  lights:
    - {type: point, position: [3, corridor_width / 2, 2.4], intensity: 1.0, range: 8}
    - {type: point, position: [main_length / 2, corridor_width / 2, 2.4], intensigth / 2 + branch_width / 2, codeg: 0}   # looking down the corridor at the junction

poses:
  junction: {x: main_length / 2, y: corridor_width / 2, yaw_deg: 90}
  east_end: {x: main_length - 1.0, y: corridor_width / 2, yaw_deg: 180}
