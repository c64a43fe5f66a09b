//! Wall time of `ct_volume` on the default family grids (median of 5 runs),
//! beside the time to sample the distance field on the same grid.
//!
//! `cargo run --release -p shrec-eval --example ct_timing -- [FAMILY ...] [aniso]`
//! (default: flange)

use shrec_eval::families::{ct_volume, family_grid, CtParams, Family, Instance};
use std::time::Instant;

fn median_seconds(mut run: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..5)
        .map(|_| {
            let start = Instant::now();
            run();
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let spacing = if args.iter().any(|a| a == "aniso") {
        [1.0, 1.0, 2.5]
    } else {
        [1.0; 3]
    };
    let mut families: Vec<Family> = args.iter().filter_map(|a| a.parse().ok()).collect();
    if families.is_empty() {
        families.push(Family::Flange);
    }
    let params = CtParams::default();
    println!("threads: {}", rayon::current_num_threads());
    for family in families {
        let grid = family_grid(family, spacing).expect("family grid");
        let instance = Instance::new(family, 1, &grid);
        let ct = median_seconds(|| {
            ct_volume(&instance, &grid, &params).expect("ct volume");
        });
        let sampled = median_seconds(|| {
            instance.sample(&grid);
        });
        println!(
            "{family} {:?} spacing {spacing:?}: ct_volume {ct:.3} s, distance sampling {sampled:.3} s",
            grid.dims()
        );
    }
}
