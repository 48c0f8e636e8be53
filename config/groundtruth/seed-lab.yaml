# Ground-truth cameras for the seed-lab field (10.4 m x 6.4 m): two cameras
# looking straight down, one above each half, 90 degree lenses, 15 Hz each [seed].
#
# Why 4.5 m and not the seed's "about 3 m": the opening angle is along the
# image width (780 px); the height is 580 px, so the vertical half-angle is
# atan(tan(45 deg) * 580/780) = 36.6 deg. Each camera must see its half of
# the field plus 0.15 m beyond the centre line (0.3 m overlap): 5.35 m along
# the field's length, 6.4 m across it, at the highest marker (0.7 m, the
# Sparrow's top). With the image width across the field (yaw 90 deg):
#   across: 3.2 m / tan(45 deg)   = 3.2 m above the markers
#   along:  2.675 m / tan(36.6 deg) = 3.6 m above the markers
# so the lens must be at least 0.7 + 3.6 = 4.3 m high; at 3 m a camera sees
# only 2.3 m x 3.1 m around its centre at marker height. 4.5 m leaves room;
# the barrel distortion (k1 < 0) widens the view a little more at the corners.
# The match loader's coverage check recomputes this for any set-up.
name: seed-lab
rate_hz: 15
image_size: [780, 580]
cameras:
  - {position: [-2.6, 0.0, 4.5], yaw_deg: 90, fov_deg: 90, k1: -0.12, k2: 0.01}
  - {position: [2.6, 0.0, 4.5], yaw_deg: 90, fov_deg: 90, k1: -0.12, k2: 0.01}
realism:
  noise_sigma: 4.0            # grey levels of 255, new every frame
  illumination_variation: 0.2 # +-20 % across the field
  exposure_s: 0.01            # a robot at 2 m/s smears 2 cm
