# A KUKA cell: a KR 16-2 carries the scanner, the part sits on a turntable driven as the
# controller's external axis E1; 7 axes (the arm, then the turntable). Programs: KUKA KRL
# (.src + .dat). Format: docs/cell.md. Robot data: data/robots/kuka_kr16_2
# (ros-industrial/kuka_experimental, Apache-2.0). Metres, degrees.
name: kuka-turntable
controller: kuka
capture_trigger: {output: 1, pulse_s: 0.1, settle_s: 0.2, wait_s: 0.8, done_input: 0}
robots:
  - name: scanner_arm
    urdf: ../robots/kuka_kr16_2/kuka_kr16_2.urdf
    opw: kr16_2
    # deg/s^2, ESTIMATES (ABB/KUKA/FANUC publish no axis accelerations; docs/motion.md):
    # full speed (156, 156, 156, 330, 330, 615 deg/s) in 0.35 s on axes 1-3, 0.25 s on 4-6.
    acceleration_deg: [450, 450, 450, 1320, 1320, 2460]
    base: {position: [0, 0, 0], rpy_deg: [0, 0, 0]}
scanner:
  robot: scanner_arm
  T_tool0_scanner: {position: [0, 0, 0.14], rpy_deg: [0, 0, 0]}
  box: {size: [0.25, 0.12, 0.15], pose: {position: [0, 0, 0.075]}}
part:
  turntable:
    pose: {position: [1.1, 0, 0.5], rpy_deg: [0, 0, 0]}   # the table top; turns about its z
    limits_deg: [-180, 180]
    speed_deg: 90
    acceleration_deg: 180     # estimate: full speed in 0.5 s
    radius: 0.25
    thickness: 0.05
    T_table_part: {position: [0, 0, 0.1]}   # a 200 mm part centred 100 mm above the table top
home: [0, -90, 90, 0, 0, 0,  0]             # KUKA HOME (A2 -90, A3 90)
obstacles:
  floor: {z: 0, size: 12, thickness: 0.05}
  boxes:
    - name: turntable_pedestal
      size: [0.3, 0.3, 0.42]
      pose: {position: [1.1, 0, 0.21]}     # from the floor up to 30 mm below the table disc
