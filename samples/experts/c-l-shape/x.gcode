; Expert path for samples/c-l-shape.toml on machines/marlin-dispenser.toml:
; an X in each of the U's three parts, the base and the two arm tops, 2 mm in from
; their edges; six strokes.
; Valve 20 mm3/s; F253 lays about 697 mm3. Product origin at machine X60 Y60 Z10.
G21 ; millimetres
G90 ; absolute
G0 Z15
; stroke 1
G0 X72 Y72
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X108 Y91 F253
M107 ; valve closes as the head lifts
G0 Z15
; stroke 2
G0 X72 Y91
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X108 Y72 F253
M107 ; valve closes as the head lifts
G0 Z15
; stroke 3
G0 X72 Y95
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X82 Y108 F253
M107 ; valve closes as the head lifts
G0 Z15
; stroke 4
G0 X72 Y108
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X82 Y95 F253
M107 ; valve closes as the head lifts
G0 Z15
; stroke 5
G0 X98 Y95
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X108 Y108 F253
M107 ; valve closes as the head lifts
G0 Z15
; stroke 6
G0 X98 Y108
G1 Z10.6 F600
M106 S255 ; valve opens with the next move
G1 X108 Y95 F253
M107 ; valve closes as the head lifts
G0 Z15
