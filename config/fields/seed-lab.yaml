# The seed's training field (Stulp 2007, App. B.3): 10.4 m x 6.4 m, the area
# its two ceiling cameras covered. Line, goal and circle sizes follow the MSL
# rules of the time scaled to this field; the area widths and the run-off are
# assumed (the seed gives only the outer size).
name: seed-lab
length_m: 10.4              # seed App. B.3
width_m: 6.4                # seed App. B.3
line_width_m: 0.125         # MSL rules
centre_circle_radius_m: 1.0 # assumed: MSL fields of that size used a 2 m diameter circle
goal_width_m: 2.0           # MSL rules
goal_depth_m: 0.5           # MSL rules (>= 0.5)
goal_height_m: 1.0          # MSL rules
post_size_m: 0.125          # MSL rules (as wide as a line)
goal_area_depth_m: 0.5      # assumed
goal_area_width_m: 3.0      # assumed
penalty_area_depth_m: 1.5   # assumed
penalty_area_width_m: 5.0   # assumed
penalty_mark_distance_m: 2.0 # assumed
corner_arc_radius_m: 0.5    # assumed
boundary_m: 0.8             # assumed run-off to the barrier
