//! Merging in slabs of cube layers, side by side.
//!
//! The passes of section 8 visit the selected cubes one after the other, and
//! each merge can change what the next test sees, so they cannot simply be
//! spread over threads. But what a step for a selected cube reads lies
//! within a few cubes of it (the SHREC paper, section 7: the algorithm is
//! local). So the grid is cut into slabs of cube layers across its longest
//! axis; each slab runs every pass with only its own selected cubes and
//! those of a halo of layers on either side taking turns
//! ([`Merger::new_in_layers`]), and keeps the map of the vertices of its own
//! layers. A selected cube missing beyond the halo changes what the slab's
//! passes decide near the halo's far edge, and such a change can travel a
//! few cubes per pass; the halo is there so that it dies out before it
//! reaches the slab's own layers.
//!
//! That it did is checked, not assumed: two neighbouring slabs both compute
//! the vertices of a band of layers around the cut between them, from
//! opposite sides, and must agree on every one of them. When a pair
//! disagrees, both run again with twice the halo; past the plan's largest
//! halo the whole grid is merged in one run. The slabs depend only on
//! the grid and the selection, never on the number of threads, so the map
//! is the same however many threads run.

use super::extended::SelectionLists;
use super::state::{Layers, Merger, Neighbourhoods};
use super::{MergeInput, MergeParams};
use crate::features::CubeState;
use rayon::prelude::*;

/// How the grid is cut into slabs.
#[derive(Debug, Clone, Copy)]
pub(super) struct Plan {
    /// Layers of halo on each side of a slab in the first attempt.
    pub halo: i64,
    /// Largest halo tried before merging the whole grid in one run.
    pub max_halo: i64,
    /// Fewest selected cubes a slab gets.
    pub selected_per_slab: usize,
    /// Fewest layers a slab owns, in halos.
    pub min_core_halos: i64,
    /// Most selected cubes the slabs' first halos may hold together, as a
    /// share of all selected cubes.
    pub max_halo_share: f64,
}

/// The plan merging uses.
///
/// - Halo 6: a merge reads the map up to 5 cubes away
///   ([`super::state::DEPENDENCY_RADIUS`]), so a change at the far edge of
///   the halo needs at least two steps to reach the slab's own layers.
///   On the 26 volumes of the regression set with enough selected cubes
///   for slabs of 60 (and 2 halos of layers), a first halo of 4 (241
///   slabs) disagreed at some cut of every volume and 174 slabs grew to 8;
///   with 6 (166 slabs), 154 agreed at once and the other 12 at 12. The map
///   was the one-run map every time.
/// - At least 256 selected cubes per slab, and at most a quarter more in
///   the halos: a slab's setup (its tables, a few milliseconds) and the
///   halos stay small against the passes. The halos' share, not the slabs'
///   thickness, is what costs: a part's sharp edges crowd into a few dozen
///   layers (the Flange's 1871 selected cubes lie within 95 of its 199),
///   where 12 layers of halo hold as many selected cubes as 48 layers of
///   the grid as a whole. The share is that of all the halos, not of each
///   slab's: a slab that must run again (its cut disagreed) costs less
///   when there are more of them. The Cranium scan (6410 selected cubes in
///   255 layers) gets 3 slabs, all agreeing at a halo of 6, where a limit
///   per slab left 2 whose cut disagreed, so both ran again with 12
///   (merging 2.2 s against 3.2 s, 2 threads).
pub(super) const PLAN: Plan = Plan {
    halo: 6,
    max_halo: 48,
    selected_per_slab: 256,
    min_core_halos: 2,
    max_halo_share: 0.25,
};

/// What the slabs did, for tests.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Report {
    /// The axis the slabs are cut across.
    pub axis: usize,
    /// The first layer of each slab but the first.
    pub cuts: Vec<i64>,
    /// The halo each slab ended with.
    pub halos: Vec<i64>,
}

/// The cut planes (cube layers starting a slab) for the selected cubes in
/// layers `selected` (sorted, across the cut axis) of a grid of `layers`
/// cube layers: the most slabs, each with at least `plan.selected_per_slab`
/// selected cubes and `plan.min_core_halos` halos of layers, that hold about
/// the same number of selected cubes and whose first halos together hold at
/// most `plan.max_halo_share` of them all. Empty when one run is better.
fn cuts(selected: &[i64], layers: i64, plan: &Plan) -> Vec<i64> {
    let min_core = plan.min_core_halos * plan.halo;
    let below = |l: i64| selected.partition_point(|&z| z < l) as f64;
    // The layer within a halo of `l` with the fewest selected cubes within a
    // halo of it (the nearest to `l` among equals): the slabs on either side
    // of a cut there hold fewer selected cubes twice, and fewer merges near
    // the cut can differ between them.
    let sparse_near = |l: i64| {
        (l - plan.halo..=l + plan.halo)
            .filter(|&m| m > 0 && m < layers)
            .min_by_key(|&m| {
                let near = selected.partition_point(|&z| z < m + plan.halo)
                    - selected.partition_point(|&z| z < m - plan.halo);
                (near, (m - l).abs(), m)
            })
            .unwrap_or(l)
    };
    let most =
        (selected.len() / plan.selected_per_slab.max(1)).min((layers / min_core.max(1)) as usize);
    for slabs in (2..=most).rev() {
        let cuts: Vec<i64> = (1..slabs)
            .map(|k| sparse_near(selected[k * selected.len() / slabs]))
            .collect();
        let bounds: Vec<i64> = std::iter::once(0)
            .chain(cuts.iter().copied())
            .chain(std::iter::once(layers))
            .collect();
        let thick = bounds.windows(2).all(|b| b[1] - b[0] >= min_core);
        let halos: f64 = bounds
            .windows(2)
            .map(|b| below(b[0]) - below(b[0] - plan.halo) + below(b[1] + plan.halo) - below(b[1]))
            .sum();
        let fits = thick && halos <= plan.max_halo_share * selected.len() as f64;
        if fits {
            return cuts;
        }
    }
    Vec::new()
}

/// Section 8's merging of the whole grid in slabs side by side (see the
/// module documentation): the map per dual vertex, or `None` when the grid
/// is better (or, past the largest halo, only) merged in one run.
pub(super) fn merge_in_slabs(
    input: &MergeInput,
    params: &MergeParams,
    plan: &Plan,
) -> Option<(Vec<Option<u32>>, Report)> {
    let grid = input.grid;
    // Across the axis with the most cube layers, z before y before x among
    // equals: a CT stack of a few dozen slices of 512^2 is cut across y.
    let dims = grid.cube_dims();
    let axis = (0..3).max_by_key(|&t| dims[t]).unwrap_or(2);
    let layers = dims[axis] as i64;
    let layer_of = |a: usize| grid.cube_coords(input.scan.active[a])[axis] as i64;
    let mut selected: Vec<i64> = (0..input.scan.active.len())
        .filter(|&a| input.selection.state[a] == CubeState::Selected)
        .map(layer_of)
        .collect();
    selected.sort_unstable();
    let cuts = cuts(&selected, layers, plan);
    if cuts.is_empty() {
        return None;
    }
    // The dual vertices by layer (a counting sort, stable in id order): a
    // run of layers is a run of this list, so each slab keeps the map of
    // its own layers and halo only, not of the whole grid.
    let mut layer_start = vec![0usize; layers as usize + 1];
    for &a in &input.dual.vertex_cube {
        layer_start[layer_of(a as usize) as usize + 1] += 1;
    }
    for l in 0..layers as usize {
        layer_start[l + 1] += layer_start[l];
    }
    let mut by_layer = vec![0u32; input.dual.vertex_cube.len()];
    let mut next = layer_start.clone();
    for (v, &a) in input.dual.vertex_cube.iter().enumerate() {
        let l = layer_of(a as usize) as usize;
        by_layer[next[l]] = v as u32;
        next[l] += 1;
    }
    // Position in `by_layer` where layer `l` starts (clamped to the grid).
    let at = |l: i64| layer_start[l.clamp(0, layers) as usize];
    // Slab k owns layers [bounds[k], bounds[k + 1]).
    let bounds: Vec<i64> = std::iter::once(0)
        .chain(cuts.iter().copied())
        .chain(std::iter::once(layers))
        .collect();
    let slabs = bounds.len() - 1;
    // A slab's map: the targets of by_layer[at(first)..at(end)], its own
    // layers and halo.
    struct SlabMap {
        first: i64,
        targets: Vec<Option<u32>>,
    }
    // One table of neighbourhoods around every selected cube of the grid,
    // shared by the slabs, whose own selected cubes lie among them.
    let hood = Neighbourhoods::around(
        input,
        (0..input.scan.active.len() as u32)
            .filter(|&a| input.selection.state[a as usize] == CubeState::Selected),
    );
    let lists = SelectionLists::new(input.selection, params.near_line_reach);
    let run = |k: usize, halo: i64| {
        let layers = Layers {
            axis,
            first: bounds[k] - halo,
            end: bounds[k + 1] + halo,
        };
        let mut m = Merger::new_in_layers(*input, params, Some(layers), Some(&hood));
        m.lists = Some(&lists);
        m.run(params);
        let target = m.into_target();
        SlabMap {
            first: layers.first,
            targets: by_layer[at(layers.first)..at(layers.end)]
                .iter()
                .map(|&v| target[v as usize])
                .collect(),
        }
    };
    // The targets of slab map `m` for layers first..end (inside its range).
    let part = |m: &'_ SlabMap, first: i64, end: i64| -> std::ops::Range<usize> {
        at(first) - at(m.first)..at(end) - at(m.first)
    };
    let mut halos = vec![plan.halo; slabs];
    let mut maps: Vec<SlabMap> = (0..slabs)
        .into_par_iter()
        .map(|k| run(k, halos[k]))
        .collect();
    loop {
        // Cut k lies between slabs k and k + 1: both must give every vertex
        // of the band around it the same target.
        let mut again = vec![false; slabs];
        for (k, &cut) in cuts.iter().enumerate() {
            let band = (halos[k].min(halos[k + 1]) / 2).max(1);
            let (below, above) = (&maps[k], &maps[k + 1]);
            let (lo, hi) = (cut - band, cut + band);
            if below.targets[part(below, lo, hi)] != above.targets[part(above, lo, hi)] {
                again[k] = true;
                again[k + 1] = true;
            }
        }
        if !again.contains(&true) {
            break;
        }
        let again: Vec<usize> = (0..slabs).filter(|&k| again[k]).collect();
        for &k in &again {
            halos[k] *= 2;
            if halos[k] > plan.max_halo {
                return None;
            }
        }
        let fresh: Vec<SlabMap> = again.par_iter().map(|&k| run(k, halos[k])).collect();
        for (k, map) in again.into_iter().zip(fresh) {
            maps[k] = map;
        }
    }
    let mut target = vec![None; by_layer.len()];
    for (k, m) in maps.iter().enumerate() {
        let own = part(m, bounds[k], bounds[k + 1]);
        for (&v, &t) in by_layer[at(bounds[k])..at(bounds[k + 1])]
            .iter()
            .zip(&m.targets[own])
        {
            target[v as usize] = t;
        }
    }
    Some((target, Report { axis, cuts, halos }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuts_balance_selected_cubes_and_keep_halos_small() {
        let plan = Plan {
            halo: 4,
            max_halo: 32,
            selected_per_slab: 490,
            min_core_halos: 4,
            max_halo_share: 0.25,
        };
        // 2000 selected cubes spread evenly over 200 layers: four slabs, each
        // halo holding 8 layers' worth against 50 (or 4 against 50 at the
        // ends).
        let spread: Vec<i64> = (0..2000).map(|i| i / 10).collect();
        assert_eq!(cuts(&spread, 200, &plan), vec![50, 100, 150]);
        // A sparse layer within a halo of a quantile takes the cut: without
        // layers 103 to 105 the median falls in layer 98, and a cut at 102
        // has 5 layers of selected cubes within its halo instead of 8.
        let gap: Vec<i64> = spread
            .iter()
            .copied()
            .filter(|&z| !(103..=105).contains(&z))
            .collect();
        assert_eq!(gap[gap.len() / 2], 98);
        assert_eq!(cuts(&gap, 200, &plan)[1], 102);
        // Too few selected cubes for two slabs.
        assert!(cuts(&spread[..960], 200, &plan).is_empty());
        // Crowded into 40 layers: four slabs of 10 would put 8 layers of
        // halo around each middle one, and three 13 or 14: two slabs of 20.
        let crowded: Vec<i64> = (0..2048).map(|i| 80 + i * 40 / 2048).collect();
        assert_eq!(cuts(&crowded, 200, &plan), vec![100]);
        // Crowded into three layers: any cut puts the halo over all of them.
        let packed: Vec<i64> = (0..2048).map(|i| 100 + i * 3 / 2048).collect();
        assert!(cuts(&packed, 200, &plan).is_empty());
        // A grid too thin for two slabs of 16 layers.
        assert!(cuts(&spread, 31, &plan).is_empty());
    }
}
