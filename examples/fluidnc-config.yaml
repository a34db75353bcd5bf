# A FluidNC config.yaml (FluidNC 4, from v4.0.0-pre1: motor positions in degrees) of a small
# servo-driven rotary delta (FluidNC's parallel_delta kinematics, its default geometry). clavel
# reads the kinematics section; the rest is FluidNC's. fluidnc3-config.yaml is the same robot for
# FluidNC 3.
name: "Desk delta"
board: "ESP32 Dev Controller V4"

kinematics:
  parallel_delta:
    crank_mm: 70.0
    base_triangle_mm: 179.437
    linkage_mm: 133.5
    end_effector_triangle_mm: 86.603
    kinematic_segment_len_mm: 1.0
    up_degrees: -30.0
    use_servos: true

axes:
  x:
    steps_per_mm: 14  # steps per degree of the arm (FluidNC 4 uses axis x's for all three)
    max_rate_mm_per_min: 2000
  y:
    steps_per_mm: 14
    max_rate_mm_per_min: 2000
  z:
    steps_per_mm: 14
    max_rate_mm_per_min: 2000
