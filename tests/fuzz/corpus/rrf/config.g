; The kinematic settings of a rotary Delta robot for RepRapFirmware's config.g, written by clavel
; (lengths in mm, angles in degrees; M669 K10: rotary delta kinematics).
M669 K10 U300 L800 H250 R150
