trajectory:
  frames: 10
  seed: 3
render:
  width: 64
