; Expert path for samples/d-inverter-strip.toml on machines/marlin-dispenser.toml:
; three parallel lines along the strip, 3.5 mm apart, each its own stroke.
; Valve 20 mm3/s; F470 lays about 643 mm3. Product origin at machine X60 Y60 Z10.
; Not converged at its own amount: it is sized for the widest gap, 0.6 mm, and at the
; narrowest, 0.4 mm, the same paste spreads into the components' zones beside the strip:
; the model gives 1.76 % taboo against the 1 % allowed, 81.4 % coverage.
G21 ; millimetres
G90 ; absolute
G0 Z15
; stroke 1
G0 X68 Y72.5
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X152 F470
M107 ; valve closes as the head lifts
G0 Z15
; stroke 2
G0 X68 Y76
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X152 F470
M107 ; valve closes as the head lifts
G0 Z15
; stroke 3
G0 X68 Y79.5
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X152 F470
M107 ; valve closes as the head lifts
G0 Z15
