kinematics:


























x: 1