# A passive stereo pair without projector: a point is measured only when both cameras see it.
# Baseline 120 mm, vergence 10 deg (axes cross at z = 0.06 / tan(10 deg) = 340 mm).
# Units: metres, degrees. Format: docs/sensors.md.
name: stereo_pair
delta_min: 0.0001
fusion: all
frustum:
  fov_x_deg: 40
  fov_y_deg: 30
  z_near: 0.250
  z_far: 0.450
  res_x: 2448
  res_y: 2048
cameras:
  - name: camera_left
    pose: {position: [-0.060, 0, 0], rpy_deg: [0, 10, 0]}
  - name: camera_right
    pose: {position: [0.060, 0, 0], rpy_deg: [0, -10, 0]}
