# The paper's Fig. 2(e): from the start camera, translate 50 along X and Z.
# Extrinsics (world-to-camera) as in the paper: the end key is T . Ms with Ms = I.
keyframes:
  - extrinsic: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
  - extrinsic: [[1, 0, 0, 50], [0, 1, 0, 0], [0, 0, 1, 50], [0, 0, 0, 1]]
