//! The whole SHREC pipeline on small generated volumes with exact gradients.

use shrec::{
    extract, FeatureKind, Gradients, Grid, Inside, Mesh, Method, NoProgress, Params, Volume,
};
use std::collections::HashMap;

/// The box of half-sizes `h` along the orthonormal `frame`, centred at `c`,
/// sampled on `g`: the L-infinity distance in that frame, with its exact
/// gradient (zero at ties, as reference data has it).
fn sampled_box(g: Grid, frame: [[f64; 3]; 3], c: [f64; 3], h: [f64; 3]) -> (Volume, Gradients) {
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let dims = g.dims();
    let mut vals = Vec::new();
    let mut grads = Vec::new();
    for kk in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                let p = g.position(i, j, kk);
                let q = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
                let comps = [0, 1, 2].map(|a| dot(q, frame[a]).abs() - h[a]);
                let m = (0..3)
                    .max_by(|&a, &b| comps[a].total_cmp(&comps[b]))
                    .unwrap();
                let tie = (0..3).any(|a| a != m && comps[a] == comps[m]);
                let s = dot(q, frame[m]).signum();
                vals.push(comps[m] as f32);
                grads.push(if tie {
                    [0.0; 3]
                } else {
                    frame[m].map(|x| (s * x) as f32)
                });
            }
        }
    }
    let gr = Gradients::new(&g, grads).unwrap();
    (Volume::new(g, vals).unwrap(), gr)
}

/// A box of half-sizes `h` in a rotated frame: the L-infinity distance in
/// that frame, with its exact gradient (zero at ties, as reference data has it).
fn rotated_box(n: usize, spacing: [f64; 3]) -> (Volume, Gradients, Vec<[f64; 3]>) {
    let d = |v: [f64; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / l, v[1] / l, v[2] / l]
    };
    let e0 = d([3.0, 1.0, -2.0]);
    let t = d([1.0, -4.0, 1.0]);
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let k = dot(t, e0);
    let e1 = d([t[0] - k * e0[0], t[1] - k * e0[1], t[2] - k * e0[2]]);
    let e2 = [
        e0[1] * e1[2] - e0[2] * e1[1],
        e0[2] * e1[0] - e0[0] * e1[2],
        e0[0] * e1[1] - e0[1] * e1[0],
    ];
    let frame = [e0, e1, e2];
    let h = [9.3, 7.1, 8.2];
    let dims = [0, 1, 2].map(|a| ((n - 1) as f64 / spacing[a]).floor() as usize + 1);
    let g = Grid::new(dims, spacing, [0.0; 3]).unwrap();
    let c = g.center();
    let c = [c[0] + 0.31, c[1] - 0.17, c[2] + 0.23];
    let (vol, gr) = sampled_box(g, frame, c, h);
    let corners = (0..8)
        .map(|b: usize| {
            let sign = |a: usize| if (b >> a) & 1 == 1 { 1.0 } else { -1.0 };
            [0, 1, 2].map(|t| c[t] + (0..3).map(|a| sign(a) * h[a] * frame[a][t]).sum::<f64>())
        })
        .collect();
    (vol, gr, corners)
}

fn shrec(vol: &Volume, grad: &Gradients) -> Mesh {
    let p = Params {
        isovalue: 0.0,
        method: Method::Shrec,
        inside: Inside::Auto,
        ..Params::default()
    };
    extract(vol, Some(grad), &p, &mut NoProgress).unwrap().mesh
}

/// Positions of the mesh's corner vertices.
fn corner_positions(m: &Mesh) -> Vec<[f32; 3]> {
    let kinds = m.feature_kind.as_ref().unwrap();
    assert_eq!(kinds.len(), m.num_vertices());
    m.positions
        .iter()
        .zip(kinds)
        .filter(|(_, k)| **k == FeatureKind::Corner)
        .map(|(p, _)| *p)
        .collect()
}

/// Distance from `t` to the nearest of `points`.
fn nearest(points: &[[f32; 3]], t: [f64; 3]) -> f64 {
    points
        .iter()
        .map(|p| {
            (0..3)
                .map(|a| (f64::from(p[a]) - t[a]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Every undirected edge in exactly two triangles, traversed both ways.
fn closed_and_oriented(m: &Mesh) -> bool {
    let mut uses: HashMap<(u32, u32), i32> = HashMap::new();
    for t in &m.triangles {
        for w in 0..3 {
            let (a, b) = (t[w], t[(w + 1) % 3]);
            *uses.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { 100 };
        }
    }
    uses.values().all(|&u| u == 101)
}

#[test]
fn a_rotated_box_keeps_its_eight_corners() {
    for spacing in [[1.0; 3], [1.0, 1.0, 1.5]] {
        let (vol, grad, truth) = rotated_box(36, spacing);
        let m = shrec(&vol, &grad);
        assert!(closed_and_oriented(&m), "{spacing:?}");
        let corners = corner_positions(&m);
        assert_eq!(corners.len(), 8, "{spacing:?}");
        // Each on its own true corner of the box.
        for t in &truth {
            let d = nearest(&corners, *t);
            assert!(d < 1e-3, "{spacing:?}: corner {t:?} missed by {d}");
        }
        let kinds = m.feature_kind.as_ref().unwrap();
        assert!(kinds.contains(&FeatureKind::Edge));
    }
}

/// An axis-aligned cube of half-size `h` turned by `turn` radians about the
/// diagonal (1, 1, 1), with the corner on that diagonal `back` units beyond
/// a grid vertex: the corner is sharper than the grid, so that vertex is
/// the only one inside around the tip, a closed component of the surface of
/// its own. Returns the volume, its exact gradients and the tip.
fn tipped_cube(
    n: usize,
    spacing: [f64; 3],
    turn: f64,
    back: f64,
    h: f64,
) -> (Volume, Gradients, [f64; 3]) {
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    // Rodrigues' rotation about the unit diagonal.
    let k = [1.0 / 3f64.sqrt(); 3];
    let (sin, cos) = turn.sin_cos();
    let frame = [0, 1, 2].map(|a| {
        let mut e = [0.0; 3];
        e[a] = 1.0;
        let cr = [
            k[1] * e[2] - k[2] * e[1],
            k[2] * e[0] - k[0] * e[2],
            k[0] * e[1] - k[1] * e[0],
        ];
        [0, 1, 2].map(|i| e[i] * cos + cr[i] * sin + k[i] * dot(k, e) * (1.0 - cos))
    });
    let dims = [0, 1, 2].map(|a| ((n - 1) as f64 / spacing[a]).floor() as usize + 1);
    let g = Grid::new(dims, spacing, [0.0; 3]).unwrap();
    let inside = g.position(dims[0] / 2 + 3, dims[1] / 2 + 3, dims[2] / 2 + 3);
    let tip = inside.map(|x| x + back * k[0]);
    let c = [0, 1, 2].map(|t| tip[t] - h * (frame[0][t] + frame[1][t] + frame[2][t]));
    let (vol, gr) = sampled_box(g, frame, c, [h; 3]);
    (vol, gr, tip)
}

/// Grid vertices inside whose six neighbours are all outside.
fn lone_inside_vertices(vol: &Volume) -> usize {
    let [nx, ny, nz] = vol.grid().dims();
    let mut n = 0;
    for k in 1..nz - 1 {
        for j in 1..ny - 1 {
            for i in 1..nx - 1 {
                let out = |a: usize, b: usize, c: usize| vol.value(a, b, c) >= 0.0;
                n += usize::from(
                    !out(i, j, k)
                        && out(i - 1, j, k)
                        && out(i + 1, j, k)
                        && out(i, j - 1, k)
                        && out(i, j + 1, k)
                        && out(i, j, k - 1)
                        && out(i, j, k + 1),
                );
            }
        }
    }
    n
}

#[test]
fn a_corner_sharper_than_the_grid_keeps_its_vertex() {
    // Turned by 1 radian and by 60 degrees, 0.3 beyond a grid vertex: at
    // spacing 1 the corner cube holds only the tip's own component, and the
    // faces meet at three unmerged vertices beside it; at 1, 1, 2.5 at none,
    // and the nearest edge vertex takes the corner. Without the reattachment
    // both meshes have 7 corners.
    for (spacing, turn) in [
        ([1.0; 3], 1.0),
        ([1.0, 1.0, 2.5], std::f64::consts::FRAC_PI_3),
    ] {
        let (vol, grad, tip) = tipped_cube(30, spacing, turn, 0.3, 6.0);
        assert_eq!(lone_inside_vertices(&vol), 1, "{spacing:?}");
        let p = Params {
            isovalue: 0.0,
            ..Params::default()
        };
        let ex = extract(&vol, Some(&grad), &p, &mut NoProgress).unwrap();
        assert_eq!(ex.stats.lost_corners, 1, "{spacing:?}");
        let m = &ex.mesh;
        assert!(closed_and_oriented(m), "{spacing:?}");
        let corners = corner_positions(m);
        assert_eq!(corners.len(), 8, "{spacing:?}");
        let d = nearest(&corners, tip);
        assert!(d < 1e-3, "{spacing:?}: tip missed by {d}");
    }
}

#[test]
fn same_bytes_with_one_and_two_threads() {
    let (vol, grad, _) = rotated_box(30, [1.0; 3]);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    for method in [Method::Shrec, Method::Dc, Method::MergeSharp] {
        let p = Params {
            isovalue: 0.0,
            method,
            ..Params::default()
        };
        let a = one.install(|| {
            extract(&vol, Some(&grad), &p, &mut NoProgress)
                .unwrap()
                .mesh
        });
        let b = two.install(|| {
            extract(&vol, Some(&grad), &p, &mut NoProgress)
                .unwrap()
                .mesh
        });
        assert_eq!(a, b, "{method}");
    }
}

#[test]
fn the_trace_matches_the_mesh_and_is_refused_for_methods_without_merging() {
    let (vol, grad, _) = rotated_box(32, [1.0; 3]);
    let params = Params {
        isovalue: 0.0,
        ..Params::default()
    };
    let (ex, tr) = shrec::extract_traced(&vol, Some(&grad), &params, &mut NoProgress).unwrap();
    assert_eq!(ex.mesh, shrec(&vol, &grad));
    // The trace's triangles are the mesh's before unused vertices are dropped.
    assert_eq!(tr.triangles.len(), ex.mesh.num_triangles());
    assert_eq!(tr.isov.len(), tr.selection.state.len());
    assert_eq!(tr.vertex_map.len(), tr.dual.num_vertices());
    // Every triangle vertex is a representative of the collapse.
    assert!(tr
        .triangles
        .iter()
        .flatten()
        .all(|&v| tr.vertex_map[v as usize] == v));
    let mc = Params {
        method: Method::Mc,
        ..params
    };
    let err = shrec::extract_traced(&vol, Some(&grad), &mc, &mut NoProgress).unwrap_err();
    assert!(
        err.to_string().contains("method mc has no selection"),
        "{err}"
    );
}
