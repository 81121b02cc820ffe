//! `SPLINE` entities (`docs/cad.md`: "evaluated"): a NURBS curve by de
//! Boor's algorithm in homogeneous coordinates, sampled per knot span
//! until every chord is within the tolerance of the curve at its middle.

use dxf::entities::Spline;

use crate::geom::{Point, dist2_point_segment};

/// Samples per knot span at most (4096): far past any drawn curve's need.
const MAX_SPAN_SAMPLES_LOG2: u32 = 12;

/// Points on the spline from its start to its end.
pub(super) fn points(spline: &Spline, tol: f64) -> Result<Vec<Point>, String> {
    let p = spline.degree_of_curve.max(1) as usize;
    let ctrl: Vec<Point> = spline.control_points.iter().map(|c| [c.x, c.y]).collect();
    if ctrl.is_empty() {
        return Err(
            "this SPLINE is given by fit points only; export it with its control points \
             (or as a polyline)"
                .into(),
        );
    }
    let knots = &spline.knot_values;
    if ctrl.len() <= p || knots.len() != ctrl.len() + p + 1 {
        return Err(format!(
            "this SPLINE of degree {p} has {} control points and {} knots; a valid one has \
             more control points than its degree and control points + degree + 1 knots",
            ctrl.len(),
            knots.len()
        ));
    }
    let weights: Vec<f64> = if spline.weight_values.len() == ctrl.len() {
        spline.weight_values.clone()
    } else {
        vec![1.0; ctrl.len()]
    };
    if weights.iter().any(|w| w.is_nan() || *w <= 0.0) {
        return Err("this SPLINE has a weight that is not positive".into());
    }
    let curve = Nurbs {
        p,
        knots,
        ctrl: &ctrl,
        weights: &weights,
    };
    let mut out = vec![curve.at(knots[p])];
    for span in p..ctrl.len() {
        let (u0, u1) = (knots[span], knots[span + 1]);
        if u1 <= u0 {
            continue;
        }
        let mut n = 4usize;
        let pts = loop {
            let pts: Vec<Point> = (1..=n)
                .map(|k| curve.at(u0 + (u1 - u0) * k as f64 / n as f64))
                .collect();
            let mut prev = *out.last().expect("starts with a point");
            let mut worst = 0.0f64;
            for (k, &q) in pts.iter().enumerate() {
                let mid = curve.at(u0 + (u1 - u0) * (k as f64 + 0.5) / n as f64);
                worst = worst.max(dist2_point_segment(mid, prev, q));
                prev = q;
            }
            if worst.sqrt() <= tol || n >= 1 << MAX_SPAN_SAMPLES_LOG2 {
                break pts;
            }
            n *= 2;
        };
        out.extend(pts);
    }
    Ok(out)
}

struct Nurbs<'a> {
    p: usize,
    knots: &'a [f64],
    ctrl: &'a [Point],
    weights: &'a [f64],
}

impl Nurbs<'_> {
    /// de Boor's algorithm at parameter `u` (clamped to the domain).
    fn at(&self, u: f64) -> Point {
        let (p, k) = (self.p, self.knots);
        let n = self.ctrl.len();
        let u = u.clamp(k[p], k[n]);
        // The span s with k[s] ≤ u < k[s+1], the last non-empty one at the end.
        let mut s = p;
        while s + 1 < n && k[s + 1] <= u {
            s += 1;
        }
        let mut d: Vec<[f64; 3]> = (0..=p)
            .map(|j| {
                let i = s - p + j;
                let w = self.weights[i];
                [self.ctrl[i][0] * w, self.ctrl[i][1] * w, w]
            })
            .collect();
        for r in 1..=p {
            for j in (r..=p).rev() {
                let i = s - p + j;
                let denom = k[i + p + 1 - r] - k[i];
                let alpha = if denom > 0.0 { (u - k[i]) / denom } else { 0.0 };
                let prev = d[j - 1];
                for (c, value) in d[j].iter_mut().enumerate() {
                    *value = (1.0 - alpha) * prev[c] + alpha * *value;
                }
            }
        }
        let [x, y, w] = d[p];
        [x / w, y / w]
    }
}
