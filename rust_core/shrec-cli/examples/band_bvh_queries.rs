//! How long closest-point queries through a BVH (the metrics' `Bvh`) take
//! for the band vertices of a remeshed field, to set beside the triangle
//! scan of `shrec remesh` (its "triangle scan" thread-seconds):
//!
//! ```sh
//! shrec remesh fandisk.off --cubes 200 -o out.ply --volume-out sdf.nrrd
//! RAYON_NUM_THREADS=2 cargo run --release -p shrec-cli --example band_bvh_queries -- fandisk.off sdf.nrrd 3.71
//! ```
//!
//! The band vertices are taken from the field itself (|value| under the
//! band), which the queries alone could not know: the figure is a lower
//! bound of what a BVH-based field would pay for its distances.

use rayon::prelude::*;
use shrec_eval::metrics::bvh::{Bvh, BvhTriangle};
use std::path::Path;
use std::time::Instant;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    let [_, mesh, field, band] = args.as_slice() else {
        return Err("usage: band_bvh_queries MESH FIELD.nrrd BAND_CUBES".into());
    };
    let mesh = shrec_io::mesh::read_mesh(Path::new(mesh)).map_err(|e| e.to_string())?;
    let field = shrec_io::nrrd::read_scalar_volume(Path::new(field))
        .map_err(|e| e.to_string())?
        .volume;
    let band: f64 = band
        .parse()
        .map_err(|_| format!("{band} is not a number"))?;
    let triangles: Vec<BvhTriangle> = mesh
        .triangles
        .iter()
        .enumerate()
        .filter_map(|(i, t)| {
            let c = t.map(|v| mesh.positions[v as usize].map(f64::from));
            let n = shrec::vec3::triangle_normal(c[0], c[1], c[2]);
            let len = shrec::vec3::dot(n, n).sqrt();
            (len > 0.0).then(|| BvhTriangle {
                corners: c,
                normal: n.map(|x| x / len),
                id: i as u32,
            })
        })
        .collect();
    let grid = *field.grid();
    let limit = band * grid.finest_spacing();
    let [nx, ny, nz] = grid.dims();
    let points: Vec<[f64; 3]> = (0..nx * ny * nz)
        .filter(|&v| f64::from(field.at(v)).abs() < limit)
        .map(|v| {
            let [i, j, k] = grid.vertex_coords(v);
            grid.position(i, j, k)
        })
        .collect();
    let start = Instant::now();
    let bvh = Bvh::build(triangles);
    let built = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let total: f64 = points
        .par_iter()
        .filter_map(|&p| bvh.nearest(p).map(|(d2, _)| d2.sqrt()))
        .sum();
    let wall = start.elapsed().as_secs_f64();
    println!(
        "{} band vertices, {} threads: BVH built in {built:.3} s, queries {wall:.3} s wall (mean distance {:.4})",
        points.len(),
        rayon::current_num_threads(),
        total / points.len().max(1) as f64
    );
    Ok(())
}
