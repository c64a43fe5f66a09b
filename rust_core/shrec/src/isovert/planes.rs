//! Locations on the planes separating diagonal neighbours (section 6.4,
//! figures 6 and 7).
//!
//! For two cubes c and c' that share an edge e but no facet (or only a
//! vertex v), a 1D feature through both must cross one of the cubes around e
//! (or v) between them. The plane h through e (or v) perpendicular to the
//! line between the cube centres separates c from c'; c.Lsharp meets h at
//! p_I, inside one of those in-between cubes c~, and c~ gets p_I as its
//! location unless its own location already lies in it.
//!
//! Our reading of which pairs qualify ("a 1-dimensional feature which passes
//! through c and c'"): c is a 1D feature cube (it needs c.Lsharp) and c' a 0D
//! or 1D feature cube, both active, both with their location inside
//! themselves (the computed feature does pass through them), and c.Lsharp
//! meets c' (L-infinity distance from the centre of c' to the line at most
//! half a cube): the line that passes through c then reaches c', so p_I
//! lies between them. Each unordered pair is seen from both ends, each time
//! with the line of the cube it is seen from.
//!
//! All decisions read the locations as they were before this step; pairs
//! are visited in increasing active index of c and then in the fixed order of
//! [`DIAGONAL_OFFSETS`], and the first p_I assigned to a cube wins. The
//! result is the same for any number of threads. A cube that receives p_I
//! becomes a 1D feature cube with c's line through p_I; its centroid stays.

use super::linf::{linf_closest_point_on_line, linf_distance};
use super::{centre_of, contains, cube_low, CONTAINMENT_TOLERANCE, HALF_CUBE};
use crate::features::{IsoVertex, Line};
use crate::grid::Grid;
use crate::mesh::FeatureKind;
use crate::scan::CubeScan;

/// A line this close to parallel to h (|cos| of the angle between the line
/// and the plane normal) has no usable intersection with it.
const MIN_LINE_PLANE_COSINE: f64 = 1e-9;

/// Offsets from c to c': the 12 edge neighbours (two non-zero components,
/// figure 6) and the 8 vertex neighbours (three, figure 7).
pub const DIAGONAL_OFFSETS: [[i8; 3]; 20] = [
    [-1, -1, 0],
    [1, -1, 0],
    [-1, 1, 0],
    [1, 1, 0],
    [-1, 0, -1],
    [1, 0, -1],
    [-1, 0, 1],
    [1, 0, 1],
    [0, -1, -1],
    [0, 1, -1],
    [0, -1, 1],
    [0, 1, 1],
    [-1, -1, -1],
    [1, -1, -1],
    [-1, 1, -1],
    [1, 1, -1],
    [-1, -1, 1],
    [1, -1, 1],
    [-1, 1, 1],
    [1, 1, 1],
];

/// Section 6.4 on the locations of all active cubes (indexed like
/// [`CubeScan::active`]); returns the new locations.
pub fn plane_locations(grid: &Grid, scan: &CubeScan, isovertices: &[IsoVertex]) -> Vec<IsoVertex> {
    let mut out = isovertices.to_vec();
    plane_locations_in_place(grid, scan, &mut out);
    out
}

/// [`plane_locations`] on the vertices in place. The section reads only
/// the locations as they were, and the first edge cube (in order) to reach
/// a cube sets it: the proposals of every edge cube are found in parallel,
/// and taken in order, each cube at most once.
pub(crate) fn plane_locations_in_place(
    grid: &Grid,
    scan: &CubeScan,
    isovertices: &mut [IsoVertex],
) {
    use rayon::prelude::*;
    assert_eq!(
        isovertices.len(),
        scan.active.len(),
        "one isosurface vertex per active cube"
    );
    let before = &*isovertices;
    let holds_own = |a: usize| contains(cube_low(grid, scan.active[a]), before[a].location);
    let proposals: Vec<(usize, IsoVertex)> = (0..before.len())
        .into_par_iter()
        .with_min_len(256)
        .flat_map_iter(|a| proposals_of(grid, scan, before, a, &holds_own))
        .collect();
    let mut assigned = vec![false; before.len()];
    let mut out = Vec::new();
    for (e, v) in proposals {
        if !assigned[e] {
            assigned[e] = true;
            out.push((e, v));
        }
    }
    for (e, v) in out {
        isovertices[e] = v;
    }
}

/// The new locations edge cube `a` gives the cubes between it and a
/// diagonal neighbour (section 6.4), in the order the section visits them.
fn proposals_of(
    grid: &Grid,
    scan: &CubeScan,
    before: &[IsoVertex],
    a: usize,
    holds_own: &impl Fn(usize) -> bool,
) -> Vec<(usize, IsoVertex)> {
    let mut out = Vec::new();
    let v = before[a];
    let (FeatureKind::Edge, Some(line)) = (v.kind, v.sharp_line) else {
        return out;
    };
    if !holds_own(a) {
        return out;
    }
    let cd = grid.cube_dims();
    let ca = grid.cube_coords(scan.active[a]);
    let centre_a = centre_of(ca.map(|x| x as f64));
    for d in DIAGONAL_OFFSETS {
        let Some(cb) = offset(ca, d, cd) else {
            continue;
        };
        let Some(b) = scan.active_index(grid.cube_index(cb[0], cb[1], cb[2])) else {
            continue;
        };
        if before[b].kind == FeatureKind::Smooth || !holds_own(b) {
            continue;
        }
        let centre_b = centre_of(cb.map(|x| x as f64));
        let nearest = linf_closest_point_on_line(line.point, line.dir, centre_b);
        if linf_distance(nearest, centre_b) > HALF_CUBE + CONTAINMENT_TOLERANCE {
            continue;
        }
        let Some(p) = intersect_separating_plane(line, centre_a, centre_b) else {
            continue;
        };
        // The in-between cubes: c moved along a non-empty proper subset of
        // the offset's non-zero axes.
        let axes: Vec<usize> = (0..3).filter(|&t| d[t] != 0).collect();
        let full = (1usize << axes.len()) - 1;
        for subset in 1..full {
            let mut step = [0i8; 3];
            for (bit, &t) in axes.iter().enumerate() {
                if subset >> bit & 1 == 1 {
                    step[t] = d[t];
                }
            }
            let Some(ce) = offset(ca, step, cd) else {
                continue;
            };
            let low_e = ce.map(|x| x as f64);
            if !contains(low_e, p) {
                continue;
            }
            let Some(e) = scan.active_index(grid.cube_index(ce[0], ce[1], ce[2])) else {
                continue;
            };
            if holds_own(e) {
                continue;
            }
            out.push((
                e,
                IsoVertex {
                    location: p,
                    kind: FeatureKind::Edge,
                    sharp_line: Some(Line {
                        point: p,
                        dir: line.dir,
                    }),
                    centroid: before[e].centroid,
                    surface_point: before[e].surface_point,
                    normal: before[e].normal,
                },
            ));
        }
    }
    out
}

/// Where `line` meets the plane through the midpoint of the two centres
/// (a point of the shared edge or the shared vertex) perpendicular to the
/// segment between them.
fn intersect_separating_plane(
    line: Line,
    centre_a: [f64; 3],
    centre_b: [f64; 3],
) -> Option<[f64; 3]> {
    let n = [0, 1, 2].map(|t| centre_b[t] - centre_a[t]);
    let m = [0, 1, 2].map(|t| 0.5 * (centre_a[t] + centre_b[t]));
    let dot = |x: [f64; 3], y: [f64; 3]| x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
    let denom = dot(n, line.dir);
    let scale = dot(n, n).sqrt() * dot(line.dir, line.dir).sqrt();
    if denom.is_nan() || denom.abs() <= MIN_LINE_PLANE_COSINE * scale {
        return None;
    }
    let w = [0, 1, 2].map(|t| m[t] - line.point[t]);
    let t = dot(n, w) / denom;
    let p = [0, 1, 2].map(|i| line.point[i] + t * line.dir[i]);
    p.iter().all(|x| x.is_finite()).then_some(p)
}

/// Cube coordinates `c + d`, or `None` outside the grid.
fn offset(c: [usize; 3], d: [i8; 3], cube_dims: [usize; 3]) -> Option<[usize; 3]> {
    let mut out = [0usize; 3];
    for t in 0..3 {
        let x = c[t].checked_add_signed(isize::from(d[t]))?;
        if x >= cube_dims[t] {
            return None;
        }
        out[t] = x;
    }
    Some(out)
}
