//! Properties every SHREC mesh must have, on random small fields: CSG of
//! turned boxes and balls with exact gradients, well inside the grid. The
//! mesh is closed, manifold, consistently oriented, free of NaN and of
//! degenerate triangles, and the same for 1 and 3 threads.
//!
//! Not run by default: `SHREC_PROPERTY_CASES=10000 cargo test --release -p
//! shrec-eval --test properties -- --ignored` (64 cases without the
//! variable). It fails today: after about 1,400 cases it finds a
//! non-manifold vertex where a turned box minus another leaves walls
//! thinner than a cube (the robustness issue's work; the minimal input is
//! in that session's note). It joins CI once it passes.

use proptest::prelude::*;
use shrec::{Gradients, Grid, Inside, NoProgress, Params, Volume};
use shrec_eval::metrics::validity::validity;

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
                values.push(v as f32);
                grads.push(g.map(|c| c as f32));
            }
        }
    }
    let g = Gradients::new(&grid, grads).unwrap();
    (Volume::new(grid, values).unwrap(), g)
}

fn cases() -> u32 {
    std::env::var("SHREC_PROPERTY_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(64)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    #[ignore = "finds a non-manifold vertex on thin CSG walls; the robustness issue fixes it"]
    fn shrec_meshes_are_closed_manifold_oriented_and_deterministic(
        first in shape(),
        rest in prop::collection::vec((op(), shape()), 0..3),
    ) {
        let (volume, gradients) = field(&first, &rest);
        let params = Params { isovalue: 0.0, inside: Inside::Below, ..Params::default() };
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap()
                .install(|| shrec::extract(&volume, Some(&gradients), &params, &mut NoProgress))
        };
        let one = run(1);
        // An intersection or difference may leave nothing: no surface to check.
        prop_assume!(!matches!(one, Err(shrec::Error::EmptySurface { .. } | shrec::Error::IsovalueOutOfRange { .. })));
        let one = one.unwrap();
        let v = validity(&one.mesh);
        prop_assert_eq!(v.non_finite_vertices, 0, "NaN or infinite vertex");
        prop_assert_eq!(v.boundary_edges, 0, "not closed");
        prop_assert_eq!(v.non_manifold_edges, 0, "non-manifold edge");
        prop_assert_eq!(v.non_manifold_vertices, 0, "non-manifold vertex");
        prop_assert_eq!(v.orientation_errors, 0, "inconsistent orientation");
        prop_assert_eq!(v.degenerate_triangles, 0, "degenerate triangle");
        prop_assert!(v.signed_volume > 0.0, "faces inward: volume {}", v.signed_volume);
        let three = run(3).unwrap();
        prop_assert!(three.mesh == one.mesh, "1 and 3 threads differ");
    }
}
