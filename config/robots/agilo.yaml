# AGILO RoboCuppers robot: a customised ActivMedia Pioneer I with a ROBOTEQ
# AX2550 motor board (seed App. B.1). Where a number comes from:
#   [seed]     the dissertation (Stulp 2007) says so
#   [msl]      the MSL rules bound it
#   [assumed]  our choice for a robot of this build; measure and override
name: agilo
description: differential drive, V guide rail with rollers, spring kicker, fixed 90 deg forward camera
body:
  length_m: 0.45      # [assumed] Pioneer I footprint with the kicker
  width_m: 0.38       # [assumed]
  chamfer_m: 0.03     # [assumed]
  height_m: 0.60      # [assumed] top-marker height, within [msl] 0.4-0.8 m
  mass_kg: 12.0       # [assumed] Pioneer I base plus laptop, camera and kicker
handler:
  kind: guide_rail    # [seed] ball guide rail (the seed's is passive; the rollers below are ours)
  depth_m: 0.06       # [msl] the ball may enter the hull by <= 1/3 of its diameter (0.073 m)
  mouth_m: 0.30       # [assumed] opening between the rail tips
  throat_m: 0.14      # [assumed] flat kicker plate between the rail arms
  grip_mps2: 2.5      # [assumed] rollers over the plate: a passive rail (0) loses the ball in any
                      # turn (docs/learning.md, dribbleBall); the dribble turns within 60 % of this
drive:                # [seed] motor command [v, omega], differential drive
  max_speed_mps: 1.6          # [assumed]
  max_reverse_speed_mps: 0.8  # [assumed]
  max_accel_mps2: 1.2         # [assumed] heavy base, modest motors
  max_decel_mps2: 2.0         # [assumed]
  max_omega_radps: 3.0        # [assumed]
  max_alpha_radps2: 6.0       # [assumed]
  response_lag_s: 0.12        # [assumed] slow motor-board velocity loop
  lateral_grip_mps2: 6.0      # [assumed]
  command_noise_rel: 0.04     # [assumed]
kicker:
  max_speed_mps: 3.5  # [assumed] spring kicker [seed]
  reload_s: 1.0       # [assumed] re-tensioning the spring
  reach_m: 0.06       # [assumed]
camera:
  fov_deg: 90.0       # [seed] fixed forward colour camera, 90 deg lens
  range_m: 6.0        # [assumed]
  pan_limit_deg: 0.0  # [seed] fixed camera
  pan_speed_dps: 0.0
perception:
  own_position_sigma_m: 0.09   # [seed] Ch. 7.4.1
  own_heading_sigma_rad: 0.05  # [assumed]
  teammate_sigma_m: 0.25       # [seed] Ch. 7.4.1
  opponent_sigma_m: 0.25       # [assumed] as for teammates
  ball_sigma_m: 0.22           # [seed] Ch. 7.4.1
  correlation_time_s: 1.0      # [assumed]
  false_negative_rate: 0.05    # [assumed]
  delay_s: 0.06                # [assumed] frame grab and image processing
  odometry_sigma_rel: 0.05     # [assumed]
range_sensors:
  ray_count: 0        # [seed] no sensors besides camera and odometry
