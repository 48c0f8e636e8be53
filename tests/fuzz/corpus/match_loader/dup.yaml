teams:
  - {name: a, robots: [{number: 1, type: agilo}, {number: 1, type: agilo}]}
  - {name: b, color: magenta, robots: []}
