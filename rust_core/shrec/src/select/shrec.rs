//! SHREC's selection of 0D and 1D feature cubes (section 7, Figure 14). The
//! decisions on the points the paper leaves open are documented in
//! [`super`].

use super::config::{forms_avoided_configuration, near_corner_rule_rejects, AVOIDED_REACH};
use super::order::{Mod6Order, NUM_CLASSES};
use super::params::SelectParams;
use super::state::{centre_distance, cube_contains, Coords, Engine};
use super::triangle::{creates_large_angle_triangle, REGION_OVERLAP_REACH};
use crate::features::{IsoVertex, Selection};
use crate::grid::Grid;
use crate::mesh::FeatureKind;
use crate::scan::CubeScan;
use rayon::prelude::*;

/// Classes with fewer candidates than this are evaluated on the calling
/// thread (the result is the same either way). A decision takes about a
/// microsecond and handing a class to the pool tens of them: the Flange's
/// classes of about 85 candidates (18,357 edge cubes in 216 classes, eleven
/// sweeps) took longer on 2 threads than on 1 with a limit of 32.
pub(crate) const MIN_PARALLEL_CLASS: usize = 256;

/// Cube distance within which any rule reads the selection state, when
/// locations are closer than [`MAX_INDEPENDENT_NEVER_BEYOND`] to their cube
/// centre. Cubes of one mod-6 class are at least 6 apart, so for them this
/// reach makes the decisions independent.
const MAX_REACH: i64 = 5;

/// With `never_beyond` at most this, a location lies in a cube at distance
/// <= 4 from its own cube, so the covered-location test reads selections
/// within 5: inside [`MAX_REACH`]. Larger values fall back to processing
/// each class sequentially.
const MAX_INDEPENDENT_NEVER_BEYOND: f64 = 4.5;

/// Which 1D feature cubes a sweep may select, and under which rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Sweep {
    /// Only cubes in the corner region of a selected 0D feature cube; all
    /// configuration rules apply.
    NearCorners,
    /// Every 1D feature cube; all configuration rules apply.
    All,
    /// Every 1D feature cube; no configuration rules.
    Unrestricted,
}

/// One 0D feature cube's candidate: the cube to select for its location.
#[derive(Debug, Clone, Copy)]
struct CornerCandidate {
    /// L-infinity distance from the centre of the computing cube to its
    /// location: the pass key.
    distance: f64,
    /// Active index of the cube to select.
    target: usize,
    /// The computing cube's location (the 0D feature point).
    point: [f64; 3],
}

/// See [`crate::select::select_feature_cubes`]. With `min_parallel` set, the
/// mod-6 classes with at least that many candidates are decided in parallel
/// (`None`: every class sequentially, in cube-id order).
pub(crate) fn select(
    grid: &Grid,
    scan: &CubeScan,
    isov: &[IsoVertex],
    params: &SelectParams,
    min_parallel: Option<usize>,
) -> Selection {
    let mut e = Engine::new(grid, scan, isov);
    let cos_max = params.cos_max_angle();

    // 1. 0D feature cubes.
    let corners = corner_candidates(&e, params);
    for &limit in &params.distance_passes {
        for c in &corners {
            if c.distance <= limit && corner_acceptable(&e, c, params, cos_max) {
                e.select(c.target, true);
            }
        }
    }

    // 2. 1D feature cubes, bucketed by mod-6 class, each bucket in cube-id
    //    order (the active list is sorted).
    let order = Mod6Order::new();
    let mut classes: Vec<Vec<u32>> = vec![Vec::new(); NUM_CLASSES];
    let mut distance = vec![f64::INFINITY; isov.len()];
    for (a, v) in isov.iter().enumerate() {
        if v.kind != FeatureKind::Edge {
            continue;
        }
        let at = e.coords(a);
        let d = centre_distance(at, v.location);
        if d < params.never_beyond {
            distance[a] = d;
            classes[order.rank_of_cube(at.map(|x| x as usize))].push(a as u32);
        }
    }
    let min_parallel = min_parallel.filter(|_| params.never_beyond <= MAX_INDEPENDENT_NEVER_BEYOND);
    let sweep_ctx = SweepCtx {
        params,
        cos_max,
        distance: &distance,
        min_parallel,
    };
    for &limit in &params.distance_passes {
        sweep_ctx.run(&mut e, &classes, limit, Sweep::NearCorners);
    }
    for &limit in &params.distance_passes {
        sweep_ctx.run(&mut e, &classes, limit, Sweep::All);
    }
    if params.final_unrestricted_pass {
        sweep_ctx.run(&mut e, &classes, f64::INFINITY, Sweep::Unrestricted);
    }
    e.into_selection()
}

/// The candidates of the 0D feature cubes, sorted by (distance of the
/// location to its computing cube's centre, cube id).
fn corner_candidates(e: &Engine<'_>, params: &SelectParams) -> Vec<CornerCandidate> {
    let mut v: Vec<CornerCandidate> = e
        .isov
        .iter()
        .enumerate()
        .filter(|(_, iv)| iv.kind == FeatureKind::Corner)
        .filter_map(|(a, iv)| {
            let at = e.coords(a);
            let distance = centre_distance(at, iv.location);
            (distance < params.never_beyond).then(|| CornerCandidate {
                distance,
                target: corner_target(e, a, at, iv.location, distance),
                point: iv.location,
            })
        })
        .collect();
    // Active indices follow cube ids, so the tie-break is the cube id.
    v.sort_by(|x, y| x.distance.total_cmp(&y.distance));
    v
}

/// The cube section 7 selects for the 0D feature point `p` computed by
/// active cube `a` (at `at`, with centre distance `d`): `a` itself when its
/// closed cube contains `p`; otherwise the active cube containing `p`;
/// otherwise (p in an inactive cube or outside the grid) the active cube
/// whose centre is closest to `p` in the L-infinity metric, ties going to
/// the smallest cube id (`a` itself is always a candidate).
fn corner_target(e: &Engine<'_>, a: usize, at: Coords, p: [f64; 3], d: f64) -> usize {
    if cube_contains(at, p) {
        return a;
    }
    if let Some(t) = e.containing_cube(p).and_then(|q| e.active_at(q)) {
        return t;
    }
    let mut best = (d, e.scan.active[a], a);
    let base = p.map(|x| x.floor() as i64);
    for dz in -2..=2 {
        for dy in -2..=2 {
            for dx in -2..=2 {
                let q = [base[0] + dx, base[1] + dy, base[2] + dz];
                if let Some(t) = e.active_at(q) {
                    let cand = (centre_distance(q, p), e.cube_id(q), t);
                    if cand.0 < best.0 || (cand.0 == best.0 && cand.1 < best.1) {
                        best = cand;
                    }
                }
            }
        }
    }
    best.2
}

/// The rules for a 0D candidate: the target is free, neither the feature
/// point nor the target's own location lies in a covered cube, the target's
/// own location is within `never_beyond` of it, and the target's vertex makes
/// no large-angle triangle with selected cubes.
fn corner_acceptable(
    e: &Engine<'_>,
    c: &CornerCandidate,
    params: &SelectParams,
    cos_max: f64,
) -> bool {
    if !e.is_free(c.target) || e.location_in_covered(c.point) {
        return false;
    }
    let at = e.coords(c.target);
    let own = e.isov[c.target].location;
    // False for NaN distances too.
    let own_close = centre_distance(at, own) < params.never_beyond;
    if own != c.point && (!own_close || e.location_in_covered(own)) {
        return false;
    }
    !creates_large_angle_triangle(e, at, own, cos_max)
}

/// What every 1D sweep needs.
struct SweepCtx<'p> {
    params: &'p SelectParams,
    cos_max: f64,
    /// Per active cube: centre distance of the location of a 1D feature cube
    /// (infinite for other cubes).
    distance: &'p [f64],
    /// Classes with at least this many candidates are decided in parallel;
    /// `None`: sequential processing.
    min_parallel: Option<usize>,
}

impl SweepCtx<'_> {
    /// One pass of the mod-6 order over the 1D feature cubes with centre
    /// distance <= `limit`.
    fn run(&self, e: &mut Engine<'_>, classes: &[Vec<u32>], limit: f64, sweep: Sweep) {
        for class in classes {
            let cands: Vec<usize> = class
                .iter()
                .map(|&a| a as usize)
                .filter(|&a| self.distance[a] <= limit && e.is_free(a))
                .collect();
            if cands.is_empty() {
                continue;
            }
            let Some(min_parallel) = self.min_parallel else {
                for a in cands {
                    if self.acceptable(e, a, sweep) {
                        e.select(a, false);
                    }
                }
                continue;
            };
            // Decide every cube of the class against the state before the
            // class, then apply in cube-id order. Decisions of one class are
            // independent (see the module documentation of `select`), which
            // the re-check asserts in debug builds; it also keeps the
            // invariants whatever happens.
            let snapshot: &Engine<'_> = e;
            let decide = |&a: &usize| self.acceptable(snapshot, a, sweep);
            let accepted: Vec<bool> = if cands.len() >= min_parallel {
                cands.par_iter().map(decide).collect()
            } else {
                cands.iter().map(decide).collect()
            };
            for (&a, ok) in cands.iter().zip(accepted) {
                if ok {
                    let still = self.acceptable(e, a, sweep);
                    debug_assert!(still, "mod-6 class decisions were not independent");
                    if still {
                        e.select(a, false);
                    }
                }
            }
        }
    }

    /// The rules for a 1D candidate `a` in a sweep.
    fn acceptable(&self, e: &Engine<'_>, a: usize, sweep: Sweep) -> bool {
        if !e.is_free(a) {
            return false;
        }
        let loc = e.isov[a].location;
        if e.location_in_covered(loc) {
            return false;
        }
        let at = e.coords(a);
        if sweep == Sweep::NearCorners {
            let mut near = false;
            e.for_selected_near(at, self.params.corner_radius(), |p| near |= p.corner);
            if !near {
                return false;
            }
        }
        // The final pass drops every configuration restriction, the rule near
        // corners included: it exists to fill what the restrictions left
        // uncovered, and near corners the rule is what leaves cubes between
        // a corner and the first edge cube uncovered (TwoCubes: 5 -> 8 of 8
        // volumes without degree errors when it is dropped here).
        if sweep != Sweep::Unrestricted
            && near_corner_rule_rejects(e, at, self.params.corner_rule_radius())
        {
            return false;
        }
        if sweep != Sweep::Unrestricted
            && forms_avoided_configuration(e, at, a, self.params.long_chord_cos())
        {
            return false;
        }
        !creates_large_angle_triangle(e, at, loc, self.cos_max)
    }
}

// The reach of every rule stays within MAX_REACH < 6 (the mod-6 spacing).
const _: () = assert!(AVOIDED_REACH <= MAX_REACH && REGION_OVERLAP_REACH <= MAX_REACH);
const _: () = assert!(MAX_REACH < super::order::MODULUS as i64);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::features::CubeState;

    /// A deterministic pseudo-random generator (64-bit LCG).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> u64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            self.0 >> 33
        }
        fn unit(&mut self) -> f64 {
            self.next() as f64 / (1u64 << 31) as f64
        }
    }

    /// Active cubes in a spherical shell (plus a few random polylines through
    /// it), mostly 1D feature cubes with jittered locations, some 0D and
    /// smooth cubes. The shell makes the mod-6 classes large enough to be
    /// evaluated in parallel.
    fn random_input(seed: u64, n: usize) -> (Grid, CubeScan, Vec<IsoVertex>) {
        let grid = Grid::new([n + 1; 3], [1.0, 0.7, 1.3], [0.0; 3]).unwrap();
        let mut rng = Lcg(seed);
        let mut ids = std::collections::BTreeSet::new();
        let c = n as f64 / 2.0;
        for id in 0..grid.num_cubes() {
            let p = grid.cube_coords(id).map(|x| x as f64 + 0.5 - c);
            let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            if (r - 0.4 * n as f64).abs() < 1.2 {
                ids.insert(id);
            }
        }
        for _ in 0..12 {
            let mut p = [0; 3].map(|_| 2.0 + rng.unit() * (n as f64 - 4.0));
            let dir = [0; 3].map(|_| rng.unit() - 0.5);
            for _ in 0..(n * 2) {
                for t in 0..3 {
                    p[t] = (p[t] + dir[t] + 0.3 * (rng.unit() - 0.5)).clamp(0.0, n as f64 - 1.0);
                }
                let q = p.map(|x| x as usize);
                ids.insert(grid.cube_index(q[0], q[1], q[2]));
            }
        }
        let active: Vec<usize> = ids.into_iter().collect();
        let isov = active
            .iter()
            .map(|&id| {
                let c = grid.cube_coords(id).map(|x| x as f64 + 0.5);
                let r = rng.unit();
                let kind = if r < 0.05 {
                    FeatureKind::Corner
                } else if r < 0.85 {
                    FeatureKind::Edge
                } else {
                    FeatureKind::Smooth
                };
                let jitter = if rng.unit() < 0.5 { 0.4 } else { 1.3 };
                let location = c.map(|x| x + jitter * 2.0 * (rng.unit() - 0.5));
                IsoVertex {
                    location,
                    kind,
                    sharp_line: None,
                    centroid: c,
                    surface_point: c,
                    normal: None,
                }
            })
            .collect();
        let scan = CubeScan::from_parts(&grid, vec![0; grid.num_cubes()], active);
        (grid, scan, isov)
    }

    #[test]
    fn parallel_class_evaluation_equals_sequential_processing() {
        for seed in [1, 7, 42] {
            let (grid, scan, isov) = random_input(seed, 44);
            let p = SelectParams::default();
            let seq = select(&grid, &scan, &isov, &p, None);
            // Every class through the parallel path, whatever its size.
            let par = select(&grid, &scan, &isov, &p, Some(1));
            let default = select(&grid, &scan, &isov, &p, Some(MIN_PARALLEL_CLASS));
            assert!(seq.order.len() > 20, "too few selections to mean anything");
            assert_eq!(seq, par, "seed {seed}");
            assert_eq!(seq, default, "seed {seed}");
        }
    }

    #[test]
    fn selection_invariants_hold() {
        let (grid, scan, isov) = random_input(3, 40);
        let p = SelectParams::default();
        let s = select(&grid, &scan, &isov, &p, Some(MIN_PARALLEL_CLASS));
        let e = Engine::new(&grid, &scan, &isov);
        let sel: Vec<usize> = s.order.iter().map(|&a| a as usize).collect();
        for (i, &a) in sel.iter().enumerate() {
            assert_eq!(s.state[a], CubeState::Selected);
            for &b in &sel[i + 1..] {
                assert!(super::super::state::cube_distance(e.coords(a), e.coords(b)) >= 2);
            }
            assert!(centre_distance(e.coords(a), isov[a].location) < p.never_beyond);
        }
        for (a, st) in s.state.iter().enumerate() {
            match *st {
                CubeState::Covered { by } => {
                    assert_eq!(s.state[by as usize], CubeState::Selected);
                    let d = super::super::state::cube_distance(e.coords(a), e.coords(by as usize));
                    assert_eq!(d, 1);
                    // `by` is the first selected cube sharing a vertex.
                    let first = sel
                        .iter()
                        .find(|&&b| {
                            super::super::state::cube_distance(e.coords(a), e.coords(b)) == 1
                        })
                        .unwrap();
                    assert_eq!(*first, by as usize);
                }
                CubeState::Free => {
                    assert!(sel.iter().all(|&b| {
                        super::super::state::cube_distance(e.coords(a), e.coords(b)) > 1
                    }));
                }
                CubeState::Selected => assert!(sel.contains(&a)),
            }
        }
    }
}
