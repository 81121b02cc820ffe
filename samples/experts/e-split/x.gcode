; Expert path for samples/e-split.toml on machines/marlin-dispenser.toml:
; a double X, one X to the corners of each half of the plate, four strokes.
; Valve 20 mm3/s; F160 lays about 1360 mm3. Product origin at machine X60 Y60 Z10.
; Not converged at its own amount, a habit kept on purpose: the two X's meet across the
; bridge between the sub-areas, and their fronts close around the air between them: the
; model gives 15.1 % voids, 90.5 % coverage.
G21 ; millimetres
G90 ; absolute
G0 Z15
; stroke 1
G0 X68 Y68
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X98 Y102 F160
M107 ; valve closes as the head lifts
G0 Z15
; stroke 2
G0 X68 Y102
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X98 Y68 F160
M107 ; valve closes as the head lifts
G0 Z15
; stroke 3
G0 X102 Y68
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X132 Y102 F160
M107 ; valve closes as the head lifts
G0 Z15
; stroke 4
G0 X102 Y102
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X132 Y68 F160
M107 ; valve closes as the head lifts
G0 Z15
