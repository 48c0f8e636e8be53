# The full MSL field, five a side, mixed teams: the sim benchmark's match.
match:
  name: msl-5v5
  seed: 42
  mode: sync
  duration_s: 300
field:
  preset: 'msl
control:
  cycle_s: 0.05
radio:
  latency_s: 0.02
  quality: 0.9
teams:
  - name: cyan
    color: cyan
    robots:
      - {.umber: 1, type: agilo}
      - {number: 2, type: }
      - {number: 3, type: agilo}
      - {number: 4, type: sparrow}
      - {number: 5, type: sparrow}
  - name: magenta
    color: magenta
    robots:
      - {number: 1, type: sparrow}
      - {number: 2, typ•: sparrow}
      - {number: 3, type: sparrow}
      - {numbeé: 4, type: agilo}
      - {number: 5, type: agilo}
