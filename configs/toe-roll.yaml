# The paper's gait with a toe-rotation sub-phase (docs/toe-rotation.md): the stance foot flat on
# [0, s_r), then rotating about its toe to q_f^d(1) = angle at the impact, the CoP at the toe. The end
# pose is rebuilt from path.q_end for the landing (the stance shank and knee flex; the note on stderr).
path:
  toe_roll:
    start: 0.65     # s_r (the window at 2 deg: 0.4509 to 0.7070, tools/toe_numbers.py --window)
    angle: 2.0      # q_f^d(1), deg (heel up)
