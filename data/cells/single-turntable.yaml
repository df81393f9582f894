# A single-arm cell: an ABB IRB 6700-235/2.65 carries the scanner, the part sits on a turntable
# (one external axis); 7 axes (the arm, then the turntable). Format: docs/cell.md.
# Robot data: data/robots (ros-industrial/abb_experimental, Apache-2.0). Metres, degrees.
name: single-turntable
robots:
  - name: scanner_arm
    urdf: ../robots/abb_irb6700_235_265/abb_irb6700_235_265.urdf
    opw: irb6700_235_265
    # deg/s^2, ESTIMATES (ABB/KUKA/FANUC publish no axis accelerations; docs/motion.md):
    # full speed (100, 90, 90, 170, 120, 190 deg/s) in 0.5 s on axes 1-3, 0.35 s on 4-6.
    acceleration_deg: [200, 180, 180, 490, 340, 540]
    base: {position: [0, 0, 0], rpy_deg: [0, 0, 0]}
scanner:
  robot: scanner_arm
  T_tool0_scanner: {position: [0, 0, 0.14], rpy_deg: [0, 0, 0]}
  box: {size: [0.25, 0.12, 0.15], pose: {position: [0, 0, 0.075]}}
part:
  turntable:
    pose: {position: [1.6, 0, 0.7], rpy_deg: [0, 0, 0]}   # the table top; turns about its z
    limits_deg: [-180, 180]
    speed_deg: 90
    acceleration_deg: 180     # estimate: full speed in 0.5 s
    radius: 0.3
    thickness: 0.05
    T_table_part: {position: [0, 0, 0.1]}   # a 200 mm part centred 100 mm above the table top
home: [0, -40, 20, 0, 0, 0,  0]
obstacles:
  floor: {z: 0, size: 12, thickness: 0.05}
  boxes:
    - name: turntable_pedestal
      size: [0.3, 0.3, 0.62]
      pose: {position: [1.6, 0, 0.31]}     # from the floor up to 30 mm below the table disc
