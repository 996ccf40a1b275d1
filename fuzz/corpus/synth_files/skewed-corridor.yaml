# popslam synthetic scene (docs/synth.md). World: z up, floor at z = 0, metres.
# A corridor that bends by 60 deg, then by 50 deg the other way: its walls
# meet at 120 and 130 deg, not at right angles (docs/start.md).
name: skewed-corridor
ambient: 0.3
materials:
  baseboard: {color: [0.25, 0.25, 0.27], noise: 0.02, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  box: {color: [0.55, 0.5, 0.42], noise: 0.03, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  ceiling: {color: [0.88, 0.88, 0.88], noise: 0.01, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  door: {color: [0.5, 0.36, 0.24], noise: 0.05, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  floor: {color: [0.42, 0.4, 0.37], noise: 0.04, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  frame: {color: [0.62, 0.62, 0.64], noise: 0.02, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  wall: {color: [0.8, 0.8, 0.76], noise: 0.02, noise_scale: 0.03, posters: 0.02, poster_size: 0.5}
floor:
  - material: floor
    polygon: [[0.000, 1.000], [7.423, 1.000], [10.367, 6.100], [16.735, 7.223], [17.082, 5.253], [11.633, 4.292], [8.577, -1.000], [0.000, -1.000], [0.000, 1.000]]
walls:
  - height: 2.6
    material: wall
    points: [[0.000, 1.000], [7.423, 1.000], [10.367, 6.100], [16.735, 7.223], [17.082, 5.253], [11.633, 4.292], [8.577, -1.000], [0.000, -1.000], [0.000, 1.000]]
    baseboard: {height: 0.08, depth: 0.015, material: baseboard}
ceiling:
  height: 2.6
  material: ceiling
boxes:
  []
doors:
  - {at: [3.5, 1], yaw: 0, width: 0.9, height: 2.05, frame: 0.06, depth: 0.03, material: frame, panel_material: door}
  - {at: [5.5, -1], yaw: 0, width: 0.9, height: 2.05, frame: 0.06, depth: 0.03, material: frame, panel_material: door}
lights:
  - {position: [2, 0, 2.55], intensity: 0.9, radius: 3}
  - {position: [6, 0, 2.55], intensity: 0.9, radius: 3}
  - {position: [9.5, 2.6, 2.55], intensity: 0.9, radius: 3}
  - {position: [11, 5.2, 2.55], intensity: 0.9, radius: 3}
  - {position: [13.5, 5.6, 2.55], intensity: 0.9, radius: 3}
  - {position: [17, 6.2, 2.55], intensity: 0.9, radius: 3}
path:
  corner_radius: 0.8
  yaw_offset: 0
  points: [[1.000, 0.000], [8.000, 0.000], [11.000, 5.196], [16.109, 6.238]]
