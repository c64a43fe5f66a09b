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
pub(crate) fn forms_avoided_configuration(e: &Engine<'_>, at: Coords) -> bool {
    let near: Vec<Picked> = e.selected_near(at, AVOIDED_REACH);
    near.iter().any(|s| {
        AVOIDED_CONFIGURATIONS.contains(&configuration(s.at, at))
            && !near.iter().any(|t| separates(t.at, s.at, at))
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
