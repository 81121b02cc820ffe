; Expert path for samples/g-igbt-two-pads.toml on machines/marlin-dispenser.toml:
; five parallel lines on each DBC pad, 8 mm apart, each its own stroke, all left to right.
; Valve 20 mm3/s; F250 lays about 1440 mm3. Product origin at machine X60 Y60 Z10.
G21 ; millimetres
G90 ; absolute
G0 Z15
; stroke 1
G0 X72 Y72
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X102 F250
M107 ; valve closes as the head lifts
G0 Z15
; stroke 2
G0 X72 Y80
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X102 F250
M107 ; valve closes as the head lifts
G0 Z15
; stroke 3
G0 X72 Y88
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X102 F250
M107 ; valve closes as the head lifts
G0 Z15
; stroke 4
G0 X72 Y96
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X102 F250
M107 ; valve closes as the head lifts
G0 Z15
; stroke 5
G0 X72 Y104
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X102 F250
M107 ; valve closes as the head lifts
G0 Z15
; stroke 6
G0 X118 Y72
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X148 F250
M107 ; valve closes as the head lifts
G0 Z15
; stroke 7
G0 X118 Y80
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X148 F250
M107 ; valve closes as the head lifts
G0 Z15
; stroke 8
G0 X118 Y88
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X148 F250
M107 ; valve closes as the head lifts
G0 Z15
; stroke 9
G0 X118 Y96
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X148 F250
M107 ; valve closes as the head lifts
G0 Z15
; stroke 10
G0 X118 Y104
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X148 F250
M107 ; valve closes as the head lifts
G0 Z15
