//! Metrics of the benchmark (SHREC paper sections 12 and 13.3;
//! `spec/benchmark.md`, "Metrics"): the angle distance in the extended
//! epsilon-neighbourhood, the sharp-edge degree test, mesh validity, and
//! Hausdorff and RMS distances to the ideal mesh.
//!
//! [`evaluate`] computes everything for one output mesh against its ideal
//! mesh and returns a [`Report`] whose field names are those of the
//! benchmark's JSON. The pieces are public on their own: [`validity`],
//! [`degree_test`], [`angle_distance`], [`distances`], and the [`bvh`] the
//! distance queries run on.
//!
//! Inputs may be hostile (NaN coordinates, indices out of range, repeated
//! indices, empty meshes): nothing panics; such triangles are counted in
//! [`Report::invalid_triangles`] and skipped by every metric. All passes are
//! parallel with rayon and give the same result for any number of threads.

pub mod angle;
pub mod bvh;
pub mod degree;
pub mod distance;
mod geom;
mod topology;
pub mod validity;

pub use angle::{angle_distance, AngleDistance, ANGLE_THRESHOLDS_DEG};
pub use degree::{degree_test, dihedral_deg, DegreeStats, SHARP_DIHEDRAL_DEG};
pub use distance::{distances, distances_with_eps};
pub use geom::V3;
pub use validity::{grid_boundary, validity, GridBoundary, Validity, GRID_BOUNDARY_MARGIN_CUBES};

use geom::Prepared;
use serde::{Deserialize, Serialize};
use shrec::Mesh;
use topology::EdgeTable;

/// The paper's epsilon (section 13.3): 0.01 of the rescaled unit cube, about
/// two cube sizes on the 150^3 to 200^3 grids.
pub const DEFAULT_EPS: f64 = 0.01;

/// How to evaluate a mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalOptions {
    /// Neighbourhood radius of the angle distance in the rescaled frame where
    /// `bounds` fits the unit cube (section 13.3: 0.01).
    pub eps: f64,
    /// World bounding box of the grid, which the rescale maps into the unit
    /// cube (scale = 1 / its longest side). `None`: the bounding box of the
    /// ideal mesh, or of the mesh without an ideal mesh.
    pub bounds: Option<([f64; 3], [f64; 3])>,
    /// World length of one grid cube: Hausdorff and RMS are reported in cube
    /// units. A non-positive or non-finite value is taken as 1.
    pub cube_size: f64,
    /// Sharp-edge threshold of the degree test (section 13.3: 140 degrees).
    pub sharp_dihedral_deg: f64,
    /// Expected number of vertices of degree other than 2 in the sharp
    /// skeleton: Some(20) for TwoCubes, Some(0) for the others; `None` is
    /// treated as Some(0) (degree errors = N).
    pub expected_corners: Option<usize>,
}

impl Default for EvalOptions {
    fn default() -> Self {
        EvalOptions {
            eps: DEFAULT_EPS,
            bounds: None,
            cube_size: 1.0,
            sharp_dihedral_deg: SHARP_DIHEDRAL_DEG,
            expected_corners: None,
        }
    }
}

/// Everything measured on one mesh. The field names are relied on by the
/// JSON of `spec/benchmark.md` ("Machine-readable results"): keep them.
/// Values that need an ideal mesh are `None` without one, and `None` when
/// undefined (a mesh without a single non-degenerate triangle).
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct Report {
    pub vertices: usize,
    pub triangles: usize,
    /// N of section 13.3: vertices of the sharp skeleton of degree != 2.
    pub sharp_vertices_degree_not_2: usize,
    /// |N - expected_corners|.
    pub degree_errors: usize,
    /// Vertices of degree 3 in the sharp skeleton (TwoCubes' corners).
    pub sharp_vertices_degree_3: usize,
    /// Edges of the sharp skeleton.
    pub sharp_edges: usize,
    pub angle_distance_oriented_deg: Option<f64>,
    pub angle_distance_unoriented_deg: Option<f64>,
    pub triangles_over_30_deg: Option<usize>,
    pub triangles_over_40_deg: Option<usize>,
    pub triangles_over_50_deg: Option<usize>,
    pub triangles_over_90_deg: Option<usize>,
    pub non_manifold_edges: usize,
    pub non_manifold_vertices: usize,
    pub boundary_edges: usize,
    pub orientation_errors: usize,
    pub degenerate_triangles: usize,
    pub min_angle_deg: f64,
    pub triangles_under_1_deg: usize,
    pub triangles_under_4_deg: usize,
    pub hausdorff_cubes: Option<f64>,
    pub rms_cubes: Option<f64>,
    /// Out-of-range or repeated indices or non-finite corners.
    pub invalid_triangles: usize,
    /// Vertices with a NaN or infinite coordinate.
    pub non_finite_vertices: usize,
    /// Signed enclosed volume (world units cubed) of a closed manifold
    /// mesh: positive when it faces outward. None when the mesh is open or
    /// non-manifold, where a signed volume means nothing.
    #[serde(default)]
    pub enclosed_volume: Option<f64>,
}

/// Longest side of a box, 1 when there is no usable box (no vertices, a
/// single point, or non-finite bounds), so that eps stays meaningful.
pub(crate) fn longest_side(bbox: Option<(V3, V3)>) -> f64 {
    let side = bbox
        .map(|(lo, hi)| (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max))
        .unwrap_or(0.0);
    if side.is_finite() && side > 0.0 {
        side
    } else {
        1.0
    }
}

fn defined(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Evaluates `mesh` (the output of an extractor) against `ideal` (the ideal
/// mesh of section 13.3) with the benchmark's metrics.
///
/// The rescale of section 13.3 maps `opts.bounds` to the unit cube; it is
/// uniform, so angles are unchanged and the only thing it affects is the
/// neighbourhood radius: eps_world = eps * longest side of the box. We
/// therefore measure in world coordinates with that radius.
pub fn evaluate(mesh: &Mesh, ideal: Option<&Mesh>, opts: &EvalOptions) -> Report {
    let p = Prepared::new(mesh);
    let q = ideal.map(Prepared::new);
    let table = EdgeTable::new(&p);
    let v = validity::validity_prepared(&p, &table);
    let d = degree::degree_prepared(&p, &table, opts.sharp_dihedral_deg);
    let n = d.vertices_degree_not_2;
    let mut report = Report {
        vertices: v.vertices,
        triangles: v.triangles,
        sharp_vertices_degree_not_2: n,
        degree_errors: n.abs_diff(opts.expected_corners.unwrap_or(0)),
        sharp_vertices_degree_3: d.vertices_degree_3,
        sharp_edges: d.sharp_edges,
        non_manifold_edges: v.non_manifold_edges,
        non_manifold_vertices: v.non_manifold_vertices,
        boundary_edges: v.boundary_edges,
        orientation_errors: v.orientation_errors,
        degenerate_triangles: v.degenerate_triangles,
        min_angle_deg: v.min_angle_deg,
        triangles_under_1_deg: v.triangles_under_1_deg,
        triangles_under_4_deg: v.triangles_under_4_deg,
        invalid_triangles: v.invalid_triangles,
        non_finite_vertices: v.non_finite_vertices,
        enclosed_volume: (v.boundary_edges == 0 && v.non_manifold_edges == 0 && v.triangles > 0)
            .then_some(v.signed_volume),
        ..Report::default()
    };
    let Some(q) = q else {
        return report;
    };
    let bbox = match opts.bounds {
        Some(b) => Some(b),
        None => q.bbox().or_else(|| p.bbox()),
    };
    let eps_world = opts.eps * longest_side(bbox);
    let (bp, bq) = rayon::join(|| angle::bvh_of(&p), || angle::bvh_of(&q));
    let pq = angle::directed(&p, &bq, eps_world, angle::Pass::TriangleAngles);
    let qp = angle::directed(&q, &bp, eps_world, angle::Pass::MaxAngle);
    let cube = if opts.cube_size.is_finite() && opts.cube_size > 0.0 {
        opts.cube_size
    } else {
        1.0
    };
    let hausdorff = if pq.max_dist.is_nan() || qp.max_dist.is_nan() {
        f64::NAN
    } else {
        pq.max_dist.max(qp.max_dist)
    };
    report.hausdorff_cubes = defined(hausdorff / cube);
    report.rms_cubes = defined(pq.rms / cube);
    let a = AngleDistance::from_passes(pq, &qp);
    report.angle_distance_oriented_deg = defined(a.oriented_deg);
    report.angle_distance_unoriented_deg = defined(a.unoriented_deg);
    if report.angle_distance_oriented_deg.is_some() {
        report.triangles_over_30_deg = Some(a.over_30);
        report.triangles_over_40_deg = Some(a.over_40);
        report.triangles_over_50_deg = Some(a.over_50);
        report.triangles_over_90_deg = Some(a.over_90);
    }
    report
}
