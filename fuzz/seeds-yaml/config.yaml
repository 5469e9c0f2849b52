arm:
  reach: !meters 0.5
  joints: [a, b, c]
  limits: {lower: !degrees -90, upper: !radians pi/2}
  home: &h [0, 0.5, 1e-3]
  again: *h
  flag: true
  none: ~
  hex: 0x1f
