; Expert path for samples/c-l-shape.toml on machines/marlin-dispenser.toml:
; parallel lines about 4 mm apart, each its own stroke, all left to right: six across the
; base, then four in each arm that stop 2 mm short of the notch.
; Valve 20 mm3/s; F509 lays about 698 mm3. Product origin at machine X60 Y60 Z10.
G21 ; millimetres
G90 ; absolute
G0 Z15
; stroke 1
G0 X72 Y72
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X108 F509
M107 ; valve closes as the head lifts
G0 Z15
; stroke 2
G0 X72 Y76
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X108 F509
M107 ; valve closes as the head lifts
G0 Z15
; stroke 3
G0 X72 Y80
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X108 F509
M107 ; valve closes as the head lifts
G0 Z15
; stroke 4
G0 X72 Y84
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X108 F509
M107 ; valve closes as the head lifts
G0 Z15
; stroke 5
G0 X72 Y88
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X108 F509
M107 ; valve closes as the head lifts
G0 Z15
; stroke 6
G0 X72 Y91.5
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X108 F509
M107 ; valve closes as the head lifts
G0 Z15
; stroke 7
G0 X72 Y96
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X82 F509
M107 ; valve closes as the head lifts
G0 Z15
; stroke 8
G0 X98 Y96
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X108 F509
M107 ; valve closes as the head lifts
G0 Z15
; stroke 9
G0 X72 Y100
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X82 F509
M107 ; valve closes as the head lifts
G0 Z15
; stroke 10
G0 X98 Y100
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X108 F509
M107 ; valve closes as the head lifts
G0 Z15
; stroke 11
G0 X72 Y104
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X82 F509
M107 ; valve closes as the head lifts
G0 Z15
; stroke 12
G0 X98 Y104
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X108 F509
M107 ; valve closes as the head lifts
G0 Z15
; stroke 13
G0 X72 Y108
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X82 F509
M107 ; valve closes as the head lifts
G0 Z15
; stroke 14
G0 X98 Y108
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X108 F509
M107 ; valve closes as the head lifts
G0 Z15
