# A FANUC cell: an M-20iA carries the scanner, the part sits on a fixed pedestal table; 6 axes.
# Programs: FANUC TP (.ls, joint representation J3 = q3 - q2). Format: docs/cell.md. Robot data:
# data/robots/fanuc_m20ia (ros-industrial/fanuc, BSD-3-Clause). Metres, degrees.
name: fanuc-fixed
controller: fanuc
capture_trigger: {output: 1, pulse_s: 0.1, settle_s: 0.2, wait_s: 0.8, done_input: 0}
robots:
  - name: scanner_arm
    urdf: ../robots/fanuc_m20ia/fanuc_m20ia.urdf
    opw: m20ia
    # deg/s^2, ESTIMATES (ABB/KUKA/FANUC publish no axis accelerations; docs/motion.md):
    # full speed (195, 175, 180, 360, 360, 550 deg/s) in 0.35 s on axes 1-3, 0.25 s on 4-6.
    acceleration_deg: [560, 500, 510, 1440, 1440, 2200]
    # Soft limits (the controller's joint stroke limits, degrees): J2 <= 90 (the upper arm never
    # below horizontal) and J3 >= -100 (no overhead flip); without them RRT-Connect failed legs
    # into contorted configurations under the part (docs/cell.md).
    limits_deg: [[-170, 170], [-100, 90], [-100, 273.12], [-200, 200], [-140, 140], [-270, 270]]
    base: {position: [0, 0, 0], rpy_deg: [0, 0, 0]}
scanner:
  robot: scanner_arm
  T_tool0_scanner: {position: [0, 0, 0.14], rpy_deg: [0, 0, 0]}
  box: {size: [0.25, 0.12, 0.15], pose: {position: [0, 0, 0.075]}}
part:
  table: {position: [0.95, 0, 1.2], rpy_deg: [0, 0, 0]}   # world_T_part: the part's centre
home: [0, -30, -20, 0, -70, 0]    # leaning back, the scanner 0.5 m from the part, looking at it
obstacles:
  floor: {z: 0, size: 12, thickness: 0.05}
  boxes:
    - name: table_top                      # 0.3 m square, 40 mm thick, 110 mm below the centre
      size: [0.3, 0.3, 0.04]
      pose: {position: [0.95, 0, 1.07]}
    - name: table_post
      size: [0.12, 0.12, 1.05]
      pose: {position: [0.95, 0, 0.525]}   # from the floor up to the table top
