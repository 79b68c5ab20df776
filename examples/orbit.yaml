# An orbit: four keys on a circle of radius 5 around an object at the origin, 90 degrees apart,
# each aimed at the object; `--loop` closes the circle. With `lie` the camera stays on the circle
# and on target between keys (the keys lie on one screw, so every curve keeps it); `quaternion`
# cuts the corners (radius 3.54 at mid-segment with --curve piecewise) and drifts off target.
up: [0, 1, 0]
keyframes:
  - {time: 0, position: [5, 1.5, 0], look_at: [0, 0, 0], fov: 45}
  - {time: 2, position: [0, 1.5, -5], look_at: [0, 0, 0], fov: 45}
  - {time: 4, position: [-5, 1.5, 0], look_at: [0, 0, 0], fov: 45}
  - {time: 6, position: [0, 1.5, 5], look_at: [0, 0, 0], fov: 45}
