# The paper's Fig. 2(g): from the start camera, rotate 90 degrees about Z and translate 50 along Y and Z.
# Extrinsics (world-to-camera) as in the paper: the end key is T . Ms with Ms = I.
keyframes:
  - extrinsic: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
  - extrinsic: [[0, -1, 0, 0], [1, 0, 0, 50], [0, 0, 1, 50], [0, 0, 0, 1]]
