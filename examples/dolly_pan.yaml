# A dolly with a pan: the camera travels 10 m forward (along -z, where it looks at first) while
# panning 90 degrees to its left. `quaternion` keeps the track straight; `lie` moves on a screw
# and swings about 2 m sideways, which suits a turn-while-walking shot but not a camera on rails.
# Compare the two with -m quaternion.
keyframes:
  - time: 0
    position: [0, 1.6, 0]
    euler: {angles: [0, 0, 0], order: xyz}
  - time: 5
    position: [0, 1.6, -10]
    euler: {angles: [0, 90, 0], order: xyz}
