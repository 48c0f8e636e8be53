field: {preset: msl, width_m: 1.0}
teams: [{robots: []}, {robots: []}]
