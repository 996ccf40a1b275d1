# popslam synthetic scene (docs/synth.md). World: z up, floor at z = 0, metres.
name: corridor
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
    polygon: [[0, -1], [20, -1], [20, 1], [0, 1], [0, -1]]
walls:
  - height: 2.6
    material: wall
    points: [[0, -1], [20, -1], [20, 1], [0, 1], [0, -1]]
    baseboard: {height: 0.08, depth: 0.015, material: baseboard}
ceiling:
  height: 2.6
  material: ceiling
boxes:
  []
doors:
  - {at: [4, 1], yaw: 0, width: 0.9, height: 2.05, frame: 0.06, depth: 0.03, material: frame, panel_material: door}
  - {at: [9.5, 1], yaw: 0, width: 0.9, height: 2.05, frame: 0.06, depth: 0.03, material: frame, panel_material: door}
  - {at: [15, 1], yaw: 0, width: 0.9, height: 2.05, frame: 0.06, depth: 0.03, material: frame, panel_material: door}
  - {at: [6.5, -1], yaw: 0, width: 0.9, height: 2.05, frame: 0.06, depth: 0.03, material: frame, panel_material: door}
  - {at: [12.5, -1], yaw: 0, width: 0.9, height: 2.05, frame: 0.06, depth: 0.03, material: frame, panel_material: door}
  - {at: [17.5, -1], yaw: 0, width: 0.9, height: 2.05, frame: 0.06, depth: 0.03, material: frame, panel_material: door}
lights:
  - {position: [2, 0, 2.55], intensity: 0.9, radius: 3}
  - {position: [6, 0, 2.55], intensity: 0.9, radius: 3}
  - {position: [10, 0, 2.55], intensity: 0.9, radius: 3}
  - {position: [14, 0, 2.55], intensity: 0.9, radius: 3}
  - {position: [18, 0, 2.55], intensity: 0.9, radius: 3}
path:
  corner_radius: 0.8
  yaw_offset: 0
  points: [[1, 0], [19, 0]]
