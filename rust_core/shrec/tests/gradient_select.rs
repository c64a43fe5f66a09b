//! Gradient selection for k = 3, 5, 7, 9 (sections 9 and 11) with missing
//! gradients, on small hand-made volumes. The selector is compared with a
//! brute-force reading of section 9's three tests (Figure 17) and, for k = 3,
//! with a copy of the algorithm as it was before k > 3 existed.

use shrec::cube::{corner_offset, edge_corners};
use shrec::gradient::select::{MissingRegion, SUPPORTED_NEIGHBOURHOODS};
use shrec::gradient::{plane_at, GradientPlane, GradientSelector, PLANE_BOX_HALF_WIDTH};
use shrec::scan::CubeScan;
use shrec::{Error, Gradients, Grid, Volume};
use std::collections::BTreeSet;

type Coords = [usize; 3];
/// A scalar field: (value, world gradient) at a world point.
type Field = Box<dyn Fn([f64; 3]) -> (f64, [f64; 3])>;

/// Scalars and gradients of `f` (value, world gradient at a world point);
/// vertices for which `missing` holds get the zero vector, the file format's
/// "no gradient".
fn sample(
    grid: Grid,
    f: impl Fn([f64; 3]) -> (f64, [f64; 3]),
    missing: impl Fn(Coords) -> bool,
) -> (Volume, Gradients) {
    let d = grid.dims();
    let mut values = Vec::with_capacity(grid.num_vertices());
    let mut grads = Vec::with_capacity(grid.num_vertices());
    for k in 0..d[2] {
        for j in 0..d[1] {
            for i in 0..d[0] {
                let (v, g) = f(grid.position(i, j, k));
                values.push(v as f32);
                grads.push(if missing([i, j, k]) {
                    [0.0; 3]
                } else {
                    g.map(|x| x as f32)
                });
            }
        }
    }
    let gradients = Gradients::new(&grid, grads).unwrap();
    (Volume::new(grid, values).unwrap(), gradients)
}

fn unit_grid(n: usize) -> Grid {
    Grid::new([n; 3], [1.0; 3], [0.0; 3]).unwrap()
}

/// The plane x = at, with exact gradient.
fn x_plane(at: f64) -> impl Fn([f64; 3]) -> (f64, [f64; 3]) {
    move |p| (p[0] - at, [1.0, 0.0, 0.0])
}

/// Distance to a sphere: smooth and curved, so far planes miss the box.
fn sphere(c: [f64; 3], r: f64) -> impl Fn([f64; 3]) -> (f64, [f64; 3]) {
    move |p| {
        let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-9);
        (n - r, d.map(|x| x / n))
    }
}

/// max(|x - c|) - r over the axes: a box with sharp edges and corners.
fn cube_field(c: [f64; 3], r: f64) -> impl Fn([f64; 3]) -> (f64, [f64; 3]) {
    move |p| {
        let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
        let mut a = 0;
        for t in 1..3 {
            if d[t].abs() > d[a].abs() {
                a = t;
            }
        }
        let mut g = [0.0; 3];
        g[a] = d[a].signum();
        (d[a].abs() - r, g)
    }
}

/// A deterministic pseudo-random mask: about `percent` of the vertices.
fn scattered(seed: u64, percent: u64) -> impl Fn(Coords) -> bool {
    move |p| {
        let mut h = seed ^ 0x9e37_79b9_7f4a_7c15;
        for x in p {
            h = (h ^ x as u64).wrapping_mul(0x1000_0000_01b3);
            h ^= h >> 29;
        }
        ((h.wrapping_mul(0xbf58_476d_1ce4_e5b9) >> 32) & 0xffff) < percent * 0x10000 / 100
    }
}

fn select(
    volume: &Volume,
    gradients: &Gradients,
    k: usize,
    region: MissingRegion,
    cube: Coords,
) -> Vec<GradientPlane> {
    let grid = volume.grid();
    let mut selector = GradientSelector::new(volume, gradients, 0.0, k)
        .unwrap()
        .with_missing_region(region);
    let mut out = Vec::new();
    selector.select(grid.cube_index(cube[0], cube[1], cube[2]), &mut out);
    out
}

fn vertex_set(grid: &Grid, planes: &[GradientPlane]) -> BTreeSet<Coords> {
    planes
        .iter()
        .map(|p| grid.vertex_coords(p.vertex))
        .collect()
}

fn active_cubes(volume: &Volume) -> Vec<Coords> {
    let grid = volume.grid();
    let cd = grid.cube_dims();
    let mut out = Vec::new();
    for k in 0..cd[2] {
        for j in 0..cd[1] {
            for i in 0..cd[0] {
                let signs: BTreeSet<bool> = (0..8)
                    .map(|c| {
                        let o = corner_offset(c);
                        volume.value(i + o[0], j + o[1], k + o[2]) >= 0.0
                    })
                    .collect();
                if signs.len() == 2 {
                    out.push([i, j, k]);
                }
            }
        }
    }
    out
}

/// Section 9 read literally, by the slowest means: the subgrid is the k x k
/// x k cubes centred on `cube` (section 4), clipped to the grid; G' is found
/// by relaxing until nothing changes; every subgrid vertex is tested, in id
/// order.
fn brute_force(
    volume: &Volume,
    gradients: &Gradients,
    k: usize,
    region: MissingRegion,
    cube: Coords,
) -> Vec<GradientPlane> {
    let grid = volume.grid();
    let d = grid.dims();
    let r = (k - 1) / 2;
    let lo: Coords = std::array::from_fn(|a| cube[a].saturating_sub(r));
    let hi: Coords = std::array::from_fn(|a| (cube[a] + 1 + r).min(d[a] - 1));
    let in_sub = |p: [i64; 3]| (0..3).all(|a| p[a] >= lo[a] as i64 && p[a] <= hi[a] as i64);
    let id = |p: [i64; 3]| grid.vertex_index(p[0] as usize, p[1] as usize, p[2] as usize);
    let neighbours = |p: [i64; 3]| {
        let mut n = [None; 6];
        for a in 0..3 {
            for (t, s) in [-1, 1].into_iter().enumerate() {
                let mut q = p;
                q[a] += s;
                if in_sub(q) {
                    n[2 * a + t] = Some(q);
                }
            }
        }
        n.into_iter().flatten()
    };
    let positive = |p: [i64; 3]| volume.values()[id(p)] >= 0.0;
    let ends_active_edge = |p: [i64; 3]| neighbours(p).any(|q| positive(q) != positive(p));
    let corner = |p: [i64; 3]| (0..3).all(|a| p[a] == cube[a] as i64 || p[a] == cube[a] as i64 + 1);
    let in_q = |p: [i64; 3]| {
        gradients.get(id(p)).is_none() && (region == MissingRegion::All || ends_active_edge(p))
    };
    let mut all = Vec::new();
    for z in lo[2]..=hi[2] {
        for y in lo[1]..=hi[1] {
            for x in lo[0]..=hi[0] {
                all.push([x as i64, y as i64, z as i64]);
            }
        }
    }
    let mut component = vec![false; grid.num_vertices()];
    for &p in &all {
        component[id(p)] = corner(p);
    }
    loop {
        let grown: Vec<[i64; 3]> = all
            .iter()
            .copied()
            .filter(|&p| !component[id(p)] && in_q(p) && neighbours(p).any(|q| component[id(q)]))
            .collect();
        if grown.is_empty() {
            break;
        }
        for p in grown {
            component[id(p)] = true;
        }
    }
    let centre = cube.map(|c| c as f64 + 0.5);
    all.iter()
        .copied()
        .filter(|&p| corner(p) || (!component[id(p)] && neighbours(p).any(|q| component[id(q)])))
        .filter(|&p| ends_active_edge(p))
        .filter_map(|p| plane_at(grid, volume, gradients, 0.0, id(p)))
        .filter(|plane| plane.meets_box(centre, PLANE_BOX_HALF_WIDTH))
        .collect()
}

/// The k = 3 selection as it was before k > 3: endpoints of the active
/// edges of the cube and its six facet neighbours, with a gradient, whose
/// plane meets the 2 x 2 x 2 box.
fn old_k3(
    volume: &Volume,
    gradients: &Gradients,
    isovalue: f64,
    cube: Coords,
) -> Vec<GradientPlane> {
    let grid = volume.grid();
    let cd = grid.cube_dims();
    let mut cubes = vec![cube];
    for axis in 0..3 {
        if cube[axis] > 0 {
            let mut n = cube;
            n[axis] -= 1;
            cubes.push(n);
        }
        if cube[axis] + 1 < cd[axis] {
            let mut n = cube;
            n[axis] += 1;
            cubes.push(n);
        }
    }
    let mut candidates = Vec::new();
    for c in cubes {
        let v = |corner: usize| {
            let o = corner_offset(corner);
            grid.vertex_index(c[0] + o[0], c[1] + o[1], c[2] + o[2])
        };
        for e in 0..12 {
            let (a, b) = edge_corners(e);
            let (a, b) = (v(a), v(b));
            let pa = f64::from(volume.values()[a]) >= isovalue;
            let pb = f64::from(volume.values()[b]) >= isovalue;
            if pa != pb {
                candidates.push(a);
                candidates.push(b);
            }
        }
    }
    candidates.sort_unstable();
    candidates.dedup();
    let centre = cube.map(|c| c as f64 + 0.5);
    candidates
        .into_iter()
        .filter_map(|v| plane_at(grid, volume, gradients, isovalue, v))
        .filter(|p| p.meets_box(centre, PLANE_BOX_HALF_WIDTH))
        .collect()
}

fn assert_sorted_unique(planes: &[GradientPlane]) {
    assert!(
        planes.windows(2).all(|w| w[0].vertex < w[1].vertex),
        "planes sorted by vertex id, one per vertex"
    );
}

/// The vertices of the cube and its six facet neighbours, clipped to the grid.
fn facet_neighbourhood(grid: &Grid, c: Coords) -> BTreeSet<Coords> {
    let d = grid.dims();
    let mut out = BTreeSet::new();
    for corner in 0..8 {
        let o = corner_offset(corner);
        let p = [c[0] + o[0], c[1] + o[1], c[2] + o[2]];
        out.insert(p);
        for a in 0..3 {
            let mut q = p;
            if o[a] == 0 && p[a] > 0 {
                q[a] -= 1;
                out.insert(q);
            } else if o[a] == 1 && p[a] + 1 < d[a] {
                q[a] += 1;
                out.insert(q);
            }
        }
    }
    out
}

#[test]
fn only_odd_sizes_three_to_nine_are_accepted() {
    let (volume, gradients) = sample(unit_grid(4), x_plane(1.5), |_| false);
    for k in SUPPORTED_NEIGHBOURHOODS {
        let s = GradientSelector::new(&volume, &gradients, 0.0, k).unwrap();
        assert_eq!(s.neighbourhood(), k);
    }
    assert_eq!(SUPPORTED_NEIGHBOURHOODS, [3, 5, 7, 9]);
    for k in [0, 1, 2, 4, 6, 8, 10, 11, 13, 100] {
        let e = GradientSelector::new(&volume, &gradients, 0.0, k).unwrap_err();
        assert_eq!(e, Error::UnsupportedNeighbourhood { k });
        let message = e.to_string();
        assert!(message.contains(&format!("k = {k} ")), "{message}");
        assert!(message.contains("3, 5, 7 or 9"), "{message}");
    }
}

/// The x-plane through cube (2, 2, 2) on a 6^3 grid: the 24 vertices at x = 2
/// and x = 3 of the cube and its facet neighbours, in vertex-id order.
#[test]
fn k3_fixed_example() {
    let (volume, gradients) = sample(unit_grid(6), x_plane(2.3), |_| false);
    let planes = select(&volume, &gradients, 3, MissingRegion::All, [2, 2, 2]);
    let got: Vec<Coords> = planes
        .iter()
        .map(|p| volume.grid().vertex_coords(p.vertex))
        .collect();
    #[rustfmt::skip]
    let expected: Vec<Coords> = vec![
        [2, 2, 1], [3, 2, 1], [2, 3, 1], [3, 3, 1],
        [2, 1, 2], [3, 1, 2], [2, 2, 2], [3, 2, 2], [2, 3, 2], [3, 3, 2], [2, 4, 2], [3, 4, 2],
        [2, 1, 3], [3, 1, 3], [2, 2, 3], [3, 2, 3], [2, 3, 3], [3, 3, 3], [2, 4, 3], [3, 4, 3],
        [2, 2, 4], [3, 2, 4], [2, 3, 4], [3, 3, 4],
    ];
    assert_eq!(got.len(), 24);
    assert_eq!(got, expected);
    for p in &planes {
        assert_eq!(p.gradient, [1.0, 0.0, 0.0]);
        assert_eq!(p.offset, f64::from(volume.values()[p.vertex]));
    }
}

/// k = 3 is the old algorithm, plane for plane, on curved and sharp fields
/// with and without missing gradients and on an anisotropic grid.
#[test]
fn k3_matches_the_old_algorithm() {
    let grids = [
        unit_grid(10),
        Grid::new([9, 10, 11], [1.0, 0.7, 1.3], [-0.5, 0.25, 1.0]).unwrap(),
    ];
    for grid in grids {
        let (lo, hi) = grid.bounds();
        let c = std::array::from_fn(|a| 0.5 * (lo[a] + hi[a]) + 0.1);
        let r = 0.3 * (hi[0] - lo[0]);
        let fields: [Field; 2] = [Box::new(sphere(c, r)), Box::new(cube_field(c, r))];
        for f in &fields {
            for seed in [None, Some(1), Some(2)] {
                let (volume, gradients) =
                    sample(grid, f, |p| seed.is_some_and(|s| scattered(s, 30)(p)));
                // From the scalars, and from the active-cube scan's
                // configuration bytes (the path extraction takes).
                let scan = CubeScan::new(&volume, 0.0);
                let mut selector = GradientSelector::new(&volume, &gradients, 0.0, 3).unwrap();
                let mut scanned = GradientSelector::new(&volume, &gradients, 0.0, 3)
                    .unwrap()
                    .with_scan(&scan);
                let (mut out, mut from_scan) = (Vec::new(), Vec::new());
                let cubes = active_cubes(&volume);
                assert!(!cubes.is_empty());
                for c in cubes {
                    let cube = grid.cube_index(c[0], c[1], c[2]);
                    selector.select(cube, &mut out);
                    assert_eq!(out, old_k3(&volume, &gradients, 0.0, c), "cube {c:?}");
                    scanned.select(cube, &mut from_scan);
                    assert_eq!(from_scan, out, "cube {c:?}");
                }
            }
        }
    }
}

/// The selector against the brute force on every active cube, one selector
/// reused across cubes (its scratch buffers must not leak between cubes),
/// for both fill rules, including cubes whose subgrid is clipped by the grid.
#[test]
fn large_neighbourhoods_match_brute_force() {
    let grid = Grid::new([11, 10, 12], [1.0, 1.0, 1.0], [0.0; 3]).unwrap();
    let fields: [Field; 3] = [
        Box::new(sphere([5.2, 4.6, 5.9], 3.7)),
        Box::new(cube_field([5.1, 4.3, 5.6], 3.2)),
        // Centred near a grid corner: cubes on the grid's faces, subgrids
        // clipped on up to three sides.
        Box::new(sphere([0.3, 0.2, 0.6], 4.1)),
    ];
    let masks: [Box<dyn Fn(Coords) -> bool>; 4] = [
        Box::new(|_| false),
        Box::new(scattered(7, 15)),
        Box::new(scattered(8, 45)),
        // A tube around a line through the grid, as reliable gradients leave
        // around a sharp edge.
        Box::new(|p: Coords| {
            let dy = p[1] as f64 - 4.3;
            let dz = p[2] as f64 - 2.6;
            dy * dy + dz * dz <= 2.3
        }),
    ];
    let mut checked = 0;
    let mut selected = 0;
    for f in &fields {
        for mask in &masks {
            let (volume, gradients) = sample(grid, f, mask);
            for k in [5, 7, 9] {
                for region in [MissingRegion::All, MissingRegion::NearSurface] {
                    let mut selector = GradientSelector::new(&volume, &gradients, 0.0, k)
                        .unwrap()
                        .with_missing_region(region);
                    let mut out = Vec::new();
                    for c in active_cubes(&volume) {
                        selector.select(grid.cube_index(c[0], c[1], c[2]), &mut out);
                        assert_sorted_unique(&out);
                        let expected = brute_force(&volume, &gradients, k, region, c);
                        assert_eq!(out, expected, "k {k}, {region:?}, cube {c:?}");
                        checked += 1;
                        selected += out.len();
                    }
                }
            }
        }
    }
    assert!(checked > 1000, "{checked} cubes");
    assert!(
        selected > 3 * checked,
        "{selected} planes over {checked} cubes"
    );
}

/// With every gradient present the third test leaves only the cube and its
/// six facet neighbours, whatever k: a vertex two steps from the cube with a
/// gradient, on an active edge and with a plane through the box is not taken.
#[test]
fn all_gradients_present_keep_the_facet_neighbourhood() {
    let (volume, gradients) = sample(unit_grid(12), x_plane(5.3), |_| false);
    let grid = volume.grid();
    let k3 = select(&volume, &gradients, 3, MissingRegion::All, [5, 5, 5]);
    assert_eq!(k3.len(), 24);
    for k in [5, 7, 9] {
        let planes = select(&volume, &gradients, k, MissingRegion::All, [5, 5, 5]);
        // The plane x = 5.3 gives no active edge leading away from the cube,
        // so k > 3 takes exactly k = 3's vertices.
        assert_eq!(planes, k3, "k {k}");
        let far = grid.vertex_index(5, 3, 5);
        assert!(planes.iter().all(|p| p.vertex != far));
    }

    // On a curved surface k > 3 may add facet-neighbour vertices through
    // their outward subgrid edges, but never a vertex outside that set.
    let (volume, gradients) = sample(unit_grid(12), sphere([5.6, 5.4, 6.1], 3.4), |_| false);
    let grid = volume.grid();
    for c in active_cubes(&volume) {
        let allowed = facet_neighbourhood(grid, c);
        let k3 = vertex_set(grid, &select(&volume, &gradients, 3, MissingRegion::All, c));
        for k in [5, 9] {
            let got = vertex_set(grid, &select(&volume, &gradients, k, MissingRegion::All, c));
            assert!(got.is_subset(&allowed), "k {k}, cube {c:?}");
            assert!(k3.is_subset(&got), "k {k}, cube {c:?}");
        }
    }
}

/// A slab y = 8 without gradients touches cube (6, 6, 6) at its top corners.
/// With k = 7 (vertices 3..=10 on each axis) the fill covers the slab, its
/// boundary vertices y = 7 and y = 9 become selectable on the surface
/// (x = 6 and 7), and the vertices beyond, y = 10, do not.
#[test]
fn missing_region_next_to_the_cube_opens_its_boundary() {
    let (volume, gradients) = sample(unit_grid(14), x_plane(6.3), |p| p[1] == 8);
    let grid = volume.grid();
    let cube = [6, 6, 6];
    let planes = select(&volume, &gradients, 7, MissingRegion::All, cube);
    assert_sorted_unique(&planes);
    let got = vertex_set(grid, &planes);

    let mut expected: BTreeSet<Coords> = facet_neighbourhood(grid, cube)
        .into_iter()
        .filter(|p| p[1] != 8)
        .collect();
    for z in 3..=10 {
        for x in 3..=10 {
            expected.insert([x, 7, z]);
            expected.insert([x, 9, z]);
        }
    }
    expected.retain(|p| p[0] == 6 || p[0] == 7);
    assert_eq!(got, expected);
    for z in 3..=10 {
        assert!(got.contains(&[6, 9, z]) && got.contains(&[7, 9, z]));
        assert!(!got.contains(&[6, 10, z]) && !got.contains(&[7, 10, z]));
    }
    // k = 3 knows nothing beyond the facet neighbours.
    let k3 = vertex_set(
        grid,
        &select(&volume, &gradients, 3, MissingRegion::All, cube),
    );
    assert!(k3.iter().all(|p| p[1] <= 7));
    assert_eq!(
        planes,
        brute_force(&volume, &gradients, 7, MissingRegion::All, cube)
    );
}

/// The same slab one vertex further out (y = 9) is separated from the
/// cube's corners by vertices with gradients: nothing changes.
#[test]
fn missing_region_not_touching_the_cube_has_no_effect() {
    let (full, full_gradients) = sample(unit_grid(14), x_plane(6.3), |_| false);
    let cube = [6, 6, 6];
    for region in [MissingRegion::All, MissingRegion::NearSurface] {
        for (k, mask) in [(5, 9), (7, 9), (7, 10), (9, 10), (9, 3)] {
            let (volume, gradients) = sample(unit_grid(14), x_plane(6.3), |p| {
                p[1] == mask || p[2] == mask
            });
            assert_eq!(
                select(&volume, &gradients, k, region, cube),
                select(&full, &full_gradients, k, region, cube),
                "k {k}, slabs at {mask}"
            );
        }
    }
}

/// The paper's motivation (section 9): when the cube and all its grid
/// neighbours lack gradients, k = 3 has nothing, k > 3 reaches the first
/// vertices with gradients around the gap.
#[test]
fn cube_without_gradients_reaches_past_the_gap() {
    let near = |p: Coords| (0..3).all(|a| (5..=8).contains(&p[a]));
    let (volume, gradients) = sample(unit_grid(14), x_plane(6.3), near);
    let grid = volume.grid();
    let cube = [6, 6, 6];
    assert!(select(&volume, &gradients, 3, MissingRegion::All, cube).is_empty());
    for k in [5, 7, 9] {
        let got = vertex_set(
            grid,
            &select(&volume, &gradients, k, MissingRegion::All, cube),
        );
        // The boundary of the missing 4 x 4 x 4 block, on the surface.
        let mut expected = BTreeSet::new();
        for x in [6, 7] {
            for a in 5..=8 {
                for q in [[x, 4, a], [x, 9, a], [x, a, 4], [x, a, 9]] {
                    expected.insert(q);
                }
            }
        }
        assert_eq!(got, expected, "k {k}");
    }
}

/// The notes' variant fills only through missing vertices on active edges:
/// a missing region that reaches the cube only through vertices away from
/// the surface opens nothing, while the paper's Q passes through it.
#[test]
fn near_surface_fill_stops_at_missing_vertices_off_the_surface() {
    // The surface x = 6.3 has its active edges from x = 6 to x = 7. Missing:
    // a column at x = 5 (off the surface) from the vertex next to corner
    // (6, 6, 6) down to y = 3, and the surface vertex (6, 3, 6) beside its end.
    let missing = |p: Coords| (p[0] == 5 && p[2] == 6 && (3..=6).contains(&p[1])) || p == [6, 3, 6];
    let (volume, gradients) = sample(unit_grid(14), x_plane(6.3), missing);
    let grid = volume.grid();
    let cube = [6, 6, 6];
    // k = 9: the subgrid's vertices run from 2 to 11 on every axis.
    let paper = vertex_set(
        grid,
        &select(&volume, &gradients, 9, MissingRegion::All, cube),
    );
    let notes = vertex_set(
        grid,
        &select(&volume, &gradients, 9, MissingRegion::NearSurface, cube),
    );
    // The paper's G' holds the column and (6, 3, 6), so their surface
    // neighbours are on its boundary.
    for p in [[6, 4, 6], [6, 2, 6], [7, 3, 6], [6, 3, 5], [6, 3, 7]] {
        assert!(paper.contains(&p), "{p:?}");
        assert!(!notes.contains(&p), "{p:?}");
    }
    assert!(!paper.contains(&[6, 3, 6]), "no gradient, no plane");
    let (full, full_gradients) = sample(unit_grid(14), x_plane(6.3), |_| false);
    let unaffected = vertex_set(
        grid,
        &select(&full, &full_gradients, 9, MissingRegion::NearSurface, cube),
    );
    assert_eq!(notes, unaffected);
    for region in [MissingRegion::All, MissingRegion::NearSurface] {
        assert_eq!(
            select(&volume, &gradients, 9, region, cube),
            brute_force(&volume, &gradients, 9, region, cube)
        );
    }
}
