//! Products from DXF drawings (`docs/cad.md`), on drawings written by an
//! independent writer (ezdxf, `tests/data/drawings/make_drawings.py`).

use std::path::{Path as FsPath, PathBuf};

use timplan::model::{Model, ModelOptions};
use timplan::path::Path;
use timplan::product::{Masks, Product};

fn data(name: &str) -> PathBuf {
    FsPath::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/drawings")
        .join(name)
}

/// A product with a `[drawing]` table, as if in tests/data/drawings/.
fn drawn(drawing: &str, extra: &str) -> Result<(Product, Vec<String>), String> {
    let text = format!(
        "name = \"plate\"\n[drawing]\nfile = \"{drawing}\"\n{extra}\n\
         [process]\ngap = 0.4\nbead_width = 2.0\n"
    );
    let file = data("product.toml");
    Product::from_toml_str_with_notes(&text, &file.display().to_string()).map_err(|e| e.to_string())
}

const PLATE_DOMAIN: &str = "[domain]\nwidth = 60.0\nheight = 40.0\ncell = 1.0\n";

fn plate(drawing: &str, origin: [f64; 2]) -> (Product, Vec<String>) {
    let extra = format!(
        "cooling = [\"TIM\"]\ntaboo = [\"screws\", \"KEEPOUT*\"]\norigin = [{:?}, {:?}]\n{PLATE_DOMAIN}",
        origin[0], origin[1]
    );
    drawn(drawing, &extra).unwrap()
}

fn typed_plate() -> Product {
    Product::load(&data("plate-typed.toml")).unwrap()
}

/// A serpentine over both pads and the keep-out's edge.
fn serpentine() -> Path {
    let mut stroke = Vec::new();
    for (k, y) in [10.0, 14.0, 18.0, 22.0, 26.0, 30.0].iter().enumerate() {
        let (a, b) = if k % 2 == 0 { (9.0, 53.0) } else { (53.0, 9.0) };
        stroke.push([a, *y]);
        stroke.push([b, *y]);
    }
    Path::from_strokes(vec![stroke, vec![[31.0, 36.0], [49.0, 36.0]]])
}

fn assert_same_product(drawn: &Product, typed: &Product, what: &str) {
    let (a, b) = (Masks::new(drawn), Masks::new(typed));
    assert_eq!(a.grid, b.grid, "{what}: grid");
    for (name, x, y) in [("cool", &a.cool, &b.cool), ("tab", &a.tab, &b.tab)] {
        for (i, (u, v)) in x.iter().zip(y).enumerate() {
            assert!((u - v).abs() <= 1e-9, "{what}: M_{name}[{i}] {u} vs {v}");
        }
    }
    let options = ModelOptions::default();
    let (ma, mb) = (Model::new(drawn, options), Model::new(typed, options));
    let path = serpentine();
    let ea = ma.evaluate(&path, &mut ma.workspace()).unwrap();
    let eb = mb.evaluate(&path, &mut mb.workspace()).unwrap();
    let pairs = [
        ("objective", ea.objective, eb.objective),
        ("coverage", ea.metrics.coverage, eb.metrics.coverage),
        ("taboo", ea.metrics.taboo, eb.metrics.taboo),
        ("void", ea.metrics.void, eb.metrics.void),
        ("amount", ea.metrics.amount_mm3, eb.metrics.amount_mm3),
        ("lost", ea.metrics.lost_mm3, eb.metrics.lost_mm3),
    ];
    for (name, u, v) in pairs {
        assert!(
            (u - v).abs() <= 1e-9 * v.abs().max(1.0),
            "{what}: {name} {u} vs {v}"
        );
    }
    assert!(ea.metrics.coverage > 0.3, "the path covers something");
    assert!(ea.metrics.taboo > 0.0, "and touches the keep-out");
}

#[test]
fn every_version_and_unit_of_the_plate_is_the_typed_product() {
    let typed = typed_plate();
    for (file, origin) in [
        ("plate-r12.dxf", [100.0, 50.0]),
        ("plate-r2018.dxf", [100.0, 50.0]),
        ("plate-r2000-inch.dxf", [100.0 / 25.4, 50.0 / 25.4]),
    ] {
        let (product, notes) = plate(file, origin);
        assert_eq!(product.cooling.len(), 2, "{file}: two pads");
        assert_eq!(
            product.cooling.iter().map(|r| r.holes.len()).sum::<usize>(),
            1
        );
        assert_eq!(
            product.taboo.len(),
            5,
            "{file}: four screws and the keep-out"
        );
        assert_eq!(
            product.taboo.iter().filter(|r| r.circle.is_some()).count(),
            4,
            "{file}: screws through block inserts stay circles"
        );
        assert_same_product(&product, &typed, file);
        let text = notes.join("\n");
        assert!(text.contains("clipped to it"), "{file}: {text}");
        assert!(
            text.contains("TEXT ×1"),
            "{file}: ignored text counted: {text}"
        );
        assert_eq!(
            text.contains("assumed mm"),
            file.contains("r12"),
            "{file}: only R12 has no $INSUNITS: {text}"
        );
    }
}

#[test]
fn drawn_regions_are_named_by_layer_and_handle() {
    let (product, _) = plate("plate-r2018.dxf", [100.0, 50.0]);
    let names: Vec<String> = product.taboo.iter().map(|r| r.display_name()).collect();
    assert!(
        names
            .iter()
            .any(|n| n.starts_with("SCREWS: CIRCLE #") && n.contains("in block SCREW (INSERT #")),
        "{names:?}"
    );
    assert!(
        names
            .iter()
            .any(|n| n.starts_with("KEEPOUT-USB: LWPOLYLINE #"))
    );
}

#[test]
fn without_a_domain_the_drawn_extent_grows_by_the_margin() {
    let (product, notes) = drawn(
        "plate-r2018.dxf",
        "cooling = [\"TIM\"]\ntaboo = [\"SCREWS\"]\nmargin = 2.0",
    )
    .unwrap();
    // Screws from (1.5, 1.5) to (58.5, 38.5) in the plate's frame.
    let d = product.domain;
    assert!(
        (d.width - 61.0).abs() < 1e-9 && (d.height - 41.0).abs() < 1e-9,
        "{d:?}"
    );
    assert!((d.cell - 61.0 / 50.0).abs() < 1e-12);
    assert!(
        notes.iter().any(|n| n.contains("grown by 2 mm")),
        "{notes:?}"
    );
    let c = product.taboo[0].circle.unwrap().center;
    assert!(c[0] >= 4.0 - 1.5 + 2.0 - 1e-9, "{c:?}");
}

/// Distance from `p` to the closed polygon's boundary.
fn to_ring(p: [f64; 2], ring: &[[f64; 2]]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|i| seg_dist(p, ring[i], ring[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

fn seg_dist(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    timplan::geom::dist2_point_segment(p, a, b).sqrt()
}

#[test]
fn curves_meet_the_chord_error_rule() {
    // Cell 1 mm: chord error at most 0.05 mm. The reference is ezdxf's own
    // flattening to 1e-4 mm.
    let (product, _) = drawn(
        "curves-r2018.dxf",
        "cooling = [\"TIM\"]\n[domain]\nwidth = 80.0\nheight = 90.0\ncell = 1.0\n",
    )
    .unwrap();
    let reference: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data("curves.json")).unwrap()).unwrap();
    let reference = reference.as_object().unwrap();
    assert_eq!(product.cooling.len(), reference.len());
    let tol = 1.0 / 20.0;
    let ref_err = 1e-4;
    for region in &product.cooling {
        let name = region.display_name();
        let handle = name.split('#').nth(1).unwrap().split(' ').next().unwrap();
        let dense: Vec<[f64; 2]> = reference[handle]["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
            .collect();
        let ours = &region.outer;
        // Every vertex lies on the curve; the curve is never farther than
        // the tolerance from the polygon; and not too finely cut either.
        for &v in ours {
            let d = to_ring(v, &dense);
            assert!(
                d <= ref_err + 1e-9,
                "{name}: vertex {v:?} is {d} mm off the curve"
            );
        }
        let worst = dense.iter().map(|&p| to_ring(p, ours)).fold(0.0, f64::max);
        assert!(worst <= tol + ref_err, "{name}: chord error {worst} mm");
        assert!(
            worst > tol / 8.0,
            "{name}: cut far finer than needed ({worst} mm)"
        );
        assert!(
            region.circle.is_none(),
            "a cooling circle follows the chord rule"
        );
    }
}

fn error_of(drawing: &str, extra: &str) -> String {
    match drawn(drawing, &format!("{extra}\n{PLATE_DOMAIN}")) {
        Ok(_) => panic!("{drawing} was accepted"),
        Err(e) => e,
    }
}

#[test]
fn an_open_chain_names_its_loose_ends() {
    let e = error_of("err-open-chain.dxf", "cooling = [\"TIM\"]");
    assert!(e.contains("err-open-chain.dxf: layer TIM, LINE #"), "{e}");
    assert!(e.contains("does not close into a ring"), "{e}");
    assert!(
        e.contains("(0.000000, 10.500000)") && e.contains("(0.000000, 10.000000)"),
        "{e}"
    );
    assert!(e.contains("0.500000 mm apart"), "{e}");
}

#[test]
fn an_unknown_layer_lists_the_layers_there_are() {
    let e = error_of("plate-r2018.dxf", "cooling = [\"TIMM\"]");
    assert!(e.contains("no layer matches \"TIMM\""), "{e}");
    assert!(e.contains("KEEPOUT-USB") && e.contains("TIM"), "{e}");
    assert!(
        e.starts_with(&data("product.toml").display().to_string()),
        "{e}"
    );
}

#[test]
fn an_empty_layer_says_what_it_holds() {
    let e = error_of(
        "err-empty-layer.dxf",
        "cooling = [\"TIM\"]\ntaboo = [\"KEEPOUT-USB\"]",
    );
    assert!(e.contains("layer \"KEEPOUT-USB\" is empty"), "{e}");
    assert!(e.contains("TEXT ×1"), "{e}");
}

#[test]
fn cooling_regions_from_two_layers_must_not_overlap() {
    let e = error_of("err-overlap.dxf", "cooling = [\"TIM\", \"PADS\"]");
    assert!(e.contains("overlaps"), "{e}");
    assert!(
        e.contains("\"PADS: LWPOLYLINE #") && e.contains("\"TIM: LWPOLYLINE #"),
        "{e}"
    );
    assert!(e.contains("12.000000 mm²"), "{e}");
}

#[test]
fn a_self_intersecting_polyline_is_refused_where_it_crosses() {
    let e = error_of("err-self-intersecting.dxf", "cooling = [\"TIM\"]");
    assert!(e.contains("layer TIM, LWPOLYLINE #"), "{e}");
    assert!(e.contains("intersects itself"), "{e}");
}

#[test]
fn a_drawing_without_units_is_read_as_mm_and_says_so() {
    let (product, notes) = drawn(
        "err-no-units.dxf",
        &format!("cooling = [\"TIM\"]\n{PLATE_DOMAIN}"),
    )
    .unwrap();
    assert!(
        notes
            .iter()
            .any(|n| n.contains("gives no units") && n.contains("assumed mm")),
        "{notes:?}"
    );
    assert!((product.cooling[0].area_mm2() - 100.0).abs() < 1e-9);
    // Told otherwise, the same drawing is in inches.
    let (product, notes) = drawn(
        "err-no-units.dxf",
        "cooling = [\"TIM\"]\nunits = \"inch\"\n[domain]\nwidth = 300.0\nheight = 300.0\n",
    )
    .unwrap();
    assert!(notes.iter().all(|n| !n.contains("assumed")), "{notes:?}");
    assert!((product.cooling[0].area_mm2() - 100.0 * 25.4 * 25.4).abs() < 1e-6);
}

#[test]
fn unreadable_drawings_and_bad_tables_are_clear_errors() {
    let e = error_of("err-not-dxf.dxf", "cooling = [\"TIM\"]");
    assert!(
        e.contains("err-not-dxf.dxf: cannot read the drawing"),
        "{e}"
    );
    let e = error_of("missing.dxf", "cooling = [\"TIM\"]");
    assert!(e.contains("missing.dxf: cannot read the drawing"), "{e}");
    let e = error_of(
        "plate-r2018.dxf",
        "cooling = [\"TIM\"]\nunits = \"furlong\"",
    );
    assert!(
        e.contains("is not a unit; accepted: mm, cm, m, um, inch"),
        "{e}"
    );
    let e = error_of("plate-r2018.dxf", "colling = [\"TIM\"]");
    assert!(e.contains("unknown key `colling` in drawing"), "{e}");
    let e = error_of("plate-r2018.dxf", "");
    assert!(e.contains("[drawing] maps no layer"), "{e}");
}

#[test]
fn a_cooling_region_sticking_out_of_the_domain_is_still_an_error() {
    let e = error_of(
        "plate-r2018.dxf",
        "cooling = [\"KEEPOUT*\"]\norigin = [100.0, 50.0]",
    );
    assert!(e.contains("lies partly outside the domain"), "{e}");
    assert!(e.contains("KEEPOUT-USB: LWPOLYLINE #"), "{e}");
}

mod written_back {
    //! A random product written as a DXF (by the `dxf` crate, ASCII or
    //! binary) and read back gives the same masks, to the clipping
    //! tolerance of docs/model.md §1 (1e-9 per cell).
    use super::*;
    use dxf::entities::{Circle, Entity, EntityType, Line, LwPolyline};
    use dxf::{LwPolylineVertex, Point as DxfPoint};
    use proptest::prelude::*;

    /// A star-shaped ring around `c` (radii `r`, sorted angles): simple.
    fn star(c: [f64; 2], radii: &[f64], turn: f64) -> Vec<[f64; 2]> {
        let n = radii.len();
        (0..n)
            .map(|k| {
                let a = turn + 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                [c[0] + radii[k] * a.cos(), c[1] + radii[k] * a.sin()]
            })
            .collect()
    }

    #[derive(Debug, Clone)]
    enum Slot {
        Empty,
        /// A cooling star, maybe with a square hole, drawn as a polyline or
        /// as lines.
        Pad {
            radii: Vec<f64>,
            turn: f64,
            hole: bool,
            as_lines: bool,
        },
        Screw {
            radius: f64,
        },
    }

    fn slot() -> impl Strategy<Value = Slot> {
        prop_oneof![
            Just(Slot::Empty),
            (
                prop::collection::vec(2.5..4.8f64, 3..12),
                0.0..6.3f64,
                any::<bool>(),
                any::<bool>()
            )
                .prop_map(|(radii, turn, hole, as_lines)| Slot::Pad {
                    radii,
                    turn,
                    hole,
                    as_lines
                }),
            (0.3..4.9f64).prop_map(|radius| Slot::Screw { radius }),
        ]
    }

    fn fmt_ring(ring: &[[f64; 2]]) -> String {
        let pts: Vec<String> = ring
            .iter()
            .map(|p| format!("[{:?}, {:?}]", p[0], p[1]))
            .collect();
        format!("[{}]", pts.join(", "))
    }

    fn add(drawing: &mut dxf::Drawing, layer: &str, specific: EntityType) {
        let mut entity = Entity::new(specific);
        entity.common.layer = layer.to_string();
        drawing.add_entity(entity);
    }

    fn polyline(ring: &[[f64; 2]]) -> EntityType {
        EntityType::LwPolyline(LwPolyline {
            flags: 1,
            vertices: ring
                .iter()
                .map(|p| LwPolylineVertex {
                    x: p[0],
                    y: p[1],
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
        #[test]
        fn a_product_written_as_dxf_reads_back_to_the_same_masks(
            slots in prop::collection::vec(slot(), 6),
            cell in 0.35..2.0f64,
            origin in (-50.0..50.0f64, -50.0..50.0f64),
            binary in any::<bool>(),
        ) {
            let mut typed = format!(
                "name = \"p\"\n[domain]\nwidth = 30.0\nheight = 20.0\ncell = {cell:?}\n\
                 [process]\ngap = 0.4\nbead_width = 2.0\n"
            );
            let mut dxf = dxf::Drawing::new();
            dxf.header.version = dxf::enums::AcadVersion::R2000;
            dxf.header.default_drawing_units = dxf::enums::Units::Millimeters;
            let to_drawing = |p: [f64; 2]| [p[0] + origin.0, p[1] + origin.1];
            let mut any_pad = false;
            for (k, slot) in slots.iter().enumerate() {
                let c = [5.0 + 10.0 * (k % 3) as f64, 5.0 + 10.0 * (k / 3) as f64];
                match slot {
                    Slot::Empty => {}
                    Slot::Pad { radii, turn, hole, as_lines } => {
                        any_pad = true;
                        let outer = star(c, radii, *turn);
                        let square = vec![
                            // Inside any star: its edges stay ≥ 2.5·cos 60° from c.
                            [c[0] - 0.5, c[1] - 0.5], [c[0] + 0.5, c[1] - 0.5],
                            [c[0] + 0.5, c[1] + 0.5], [c[0] - 0.5, c[1] + 0.5],
                        ];
                        typed += &format!("[[cooling]]\nouter = {}\n", fmt_ring(&outer));
                        if *hole {
                            typed += &format!("holes = [{}]\n", fmt_ring(&square));
                        }
                        let drawn: Vec<[f64; 2]> = outer.iter().map(|&p| to_drawing(p)).collect();
                        if *as_lines {
                            for i in 0..drawn.len() {
                                let (a, b) = (drawn[i], drawn[(i + 1) % drawn.len()]);
                                add(&mut dxf, "TIM", EntityType::Line(Line::new(
                                    DxfPoint::new(a[0], a[1], 0.0),
                                    DxfPoint::new(b[0], b[1], 0.0),
                                )));
                            }
                        } else {
                            add(&mut dxf, "TIM", polyline(&drawn));
                        }
                        if *hole {
                            let drawn: Vec<[f64; 2]> = square.iter().map(|&p| to_drawing(p)).collect();
                            add(&mut dxf, "TIM", polyline(&drawn));
                        }
                    }
                    Slot::Screw { radius } => {
                        typed += &format!(
                            "[[taboo]]\ncircle = {{ center = [{:?}, {:?}], radius = {radius:?} }}\n",
                            c[0], c[1]
                        );
                        let d = to_drawing(c);
                        add(&mut dxf, "SCREWS", EntityType::Circle(Circle::new(
                            DxfPoint::new(d[0], d[1], 0.0), *radius,
                        )));
                    }
                }
            }
            prop_assume!(any_pad);
            let dir = tempfile::tempdir().unwrap();
            let file = dir.path().join("random.dxf");
            if binary {
                dxf.save_file_binary(&file).unwrap();
            } else {
                dxf.save_file(&file).unwrap();
            }
            let typed = Product::from_toml_str(&typed, "typed.toml").unwrap();
            let any_screw = slots.iter().any(|s| matches!(s, Slot::Screw { .. }));
            let drawn_text = format!(
                "name = \"p\"\n[drawing]\nfile = \"random.dxf\"\ncooling = [\"TIM\"]\n\
                 taboo = [{}]\norigin = [{:?}, {:?}]\n\
                 [domain]\nwidth = 30.0\nheight = 20.0\ncell = {cell:?}\n\
                 [process]\ngap = 0.4\nbead_width = 2.0\n",
                if any_screw { "\"SCREWS\"" } else { "" },
                origin.0, origin.1
            );
            let product_file = dir.path().join("product.toml");
            let drawn = Product::from_toml_str(&drawn_text, &product_file.display().to_string())
                .map_err(|e| TestCaseError::fail(e.to_string()))?;
            let (a, b) = (Masks::new(&drawn), Masks::new(&typed));
            prop_assert_eq!(a.grid, b.grid);
            for (x, y) in a.cool.iter().zip(&b.cool).chain(a.tab.iter().zip(&b.tab)) {
                prop_assert!((x - y).abs() <= 1e-9, "{} vs {}", x, y);
            }
        }
    }
}

mod cli {
    //! `product from-dxf`, `import DRAWING.dxf`, and the coverage per region
    //! of `evaluate`, `compare`, `render` and `optimize`.
    use super::*;
    use std::process::Command;

    fn timplan(args: &[&str]) -> std::process::Output {
        Command::new(env!("CARGO_BIN_EXE_timplan"))
            .args(args)
            .output()
            .unwrap()
    }

    fn sample(name: &str) -> String {
        FsPath::new(env!("CARGO_MANIFEST_DIR"))
            .join("samples")
            .join(name)
            .display()
            .to_string()
    }

    #[test]
    fn from_dxf_writes_the_product_the_drawing_table_reads() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("product.toml");
        let run = timplan(&[
            "product",
            "from-dxf",
            &sample("f-dxf-baseplate.dxf"),
            "--cooling",
            "TIM",
            "--taboo",
            "SCREWS",
            "KEEPOUT*",
            "--vent",
            "SCREWS",
            "--origin",
            "200",
            "100",
            "--domain",
            "70",
            "50",
            "--cell",
            "1",
            "--gap",
            "0.4",
            "--bead-width",
            "2",
            "-o",
            out.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(run.status.success(), "{stderr}");
        assert!(stderr.contains("clipped to it"), "{stderr}");
        let written = Product::load(&out).unwrap();
        let drawn = Product::load(FsPath::new(&sample("f-dxf-baseplate.toml"))).unwrap();
        // The typed-out file holds the same numbers, bit for bit.
        assert_eq!(Masks::new(&written), Masks::new(&drawn));
        assert_eq!(written.cooling, drawn.cooling);
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(text.contains("name = \"SCREWS: CIRCLE #"), "{text}");
        // The screws vent (docs/model.md §1), the connector's keep-out not,
        // in the drawing's table and in the file typed out alike.
        let vents = |p: &Product| p.taboo.iter().filter(|z| z.vent).count();
        assert_eq!((vents(&written), vents(&drawn)), (4, 4));
        assert_eq!(written.taboo.len(), 5);
        assert_eq!(text.matches("vent = true").count(), 4);
        assert!(Masks::new(&drawn).has_vents());
        // An existing file is not replaced without --force.
        let again = timplan(&[
            "product",
            "from-dxf",
            &sample("f-dxf-baseplate.dxf"),
            "--cooling",
            "TIM",
            "--gap",
            "0.4",
            "--bead-width",
            "2",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(again.status.code(), Some(2));
        assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
    }

    /// `product from-dxf … --min-coverage ENTRY…` into a fresh folder: the
    /// run and the file it wrote (if any).
    fn from_dxf_with_floors(entries: &[&str]) -> (std::process::Output, Option<Product>) {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("product.toml");
        let mut args = vec![
            "product",
            "from-dxf",
            "SAMPLE",
            "--cooling",
            "TIM",
            "--origin",
            "200",
            "100",
            "--domain",
            "70",
            "50",
            "--gap",
            "0.4",
            "--bead-width",
            "2",
            "-o",
            out.to_str().unwrap(),
            "--min-coverage",
        ];
        let drawing = sample("f-dxf-baseplate.dxf");
        args[2] = &drawing;
        args.extend(entries);
        let run = timplan(&args);
        let product = out.exists().then(|| Product::load(&out).unwrap());
        (run, product)
    }

    #[test]
    fn from_dxf_sets_floors_for_all_by_layer_and_by_name() {
        // docs/model.md §4.5: the sample's two TIM regions; a name beats a
        // layer, which beats the bare share.
        let floors = |p: &Product| -> Vec<(String, Option<f64>)> {
            p.cooling
                .iter()
                .map(|r| (r.display_name(), r.min_coverage))
                .collect()
        };
        let (run, product) = from_dxf_with_floors(&["0.85"]);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let all = floors(&product.unwrap());
        assert_eq!(all.len(), 2);
        assert!(all.iter().all(|(_, m)| *m == Some(0.85)), "{all:?}");
        let (run, product) = from_dxf_with_floors(&["0.85", "tim=0.9", "TIM: LINE #39=0.95"]);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(run.status.success(), "{stderr}");
        assert!(
            stderr.contains("2 cooling regions (2 with a floor)"),
            "{stderr}"
        );
        assert_eq!(
            floors(&product.unwrap()),
            vec![
                ("TIM: LWPOLYLINE #38".to_string(), Some(0.9)),
                ("TIM: LINE #39".to_string(), Some(0.95)),
            ]
        );
        // One region alone: the other has no floor.
        let (_, product) = from_dxf_with_floors(&["TIM: LWPOLYLINE #38=1"]);
        assert_eq!(
            floors(&product.unwrap())
                .into_iter()
                .map(|(_, m)| m)
                .collect::<Vec<_>>(),
            vec![Some(1.0), None]
        );
    }

    #[test]
    fn from_dxf_refuses_a_bad_floor_and_writes_nothing() {
        for (entries, says) in [
            (
                &["PADZ=0.9"][..],
                "\"PADZ\" matches no cooling region's layer or name (cooling layers: TIM",
            ),
            (&["90"][..], "not a percentage: 0.9 for 90 %"),
            (&["0"][..], "must be a share of the region in (0, 1]"),
            (&["TIM=x"][..], "must be a share of the region in (0, 1]"),
            (
                &["0.9", "0.8"][..],
                "--min-coverage 0.9 and 0.8 both set the floor of TIM: LWPOLYLINE #38",
            ),
        ] {
            let (run, product) = from_dxf_with_floors(entries);
            let stderr = String::from_utf8_lossy(&run.stderr);
            assert_eq!(run.status.code(), Some(2), "{entries:?}: {stderr}");
            assert!(stderr.contains(says), "{entries:?}: {stderr}");
            assert!(product.is_none(), "{entries:?}");
        }
    }

    #[test]
    fn from_dxf_refuses_an_unknown_layer_and_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("product.toml");
        let run = timplan(&[
            "product",
            "from-dxf",
            &sample("f-dxf-baseplate.dxf"),
            "--cooling",
            "PADZ",
            "--gap",
            "0.4",
            "--bead-width",
            "2",
            "-o",
            out.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains("no layer matches \"PADZ\""), "{stderr}");
        assert!(!out.exists());
    }

    #[test]
    fn the_expert_path_is_read_from_its_layer_in_drawing_order() {
        let run = timplan(&[
            "import",
            &sample("f-dxf-baseplate.dxf"),
            "--layer",
            "PATH",
            "--dots",
            "DOTS",
            "--dot-volume",
            "12.5",
            "--origin",
            "200",
            "100",
        ]);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let path = Path::from_json_str(&String::from_utf8_lossy(&run.stdout), "out").unwrap();
        assert_eq!(path.strokes.len(), 2);
        assert_eq!(path.strokes[0][0], [9.0, 12.0]);
        assert_eq!(path.strokes[0].len(), 10);
        assert_eq!(path.strokes[1][0], [41.0, 11.0]);
        assert_eq!(path.dots.len(), 2);
        assert_eq!(path.dots[0].at, [16.0, 15.0]);
        assert_eq!(path.dots[0].volume_mm3, 12.5);
        assert_eq!(path.amount_mm3, None, "the product's default amount");
        // Nearest-next from the right pad's far corner runs that pad first,
        // from its nearer end.
        let run = timplan(&[
            "import",
            &sample("f-dxf-baseplate.dxf"),
            "--layer",
            "PATH",
            "--origin",
            "200",
            "100",
            "--order",
            "nearest",
            "--start",
            "62",
            "22",
        ]);
        let path = Path::from_json_str(&String::from_utf8_lossy(&run.stdout), "out").unwrap();
        assert_eq!(path.strokes[0][0], [60.0, 21.0]);
        assert_eq!(path.strokes[1][0], [27.0, 36.0]);
    }

    #[test]
    fn a_dots_layer_needs_a_volume() {
        let run = timplan(&["import", &sample("f-dxf-baseplate.dxf"), "--dots", "DOTS"]);
        assert_eq!(run.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&run.stderr).contains("dots need a volume"));
    }

    #[test]
    fn evaluate_gives_coverage_per_named_region() {
        let expert = FsPath::new(env!("CARGO_MANIFEST_DIR"))
            .join("samples/experts/f-dxf-baseplate/drawn.json");
        let run = timplan(&[
            "evaluate",
            &sample("f-dxf-baseplate.toml"),
            expert.to_str().unwrap(),
            "--json",
        ]);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let json: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
        let regions = json["regions"].as_array().unwrap();
        assert_eq!(regions.len(), 2);
        assert!(
            regions[0]["name"]
                .as_str()
                .unwrap()
                .starts_with("TIM: LWPOLYLINE #")
        );
        // The total is the area-weighted mean of the regions' coverage.
        let (mut covered, mut area) = (0.0, 0.0);
        for r in regions {
            let (c, a) = (
                r["coverage"].as_f64().unwrap(),
                r["area_mm2"].as_f64().unwrap(),
            );
            assert!((0.0..=1.0).contains(&c));
            covered += c * a;
            area += a;
        }
        let total = json["coverage"].as_f64().unwrap();
        assert!(
            (covered / area - total).abs() < 1e-12,
            "{} vs {total}",
            covered / area
        );
        let text = timplan(&[
            "evaluate",
            &sample("f-dxf-baseplate.toml"),
            expert.to_str().unwrap(),
        ]);
        let text = String::from_utf8_lossy(&text.stdout);
        assert!(
            text.contains("coverage per cooling region") && text.contains("TIM: LINE #"),
            "{text}"
        );
    }

    #[test]
    fn compare_gives_each_side_its_coverage_per_region() {
        let expert = FsPath::new(env!("CARGO_MANIFEST_DIR"))
            .join("samples/experts/f-dxf-baseplate/drawn.json");
        let expert = expert.to_str().unwrap();
        let run = timplan(&[
            "compare",
            &sample("f-dxf-baseplate.toml"),
            "--expert",
            expert,
            "--optimized",
            expert,
            "--json",
        ]);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let json: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
        for side in ["expert", "optimized"] {
            let regions = json[side]["regions"]["regions"].as_array().unwrap();
            assert_eq!(regions.len(), 2, "{side}");
            assert!(json[side]["regions"]["amount_mm3"].as_f64().unwrap() > 0.0);
        }
        // The same path on both sides: the same coverage per region.
        assert_eq!(json["expert"]["regions"], json["optimized"]["regions"]);
    }

    /// `optimize` gives the coverage per region in `best.json` exactly as
    /// `evaluate --json` gives it for the same path, lists it in the report
    /// and draws each region's dry cells in the report and `best.svg`.
    #[test]
    fn optimize_gives_coverage_per_named_region_as_evaluate_does() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("opt");
        let product = sample("f-dxf-baseplate.toml");
        let run = timplan(&[
            "optimize",
            &product,
            "--runs",
            "1",
            "--evals",
            "30",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(
            run.status.code().is_some_and(|c| c <= 1),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let best_file = out.join("best.json");
        let best: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&best_file).unwrap()).unwrap();
        let evaluated = timplan(&["evaluate", &product, best_file.to_str().unwrap(), "--json"]);
        assert!(evaluated.status.success());
        let evaluated: serde_json::Value = serde_json::from_slice(&evaluated.stdout).unwrap();
        assert_eq!(best["regions"], evaluated["regions"]);
        let regions = best["regions"].as_array().unwrap();
        assert_eq!(regions.len(), 2);
        let html = std::fs::read_to_string(out.join("report.html")).unwrap();
        let svg = std::fs::read_to_string(out.join("best.svg")).unwrap();
        assert!(html.contains("<h2>Coverage per cooling region</h2>"));
        for r in regions {
            let name = r["name"].as_str().unwrap();
            assert!(html.contains(&format!("<td>{name}</td>")), "{name}");
        }
        for doc in [&html, &svg] {
            assert!(doc.contains("Left dry at gap"));
        }
    }

    #[test]
    fn render_draws_each_regions_dry_cells() {
        let dir = tempfile::tempdir().unwrap();
        let svg = dir.path().join("f.svg");
        let expert = FsPath::new(env!("CARGO_MANIFEST_DIR"))
            .join("samples/experts/f-dxf-baseplate/drawn.json");
        let product = sample("f-dxf-baseplate.toml");
        let run = timplan(&[
            "render",
            &product,
            expert.to_str().unwrap(),
            "-o",
            svg.to_str().unwrap(),
        ]);
        assert!(run.status.success());
        let svg = std::fs::read_to_string(&svg).unwrap();
        let json = timplan(&["evaluate", &product, expert.to_str().unwrap(), "--json"]);
        let json: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
        let dry: u64 = json["regions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["uncovered_cells"].as_u64().unwrap())
            .sum();
        assert!(dry > 0, "the drawn path leaves cells dry (coverage 91 %)");
        assert!(
            svg.contains(&format!("{dry} cells dry in ")),
            "the panel counts what evaluate counts"
        );
        assert!(
            svg.contains("TIM: LWPOLYLINE #"),
            "labelled by the region's name"
        );
    }
}
