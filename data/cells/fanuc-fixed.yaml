# A FANUC cell: an M-20iA carries the scanner, the part sits on a fixed pedestal table; 6 axes.
# Programs: FANUC TP (.ls, joint representation J3 = q3 - q2). Format: docs/cell.md. Robot data:
# data/robots/fanuc_m20ia (ros-industrial/fanuc, BSD-3-Clause). Metres, degrees.
name: fanuc-fixed
controller: fanuc
capture_trigger: {output: 1, pulse_s: 0.1, settle_s: 0.2, wait_s: 1.0, done_input: 0}
robots:
  - name: scanner_arm
    urdf: ../robots/fanuc_m20ia/fanuc_m20ia.urdf
    opw: m20ia
    base: {position: [0, 0, 0], rpy_deg: [0, 0, 0]}
scanner:
  robot: scanner_arm
  T_tool0_scanner: {position: [0, 0, 0.14], rpy_deg: [0, 0, 0]}
  box: {size: [0.25, 0.12, 0.15], pose: {position: [0, 0, 0.075]}}
part:
  table: {position: [0.95, 0, 1.2], rpy_deg: [0, 0, 0]}   # world_T_part: the part's centre
home: [0, 0, 0, 0, -90, 0]                                 # the scanner looking down
obstacles:
  floor: {z: 0, size: 12, thickness: 0.05}
  boxes:
    - name: pedestal_table
      size: [0.12, 0.12, 1.09]
      pose: {position: [0.95, 0, 0.545]}   # a slim post from the floor to 110 mm below the centre
