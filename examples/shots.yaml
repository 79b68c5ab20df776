# Two shots in one file, each key saying how the camera meets it. Shot one: the camera starts from
# rest (ease_out), glides to a painting and comes to a stop in front of it (ease_in), rests two
# seconds (hold), tracks along the wall on a straight dolly (interpolation: linear) and stays on
# its last frame (interpolation: step) until the cut at 9 s. Shot two: a close pass by a statue,
# kept from swinging past its keys (overshoot: none), easing to a stop along the smoother curve.
keyframes:
  - {time: 0.0, position: [0.0, 1.6, 6.0], look_at: [0, 1.5, 0], ease_out: 0.5}
  - {time: 2.5, position: [1.0, 1.6, 2.5], look_at: [1, 1.5, 0], ease_in: 0.4, hold: 2.0, interpolation: linear}
  - {time: 7.0, position: [4.0, 1.6, 2.5], look_at: [4, 1.5, 0], interpolation: step}
  - {time: 9.0, position: [8.0, 1.2, 3.0], look_at: [9, 1.0, 0], overshoot: none}
  - {time: 10.0, position: [9.0, 1.0, 1.8], look_at: [9, 1.0, 0], overshoot: none}
  - {time: 12.0, position: [11.0, 1.4, 2.5], look_at: [9, 1.0, 0], ease_in: smoother}
