kinematics:
  parallel_delta: [
    crank_mm: 70
