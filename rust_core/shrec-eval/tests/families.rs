//! Integration tests of the benchmark families (SHREC paper sections 13.1 and
//! 13.3; `spec/benchmark.md`): reproducibility, placement, exact gradients,
//! and the ideal meshes checked against the fields they represent.
//!
//! Run with `--nocapture` to see triangle counts, minimum angles, normal
//! deviations and timings.

use shrec::{FeatureKind, Mesh};
use shrec_eval::families::rng::SplitMix64;
use shrec_eval::families::{family_grid, generate, Family, Instance, DEFAULT_IDEAL_RESOLUTION};
use std::collections::{HashMap, HashSet};
use std::time::Instant;

type V3 = [f64; 3];

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}
fn angle_deg(a: V3, b: V3) -> f64 {
    (dot(a, b) / (norm(a) * norm(b)))
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

fn pos(m: &Mesh, v: u32) -> V3 {
    m.positions[v as usize].map(f64::from)
}

fn tri_points(m: &Mesh, t: [u32; 3]) -> [V3; 3] {
    t.map(|v| pos(m, v))
}

fn face_normal(p: [V3; 3]) -> V3 {
    cross(sub(p[1], p[0]), sub(p[2], p[0]))
}

fn min_angle_deg(p: [V3; 3]) -> f64 {
    (0..3)
        .map(|i| angle_deg(sub(p[(i + 1) % 3], p[i]), sub(p[(i + 2) % 3], p[i])))
        .fold(f64::INFINITY, f64::min)
}

fn fnv1a(bytes: impl Iterator<Item = u8>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

fn volume_hash(g: &shrec_eval::families::Generated) -> u64 {
    let v = g.volume.values().iter().flat_map(|x| x.to_le_bytes());
    let grads = g.gradients.values();
    let gr = grads
        .iter()
        .flat_map(|x| x.iter().flat_map(|c| c.to_le_bytes()).collect::<Vec<_>>());
    fnv1a(v.chain(gr))
}

fn expected_euler(f: Family) -> i64 {
    match f {
        Family::Flange => 0, // a torus
        _ => 2,              // a sphere
    }
}

fn expected_sharp_curves(f: Family) -> Option<usize> {
    match f {
        Family::TwoCubes => None,
        Family::Flange => Some(12),
        Family::Cone | Family::Cannon => Some(1),
    }
}

/// Directed edges: each must occur once and its reverse once (closed,
/// 2-manifold along edges, consistently oriented). Returns (V, E, F).
fn check_closed_oriented(m: &Mesh) -> (usize, usize, usize) {
    let mut directed: HashSet<(u32, u32)> = HashSet::with_capacity(3 * m.triangles.len());
    for t in &m.triangles {
        assert!(
            t[0] != t[1] && t[1] != t[2] && t[0] != t[2],
            "repeated index {t:?}"
        );
        for e in 0..3 {
            let d = (t[e], t[(e + 1) % 3]);
            assert!(directed.insert(d), "directed edge {d:?} used twice");
        }
    }
    for &(a, b) in &directed {
        assert!(
            directed.contains(&(b, a)),
            "edge ({a}, {b}) has no opposite"
        );
    }
    // Vertex manifoldness: the link of every vertex is one cycle.
    let mut link: Vec<Vec<(u32, u32)>> = vec![Vec::new(); m.positions.len()];
    for t in &m.triangles {
        for e in 0..3 {
            link[t[e] as usize].push((t[(e + 1) % 3], t[(e + 2) % 3]));
        }
    }
    for (v, l) in link.iter().enumerate() {
        assert!(!l.is_empty(), "vertex {v} is unused");
        let next: HashMap<u32, u32> = l.iter().copied().collect();
        let start = l[0].0;
        let mut cur = start;
        let mut steps = 0;
        loop {
            cur = next[&cur];
            steps += 1;
            if cur == start {
                break;
            }
            assert!(steps <= l.len(), "vertex {v}: link is not a cycle");
        }
        assert_eq!(steps, l.len(), "vertex {v}: link has several cycles");
    }
    (m.positions.len(), directed.len() / 2, m.triangles.len())
}

/// Undirected edges with their (up to) two adjacent triangles.
fn edge_faces(m: &Mesh) -> HashMap<(u32, u32), Vec<usize>> {
    let mut map: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (i, t) in m.triangles.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            map.entry((a.min(b), a.max(b))).or_default().push(i);
        }
    }
    map
}

struct MeshReport {
    triangles: usize,
    vertices: usize,
    min_angle: f64,
    max_normal_dev: f64,
    corners: usize,
}

/// All the checks of an ideal mesh against its instance's field.
fn check_ideal_mesh(inst: &Instance, m: &Mesh, grid_extent: f64, res: f64) -> MeshReport {
    let family = inst.family();
    let iso = inst.isovalue();
    let kinds = m
        .feature_kind
        .as_ref()
        .expect("ideal meshes know their features");
    assert_eq!(kinds.len(), m.positions.len());

    // Closed, oriented, manifold; Euler characteristic of the right topology.
    let (v, e, f) = check_closed_oriented(m);
    assert_eq!(
        v as i64 - e as i64 + f as i64,
        expected_euler(family),
        "{family}"
    );

    // Every vertex on the level set.
    let tol = 1e-6 * grid_extent;
    for (i, p) in m.positions.iter().enumerate() {
        let (val, _) = inst.value_and_gradient(p.map(f64::from));
        assert!(
            (val - iso).abs() < tol,
            "{family}: vertex {i} at {p:?} has f = {val}"
        );
    }

    // The exact bounding box holds the mesh, and the mesh nearly fills it
    // (chords cut corners of curved parts by at most a few thousandths).
    let (lo, hi) = inst.bounds();
    for k in 0..3 {
        let (mlo, mhi) = m
            .positions
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(f64::from(p[k])), b.max(f64::from(p[k])))
            });
        assert!(
            mlo >= lo[k] - tol && mhi <= hi[k] + tol,
            "{family}: mesh outside its bounds"
        );
        assert!(
            mlo - lo[k] < 0.01 && hi[k] - mhi < 0.01,
            "{family}: bounds too loose"
        );
    }

    // Triangle shape, and face normals against the analytic gradient at the
    // centroid (faces are chords of curved parts, so a small deviation).
    let mut min_angle = f64::INFINITY;
    let mut max_dev: f64 = 0.0;
    let mut volume = 0.0;
    let mut worst_at = [0.0; 3];
    let mut min_angle_at = [[0.0; 3]; 3];
    for t in &m.triangles {
        let p = tri_points(m, *t);
        let n = face_normal(p);
        assert!(norm(n) > 1e-6, "{family}: degenerate triangle {t:?}");
        for i in 0..3 {
            let len = norm(sub(p[(i + 1) % 3], p[i]));
            // Ring chords and profile steps are at most res; diagonals longer.
            assert!(
                len < 1.6 * res,
                "{family}: edge of length {len} at res {res}"
            );
        }
        if min_angle_deg(p) < min_angle {
            min_angle = min_angle_deg(p);
            min_angle_at = p;
        }
        volume += dot(p[0], cross(p[1], p[2])) / 6.0;
        let centroid = [0, 1, 2].map(|k| (p[0][k] + p[1][k] + p[2][k]) / 3.0);
        let (val, g) = inst.value_and_gradient(centroid);
        if family == Family::TwoCubes {
            // Planar faces: the centroid is on the level set too.
            assert!((val - iso).abs() < tol, "{family}: centroid f = {val}");
        }
        if g != [0.0; 3] {
            let dev = angle_deg(n, g);
            assert!(dev < 90.0, "{family}: triangle {t:?} points inwards");
            if dev > max_dev {
                max_dev = dev;
                worst_at = centroid;
            }
        }
    }
    assert!(
        volume > 0.0,
        "{family}: negative enclosed volume, inward orientation"
    );
    // Faces are chords of curved parts: edges turn the normal by at most
    // MAX_CHORD_TURN (2 degrees), so a face normal stays within about 1
    // degree of the exact normals over the face at any resolution; planar
    // faces only carry the f32 rounding of their vertices.
    let dev_tol = if family == Family::TwoCubes {
        0.01
    } else {
        1.5
    };
    assert!(
        max_dev < dev_tol,
        "{family}: normal deviation {max_dev} deg at {worst_at:?}"
    );
    assert!(
        min_angle > 20.0,
        "{family}: minimum angle {min_angle} deg at {min_angle_at:?}"
    );

    // Sharp edges (normals differ by more than 20 degrees; the families'
    // sharp dihedral angles are 60, 90 and 120 degrees, smooth chords differ
    // by under 3): all their vertices are feature vertices, Edge vertices
    // have degree 2, Corner vertices degree 3.
    let ef = edge_faces(m);
    let mut degree = vec![0usize; m.positions.len()];
    let mut sharp_edges = Vec::new();
    for (&(a, b), faces) in &ef {
        assert_eq!(faces.len(), 2);
        let n0 = face_normal(tri_points(m, m.triangles[faces[0]]));
        let n1 = face_normal(tri_points(m, m.triangles[faces[1]]));
        if angle_deg(n0, n1) > 20.0 {
            degree[a as usize] += 1;
            degree[b as usize] += 1;
            sharp_edges.push((a, b));
        }
    }
    let mut corners = 0;
    for (i, k) in kinds.iter().enumerate() {
        match k {
            FeatureKind::Smooth => {
                assert_eq!(degree[i], 0, "{family}: smooth vertex {i} on a sharp edge")
            }
            FeatureKind::Edge => assert_eq!(degree[i], 2, "{family}: edge vertex {i}"),
            FeatureKind::Corner => {
                assert_eq!(degree[i], 3, "{family}: corner vertex {i}");
                corners += 1;
            }
        }
    }
    assert_eq!(corners, family.expected_corners(), "{family}");
    if let Some(curves) = expected_sharp_curves(family) {
        // Count the closed chains of sharp edges (union-find).
        let mut parent: Vec<u32> = (0..m.positions.len() as u32).collect();
        fn find(p: &mut [u32], mut x: u32) -> u32 {
            while p[x as usize] != x {
                p[x as usize] = p[p[x as usize] as usize];
                x = p[x as usize];
            }
            x
        }
        for &(a, b) in &sharp_edges {
            let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
            parent[ra as usize] = rb;
        }
        let roots: HashSet<u32> = (0..m.positions.len() as u32)
            .filter(|&v| degree[v as usize] > 0)
            .map(|v| find(&mut parent, v))
            .collect();
        assert_eq!(roots.len(), curves, "{family}: sharp circles");
    }
    MeshReport {
        triangles: m.triangles.len(),
        vertices: m.positions.len(),
        min_angle,
        max_normal_dev: max_dev,
        corners,
    }
}

#[test]
fn ideal_meshes_represent_the_level_sets() {
    for family in Family::ALL {
        let grid = family_grid(family, [1.0; 3]).unwrap();
        let extent = (family.vertices_per_axis() - 1) as f64;
        let mut worst_angle = f64::INFINITY;
        let mut worst_dev: f64 = 0.0;
        let mut counts = Vec::new();
        for seed in 1..=3 {
            let inst = Instance::new(family, seed, &grid);
            let t0 = Instant::now();
            let mesh = inst.ideal_mesh(DEFAULT_IDEAL_RESOLUTION);
            let secs = t0.elapsed().as_secs_f64();
            let r = check_ideal_mesh(&inst, &mesh, extent, DEFAULT_IDEAL_RESOLUTION);
            worst_angle = worst_angle.min(r.min_angle);
            worst_dev = worst_dev.max(r.max_normal_dev);
            counts.push((r.triangles, r.vertices, r.corners, secs));
            if family == Family::Flange {
                assert!(
                    r.triangles < 600_000,
                    "flange ideal mesh has {} triangles",
                    r.triangles
                );
            }
        }
        println!(
            "{family}: ideal (triangles, vertices, corners, seconds) {counts:?}; min angle {worst_angle:.2} deg; \
             max normal deviation {worst_dev:.3} deg"
        );
    }
}

#[test]
fn ideal_mesh_encloses_the_sampled_solid() {
    // Global cross-check of mesh and field: the enclosed volume matches the
    // number of grid vertices inside (f < isovalue) times the cube volume.
    for family in Family::ALL {
        let g = generate(family, 11, [1.0; 3]).unwrap();
        let mesh = g.instance.ideal_mesh(DEFAULT_IDEAL_RESOLUTION);
        let mut vol = 0.0;
        for t in &mesh.triangles {
            let p = tri_points(&mesh, *t);
            vol += dot(p[0], cross(p[1], p[2])) / 6.0;
        }
        let inside = g
            .volume
            .values()
            .iter()
            .filter(|&&v| f64::from(v) < g.isovalue)
            .count() as f64;
        let rel = (vol - inside).abs() / vol;
        println!("{family}: mesh volume {vol:.1}, grid vertices inside {inside}, relative difference {rel:.2e}");
        assert!(rel < 0.01, "{family}: {vol} vs {inside}");
    }
}

#[test]
fn finer_resolution_gives_finer_meshes() {
    let grid = family_grid(Family::Cone, [1.0; 3]).unwrap();
    let inst = Instance::new(Family::Cone, 2, &grid);
    let coarse = inst.ideal_mesh(0.3);
    let fine = inst.ideal_mesh(0.15);
    check_ideal_mesh(&inst, &coarse, 99.0, 0.3);
    check_ideal_mesh(&inst, &fine, 99.0, 0.15);
    assert!(fine.triangles.len() > 3 * coarse.triangles.len());
    // The cone's curvature radius 10.2 caps the edge length at 2 degrees of
    // turn, 0.356: coarser requests give the same mesh.
    assert_eq!(inst.ideal_mesh(1.0), inst.ideal_mesh(0.5));
}

#[test]
fn same_seed_same_volume_bytes_different_seed_different_volume() {
    for family in Family::ALL {
        // Coarse spacing keeps the test quick; the code path is the same.
        let spacing = [2.0, 2.0, 2.0];
        let a = generate(family, 5, spacing).unwrap();
        let b = generate(family, 5, spacing).unwrap();
        let c = generate(family, 6, spacing).unwrap();
        assert_eq!(volume_hash(&a), volume_hash(&b), "{family}");
        assert!(
            a.volume.values() == b.volume.values() && a.gradients.values() == b.gradients.values()
        );
        assert_eq!(a.instance, b.instance);
        assert_ne!(volume_hash(&a), volume_hash(&c), "{family}");
        assert_eq!(a.instance.describe(), b.instance.describe());
        assert_ne!(a.instance.describe(), c.instance.describe());
    }
}

#[test]
fn volumes_are_reproducible_across_versions() {
    // Golden values: the seeded objects and the bytes of their volumes must
    // never change, on any platform (the suite is reproducible from a seed).
    let seed1 = |f: Family| {
        let grid = family_grid(f, [1.0; 3]).unwrap();
        Instance::new(f, 1, &grid).describe()
    };
    let d = seed1(Family::TwoCubes);
    println!("twocubes seed 1: {d}");
    assert_eq!(
        d["direction_integer"],
        serde_json::json!(GOLDEN_TWOCUBES_DIRECTION)
    );
    assert_eq!(d["side_integer"], serde_json::json!(GOLDEN_TWOCUBES_SIDE));
    for f in [Family::Flange, Family::Cone, Family::Cannon] {
        let d = seed1(f);
        println!("{f} seed 1: {d}");
    }
    assert_eq!(
        seed1(Family::Flange)["axis_integer"],
        serde_json::json!(GOLDEN_FLANGE_AXIS)
    );
    let mut hashes = Vec::new();
    for f in Family::ALL {
        let g = generate(f, 1, [2.0, 2.0, 2.5]).unwrap();
        hashes.push(volume_hash(&g));
    }
    println!("volume hashes, seed 1, spacing (2, 2, 2.5): {hashes:#x?}");
    assert_eq!(hashes, GOLDEN_HASHES);
}

const GOLDEN_TWOCUBES_DIRECTION: [i32; 3] = [2, 4, 5];
const GOLDEN_TWOCUBES_SIDE: [i32; 3] = [3, 4, 0];
const GOLDEN_FLANGE_AXIS: [i32; 3] = [4, -1, -4];
const GOLDEN_HASHES: [u64; 4] = [
    0xd4ec_a12b_35fc_76e9,
    0xdebf_3e4a_1e46_614e,
    0x9d1a_1b2f_699a_49ff,
    0x5721_7da3_fb65_c27a,
];

#[test]
fn gradients_match_central_differences() {
    for family in Family::ALL {
        let grid = family_grid(family, [1.0; 3]).unwrap();
        for seed in 1..=3 {
            let inst = Instance::new(family, seed, &grid);
            let (lo, hi) = inst.bounds();
            let mut rng = SplitMix64::new(seed * 1000 + family as u64);
            let (mut tested, mut total) = (0, 0);
            let h = 1e-5;
            for _ in 0..2000 {
                total += 1;
                let p = [0, 1, 2].map(|k| rng.f64_in(lo[k] - 5.0, hi[k] + 5.0));
                let (_, g) = inst.value_and_gradient(p);
                // Skip points whose stencil straddles a kink: every stencil
                // point must have the same analytic gradient (up to curvature).
                let mut fd = [0.0; 3];
                let mut smooth = g != [0.0; 3];
                for k in 0..3 {
                    let (mut pp, mut pm) = (p, p);
                    pp[k] += h;
                    pm[k] -= h;
                    let (fp, gp) = inst.value_and_gradient(pp);
                    let (fm, gm) = inst.value_and_gradient(pm);
                    smooth &= norm(sub(gp, g)) < 1e-3 && norm(sub(gm, g)) < 1e-3;
                    fd[k] = (fp - fm) / (2.0 * h);
                }
                if !smooth {
                    continue;
                }
                tested += 1;
                assert!(
                    norm(sub(fd, g)) < 1e-6,
                    "{family} seed {seed}: at {p:?} analytic {g:?} vs differences {fd:?}"
                );
                assert!(
                    (norm(g) - 1.0).abs() < 1e-12,
                    "distance fields have unit gradients"
                );
            }
            assert!(
                tested * 10 > total * 9,
                "{family}: only {tested} of {total} points away from kinks"
            );
        }
    }
}

#[test]
fn exact_ties_give_zero_gradients() {
    let grid = family_grid(Family::Flange, [1.0; 3]).unwrap();
    for family in Family::ALL {
        let inst = Instance::new(family, 3, &grid);
        let (lo, hi) = inst.bounds();
        let mid = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
        // Whatever the point, the gradient is either zero or a unit vector.
        let (_, g) = inst.value_and_gradient(mid);
        assert!(g == [0.0; 3] || (norm(g) - 1.0).abs() < 1e-12);
    }
    // The TwoCubes first centre is a kink of |x| in every component.
    let grid = family_grid(Family::TwoCubes, [1.0; 3]).unwrap();
    let inst = Instance::new(Family::TwoCubes, 3, &grid);
    let c1: Vec<f64> = serde_json::from_value(inst.describe()["centres"][0].clone()).unwrap();
    assert_eq!(
        inst.value_and_gradient([c1[0], c1[1], c1[2]]),
        (0.0, [0.0; 3])
    );
}

#[test]
fn samples_are_the_field_at_grid_vertices() {
    for family in Family::ALL {
        let g = generate(family, 2, [1.0, 1.0, 2.5]).unwrap();
        let grid = *g.volume.grid();
        let n = family.vertices_per_axis();
        assert_eq!(grid.dims()[0], n);
        assert_eq!(grid.dims()[2], ((n - 1) as f64 / 2.5).floor() as usize + 1);
        for (i, j, k) in [(0, 0, 0), (n / 2, n / 3, 7), (n - 1, 3, grid.dims()[2] - 1)] {
            let (f, gr) = g.instance.value_and_gradient(grid.position(i, j, k));
            let v = grid.vertex_index(i, j, k);
            assert_eq!(g.volume.values()[v], f as f32);
            assert_eq!(g.gradients.values()[v], gr.map(|x| x as f32));
        }
        // The isovalue is crossed: the surface is in the volume.
        let (lo, hi) = g.volume.range().unwrap();
        assert!(f64::from(lo) < g.isovalue && g.isovalue < f64::from(hi));
    }
}

#[test]
fn objects_fit_in_the_grid_with_three_cubes_to_spare() {
    let mut short = Vec::new();
    for family in Family::ALL {
        for spacing in [[1.0, 1.0, 1.0], [1.0, 1.0, 2.5]] {
            let grid = family_grid(family, spacing).unwrap();
            let mut worst = f64::INFINITY;
            for seed in 1..=40 {
                let m = Instance::new(family, seed, &grid).margin_cubes(&grid);
                worst = worst.min(m);
                if m < 3.0 {
                    short.push((family, spacing[2], seed, m));
                }
            }
            println!(
                "{family} spacing {spacing:?}: smallest margin over seeds 1..=40: {worst:.2} cubes"
            );
        }
    }
    println!("instances with less than 3 cubes to spare: {short:?}");
    // The spec's TwoCubes placement (first centre at the grid centre plus the
    // offset, the second 18.5, 21.3, 20.7 away in the frame) is lopsided:
    // the union reaches up to 69.77 from the first centre, and with the
    // offset some seeds come closer than 3 cubes to the grid's faces (see
    // `twocubes_worst_case_placement`; the analytic worst cases are 2.73
    // cubes at spacing 1 and 0.79 at z spacing 2.5). Among seeds 1..=40 these
    // are exactly the following; every other instance keeps 3 cubes.
    let names: Vec<(Family, f64, u64)> = short.iter().map(|s| (s.0, s.1, s.2)).collect();
    assert_eq!(
        names,
        [
            (Family::TwoCubes, 1.0, 38),
            (Family::TwoCubes, 2.5, 17),
            (Family::TwoCubes, 2.5, 38)
        ]
    );
    for &(family, sz, seed, m) in &short {
        assert!(
            m > 2.5,
            "{family} seed {seed} (z spacing {sz}): {m:.2} cubes to spare"
        );
    }
}

#[test]
fn twocubes_worst_case_placement() {
    // Over every admissible pair of integer vectors, the largest reach of the
    // union from the first centre along a world axis. The far corner of the
    // second cube is |(38.6, 41.4, 40.8)| = 69.77 from the first centre, and
    // some integer frames point it almost exactly along a world axis.
    let len = |v: V3| norm(v);
    let mut worst: f64 = 0.0;
    for a in 0..11i32.pow(3) {
        let u = [a % 11 - 5, a / 11 % 11 - 5, a / 121 - 5].map(f64::from);
        if u == [0.0; 3] {
            continue;
        }
        let e0 = u.map(|x| x / len(u));
        for b in 0..11i32.pow(3) {
            let w = [b % 11 - 5, b / 11 % 11 - 5, b / 121 - 5].map(f64::from);
            if cross(u, w) == [0.0; 3] {
                continue;
            }
            let d = dot(w, e0);
            let w1 = sub(w, e0.map(|x| x * d));
            let e1 = w1.map(|x| x / len(w1));
            let e2 = cross(e0, e1);
            let far = [38.6, 41.4, 40.8];
            for k in 0..3 {
                worst = worst.max((far[0] * e0[k] + far[1] * e1[k] + far[2] * e2[k]).abs());
            }
        }
    }
    // With the offset (up to 2) the worst case at spacing 1 leaves
    // 74.5 - 69.77 - 2 = 2.73 cubes; at z spacing 2.5 (73.75 - 71.77) / 2.5 = 0.79.
    println!("twocubes: worst reach of the union from the first centre: {worst:.3}");
    assert!(worst > 69.7 && worst < 69.8);
}

#[test]
fn sampling_and_ideal_mesh_timings() {
    let t0 = Instant::now();
    let g = generate(Family::Flange, 1, [1.0; 3]).unwrap();
    let sample = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let mesh = g.instance.ideal_mesh(DEFAULT_IDEAL_RESOLUTION);
    let ideal = t1.elapsed().as_secs_f64();
    println!(
        "flange 200^3 on {} threads: sampling {sample:.3} s, ideal mesh {ideal:.3} s ({} triangles)",
        rayon::current_num_threads(),
        mesh.triangles.len()
    );
    // The times are figures to read with --nocapture, not assertions.
    assert_eq!(g.volume.grid().dims(), [200; 3]);
    assert_eq!(g.volume.values().len(), 200 * 200 * 200);
}
