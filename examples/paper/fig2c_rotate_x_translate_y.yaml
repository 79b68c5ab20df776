# The paper's Fig. 2(c): from the start camera, rotate 90 degrees about X and translate 50 along Y (centres on a circular arc).
# Extrinsics (world-to-camera) as in the paper: the end key is T . Ms with Ms = I.
keyframes:
  - extrinsic: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
  - extrinsic: [[1, 0, 0, 0], [0, 0, -1, 50], [0, 1, 0, 0], [0, 0, 0, 1]]
