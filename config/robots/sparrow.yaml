# ULM Sparrows robot (seed Ch. 7.3): differential drive, pneumatic kicker,
# infrared near-range finders, a directed camera on a pan unit turning 180 deg.
# The seed does not know its dynamics ("not known"); they are assumed here to
# make it a really different robot: lighter-footed, quicker to respond, with a
# shallow front pocket and a narrower lens it must point.
#   [seed] the dissertation says so, [msl] rule bound, [assumed] our choice
name: sparrow
description: differential drive, front pocket, pneumatic kicker, panning camera, infrared rangers
body:
  length_m: 0.42      # [assumed]
  width_m: 0.40       # [assumed]
  chamfer_m: 0.08     # [assumed] octagonal body
  height_m: 0.70      # [assumed]
  mass_kg: 20.0       # [assumed]
handler:
  kind: front_pocket  # [assumed] flat kicker plate between two short bumpers
  depth_m: 0.04       # [msl] <= 1/3 ball diameter
  mouth_m: 0.26       # [assumed]
  throat_m: 0.20      # [assumed]
drive:
  max_speed_mps: 2.0          # [assumed]
  max_reverse_speed_mps: 1.5  # [assumed]
  max_accel_mps2: 2.5         # [assumed]
  max_decel_mps2: 3.5         # [assumed]
  max_omega_radps: 4.5        # [assumed]
  max_alpha_radps2: 14.0      # [assumed]
  response_lag_s: 0.05        # [assumed]
  lateral_grip_mps2: 9.0      # [assumed]
  command_noise_rel: 0.03     # [assumed]
kicker:
  max_speed_mps: 5.5  # [assumed] pneumatic kicker [seed]
  reload_s: 2.0       # [assumed] refilling the pressure tank
  reach_m: 0.05       # [assumed]
camera:
  fov_deg: 60.0       # [assumed] directed camera with a narrower lens
  range_m: 7.0        # [assumed]
  pan_limit_deg: 90.0 # [seed] pan unit turning 180 deg in all
  pan_speed_dps: 180.0 # [assumed]
perception:
  own_position_sigma_m: 0.09   # [seed] Ch. 7.4.1 (as for the AGILO)
  own_heading_sigma_rad: 0.05  # [assumed]
  teammate_sigma_m: 0.25       # [seed]
  opponent_sigma_m: 0.25       # [assumed]
  ball_sigma_m: 0.22           # [seed]
  correlation_time_s: 1.0      # [assumed]
  false_negative_rate: 0.05    # [assumed]
  delay_s: 0.08                # [assumed]
  odometry_sigma_rel: 0.04     # [assumed]
range_sensors:
  ray_count: 6        # [seed] infrared near-range finders; count assumed
  range_m: 0.8        # [assumed]
  spread_deg: 180.0   # [assumed]
  sigma_m: 0.01       # [assumed]
