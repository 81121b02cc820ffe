"""Writes the four expert programs of samples/c-l-shape.toml (the U) and their path.json twins:
`python3 samples/experts/c-l-shape/make.py samples/experts/c-l-shape`. Numbers in the headers
from `timplan evaluate` were measured once and typed in."""
import math, sys
A0 = (40*40 - 12*17) * 0.5   # 698 mm3
OUT = sys.argv[1]

def fmt(v):
    s = f"{v:.3f}".rstrip('0').rstrip('.')
    return s if s not in ("-0",) else "0"

def length(strokes):
    return sum(math.dist(a, b) for s in strokes for a, b in zip(s, s[1:]))

def feed_moves(stroke, ox, oy, feed):
    """The G1 blocks of a stroke after its first point, machine = product + (ox, oy)."""
    out, (px, py) = [], stroke[0]
    for k, (x, y) in enumerate(stroke[1:]):
        words = [f"X{fmt(ox+x)}"] if x != px else []
        words += [f"Y{fmt(oy+y)}"] if y != py else []
        words += [f"F{feed}"] if k == 0 else []
        out.append("G1 " + " ".join(words))
        px, py = x, y
    return out

# ---------- LinuxCNC gantry: origin 100,100,40; pump 60 mm3/s; pre-flow 0.15 s
LX, LY, LZ = 100, 100, 40
def ngc_strokes(header, strokes, feed):
    out = [f"({h})" for h in header]
    out += ["G21 G90 G17 G94 G64 P0.02", "G0 Z50"]
    for k, s in enumerate(strokes, 1):
        x, y = s[0]
        out += [f"(stroke {k})", f"G0 X{fmt(LX+x)} Y{fmt(LY+y)}", "G1 Z40.8 F600", "M64 P0", "G4 P0.15"]
        out += feed_moves(s, LX, LY, feed)
        out += ["M63 P0", "G0 Z50"]
    out.append("M2")
    return "\n".join(out) + "\n"

def ngc_dots(header, dots, seconds):
    out = [f"({h})" for h in header]
    out += ["G21 G90 G17 G94", "G0 Z50"]
    for (x, y) in dots:
        out += [f"G0 X{fmt(LX+x)} Y{fmt(LY+y)}", "G1 Z40.8 F600", "M64 P0", f"G4 P{seconds}", "M65 P0", "G0 Z50"]
    out.append("M2")
    return "\n".join(out) + "\n"

# ---------- Marlin dispenser: origin 60,60,10; valve 20 mm3/s; no pre-flow
MX, MY = 60, 60
def gcode_strokes(header, strokes, feed):
    out = [f"; {h}" for h in header]
    out += ["G21 ; millimetres", "G90 ; absolute", "G0 Z15"]
    for k, s in enumerate(strokes, 1):
        x, y = s[0]
        out += [f"; stroke {k}", f"G0 X{fmt(MX+x)} Y{fmt(MY+y)}", "G1 Z10.6 F600",
                "M106 S255 ; valve opens with the next move"]
        out += feed_moves(s, MX, MY, feed)
        out += ["M107 ; valve closes as the head lifts", "G0 Z15"]
    return "\n".join(out) + "\n"

P = "samples/c-l-shape.toml"
# serpentine: columns 4 mm apart; arms full height, the four under the notch only in the base.
cols = [12, 16, 20, 24, 28, 32, 36, 40, 44, 48]
lo, hi_arm, hi_base = 12.0, 48.0, 31.0
pts = []
down = True
for k, x in enumerate(cols):
    top = hi_arm if (x <= 20 or x >= 40) else hi_base
    a, b = (top, lo) if down else (lo, top)
    if pts and pts[-1][1] != a:   # hop along the end of the previous column
        pts.append((x, pts[-1][1]))
        pts[-1] = (x, a) if pts[-1][1] == a else pts[-1]
    if not pts or pts[-1] != (x, a):
        if pts and pts[-1][1] != a:
            pts.append((pts[-1][0], a))
        pts.append((x, a))
    pts.append((x, b))
    down = not down
serp = [pts]
L = length(serp)
lam = (A0 - 9) / L
feed = round(60 * 60 / lam)
print("serpentine", L, lam, feed, file=sys.stderr)
open(f"{OUT}/serpentine.ngc", "w").write(ngc_strokes([
    f"Expert path for {P} on machines/linuxcnc-gantry.toml:",
    "a serpentine of ten passes 4 mm apart across the U, one stroke: full height in",
    "the arms, the four passes under the notch only in the base, turning 3 mm short of it.",
    f"Pump 60 mm3/s; F{feed} lays about {60*L/(feed/60):.0f} mm3 plus 9 mm3 of pre-flow; the U x 0.5 mm gap is 698 mm3.",
    "Not converged at its own amount, a habit kept on purpose: the passes end 2 mm from",
    "the edge, and their spreading ends close each channel between two passes before it",
    "fills, so air is trapped between the passes: the model gives 21.6 % voids, 93 % coverage.",
    "Its square corners at this feed slow the head below half the feed: check lists all 18.",
    "Product origin at machine X100 Y100 Z40."], serp, feed))

# lines: horizontal lines 4 mm apart, each its own stroke; the arms' lines stop at the notch.
lines = [[(12, y), (48, y)] for y in (12, 16, 20, 24, 28)]
lines += [[(12, 31.5), (48, 31.5)]]
for y in (36, 40, 44, 48):
    lines += [[(12, y), (22, y)], [(38, y), (48, y)]]
def marlin(name, strokes, what):
    """A Marlin valve program at the feed that lays A0 (20 mm3/s), with its header."""
    L = length(strokes)
    feed = round(60 * 20 * L / A0)
    print(name, L, feed, file=sys.stderr)
    open(f"{OUT}/{name}.gcode", "w").write(gcode_strokes(
        [f"Expert path for {P} on machines/marlin-dispenser.toml:"] + what
        + [f"Valve 20 mm3/s; F{feed} lays about {20*L/(feed/60):.0f} mm3. Product origin at machine X60 Y60 Z10."],
        strokes, feed))

marlin("lines", lines, [
    "parallel lines about 4 mm apart, each its own stroke, all left to right: six across the",
    "base, then four in each arm that stop 2 mm short of the notch."])

# x: an X in each of the three rectangles (base, two arm tops), 2 mm in from their edges.
xs = [[(12, 12), (48, 31)], [(12, 31), (48, 12)],
      [(12, 35), (22, 48)], [(12, 48), (22, 35)],
      [(38, 35), (48, 48)], [(38, 48), (48, 35)]]
marlin("x", xs, [
    "an X in each of the U's three parts, the base and the two arm tops, 2 mm in from",
    "their edges; six strokes."])

# dots: 6.67 mm pitch over the U.
p = 20 / 3
xs_ = [10 + p/2 + k*p for k in range(6)]
dots = []
for j in range(3):   # base rows
    y = 10 + p/2 + j*p
    row = xs_ if j % 2 == 0 else xs_[::-1]
    dots += [(round(x, 3), round(y, 3)) for x in row]
for j in range(3):   # arm rows
    y = 10 + p/2 + (j+3)*p
    row = [x for x in xs_ if x < 24 or x > 36]
    row = row if j % 2 == 0 else row[::-1]
    dots += [(round(x, 3), round(y, 3)) for x in row]
sec = round(A0 / len(dots) / 60, 2)
print("dots", len(dots), sec, sec*60*len(dots), file=sys.stderr)
open(f"{OUT}/dots.ngc", "w").write(ngc_dots([
    f"Expert path for {P} on machines/linuxcnc-gantry.toml:",
    f"a dot matrix over the U on a 6.67 mm pitch, six by three in the base and two by three",
    f"in each arm, {len(dots)} dots of {sec} s of pump = {sec*60:.1f} mm3, {sec*60*len(dots):.0f} mm3 in all.",
    "Not converged at its own amount, a habit kept on purpose: the dots grow into discs",
    "that meet all round before the air between four of them is out, so each such gap",
    "stays a bubble: the model gives 16.7 % voids, 88.5 % coverage.",
    "Product origin at machine X100 Y100 Z40."], dots, sec))

import json
def twin(name, program, machine, strokes, feed, rate, dots):
    d = {"comment": f"The strokes and dots of {program}, read under machines/{machine}.toml (timplan import), in product coordinates; for commands that take a path.json."}
    if dots:
        d["dots"] = [[x, y, v] for (x, y, v) in dots]
    d["lambda_mm3_per_mm"] = [[rate / (feed / 60.0)] * (len(s) - 1) for s in strokes]
    d["strokes"] = [[[float(x), float(y)] for (x, y) in s] for s in strokes]
    def row(v):
        return "[" + ", ".join(json.dumps(x) if not isinstance(x, list) else row(x) for x in v) + "]"
    parts = [f'  "comment": {json.dumps(d["comment"])}']
    for key in ("dots", "lambda_mm3_per_mm", "strokes"):
        if key in d:
            rows = ",\n".join("    " + row(r) for r in d[key])
            parts.append(f'  "{key}": [\n{rows}\n  ]' if d[key] else f'  "{key}": []')
    text = "{\n" + ",\n".join(parts) + "\n}"
    open(f"{OUT}/{name}.json", "w").write(text + "\n")
fs = round(60 * 60 / ((A0 - 9) / length(serp)))
twin("serpentine", "serpentine.ngc", "linuxcnc-gantry", serp, fs, 60.0, [(serp[0][0][0], serp[0][0][1], 9.0)])
twin("lines", "lines.gcode", "marlin-dispenser", lines, round(60 * 20 * length(lines) / A0), 20.0, [])
twin("x", "x.gcode", "marlin-dispenser", xs, round(60 * 20 * length(xs) / A0), 20.0, [])
twin("dots", "dots.ngc", "linuxcnc-gantry", [], 1, 60.0, [(x, y, sec * 60) for (x, y) in dots])
