# Drive down the test corridor past the branch opening towards the end
# wall, with the default noisy odometry. tests/sparse_map_gl_test.cc runs it
# as is (textured walls) and with set.wall_contrast = 0 (plain walls).
name: sparse_map_drive
world: corridor.yaml
set: {main_length: 5.5}
frontier_type: corridor
seed: 6
fps: 30
sensor: ideal
trajectory:
  waypoints:
    start: start
    segments:
      - {straight: 2.8, speed: 0.3, accel: 0.5}
