# popslam synthetic scene (docs/synth.md). World: z up, floor at z = 0, metres.
name: room
ambient: 0.35
materials:
  baseboard: {color: [0.25, 0.25, 0.27], noise: 0.02, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  box: {color: [0.55, 0.5, 0.42], noise: 0.03, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  ceiling: {color: [0.88, 0.88, 0.88], noise: 0.01, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  door: {color: [0.5, 0.36, 0.24], noise: 0.05, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  floor: {color: [0.42, 0.4, 0.37], noise: 0.04, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  frame: {color: [0.62, 0.62, 0.64], noise: 0.02, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  panel: {color: [0.93, 0.93, 0.91], noise: 0.01, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  wall: {color: [0.8, 0.8, 0.76], noise: 0.02, noise_scale: 0.03, posters: 0, poster_size: 0.5}
floor:
  - material: floor
    polygon: [[0, 0], [8, 0], [8, 6], [0, 6], [0, 0]]
walls:
  - height: 2.6
    material: wall
    points: [[0, 0], [8, 0], [8, 6], [0, 6], [0, 0]]
    baseboard: {height: 0.08, depth: 0.015, material: baseboard}
  - height: 1
    material: panel
    points: [[1.8, 3.3], [2.6, 3.9], [3.4, 3.3], [4.2, 3.9], [5, 3.3], [5.8, 3.9], [6.6, 3.3]]
boxes:
  []
doors:
  []
lights:
  - {position: [2.5, 2, 2.5], intensity: 0.9, radius: 3}
  - {position: [5.5, 2, 2.5], intensity: 0.9, radius: 3}
  - {position: [4, 4.5, 2.5], intensity: 0.6, radius: 3}
path:
  corner_radius: 0.8
  yaw_offset: 65
  points: [[1.6, 1.2], [6.6, 1.2]]
