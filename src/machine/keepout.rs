//! Keep-out (`docs/programs.md` step 4) with parry: taboo zones are solid
//! shapes (an ear-cut triangulation, holes respected, because a closed
//! boundary polyline is hollow and a move fully inside a zone would read as
//! clear), and each move is a capsule around its path: the bead
//! (`bead_width/2 + clearance`) while the dispenser is open, the nozzle
//! (`nozzle_radius + clearance`) on every move below safe Z.

use super::geometry::motion_points;
use super::plan::walk;
use super::profile::Profile;
use crate::gcode::canon::Canon;
use crate::geom::{Point, bounds};
use crate::product::Product;
use geo::TriangulateEarcut;
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::{Segment, TriMesh};
use serde::Serialize;

/// A taboo zone in machine coordinates, as a solid.
pub struct Zone {
    /// Index among the product's taboo zones (`taboo[i]`).
    pub index: usize,
    mesh: Option<TriMesh>,
    /// The outline (outer ring and holes) as segments: how deep a path
    /// goes into the zone is its distance from them.
    edges: Vec<[Point; 2]>,
    /// `[x0, y0, x1, y1]` of the outline: a move whose own box stays
    /// farther from it than any part reaches cannot touch the zone.
    bounds: [f64; 4],
}

/// Chords of arcs deviate from the arc by at most this much; distances are
/// reduced by it so that chording never hides a touch.
const CHORD_SAGITTA_MM: f64 = 0.01;

impl Zone {
    /// Distance (mm) from the segment `a`–`b` to the zone; 0 when they meet
    /// or the segment lies inside.
    pub fn distance(&self, a: Point, b: Point) -> f64 {
        let Some(mesh) = &self.mesh else {
            return f64::INFINITY;
        };
        // The capsule of radius r touches the zone exactly when its axis
        // comes closer than r, so one distance query on the axis answers
        // the capsule question and also gives the number for the report.
        let axis = Segment::new(Vector::new(a[0], a[1]), Vector::new(b[0], b[1]));
        parry2d_f64::query::distance(&Pose::identity(), &axis, &Pose::identity(), mesh)
            .map_or(0.0, |d| d.distance)
    }

    /// A lower bound (mm) on the distance from a polyline whose points lie
    /// in the box `[x0, y0, x1, y1]` to the zone: the distance between the
    /// two boxes.
    fn box_distance(&self, b: [f64; 4]) -> f64 {
        let z = self.bounds;
        let dx = (z[0] - b[2]).max(b[0] - z[2]).max(0.0);
        let dy = (z[1] - b[3]).max(b[1] - z[3]).max(0.0);
        dx.hypot(dy)
    }

    /// How deep (mm) the segment `a`–`b` reaches into the zone: the largest
    /// distance from the outline of the points of the segment inside it,
    /// sampled every [`DEPTH_STEP_MM`] (so it is low by at most that).
    pub fn depth(&self, a: Point, b: Point) -> f64 {
        let Some(mesh) = &self.mesh else {
            return 0.0;
        };
        let n = ((crate::geom::dist(a, b) / DEPTH_STEP_MM).ceil() as usize).clamp(1, 10_000);
        (0..=n)
            .map(|k| {
                let t = k as f64 / n as f64;
                [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
            })
            .filter(|p| mesh.contains_local_point(Vector::new(p[0], p[1])))
            .map(|p| {
                self.edges
                    .iter()
                    .map(|e| crate::geom::dist2_point_segment(p, e[0], e[1]).sqrt())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    }
}

/// Step of [`Zone::depth`]'s samples, mm.
const DEPTH_STEP_MM: f64 = 0.05;

/// The segments of closed rings.
fn ring_edges<'a>(rings: impl Iterator<Item = &'a [Point]>) -> Vec<[Point; 2]> {
    rings
        .flat_map(|r| (0..r.len()).map(move |i| [r[i], r[(i + 1) % r.len()]]))
        .collect()
}

/// The product's taboo zones placed on the machine by the fixture.
pub fn taboo_zones(product: &Product, profile: &Profile) -> Vec<Zone> {
    product
        .taboo
        .iter()
        .map(|region| {
            let ring = |pts: &[Point]| {
                geo::LineString::from(
                    pts.iter()
                        .map(|p| {
                            let m = profile.to_machine(*p);
                            (m[0], m[1])
                        })
                        .collect::<Vec<_>>(),
                )
            };
            let polygon = geo::Polygon::new(
                ring(&region.outer),
                region.holes.iter().map(|h| ring(h)).collect(),
            );
            let raw = polygon.earcut_triangles_raw();
            let vertices: Vec<Vector> = raw
                .vertices
                .iter()
                .map(|v| Vector::new(v[0], v[1]))
                .collect();
            let triangles: Vec<[u32; 3]> = raw
                .triangle_indices
                .chunks_exact(3)
                .map(|t| [t[0] as u32, t[1] as u32, t[2] as u32])
                .collect();
            let machine: Vec<Vec<Point>> = std::iter::once(&region.outer)
                .chain(&region.holes)
                .map(|r| {
                    r.iter()
                        .map(|p| profile.to_machine(*p))
                        .map(|m| [m[0], m[1]])
                        .collect()
                })
                .collect();
            let edges = ring_edges(machine.iter().map(Vec::as_slice));
            Zone {
                index: region.index,
                mesh: TriMesh::new(vertices, triangles).ok(),
                bounds: bounds(edges.iter().flatten()),
                edges,
            }
        })
        .collect()
}

/// What came too close.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Part {
    Bead,
    Nozzle,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeepOutViolation {
    /// Index of the canonical move.
    pub move_index: usize,
    /// The move in words (`strokes[0] segment [2]→[3]`).
    pub at: String,
    pub zone: usize,
    pub part: Part,
    /// From the move's path (the bead's or nozzle's centre) to the zone;
    /// 0 when the path enters it.
    pub path_distance_mm: f64,
    /// How deep the move's path reaches into the zone (0 when outside).
    pub depth_mm: f64,
    /// Half the bead width, or the nozzle radius.
    pub half_width_mm: f64,
    pub clearance_mm: f64,
}

impl KeepOutViolation {
    /// From the bead's (nozzle's) edge to the zone; negative: they overlap.
    pub fn edge_distance_mm(&self) -> f64 {
        self.path_distance_mm - self.half_width_mm
    }
}

impl std::fmt::Display for KeepOutViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let what = match self.part {
            Part::Bead => "bead",
            Part::Nozzle => "nozzle",
        };
        let edge = self.edge_distance_mm();
        if self.path_distance_mm <= 0.0 {
            write!(
                f,
                "{}: the path enters taboo[{}] {:.3} mm deep; the {what} must stay {:.3} mm from it (half-width {:.3} mm + clearance {:.3} mm)",
                self.at,
                self.zone,
                self.depth_mm,
                self.half_width_mm + self.clearance_mm,
                self.half_width_mm,
                self.clearance_mm
            )
        } else if edge < 0.0 {
            write!(
                f,
                "{}: the {what} overlaps taboo[{}] by {:.3} mm (path {:.3} mm from it, half-width {:.3} mm, clearance {:.3} mm)",
                self.at,
                self.zone,
                -edge,
                self.path_distance_mm,
                self.half_width_mm,
                self.clearance_mm
            )
        } else {
            write!(
                f,
                "{}: the {what}'s edge is {:.3} mm from taboo[{}], clearance {:.3} mm needed (path {:.3} mm from it)",
                self.at, edge, self.zone, self.clearance_mm, self.path_distance_mm
            )
        }
    }
}

/// Every move that brings the bead or the nozzle closer to a taboo zone than
/// the profile allows. The first `unknown_xy_moves` moves start from
/// wherever the head happens to stand (the program's opening lift) and
/// cannot be judged. `describe` names a move by its index.
pub fn check_keepout(
    moves: &[Canon],
    zones: &[Zone],
    bead_width_mm: f64,
    profile: &Profile,
    unknown_xy_moves: usize,
    describe: &dyn Fn(usize) -> String,
) -> Vec<KeepOutViolation> {
    let clearance = profile.keepout.clearance_mm;
    let safe_z = profile.safe_z_machine_mm();
    let mut out = Vec::new();
    for step in walk(moves, super::plan::START)
        .into_iter()
        .skip(unknown_xy_moves)
    {
        let Some(points) = motion_points(step.from, step.canon, CHORD_SAGITTA_MM) else {
            continue;
        };
        let pieces: Vec<Point> = points.iter().map(|p| [p[0], p[1]]).collect();
        let lowest_z = points.iter().map(|p| p[2]).fold(step.from[2], f64::min);
        let moves_xy = pieces.iter().any(|p| *p != [step.from[0], step.from[1]]);
        let below_safe = lowest_z < safe_z - 1e-9;
        let is_arc = pieces.len() > 1;
        let mut parts = Vec::new();
        if step.dispensing && moves_xy {
            parts.push((Part::Bead, bead_width_mm / 2.0));
        }
        if below_safe {
            parts.push((Part::Nozzle, profile.dispenser.nozzle_radius_mm));
        }
        // Nothing of this move can touch a zone farther than its widest
        // part reaches, the chords' sagitta included.
        let Some(reach) = parts
            .iter()
            .map(|(_, half_width)| half_width + clearance)
            .reduce(f64::max)
        else {
            continue;
        };
        let start = [step.from[0], step.from[1]];
        let span = bounds(std::iter::once(&start).chain(&pieces));
        for zone in zones {
            if zone.box_distance(span) > reach + CHORD_SAGITTA_MM {
                continue;
            }
            let mut from = [step.from[0], step.from[1]];
            let mut d = f64::INFINITY;
            for p in &pieces {
                d = d.min(zone.distance(from, *p));
                from = *p;
            }
            if is_arc {
                d = (d - CHORD_SAGITTA_MM).max(0.0);
            }
            // One violation per move and zone: the part (bead or nozzle)
            // that comes closest to it, so a path into a zone is said once.
            let worst = parts
                .iter()
                .filter(|(_, half_width)| d < half_width + clearance - 1e-9)
                .max_by(|a, b| a.1.total_cmp(&b.1));
            if let Some(&(part, half_width)) = worst {
                let mut from = [step.from[0], step.from[1]];
                let mut depth_mm: f64 = 0.0;
                if d <= 0.0 {
                    for p in &pieces {
                        depth_mm = depth_mm.max(zone.depth(from, *p));
                        from = *p;
                    }
                }
                out.push(KeepOutViolation {
                    depth_mm,
                    move_index: step.index,
                    at: describe(step.index),
                    zone: zone.index,
                    part,
                    path_distance_mm: d,
                    half_width_mm: half_width,
                    clearance_mm: clearance,
                });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gcode::canon::Timing;

    fn zone(outer: Vec<Point>, holes: Vec<Vec<Point>>) -> Zone {
        let polygon = geo::Polygon::new(
            geo::LineString::from(outer.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>()),
            holes
                .iter()
                .map(|h| geo::LineString::from(h.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>()))
                .collect(),
        );
        let raw = polygon.earcut_triangles_raw();
        Zone {
            index: 0,
            mesh: TriMesh::new(
                raw.vertices
                    .iter()
                    .map(|v| Vector::new(v[0], v[1]))
                    .collect(),
                raw.triangle_indices
                    .chunks_exact(3)
                    .map(|t| [t[0] as u32, t[1] as u32, t[2] as u32])
                    .collect(),
            )
            .ok(),
            bounds: bounds(&outer),
            edges: ring_edges(
                std::iter::once(outer.as_slice()).chain(holes.iter().map(Vec::as_slice)),
            ),
        }
    }

    #[test]
    fn zones_are_solid_so_a_move_inside_touches() {
        let square = zone(
            vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]],
            vec![],
        );
        assert_eq!(square.distance([4.0, 5.0], [6.0, 5.0]), 0.0);
        assert!((square.distance([12.0, 0.0], [12.0, 10.0]) - 2.0).abs() < 1e-12);
        // A degenerate segment (a vertical move) is a point.
        assert!((square.distance([13.0, 14.0], [13.0, 14.0]) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn concave_zones_and_holes_are_respected() {
        // An L: the notch at (7.5, 7.5) is outside the zone.
        let l = zone(
            vec![
                [0.0, 0.0],
                [10.0, 0.0],
                [10.0, 5.0],
                [5.0, 5.0],
                [5.0, 10.0],
                [0.0, 10.0],
            ],
            vec![],
        );
        assert!((l.distance([7.5, 7.5], [7.5, 7.5]) - 2.5).abs() < 1e-12);
        assert_eq!(l.distance([2.0, 8.0], [2.0, 9.0]), 0.0);
        // A frame with a 6×6 hole: the centre is 3 mm from the zone.
        let frame = zone(
            vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]],
            vec![vec![[2.0, 2.0], [2.0, 8.0], [8.0, 8.0], [8.0, 2.0]]],
        );
        assert!((frame.distance([5.0, 5.0], [5.0, 5.0]) - 3.0).abs() < 1e-12);
        assert_eq!(frame.distance([1.0, 5.0], [1.0, 6.0]), 0.0);
    }

    #[test]
    fn a_move_is_judged_exactly_at_the_edge_of_what_its_box_rules_out() {
        let text = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("machines/linuxcnc-gantry.toml"),
        )
        .unwrap();
        let p = Profile::from_toml_str(&text, "gantry").unwrap();
        let zones = [zone(
            vec![[20.0, 20.0], [30.0, 20.0], [30.0, 30.0], [20.0, 30.0]],
            vec![],
        )];
        // A bead of 2 mm and a clearance of 0.5 mm reach 1.5 mm from the axis.
        let reach = 1.0 + p.keepout.clearance_mm;
        let bead_along = |y: f64| {
            let z = 1.0;
            [
                Canon::Rapid { to: [0.0, y, z] },
                Canon::Dispenser {
                    on: true,
                    timing: Timing::Immediate,
                },
                Canon::Line {
                    to: [50.0, y, z],
                    feed_mm_per_min: 600.0,
                },
            ]
        };
        let name = |i: usize| format!("move {i}");
        let hits = |moves: &[Canon]| check_keepout(moves, &zones, 2.0, &p, 1, &name);
        // Its box is 0.01 mm past the reach: no touch. Inside it, the
        // exact distance decides, and the bead touches.
        assert!(hits(&bead_along(30.0 + reach + 0.01)).is_empty());
        let touch = hits(&bead_along(30.0 + reach - 0.01));
        assert_eq!(touch.len(), 1);
        assert!((touch[0].path_distance_mm - (reach - 0.01)).abs() < 1e-9);
        // A diagonal whose box overlaps the zone's but whose axis passes
        // 2.1 mm from its corner (30, 30): measured, and clear.
        let c = 30.0 + 2.1 / std::f64::consts::SQRT_2;
        let diagonal = [
            Canon::Rapid {
                to: [c - 10.0, c + 10.0, 1.0],
            },
            Canon::Dispenser {
                on: true,
                timing: Timing::Immediate,
            },
            Canon::Line {
                to: [c + 10.0, c - 10.0, 1.0],
                feed_mm_per_min: 600.0,
            },
        ];
        assert!(hits(&diagonal).is_empty());
    }

    #[test]
    fn the_opening_lift_from_an_unknown_place_is_not_judged() {
        let text = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("machines/linuxcnc-gantry.toml"),
        )
        .unwrap();
        let p = Profile::from_toml_str(&text, "gantry").unwrap();
        // A zone around the machine origin, where the reader assumes the head starts.
        let zones = [zone(
            vec![[-5.0, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]],
            vec![],
        )];
        let lift = [Canon::Rapid {
            to: [0.0, 0.0, 50.0],
        }];
        let name = |i: usize| format!("move {i}");
        assert_eq!(check_keepout(&lift, &zones, 2.0, &p, 0, &name).len(), 1);
        assert!(check_keepout(&lift, &zones, 2.0, &p, 1, &name).is_empty());
    }
}
