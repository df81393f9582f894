# The reference two-arm cell (SPEC 11): an ABB IRB 6700-235/2.65 carries the scanner, an ABB
# IRB 4600-60/2.05 holds the part; 12 axes (the part arm first, then the scanner arm).
# Format: docs/cell.md. Robot data: data/robots (ros-industrial/abb_experimental, Apache-2.0).
# Lengths in metres, angles in degrees.
name: abb-dual
robots:
  - name: part_arm
    urdf: ../robots/abb_irb4600_60_205/abb_irb4600_60_205.urdf
    opw: irb4600_60_205
    # deg/s^2, ESTIMATES (ABB/KUKA/FANUC publish no axis accelerations; docs/motion.md):
    # full speed (175, 175, 175, 250, 250, 360 deg/s) in 0.4 s on axes 1-3, 0.3 s on 4-6.
    acceleration_deg: [440, 440, 440, 830, 830, 1200]
    base: {position: [0, 0, 0], rpy_deg: [0, 0, 0]}
  - name: scanner_arm
    urdf: ../robots/abb_irb6700_235_265/abb_irb6700_235_265.urdf
    opw: irb6700_235_265
    # deg/s^2, ESTIMATES (ABB/KUKA/FANUC publish no axis accelerations; docs/motion.md):
    # full speed (100, 90, 90, 170, 120, 190 deg/s) in 0.5 s on axes 1-3, 0.35 s on 4-6.
    acceleration_deg: [200, 180, 180, 490, 340, 540]
    base: {position: [2.6, 0, 0], rpy_deg: [0, 0, 180]}   # facing the part arm
scanner:
  robot: scanner_arm
  # Optical axis along tool0 z; the scanner frame (projector focal point) 140 mm out of the flange.
  T_tool0_scanner: {position: [0, 0, 0.14], rpy_deg: [0, 0, 0]}
  box: {size: [0.25, 0.12, 0.15], pose: {position: [0, 0, 0.075]}}
part:
  robot: part_arm
  # The part frame 150 mm out of the flange (a 200 mm part clears the flange by 50 mm).
  T_tool0_part: {position: [0, 0, 0.15], rpy_deg: [0, 0, 0]}
# What the programs command and the timing model assumes (docs/motion.md): 100 % of every
# axis' speed and acceleration, zones at the waypoints inside a leg, fine at captures.
motion: {speed_percent: 100, acceleration_percent: 100, blend: true}
home: [0, -30, 30, 0, 0, 0,   0, -40, 20, 0, 0, 0]
obstacles:
  floor: {z: 0, size: 12, thickness: 0.05}
sampling:
  center: [1.1, 0, 1.3]          # the part arm's tool0 position, box centre (world)
  size: [0.5, 0.5, 0.5]
  rpy_deg: [0, 90, 0]            # nominal tool0 orientation: z (the flange axis) along +x
  range_deg: [60, 60, 180]       # +- about tool0 x, y, z
