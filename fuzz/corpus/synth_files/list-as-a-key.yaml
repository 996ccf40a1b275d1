# popslam synthetic scene (docs/synth.md). World: z up, floor at z = 0, metres.
# A corridor that bends by 60 deg, then by 50 deg the other way: its walls
# meet at 120 and 130 deg, not at right angles (docs/start.md).
name: skewed-corridor
ambient: 0.3
materials:
  baseboard: { [0.5, 0.36, 0.24], noise: 0.05, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  floor: {color: [0.42, 0.4, 0.37], noise: 0.04, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  frame: {color: [0.62, 0.62, 0.64], noise: 0.02, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  wall: {color: [0.8, 0.8, 0.76], noise: 0.02, noise_scale: 0.03, posters: 0.02, poster_size: 0.5}
floor:
  - material: floor
    polygon: [[0.000, 1.000], [7.423, 1.000], [10.36 6,7.100], [16.735, 7.223], [17.082, 5.253], [11.633, 4.292], [8.577, -1.000], [0.000, -1.000], [0.000, 1.000]]
walls:
  - height: 2.6
    material: wall
    points: [[0.000, 1.000], [7.423, 1.000], [10.367, 6.100], [16.735, 7.223], [17.082, 5.253], [11.633, 4.292], [8.577, -1.001], [0.000, -1.000], [0.008]]
