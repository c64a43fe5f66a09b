//! Marching Cubes and Manifold Dual Marching Cubes on small generated volumes:
//! closed, manifold, consistently and outwardly oriented meshes.

use shrec::{extract, Error, Grid, Inside, Mesh, Method, NoProgress, Params, Volume};
use std::collections::HashMap;

fn field(dims: [usize; 3], f: impl Fn([f64; 3]) -> f64) -> Volume {
    let g = Grid::new(dims, [1.0; 3], [0.0; 3]).unwrap();
    let mut v = Vec::with_capacity(g.num_vertices());
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                v.push(f(g.position(i, j, k)) as f32);
            }
        }
    }
    Volume::new(g, v).unwrap()
}

fn sphere() -> Volume {
    let c = [11.3, 10.8, 11.1];
    field([24, 23, 25], |p| {
        ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt()
    })
}

/// Deterministic noise inside, large values on the grid boundary: every
/// ambiguous configuration shows up, and the surface stays closed.
fn noise(seed: u64, n: usize) -> Volume {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let g = Grid::new([n; 3], [1.0; 3], [0.0; 3]).unwrap();
    let mut v = Vec::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                let r = (s >> 11) as f64 / (1u64 << 53) as f64;
                v.push(if g.is_boundary_vertex(i, j, k) {
                    1.0
                } else {
                    r as f32
                });
            }
        }
    }
    Volume::new(g, v).unwrap()
}

fn run(volume: &Volume, iso: f64, method: Method, inside: Inside) -> Mesh {
    let params = Params {
        isovalue: iso,
        method,
        inside,
        ..Params::default()
    };
    extract(volume, None, &params, &mut NoProgress)
        .unwrap()
        .mesh
}

/// (edges used once, edges used more than twice, edges whose two faces agree in direction)
fn edge_report(mesh: &Mesh) -> (usize, usize, usize) {
    let mut uses: HashMap<(u32, u32), (usize, usize)> = HashMap::new();
    for t in &mesh.triangles {
        for w in 0..3 {
            let (a, b) = (t[w], t[(w + 1) % 3]);
            let e = uses.entry((a.min(b), a.max(b))).or_default();
            if a < b {
                e.0 += 1;
            } else {
                e.1 += 1;
            }
        }
    }
    let mut once = 0;
    let mut many = 0;
    let mut same_dir = 0;
    for &(f, r) in uses.values() {
        match f + r {
            1 => once += 1,
            2 if f != 1 => same_dir += 1,
            2 => {}
            _ => many += 1,
        }
    }
    (once, many, same_dir)
}

fn euler(mesh: &Mesh) -> i64 {
    let mut edges = std::collections::HashSet::new();
    for t in &mesh.triangles {
        for w in 0..3 {
            let (a, b) = (t[w], t[(w + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    mesh.num_vertices() as i64 - edges.len() as i64 + mesh.num_triangles() as i64
}

fn normal(mesh: &Mesh, t: [u32; 3]) -> [f64; 3] {
    let p = |i: u32| mesh.positions[i as usize].map(f64::from);
    let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ]
}

#[test]
fn sphere_is_a_closed_outward_sphere() {
    let vol = sphere();
    let c = [11.3, 10.8, 11.1];
    for method in [Method::Mc, Method::DualMc] {
        let mesh = run(&vol, 7.3, method, Inside::Auto);
        assert_eq!(edge_report(&mesh), (0, 0, 0), "{method}");
        assert_eq!(euler(&mesh), 2, "{method}");
        for &t in &mesh.triangles {
            let n = normal(&mesh, t);
            let p = mesh.positions[t[0] as usize].map(f64::from);
            let r = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
            assert!(
                n[0] * r[0] + n[1] * r[1] + n[2] * r[2] > 0.0,
                "{method}: inward triangle"
            );
        }
        for p in &mesh.positions {
            let d = ((p[0] as f64 - c[0]).powi(2)
                + (p[1] as f64 - c[1]).powi(2)
                + (p[2] as f64 - c[2]).powi(2))
            .sqrt();
            assert!((d - 7.3).abs() < 0.3, "{method}: vertex at radius {d}");
        }
    }
}

#[test]
fn solid_above_flips_every_triangle() {
    let vol = sphere();
    let below = run(&vol, 7.3, Method::DualMc, Inside::Below);
    let above = run(&vol, 7.3, Method::DualMc, Inside::Above);
    assert_eq!(below.triangles.len(), above.triangles.len());
    // The same triangles turned the other way (meshes list triangles in
    // order of their vertices, so the lists differ in order).
    let turned = |m: &shrec::Mesh, t: [u32; 3]| {
        let p = t.map(|v| m.positions[v as usize].map(f32::to_bits));
        let k = (0..3).min_by_key(|&i| p[i]).unwrap();
        [p[k], p[(k + 1) % 3], p[(k + 2) % 3]]
    };
    let mut a: Vec<_> = below
        .triangles
        .iter()
        .map(|t| turned(&below, [t[0], t[2], t[1]]))
        .collect();
    let mut b: Vec<_> = above.triangles.iter().map(|&t| turned(&above, t)).collect();
    a.sort_unstable();
    b.sort_unstable();
    assert_eq!(a, b);
    // A bright solid (CT-like): auto faces the triangles away from it.
    let bright = field([24, 23, 25], |p| {
        20.0 - ((p[0] - 11.3).powi(2) + (p[1] - 10.8).powi(2) + (p[2] - 11.1).powi(2)).sqrt()
    });
    let mesh = run(&bright, 20.0 - 7.3, Method::Mc, Inside::Auto);
    let t = mesh.triangles[0];
    let n = normal(&mesh, t);
    let p = mesh.positions[t[0] as usize].map(f64::from);
    let r = [p[0] - 11.3, p[1] - 10.8, p[2] - 11.1];
    assert!(n[0] * r[0] + n[1] * r[1] + n[2] * r[2] > 0.0);
}

#[test]
fn torus_has_euler_characteristic_zero() {
    let vol = field([40, 40, 20], |p| {
        let (x, y, z) = (p[0] - 19.4, p[1] - 19.6, p[2] - 9.7);
        let q = (x * x + y * y).sqrt() - 11.0;
        (q * q + z * z).sqrt()
    });
    for method in [Method::Mc, Method::DualMc] {
        let mesh = run(&vol, 4.2, method, Inside::Auto);
        assert_eq!(edge_report(&mesh), (0, 0, 0), "{method}");
        assert_eq!(euler(&mesh), 0, "{method}");
    }
}

#[test]
fn noise_gives_closed_oriented_manifold_meshes() {
    for seed in 1..=6 {
        let vol = noise(seed, 14);
        for iso in [0.35, 0.5, 0.65] {
            let mc = run(&vol, iso, Method::Mc, Inside::Below);
            assert_eq!(edge_report(&mc), (0, 0, 0), "mc seed {seed} iso {iso}");
            let dual = run(&vol, iso, Method::DualMc, Inside::Below);
            assert_eq!(
                edge_report(&dual),
                (0, 0, 0),
                "dualmc seed {seed} iso {iso}"
            );
        }
    }
}

#[test]
fn manifold_rule_removes_four_way_edges() {
    // Two cubes sharing an ambiguous facet, each with one vertex: without the
    // rule the edge between their vertices lies in four quadrilaterals.
    let mut found_without = 0;
    for seed in 1..=6 {
        let vol = noise(seed, 14);
        let params = Params {
            isovalue: 0.5,
            method: Method::DualMc,
            inside: Inside::Below,
            manifold_rule: false,
            ..Params::default()
        };
        let mesh = extract(&vol, None, &params, &mut NoProgress).unwrap().mesh;
        found_without += edge_report(&mesh).1;
    }
    assert!(
        found_without > 0,
        "the noise volumes never exercise the rule"
    );
}

#[test]
fn same_mesh_whatever_the_thread_count() {
    let vol = noise(3, 20);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    for method in [Method::Mc, Method::DualMc] {
        let a = one.install(|| run(&vol, 0.5, method, Inside::Below));
        let b = two.install(|| run(&vol, 0.5, method, Inside::Below));
        assert_eq!(a, b, "{method}");
    }
}

#[test]
fn bad_input_gives_named_errors() {
    let mut vol = sphere().into_values();
    vol[5] = f32::NAN;
    let g = Grid::new([24, 23, 25], [1.0; 3], [0.0; 3]).unwrap();
    let nan = Volume::new(g, vol).unwrap();
    let params = Params {
        isovalue: 7.3,
        method: Method::Mc,
        ..Params::default()
    };
    let e = extract(&nan, None, &params, &mut NoProgress).unwrap_err();
    assert_eq!(
        e.to_string(),
        "scalar value at vertex (5, 0, 0) is NaN; every scalar must be finite"
    );

    let constant = Volume::new(g, vec![5.0; g.num_vertices()]).unwrap();
    let at = |iso: f64| {
        let p = Params {
            isovalue: iso,
            method: Method::DualMc,
            ..Params::default()
        };
        extract(&constant, None, &p, &mut NoProgress).unwrap_err()
    };
    assert_eq!(at(5.0), Error::EmptySurface { value: 5.0 });
    assert_eq!(
        at(6.0).to_string(),
        "isovalue 6 is outside the data range [5, 5]: the isosurface is empty"
    );
    assert_eq!(at(f64::NAN).to_string(), "isovalue NaN is not finite");
    let sharp = Params {
        isovalue: 7.3,
        ..Params::default()
    };
    assert_eq!(
        extract(&sphere(), None, &sharp, &mut NoProgress)
            .unwrap_err()
            .to_string(),
        "method shrec needs gradients: give a gradient volume on the same grid"
    );

    let mut cancel = |_: &str, _: f64| false;
    let e = extract(
        &sphere(),
        None,
        &Params {
            isovalue: 7.3,
            method: Method::Mc,
            ..Params::default()
        },
        &mut cancel,
    );
    assert_eq!(e.unwrap_err(), Error::Cancelled);
}
