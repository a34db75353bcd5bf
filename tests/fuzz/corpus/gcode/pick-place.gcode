; A pick-and-place move in G-code: run with
;   clavel motion --preset industrial --gcode examples/motion/pick-place.gcode --origin 0,0,-850 --units mm
G21 G90            ; millimetres, absolute
G0 X-152.5 Y0 Z0   ; to the pick point (rapid)
G4 P0.05           ; pick
G1 Z25 F60000      ; up at 1 m/s
G1 X152.5          ; across
G1 Z0              ; down
G4 P0.05           ; place
G2 X-152.5 Y0 I-152.5 J0 F30000   ; back along a half circle, clockwise seen from +z
