# LMI Gocator 3520 (paper Table I), written out device by device; the same as the built-in preset
# `gocator3520`. Units: lengths in metres, angles in degrees. Format: docs/sensors.md.
name: gocator3520
delta_min: 0.00008        # 0.08 mm, finest point spacing the sensor resolves
fusion: any               # visible = projector AND (camera_left OR camera_right)
frustum:                  # shared by the three devices
  fov_x_deg: 30
  fov_y_deg: 40
  z_near: 0.280
  z_far: 0.430
  res_x: 1944
  res_y: 2592
projector:
  pose: {position: [0, 0, 0]}
cameras:
  # Baseline 180 mm; each camera turned by the 14 deg vergence about its own y axis towards the
  # projector axis, which the camera axes cross at z = 0.09 / tan(14 deg) = 361 mm.
  - name: camera_left
    pose: {position: [-0.090, 0, 0], rpy_deg: [0, 14, 0]}
  - name: camera_right
    pose: {position: [0.090, 0, 0], rpy_deg: [0, -14, 0]}
