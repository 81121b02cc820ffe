//! Test helpers for the report tests: a strict little XML reader (enough to
//! prove well-formedness and to look up elements with their ancestors),
//! SVG transforms, and a small scene built by hand.
#![allow(dead_code)]

use std::collections::BTreeMap;
use timplan::path::{Dot, Path};
use timplan::product::{Domain, Grid, Region, RegionKind};

/// An element of a parsed document, with the indices of its ancestors
/// (outermost first) and its own text content.
#[derive(Debug, Clone)]
pub struct Element {
    pub name: String,
    pub attrs: BTreeMap<String, String>,
    pub ancestors: Vec<usize>,
    pub text: String,
}

impl Element {
    pub fn attr(&self, name: &str) -> &str {
        self.attrs.get(name).map(String::as_str).unwrap_or("")
    }

    pub fn num(&self, name: &str) -> f64 {
        self.attr(name).parse().unwrap_or_else(|_| {
            panic!(
                "{}: {name}={:?} is not a number",
                self.name,
                self.attr(name)
            )
        })
    }
}

fn unescape(text: &str, at: usize) -> Result<String, String> {
    let mut out = String::new();
    let mut rest = text;
    while let Some(k) = rest.find('&') {
        out.push_str(&rest[..k]);
        let end = rest[k..]
            .find(';')
            .ok_or(format!("byte {at}: '&' without ';'"))?
            + k;
        let entity = &rest[k + 1..end];
        let c = match entity {
            "amp" => '&',
            "lt" => '<',
            "gt" => '>',
            "quot" => '"',
            "apos" => '\'',
            e if e.starts_with("#x") => char::from_u32(
                u32::from_str_radix(&e[2..], 16)
                    .map_err(|_| format!("byte {at}: bad entity &{e};"))?,
            )
            .ok_or("bad char")?,
            e if e.starts_with('#') => char::from_u32(
                e[1..]
                    .parse()
                    .map_err(|_| format!("byte {at}: bad entity &{e};"))?,
            )
            .ok_or("bad char")?,
            e => return Err(format!("byte {at}: unknown entity &{e};")),
        };
        out.push(c);
        rest = &rest[end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

fn is_name_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | ':' | '.')
}

/// Parses a whole document strictly: one root, every tag closed in order,
/// quoted attributes, no duplicate attribute, only known entities, no raw
/// `<` or `&` in text. A `<!DOCTYPE …>` and comments are allowed.
pub fn parse(doc: &str) -> Result<Vec<Element>, String> {
    let mut elements: Vec<Element> = Vec::new();
    let mut stack: Vec<usize> = Vec::new();
    let mut roots = 0;
    let b = doc.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i] != b'<' {
            let end = doc[i..].find('<').map_or(doc.len(), |k| k + i);
            let text = unescape(&doc[i..end], i)?;
            if let Some(top) = stack.last() {
                elements[*top].text.push_str(&text);
            } else if !text.trim().is_empty() {
                return Err(format!("byte {i}: text outside the root element"));
            }
            i = end;
            continue;
        }
        let rest = &doc[i..];
        if rest.starts_with("<!--") {
            i += rest.find("-->").ok_or("unclosed comment")? + 3;
        } else if rest.starts_with("<!") || rest.starts_with("<?") {
            i += rest.find('>').ok_or("unclosed declaration")? + 1;
        } else if let Some(r) = rest.strip_prefix("</") {
            let name: String = r.chars().take_while(|c| is_name_char(*c)).collect();
            let close = r.find('>').ok_or(format!("byte {i}: unclosed end tag"))?;
            if r[name.len()..close].trim() != "" {
                return Err(format!("byte {i}: junk in end tag </{name}"));
            }
            match stack.pop() {
                Some(top) if elements[top].name == name => {}
                Some(top) => {
                    return Err(format!(
                        "byte {i}: </{name}> closes <{}>",
                        elements[top].name
                    ));
                }
                None => return Err(format!("byte {i}: </{name}> without an open element")),
            }
            i += 2 + close + 1;
        } else {
            let name: String = rest[1..].chars().take_while(|c| is_name_char(*c)).collect();
            if name.is_empty() {
                return Err(format!("byte {i}: '<' that starts no tag"));
            }
            let mut j = i + 1 + name.len();
            let mut attrs = BTreeMap::new();
            let empty;
            loop {
                let before = j;
                while j < b.len() && (b[j] as char).is_ascii_whitespace() {
                    j += 1;
                }
                let had_space = j > before;
                if doc[j..].starts_with("/>") {
                    empty = true;
                    j += 2;
                    break;
                }
                if doc[j..].starts_with('>') {
                    empty = false;
                    j += 1;
                    break;
                }
                let attr: String = doc[j..].chars().take_while(|c| is_name_char(*c)).collect();
                if attr.is_empty() || !had_space {
                    return Err(format!("byte {j}: bad attribute in <{name}>"));
                }
                j += attr.len();
                if b.get(j) != Some(&b'=') {
                    return Err(format!(
                        "byte {j}: attribute {attr} of <{name}> has no value"
                    ));
                }
                let quote = *b.get(j + 1).ok_or("end of input")?;
                if quote != b'"' && quote != b'\'' {
                    return Err(format!(
                        "byte {j}: attribute {attr} of <{name}> is not quoted"
                    ));
                }
                let end = doc[j + 2..]
                    .find(quote as char)
                    .ok_or("unclosed attribute")?
                    + j
                    + 2;
                let raw = &doc[j + 2..end];
                if raw.contains('<') {
                    return Err(format!("byte {j}: '<' in attribute {attr} of <{name}>"));
                }
                if attrs.insert(attr.clone(), unescape(raw, j)?).is_some() {
                    return Err(format!("byte {j}: attribute {attr} twice in <{name}>"));
                }
                j = end + 1;
            }
            if stack.is_empty() {
                roots += 1;
            }
            elements.push(Element {
                name,
                attrs,
                ancestors: stack.clone(),
                text: String::new(),
            });
            if !empty {
                stack.push(elements.len() - 1);
            }
            i = j;
        }
    }
    if let Some(top) = stack.last() {
        return Err(format!("<{}> is never closed", elements[*top].name));
    }
    if roots != 1 {
        return Err(format!("{roots} root elements, expected 1"));
    }
    // SVG drops the line breaks around text content (xml:space default).
    for e in &mut elements {
        e.text = e.text.trim().to_string();
    }
    Ok(elements)
}

/// An affine map `[a, b, c, d, e, f]`: `(x, y) → (a·x + c·y + e, b·x + d·y + f)`.
pub type Affine = [f64; 6];

pub fn compose(outer: Affine, inner: Affine) -> Affine {
    let [a, b, c, d, e, f] = outer;
    let [a2, b2, c2, d2, e2, f2] = inner;
    [
        a * a2 + c * b2,
        b * a2 + d * b2,
        a * c2 + c * d2,
        b * c2 + d * d2,
        a * e2 + c * f2 + e,
        b * e2 + d * f2 + f,
    ]
}

/// Parses `translate(x y)`, `scale(sx sy)` and `rotate(a [cx cy])` lists
/// (all the pictures use).
pub fn transform(text: &str) -> Affine {
    let mut m = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0];
    for part in text.split(')').map(str::trim).filter(|p| !p.is_empty()) {
        let (op, args) = part.split_once('(').expect("op(args)");
        let v: Vec<f64> = args
            .split([' ', ','])
            .filter(|s| !s.is_empty())
            .map(|s| s.parse().unwrap())
            .collect();
        let t = match op.trim() {
            "translate" => [1.0, 0.0, 0.0, 1.0, v[0], *v.get(1).unwrap_or(&0.0)],
            "scale" => [v[0], 0.0, 0.0, *v.get(1).unwrap_or(&v[0]), 0.0, 0.0],
            "rotate" => {
                let (s, c) = v[0].to_radians().sin_cos();
                let (cx, cy) = (*v.get(1).unwrap_or(&0.0), *v.get(2).unwrap_or(&0.0));
                let about = |x: f64, y: f64| [1.0, 0.0, 0.0, 1.0, x, y];
                compose(
                    compose(about(cx, cy), [c, s, -s, c, 0.0, 0.0]),
                    about(-cx, -cy),
                )
            }
            other => panic!("transform {other} not expected here"),
        };
        m = compose(m, t);
    }
    m
}

/// The map an `<svg>` viewport sets up: its `viewBox` stretched onto
/// `x, y, width, height` (`preserveAspectRatio="none"`, or equal aspects).
fn viewport(e: &Element) -> Affine {
    let Some(vb) = e.attrs.get("viewBox") else {
        return [1.0, 0.0, 0.0, 1.0, 0.0, 0.0];
    };
    let v: Vec<f64> = vb.split(' ').map(|x| x.parse().unwrap()).collect();
    let get = |name: &str| e.attrs.get(name).map_or(0.0, |x| x.parse().unwrap());
    let (sx, sy) = (get("width") / v[2], get("height") / v[3]);
    [sx, 0.0, 0.0, sy, get("x") - sx * v[0], get("y") - sy * v[1]]
}

/// The map from an element's own coordinates to the page.
pub fn to_page(elements: &[Element], k: usize) -> Affine {
    let mut m = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0];
    for &a in elements[k].ancestors.iter().chain(std::iter::once(&k)) {
        if elements[a].name == "svg" {
            m = compose(m, viewport(&elements[a]));
        }
        if let Some(t) = elements[a].attrs.get("transform") {
            m = compose(m, transform(t));
        }
    }
    m
}

pub fn apply(m: Affine, p: [f64; 2]) -> [f64; 2] {
    [
        m[0] * p[0] + m[2] * p[1] + m[4],
        m[1] * p[0] + m[3] * p[1] + m[5],
    ]
}

/// Whether element `k` lies inside an element with `class="…"`.
pub fn within(elements: &[Element], k: usize, class: &str) -> bool {
    elements[k]
        .ancestors
        .iter()
        .any(|a| elements[*a].attr("class") == class)
}

/// The indices of the panel groups, in document order.
pub fn panels(elements: &[Element]) -> Vec<usize> {
    (0..elements.len())
        .filter(|k| elements[*k].name == "g" && elements[*k].attr("class") == "panel")
        .collect()
}

/// Elements inside ancestor `a`.
pub fn inside(elements: &[Element], a: usize) -> Vec<usize> {
    (0..elements.len())
        .filter(|k| elements[*k].ancestors.contains(&a))
        .collect()
}

/// Area of `[x0, x1] × [y0, y1]` inside cell `(ix, iy)` of edge `cell`, as a
/// fraction of the cell: the exact clipping of spec §1 for rectangles.
pub fn rect_fraction(rect: [f64; 4], ix: usize, iy: usize, cell: f64) -> f64 {
    let [x0, y0, x1, y1] = rect;
    let ox = (x1.min((ix + 1) as f64 * cell) - x0.max(ix as f64 * cell)).max(0.0);
    let oy = (y1.min((iy + 1) as f64 * cell) - y0.max(iy as f64 * cell)).max(0.0);
    ox * oy / (cell * cell)
}

/// The small scene of the tests: a 10 × 8 mm domain, 1 mm cells, a cooling
/// rectangle `[1.5, 8.5] × [1.5, 6.5]` (half cells on its edges), a taboo
/// square `[0, 1] × [7, 8]`, a stroke and a dot, a deposit along the stroke
/// and two checkpoints (0.5 and 0.4 mm), the second with one void cell.
pub struct SmallScene {
    pub grid: Grid,
    pub domain: Domain,
    pub cooling: Vec<Region>,
    pub taboo: Vec<Region>,
    pub path: Path,
    pub cool: Vec<f64>,
    pub tab: Vec<f64>,
    pub v0: Vec<f64>,
    pub comp: [Vec<f64>; 2],
    pub voids: [Vec<bool>; 2],
}

pub const COOLING_RECT: [f64; 4] = [1.5, 1.5, 8.5, 6.5];
pub const TABOO_RECT: [f64; 4] = [0.0, 7.0, 1.0, 8.0];
pub const VOID_CELL: (usize, usize) = (5, 4);

fn ring(r: [f64; 4]) -> Vec<[f64; 2]> {
    vec![[r[0], r[1]], [r[2], r[1]], [r[2], r[3]], [r[0], r[3]]]
}

impl SmallScene {
    pub fn new() -> SmallScene {
        let grid = Grid {
            nx: 10,
            ny: 8,
            cell: 1.0,
        };
        let cells = grid.nx * grid.ny;
        let frac = |r: [f64; 4]| -> Vec<f64> {
            (0..cells)
                .map(|c| rect_fraction(r, c % grid.nx, c / grid.nx, 1.0))
                .collect()
        };
        let cool = frac(COOLING_RECT);
        let tab = frac(TABOO_RECT);
        let mut path =
            Path::from_strokes(vec![vec![[2.0, 4.0], [8.0, 4.0], [8.0, 5.5], [2.0, 5.5]]]);
        path.dots.push(Dot {
            at: [5.0, 2.5],
            volume_mm3: 0.3,
        });
        let v0: Vec<f64> = (0..cells)
            .map(|c| {
                if (3..6).contains(&(c / 10)) && (2..9).contains(&(c % 10)) {
                    0.4 + 0.05 * (c % 10) as f64
                } else {
                    0.0
                }
            })
            .collect();
        let comp0: Vec<f64> = (0..cells)
            .map(|c| {
                if (2..7).contains(&(c / 10)) && (1..9).contains(&(c % 10)) {
                    1.0
                } else {
                    0.0
                }
            })
            .collect();
        let mut comp1 = comp0.clone();
        let (vx, vy) = VOID_CELL;
        comp1[vy * 10 + vx] = 0.0;
        let mut voids1 = vec![false; cells];
        voids1[vy * 10 + vx] = true;
        SmallScene {
            grid,
            domain: Domain {
                width: 10.0,
                height: 8.0,
                cell: 1.0,
            },
            cooling: vec![Region {
                kind: RegionKind::Cooling,
                index: 0,
                outer: ring(COOLING_RECT),
                holes: vec![],
                circle: None,
                name: None,
                vent: false,
                min_coverage: None,
            }],
            taboo: vec![Region {
                kind: RegionKind::Taboo,
                index: 0,
                outer: ring(TABOO_RECT),
                holes: vec![],
                circle: None,
                name: None,
                vent: false,
                min_coverage: None,
            }],
            path,
            cool,
            tab,
            v0,
            comp: [comp0, comp1],
            voids: [vec![false; cells], voids1],
        }
    }

    pub fn scene(&self) -> timplan::report::Scene<'_> {
        use timplan::report::{CheckpointView, Scene};
        Scene {
            title: "Small pad",
            grid: self.grid,
            domain: self.domain,
            cool: &self.cool,
            tab: &self.tab,
            cooling_regions: &self.cooling,
            taboo_regions: &self.taboo,
            path: Some(&self.path),
            bead_width_mm: 1.2,
            deposit: Some(&self.v0),
            checkpoints: vec![
                CheckpointView {
                    gap_mm: 0.5,
                    coverage: &self.comp[0],
                    voids: &self.voids[0],
                },
                CheckpointView {
                    gap_mm: 0.4,
                    coverage: &self.comp[1],
                    voids: &self.voids[1],
                },
            ],
            initial_voids: None,
            legend: vec![
                ("coverage".into(), "91.7 %".into()),
                ("overflow ratio".into(), "0.090".into()),
            ],
            regions: vec![],
            as_run: false,
        }
    }
}
