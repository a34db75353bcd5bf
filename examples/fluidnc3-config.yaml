# A FluidNC 3 config.yaml (FluidNC up to v3.9.9; motor positions in radians) of a small
# servo-driven rotary delta (FluidNC's parallel_delta kinematics, its default geometry). FluidNC 4
# refuses homing_mpos_radians, soft_limits and max_z_mm: fluidnc-config.yaml is the same robot
# for it. clavel reads the kinematics section; the rest is FluidNC's.
name: "Desk delta"
board: "ESP32 Dev Controller V4"

kinematics:
  parallel_delta:
    crank_mm: 70.0
    base_triangle_mm: 179.437
    linkage_mm: 133.5
    end_effector_triangle_mm: 86.603
    kinematic_segment_len_mm: 1.0
    homing_mpos_radians: 0.0
    soft_limits: true
    max_z_mm: -110.0
    use_servos: true

axes:
  x:
    steps_per_mm: 800  # steps per radian of the arm
    max_rate_mm_per_min: 2000
  y:
    steps_per_mm: 800  # steps per radian of the arm
    max_rate_mm_per_min: 2000
  z:
    steps_per_mm: 800  # steps per radian of the arm
    max_rate_mm_per_min: 2000
