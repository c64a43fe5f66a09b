//! Marching Cubes, the baseline every user already has (section 3).
//!
//! One mesh vertex per active grid edge, shared by the cubes around it, and
//! one polygon per table cycle (see [`crate::table`]), fanned into triangles.
//! Because neighbouring cubes resolve an ambiguous facet the same way (its
//! negative corners are separated), the mesh is closed wherever the surface
//! stays inside the grid, and consistently oriented.

use crate::cube::{edge_axis, edge_corners};
use crate::error::{Error, Result};
use crate::mesh::Mesh;
use crate::scan::{edge_crossing, CubeScan};
use crate::table::table;
use crate::volume::Volume;
use rayon::prelude::*;

/// A grid edge named by its lower vertex and axis: `3 * vertex + axis`.
#[inline]
fn global_edge(lower_vertex: usize, axis: usize) -> usize {
    3 * lower_vertex + axis
}

/// Marching Cubes mesh. `face_positive` makes triangles face toward
/// increasing scalar values; otherwise they face toward decreasing values.
pub fn marching_cubes(
    volume: &Volume,
    scan: &CubeScan,
    isovalue: f64,
    face_positive: bool,
) -> Result<Mesh> {
    let grid = volume.grid();
    let strides = grid.vertex_strides();
    let cube_corner_vertex = |cube: usize, corner: usize| {
        let [i, j, k] = grid.cube_coords(cube);
        grid.vertex_index(i, j, k)
            + (corner & 1) * strides[0]
            + ((corner >> 1) & 1) * strides[1]
            + ((corner >> 2) & 1) * strides[2]
    };

    // Every active edge of every active cube, deduplicated: the mesh vertices.
    let mut edges: Vec<usize> = scan
        .active
        .par_iter()
        .flat_map_iter(|&cube| {
            let entry = &table()[scan.config(cube) as usize];
            (0..12).filter_map(move |e| {
                entry.edge_vertex(e)?;
                let (lo, _) = edge_corners(e);
                Some(global_edge(cube_corner_vertex(cube, lo), edge_axis(e)))
            })
        })
        .collect();
    edges.par_sort_unstable();
    edges.dedup();
    if edges.len() > u32::MAX as usize {
        return Err(Error::TooManyVertices { count: edges.len() });
    }

    let positions: Vec<[f32; 3]> = edges
        .par_iter()
        .map(|&g| {
            let (a, axis) = (g / 3, g % 3);
            let p = edge_crossing(grid, volume, a, a + strides[axis], isovalue);
            p.map(|x| x as f32)
        })
        .collect();

    let triangles: Vec<[u32; 3]> = scan
        .active
        .par_iter()
        .flat_map_iter(|&cube| {
            let entry = &table()[scan.config(cube) as usize];
            let mut out = Vec::with_capacity(entry.triangles().len());
            let id = |e: u8| {
                let (lo, _) = edge_corners(e as usize);
                let g = global_edge(cube_corner_vertex(cube, lo), edge_axis(e as usize));
                // Every table edge of an active cube was collected above.
                edges.binary_search(&g).unwrap_or_default() as u32
            };
            for t in entry.triangles() {
                let (a, b, c) = (id(t[0]), id(t[1]), id(t[2]));
                out.push(if face_positive { [a, b, c] } else { [a, c, b] });
            }
            out
        })
        .collect();

    Ok(Mesh {
        positions,
        triangles,
        feature_kind: None,
    })
}
