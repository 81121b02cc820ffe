{#- Fanuc-style program template. Same variables as templates/linuxcnc.ngc.
    timplan adds the % lines and the N numbers (program.percent,
    program.line_number_step); the O line is left unnumbered. -#}
{% if program_number %}
O{{ program_number }}
{% endif %}
{{ comment(generator ~ " program for " ~ product_name) }}
{{ comment("machine: " ~ description) }}
{% for note in notes %}
{{ comment("note: " ~ note) }}
{% endfor %}
{{ comment("bead " ~ lambda ~ " mm3/mm at F" ~ feed ~ " mm/min: pump rate " ~ pump_rate ~ " mm3/s") }}
G21
G90 G94 G17
G40 G49 G80
{{ work_offset }}
G64
G00 Z{{ safe_z }}
{% for stroke in strokes %}
{{ comment("stroke " ~ stroke.number ~ " of " ~ strokes|length) }}
G00 X{{ stroke.start.x }} Y{{ stroke.start.y }}
G01 Z{{ dispense_z }} F{{ approach_feed }}
{{ stroke.setpoint }}
{{ stroke.on }}
{{ stroke.pre_flow }}
{% for move in stroke.moves %}
{% set g = {"line": "G01", "cw": "G02", "ccw": "G03"}[move.kind] %}
{{ g }} X{{ move.x }} Y{{ move.y }}{{ " I" ~ move.i ~ " J" ~ move.j if move.kind != "line" else "" }}{{ move.pump }}{{ " F" ~ stroke.feed if loop.first else "" }}
{% endfor %}
{{ stroke.post_flow }}
{{ off }}
{{ snap_off }}
G00 Z{{ safe_z }}
{% endfor %}
{{ setpoint_off }}
M30
