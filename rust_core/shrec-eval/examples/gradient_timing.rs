//! Timing of the gradient estimators from scalars (section 9; algorithm
//! notes, "Reliable gradients from scalar data") on a 200^3 volume, the
//! Flange of seed 1 at spacing 1, with how many gradients near the surface the
//! reliable test keeps and how far they are from the exact ones.
//!
//! `cargo run --release -p shrec-eval --example gradient_timing`

use shrec::gradient::{central_differences, reliable_gradients, ReliableParams};
use shrec_eval::families::{generate, Family};
use std::hint::black_box;
use std::time::Instant;

/// Runs per estimator; the median discards a cold first run and outliers.
const RUNS: usize = 5;

fn main() {
    let g = generate(Family::Flange, 1, [1.0; 3]).expect("generate the Flange");
    let grid = *g.volume.grid();
    assert_eq!(grid.dims(), [200; 3], "the Flange at spacing 1 is 200^3");
    println!(
        "Flange seed 1, dims {:?}, rayon threads {}",
        grid.dims(),
        rayon::current_num_threads()
    );

    let cd = median_seconds(|| central_differences(&g.volume));
    println!("central_differences: median of {RUNS} runs {cd:.3} s");
    let params = ReliableParams::default();
    let rg = median_seconds(|| reliable_gradients(&g.volume, &params));
    println!("reliable_gradients:  median of {RUNS} runs {rg:.3} s");

    // Quality near the surface: vertices within one unit of the isosurface
    // (the Flange is a distance field), compared with the exact gradients.
    let reliable = reliable_gradients(&g.volume, &params);
    let (mut near, mut kept, mut sum, mut worst) = (0usize, 0usize, 0.0f64, 0.0f64);
    for (v, &s) in g.volume.values().iter().enumerate() {
        if (f64::from(s) - g.isovalue).abs() >= 1.0 {
            continue;
        }
        near += 1;
        if let (Some(got), Some(exact)) = (reliable.get(v), g.gradients.get(v)) {
            kept += 1;
            let a = angle_deg(got, exact);
            sum += a;
            worst = worst.max(a);
        }
    }
    println!(
        "near the surface: {kept} of {near} vertices kept ({:.1}%), angle to exact: mean {:.3}, max {:.2} degrees",
        100.0 * kept as f64 / near.max(1) as f64,
        sum / kept.max(1) as f64,
        worst
    );
}

fn median_seconds<T>(mut f: impl FnMut() -> T) -> f64 {
    let mut times: Vec<f64> = (0..RUNS)
        .map(|_| {
            let start = Instant::now();
            drop(black_box(f()));
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[RUNS / 2]
}

fn angle_deg(a: [f32; 3], b: [f32; 3]) -> f64 {
    let (a, b) = (a.map(f64::from), b.map(f64::from));
    let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let na = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let nb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
    (dot / (na * nb)).clamp(-1.0, 1.0).acos().to_degrees()
}
