{#- grbl 1.1 program template. Same variables as templates/linuxcnc.ngc.
    grbl has no G64 (it blends by junction deviation, $11) and takes arc
    centres only as I/J relative to the arc's start. -#}
{{ comment(generator ~ " program for " ~ product_name) }}
{{ comment("machine: " ~ description) }}
{% for note in notes %}
{{ comment("note: " ~ note) }}
{% endfor %}
{{ comment("bead " ~ lambda ~ " mm3/mm at F" ~ feed ~ " mm/min: pump rate " ~ pump_rate ~ " mm3/s") }}
G21
G90 G94 G17
{{ work_offset }} G49
G0 Z{{ safe_z }}
{% for stroke in strokes %}
{{ comment("stroke " ~ stroke.number ~ " of " ~ strokes|length) }}
G0 X{{ stroke.start.x }} Y{{ stroke.start.y }}
G1 Z{{ dispense_z }} F{{ approach_feed }}
{{ stroke.setpoint }}
{{ stroke.on }}
{{ stroke.pre_flow }}
{% for move in stroke.moves %}
{% set g = {"line": "G1", "cw": "G2", "ccw": "G3"}[move.kind] %}
{{ g }} X{{ move.x }} Y{{ move.y }}{{ " I" ~ move.i ~ " J" ~ move.j if move.kind != "line" else "" }}{{ move.pump }}{{ " F" ~ stroke.feed if loop.first else "" }}
{% endfor %}
{{ stroke.post_flow }}
{{ off }}
{{ snap_off }}
G0 Z{{ safe_z }}
{% endfor %}
{{ setpoint_off }}
M2
