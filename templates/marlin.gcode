{#- Marlin program template. Same variables as templates/linuxcnc.ngc.
    Marlin moves G0 at the modal feed unless told otherwise, so each rapid
    carries the rapid feed and each stroke's first move its own feed again.
    Arcs need ARC_SUPPORT; I/J are relative to the arc's start. -#}
{{ comment(generator ~ " program for " ~ product_name) }}
{{ comment("machine: " ~ description) }}
{% for note in notes %}
{{ comment("note: " ~ note) }}
{% endfor %}
{{ comment("bead " ~ lambda ~ " mm3/mm at F" ~ feed ~ " mm/min: pump rate " ~ pump_rate ~ " mm3/s") }}
{{ comment("feed is in mm/min: Marlin has no other feed mode (no G94)") }}
G21
G90
G17
{{ work_offset }}
G0 Z{{ safe_z }} F{{ rapid_feed }}
{% for stroke in strokes %}
{{ comment("stroke " ~ stroke.number ~ " of " ~ strokes|length) }}
G0 X{{ stroke.start.x }} Y{{ stroke.start.y }} F{{ rapid_feed }}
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
G0 Z{{ safe_z }} F{{ rapid_feed }}
{% endfor %}
{{ setpoint_off }}
{{ comment("end of program") }}
