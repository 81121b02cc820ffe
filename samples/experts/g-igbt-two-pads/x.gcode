; Expert path for samples/g-igbt-two-pads.toml on machines/marlin-dispenser.toml:
; an X to the corners of each DBC pad, 3 mm in, one stroke per diagonal, four strokes.
; Valve 20 mm3/s; F150 lays about 1451 mm3. Product origin at machine X60 Y60 Z10.
G21 ; millimetres
G90 ; absolute
G0 Z15
; stroke 1
G0 X72 Y71
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X102 Y105 F150
M107 ; valve closes as the head lifts
G0 Z15
; stroke 2
G0 X72 Y105
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X102 Y71 F150
M107 ; valve closes as the head lifts
G0 Z15
; stroke 3
G0 X118 Y71
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X148 Y105 F150
M107 ; valve closes as the head lifts
G0 Z15
; stroke 4
G0 X118 Y105
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X148 Y71 F150
M107 ; valve closes as the head lifts
G0 Z15
