# The paper's Fig. 2(d): from the start camera, rotate 90 degrees about Z.
# Extrinsics (world-to-camera) as in the paper: the end key is T . Ms with Ms = I.
keyframes:
  - extrinsic: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
  - extrinsic: [[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
