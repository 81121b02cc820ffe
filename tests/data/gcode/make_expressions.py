"""Generates expressions.txt: random RS274NGC expression trees, printed as
text and evaluated here with Python's float arithmetic under LinuxCNC's
rules (an evaluation independent of the Rust one), plus malformed texts.
Each line: `value<TAB>text`, `error<TAB>text` (no value: a domain error),
`malformed<TAB>text` (not an expression) or `mutated<TAB>text` (anything).
Run: python3 make_expressions.py > expressions.txt (seed fixed)."""
import math, random

rng = random.Random(16)
BIN = [("**", 6), ("*", 5), ("/", 5), ("MOD", 5), ("+", 4), ("-", 4),
       ("EQ", 3), ("NE", 3), ("GT", 3), ("GE", 3), ("LT", 3), ("LE", 3),
       ("AND", 2), ("OR", 2), ("XOR", 2)]
FUN = ["ABS", "ACOS", "ASIN", "COS", "EXP", "FIX", "FUP", "LN", "ROUND", "SIN", "SQRT", "TAN"]

class Bad(Exception):
    pass

def binop(op, a, b):
    t = lambda c: 1.0 if c else 0.0
    if op == "**":
        # C's pow: LinuxCNC refuses only a negative base with a fractional power.
        if a < 0 and math.isfinite(b) and math.floor(b) != b: raise Bad
        try: return math.pow(a, b)
        except OverflowError:
            odd = math.isfinite(b) and b == math.floor(b) and b % 2 == 1
            return -math.inf if a < 0 and odd else math.inf
        except ValueError:
            return math.inf if a == 0 else math.nan
    if op == "*": return a * b
    if op == "/":
        if b == 0: raise Bad
        return a / b
    if op == "MOD":
        if b == 0: raise Bad
        if not math.isfinite(a) or math.isnan(b): return math.nan
        m = math.fmod(a, b)
        return m + abs(b) if m < 0 else m
    if op == "+": return a + b
    if op == "-": return a - b
    if op == "EQ": return t(abs(a - b) < 0.0001)
    if op == "NE": return t(abs(a - b) >= 0.0001)
    if op == "GT": return t(a > b)
    if op == "GE": return t(a >= b)
    if op == "LT": return t(a < b)
    if op == "LE": return t(a <= b)
    if op == "AND": return t(a != 0 and b != 0)
    if op == "OR": return t(a != 0 or b != 0)
    return t((a != 0) != (b != 0))

def fun(f, x):
    """C semantics: a domain test that NaN passes, as LinuxCNC writes it
    (`x < -1 || x > 1`, `x <= 0`, `x < 0`); non-finite values as C's libm."""
    if f == "ABS": return abs(x)
    if math.isnan(x): return math.nan
    if f in ("FIX", "FUP", "ROUND") and math.isinf(x): return x
    if f in ("SIN", "COS", "TAN") and math.isinf(x): return math.nan
    if f in ("ACOS", "ASIN"):
        if x < -1 or x > 1: raise Bad
        return math.degrees(math.acos(x) if f == "ACOS" else math.asin(x))
    if f == "COS": return math.cos(math.radians(x))
    if f == "EXP":
        try: return math.exp(x)
        except OverflowError: raise Bad
    if f == "FIX": return float(math.floor(x))
    if f == "FUP": return float(math.ceil(x))
    if f == "LN":
        if x <= 0: raise Bad
        if math.isinf(x): return x
        return math.log(x)
    if f == "ROUND": return float(math.trunc(x + (-0.5 if x < 0 else 0.5)))
    if f == "SIN": return math.sin(math.radians(x))
    if f == "SQRT":
        if x < 0: raise Bad
        return math.sqrt(x) if math.isfinite(x) else x
    return math.tan(math.radians(x))

def number():
    v = rng.choice([0, 1, 2, 3, 0.5, 45, 90, 180, 1.25, 7, 10, 0.0001])
    if rng.random() < 0.4:
        v = round(rng.uniform(-20, 20), rng.choice([0, 1, 3]))
    s = repr(float(v))
    if s.endswith(".0") and rng.random() < 0.5: s = s[:-2]
    return s, float(s)

def value(depth):
    """A value as text and its tree: number, [expr], func[..], ATAN, unary minus."""
    r = rng.random()
    if depth <= 0 or r < 0.3:
        return number()
    if r < 0.55:
        t, v = expr(depth - 1)
        return "[" + t + "]", v
    if r < 0.8:
        f = rng.choice(FUN)
        t, v = expr(depth - 1)
        return (f.lower() if rng.random() < 0.3 else f) + "[" + t + "]", ("f", f, v)
    if r < 0.9:
        ty, y = expr(depth - 1); tx, x = expr(depth - 1)
        return "ATAN[" + ty + "]/[" + tx + "]", ("atan", y, x)
    t, v = value(depth - 1)
    return "-" + t, ("neg", v)

def expr(depth):
    """Values joined by operators; the tree follows LinuxCNC's precedence
    (left to right within a level), built here by a shunting yard."""
    n = rng.randint(1, 3)
    parts = [value(depth)]
    ops = []
    for _ in range(n - 1):
        ops.append(rng.choice(BIN))
        parts.append(value(depth))
    text = parts[0][0]
    for (o, _), (t, _) in zip(ops, parts[1:]):
        text += " " + o + " " + t
    out, stack = [parts[0][1]], []
    def reduce():
        o = stack.pop(); b = out.pop(); a = out.pop(); out.append(("b", o, a, b))
    for (o, p), (_, v) in zip(ops, parts[1:]):
        while stack and dict(BIN)[stack[-1]] >= p:
            reduce()
        stack.append(o); out.append(v)
    while stack: reduce()
    return text, out[0]

def ev(tree):
    if isinstance(tree, float): return tree
    k = tree[0]
    if k == "f": return fun(tree[1], ev(tree[2]))
    if k == "atan":
        y, x = ev(tree[1]), ev(tree[2])
        return math.degrees(math.atan2(y, x))
    if k == "neg": return -ev(tree[1])
    return binop(tree[1], ev(tree[2]), ev(tree[3]))

lines = []
for _ in range(1500):
    t, tree = value(4)
    try:
        v = ev(tree)
        if math.isnan(v) or math.isinf(v): raise Bad
        lines.append("%r\t%s" % (v, t))
    except Bad:
        lines.append("error\t" + t)
MALFORMED = ["[1 +]", "[1 + 2", "1 + 2]", "[]", "[*2]", "SIN", "SIN[", "SIN[]", "FOO[1]",
             "ATAN[1]", "ATAN[1]/2", "[1 MOD]", "[2 ** ]", "#", "#<", "#<>", "#<a", "[1..2]",
             "[1 [2]]", "[[[[1]]]", "EXISTS[1]", "EXISTS[#<a]", "[1 EQQ 2]", "-", "+", "[-]",
             "[" * 150 + "1" + "]" * 150]
for m in MALFORMED:
    lines.append("malformed\t" + m)
# Random cuts and insertions: valid or not, they must never panic.
for _ in range(300):
    t, _ = value(3)
    k = rng.randrange(len(t))
    cut = rng.choice([t[:k], t[:k] + t[k + 1:], t[:k] + rng.choice("[]#<>*/+-.") + t[k:]])
    lines.append("mutated\t" + cut)
print("\n".join(lines))
