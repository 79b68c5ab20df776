# A fly-through: six keys at uneven times, the camera looking at different points of a scene,
# zooming in at the end. The example the README measures with `camlie compare`:
# the curves differ here (piecewise kinks at every key, catmull-rom is C1, c2 is C2).
up: [0, 1, 0]
keyframes:
  - {time: 0.0, position: [-8, 2.0, 8], look_at: [0, 1, 0], fov: 55}
  - {time: 2.0, position: [-2, 1.6, 6], look_at: [1, 1, -1], fov: 55}
  - {time: 3.5, position: [3, 1.4, 3], look_at: [4, 1.2, -3], fov: 50}
  - {time: 6.0, position: [6, 2.5, -2], look_at: [0, 0.5, -4], fov: 50}
  - {time: 8.0, position: [1, 4.0, -7], look_at: [0, 1, 0], fov: 45}
  - {time: 11.0, position: [-6, 6.0, -3], look_at: [0, 1, 0], fov: 35}
