robot_types:
  fast: {base: agilo, drive: {max_speed_mps: 3.0}, camera: {fov_deg: 400}}
teams: [{robots: [{number: 1, type: fast}]}, {robots: []}]
