# The paper's gait with a toe-rotation sub-phase (docs/toe-rotation.md): the stance foot flat on
# [0, s_r), then rotating about its toe to q_f^d(1) = angle at the impact, the CoP at the toe. The end
# pose is rebuilt from path.q_end for the landing (the stance shank and knee flex; the note on stderr).
path:
  toe_roll:
    start: 0.7      # s_r
    angle: 2.0      # q_f^d(1), deg (heel up)
