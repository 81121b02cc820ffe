#!/usr/bin/env python3
"""Test drawings for timplan's DXF reader (docs/cad.md), written by an
independent DXF writer: Python's ezdxf (pip install ezdxf).

The generated files are committed, so the tests need no Python; run this
again only to change them:

    python3 tests/data/drawings/make_drawings.py

It writes, next to itself:
- plate-r12.dxf, plate-r2000-inch.dxf, plate-r2018.dxf: one product (the one
  typed out in plate-typed.toml) drawn three ways, in three DXF versions and
  two units, with its origin at drawing point (100, 50) mm;
- curves-r2018.dxf and curves.json: arcs, bulges, a circle, an ellipse and
  a spline, with ezdxf's own fine flattening of each (by handle) as the
  reference for the chord-error rule;
- err-*.dxf: one drawing per error case;
- and samples/f-dxf-baseplate.dxf: the sample drawn as a CAD user draws it.
"""

import json
import math
import os

import ezdxf

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
INCH = 25.4


def new(version, units):
    doc = ezdxf.new(version, setup=False)
    if units is not None:
        doc.header["$INSUNITS"] = units
    elif version != "R12":
        doc.header["$INSUNITS"] = 0
    for name in ["TIM", "PADS", "SCREWS", "KEEPOUT-USB", "NOTES", "PATH", "DOTS", "OUTLINE"]:
        if name not in doc.layers:
            doc.layers.add(name)
    return doc


def plate(version, units, scale, path):
    """The product of plate-typed.toml: pad left with a hole, pad right (a
    hexagon of LINEs), four screw clear zones as inserts of one block (one
    rotated, one through a block whose base point is not its centre), and
    a connector keep-out that sticks out of the domain's top edge."""
    doc = new(version, units)
    msp = doc.modelspace()
    ox, oy = 100.0, 50.0

    def p(x, y):
        return ((x + ox) / scale, (y + oy) / scale)

    def poly(points, layer, close=True):
        pts = [p(x, y) for x, y in points]
        if version == "R12":
            msp.add_polyline2d(pts, close=close, dxfattribs={"layer": layer})
        else:
            msp.add_lwpolyline(pts, close=close, dxfattribs={"layer": layer})

    # Pad left: outer ring and a hole, as two closed polylines.
    poly([(8, 8), (26, 8), (26, 32), (8, 32)], "TIM")
    poly([(14, 18), (20, 18), (20, 22), (14, 22)], "TIM")
    # Pad right: a hexagon of single LINEs, drawn in a shuffled order and
    # directions, as they come out of a CAD program.
    hexagon = [(34, 12), (46, 10), (54, 18), (52, 28), (40, 30), (32, 22)]
    order = [2, 0, 5, 3, 1, 4]
    for k in order:
        a, b = hexagon[k], hexagon[(k + 1) % 6]
        if k % 2:
            a, b = b, a
        msp.add_line(p(*a), p(*b), dxfattribs={"layer": "TIM"})
    # Screws: one block, a circle on layer 0 (takes the insert's layer).
    screw = doc.blocks.new(name="SCREW", base_point=(0, 0))
    screw.add_circle((0, 0), 2.5 / scale, dxfattribs={"layer": "0"})
    offset = doc.blocks.new(name="SCREW-OFFSET", base_point=(1 / scale, 2 / scale))
    offset.add_circle((1 / scale, 2 / scale), 2.5 / scale, dxfattribs={"layer": "0"})
    msp.add_blockref("SCREW", p(4, 4), dxfattribs={"layer": "SCREWS"})
    msp.add_blockref("SCREW", p(56, 4), dxfattribs={"layer": "SCREWS", "rotation": 90})
    msp.add_blockref("SCREW-OFFSET", p(4, 36), dxfattribs={"layer": "SCREWS"})
    msp.add_blockref("SCREW", p(56, 36), dxfattribs={"layer": "SCREWS"})
    # Connector keep-out past the top edge (the domain is 60 × 40 mm).
    poly([(30, 34), (50, 34), (50, 42), (30, 42)], "KEEPOUT-USB")
    # Things the reader ignores, and counts.
    msp.add_text("PAD LEFT", dxfattribs={"layer": "TIM", "insert": p(10, 10)})
    msp.add_text("not mapped", dxfattribs={"layer": "NOTES", "insert": p(0, 0)})
    doc.saveas(path)


def curves(path, json_path):
    doc = new("R2018", 4)
    msp = doc.modelspace()
    shapes = []
    # A stadium: two straight sides and two half-circle bulges.
    shapes.append(
        msp.add_lwpolyline(
            [(10, 10, 0), (30, 10, 1), (30, 20, 0), (10, 20, 1)],
            format="xyb",
            close=True,
            dxfattribs={"layer": "TIM"},
        )
    )
    # A rounded rectangle with quarter-circle bulges (tan(22.5°)).
    b = math.tan(math.radians(22.5))
    shapes.append(
        msp.add_lwpolyline(
            [(42, 10, 0), (58, 10, b), (60, 12, 0), (60, 28, b), (58, 30, 0), (42, 30, b),
             (40, 28, 0), (40, 12, b)],
            format="xyb",
            close=True,
            dxfattribs={"layer": "TIM"},
        )
    )
    # A cooling circle (chord-error rule, not the 64-gon).
    shapes.append(msp.add_circle((20, 45), 7.5, dxfattribs={"layer": "TIM"}))
    # An ellipse, tilted.
    shapes.append(
        msp.add_ellipse((50, 45), major_axis=(8, 3), ratio=0.5, dxfattribs={"layer": "TIM"})
    )
    # A D: an ARC closed by a LINE.
    arc = msp.add_arc((20, 70), 8, -90, 90, dxfattribs={"layer": "TIM"})
    msp.add_line((20, 78), (20, 62), dxfattribs={"layer": "TIM"})
    shapes.append(arc)
    # A closed cubic spline (clamped, its ends meet), a rounded blob.
    ctrl = [(42, 62), (50, 58), (60, 62), (62, 72), (54, 80), (44, 78), (40, 70), (42, 62)]
    shapes.append(msp.add_open_spline(ctrl, degree=3, dxfattribs={"layer": "TIM"}))
    reference = {}
    for e in shapes:
        # The entities' own flattening puts its vertices on the curve (a
        # path through make_path would approximate arcs by Béziers).
        if e.dxftype() == "LWPOLYLINE":
            pts = []
            for part in e.virtual_entities():
                if part.dxftype() == "ARC":
                    pts.extend((v.x, v.y) for v in part.flattening(1e-4))
                else:
                    pts.extend([(part.dxf.start.x, part.dxf.start.y), (part.dxf.end.x, part.dxf.end.y)])
        else:
            pts = [(v.x, v.y) for v in e.flattening(1e-4)]
        reference[e.dxf.handle] = {"type": e.dxftype(), "points": pts}
    doc.saveas(path)
    with open(json_path, "w") as f:
        json.dump({h: {"type": r["type"], "points": [[round(x, 9), round(y, 9)] for x, y in r["points"]]} for h, r in reference.items()}, f, separators=(",", ":"))


def errors():
    def doc_with(fill, name, version="R2000", units=4):
        doc = new(version, units)
        fill(doc.modelspace())
        doc.saveas(os.path.join(HERE, name))

    def open_chain(msp):
        msp.add_line((0, 0), (10, 0), dxfattribs={"layer": "TIM"})
        msp.add_line((10, 0), (10, 10), dxfattribs={"layer": "TIM"})
        msp.add_line((10, 10), (0, 10.5), dxfattribs={"layer": "TIM"})
        msp.add_line((0, 10), (0, 0), dxfattribs={"layer": "TIM"})

    def empty_layer(msp):
        msp.add_lwpolyline([(0, 0), (10, 0), (10, 10), (0, 10)], close=True,
                           dxfattribs={"layer": "TIM"})
        msp.add_text("keep out", dxfattribs={"layer": "KEEPOUT-USB", "insert": (1, 1)})

    def overlap(msp):
        msp.add_lwpolyline([(0, 0), (10, 0), (10, 10), (0, 10)], close=True,
                           dxfattribs={"layer": "TIM"})
        msp.add_lwpolyline([(8, 2), (18, 2), (18, 8), (8, 8)], close=True,
                           dxfattribs={"layer": "PADS"})

    def bow_tie(msp):
        msp.add_lwpolyline([(0, 0), (10, 10), (10, 0), (0, 10)], close=True,
                           dxfattribs={"layer": "TIM"})

    def no_units(msp):
        msp.add_lwpolyline([(0, 0), (10, 0), (10, 10), (0, 10)], close=True,
                           dxfattribs={"layer": "TIM"})

    doc_with(open_chain, "err-open-chain.dxf")
    doc_with(empty_layer, "err-empty-layer.dxf")
    doc_with(overlap, "err-overlap.dxf")
    doc_with(bow_tie, "err-self-intersecting.dxf")
    doc_with(no_units, "err-no-units.dxf", units=None)
    with open(os.path.join(HERE, "err-not-dxf.dxf"), "w") as f:
        f.write("this is not a drawing\n")


def sample(path):
    """samples/f-dxf-baseplate: a 70 × 50 mm baseplate drawn at drawing
    point (200, 100): two pads (one with rounded corners as bulges, one
    closed by an arc), four M3 screw clear zones as inserts of one block,
    two of them reaching past the plate's edge, a USB connector keep-out
    with a rounded end that sticks out of the top edge, and the expert
    path as strokes on layer PATH."""
    doc = new("R2018", 4)
    msp = doc.modelspace()
    ox, oy = 200.0, 100.0

    def p(x, y):
        return (x + ox, y + oy)

    msp.add_lwpolyline([p(0, 0), p(70, 0), p(70, 50), p(0, 50)], close=True,
                       dxfattribs={"layer": "OUTLINE"})
    b = math.tan(math.radians(22.5))
    left = [(8, 8, 0), (28, 8, b), (31, 11, 0), (31, 37, b), (28, 40, 0), (8, 40, b),
            (5, 37, 0), (5, 11, b)]
    msp.add_lwpolyline([p(x, y) + (bulge,) for x, y, bulge in left], format="xyb",
                       close=True, dxfattribs={"layer": "TIM"})
    # Right pad: three lines and an arc, as drawn with the LINE and ARC tools.
    msp.add_line(p(38, 8), p(60, 8), dxfattribs={"layer": "TIM"})
    msp.add_arc(p(60, 16), 8, -90, 90, dxfattribs={"layer": "TIM"})
    msp.add_line(p(60, 24), p(38, 24), dxfattribs={"layer": "TIM"})
    msp.add_line(p(38, 24), p(38, 8), dxfattribs={"layer": "TIM"})
    screw = doc.blocks.new(name="M3-CLEAR", base_point=(0, 0))
    screw.add_circle((0, 0), 3.0, dxfattribs={"layer": "0"})
    screw.add_circle((0, 0), 1.6, dxfattribs={"layer": "NOTES"})
    for x, y in [(2.5, 2.5), (67.5, 2.5), (4, 46), (66, 46)]:
        msp.add_blockref("M3-CLEAR", p(x, y), dxfattribs={"layer": "SCREWS"})
    msp.add_lwpolyline([p(40, 34) + (0,), p(56, 34) + (0,), p(56, 54) + (1,), p(40, 54) + (0,)],
                       format="xyb", close=True, dxfattribs={"layer": "KEEPOUT-USB"})
    msp.add_text("USB", dxfattribs={"layer": "KEEPOUT-USB", "insert": p(45, 40)})
    # The expert's path: a serpentine on each pad, drawn as polylines.
    left_path = [(9, 12), (27, 12), (27, 18), (9, 18), (9, 24), (27, 24), (27, 30), (9, 30),
                 (9, 36), (27, 36)]
    msp.add_lwpolyline([p(x, y) for x, y in left_path], dxfattribs={"layer": "PATH"})
    right_path = [(41, 11), (60, 11), (60, 16), (41, 16), (41, 21), (60, 21)]
    msp.add_lwpolyline([p(x, y) for x, y in right_path], dxfattribs={"layer": "PATH"})
    for x, y in [(16, 15), (20, 33)]:
        msp.add_point(p(x, y), dxfattribs={"layer": "DOTS"})
    doc.saveas(path)


def main():
    plate("R12", None, 1.0, os.path.join(HERE, "plate-r12.dxf"))
    plate("R2000", 1, INCH, os.path.join(HERE, "plate-r2000-inch.dxf"))
    plate("R2018", 4, 1.0, os.path.join(HERE, "plate-r2018.dxf"))
    curves(os.path.join(HERE, "curves-r2018.dxf"), os.path.join(HERE, "curves.json"))
    errors()
    sample(os.path.join(ROOT, "samples", "f-dxf-baseplate.dxf"))


if __name__ == "__main__":
    main()
