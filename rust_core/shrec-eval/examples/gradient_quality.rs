//! How good the gradients from scalars are where section 9 looks for them:
//! per family, spacing and estimator, the share of grid vertices within 1.5
//! cubes of the surface that keep a gradient, and how many of those kept are
//! more than 10 and 25 degrees off the exact gradient. CT-like volumes (PSF
//! 0.7 cube, 1% noise) are compared with the exact gradients of the field
//! they are made from.
//!
//! `cargo run --release -p shrec-eval --example gradient_quality [seeds=N] [angle=D]`

use shrec::gradient::{central_differences, reliable_gradients, ReliabilityTest, ReliableParams};
use shrec::Gradients;
use shrec_eval::families::ct::{generate_ct, CtParams};
use shrec_eval::families::{generate, Family};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |k: &str| {
        args.iter()
            .find_map(|a| a.strip_prefix(&format!("{k}=")).map(str::to_string))
    };
    let seeds: u64 = arg("seeds").map_or(3, |s| s.parse().expect("seeds=N"));
    let angle: f64 = arg("angle").map_or(20.0, |s| s.parse().expect("angle=D"));
    let neighbours = ReliableParams {
        test: ReliabilityTest::Neighbours,
        neighbour_angle_deg: angle,
        one_sided_at_kinks: false,
        ..Default::default()
    };
    let kinks = ReliableParams {
        one_sided_at_kinks: true,
        ..neighbours.clone()
    };
    let curvature = ReliableParams {
        test: ReliabilityTest::Curvature,
        one_sided_at_kinks: false,
        ..Default::default()
    };
    println!(
        "{:9} {:6} {:3} {:10} {:>6} {:>7} {:>7}",
        "family", "sp", "ct", "method", "kept%", ">10%", ">25%"
    );
    for family in [
        Family::TwoCubes,
        Family::Flange,
        Family::Cone,
        Family::Cannon,
    ] {
        for spacing in [[1.0; 3], [1.0, 1.0, 2.5]] {
            for ct in [false, true] {
                let mut acc = [[0usize; 3]; 4];
                let mut near_total = 0;
                for seed in 1..=seeds {
                    let g = generate(family, seed, spacing).expect("generate");
                    let volume = if ct {
                        generate_ct(family, seed, spacing, &CtParams::default())
                            .expect("ct")
                            .volume
                    } else {
                        g.volume.clone()
                    };
                    let fine = spacing.iter().copied().fold(f64::INFINITY, f64::min);
                    let near: Vec<usize> = (0..g.volume.values().len())
                        .filter(|&v| {
                            (f64::from(g.volume.values()[v]) - g.isovalue).abs() <= 1.5 * fine
                        })
                        .collect();
                    near_total += near.len();
                    let estimates = [
                        central_differences(&volume),
                        reliable_gradients(&volume, &curvature),
                        reliable_gradients(&volume, &neighbours),
                        reliable_gradients(&volume, &kinks),
                    ];
                    for (m, est) in estimates.iter().enumerate() {
                        let c = count(est, &g.gradients, &near, ct);
                        for t in 0..3 {
                            acc[m][t] += c[t];
                        }
                    }
                }
                for (m, name) in ["central", "curvature", "neighbours", "kinks"]
                    .iter()
                    .enumerate()
                {
                    let [kept, over10, over25] = acc[m];
                    let pct = |x: usize, of: usize| 100.0 * x as f64 / of.max(1) as f64;
                    println!(
                        "{:9} {:6} {:3} {:10} {:6.1} {:7.2} {:7.2}",
                        family.name(),
                        if spacing[2] == 1.0 { "iso" } else { "aniso" },
                        if ct { "ct" } else { "" },
                        name,
                        pct(kept, near_total),
                        pct(over10, kept),
                        pct(over25, kept)
                    );
                }
            }
        }
    }
}

/// Kept, more than 10 degrees off, more than 25 degrees off.
/// CT material is bright, so its gradients point inward: `flip` compares
/// with the negated exact gradient.
fn count(est: &Gradients, exact: &Gradients, near: &[usize], flip: bool) -> [usize; 3] {
    let mut c = [0; 3];
    for &v in near {
        let (Some(a), Some(b)) = (est.get(v), exact.get(v)) else {
            continue;
        };
        c[0] += 1;
        let dot: f64 = (0..3).map(|t| f64::from(a[t]) * f64::from(b[t])).sum();
        let la: f64 = (0..3).map(|t| f64::from(a[t]).powi(2)).sum::<f64>().sqrt();
        let lb: f64 = (0..3).map(|t| f64::from(b[t]).powi(2)).sum::<f64>().sqrt();
        let sign = if flip { -1.0 } else { 1.0 };
        let deg = (sign * dot / (la * lb))
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees();
        c[1] += usize::from(deg > 10.0);
        c[2] += usize::from(deg > 25.0);
    }
    c
}
