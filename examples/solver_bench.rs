//! The pressure solver comparison of issue 19 (`docs/hele-shaw.md`, rule 3:
//! "any solver will do"): the model's own Jacobi-preconditioned conjugate
//! gradient on the padded grid's flat buffers, warm-started as the squeeze
//! warm-starts it, against the sparse Cholesky factorizations of two
//! well-kept crates (faer, with its fill-reducing ordering, and
//! nalgebra-sparse), on the very systems one Hele-Shaw evaluation of the
//! path solves. Each crate's time counts what the model would do with it
//! every round: assemble the matrix of this round's full cells, factor it,
//! solve (the full set changes every round, so no factor can be kept).
//!
//! ```text
//! cargo run --release --features solver-bench --example solver_bench -- PRODUCT PATH [ROUNDS]
//! ```
//!
//! Prints, per solver, CPU µs per evaluation (all its systems), the ratio
//! to the model's own solver measured in the same round (median over the
//! rounds), and the worst relative residual `‖b − Aφ‖/‖b‖`.

use nalgebra_sparse::factorization::CscCholesky;
use nalgebra_sparse::{CooMatrix, CscMatrix};
use std::error::Error;
use timplan::clock::thread_cpu_seconds;
use timplan::model::hele_shaw::{Pressure, System};
use timplan::model::{Model, ModelOptions, Routing};
use timplan::path::Path;
use timplan::product::Product;

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [product, path, rest @ ..] = args.as_slice() else {
        return Err("usage: solver_bench PRODUCT PATH [ROUNDS]".into());
    };
    let rounds: usize = rest.first().map_or(Ok(7), |r| r.parse())?;
    let (product, _) = Product::load_with_notes(std::path::Path::new(product))?;
    let path = Path::load(std::path::Path::new(path))?;
    let options = ModelOptions {
        routing: Routing::HeleShaw,
        ..ModelOptions::default()
    };
    let model = Model::new(&product, options);
    let mut ws = model.workspace();
    ws.squeeze.pressure_mut().record(true);
    model.evaluate(&path, &mut ws)?;
    let systems = ws.squeeze.pressure_mut().take_recorded();
    let unknowns: Vec<usize> = systems.iter().map(|s| s.unknowns().count()).collect();
    println!(
        "{}: {} pressure systems in one evaluation, {}–{} unknowns (mean {:.0})",
        product.name,
        systems.len(),
        unknowns.iter().min().unwrap_or(&0),
        unknowns.iter().max().unwrap_or(&0),
        unknowns.iter().sum::<usize>() as f64 / systems.len().max(1) as f64
    );
    let (w, rows) = padded_size(&systems);
    let mut pressure = Pressure::new(w, rows);

    let solvers: [(&str, &dyn Fn(&System) -> Vec<f64>); 2] = [
        ("faer 0.24 sparse Cholesky (AMD)", &faer_solve),
        ("nalgebra-sparse 0.12 Cholesky", &nalgebra_solve),
    ];
    let mut own_us = Vec::new();
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); solvers.len()];
    let mut worst = vec![0.0f64; solvers.len() + 1];
    let mut iterations = 0;
    for _ in 0..rounds {
        let t = cpu_us(|| {
            iterations = 0;
            for s in &systems {
                iterations += s.solve_with(&mut pressure);
            }
        });
        own_us.push(t);
        for (k, (_, solve)) in solvers.iter().enumerate() {
            times[k].push(cpu_us(|| {
                for s in &systems {
                    std::hint::black_box(solve(s));
                }
            }));
        }
    }
    for s in &systems {
        s.solve_with(&mut pressure);
        worst[0] = worst[0].max(s.relative_residual(s.solution_in(&pressure)));
        for (k, (_, solve)) in solvers.iter().enumerate() {
            worst[k + 1] = worst[k + 1].max(s.relative_residual(&solve(s)));
        }
    }
    println!(
        "  {:<34} {:>12} {:>10} {:>14}",
        "solver", "CPU µs/eval", "ratio", "worst residual"
    );
    println!(
        "  {:<34} {:>12.0} {:>10} {:>14.1e}   ({iterations} CG iterations)",
        "timplan Jacobi CG, warm-started",
        median(&own_us),
        "1",
        worst[0]
    );
    for (k, (name, _)) in solvers.iter().enumerate() {
        let ratios: Vec<f64> = times[k].iter().zip(&own_us).map(|(t, o)| t / o).collect();
        println!(
            "  {name:<34} {:>12.0} {:>10.2} {:>14.1e}",
            median(&times[k]),
            median(&ratios),
            worst[k + 1]
        );
    }
    Ok(())
}

/// The padded grid's width and a row count that holds every system.
fn padded_size(systems: &[System]) -> (usize, usize) {
    let w = systems.first().map_or(1, |s| s.w);
    let end = systems
        .iter()
        .map(|s| s.lo + s.mask.len())
        .max()
        .unwrap_or(0);
    (w, end / w + 2)
}

/// The system's unknowns numbered from 0, and the matrix entries
/// `(row, column, value)` of its lower triangle (`lower`) or all of it.
fn entries(s: &System, lower: bool) -> (Vec<usize>, Vec<(usize, usize, f64)>) {
    let n = s.mask.len();
    let mut number = vec![usize::MAX; n];
    let cells: Vec<usize> = s.unknowns().collect();
    for (k, &i) in cells.iter().enumerate() {
        number[i] = k;
    }
    let mut out = Vec::with_capacity(5 * cells.len());
    for (k, &i) in cells.iter().enumerate() {
        out.push((k, k, s.open_faces[i]));
        let around = [
            i.checked_sub(s.w),
            i.checked_sub(1),
            Some(i + 1),
            Some(i + s.w),
        ];
        for j in around.into_iter().flatten().filter(|&j| j < n) {
            let m = number[j];
            if m != usize::MAX && (!lower || m > k) {
                out.push((m, k, -1.0));
            }
        }
    }
    (cells, out)
}

/// The solution on the system's rows (zero off the unknowns).
fn scatter(s: &System, cells: &[usize], x: impl Fn(usize) -> f64) -> Vec<f64> {
    let mut phi = vec![0.0; s.mask.len()];
    for (k, &i) in cells.iter().enumerate() {
        phi[i] = x(k);
    }
    phi
}

fn faer_solve(s: &System) -> Vec<f64> {
    use faer::linalg::solvers::Solve;
    use faer::sparse::{SparseColMat, Triplet};
    let (cells, entries) = entries(s, true);
    let n = cells.len();
    let triplets: Vec<Triplet<usize, usize, f64>> = entries
        .into_iter()
        .map(|(row, col, val)| Triplet { row, col, val })
        .collect();
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets)
        .expect("the system's entries are in range and distinct");
    let llt = a
        .sp_cholesky(faer::Side::Lower)
        .expect("the system is positive definite");
    let mut x = faer::Mat::<f64>::from_fn(n, 1, |k, _| s.b[cells[k]]);
    llt.solve_in_place(x.as_mut());
    scatter(s, &cells, |k| x[(k, 0)])
}

fn nalgebra_solve(s: &System) -> Vec<f64> {
    let (cells, entries) = entries(s, false);
    let n = cells.len();
    let mut coo = CooMatrix::new(n, n);
    for (row, col, val) in entries {
        coo.push(row, col, val);
    }
    let csc = CscMatrix::from(&coo);
    let chol = CscCholesky::factor(&csc).expect("the system is positive definite");
    let b = nalgebra::DMatrix::from_fn(n, 1, |k, _| s.b[cells[k]]);
    let x = chol.solve(&b);
    scatter(s, &cells, |k| x[(k, 0)])
}

fn cpu_us(f: impl FnOnce()) -> f64 {
    let start = thread_cpu_seconds();
    let wall = std::time::Instant::now();
    f();
    match (start, thread_cpu_seconds()) {
        (Some(a), Some(b)) => (b - a) * 1e6,
        _ => wall.elapsed().as_secs_f64() * 1e6,
    }
}

fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}
