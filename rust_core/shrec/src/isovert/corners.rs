//! 0D feature points handed to the cube that contains them (section 7).
//!
//! Section 7 selects, for a 0D feature point, "the active cube containing the
//! feature point", or the active cube whose centre is closest to it when no
//! active cube contains it. The vertex of that cube must then be the feature
//! point itself: selecting the cube with its own location would drop the
//! corner. Swapping (6.3) moves most corner points home already, but not
//! when the receiving cube holds a location of its own inside itself (an
//! edge point next to the corner, typically). This stage gives such a cube
//! the corner point before selection.

use super::contains;
use crate::collapse::cube_containing;
use crate::features::IsoVertex;
use crate::grid::Grid;
use crate::mesh::FeatureKind;
use crate::scan::CubeScan;

/// L-infinity distance from the centre of cube `c` to `p` (unit grid).
fn centre_distance(c: [usize; 3], p: [f64; 3]) -> f64 {
    (0..3)
        .map(|t| (p[t] - (c[t] as f64 + 0.5)).abs())
        .fold(0.0, f64::max)
}

/// For every 0D feature cube whose location lies outside itself, give the
/// location to the active cube containing it (or, when that cube is inactive,
/// to the active cube among its 26 neighbours whose centre is closest), unless
/// that cube already holds a corner location inside itself. When several
/// corner points claim one cube, the one closest to its centre wins (ties to
/// the lower active index), so the result does not depend on any order.
pub fn corners_to_containing_cubes(
    grid: &Grid,
    scan: &CubeScan,
    isov: &[IsoVertex],
) -> Vec<IsoVertex> {
    let mut out = isov.to_vec();
    corners_to_containing_cubes_in_place(grid, scan, &mut out);
    out
}

/// [`corners_to_containing_cubes`] on the vertices in place: every claim
/// reads the vertices as they came, so the few new ones are made first and
/// then written.
pub(crate) fn corners_to_containing_cubes_in_place(
    grid: &Grid,
    scan: &CubeScan,
    isov: &mut [IsoVertex],
) {
    let mut claims: Vec<(usize, f64, usize)> = Vec::new(); // (target, distance, source)
    for (a, v) in isov.iter().enumerate() {
        if v.kind != FeatureKind::Corner {
            continue;
        }
        let own = grid.cube_coords(scan.active[a]);
        let low = own.map(|x| x as f64);
        if contains(low, v.location) {
            continue;
        }
        let Some(c) = cube_containing(grid, v.location) else {
            continue;
        };
        let target = scan
            .active_index(grid.cube_index(c[0], c[1], c[2]))
            .or_else(|| nearest_active(grid, scan, c, v.location));
        let Some(t) = target else { continue };
        if t == a {
            continue;
        }
        let tv = &isov[t];
        let tc = grid.cube_coords(scan.active[t]);
        if tv.kind == FeatureKind::Corner && contains(tc.map(|x| x as f64), tv.location) {
            continue;
        }
        claims.push((t, centre_distance(tc, v.location), a));
    }
    claims.sort_by(|x, y| x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)).then(x.2.cmp(&y.2)));
    claims.dedup_by_key(|c| c.0);
    let moved: Vec<(usize, IsoVertex)> = claims
        .into_iter()
        .map(|(t, _, a)| {
            let v = IsoVertex {
                location: isov[a].location,
                kind: FeatureKind::Corner,
                sharp_line: None,
                centroid: isov[t].centroid,
                surface_point: isov[t].surface_point,
                normal: isov[t].normal,
            };
            (t, v)
        })
        .collect();
    for (t, v) in moved {
        isov[t] = v;
    }
}

/// The active cube among the 26 neighbours of (inactive) cube `c` whose
/// centre is closest to `p`, ties to the lower cube id.
fn nearest_active(grid: &Grid, scan: &CubeScan, c: [usize; 3], p: [f64; 3]) -> Option<usize> {
    let mut best: Option<(f64, usize)> = None;
    for (a, q) in scan.active_around(grid, c) {
        let d = centre_distance(q, p);
        if best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, a));
        }
    }
    best.map(|(_, a)| a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::Volume;

    fn vertex(location: [f64; 3], kind: FeatureKind) -> IsoVertex {
        IsoVertex {
            location,
            kind,
            sharp_line: None,
            centroid: location,
            surface_point: location,
            normal: None,
        }
    }

    #[test]
    fn corner_point_moves_to_the_cube_containing_it() {
        // Two active cubes side by side along x: (0,0,0) and (1,0,0).
        let g = Grid::new([3, 2, 2], [1.0; 3], [0.0; 3]).unwrap();
        let mut values = vec![1.0f32; g.num_vertices()];
        values[g.vertex_index(1, 0, 0)] = 0.0;
        let vol = Volume::new(g, values).unwrap();
        let scan = CubeScan::new(&vol, 0.5);
        assert_eq!(scan.active.len(), 2);
        // Cube 0 computed a corner at x = 1.4, inside cube 1, whose own
        // location is an edge point inside itself.
        let isov = vec![
            vertex([1.4, 0.3, 0.3], FeatureKind::Corner),
            vertex([1.6, 0.5, 0.5], FeatureKind::Edge),
        ];
        let out = corners_to_containing_cubes(&g, &scan, &isov);
        assert_eq!(out[0], isov[0]);
        assert_eq!(out[1].kind, FeatureKind::Corner);
        assert_eq!(out[1].location, [1.4, 0.3, 0.3]);
        assert_eq!(out[1].centroid, isov[1].centroid);
        // A corner already at home is left alone.
        let home = vec![
            vertex([1.4, 0.3, 0.3], FeatureKind::Corner),
            vertex([1.6, 0.5, 0.5], FeatureKind::Corner),
        ];
        assert_eq!(corners_to_containing_cubes(&g, &scan, &home), home);
    }
}
