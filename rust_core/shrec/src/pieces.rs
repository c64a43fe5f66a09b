//! One piece of a distributed extraction: a process holds a z slab of the
//! grid with ghost layers and keeps only the triangles its slab owns, so
//! that the pieces of all processes put together are the whole grid's mesh
//! (ParaView's pieces under MPI). This is the seam-free half of blocked
//! extraction ([`crate::blocks`]) without its seam check, which needs both
//! sides of a seam in one process: the caller picks a halo the check has
//! found wide enough ([`crate::blocks::DEFAULT_HALO`] serves most volumes;
//! see docs/benchmark/speed.md).

use crate::error::{Error, Result};
use crate::extract::{
    canonical_triangle, extract_window, Extraction, Method, Params, KEY_VERTICES_PER_CUBE,
};
use crate::gradient::{central_differences, reliable_gradients_for_extraction, ReliableParams};
use crate::grid::Grid;
use crate::mesh::{FeatureKind, Mesh};
use crate::orientation::Inside;
use crate::progress::Progress;
use crate::volume::{Gradients, Volume};
use std::time::Instant;

/// The gradients of one piece.
#[derive(Debug)]
pub enum PieceGradients {
    /// None (Dual Marching Cubes).
    None,
    /// Given for the window's vertex layers (as [`Gradients::into_layers`]
    /// makes them, or dense over the window's own layers).
    Given(Gradients),
    /// Reliable gradients computed from the window's scalars.
    Reliable(ReliableParams),
    /// Central differences of the window's scalars.
    Central,
}

/// Extract the triangles owned by cube layers `core.0..core.1` of the whole
/// grid from `window`, a [`Volume::layers`] window that holds them and the
/// ghost layers the caller read around them.
///
/// A triangle belongs to the cube layer of its smallest vertex key (as in
/// [`crate::blocks`]), so pieces whose cores cut the grid's cube layers
/// into consecutive ranges own each triangle exactly once, and their
/// meshes in core order list the whole grid's triangles in the whole grid's
/// order, with the same vertex positions bit for bit. A vertex used by two
/// pieces appears in both.
///
/// `params.inside` must be resolved over the whole grid (`Below` or
/// `Above`: [`Inside::resolve_counts`] of every piece's boundary counts):
/// one piece does not see enough of the boundary. A piece without surface
/// gives an empty mesh, not an error: another piece holds the surface.
pub fn extract_piece(
    window: Volume,
    gradients: PieceGradients,
    params: &Params,
    core: (usize, usize),
    progress: &mut dyn Progress,
) -> Result<Extraction> {
    let start = Instant::now();
    if params.inside == Inside::Auto {
        return Err(Error::UnresolvedInside);
    }
    if params.method == Method::Mc {
        return Err(Error::NotDual { method: "mc" });
    }
    if !params.isovalue.is_finite() {
        return Err(Error::NonFiniteIsovalue {
            value: params.isovalue,
        });
    }
    let grid = *window.grid();
    let [nx, ny, nz] = grid.dims();
    let held = window.cube_layer_range();
    if core.0 >= core.1 || core.0 < held.start || core.1 > held.end {
        return Err(Error::BadPieceCore {
            core,
            held: (held.start, held.end),
            layers: nz - 1,
        });
    }
    window.range()?;
    if params.method.needs_gradients() && matches!(gradients, PieceGradients::None) {
        return Err(Error::MissingGradients {
            method: params.method.name(),
        });
    }
    let first = window.layer_range().start;
    let layers = window.layer_range().len();
    // Gradients from scalars are computed on the window as a grid of its
    // own, then placed back at its layers, as blocked extraction does: the
    // ghost layers absorb the difference at the cut ends. The samples move
    // between the two views of the window; nothing is copied.
    let computed =
        |window: Volume, f: &dyn Fn(&Volume) -> Gradients| -> Result<(Volume, Gradients)> {
            let local = Grid::new([nx, ny, layers], grid.spacing(), grid.origin())?;
            let local = Volume::new(local, window.into_values())?;
            let g = f(&local).into_layers(&grid, first)?;
            Ok((Volume::layers(grid, first, local.into_values())?, g))
        };
    let k = params.isovert.neighbourhood;
    let (window, gradients) = match gradients {
        PieceGradients::None => (window, None),
        PieceGradients::Given(g) if g.layer_range() == window.layer_range() => (window, Some(g)),
        PieceGradients::Given(g) => {
            let g = g.into_layers(&grid, first)?;
            (window, Some(g))
        }
        PieceGradients::Reliable(r) => {
            let (w, g) = computed(window, &|v| {
                reliable_gradients_for_extraction(v, &r, params.isovalue, k)
            })?;
            (w, Some(g))
        }
        PieceGradients::Central => {
            let (w, g) = computed(window, &|v| central_differences(v))?;
            (w, Some(g))
        }
    };
    let (raw, mut stats) = extract_window(&window, gradients.as_ref(), params, progress)?;
    let slab = ((nx - 1) * (ny - 1)) as u64;
    let layer_of = |key: u64| (key / KEY_VERTICES_PER_CUBE / slab) as usize;
    let mut own: Vec<([u64; 3], [u32; 3])> = raw
        .triangles
        .iter()
        .map(|t| (canonical_triangle(t.map(|v| raw.keys[v as usize])), *t))
        .filter(|(k, _)| (core.0..core.1).contains(&layer_of(k[0])))
        .collect();
    own.sort_unstable();
    let mut used: Vec<u32> = own.iter().flat_map(|(_, t)| *t).collect();
    used.sort_unstable_by_key(|&v| raw.keys[v as usize]);
    used.dedup();
    let keys: Vec<u64> = used.iter().map(|&v| raw.keys[v as usize]).collect();
    let id = |k: u64| keys.binary_search(&k).map_or(u32::MAX, |i| i as u32);
    let mesh = Mesh {
        positions: used
            .iter()
            .map(|&v| raw.positions[v as usize].map(|c| c as f32))
            .collect(),
        feature_kind: raw.kinds.as_ref().map(|kinds| {
            used.iter()
                .map(|&v| kinds[v as usize])
                .collect::<Vec<FeatureKind>>()
        }),
        triangles: own.iter().map(|(k, _)| k.map(id)).collect(),
    };
    stats.vertices = mesh.num_vertices();
    stats.triangles = mesh.num_triangles();
    stats.total_seconds = start.elapsed().as_secs_f64();
    Ok(Extraction { mesh, stats })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::NoProgress;

    /// A box with a rotated cut, so sharp edges cross the pieces' seams.
    fn volume() -> (Volume, Gradients) {
        let grid = Grid::new([40, 36, 44], [1.0, 1.0, 1.0], [0.0; 3]).unwrap();
        let n = [0.36f64, 0.48, 0.8];
        let mut values = Vec::new();
        let mut grads = Vec::new();
        for k in 0..44 {
            for j in 0..36 {
                for i in 0..40 {
                    let p = [i as f64 - 19.3, j as f64 - 17.6, k as f64 - 21.2];
                    let d = [p[0].abs() - 12.0, p[1].abs() - 11.0, p[2].abs() - 15.0];
                    let cut = p[0] * n[0] + p[1] * n[1] + p[2] * n[2] - 9.0;
                    let (mut v, mut g) = (d[0], [p[0].signum(), 0.0, 0.0]);
                    if d[1] > v {
                        (v, g) = (d[1], [0.0, p[1].signum(), 0.0]);
                    }
                    if d[2] > v {
                        (v, g) = (d[2], [0.0, 0.0, p[2].signum()]);
                    }
                    if cut > v {
                        (v, g) = (cut, n);
                    }
                    values.push(v as f32);
                    grads.push(g.map(|c| c as f32));
                }
            }
        }
        let g = Gradients::new(&grid, grads).unwrap();
        (Volume::new(grid, values).unwrap(), g)
    }

    fn window(v: &Volume, g: &Gradients, w0: usize, w1: usize) -> (Volume, Gradients) {
        let [nx, ny, _] = v.grid().dims();
        let layer = nx * ny;
        let values = v.values()[w0 * layer..w1 * layer].to_vec();
        let grads = g.values()[w0 * layer..w1 * layer].to_vec();
        let local = Grid::new([nx, ny, w1 - w0], [1.0; 3], [0.0; 3]).unwrap();
        let grads = Gradients::new(&local, grads)
            .unwrap()
            .into_layers(v.grid(), w0)
            .unwrap();
        (Volume::layers(*v.grid(), w0, values).unwrap(), grads)
    }

    fn triangles_in_space(m: &Mesh) -> Vec<[[u32; 3]; 3]> {
        m.triangles
            .iter()
            .map(|t| t.map(|v| m.positions[v as usize].map(f32::to_bits)))
            .collect()
    }

    #[test]
    fn pieces_together_are_the_whole_mesh() {
        let (v, g) = volume();
        let params = Params {
            inside: Inside::Below,
            ..Params::default()
        };
        let whole = crate::extract(&v, Some(&g), &params, &mut NoProgress).unwrap();
        // One piece of everything is the whole mesh, byte for byte.
        let one = extract_piece(
            v.clone(),
            PieceGradients::Given(g.clone()),
            &params,
            (0, 43),
            &mut NoProgress,
        )
        .unwrap();
        assert_eq!(one.mesh, whole.mesh);
        for &halo in &[16usize] {
            for cuts in [
                vec![0usize, 21, 43],
                vec![0, 10, 20, 30, 43],
                vec![0, 7, 43],
            ] {
                let mut together = Vec::new();
                for c in cuts.windows(2) {
                    let (w0, w1) = (c[0].saturating_sub(halo), (c[1] + 1 + halo).min(44));
                    let (wv, wg) = window(&v, &g, w0, w1);
                    let piece = extract_piece(
                        wv,
                        PieceGradients::Given(wg),
                        &params,
                        (c[0], c[1]),
                        &mut NoProgress,
                    )
                    .unwrap();
                    together.extend(triangles_in_space(&piece.mesh));
                }
                assert_eq!(together, triangles_in_space(&whole.mesh), "cuts {cuts:?}");
            }
        }
    }

    #[test]
    fn pieces_with_computed_gradients_are_the_whole_mesh() {
        let (v, _) = volume();
        let mut params = Params {
            inside: Inside::Below,
            ..Params::default()
        };
        params.isovert.neighbourhood = 7;
        let r = ReliableParams::default();
        let g = reliable_gradients_for_extraction(&v, &r, 0.0, 7);
        let whole = crate::extract(&v, Some(&g), &params, &mut NoProgress).unwrap();
        let mut together = Vec::new();
        let halo = 16;
        let [nx, ny, _] = v.grid().dims();
        for c in [0usize, 15, 29, 43].windows(2) {
            let (w0, w1) = (c[0].saturating_sub(halo), (c[1] + 1 + halo).min(44));
            let values = v.values()[w0 * nx * ny..w1 * nx * ny].to_vec();
            let wv = Volume::layers(*v.grid(), w0, values).unwrap();
            let piece = extract_piece(
                wv,
                PieceGradients::Reliable(r.clone()),
                &params,
                (c[0], c[1]),
                &mut NoProgress,
            )
            .unwrap();
            together.extend(triangles_in_space(&piece.mesh));
        }
        assert_eq!(together, triangles_in_space(&whole.mesh));
    }

    #[test]
    fn a_piece_refuses_what_it_cannot_decide() {
        let (v, g) = volume();
        let e = extract_piece(
            v.clone(),
            PieceGradients::Given(g.clone()),
            &Params::default(),
            (0, 43),
            &mut NoProgress,
        )
        .unwrap_err();
        assert_eq!(e, Error::UnresolvedInside);
        let params = Params {
            inside: Inside::Below,
            ..Params::default()
        };
        let (wv, wg) = window(&v, &g, 10, 30);
        let e = extract_piece(
            wv,
            PieceGradients::Given(wg),
            &params,
            (5, 20),
            &mut NoProgress,
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "piece core cube layers 5..20 are not within the held cube layers 10..29 of 43"
        );
        // A piece the surface misses is empty, not an error.
        let (wv, wg) = window(&v, &g, 0, 4);
        let empty = extract_piece(
            wv,
            PieceGradients::Given(wg),
            &params,
            (0, 2),
            &mut NoProgress,
        )
        .unwrap();
        assert_eq!(empty.mesh.num_triangles(), 0);
    }
}
