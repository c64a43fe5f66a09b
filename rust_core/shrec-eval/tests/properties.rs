//! Properties every SHREC mesh must have, on random small fields: CSG
//! (union, intersection, difference) of up to three turned boxes and balls,
//! with exact gradients, and the same fields with random noise added and
//! gradients computed from the noisy scalars as for a CT scan. The mesh is
//! manifold, consistently oriented, free of NaN and of degenerate
//! triangles, closed when the surface keeps off the grid boundary, encloses
//! a positive volume where the solid is a cube thick or more, and is the
//! same for 1 and 3 threads.
//!
//! `cargo test` runs a few cases from a fixed seed. The dedicated run, with
//! a seed of its own, prints the cases each property passed and the seed (a
//! failure prints the smallest failing input):
//! `SHREC_PROPERTY_CASES=5000 cargo test --release -p shrec-eval --test
//! properties -- --nocapture` (the count is per property;
//! `SHREC_PROPERTY_SEED` fixes the seed).

use proptest::prelude::*;
use proptest::test_runner::{RngSeed, TestCaseError, TestRunner};
use shrec::gradient::{reliable_gradients_for_extraction, ReliableParams};
use shrec::{Gradients, Grid, Inside, NoProgress, Params, Volume};
use shrec_eval::metrics::validity::validity;
use std::cell::Cell;

const N: usize = 28;

#[derive(Debug, Clone)]
enum Shape {
    Ball {
        c: [f64; 3],
        r: f64,
    },
    Box {
        c: [f64; 3],
        h: [f64; 3],
        rot: [[f64; 3]; 3],
    },
}

#[derive(Debug, Clone, Copy)]
enum Op {
    Union,
    Intersection,
    Difference,
}

fn rotation(a: f64, b: f64, c: f64) -> [[f64; 3]; 3] {
    let (sa, ca, sb, cb, sc, cc) = (a.sin(), a.cos(), b.sin(), b.cos(), c.sin(), c.cos());
    let rx = [[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]];
    let ry = [[cb, 0.0, sb], [0.0, 1.0, 0.0], [-sb, 0.0, cb]];
    let rz = [[cc, -sc, 0.0], [sc, cc, 0.0], [0.0, 0.0, 1.0]];
    let mul = |p: [[f64; 3]; 3], q: [[f64; 3]; 3]| {
        let mut m = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] = (0..3).map(|k| p[i][k] * q[k][j]).sum();
            }
        }
        m
    };
    mul(rz, mul(ry, rx))
}

impl Shape {
    /// Value (negative inside) and its gradient at `p`.
    fn eval(&self, p: [f64; 3]) -> (f64, [f64; 3]) {
        match self {
            Shape::Ball { c, r } => {
                let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
                let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-9);
                (len - r, [d[0] / len, d[1] / len, d[2] / len])
            }
            Shape::Box { c, h, rot } => {
                let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
                // Local coordinates: the transpose of the rotation.
                let l: Vec<f64> = (0..3)
                    .map(|a| (0..3).map(|k| rot[k][a] * d[k]).sum())
                    .collect();
                let (mut best, mut axis) = (f64::NEG_INFINITY, 0);
                for a in 0..3 {
                    let v = l[a].abs() - h[a];
                    if v > best {
                        (best, axis) = (v, a);
                    }
                }
                let s = l[axis].signum();
                (best, [rot[0][axis] * s, rot[1][axis] * s, rot[2][axis] * s])
            }
        }
    }
}

fn shape() -> impl Strategy<Value = Shape> {
    let centre = prop::array::uniform3(10.0f64..18.0);
    prop_oneof![
        (centre.clone(), 3.0f64..6.5).prop_map(|(c, r)| Shape::Ball { c, r }),
        (
            centre,
            prop::array::uniform3(2.5f64..6.0),
            prop::array::uniform3(0.0f64..3.2)
        )
            .prop_map(|(c, h, a)| Shape::Box {
                c,
                h,
                rot: rotation(a[0], a[1], a[2])
            }),
    ]
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        Just(Op::Union),
        Just(Op::Intersection),
        Just(Op::Difference)
    ]
}

/// The CSG field and its exact gradients on the N^3 grid.
fn field(first: &Shape, rest: &[(Op, Shape)]) -> (Volume, Gradients) {
    noisy_field(first, rest, 0.0, 0)
}

/// A deterministic value in [-1, 1) for each grid vertex and seed.
fn noise(seed: u64, i: usize) -> f64 {
    let mut x = seed ^ (i as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    x ^= x >> 30;
    x = x.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x ^= x >> 27;
    x = x.wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^= x >> 31;
    (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// The CSG field plus `amplitude` times uniform noise, and the exact
/// gradients of the field without it.
fn noisy_field(
    first: &Shape,
    rest: &[(Op, Shape)],
    amplitude: f64,
    seed: u64,
) -> (Volume, Gradients) {
    let grid = Grid::new([N; 3], [1.0; 3], [0.0; 3]).unwrap();
    let mut values = Vec::with_capacity(N * N * N);
    let mut grads = Vec::with_capacity(N * N * N);
    for k in 0..N {
        for j in 0..N {
            for i in 0..N {
                let p = [i as f64, j as f64, k as f64];
                let (mut v, mut g) = first.eval(p);
                for (op, s) in rest {
                    let (w, h) = s.eval(p);
                    match op {
                        Op::Union if w < v => (v, g) = (w, h),
                        Op::Intersection if w > v => (v, g) = (w, h),
                        Op::Difference if -w > v => (v, g) = (-w, [-h[0], -h[1], -h[2]]),
                        _ => {}
                    }
                }
                let n = amplitude * noise(seed, values.len());
                values.push((v + n) as f32);
                grads.push(g.map(|c| c as f32));
            }
        }
    }
    let g = Gradients::new(&grid, grads).unwrap();
    (Volume::new(grid, values).unwrap(), g)
}

/// The reliable gradients a CT scan gets, at the isovalue 0.
fn computed(volume: &Volume) -> Gradients {
    reliable_gradients_for_extraction(
        volume,
        &ReliableParams::default(),
        0.0,
        shrec::gradient::DEFAULT_COMPUTED_NEIGHBOURHOOD,
    )
}

/// Cases per property: a few in `cargo test`, many in the dedicated run.
fn config() -> ProptestConfig {
    let var = |name: &str| std::env::var(name).ok().and_then(|v| v.parse::<u64>().ok());
    let cases = var("SHREC_PROPERTY_CASES");
    ProptestConfig {
        cases: cases.unwrap_or(24) as u32,
        failure_persistence: None,
        // Empty intersections are rejected, not counted: allow as many as
        // there are cases.
        max_global_rejects: cases.unwrap_or(24).max(1024) as u32,
        // CI must not fail on a case no one can see again: a fixed seed
        // unless the dedicated run asks for a random one.
        rng_seed: match (var("SHREC_PROPERTY_SEED"), cases) {
            (Some(seed), _) => RngSeed::Fixed(seed),
            // A seed of its own, printed, so a failure can be run again
            // with SHREC_PROPERTY_SEED.
            (None, Some(_)) => RngSeed::Fixed(
                std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map_or(1, |d| d.as_nanos() as u64),
            ),
            (None, None) => RngSeed::Fixed(0x5_4ec),
        },
        ..ProptestConfig::default()
    }
}

/// Whether a grid-boundary vertex is inside (below the isovalue 0): then
/// the surface is cut open there and closedness is not asked for.
fn touches_boundary(volume: &Volume) -> bool {
    let [nx, ny, nz] = volume.grid().dims();
    let values = volume.values();
    (0..nz).any(|k| {
        (0..ny).any(|j| {
            (0..nx).any(|i| {
                let edge = i == 0 || j == 0 || k == 0 || i + 1 == nx || j + 1 == ny || k + 1 == nz;
                edge && values[i + nx * (j + ny * k)] <= 0.0
            })
        })
    })
}

fn area(mesh: &shrec::Mesh) -> f64 {
    let p = |i: u32| mesh.positions[i as usize].map(f64::from);
    mesh.triangles
        .iter()
        .map(|t| {
            let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
            let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let w = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
            let n = [
                u[1] * w[2] - u[2] * w[1],
                u[2] * w[0] - u[0] * w[2],
                u[0] * w[1] - u[1] * w[0],
            ];
            0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
        })
        .sum()
}

/// The properties, on the mesh of `volume` (isovalue 0, solid below) with
/// `gradients`, for 1 and 3 threads. An intersection or difference may
/// leave nothing: such a case is rejected, not checked.
fn check(volume: &Volume, gradients: &Gradients) -> Result<(), TestCaseError> {
    let params = Params {
        isovalue: 0.0,
        inside: Inside::Below,
        ..Params::default()
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| shrec::extract(volume, Some(gradients), &params, &mut NoProgress))
    };
    let one = run(1);
    prop_assume!(!matches!(
        one,
        Err(shrec::Error::EmptySurface { .. } | shrec::Error::IsovalueOutOfRange { .. })
    ));
    let one = one.map_err(|e| TestCaseError::fail(format!("extraction failed: {e}")))?;
    let v = validity(&one.mesh);
    prop_assert_eq!(v.non_finite_vertices, 0, "NaN or infinite vertex");
    prop_assert_eq!(v.invalid_triangles, 0, "invalid triangle");
    if !touches_boundary(volume) {
        prop_assert_eq!(v.boundary_edges, 0, "not closed");
    }
    prop_assert_eq!(v.non_manifold_edges, 0, "non-manifold edge");
    prop_assert_eq!(v.non_manifold_vertices, 0, "non-manifold vertex");
    prop_assert_eq!(v.orientation_errors, 0, "inconsistent orientation");
    prop_assert_eq!(v.degenerate_triangles, 0, "degenerate triangle");
    // Faces outward: the enclosed volume is positive where the solid is
    // at least a cube thick on average (a slab of thickness t has volume
    // per area t/2, as Marching Cubes measures it). Thinner solids are at
    // the grid's resolution: their two sides lie within a cube of each
    // other, and the repairs after merging can push one across the other
    // (a lens of 62 active cubes, among the hard cases, comes out at
    // volume -3.8 for area 27.8).
    let mc_params = Params {
        method: shrec::Method::Mc,
        ..params.clone()
    };
    let mc = shrec::extract(volume, None, &mc_params, &mut NoProgress)
        .map_err(|e| TestCaseError::fail(format!("marching cubes: {e}")))?;
    let (mc_volume, mc_area) = (validity(&mc.mesh).signed_volume, area(&mc.mesh));
    if mc_volume >= 0.5 * mc_area {
        prop_assert!(
            v.signed_volume > 0.0,
            "faces inward: volume {} (Marching Cubes {}, area {})",
            v.signed_volume,
            mc_volume,
            mc_area
        );
    }
    let three = run(3).map_err(|e| TestCaseError::fail(format!("3 threads: {e}")))?;
    prop_assert!(three.mesh == one.mesh, "1 and 3 threads differ");
    Ok(())
}

/// Runs `test` on `config().cases` values of `strategy` and prints how many
/// were checked and how many rejected (an empty intersection), so that the
/// dedicated run records its count; a failure panics with the smallest
/// failing input proptest finds.
fn run_property<S: Strategy>(
    name: &str,
    strategy: S,
    test: impl Fn(S::Value) -> Result<(), TestCaseError>,
) {
    let config = config();
    let seed = config.rng_seed;
    let mut runner = TestRunner::new(config);
    let (checked, rejected) = (Cell::new(0usize), Cell::new(0usize));
    let result = runner.run(&strategy, |value| {
        let r = test(value);
        match &r {
            Ok(()) => checked.set(checked.get() + 1),
            Err(TestCaseError::Reject(_)) => rejected.set(rejected.get() + 1),
            Err(TestCaseError::Fail(_)) => {}
        }
        r
    });
    if let Err(e) = result {
        panic!("{name} ({}): {e}", seed_text(seed));
    }
    println!(
        "{name}: {} cases passed, {} rejected (empty surface), {}",
        checked.get(),
        rejected.get(),
        seed_text(seed)
    );
}

fn seed_text(seed: RngSeed) -> String {
    match seed {
        RngSeed::Fixed(s) => format!("SHREC_PROPERTY_SEED={s}"),
        RngSeed::Random => "random seed".into(),
    }
}

#[test]
fn csg_with_exact_gradients() {
    let strategy = (shape(), prop::collection::vec((op(), shape()), 0..3));
    run_property("csg_with_exact_gradients", strategy, |(first, rest)| {
        let (volume, gradients) = field(&first, &rest);
        check(&volume, &gradients)
    });
}

/// Noise of up to a fifth of a cube on the field, with the reliable
/// gradients a CT scan gets.
#[test]
fn noisy_csg_with_computed_gradients() {
    let strategy = (
        shape(),
        prop::collection::vec((op(), shape()), 0..3),
        0.0f64..0.2,
        any::<u64>(),
    );
    run_property(
        "noisy_csg_with_computed_gradients",
        strategy,
        |(first, rest, amplitude, seed)| {
            let (volume, _) = noisy_field(&first, &rest, amplitude, seed);
            check(&volume, &computed(&volume))
        },
    );
}

/// A case of [`hard_cases`]: a CSG field, with noise and computed
/// gradients when `noise` gives (amplitude, seed).
#[derive(Debug, Clone)]
struct Case {
    first: Shape,
    rest: Vec<(Op, Shape)>,
    noise: Option<(f64, u64)>,
}

include!("properties/cases.rs");

impl Case {
    fn volume_and_gradients(&self) -> (Volume, Gradients) {
        match self.noise {
            None => field(&self.first, &self.rest),
            Some((amplitude, seed)) => {
                let (volume, _) = noisy_field(&self.first, &self.rest, amplitude, seed);
                let gradients = computed(&volume);
                (volume, gradients)
            }
        }
    }
}

#[test]
fn hard_cases_keep_the_properties() {
    for (i, case) in hard_cases().iter().enumerate() {
        let (volume, gradients) = case.volume_and_gradients();
        if let Err(e) = check(&volume, &gradients) {
            panic!("hard case {i}: {e}");
        }
    }
}
