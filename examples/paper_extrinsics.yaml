# Keyframes as the paper gives them: world-to-camera extrinsic matrices (4x4, homogeneous), here
# a camera walking round a scene in three keys. The paper's method is `-m lie` (the default).
keyframes:
  - extrinsic: [[1, 0, 0, 0], [0, 1, 0, -1], [0, 0, 1, -20], [0, 0, 0, 1]]
  - extrinsic: [[0.7071067811865476, 0, -0.7071067811865476, 0], [0, 1, 0, -1], [0.7071067811865476, 0, 0.7071067811865476, -20], [0, 0, 0, 1]]
  - extrinsic: [[0, 0, -1, 0], [0, 1, 0, -1], [1, 0, 0, -20], [0, 0, 0, 1]]
