# popslam synthetic scene (docs/synth.md). World: z up, floor at z = 0, metres.
name: loop60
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
    polygon: [[-1, -1], [16, -1], [16, 1], [-1, 1], [-1, -1]]
  - material: floor
    polygon: [[-1, 14], [16, 14], [16, 16], [-1, 16], [-1, 14]]
  - material: floor
    polygon: [[-1, 1], [1, 1], [1, 14], [-1, 14], [-1, 1]]
  - material: floor
    polygon: [[14, 1], [16, 1], [16, 14], [14, 14], [14, 1]]
walls:
  - height: 2.6
    material: wall
    points: [[-1, -1], [16, -1], [16, 16], [-1, 16], [-1, -1]]
    baseboard: {height: 0.08, depth: 0.015, material: baseboard}
  - height: 2.6
    material: wall
    points: [[1, 1], [14, 1], [14, 14], [1, 14], [1, 1]]
    baseboard: {height: 0.08, depth: 0.015, material: baseboard}
ceiling:
  height: 2.6
  material: ceiling
boxes:
  - {center: [15.55, 15.55], size: [0.6, 0.6, 1.1], yaw: 0, z0: 0, material: box}
doors:
  - {at: [4, -1], yaw: 0, width: 0.9, height: 2.05, frame: 0.06, depth: 0.03, material: frame, panel_material: door}
  - {at: [10, 1], yaw: 0, width: 0.9, height: 2.05, frame: 0.06, depth: 0.03, material: frame, panel_material: door}
  - {at: [16, 6], yaw: 90, width: 0.9, height: 2.05, frame: 0.06, depth: 0.03, material: frame, panel_material: door}
  - {at: [7, 14], yaw: 0, width: 0.9, height: 2.05, frame: 0.06, depth: 0.03, material: frame, panel_material: door}
  - {at: [-1, 9], yaw: 90, width: 0.9, height: 2.05, frame: 0.06, depth: 0.03, material: frame, panel_material: door}
lights:
  - {position: [1.875, 0, 2.55], intensity: 0.9, radius: 3}
  - {position: [5.625, 0, 2.55], intensity: 0.9, radius: 3}
  - {position: [9.375, 0, 2.55], intensity: 0.9, radius: 3}
  - {position: [13.125, 0, 2.55], intensity: 0.9, radius: 3}
  - {position: [15, 1.875, 2.55], intensity: 0.9, radius: 3}
  - {position: [15, 5.625, 2.55], intensity: 0.9, radius: 3}
  - {position: [15, 9.375, 2.55], intensity: 0.9, radius: 3}
  - {position: [15, 13.125, 2.55], intensity: 0.9, radius: 3}
  - {position: [13.125, 15, 2.55], intensity: 0.9, radius: 3}
  - {position: [9.375, 15, 2.55], intensity: 0.9, radius: 3}
  - {position: [5.625, 15, 2.55], intensity: 0.9, radius: 3}
  - {position: [1.875, 15, 2.55], intensity: 0.9, radius: 3}
  - {position: [0, 13.125, 2.55], intensity: 0.9, radius: 3}
  - {position: [0, 9.375, 2.55], intensity: 0.9, radius: 3}
  - {position: [0, 5.625, 2.55], intensity: 0.9, radius: 3}
  - {position: [0, 1.875, 2.55], intensity: 0.9, radius: 3}
path:
  corner_radius: 0.8
  yaw_offset: 0
  points: [[7.5, 0], [15, 0], [15, 15], [0, 15], [0, 0], [7.5, 0]]
