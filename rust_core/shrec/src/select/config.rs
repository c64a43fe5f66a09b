//! Configurations of pairs of cubes and the rules of section 7 built on them.
//!
//! Two cubes are in configuration (a0, a1, a2) when their distance vector
//! (|x0 - x0'|, |x1 - x1'|, |x2 - x2'|) is a permutation of (a0, a1, a2). Here
//! a configuration is always written with its entries sorted in decreasing
//! order, so (3,2,0) stands for all six permutations.

use super::state::{cube_distance, Coords, Engine, Picked};
use crate::mesh::FeatureKind;

/// Configurations a 1D feature cube must not form with an already selected
/// cube unless a selected cube separates the two: (3,2,0), (3,2,1), (3,2,2)
/// (Figure 12) and (5,3,2) (which can force one of the others).
pub(crate) const AVOIDED_CONFIGURATIONS: [Coords; 4] = [[3, 2, 0], [3, 2, 1], [3, 2, 2], [5, 3, 2]];

/// Largest cube distance of an avoided configuration: the reach of the rule.
pub(crate) const AVOIDED_REACH: i64 = 5;

/// Configurations of a 1D feature cube with a selected 0D feature cube to
/// which the neighbourhood rule of section 7 applies.
pub(crate) const NEAR_CORNER_CONFIGURATIONS: [Coords; 3] = [[2, 0, 0], [2, 1, 0], [2, 1, 1]];

/// The configuration of cubes `a` and `b`: their distance vector sorted in
/// decreasing order.
pub(crate) fn configuration(a: Coords, b: Coords) -> Coords {
    let mut d = [0, 1, 2].map(|t| (a[t] - b[t]).abs());
    d.sort_unstable_by(|x, y| y.cmp(x));
    d
}

/// The paper's definition: `t` separates `a` from `b` when, along every axis,
/// `t`'s index lies in the closed interval between those of `a` and `b`,
/// and along at least one axis strictly inside it.
pub(crate) fn separates(t: Coords, a: Coords, b: Coords) -> bool {
    let mut strictly = false;
    for i in 0..3 {
        let (lo, hi) = if a[i] <= b[i] {
            (a[i], b[i])
        } else {
            (b[i], a[i])
        };
        if t[i] < lo || t[i] > hi {
            return false;
        }
        if lo < t[i] && t[i] < hi {
            strictly = true;
        }
    }
    strictly
}

/// True when a candidate at `at` forms an avoided configuration with some
/// selected cube that no selected cube separates from it. Every possible
/// separator lies in the box spanned by the pair, so within
/// [`AVOIDED_REACH`] of the candidate.
///
/// With `long_chord_cos` (the cosine of
/// [`super::SelectParams::long_chord_turn_deg`]), a long chord over a
/// curving feature counts as avoided too ([`is_long_curved_chord`]), except
/// near a corner.
pub(crate) fn forms_avoided_configuration(
    e: &Engine<'_>,
    at: Coords,
    a: usize,
    long_chord_cos: Option<f64>,
) -> bool {
    let near: Vec<Picked> = e.selected_near(at, AVOIDED_REACH);
    let mut corner_near: Option<bool> = None;
    near.iter().any(|s| {
        let avoided = AVOIDED_CONFIGURATIONS.contains(&configuration(s.at, at))
            || long_chord_cos.is_some_and(|cos| {
                is_long_curved_chord(e, s, at, a, cos)
                    && !*corner_near.get_or_insert_with(|| {
                        near.iter().any(|t| t.corner) || corner_kind_near(e, at)
                    })
            });
        avoided && !near.iter().any(|t| separates(t.at, s.at, at))
    })
}

/// A pair of cubes this many cubes apart along a coarse axis
/// ([`COARSE_AXIS_RATIO`]) spans a long chord.
pub(crate) const LONG_CHORD_CUBES: i64 = 3;

/// An axis whose spacing is at least this multiple of the finest spacing is
/// coarse.
pub(crate) const COARSE_AXIS_RATIO: f64 = 2.0;

/// The anisotropic long chord: the selected 1D cube `s` and the 1D
/// candidate `a` at `at` lie [`LONG_CHORD_CUBES`] or more cubes apart along
/// a coarse axis (on 1, 1, 2.5 spacing three cubes are 7.5 world units, 2.5
/// times the paper's tightly packed (3, *, *) configurations on a unit
/// grid), and their feature directions, in world proportions, differ by
/// more than the angle whose cosine is `cos`. With both selected and the
/// cubes between covered, the feature there is one mesh edge, a chord that
/// cuts inside the curve (the Cannon's muzzle rim, radius 6.9, turns some
/// 70 degrees over three z cubes), and the triangle on its one side bevels
/// the edge past the degree test's 140 degrees.
pub(crate) fn is_long_curved_chord(
    e: &Engine<'_>,
    s: &Picked,
    at: Coords,
    a: usize,
    cos: f64,
) -> bool {
    if s.corner {
        return false;
    }
    let sp = e.grid.spacing();
    let fin = e.grid.finest_spacing();
    let long = (0..3)
        .any(|t| sp[t] >= COARSE_AXIS_RATIO * fin && (s.at[t] - at[t]).abs() >= LONG_CHORD_CUBES);
    if !long {
        return false;
    }
    let dir = |k: usize| {
        e.isov[k]
            .sharp_line
            .as_ref()
            .map(|l| [0, 1, 2].map(|t| l.dir[t] * sp[t]))
    };
    let (Some(u), Some(w)) = (dir(s.index as usize), dir(a)) else {
        return false;
    };
    let d = u[0] * w[0] + u[1] * w[1] + u[2] * w[2];
    let n = ((u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]))
        .sqrt();
    n > 0.0 && d.abs() < cos * n
}

/// True when some active cube within cube distance [`AVOIDED_REACH`] of
/// `at` has a 0D location, selected or not: two edges meeting at a corner
/// turn as sharply as a curve does, and the long-chord rule is for curves
/// (on anisotropic TwoCubes it otherwise fires between two edges of one
/// cube and costs folds).
fn corner_kind_near(e: &Engine<'_>, at: Coords) -> bool {
    let r = AVOIDED_REACH;
    (-r..=r).any(|dz| {
        (-r..=r).any(|dy| {
            (-r..=r).any(|dx| {
                e.active_at([at[0] + dx, at[1] + dy, at[2] + dz])
                    .is_some_and(|k| e.isov[k].kind == FeatureKind::Corner)
            })
        })
    })
}

/// The neighbourhood rule near 0D feature cubes (section 7): the candidate
/// 1D feature cube c' at `at` is not selected when it is in a (2,0,0),
/// (2,1,0) or (2,1,1) configuration with a selected 0D feature cube c and
/// some cube c'' sharing an edge or a facet with c', inside the
/// `rule_radius` subgrid of c (5x5x5 for radius 2) and not covered by c
/// (cube distance > 1 from c), is an active 1D feature cube.
pub(crate) fn near_corner_rule_rejects(e: &Engine<'_>, at: Coords, rule_radius: i64) -> bool {
    let mut corners = Vec::new();
    e.for_selected_near(at, rule_radius, |p| {
        if p.corner && NEAR_CORNER_CONFIGURATIONS.contains(&configuration(p.at, at)) {
            corners.push(p.at);
        }
    });
    corners.iter().any(|&c| {
        edge_or_facet_neighbours(at).any(|n| {
            let d = cube_distance(n, c);
            d > 1
                && d <= rule_radius
                && e.active_at(n)
                    .is_some_and(|k| e.isov[k].kind == FeatureKind::Edge)
        })
    })
}

/// The 18 cubes sharing a facet (6) or an edge (12) with cube `at`.
fn edge_or_facet_neighbours(at: Coords) -> impl Iterator<Item = Coords> {
    (-1i64..=1)
        .flat_map(|dz| (-1i64..=1).flat_map(move |dy| (-1i64..=1).map(move |dx| [dx, dy, dz])))
        .filter(|d| {
            let nonzero = d.iter().filter(|&&x| x != 0).count();
            nonzero == 1 || nonzero == 2
        })
        .map(move |d| [at[0] + d[0], at[1] + d[1], at[2] + d[2]])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn configurations_are_sorted_distance_vectors() {
        assert_eq!(configuration([5, 5, 5], [2, 7, 5]), [3, 2, 0]);
        assert_eq!(configuration([0, 0, 0], [-2, 3, 5]), [5, 3, 2]);
        assert_eq!(configuration([4, 4, 4], [4, 4, 4]), [0, 0, 0]);
    }

    #[test]
    fn separation_follows_the_paper() {
        let a = [0, 0, 0];
        let b = [3, 2, 0];
        assert!(separates([1, 0, 0], a, b));
        assert!(separates([2, 2, 0], a, b));
        assert!(
            separates([1, 1, 0], b, a),
            "order of the pair does not matter"
        );
        // On the closed box but strictly inside along no axis: the corners.
        assert!(!separates([0, 2, 0], a, b));
        assert!(!separates([3, 0, 0], a, b));
        assert!(!separates(a, a, b));
        assert!(!separates(b, a, b));
        // Outside the box along some axis.
        assert!(!separates([1, 1, 1], a, b));
        assert!(!separates([4, 1, 0], a, b));
        assert!(!separates([1, -1, 0], a, b));
    }

    #[test]
    fn eighteen_edge_or_facet_neighbours() {
        let v: Vec<Coords> = edge_or_facet_neighbours([5, 5, 5]).collect();
        assert_eq!(v.len(), 18);
        assert!(v.iter().all(|&n| cube_distance(n, [5, 5, 5]) == 1));
        assert!(!v.contains(&[6, 6, 6]));
        assert!(v.contains(&[6, 6, 5]) && v.contains(&[5, 5, 4]));
    }
}
