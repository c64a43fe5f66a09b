//! Angle distance in the extended epsilon-neighbourhood (SHREC paper
//! section 12), and the sampling pass it shares with the Hausdorff and RMS
//! distances.
//!
//! For a point p of a non-degenerate triangle of P, with d = d(p, Q):
//! angle(p) = min over the non-degenerate triangles t of Q within distance
//! eps + d of p of angle(n_p, n_t); the unoriented variant uses
//! min(angle, 180 - angle). The ball of radius eps + d always meets Q (the
//! "extended" neighbourhood), so angle(p) is always defined. The directed
//! distance P -> Q is the maximum of angle(p) over the sample points of every
//! triangle of P (the lim sup over the smooth points of the paper, which
//! avoids the edges where the normal jumps); the angle distance is the
//! maximum of the two directions. Section 13.3 also counts the triangles of
//! the output mesh whose angle exceeds 30, 40 and 50 degrees (we add 90).

use super::bvh::{Bvh, BvhTriangle};
use super::geom::{
    angle_between_unit_deg, for_each_sample, lattice_order, longest_edge, Prepared, TriClass, V3,
};
use rayon::prelude::*;
use shrec::Mesh;

/// Thresholds (degrees) of the triangle counts of section 13.3, plus 90.
pub const ANGLE_THRESHOLDS_DEG: [f64; 4] = [30.0, 40.0, 50.0, 90.0];

/// The angle distance between two meshes, with its pieces.
///
/// A value is NaN when it is undefined: P or Q has no non-degenerate
/// triangle (an empty set has no supremum worth reporting).
#[derive(Debug, Clone, PartialEq)]
pub struct AngleDistance {
    /// Oriented directed distance P -> Q, degrees.
    pub directed_pq_deg: f64,
    /// Oriented directed distance Q -> P, degrees.
    pub directed_qp_deg: f64,
    pub directed_pq_unoriented_deg: f64,
    pub directed_qp_unoriented_deg: f64,
    /// max(directed_pq_deg, directed_qp_deg): the angle distance of section 12.
    pub oriented_deg: f64,
    /// The unoriented angle distance of section 12.
    pub unoriented_deg: f64,
    /// Triangles of P whose oriented per-triangle angle exceeds 30 degrees.
    pub over_30: usize,
    pub over_40: usize,
    pub over_50: usize,
    pub over_90: usize,
    /// Oriented angle of each triangle of P (max over its samples), NaN for
    /// skipped (invalid or degenerate) triangles.
    pub per_triangle_deg: Vec<f64>,
    /// Unoriented angle of each triangle of P, NaN for skipped triangles.
    pub per_triangle_unoriented_deg: Vec<f64>,
}

/// The angle distance between `p` (the evaluated mesh) and `q` (the ideal
/// mesh) with the neighbourhood radius `eps_world` in world units (the
/// benchmark's eps = 0.01 of the rescaled unit cube times the longest side of
/// the grid's box; the rescale itself does not change angles).
pub fn angle_distance(p: &Mesh, q: &Mesh, eps_world: f64) -> AngleDistance {
    let pp = Prepared::new(p);
    let qq = Prepared::new(q);
    let (bp, bq) = rayon::join(|| bvh_of(&pp), || bvh_of(&qq));
    let pq = directed(&pp, &bq, eps_world, Pass::TriangleAngles);
    let qp = directed(&qq, &bp, eps_world, Pass::MaxAngle);
    AngleDistance::from_passes(pq, &qp)
}

impl AngleDistance {
    pub(crate) fn from_passes(pq: Directed, qp: &Directed) -> Self {
        let count = |thr: f64| pq.per_tri_o.iter().filter(|&&a| a > thr).count();
        let [t30, t40, t50, t90] = ANGLE_THRESHOLDS_DEG;
        AngleDistance {
            directed_pq_deg: pq.max_o,
            directed_qp_deg: qp.max_o,
            directed_pq_unoriented_deg: pq.max_u,
            directed_qp_unoriented_deg: qp.max_u,
            oriented_deg: max_or_nan(pq.max_o, qp.max_o),
            unoriented_deg: max_or_nan(pq.max_u, qp.max_u),
            over_30: count(t30),
            over_40: count(t40),
            over_50: count(t50),
            over_90: count(t90),
            per_triangle_deg: pq.per_tri_o,
            per_triangle_unoriented_deg: pq.per_tri_u,
        }
    }
}

/// max of two values, NaN if either is NaN (undefined stays undefined).
fn max_or_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// Max of the non-NaN values, NaN if there are none.
fn max_skip_nan(values: impl Iterator<Item = f64>) -> f64 {
    values
        .filter(|v| !v.is_nan())
        .fold(f64::NAN, |m, v| if m.is_nan() { v } else { m.max(v) })
}

/// The hierarchy over the non-degenerate triangles of a mesh.
pub(crate) fn bvh_of(prep: &Prepared) -> Bvh {
    let tris: Vec<BvhTriangle> = (0..prep.num_triangles())
        .into_par_iter()
        .filter(|&t| prep.class[t] == TriClass::Good)
        .map(|t| BvhTriangle {
            corners: prep.corners(t),
            normal: prep.normal[t],
            id: t as u32,
        })
        .collect();
    Bvh::build(tris)
}

/// Everything one sampling pass P -> Q measures.
#[derive(Debug)]
pub(crate) struct Directed {
    /// Per triangle of P: oriented and unoriented angle (NaN when skipped,
    /// or when angles were not requested).
    pub per_tri_o: Vec<f64>,
    pub per_tri_u: Vec<f64>,
    pub max_o: f64,
    pub max_u: f64,
    /// Largest distance from a sample or vertex of P to Q (world), NaN if P
    /// has nothing to sample or Q is empty.
    pub max_dist: f64,
    /// Area-weighted RMS of the sample distances (world), NaN without area.
    pub rms: f64,
}

/// The per-triangle result of [`directed`].
#[derive(Clone, Copy)]
struct TriangleResult {
    angle_o: f64,
    angle_u: f64,
    max_d2: f64,
    /// Area times the mean squared distance of the samples.
    weighted_d2: f64,
    area: f64,
}

const SKIPPED: TriangleResult = TriangleResult {
    angle_o: f64::NAN,
    angle_u: f64::NAN,
    max_d2: f64::NAN,
    weighted_d2: 0.0,
    area: 0.0,
};

/// Triangles are processed in Morton (Z-curve) order of their centroids, in
/// fixed blocks of this many, sequentially within a block: consecutive
/// queries are then close in space, so each starts from the answers of the
/// previous one and nearest-point queries go in packets. The order and the
/// blocks are functions of the mesh alone, not of the thread count, and so
/// are the results.
const BLOCK: usize = 32;

/// Points per nearest-point packet: small enough for a tight packet box.
const PACKET: usize = 4;

/// What a sampling pass measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Pass {
    /// Distances only (Hausdorff, RMS).
    Distances,
    /// Distances and the exact angle of every triangle (the output mesh:
    /// its triangles are counted against the thresholds).
    TriangleAngles,
    /// Distances and only the maximum angle (the ideal mesh's direction):
    /// a sample that cannot raise the maximum of its whole block stops
    /// early, far more often than against its own triangle's maximum.
    MaxAngle,
}

/// Spreads the low 21 bits of `x` to every third bit.
fn spread21(x: u64) -> u64 {
    let mut x = x & 0x1f_ffff;
    x = (x | (x << 32)) & 0x001f_0000_0000_ffff;
    x = (x | (x << 16)) & 0x001f_0000_ff00_00ff;
    x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
    x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
    x = (x | (x << 2)) & 0x1249_2492_4924_9249;
    x
}

/// `ids` sorted along the Z-curve of `point(id)` (ties by id, so the order
/// is a function of the input alone).
fn morton_sorted(ids: Vec<u32>, point: impl Fn(u32) -> V3 + Sync) -> Vec<u32> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &i in &ids {
        let c = point(i);
        for k in 0..3 {
            lo[k] = lo[k].min(c[k]);
            hi[k] = hi[k].max(c[k]);
        }
    }
    let ext = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let scale = if ext > 0.0 { 2_097_151.0 / ext } else { 0.0 };
    let mut keyed: Vec<(u64, u32)> = ids
        .into_par_iter()
        .map(|i| {
            let c = point(i);
            // In [0, 2^21 - 1] by construction; `as` saturates anyway.
            let q = |k: usize| ((c[k] - lo[k]) * scale) as u64;
            (
                spread21(q(0)) | (spread21(q(1)) << 1) | (spread21(q(2)) << 2),
                i,
            )
        })
        .collect();
    keyed.par_sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// State carried from one query to the next within a block.
struct BlockState {
    /// Best triangles of the previous ball query: indices into Q's
    /// hierarchy, tried first by the next one.
    oriented: Option<usize>,
    unoriented: Option<usize>,
    /// The worst sample so far (of the triangle, or of the block for
    /// [`Pass::MaxAngle`]): the squared chord |n - m|^2 of its best match and
    /// its angle in degrees. Samples are compared by chord, the quantity the
    /// ball query minimizes, which keeps its early stop exactly consistent
    /// with the maximum; the angle is computed from the normals themselves
    /// when the worst changes (accurate near 0 and 180).
    worst_o: (f64, f64),
    worst_u: (f64, f64),
}

const NONE_YET: (f64, f64) = (f64::NEG_INFINITY, f64::NAN);

/// Scratch buffers of a block, reused from triangle to triangle.
#[derive(Default)]
struct Scratch {
    samples: Vec<V3>,
    /// Index into the block of the triangle each sample belongs to.
    owner: Vec<u32>,
    nearest: Vec<(f64, usize)>,
}

/// Measures one block of triangles (indices into P, all `Good`).
fn measure_block(
    p: &Prepared,
    block: &[u32],
    q: &Bvh,
    eps_world: f64,
    pass: Pass,
    sc: &mut Scratch,
) -> Vec<(u32, TriangleResult)> {
    sc.samples.clear();
    sc.owner.clear();
    for (local, &t) in block.iter().enumerate() {
        let corners = p.corners(t as usize);
        let m = lattice_order(longest_edge(corners), eps_world);
        for_each_sample(corners, m, |s| {
            sc.samples.push(s);
            sc.owner.push(local as u32);
        });
    }
    // Nearest points, in packets of consecutive samples, each packet
    // starting from the last answer of the previous one.
    sc.nearest.clear();
    sc.nearest
        .resize(sc.samples.len(), (f64::INFINITY, usize::MAX));
    let mut hint: Option<usize> = None;
    for (pts, best) in sc.samples.chunks(PACKET).zip(sc.nearest.chunks_mut(PACKET)) {
        if let Some(h) = hint {
            for (s, b) in pts.iter().zip(best.iter_mut()) {
                *b = (q.triangle_dist2(*s, h), h);
            }
        }
        q.nearest_packet(pts, best);
        hint = best.last().map(|b| b.1).filter(|&i| i != usize::MAX);
    }
    let mut st = BlockState {
        oriented: None,
        unoriented: None,
        worst_o: NONE_YET,
        worst_u: NONE_YET,
    };
    let mut out = Vec::with_capacity(block.len());
    let mut k = 0;
    for (local, &t) in block.iter().enumerate() {
        let n = p.normal[t as usize];
        if pass == Pass::TriangleAngles {
            st.worst_o = NONE_YET;
            st.worst_u = NONE_YET;
        }
        let (mut max_d2, mut sum_d2, mut count) = (0.0f64, 0.0, 0usize);
        while k < sc.samples.len() && sc.owner[k] as usize == local {
            let (s, (d2, nearest)) = (sc.samples[k], sc.nearest[k]);
            k += 1;
            if nearest == usize::MAX {
                continue;
            }
            count += 1;
            max_d2 = max_d2.max(d2);
            sum_d2 += d2;
            if pass == Pass::Distances {
                continue;
            }
            let r = eps_world + d2.sqrt();
            // A sample whose best normal is at least as good as the worst
            // one so far cannot raise the maximum: its query may stop there.
            let stop = (st.worst_o.0, st.worst_u.0);
            let mut seeds = [nearest; 3];
            let mut ns = 1;
            for h in [st.oriented, st.unoriented].into_iter().flatten() {
                if !seeds[..ns].contains(&h) {
                    seeds[ns] = h;
                    ns += 1;
                }
            }
            if let Some(best) = q.best_normal_within(s, r * r, n, &seeds[..ns], stop) {
                st.oriented = Some(best.oriented_index);
                st.unoriented = Some(best.unoriented_index);
                if best.oriented_chord2 > st.worst_o.0 {
                    st.worst_o = (
                        best.oriented_chord2,
                        angle_between_unit_deg(n, best.oriented_normal),
                    );
                }
                if best.unoriented_chord2 > st.worst_u.0 {
                    st.worst_u = (
                        best.unoriented_chord2,
                        angle_between_unit_deg(n, best.unoriented_normal),
                    );
                }
            }
        }
        if count == 0 {
            out.push((t, SKIPPED));
            continue;
        }
        // For MaxAngle these are the block's running maxima: only their
        // maximum means something, which is all that pass reports.
        let (angle_o, angle_u) = match pass {
            Pass::Distances => (f64::NAN, f64::NAN),
            _ => (st.worst_o.1, st.worst_u.1),
        };
        let area = p.area[t as usize];
        out.push((
            t,
            TriangleResult {
                angle_o,
                angle_u,
                max_d2,
                weighted_d2: area * sum_d2 / count as f64,
                area,
            },
        ));
    }
    out
}

/// One pass over the triangles of P against the hierarchy of Q: angles (as
/// `pass` asks), directed Hausdorff over samples and vertices, area-weighted
/// RMS.
///
/// Parallel over fixed blocks; the per-triangle results are put back in
/// triangle order and reduced sequentially (sums) or with exact max, so the
/// result does not depend on the number of threads.
pub(crate) fn directed(p: &Prepared, q: &Bvh, eps_world: f64, pass: Pass) -> Directed {
    // A negative or NaN radius would square into a positive one: treat it
    // as 0 (the ball then holds the nearest triangles only).
    let eps_world = if eps_world >= 0.0 { eps_world } else { 0.0 };
    let nt = p.num_triangles();
    if q.is_empty() {
        return Directed {
            per_tri_o: vec![f64::NAN; nt],
            per_tri_u: vec![f64::NAN; nt],
            max_o: f64::NAN,
            max_u: f64::NAN,
            max_dist: f64::NAN,
            rms: f64::NAN,
        };
    }
    let good: Vec<u32> = (0..nt as u32)
        .filter(|&t| p.class[t as usize] == TriClass::Good)
        .collect();
    let order = morton_sorted(good, |t| {
        let [a, b, c] = p.corners(t as usize);
        [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0)
    });
    let measured: Vec<(u32, TriangleResult)> = order
        .par_chunks(BLOCK)
        .map_init(Scratch::default, |sc, block| {
            measure_block(p, block, q, eps_world, pass, sc)
        })
        .flatten_iter()
        .collect();
    let mut results = vec![SKIPPED; nt];
    for (t, r) in measured {
        results[t as usize] = r;
    }

    // Vertices (for the Hausdorff distance), in packets along the Z-curve.
    let referenced = p.referenced_vertices();
    let vertices: Vec<u32> = (0..p.pos.len() as u32)
        .filter(|&v| referenced[v as usize])
        .collect();
    let vertices = morton_sorted(vertices, |v| p.pos[v as usize]);
    let vertex_max_d2 = vertices
        .par_chunks(BLOCK)
        .map(|block| {
            let mut m = f64::NAN;
            let mut hint: Option<usize> = None;
            for chunk in block.chunks(PACKET) {
                let pts: Vec<V3> = chunk.iter().map(|&v| p.pos[v as usize]).collect();
                let mut best: Vec<(f64, usize)> = pts
                    .iter()
                    .map(|s| match hint {
                        Some(h) => (q.triangle_dist2(*s, h), h),
                        None => (f64::INFINITY, usize::MAX),
                    })
                    .collect();
                q.nearest_packet(&pts, &mut best);
                hint = best.last().map(|b| b.1).filter(|&i| i != usize::MAX);
                for b in &best {
                    if b.1 != usize::MAX {
                        m = max_or_first(m, b.0);
                    }
                }
            }
            m
        })
        .reduce(|| f64::NAN, max_or_first);

    let sample_max_d2 = max_skip_nan(results.iter().map(|r| r.max_d2));
    let max_d2 = max_or_first(vertex_max_d2, sample_max_d2);
    let (mut sum, mut area) = (0.0, 0.0);
    for r in &results {
        sum += r.weighted_d2;
        area += r.area;
    }
    let per_triangle = |f: fn(&TriangleResult) -> f64| -> Vec<f64> {
        if pass == Pass::TriangleAngles {
            results.iter().map(f).collect()
        } else {
            vec![f64::NAN; nt]
        }
    };
    Directed {
        max_o: max_skip_nan(results.iter().map(|r| r.angle_o)),
        max_u: max_skip_nan(results.iter().map(|r| r.angle_u)),
        per_tri_o: per_triangle(|r| r.angle_o),
        per_tri_u: per_triangle(|r| r.angle_u),
        max_dist: max_d2.sqrt(),
        rms: if area > 0.0 {
            (sum / area).sqrt()
        } else {
            f64::NAN
        },
    }
}

/// max of two values where NaN means "none yet".
fn max_or_first(a: f64, b: f64) -> f64 {
    if a.is_nan() {
        b
    } else if b.is_nan() {
        a
    } else {
        a.max(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unit square in z = 0 (two triangles), normal +z.
    fn square(z: f32, flip: bool) -> Mesh {
        let mut triangles = vec![[0, 1, 2], [0, 2, 3]];
        if flip {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        Mesh {
            positions: vec![[0.0, 0.0, z], [1.0, 0.0, z], [1.0, 1.0, z], [0.0, 1.0, z]],
            triangles,
            feature_kind: None,
        }
    }

    #[test]
    fn parallel_squares() {
        let a = angle_distance(&square(0.0, false), &square(0.5, false), 0.01);
        assert_eq!(a.oriented_deg, 0.0);
        assert_eq!(a.unoriented_deg, 0.0);
        let a = angle_distance(&square(0.0, false), &square(0.5, true), 0.01);
        assert_eq!(a.oriented_deg, 180.0);
        assert_eq!(a.unoriented_deg, 0.0);
        assert_eq!((a.over_30, a.over_90), (2, 2));
        assert_eq!(a.per_triangle_deg, vec![180.0, 180.0]);
    }

    #[test]
    fn empty_side_is_undefined() {
        let a = angle_distance(&square(0.0, false), &Mesh::default(), 0.01);
        assert!(a.oriented_deg.is_nan() && a.directed_pq_deg.is_nan());
        assert!(a.per_triangle_deg.iter().all(|x| x.is_nan()));
        let a = angle_distance(&Mesh::default(), &square(0.0, false), 0.01);
        assert!(a.oriented_deg.is_nan());
        assert!(a.per_triangle_deg.is_empty());
    }
}
