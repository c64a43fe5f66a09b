//! The one entry point: parameters, method choice, validation and statistics.

use crate::collapse::{collapse, remove_opposite_pairs, unmerged_positions};
use crate::corner_snap::snap_and_place_corners;
use crate::crease_repair::{repair_sharp_graph_keeping, CreaseRepairParams, TangentPlanes};
use crate::dual::{quads, triangulate, DualVertices};
use crate::error::{Error, Result};
use crate::features::{CubeState, IsoVertex, MergeMap, Selection};
use crate::flip::{flip_bad_edges, FlipParams};
use crate::folds::unfold;
use crate::grid::Grid;
use crate::isovert::{
    compute_isovertices, corners_to_containing_cubes_in_place, dual_contouring_positions,
    locate_isovertices, recompute_after_selection_in_place, IsovertParams,
};
use crate::lost_corners::{collapse_quads, reattach_lost_corners};
use crate::marching_cubes::marching_cubes;
use crate::merge::{merge, merge_mergesharp, MergeInput, MergeParams};
use crate::mesh::FeatureKind;
use crate::mesh::Mesh;
use crate::needles::{collapse_needles, NeedleParams};
use crate::orientation::Inside;
use crate::pinches::heal_pinches_from;
use crate::pockets::{remove_pockets, remove_pockets_from, Topology};
use crate::progress::Progress;
use crate::scan::CubeScan;
use crate::select::{select_feature_cubes, select_mergesharp, SelectParams};
use crate::volume::{Gradients, Volume};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Which extractor to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Marching Cubes: vertices on grid edges.
    Mc,
    /// Manifold Dual Marching Cubes with vertices at the centroid of the
    /// cube's edge crossings (section 10, no sharp-feature placement).
    DualMc,
    /// Plain dual contouring: one SVD vertex per cube (sections 6.1, 6.2),
    /// no selection or merging.
    Dc,
    /// MergeSharp as section 5 describes it: locations of sections 6.1 and
    /// 6.2 without swapping or plane locations, selection by distance to the
    /// centroid (Algorithm 1), each covered cube merged with the first
    /// selected cube covering it.
    MergeSharp,
    /// The SHREC algorithm, sections 6 to 10.
    #[default]
    Shrec,
}

impl Method {
    pub const ALL: [Method; 5] = [
        Method::Shrec,
        Method::Dc,
        Method::MergeSharp,
        Method::Mc,
        Method::DualMc,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Self::Mc => "mc",
            Self::DualMc => "dualmc",
            Self::Dc => "dc",
            Self::MergeSharp => "mergesharp",
            Self::Shrec => "shrec",
        }
    }

    /// Whether the method places vertices from gradients.
    pub fn needs_gradients(self) -> bool {
        matches!(self, Self::Dc | Self::MergeSharp | Self::Shrec)
    }
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Method::ALL
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| {
                let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
                format!(
                    "unknown method \"{s}\": expected one of {}",
                    names.join(", ")
                )
            })
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Extraction parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Params {
    pub isovalue: f64,
    pub method: Method,
    /// Which side is the solid; triangles face away from it.
    pub inside: Inside,
    /// The manifold rule of section 10 (complementary configurations for
    /// cube pairs sharing an ambiguous facet). On by default.
    pub manifold_rule: bool,
    /// Vertex locations and gradient selection (sections 6 and 9); its
    /// isovalue is taken from `isovalue` above.
    pub isovert: IsovertParams,
    /// Selection of feature cubes (section 7).
    pub select: SelectParams,
    /// Merging (section 8).
    pub merge: MergeParams,
    /// Edge flips after the collapse (SHREC only; see [`crate::flip`]).
    pub flip: FlipParams,
    /// Repairs of the sharp-edge graph after the fold flips: flips and
    /// collapses ([`crate::crease_repair`]) and truncated corners
    /// ([`crate::corner_snap`]); SHREC only.
    pub crease_repair: CreaseRepairParams,
    /// Needle edge collapses after the flips (SHREC only; see
    /// [`crate::needles`]).
    pub needles: NeedleParams,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            isovalue: 0.0,
            method: Method::default(),
            inside: Inside::Auto,
            manifold_rule: true,
            isovert: IsovertParams::default(),
            select: SelectParams::default(),
            merge: MergeParams::default(),
            flip: FlipParams::default(),
            crease_repair: CreaseRepairParams::default(),
            needles: NeedleParams::default(),
        }
    }
}

/// Counts and timings of one extraction.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    pub method: Method,
    /// The side that was taken as the solid (`Auto` resolved).
    pub inside: Inside,
    pub active_cubes: usize,
    /// Cubes switched to their complementary configuration by the manifold rule.
    pub complemented_cubes: usize,
    /// Active cubes whose location lies on a 0D (corner) or 1D (edge) feature (section 6.1).
    pub corner_cubes: usize,
    pub edge_cubes: usize,
    /// Feature cubes selected (section 7).
    pub selected_corner_cubes: usize,
    pub selected_edge_cubes: usize,
    /// Unselected cubes merged with a selected cube (section 8).
    pub merged_cubes: usize,
    /// Mesh edges flipped to remove folds and slivers ([`crate::flip`]).
    pub flipped_edges: usize,
    /// Sharp mesh edges at smooth vertices flipped ([`crate::crease_repair`]).
    pub crease_flips: usize,
    /// Smooth vertices collapsed into a neighbour ([`crate::crease_repair`]).
    pub crease_collapses: usize,
    /// Truncated corners merged into one corner vertex
    /// ([`crate::corner_snap`]).
    pub snapped_corners: usize,
    /// Edge vertices where three chains meet moved onto their corner
    /// ([`crate::corner_snap::place_misplaced_corners`]).
    pub placed_corners: usize,
    /// Corners placed on a neighbouring vertex because their own vertex
    /// lost every triangle ([`crate::lost_corners`]).
    pub lost_corners: usize,
    /// Vertices of folded triangles collapsed into a neighbour
    /// ([`crate::folds`]).
    pub unfolded_vertices: usize,
    /// Needle edges collapsed ([`crate::needles`]).
    pub collapsed_needles: usize,
    /// Pairs of opposite triangles on the same vertices removed
    /// ([`crate::collapse::remove_opposite_pairs`]).
    pub removed_fins: usize,
    /// Triangles of pockets removed, closed pieces folded flat against the
    /// surface ([`crate::pockets`]).
    pub removed_pockets: usize,
    /// Dual vertices whose target changed to repair a pinched edge or
    /// vertex ([`crate::pinches`]).
    pub healed_pinches: usize,
    pub vertices: usize,
    pub triangles: usize,
    /// Blocks the grid was cut into and their ghost layers on each side
    /// ([`crate::blocks`]); 0 for a whole-grid run. A blocked run keeps
    /// only the counts above that the blocks share without double counting
    /// (active cubes, vertices, triangles); the others stay 0.
    #[serde(default)]
    pub blocks: usize,
    #[serde(default)]
    pub block_halo: usize,
    /// Wall time of each stage in seconds, in the order they ran.
    pub stage_seconds: Vec<(String, f64)>,
    pub total_seconds: f64,
}

/// The mesh and what it took to make it.
#[derive(Debug, Clone)]
pub struct Extraction {
    pub mesh: Mesh,
    pub stats: Stats,
}

struct Stages<'a> {
    progress: &'a mut dyn Progress,
    stats: Stats,
    last: Instant,
    start: Instant,
}

impl Stages<'_> {
    /// Close the stage that just ran and tell the host; stop when it asks to.
    fn done(&mut self, stage: &str, fraction: f64) -> Result<()> {
        let now = Instant::now();
        self.stats
            .stage_seconds
            .push((stage.to_string(), (now - self.last).as_secs_f64()));
        self.last = now;
        if self.progress.report(stage, fraction) {
            Ok(())
        } else {
            Err(Error::Cancelled)
        }
    }
}

/// The intermediate results of one SHREC or MergeSharp run, for diagnosis
/// tools that need to say which cube, selection or merge made a triangle.
/// Arrays are indexed like their stage's: by active cube (`scan.active`
/// order) or by full-resolution dual vertex.
#[derive(Debug)]
pub struct SharpTrace {
    pub dual: DualVertices,
    pub isov: Vec<IsoVertex>,
    pub selection: Selection,
    pub merge: MergeMap,
    /// Unit-grid position of each dual vertex before merging (what merging reads).
    pub unmerged: Vec<[f64; 3]>,
    /// Dual vertex -> the dual vertex it collapses to (section 10).
    pub vertex_map: Vec<u32>,
    /// Final positions in unit-grid coordinates, by dual vertex.
    pub unit_positions: Vec<[f64; 3]>,
    /// Triangles over dual vertex ids, before unused vertices are dropped.
    pub triangles: Vec<[u32; 3]>,
}

/// [`extract`] for SHREC and MergeSharp, also returning the stages' results.
pub fn extract_traced(
    volume: &Volume,
    gradients: Option<&Gradients>,
    params: &Params,
    progress: &mut dyn Progress,
) -> Result<(Extraction, SharpTrace)> {
    let mut trace = None;
    let out = extract_inner(volume, gradients, params, progress, Some(&mut trace))?;
    let trace = trace.ok_or(Error::NoTrace {
        method: params.method.name(),
    })?;
    Ok((out, trace))
}

/// Extract the isosurface of `volume` at `params.isovalue`.
///
/// Fails with a message naming the problem on non-finite scalars, an isovalue
/// outside the data range, an empty surface, a gradient array of the wrong
/// size, or when `progress` asks to stop. Gradients may be missing at any
/// vertex, all of them included (reliable gradients of a small solid that
/// is all edges are): the vertex locations then fall back to the cube's
/// edge points. Gradients a user gives are checked with
/// [`Gradients::check_usable`] where they enter.
pub fn extract(
    volume: &Volume,
    gradients: Option<&Gradients>,
    params: &Params,
    progress: &mut dyn Progress,
) -> Result<Extraction> {
    extract_inner(volume, gradients, params, progress, None)
}

fn extract_inner(
    volume: &Volume,
    gradients: Option<&Gradients>,
    params: &Params,
    progress: &mut dyn Progress,
    trace: Option<&mut Option<SharpTrace>>,
) -> Result<Extraction> {
    let start = Instant::now();
    let iso = params.isovalue;
    if !iso.is_finite() {
        return Err(Error::NonFiniteIsovalue { value: iso });
    }
    if let Some(g) = gradients {
        if g.len() != volume.grid().num_vertices() {
            return Err(Error::WrongLength {
                what: "gradient array",
                got: g.len(),
                expected: volume.grid().num_vertices(),
            });
        }
    }
    if params.method.needs_gradients() && gradients.is_none() {
        return Err(Error::MissingGradients {
            method: params.method.name(),
        });
    }
    // The scan reads the scalars' range in the same pass; it is checked
    // before anything else looks at the scan.
    let (scan, range) = CubeScan::new_with_range(volume, iso);
    check_isovalue(iso, range?)?;
    let mut stages = Stages {
        progress,
        stats: Stats {
            method: params.method,
            ..Stats::default()
        },
        last: start,
        start,
    };
    let inside = params.inside.resolve(volume, iso);
    stages.stats.inside = inside;
    // Table cycles face toward increasing values, which is outward when the
    // solid lies below the isovalue.
    let face_positive = inside != Inside::Above;

    if scan.active.is_empty() {
        return Err(Error::EmptySurface { value: iso });
    }
    stages.stats.active_cubes = scan.active.len();
    stages.done("active cubes", 0.3)?;

    let mesh = if params.method == Method::Mc {
        let mesh = marching_cubes(volume, &scan, iso, face_positive)?;
        stages.done("marching cubes", 1.0)?;
        mesh
    } else {
        dual_mesh(
            volume,
            gradients,
            &scan,
            params,
            face_positive,
            &mut stages,
            trace,
        )?
        .compact()?
    };
    if mesh.triangles.is_empty() {
        return Err(Error::EmptySurface { value: iso });
    }
    stages.stats.vertices = mesh.num_vertices();
    stages.stats.triangles = mesh.num_triangles();
    stages.stats.total_seconds = stages.start.elapsed().as_secs_f64();
    Ok(Extraction {
        mesh,
        stats: stages.stats,
    })
}

/// The isovalue must lie within the scalars' range `(lo, hi)`.
pub(crate) fn check_isovalue(iso: f64, (lo, hi): (f32, f32)) -> Result<()> {
    if iso < f64::from(lo) || iso > f64::from(hi) {
        return Err(Error::IsovalueOutOfRange {
            value: iso,
            min: f64::from(lo),
            max: f64::from(hi),
        });
    }
    Ok(())
}

/// The mesh of a dual method (every method but Marching Cubes) over dual
/// vertex ids.
fn dual_mesh(
    volume: &Volume,
    gradients: Option<&Gradients>,
    scan: &CubeScan,
    params: &Params,
    face_positive: bool,
    stages: &mut Stages,
    trace: Option<&mut Option<SharpTrace>>,
) -> Result<RawMesh> {
    let iso = params.isovalue;
    Ok(match params.method {
        Method::Mc => {
            return Err(Error::NotDual {
                method: params.method.name(),
            })
        }
        Method::DualMc => {
            let dv = DualVertices::new(volume.grid(), scan, params.manifold_rule)?;
            stages.stats.complemented_cubes = dv.flipped.iter().filter(|&&f| f).count();
            let positions = dv.centroids(volume, scan, iso);
            stages.done("vertex locations", 0.6)?;
            let polys = quads(volume, scan, &dv);
            let triangles = triangulate(&polys, &positions, !face_positive);
            stages.done("quadrilaterals", 1.0)?;
            RawMesh::new(scan, &dv, positions, triangles, None)
        }
        Method::Shrec | Method::MergeSharp => {
            let gradients = gradients.ok_or(Error::MissingGradients {
                method: params.method.name(),
            })?;
            sharp(
                volume,
                gradients,
                scan,
                params,
                face_positive,
                stages,
                trace,
            )?
        }
        Method::Dc => {
            let dv = DualVertices::new(volume.grid(), scan, params.manifold_rule)?;
            stages.stats.complemented_cubes = dv.flipped.iter().filter(|&&f| f).count();
            let isovert = IsovertParams {
                isovalue: iso,
                ..params.isovert.clone()
            };
            let gradients = gradients.ok_or(Error::MissingGradients { method: "dc" })?;
            let positions = dual_contouring_positions(volume, gradients, scan, &dv, &isovert)?;
            stages.done("vertex locations", 0.6)?;
            let polys = quads(volume, scan, &dv);
            let triangles = triangulate(&polys, &positions, !face_positive);
            stages.done("quadrilaterals", 1.0)?;
            RawMesh::new(scan, &dv, positions, triangles, None)
        }
    })
}

/// One window's share of a blocked extraction ([`crate::blocks`]): the
/// mesh of a dual method on the held layers of `volume`, over dual vertex
/// ids with their keys, and the stage timings. The caller has checked the
/// whole volume (finite scalars, isovalue in range, gradients present when
/// the method needs them) and resolved `params.inside`; a window without
/// active cubes gives an empty mesh.
pub(crate) fn extract_window(
    volume: &Volume,
    gradients: Option<&Gradients>,
    params: &Params,
    progress: &mut dyn Progress,
) -> Result<(RawMesh, Stats)> {
    let start = Instant::now();
    let mut stages = Stages {
        progress,
        stats: Stats {
            method: params.method,
            inside: params.inside,
            ..Stats::default()
        },
        last: start,
        start,
    };
    let face_positive = params.inside != Inside::Above;
    let scan = CubeScan::new(volume, params.isovalue);
    stages.stats.active_cubes = scan.active.len();
    stages.done("active cubes", 0.3)?;
    let raw = if scan.active.is_empty() {
        RawMesh::default()
    } else {
        dual_mesh(
            volume,
            gradients,
            &scan,
            params,
            face_positive,
            &mut stages,
            None,
        )?
    };
    stages.stats.total_seconds = stages.start.elapsed().as_secs_f64();
    Ok((raw, stages.stats))
}

/// SHREC (section 6 to 10) or MergeSharp (section 5): locations, selection,
/// merging, then the full-resolution quadrilaterals collapsed through the
/// merge map (section 10).
fn sharp(
    volume: &Volume,
    gradients: &Gradients,
    scan: &CubeScan,
    params: &Params,
    face_positive: bool,
    stages: &mut Stages,
    trace: Option<&mut Option<SharpTrace>>,
) -> Result<RawMesh> {
    let grid = volume.grid();
    let shrec = params.method == Method::Shrec;
    let dv = DualVertices::new(grid, scan, params.manifold_rule)?;
    stages.stats.complemented_cubes = dv.flipped.iter().filter(|&&f| f).count();
    let isovert = IsovertParams {
        isovalue: params.isovalue,
        ..params.isovert.clone()
    };
    let isov = if shrec {
        locate_isovertices(volume, gradients, scan, &isovert)?
    } else {
        compute_isovertices(volume, gradients, scan, &isovert)?
    };
    stages.stats.corner_cubes = isov
        .iter()
        .filter(|v| v.kind == FeatureKind::Corner)
        .count();
    stages.stats.edge_cubes = isov.iter().filter(|v| v.kind == FeatureKind::Edge).count();
    stages.done("vertex locations", 0.4)?;

    let mut isov = isov;
    if shrec {
        corners_to_containing_cubes_in_place(grid, scan, &mut isov);
    }
    let selection = if shrec {
        select_feature_cubes(grid, scan, &isov, &params.select)
    } else {
        select_mergesharp(grid, scan, &isov, &params.select)
    };
    if shrec {
        recompute_after_selection_in_place(grid, scan, &mut isov, &selection, &isovert);
    }
    let isov = isov;
    for &a in &selection.order {
        match isov[a as usize].kind {
            FeatureKind::Corner => stages.stats.selected_corner_cubes += 1,
            _ => stages.stats.selected_edge_cubes += 1,
        }
    }
    stages.done("selection", 0.55)?;

    let own_centroids: Vec<[f64; 3]> = dv
        .centroids(volume, scan, params.isovalue)
        .into_iter()
        .map(|p| grid.world_to_grid(p))
        .collect();
    let unmerged = unmerged_positions(
        grid,
        &dv,
        &scan.active,
        &isov,
        &selection,
        &own_centroids,
        params.isovert.unmerged_reach_outside,
    );
    let input = MergeInput {
        grid,
        scan,
        dual: &dv,
        isov: &isov,
        selection: &selection,
        vertex_positions: &unmerged,
    };
    // The quadrilaterals depend only on the dual vertices: they are made
    // while merging runs, on a thread its slabs leave idle.
    let (map, full_quads) = rayon::join(
        || {
            if shrec {
                merge(&input, &params.merge)
            } else {
                merge_mergesharp(&input)
            }
        },
        || quads(volume, scan, &dv),
    );
    let mut merged = vec![false; scan.active.len()];
    for (v, t) in map.vertex_target.iter().enumerate() {
        let a = dv.vertex_cube[v] as usize;
        merged[a] |= t.is_some() && selection.state[a] != CubeState::Selected;
    }
    stages.stats.merged_cubes = merged.iter().filter(|&&m| m).count();
    stages.done("merging", 0.8)?;

    let (mut vertex_map, mut unit_positions, mut kinds) = collapse(&dv, &isov, &map, &unmerged);
    let mut positions: Vec<[f64; 3]> = unit_positions
        .iter()
        .map(|&p| grid.grid_to_world(p))
        .collect();
    let mut triangles = collapse_quads(&full_quads, &vertex_map, &positions, !face_positive);
    stages.done("quadrilaterals", 0.85)?;
    if shrec {
        stages.stats.removed_fins = remove_opposite_pairs(&mut triangles) / 2;
        // The pinch repair starts from what the pocket removal found when
        // it removed nothing.
        let topology = Topology::new(&triangles);
        stages.stats.removed_pockets = remove_pockets_from(&mut triangles, &positions, &topology);
        stages.stats.healed_pinches = heal_pinches_from(
            &full_quads,
            &mut vertex_map,
            &positions,
            &mut triangles,
            !face_positive,
            (stages.stats.removed_pockets == 0).then_some(&topology),
        );
        // Whether the mesh is manifold and, after this, changed by flips
        // only (which keep every edge at two triangles and every vertex at
        // one fan: the new edge must not exist yet), so that the pocket
        // removal at the end has nothing to do.
        let mut only_flipped = topology.is_manifold() && stages.stats.healed_pinches == 0;
        drop(topology);
        if let Some(r) = reattach_lost_corners(
            grid,
            scan,
            &dv,
            &isov,
            &selection,
            &map,
            &full_quads,
            &mut vertex_map,
            &triangles,
            &positions,
            &kinds,
            !face_positive,
        ) {
            triangles = r.triangles;
            stages.stats.removed_fins = r.removed_fins;
            stages.stats.lost_corners = r.corners;
            only_flipped = false;
        }
        stages.done("pinches and lost corners", 0.88)?;
        stages.stats.flipped_edges = flip_bad_edges(&mut triangles, &positions, &params.flip);
        stages.done("edge flips", 0.9)?;
        // The tangent plane of each unmerged vertex of a single-vertex cube
        // (a cube with several vertices has no one plane).
        let normals: Vec<Option<[f64; 3]>> = (0..dv.num_vertices())
            .map(|v| {
                let a = dv.vertex_cube[v] as usize;
                let single = dv.vertices_of(a).len() == 1;
                (map.vertex_target[v].is_none() && single)
                    .then_some(isov[a].normal)
                    .flatten()
            })
            .collect();
        let graph;
        (
            stages.stats.crease_flips,
            stages.stats.crease_collapses,
            graph,
        ) = repair_sharp_graph_keeping(
            &mut triangles,
            &positions,
            &kinds,
            TangentPlanes::new(&normals, &positions),
            &params.crease_repair,
        );
        stages.done("sharp-graph repair", 0.93)?;
        (stages.stats.snapped_corners, stages.stats.placed_corners) = snap_and_place_corners(
            &mut triangles,
            &mut positions,
            &mut kinds,
            &params.crease_repair,
            graph,
        );
        if params.flip.enabled {
            let lines = edge_lines(grid, &dv, &isov, &kinds);
            stages.stats.unfolded_vertices = unfold(
                &mut triangles,
                &positions,
                &kinds,
                &lines,
                params.flip.fold_angle_deg.to_radians().cos(),
                params.crease_repair.cos_sharp(),
                params.crease_repair.min_angle_deg.to_radians().cos(),
            );
        }
        stages.done("corners and folds", 0.96)?;
        let n = collapse_needles(&mut triangles, &mut positions, &kinds, &params.needles);
        only_flipped &= n == 0
            && stages.stats.crease_collapses == 0
            && stages.stats.snapped_corners == 0
            && stages.stats.placed_corners == 0
            && stages.stats.unfolded_vertices == 0;
        if !only_flipped {
            stages.stats.removed_pockets += remove_pockets(&mut triangles, &positions);
        }
        if n > 0 || stages.stats.snapped_corners > 0 || stages.stats.placed_corners > 0 {
            unit_positions = positions.iter().map(|&p| grid.world_to_grid(p)).collect();
        }
        stages.stats.collapsed_needles = n;
        stages.done("needles", 1.0)?;
    }
    let mesh_triangles = if trace.is_some() {
        triangles.clone()
    } else {
        std::mem::take(&mut triangles)
    };
    let mesh = RawMesh::new(scan, &dv, positions, mesh_triangles, Some(kinds));
    if let Some(slot) = trace {
        *slot = Some(SharpTrace {
            dual: dv,
            isov,
            selection,
            merge: map,
            unmerged,
            vertex_map,
            unit_positions,
            triangles,
        });
    }
    Ok(mesh)
}

/// The world direction of the sharp line of each edge vertex (section 6.1),
/// indexed like the merged positions: a vertex that stands for a selected
/// cube is that cube's first dual vertex. Lines are kept in unit-grid
/// terms; scaling by the spacing turns a direction into world terms.
fn edge_lines(
    grid: &Grid,
    dv: &DualVertices,
    isov: &[IsoVertex],
    kinds: &[FeatureKind],
) -> Vec<Option<[f64; 3]>> {
    let sp = grid.spacing();
    kinds
        .iter()
        .enumerate()
        .map(|(v, &kind)| {
            (kind == FeatureKind::Edge)
                .then(|| isov[dv.vertex_cube[v] as usize].sharp_line)
                .flatten()
                .map(|l| std::array::from_fn(|a| l.dir[a] * sp[a]))
        })
        .collect()
}

/// A mesh over dual vertex ids (section 10) before unused vertices are
/// dropped, with each vertex's key: its cube id times
/// [`KEY_VERTICES_PER_CUBE`] plus its place among the cube's vertices. Keys
/// name a vertex the same way in the whole grid and in any window of it.
#[derive(Debug, Clone, Default)]
pub(crate) struct RawMesh {
    pub positions: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
    pub kinds: Option<Vec<FeatureKind>>,
    pub keys: Vec<u64>,
}

/// More than any cube has vertices (the table's entries have at most four).
pub(crate) const KEY_VERTICES_PER_CUBE: u64 = 4;

impl RawMesh {
    fn new(
        scan: &CubeScan,
        dv: &DualVertices,
        positions: Vec<[f64; 3]>,
        triangles: Vec<[u32; 3]>,
        kinds: Option<Vec<FeatureKind>>,
    ) -> Self {
        let keys = (0..dv.vertex_cube.len())
            .map(|v| {
                let a = dv.vertex_cube[v] as usize;
                scan.active[a] as u64 * KEY_VERTICES_PER_CUBE
                    + u64::from(v as u32 - dv.first_vertex[a])
            })
            .collect();
        Self {
            positions,
            triangles,
            kinds,
            keys,
        }
    }

    /// The mesh of the used vertices in the canonical order of
    /// [`canonical_triangle`].
    fn compact(self) -> Result<Mesh> {
        // Dual vertex ids increase with keys (active cubes are sorted, a
        // cube's vertices are numbered in order), so ids order like keys.
        use rayon::prelude::*;
        let mut triangles: Vec<[u32; 3]> = self
            .triangles
            .par_iter()
            .map(|&t| canonical_triangle(t))
            .collect();
        triangles.par_sort_unstable();
        let mut new_id = vec![u32::MAX; self.positions.len()];
        for t in &triangles {
            for &v in t {
                new_id[v as usize] = 0;
            }
        }
        let mut out_pos = Vec::new();
        let mut out_kind = Vec::new();
        for (v, id) in new_id.iter_mut().enumerate() {
            if *id == 0 {
                *id = out_pos.len() as u32;
                let p = self.positions[v];
                out_pos.push([p[0] as f32, p[1] as f32, p[2] as f32]);
                if let Some(k) = &self.kinds {
                    out_kind.push(k[v]);
                }
            }
        }
        if out_pos.len() > u32::MAX as usize {
            return Err(Error::TooManyVertices {
                count: out_pos.len(),
            });
        }
        triangles
            .par_iter_mut()
            .for_each(|t| *t = t.map(|v| new_id[v as usize]));
        Ok(Mesh {
            positions: out_pos,
            triangles,
            feature_kind: self.kinds.is_some().then_some(out_kind),
        })
    }
}

/// A triangle turned (keeping its orientation) so that its smallest vertex
/// comes first. Meshes list vertices by increasing key and triangles
/// sorted by their turned vertex keys: an order that any block of the grid
/// can produce for its own triangles, which is what makes blocked output
/// identical to the whole grid's ([`crate::blocks`]).
pub(crate) fn canonical_triangle<T: Ord + Copy>(t: [T; 3]) -> [T; 3] {
    if t[0] <= t[1] && t[0] <= t[2] {
        t
    } else if t[1] <= t[2] {
        [t[1], t[2], t[0]]
    } else {
        [t[2], t[0], t[1]]
    }
}
