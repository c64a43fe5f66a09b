//! Where a SHREC mesh goes wrong, cube by cube: the worst triangles by angle
//! distance and the vertices of the sharp-edge graph with degree other than
//! 2, each with the state of the cubes that made its vertices.
//!
//! `cargo run --release -p shrec-eval --example diagnose -- FAMILY SEED [aniso] [method]`

use shrec::features::CubeState;
use shrec::{extract_traced, FeatureKind, Mesh, NoProgress, Params};
use shrec_eval::families::{generate, Family, DEFAULT_IDEAL_RESOLUTION};
use shrec_eval::metrics::{angle_distance, dihedral_deg};
use std::collections::HashMap;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let family: Family = args
        .get(1)
        .map(|s| s.parse().expect("family"))
        .unwrap_or(Family::TwoCubes);
    let seed: u64 = args.get(2).map(|s| s.parse().expect("seed")).unwrap_or(1);
    let aniso = args.iter().any(|a| a == "aniso");
    let method = args
        .iter()
        .skip(3)
        .find_map(|a| a.parse().ok())
        .unwrap_or_default();
    let spacing = if aniso { [1.0, 1.0, 2.5] } else { [1.0; 3] };
    let g = generate(family, seed, spacing).expect("generate");
    let grid = *g.volume.grid();
    // params={"isovert":{"smooth_foot_reach":-1}} and the like, for experiments.
    let base: Params = args
        .iter()
        .find_map(|a| a.strip_prefix("params="))
        .map(|j| serde_json::from_str(j).expect("params=JSON"))
        .unwrap_or_default();
    let params = Params {
        isovalue: g.isovalue,
        method,
        ..base
    };
    // grad=reliable or grad=central: gradients from the scalars (set k with
    // params={"isovert":{"neighbourhood":7}}).
    let computed = args
        .iter()
        .find_map(|a| a.strip_prefix("grad="))
        .map(|m| match m {
            "reliable" => shrec::gradient::reliable_gradients(&g.volume, &Default::default()),
            "central" => shrec::gradient::central_differences(&g.volume),
            other => panic!("grad={other}: expected reliable or central"),
        });
    // vgrad=X,Y,Z: the unit gradients at a grid vertex and its six axis
    // neighbours: exact, central, one-sided at kinks, and what the reliable
    // estimate kept (angles to the exact one in degrees).
    if let Some(at) = args.iter().find_map(|a| a.strip_prefix("vgrad=")) {
        let c: Vec<usize> = at
            .split(',')
            .map(|x| x.parse().expect("vgrad=X,Y,Z"))
            .collect();
        let central = shrec::gradient::central_differences(&g.volume);
        let one_sided = shrec::gradient::estimate::kink_free_differences(&g.volume);
        let reliable = shrec::gradient::reliable_gradients(&g.volume, &Default::default());
        let unit = |v: [f32; 3]| {
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if l > 0.0 {
                v.map(|x| x / l)
            } else {
                [0.0; 3]
            }
        };
        let ang = |a: [f32; 3], b: [f32; 3]| {
            let d = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]).clamp(-1.0, 1.0);
            f64::from(d).acos().to_degrees()
        };
        // The vertex itself, then -x, +x, -y, +y, -z, +z.
        for d in 0..7usize {
            let mut o = [0i64; 3];
            if d > 0 {
                o[(d - 1) / 2] = if d % 2 == 1 { -1 } else { 1 };
            }
            let q = [0, 1, 2].map(|a| (c[a] as i64 + o[a]) as usize);
            let v = grid.vertex_index(q[0], q[1], q[2]);
            let e = unit(g.gradients.get(v).unwrap_or([0.0; 3]));
            let ce = unit(central.get(v).unwrap_or([0.0; 3]));
            let os = unit(one_sided[v]);
            let r = reliable.get(v).map(unit);
            println!(
                "{q:?} value {:.3} exact ({:.2},{:.2},{:.2}) central {:.1} one-sided {:.1} reliable {}",
                g.volume.values()[v] - g.isovalue as f32,
                e[0],
                e[1],
                e[2],
                ang(ce, e),
                ang(os, e),
                r.map(|r| format!("{:.1}", ang(r, e))).unwrap_or("missing".into())
            );
        }
        return;
    }
    let gradients = computed.as_ref().unwrap_or(&g.gradients);
    let (ex, tr) =
        extract_traced(&g.volume, Some(gradients), &params, &mut NoProgress).expect("extract");
    println!("{:?}", ex.stats);
    let scan = shrec::scan::CubeScan::new(&g.volume, g.isovalue);
    let polys = shrec::dual::quads(&g.volume, &scan, &tr.dual);
    // components: the cubes of every isosurface component but the largest
    // (a tip finer than the grid makes one of its own).
    if args.iter().any(|a| a == "components") {
        let n = tr.dual.vertex_cube.len();
        let mut parent: Vec<usize> = (0..n).collect();
        fn find(p: &mut [usize], x: usize) -> usize {
            let mut r = x;
            while p[r] != r {
                r = p[r];
            }
            let mut y = x;
            while p[y] != r {
                let z = p[y];
                p[y] = r;
                y = z;
            }
            r
        }
        for q in &polys {
            for k in 1..4 {
                let (a, b) = (
                    find(&mut parent, q[0] as usize),
                    find(&mut parent, q[k] as usize),
                );
                if a != b {
                    parent[a] = b;
                }
            }
        }
        let mut comps: HashMap<usize, Vec<u32>> = HashMap::new();
        for v in 0..n {
            let r = find(&mut parent, v);
            comps.entry(r).or_default().push(v as u32);
        }
        let mut sizes: Vec<_> = comps.values().collect();
        sizes.sort_by_key(|c| c.len());
        for c in sizes.iter().take(sizes.len().saturating_sub(1)) {
            let cubes: Vec<[usize; 3]> = c
                .iter()
                .map(|&v| grid.cube_coords(scan.active[tr.dual.vertex_cube[v as usize] as usize]))
                .collect();
            println!("component of {} vertices: {:?}", c.len(), cubes);
        }
        println!("{} components", sizes.len());
    }
    let positions: Vec<[f32; 3]> = tr
        .unit_positions
        .iter()
        .map(|&p| {
            let w = grid.grid_to_world(p);
            [w[0] as f32, w[1] as f32, w[2] as f32]
        })
        .collect();
    let mesh = Mesh {
        positions,
        triangles: tr.triangles.clone(),
        feature_kind: None,
    };
    let ideal = g
        .instance
        .ideal_mesh(DEFAULT_IDEAL_RESOLUTION * spacing.iter().cloned().fold(9.0, f64::min));
    let (lo, hi) = grid.bounds();
    let side = (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max);
    let ad = angle_distance(&mesh, &ideal, 0.01 * side);
    println!(
        "angle distance {:.2} (pq {:.2} qp {:.2}), over 30: {}, over 90: {}",
        ad.oriented_deg, ad.directed_pq_deg, ad.directed_qp_deg, ad.over_30, ad.over_90
    );
    let group_size = {
        let mut m: HashMap<u32, usize> = HashMap::new();
        for &r in &tr.vertex_map {
            *m.entry(r).or_default() += 1;
        }
        m
    };
    let describe = |v: u32| -> String {
        let a = tr.dual.vertex_cube[v as usize] as usize;
        let c = grid.cube_coords(scan.active[a]);
        let st = match tr.selection.state[a] {
            CubeState::Selected => "SEL".to_string(),
            CubeState::Free => "free".to_string(),
            CubeState::Covered { by } => {
                format!("cov{:?}", grid.cube_coords(scan.active[by as usize]))
            }
        };
        let tgt = match tr.merge.vertex_target[v as usize] {
            Some(s) if s as usize != a => {
                format!(" ->{:?}", grid.cube_coords(scan.active[s as usize]))
            }
            _ => String::new(),
        };
        let iv = &tr.isov[a];
        let k = match iv.kind {
            FeatureKind::Corner => "0D",
            FeatureKind::Edge => "1D",
            FeatureKind::Smooth => "sm",
        };
        let p = tr.unit_positions[tr.vertex_map[v as usize] as usize];
        format!(
            "v{v} cube{c:?} {k} {st}{tgt} group {} pos ({:.2},{:.2},{:.2}) loc ({:.2},{:.2},{:.2}) off {:.2} n {}",
            group_size.get(&v).copied().unwrap_or(0),
            p[0],
            p[1],
            p[2],
            iv.location[0],
            iv.location[1],
            iv.location[2],
            // Field value minus the isovalue at the final position: about
            // the distance to the surface for these distance-like fields.
            g.instance.value_and_gradient(grid.grid_to_world(p)).0 - g.instance.isovalue(),
            {
                let n = g.instance.value_and_gradient(grid.grid_to_world(p)).1;
                let m = g.instance.value_and_gradient(grid.grid_to_world(iv.location)).1;
                format!(
                    "({:.2},{:.2},{:.2}) at loc ({:.2},{:.2},{:.2})",
                    n[0], n[1], n[2], m[0], m[1], m[2]
                )
            }
        )
    };
    // Why an unmerged vertex stays unmerged: the first failing merge test
    // for each selected cube near it.
    let merge_input = shrec::merge::MergeInput {
        grid: &grid,
        scan: &scan,
        dual: &tr.dual,
        isov: &tr.isov,
        selection: &tr.selection,
        vertex_positions: &tr.unmerged,
    };
    let explain = |v: u32| {
        for (c, why) in
            shrec::merge::explain_rejections(&merge_input, &params.merge, &tr.merge, v as usize)
        {
            println!(
                "     merge v{v} into {:?}: {}",
                grid.cube_coords(scan.active[c]),
                why.unwrap_or_else(|| "passes now".into())
            );
        }
    };
    if args.iter().any(|a| a == "gaps") {
        // For every edge-kind cube merged into a selected 1D cube: distance
        // (world units / finest spacing) from its location to the nearest
        // segment between the target and another selected cube within cube
        // distance 2 of the merged cube.
        let sp = grid.spacing();
        let fin = sp.iter().cloned().fold(f64::INFINITY, f64::min);
        let m = sp.map(|x| x / fin);
        let wl = |p: [f64; 3]| [p[0] * m[0], p[1] * m[1], p[2] * m[2]];
        let seg = |p: [f64; 3], a: [f64; 3], b: [f64; 3]| {
            let (p, a, b) = (wl(p), wl(a), wl(b));
            let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let q = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
            let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            let t = if dd > 0.0 {
                ((q[0] * d[0] + q[1] * d[1] + q[2] * d[2]) / dd).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let r = [q[0] - t * d[0], q[1] - t * d[1], q[2] - t * d[2]];
            (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
        };
        let cc = |a: usize| grid.cube_coords(scan.active[a]).map(|x| x as i64);
        let selected: Vec<usize> = (0..scan.active.len())
            .filter(|&a| tr.selection.state[a] == CubeState::Selected)
            .collect();
        let mut hist = [0usize; 8];
        for (v, t) in tr.merge.vertex_target.iter().enumerate() {
            let Some(c) = *t else { continue };
            let a = tr.dual.vertex_cube[v] as usize;
            let c = c as usize;
            if a == c
                || tr.isov[a].kind != FeatureKind::Edge
                || tr.isov[c].kind != FeatureKind::Edge
            {
                continue;
            }
            let p = tr.isov[a].location;
            let w = tr.isov[c].location;
            let pa = cc(a);
            let mut best = seg(p, w, w);
            for &s in &selected {
                if s == c {
                    continue;
                }
                let q = cc(s);
                if (0..3).all(|k| (q[k] - pa[k]).abs() <= 2) {
                    best = best.min(seg(p, w, tr.isov[s].location));
                }
            }
            hist[((best * 4.0) as usize).min(7)] += 1;
            if best > 0.75 {
                println!(
                    "gap v{v} d {best:.2}: {} -> {:?}",
                    describe(v as u32),
                    cc(c)
                );
            }
        }
        println!("gap histogram (quarter cubes): {hist:?}");
        return;
    }
    if let Some(at) = args.iter().find_map(|a| a.strip_prefix("at=")) {
        let c: Vec<i64> = at
            .split(',')
            .map(|x| x.parse().expect("at=X,Y,Z"))
            .collect();
        if args.iter().any(|x| x == "planes") {
            print_planes(
                &g.volume,
                gradients,
                &params,
                [c[0], c[1], c[2]].map(|x| x as usize),
            );
        }
        let r = 3i64;
        for (a, &cube) in scan.active.iter().enumerate() {
            let cc = grid.cube_coords(cube);
            if (0..3).all(|i| (cc[i] as i64 - c[i]).abs() <= r) {
                for v in tr.dual.vertices_of(a) {
                    println!("  near: {}", describe(v));
                    if args.iter().any(|x| x == "why") {
                        explain(v);
                    }
                }
            }
        }
        return;
    }
    if let Some(limit) = args.iter().find_map(|a| a.strip_prefix("thin=")) {
        let limit: f64 = limit.parse().expect("thin=DEGREES");
        for (t, tri) in tr.triangles.iter().enumerate() {
            let p = |v: u32| grid.grid_to_world(tr.unit_positions[v as usize]);
            let angle = shrec::dual::min_angle(p(tri[0]), p(tri[1]), p(tri[2])).to_degrees();
            if angle < limit {
                println!("thin triangle {t}: smallest angle {angle:.2} deg");
                for v in tri {
                    println!("   {}", describe(*v));
                }
            }
        }
        return;
    }
    let min_deg: f64 = args
        .iter()
        .find_map(|a| a.strip_prefix("min="))
        .map(|x| x.parse().expect("min=DEGREES"))
        .unwrap_or(10.0);
    let mut worst: Vec<(usize, f64)> = ad
        .per_triangle_deg
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, a)| a.is_finite() && *a > min_deg)
        .collect();
    worst.sort_by(|a, b| b.1.total_cmp(&a.1));
    println!("{} triangles over {min_deg} degrees", worst.len());
    for &(t, a) in worst.iter().take(12) {
        let tri = tr.triangles[t];
        println!("triangle {t}: {a:.1} deg");
        for v in tri {
            println!("   {}", describe(v));
        }
        for v in tri {
            if tr.merge.vertex_target[v as usize].is_none() {
                explain(v);
            }
        }
        for q in &polys {
            let m = q.map(|v| tr.vertex_map[v as usize]);
            if tri.iter().all(|t| m.contains(t)) {
                println!("   from quad:");
                for v in q {
                    println!("     {}", describe(*v));
                }
            }
        }
    }
    // Sharp-edge graph.
    let normal = |t: [u32; 3]| -> [f64; 3] {
        let p = |i: u32| tr.unit_positions[i as usize];
        let w = |q: [f64; 3]| grid.grid_to_world(q);
        let (a, b, c) = (w(p(t[0])), w(p(t[1])), w(p(t[2])));
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(1e-300);
        [n[0] / l, n[1] / l, n[2] / l]
    };
    let mut edges: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (ti, t) in tr.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.entry((a.min(b), a.max(b))).or_default().push(ti);
        }
    }
    // nonmanifold: every edge with other than two triangles, the triangles
    // and the quadrilaterals they came from.
    if args.iter().any(|a| a == "nonmanifold") {
        let mut sv: Vec<u32> = shrec::pockets::singular_vertices(&tr.triangles)
            .into_iter()
            .collect();
        sv.sort_unstable();
        for v in sv {
            println!("singular vertex {}", describe(v));
            for (t, tri) in tr.triangles.iter().enumerate() {
                if tri.contains(&v) {
                    println!("   triangle {t}: {tri:?}");
                    for x in tri {
                        if *x != v {
                            println!("     {}", describe(*x));
                        }
                    }
                }
            }
        }
        let mut bad: Vec<_> = edges.iter().filter(|(_, ts)| ts.len() != 2).collect();
        bad.sort_by_key(|(k, _)| **k);
        for (&(a, b), ts) in bad {
            println!("edge v{a}-v{b} in {} triangles", ts.len());
            println!("   {}", describe(a));
            println!("   {}", describe(b));
            for &t in ts {
                let tri = tr.triangles[t];
                println!("   triangle {t}: {tri:?}");
                for v in tri {
                    if v != a && v != b {
                        println!("     {}", describe(v));
                    }
                }
                for q in &polys {
                    let m = q.map(|v| tr.vertex_map[v as usize]);
                    if tri.iter().all(|t| m.contains(t)) {
                        println!("     from quad {q:?} -> {m:?}");
                    }
                }
            }
        }
        return;
    }
    if let Some(vs) = args.iter().find_map(|a| a.strip_prefix("star=")) {
        for v in vs.split(',').map(|x| x.parse::<u32>().expect("star=V")) {
            println!("star of {}", describe(v));
            let mut es: Vec<_> = edges
                .iter()
                .filter(|(&(a, b), _)| a == v || b == v)
                .collect();
            es.sort_by_key(|(k, _)| **k);
            for (&(a, b), ts) in es {
                let other = if a == v { b } else { a };
                let angle = if ts.len() == 2 {
                    dihedral_deg(normal(tr.triangles[ts[0]]), normal(tr.triangles[ts[1]]))
                } else {
                    f64::NAN
                };
                let opp: Vec<String> = ts
                    .iter()
                    .map(|&t| {
                        let x = tr.triangles[t]
                            .iter()
                            .copied()
                            .find(|&x| x != a && x != b)
                            .unwrap();
                        let n = normal(tr.triangles[t]);
                        format!(
                            "t{t} v{x} n({:.2},{:.2},{:.2}) err {:.1}",
                            n[0], n[1], n[2], ad.per_triangle_deg[t]
                        )
                    })
                    .collect();
                println!(
                    "  edge to v{other} dihedral {angle:.1}: {}",
                    opp.join(" | ")
                );
                println!("     {}", describe(other));
            }
        }
        return;
    }
    let mut degree: HashMap<u32, usize> = HashMap::new();
    for (&(a, b), ts) in &edges {
        let sharp = ts.len() != 2
            || dihedral_deg(normal(tr.triangles[ts[0]]), normal(tr.triangles[ts[1]])) < 140.0;
        if sharp {
            *degree.entry(a).or_default() += 1;
            *degree.entry(b).or_default() += 1;
        }
    }
    let mut odd: Vec<(u32, usize)> = degree.into_iter().filter(|&(_, d)| d != 2).collect();
    odd.sort();
    println!(
        "{} sharp-graph vertices with degree other than 2",
        odd.len()
    );
    for (v, d) in odd.iter().take(40) {
        println!("  deg {d}: {}", describe(*v));
        if *d == 1 || args.iter().any(|x| x == "edges") {
            for (&(a, b), ts) in &edges {
                if (a != *v && b != *v) || ts.len() != 2 {
                    continue;
                }
                let angle = dihedral_deg(normal(tr.triangles[ts[0]]), normal(tr.triangles[ts[1]]));
                if angle >= 140.0 {
                    continue;
                }
                let other = if a == *v { b } else { a };
                println!("     sharp edge to v{other} ({angle:.1} deg), across from:");
                for &t in ts {
                    for x in tr.triangles[t] {
                        if x != a && x != b {
                            println!("       {}", describe(x));
                        }
                    }
                }
            }
        }
    }
}

/// The selected gradient planes of one cube (section 9): grid vertex, unit
/// normal in world proportions and foot point, the nearest surface point.
fn print_planes(
    volume: &shrec::Volume,
    gradients: &shrec::Gradients,
    params: &Params,
    c: [usize; 3],
) {
    let grid = volume.grid();
    let Ok(mut selector) = shrec::gradient::GradientSelector::new(
        volume,
        gradients,
        params.isovalue,
        params.isovert.neighbourhood,
    ) else {
        return;
    };
    let mut planes = Vec::new();
    selector.select(grid.cube_index(c[0], c[1], c[2]), &mut planes);
    let s = grid.spacing();
    for p in &planes {
        let w: Vec<f64> = (0..3).map(|t| p.gradient[t] / s[t]).collect();
        let len = w.iter().map(|x| x * x).sum::<f64>().sqrt();
        let foot = p.foot();
        println!(
            "  plane at {:?} n ({:.2},{:.2},{:.2}) foot ({:.2},{:.2},{:.2}) value {:.3}",
            p.position,
            w[0] / len,
            w[1] / len,
            w[2] / len,
            foot[0],
            foot[1],
            foot[2],
            p.offset
        );
    }
}
