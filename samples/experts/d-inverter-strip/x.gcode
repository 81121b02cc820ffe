; Expert path for samples/d-inverter-strip.toml on machines/marlin-dispenser.toml:
; a double X, one X to the corners of each half of the strip, four strokes.
; Valve 20 mm3/s; F300 lays about 653 mm3. Product origin at machine X60 Y60 Z10.
; Not converged at its own amount: it is sized for the widest gap, 0.6 mm, and at the
; narrowest, 0.4 mm, the same paste spreads into the components' zones beside the strip:
; the model gives 2.25 % taboo against the 1 % allowed, 80.9 % coverage.
G21 ; millimetres
G90 ; absolute
G0 Z15
; stroke 1
G0 X68 Y72
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X108 Y80 F300
M107 ; valve closes as the head lifts
G0 Z15
; stroke 2
G0 X68 Y80
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X108 Y72 F300
M107 ; valve closes as the head lifts
G0 Z15
; stroke 3
G0 X112 Y72
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X152 Y80 F300
M107 ; valve closes as the head lifts
G0 Z15
; stroke 4
G0 X112 Y80
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X152 Y72 F300
M107 ; valve closes as the head lifts
G0 Z15
