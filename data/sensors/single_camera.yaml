# A single pinhole camera (e.g. a time-of-flight or a laser-line sensor modelled as one device):
# a point is measured when the camera alone sees it. Units: metres, degrees. Format: docs/sensors.md.
name: single_camera
delta_min: 0.0002
cameras:
  - name: camera
    pose:
      position: [0, 0, 0]
      quaternion: {w: 1, x: 0, y: 0, z: 0}
    frustum:
      fov_x_deg: 50
      fov_y_deg: 40
      z_near: 0.200
      z_far: 0.600
      res_x: 1920
      res_y: 1200
