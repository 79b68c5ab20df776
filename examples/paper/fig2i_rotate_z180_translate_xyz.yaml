# The paper's Fig. 2(i): from the start camera, rotate 180 degrees about Z and translate 50 along X, Y and Z (a 180-degree tie: camlie warns and picks the turn by its rule).
# Extrinsics (world-to-camera) as in the paper: the end key is T . Ms with Ms = I.
keyframes:
  - extrinsic: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
  - extrinsic: [[-1, 0, 0, 50], [0, -1, 0, 50], [0, 0, 1, 50], [0, 0, 0, 1]]
