//! The state of one merge run (the map being built) and the grid queries the
//! tests need: neighbours, the four cubes around a grid edge, connection.

use super::{MergeInput, MergeParams};
use crate::cube::{corner_offset, edge_corners, edge_id};
use crate::features::CubeState;
use crate::mesh::FeatureKind;
use crate::table::ConfigEntry;
use std::collections::{HashMap, HashSet};
use std::hash::{BuildHasherDefault, Hasher};
use std::sync::OnceLock;

/// A small multiplicative hasher for the integer keys of the merge state
/// (lookups only: no result depends on iteration order).
#[derive(Debug, Default, Clone, Copy)]
pub(super) struct FxHasher(u64);

impl FxHasher {
    #[inline]
    fn add(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
}

impl Hasher for FxHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.add(u64::from(b));
        }
    }
    fn write_u32(&mut self, i: u32) {
        self.add(u64::from(i));
    }
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }
    fn write_i64(&mut self, i: i64) {
        self.add(i as u64);
    }
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

pub(super) type FxMap<K, V> = HashMap<K, V, BuildHasherDefault<FxHasher>>;
pub(super) type FxSet<K> = HashSet<K, BuildHasherDefault<FxHasher>>;

/// Integer cube coordinates (signed, so offsets may leave the grid).
pub(super) type Coords = [i64; 3];

/// Offsets of the 6 cubes sharing a facet, in the order -x, +x, -y, +y, -z, +z.
pub(super) const FACET_OFFSETS: [Coords; 6] = [
    [-1, 0, 0],
    [1, 0, 0],
    [0, -1, 0],
    [0, 1, 0],
    [0, 0, -1],
    [0, 0, 1],
];

/// Offsets of the 12 cubes sharing only an edge.
pub(super) const EDGE_OFFSETS: [Coords; 12] = [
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
];

/// Offsets of the 8 cubes sharing only a vertex.
pub(super) const VERTEX_OFFSETS: [Coords; 8] = [
    [-1, -1, -1],
    [1, -1, -1],
    [-1, 1, -1],
    [1, 1, -1],
    [-1, -1, 1],
    [1, -1, 1],
    [-1, 1, 1],
    [1, 1, 1],
];

/// The 26 neighbours by adjacency class: facet, edge, vertex (the order of 8.1).
pub(super) const NEIGHBOUR_CLASSES: [&[Coords]; 3] =
    [&FACET_OFFSETS, &EDGE_OFFSETS, &VERTEX_OFFSETS];

/// Side of the buckets of the spatial hash of selected cubes.
const BUCKET: i64 = 5;

/// What a pass step for selected cube `c` reads depends only on merges into
/// selected cubes within this cube distance of `c`: its candidates lie within
/// 2 of `c`, the tests read the map within 1 of a candidate, and a merged cube
/// lies within 2 of its selected cube (so the selected cubes connected to a
/// candidate, whose links test 2 reads, lie within 3 of it).
const DEPENDENCY_RADIUS: i64 = 5;

/// The pass steps, for remembering when each last ran for a selected cube.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(super) enum Step {
    Facet,
    Edge,
    Vertex,
    Pair,
    VertexPair,
    Triple,
    BoundarySingle,
    BoundaryPair,
    NearLine,
}

/// The four cubes around one grid edge, in counter-clockwise order about the
/// edge's axis (the order of [`crate::dual::quads`]), rotated so that slot 0
/// is the cube the ring was asked for.
#[derive(Debug, Clone, Copy)]
pub(super) struct Ring {
    pub axis: usize,
    /// Active index per slot; `None` outside the grid or for an inactive cube.
    pub cubes: [Option<u32>; 4],
    /// The grid edge's local edge id in each slot's cube.
    pub edges: [usize; 4],
    /// Offset of each slot's cube from the cube in slot 0.
    pub offsets: [Coords; 4],
}

impl Ring {
    /// True when all four cubes exist (an active edge then has a quadrilateral).
    pub fn complete(&self) -> bool {
        self.cubes.iter().all(Option::is_some)
    }

    /// The cubes other than slot 0 that exist.
    pub fn others(&self) -> impl Iterator<Item = u32> + '_ {
        self.cubes[1..].iter().flatten().copied()
    }
}

/// Ring geometry per local edge: offsets and local edge ids, slot 0 the cube itself.
#[derive(Debug, Clone, Copy)]
struct RingShape {
    axis: usize,
    offsets: [Coords; 4],
    edges: [usize; 4],
}

fn ring_shapes() -> &'static [RingShape; 12] {
    static SHAPES: OnceLock<[RingShape; 12]> = OnceLock::new();
    SHAPES.get_or_init(|| {
        std::array::from_fn(|e| {
            let axis = e / 4;
            let (lo, _) = edge_corners(e);
            let off = corner_offset(lo).map(|x| x as i64);
            let (b, cc) = ((axis + 1) % 3, (axis + 2) % 3);
            let mut offsets = [[0i64; 3]; 4];
            let mut edges = [0usize; 4];
            let mut start = 0;
            // Counter-clockwise about +axis in the (b, cc) plane, as in dual::quads.
            for (slot, (db, dc)) in [(1usize, 1usize), (0, 1), (0, 0), (1, 0)]
                .into_iter()
                .enumerate()
            {
                let mut n = off;
                n[b] -= db as i64;
                n[cc] -= dc as i64;
                if n == [0, 0, 0] {
                    start = slot;
                }
                offsets[slot] = n;
                edges[slot] = edge_id(axis, (db << b) | (dc << cc));
            }
            offsets.rotate_left(start);
            edges.rotate_left(start);
            RingShape {
                axis,
                offsets,
                edges,
            }
        })
    })
}

/// Index of an offset in {-1, 0, 1}^3 within a 27-cube neighbourhood.
#[inline]
fn nbhd_index(d: Coords) -> usize {
    ((d[0] + 1) + 3 * (d[1] + 1) + 9 * (d[2] + 1)) as usize
}

/// Marker for "no cube" in the neighbourhood tables.
const NONE: u32 = u32::MAX;

/// Cubes within this cube distance of a selected cube get a cached
/// neighbourhood: every ring the passes ask for belongs to such a cube.
const CACHED_RADIUS: i64 = 2;

/// The map under construction and everything the tests look up.
pub(super) struct Merger<'a> {
    pub input: MergeInput<'a>,
    /// Test 4 threshold, radians.
    pub min_angle: f64,
    /// Test 5 threshold, radians.
    pub max_normal_change: f64,
    pub extended: bool,
    /// Per active cube: the selected cube it is mapped to (itself when selected).
    target: Vec<Option<u32>>,
    /// Unordered pairs (smaller first) of connected selected cubes: a cube
    /// merged with one shares an active facet or edge with a cube merged with
    /// the other. Only committed merges are recorded; tentative mappings are
    /// looked at directly (`tentative`).
    links: FxSet<(u32, u32)>,
    /// Cubes mapped tentatively while a pair or triple is tested.
    tentative: Vec<u32>,
    /// Selected cubes by bucket of [`BUCKET`]^3 cubes.
    buckets: FxMap<Coords, Vec<u32>>,
    /// Selected 0D feature cubes, in selection order.
    pub zero_d: Vec<u32>,
    /// The other selected cubes (1D), in selection order.
    pub one_d: Vec<u32>,
    cube_dims: Coords,
    /// Number of merges committed so far.
    clock: u64,
    /// Per bucket of selected cubes: `clock` at the last merge into one of them.
    bucket_clock: FxMap<Coords, u64>,
    /// Per (selected cube, step): `clock` when the step last started for it.
    last_run: FxMap<(u32, Step), u64>,
    /// Skip steps whose inputs did not change (off only to test that skipping
    /// changes nothing).
    pub skip_unchanged: bool,
    /// Boundary cells of extended merging, once computed.
    pub boundary: Option<Vec<Vec<super::extended::BoundaryCell>>>,
    /// Per active cube: its row in `nbhd`, or [`NONE`].
    nbhd_row: Vec<u32>,
    /// Active indices (or [`NONE`]) of the 27 cubes around each cached cube.
    nbhd: Vec<[u32; 27]>,
}

impl<'a> Merger<'a> {
    pub fn new(input: MergeInput<'a>, params: &MergeParams) -> Self {
        let n = input.scan.active.len();
        assert_eq!(
            input.isov.len(),
            n,
            "merge: isov has {} entries for {n} active cubes",
            input.isov.len()
        );
        assert_eq!(
            input.selection.state.len(),
            n,
            "merge: selection has {} states for {n} active cubes",
            input.selection.state.len()
        );
        assert_eq!(
            input.dual.first_vertex.len(),
            n,
            "merge: dual vertices are for {} active cubes, not {n}",
            input.dual.first_vertex.len()
        );
        assert_eq!(
            input.vertex_positions.len(),
            input.dual.num_vertices(),
            "merge: {} vertex positions for {} dual vertices",
            input.vertex_positions.len(),
            input.dual.num_vertices()
        );
        let cd = input.grid.cube_dims();
        let mut m = Self {
            input,
            min_angle: params.min_triangle_angle_deg.to_radians(),
            max_normal_change: params.max_normal_change_deg.to_radians(),
            extended: params.extended,
            target: vec![None; n],
            links: FxSet::default(),
            tentative: Vec::new(),
            buckets: FxMap::default(),
            zero_d: Vec::new(),
            one_d: Vec::new(),
            cube_dims: [cd[0] as i64, cd[1] as i64, cd[2] as i64],
            clock: 0,
            bucket_clock: FxMap::default(),
            last_run: FxMap::default(),
            skip_unchanged: true,
            boundary: None,
            nbhd_row: vec![NONE; n],
            nbhd: Vec::new(),
        };
        let is_selected = |a: usize| input.selection.state[a] == CubeState::Selected;
        let listed = input.selection.order.iter().map(|&c| c as usize);
        for c in listed.chain(0..n) {
            if is_selected(c) && m.target[c].is_none() {
                m.target[c] = Some(c as u32);
                if input.isov[c].kind == FeatureKind::Corner {
                    m.zero_d.push(c as u32);
                } else {
                    m.one_d.push(c as u32);
                }
                let p = m.coords(c as u32);
                m.buckets
                    .entry(p.map(|x| x.div_euclid(BUCKET)))
                    .or_default()
                    .push(c as u32);
            }
        }
        m.cache_neighbourhoods();
        for c in m.selected_in_order() {
            m.add_links(c);
        }
        m
    }

    /// Fill the neighbourhood tables for the cubes near the selected cubes.
    fn cache_neighbourhoods(&mut self) {
        let r = CACHED_RADIUS;
        let mut rows = Vec::new();
        for c in self.selected_in_order() {
            let p = self.coords(c);
            for dz in -r..=r {
                for dy in -r..=r {
                    for dx in -r..=r {
                        if let Some(a) = self.cube_at([p[0] + dx, p[1] + dy, p[2] + dz]) {
                            if self.nbhd_row[a as usize] == NONE {
                                self.nbhd_row[a as usize] = rows.len() as u32;
                                rows.push(a);
                            }
                        }
                    }
                }
            }
        }
        self.nbhd = rows
            .iter()
            .map(|&a| {
                let p = self.coords(a);
                let mut cubes = [NONE; 27];
                for (i, slot) in cubes.iter_mut().enumerate() {
                    let d = [
                        (i % 3) as i64 - 1,
                        ((i / 3) % 3) as i64 - 1,
                        (i / 9) as i64 - 1,
                    ];
                    if let Some(x) = self.cube_at([p[0] + d[0], p[1] + d[1], p[2] + d[2]]) {
                        *slot = x;
                    }
                }
                cubes
            })
            .collect();
    }

    pub fn into_target(self) -> Vec<Option<u32>> {
        self.target
    }

    /// The selected cubes in the order the passes visit them: 0D, then 1D.
    pub fn selected_in_order(&self) -> Vec<u32> {
        self.zero_d.iter().chain(&self.one_d).copied().collect()
    }

    #[inline]
    pub fn target(&self, a: u32) -> Option<u32> {
        self.target[a as usize]
    }

    /// An active cube that may still merge: not selected and not merged.
    #[inline]
    pub fn is_free(&self, a: u32) -> bool {
        self.target[a as usize].is_none()
    }

    /// Merge `a` with `c` for good.
    pub fn assign(&mut self, a: u32, c: u32) {
        debug_assert!(self.target[a as usize].is_none() && self.tentative.is_empty());
        self.target[a as usize] = Some(c);
        self.add_links(a);
        self.clock += 1;
        let bucket = self.coords(c).map(|x| x.div_euclid(BUCKET));
        self.bucket_clock.insert(bucket, self.clock);
    }

    /// True when `step` must run for selected cube `c`: it never ran, or some
    /// selected cube within [`DEPENDENCY_RADIUS`] got a merge since it last
    /// started (a step that merged something therefore runs again). A step
    /// skipped by this rule would merge nothing. Records the start.
    pub fn should_run(&mut self, c: u32, step: Step) -> bool {
        if self.skip_unchanged {
            if let Some(&started) = self.last_run.get(&(c, step)) {
                let p = self.coords(c);
                let r = DEPENDENCY_RADIUS;
                let lo = p.map(|x| (x - r).div_euclid(BUCKET));
                let hi = p.map(|x| (x + r).div_euclid(BUCKET));
                let mut latest = 0;
                for bz in lo[2]..=hi[2] {
                    for by in lo[1]..=hi[1] {
                        for bx in lo[0]..=hi[0] {
                            if let Some(&t) = self.bucket_clock.get(&[bx, by, bz]) {
                                latest = latest.max(t);
                            }
                        }
                    }
                }
                if latest <= started {
                    return false;
                }
            }
        }
        self.last_run.insert((c, step), self.clock);
        true
    }

    /// Record the links of mapped cube `a` to cubes mapped to other selected cubes.
    fn add_links(&mut self, a: u32) {
        let Some(c) = self.target[a as usize] else {
            return;
        };
        for (e, _) in self.active_edges(a) {
            let ring = self.ring(a, e);
            for d in ring.others() {
                if let Some(t) = self.target[d as usize] {
                    if t != c {
                        self.links.insert((c.min(t), c.max(t)));
                    }
                }
            }
        }
    }

    /// Take over a finished map (for diagnosis: the tests then see the final state).
    pub fn replay(&mut self, target: &[Option<u32>]) {
        for (a, &t) in target.iter().enumerate() {
            if let (Some(c), None) = (t, self.target[a]) {
                self.assign(a as u32, c);
            }
        }
    }

    /// Map `a` to `c` while a group is being tested.
    pub fn assign_tentative(&mut self, a: u32, c: u32) {
        debug_assert!(self.target[a as usize].is_none());
        self.target[a as usize] = Some(c);
        self.tentative.push(a);
    }

    /// Undo every tentative mapping.
    pub fn clear_tentative(&mut self) {
        for a in std::mem::take(&mut self.tentative) {
            self.target[a as usize] = None;
        }
    }

    #[inline]
    pub fn coords(&self, a: u32) -> Coords {
        let c = self
            .input
            .grid
            .cube_coords(self.input.scan.active[a as usize]);
        [c[0] as i64, c[1] as i64, c[2] as i64]
    }

    /// The active cube at `p`, if `p` is inside the grid and active.
    #[inline]
    pub fn cube_at(&self, p: Coords) -> Option<u32> {
        if (0..3).any(|t| p[t] < 0 || p[t] >= self.cube_dims[t]) {
            return None;
        }
        let cube = self
            .input
            .grid
            .cube_index(p[0] as usize, p[1] as usize, p[2] as usize);
        self.input.scan.active_index(cube).map(|x| x as u32)
    }

    #[inline]
    pub fn neighbour(&self, a: u32, d: Coords) -> Option<u32> {
        let p = self.coords(a);
        self.cube_at([p[0] + d[0], p[1] + d[1], p[2] + d[2]])
    }

    pub fn is_zero_d(&self, c: u32) -> bool {
        self.input.isov[c as usize].kind == FeatureKind::Corner
    }

    /// Covered or selected for the distortion tests: selected, covered by the
    /// selection, or already merged by any pass.
    pub fn counts_as_covered(&self, a: u32) -> bool {
        self.target[a as usize].is_some()
            || !matches!(self.input.selection.state[a as usize], CubeState::Free)
    }

    /// Cube distance (L-infinity of the index difference).
    pub fn cube_distance(&self, a: u32, b: u32) -> i64 {
        let (p, q) = (self.coords(a), self.coords(b));
        (0..3).map(|t| (p[t] - q[t]).abs()).max().unwrap_or(0)
    }

    /// True when `a` lies in the 3x3x3 region around `c`.
    pub fn in_r3(&self, a: u32, c: u32) -> bool {
        self.cube_distance(a, c) <= 1
    }

    #[inline]
    pub fn entry(&self, a: u32) -> &'static ConfigEntry {
        self.input.dual.entry(self.input.scan, a as usize)
    }

    pub fn num_vertices(&self, a: u32) -> usize {
        self.entry(a).num_vertices()
    }

    /// Dual vertex of cube `a` on its local edge `e` (which must be active).
    #[inline]
    pub fn vertex(&self, a: u32, e: usize) -> u32 {
        self.input
            .dual
            .vertex(self.input.scan, a as usize, e)
            .expect("an active edge belongs to an isosurface vertex")
    }

    /// Current position of a dual vertex: the selected cube's location when
    /// its cube is mapped, its unmerged position otherwise.
    pub fn position(&self, v: u32) -> [f64; 3] {
        let a = self.input.dual.vertex_cube[v as usize];
        match self.target[a as usize] {
            Some(c) => self.input.isov[c as usize].location,
            None => self.input.vertex_positions[v as usize],
        }
    }

    /// `(local edge, vertex slot)` for each active edge of cube `a`.
    pub fn active_edges(&self, a: u32) -> impl Iterator<Item = (usize, usize)> {
        let entry = self.entry(a);
        (0..12).filter_map(move |e| entry.edge_vertex(e).map(|v| (e, v)))
    }

    /// The four cubes around the grid edge that is local edge `e` of cube `a`.
    pub fn ring(&self, a: u32, e: usize) -> Ring {
        let shape = &ring_shapes()[e];
        let mut cubes = [None; 4];
        match self.nbhd_row[a as usize] {
            NONE => {
                let p = self.coords(a);
                for (slot, d) in shape.offsets.iter().enumerate() {
                    cubes[slot] = self.cube_at([p[0] + d[0], p[1] + d[1], p[2] + d[2]]);
                }
            }
            row => {
                let nb = &self.nbhd[row as usize];
                for (slot, &d) in shape.offsets.iter().enumerate() {
                    let x = nb[nbhd_index(d)];
                    cubes[slot] = (x != NONE).then_some(x);
                }
            }
        }
        Ring {
            axis: shape.axis,
            cubes,
            edges: shape.edges,
            offsets: shape.offsets,
        }
    }

    /// Bit v set when isosurface vertex v of `a` owns an active edge lying in
    /// another cube mapped to `c` (test 1, per vertex).
    pub fn connected_mask(&self, a: u32, c: u32) -> u8 {
        let mut mask = 0u8;
        for (e, v) in self.active_edges(a) {
            if mask & (1 << v) == 0 && self.ring(a, e).others().any(|d| self.target(d) == Some(c)) {
                mask |= 1 << v;
            }
        }
        mask
    }

    /// Cube-level connection: some vertex of `a` is connected to `c`.
    pub fn connected(&self, a: u32, c: u32) -> bool {
        self.connected_mask(a, c) != 0
    }

    /// The selected cubes connected to `a` (cube level), sorted.
    pub fn connected_selected(&self, a: u32) -> Vec<u32> {
        let mut out = Vec::new();
        for (e, _) in self.active_edges(a) {
            out.extend(self.ring(a, e).others().filter_map(|d| self.target(d)));
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// True when cubes `a` and `b` share an active facet or edge.
    pub fn shares_active_edge(&self, a: u32, b: u32) -> bool {
        self.active_edges(a)
            .any(|(e, _)| self.ring(a, e).others().any(|d| d == b))
    }

    /// True when some cube mapped to selected `c1` shares an active facet or
    /// edge with some cube mapped to selected `c2`.
    pub fn selected_connected(&self, c1: u32, c2: u32) -> bool {
        if self.links.contains(&(c1.min(c2), c1.max(c2))) {
            return true;
        }
        self.tentative.iter().any(|&t| {
            let other = match self.target(t) {
                Some(x) if x == c1 => c2,
                Some(x) if x == c2 => c1,
                _ => return false,
            };
            self.active_edges(t).any(|(e, _)| {
                self.ring(t, e)
                    .others()
                    .any(|d| self.target(d) == Some(other))
            })
        })
    }

    /// Selected cubes within cube distance `radius` of `p`, sorted.
    pub fn selected_near(&self, p: Coords, radius: i64) -> Vec<u32> {
        let lo = p.map(|x| (x - radius).div_euclid(BUCKET));
        let hi = p.map(|x| (x + radius).div_euclid(BUCKET));
        let mut out = Vec::new();
        for bz in lo[2]..=hi[2] {
            for by in lo[1]..=hi[1] {
                for bx in lo[0]..=hi[0] {
                    if let Some(list) = self.buckets.get(&[bx, by, bz]) {
                        for &s in list {
                            let q = self.coords(s);
                            if (0..3).all(|t| (q[t] - p[t]).abs() <= radius) {
                                out.push(s);
                            }
                        }
                    }
                }
            }
        }
        out.sort_unstable();
        out
    }
}
