# popslam synthetic scene (docs/synth.md). World: z up, floor at z = 0, metres.
name: office
ambient: 0.3
materials:
  baseboard: {color: [0.25, 0.25, 0.27], noise: 0.02, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  box: {color: [0.55, 0.5, 0.42], noise: 0.03, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  cabinet: {color: [0.7, 0.68, 0.62], noise: 0.02, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  ceiling: {color: [0.88, 0.88, 0.88], noise: 0.01, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  desk: {color: [0.45, 0.32, 0.2], noise: 0.02, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  door: {color: [0.5, 0.36, 0.24], noise: 0.05, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  floor: {color: [0.42, 0.4, 0.37], noise: 0.04, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  frame: {color: [0.62, 0.62, 0.64], noise: 0.02, noise_scale: 0.03, posters: 0, poster_size: 0.5}
  wall: {color: [0.8, 0.8, 0.76], noise: 0.02, noise_scale: 0.03, posters: 0.08, poster_size: 0.5}
floor:
  - material: floor
    polygon: [[0, 0], [6, 0], [6, 5], [0, 5], [0, 0]]
walls:
  - height: 2.7
    material: wall
    points: [[0, 0], [6, 0], [6, 5], [0, 5], [0, 0]]
    baseboard: {height: 0.08, depth: 0.015, material: baseboard}
ceiling:
  height: 2.7
  material: ceiling
boxes:
  - {center: [0.3, 2.5], size: [0.5, 1.6, 1.9], yaw: 0, z0: 0, material: cabinet}
  - {center: [5.7, 1], size: [0.5, 1, 1.1], yaw: 0, z0: 0, material: cabinet}
  - {center: [3, 4.55], size: [1.6, 0.8, 0.75], yaw: 0, z0: 0, material: desk}
  - {center: [3, 2.5], size: [0.4, 0.4, 2.7], yaw: 0, z0: 0, material: wall}
doors:
  - {at: [1.5, 0], yaw: 0, width: 0.9, height: 2.05, frame: 0.06, depth: 0.03, material: frame, panel_material: door}
lights:
  - {position: [1.5, 1.25, 2.65], intensity: 0.7, radius: 3}
  - {position: [4.5, 1.25, 2.65], intensity: 0.7, radius: 3}
  - {position: [1.5, 3.75, 2.65], intensity: 0.7, radius: 3}
  - {position: [4.5, 3.75, 2.65], intensity: 0.7, radius: 3}
path:
  corner_radius: 0.6
  yaw_offset: 0
  points: [[3, 1.2], [4.7, 1.2], [4.7, 3.2], [1.3, 3.2], [1.3, 1.2], [3, 1.2]]
