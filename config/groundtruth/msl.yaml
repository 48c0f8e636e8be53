# Ground-truth cameras for the full MSL field (18 m x 12 m): four cameras in a
# 2 x 2 grid, 90 degree lenses along the image width, 15 Hz each.
#
# Each camera sees a quarter plus 0.15 m beyond both centre lines: 9.15 m
# along the field, 6.15 m across, at the highest marker (0.7 m). Image width
# along the field (yaw 0): 4.575 m / tan(45 deg) = 4.58 m above the markers;
# across: 3.075 m / tan(36.6 deg) = 4.14 m. So the lens hangs at least
# 0.7 + 4.58 = 5.28 m high: 5.5 m.
name: msl
rate_hz: 15
image_size: [780, 580]
cameras:
  - {position: [-4.5, -3.0, 5.5], yaw_deg: 0, fov_deg: 90, k1: -0.12, k2: 0.01}
  - {position: [-4.5, 3.0, 5.5], yaw_deg: 0, fov_deg: 90, k1: -0.12, k2: 0.01}
  - {position: [4.5, -3.0, 5.5], yaw_deg: 0, fov_deg: 90, k1: -0.12, k2: 0.01}
  - {position: [4.5, 3.0, 5.5], yaw_deg: 0, fov_deg: 90, k1: -0.12, k2: 0.01}
realism:
  noise_sigma: 4.0
  illumination_variation: 0.2
  exposure_s: 0.01
