//! Extended merging into the 5x5x5 region (section 8.5), apart from the
//! triples (see [`super::triple`]).
//!
//! The 3x3x3 region `R3(s)` of a selected cube `s` is the box of grid
//! vertices from `s - 1` to `s + 2` along each axis. A facet of a cube lies on
//! its boundary when it is one of the 54 unit squares of that box's surface,
//! seen from inside (a cube of `R3(s)`) or from outside (a cube of the
//! 5x5x5 region around it).

use super::state::{Coords, Merger, Step, EDGE_OFFSETS, FACET_OFFSETS, NEIGHBOUR_CLASSES};
use crate::vec3::distance_to_line;
use std::sync::OnceLock;

/// Selected cubes farther apart than this cannot both have a cube whose
/// facets lie on the boundaries of their 3x3x3 regions.
const BOUNDARY_REACH: i64 = 4;

impl Merger<'_> {
    /// First step of 8.5: each free vertex of a cube `a` of `R3(c)` paired
    /// with every free vertex of the active cubes sharing a grid vertex with
    /// `a`, merged with `c` by the pair procedure of 8.4.
    pub fn vertex_pair_pass(&mut self) -> bool {
        let mut changed = false;
        for c in self.selected_in_order() {
            if !self.should_run(c, Step::VertexPair) {
                continue;
            }
            for offsets in NEIGHBOUR_CLASSES {
                for &d in offsets {
                    let Some(a) = self.neighbour(c, d) else {
                        continue;
                    };
                    'partner: for offsets2 in NEIGHBOUR_CLASSES {
                        for &d2 in offsets2 {
                            if self.free_vertices(a).is_empty() {
                                break 'partner;
                            }
                            if let Some(b) = self.neighbour(a, d2) {
                                changed |= self.try_cube_pair(a, b, c);
                            }
                        }
                    }
                }
            }
        }
        changed
    }

    /// Third step of 8.5: unmerged cubes with a facet on the boundary of
    /// `R3(c)` and another facet on the boundary of `R3(c')`, merged with `c`
    /// when they pass every test. Every selected cube takes the role of `c`
    /// in turn, so such a cube is tried with both.
    pub fn boundary_single_pass(&mut self) -> bool {
        let cells = self.boundary_cells();
        let mut changed = false;
        for (c, list) in self.selected_in_order().into_iter().zip(cells.iter()) {
            if list.is_empty() || !self.should_run(c, Step::BoundarySingle) {
                continue;
            }
            for cell in list {
                changed |= self.try_units(cell.cube, c);
            }
        }
        self.boundary = Some(cells);
        changed
    }

    /// Last step of 8.5: pairs of unmerged cubes sharing a facet or an edge,
    /// both on the boundaries of the same two regions `R3(c)` and `R3(c')`,
    /// merged with `c` by the pair procedure.
    pub fn boundary_pair_pass(&mut self) -> bool {
        let cells = self.boundary_cells();
        let mut changed = false;
        for (c, list) in self.selected_in_order().into_iter().zip(cells.iter()) {
            if list.is_empty() || !self.should_run(c, Step::BoundaryPair) {
                continue;
            }
            for cell in list {
                let a = cell.cube;
                let p = self.coords(a);
                for (i, &d2) in FACET_OFFSETS.iter().chain(&EDGE_OFFSETS).enumerate() {
                    if self.free_vertices(a).is_empty() {
                        break;
                    }
                    if cell.partners & (1 << i) == 0 {
                        continue;
                    }
                    if let Some(b) = self.cube_at(add(p, d2)) {
                        changed |= self.try_cube_pair(a, b, c);
                    }
                }
            }
        }
        self.boundary = Some(cells);
        changed
    }

    /// Unmerged active cubes of the 5x5x5 region of a selected 1D cube `c`,
    /// outside `R3(c)`, whose edge-crossing centroid lies within `reach` of
    /// the feature line through `c` (the cubes "potentially near a
    /// 1-dimensional feature through c" of 8.5), merged with `c` when they
    /// pass every test.
    pub fn near_line_pass(&mut self, reach: f64) -> bool {
        let near = self.near_line_cubes(reach);
        let mut changed = false;
        for (c, cubes) in self.selected_in_order().into_iter().zip(near.iter()) {
            if cubes.is_empty() || !self.should_run(c, Step::NearLine) {
                continue;
            }
            let iv = self.input.isov[c as usize];
            let Some(line) = iv.sharp_line else {
                continue;
            };
            for &a in cubes {
                let several = self.num_vertices(a) > 1;
                for unit in self.units(a).iter() {
                    // Single vertices of a cube with several sit at the
                    // centroid of their own crossings; whole cubes at the
                    // cube's.
                    let q = match unit[..] {
                        [v] if several => self.input.vertex_positions[v as usize],
                        _ => self.input.isov[a as usize].centroid,
                    };
                    if distance_to_line(q, iv.location, line.dir) > reach {
                        continue;
                    }
                    changed |= self.try_unit(unit, c);
                }
            }
        }
        self.near_line = Some((reach, near));
        changed
    }

    /// Per selected cube (in visiting order), the active cubes the
    /// near-line step tries, in the order it tries them (see
    /// [`Self::near_line_cubes_of`]). Depends only on the selection, so it
    /// is computed once and kept.
    fn near_line_cubes(&mut self, reach: f64) -> Vec<Vec<u32>> {
        if let Some((r, cubes)) = self.near_line.take() {
            if r.to_bits() == reach.to_bits() {
                return cubes;
            }
        }
        let shared = self
            .lists
            .filter(|l| l.reach.to_bits() == reach.to_bits())
            .map(|l| (l, &l.near_line));
        self.per_selected(shared, |m, c| m.near_line_cubes_of(c, reach))
    }

    /// The active cubes of the outer shell of the 5x5x5 region of a 1D
    /// selected cube `c` (none for a 0D one), leaving out the cubes of one
    /// vertex whose centroid lies beyond `reach` of the line (which no unit
    /// of theirs can then come within).
    fn near_line_cubes_of(&self, c: u32, reach: f64) -> Vec<u32> {
        let iv = self.input.isov[c as usize];
        let Some(line) = iv.sharp_line.filter(|_| !self.is_zero_d(c)) else {
            return Vec::new();
        };
        let pc = self.coords(c);
        r5_offsets()
            .iter()
            .filter(|d| d.iter().any(|x| x.abs() == 2))
            .filter_map(|&d| self.cube_at(add(pc, d)))
            .filter(|&a| {
                self.num_vertices(a) > 1
                    || distance_to_line(self.input.isov[a as usize].centroid, iv.location, line.dir)
                        <= reach
            })
            .collect()
    }

    /// Per selected cube (in visiting order), the active cubes of its 5x5x5
    /// region lying on its boundary and another's. Depends only on the
    /// selection, so it is computed once and kept.
    fn boundary_cells(&mut self) -> Vec<Vec<BoundaryCell>> {
        if let Some(cells) = self.boundary.take() {
            return cells;
        }
        let shared = self.lists.map(|l| (l, &l.boundary));
        self.per_selected(shared, Self::boundary_cells_of)
    }

    /// The active cubes of the 5x5x5 region of selected cube `c` lying on
    /// the boundary of its 3x3x3 region and on another's.
    fn boundary_cells_of(&self, c: u32) -> Vec<BoundaryCell> {
        let pc = self.coords(c);
        let near = self.near_others(c);
        let mut list = Vec::new();
        if near.is_empty() {
            return list;
        }
        // `c`'s own facet masks do not depend on the other region, so each
        // is found once, not once per other selected cube.
        let mut regions: Vec<Coords> = Vec::new();
        for &d in r5_offsets() {
            let p = add(pc, d);
            let own = boundary_facets(p, pc);
            if own == 0 {
                continue;
            }
            regions.clear();
            regions.extend(
                near.iter()
                    .copied()
                    .filter(|&q| two_boundaries(own, boundary_facets(p, q))),
            );
            if regions.is_empty() {
                continue;
            }
            if let Some(cube) = self.cube_at(p) {
                let mut partners = 0;
                for (i, &d2) in FACET_OFFSETS.iter().chain(&EDGE_OFFSETS).enumerate() {
                    let pb = add(p, d2);
                    let own = boundary_facets(pb, pc);
                    if own != 0
                        && regions
                            .iter()
                            .any(|&q| two_boundaries(own, boundary_facets(pb, q)))
                    {
                        partners |= 1 << i;
                    }
                }
                list.push(BoundaryCell { cube, partners });
            }
        }
        list
    }

    /// `list_of` for each selected cube taking turns, in visiting order, in
    /// parallel (it reads the selection only, never the map). With `shared`,
    /// each cube's list is taken from the table the slabs share, or found
    /// there first: a cube in the halos of two slabs is looked at once.
    fn per_selected<T: Clone + Send + Sync>(
        &self,
        shared: Option<(&SelectionLists, &Vec<OnceLock<T>>)>,
        list_of: impl Fn(&Self, u32) -> T + Sync,
    ) -> Vec<T> {
        use rayon::prelude::*;
        self.selected_in_order()
            .into_par_iter()
            .map(|c| match shared {
                Some((lists, table)) => table[lists.row[c as usize] as usize]
                    .get_or_init(|| list_of(self, c))
                    .clone(),
                None => list_of(self, c),
            })
            .collect()
    }

    /// Coordinates of the other selected cubes close enough to `c` to share
    /// boundary cubes with it.
    fn near_others(&self, c: u32) -> Vec<Coords> {
        self.selected_near(self.coords(c), BOUNDARY_REACH)
            .into_iter()
            .filter(|&s| s != c)
            .map(|s| self.coords(s))
            .collect()
    }
}

/// The lists of extended merging that depend only on the selection, for
/// every selected cube of the grid, filled as the slabs of the grid first
/// ask for them: a cube in the halo of one slab and in another slab's own
/// layers gets its lists found once.
#[derive(Debug)]
pub(super) struct SelectionLists {
    /// Per active cube: its row in the tables, or `u32::MAX`.
    row: Vec<u32>,
    boundary: Vec<OnceLock<Vec<BoundaryCell>>>,
    /// The reach the near-line lists are for.
    reach: f64,
    near_line: Vec<OnceLock<Vec<u32>>>,
}

impl SelectionLists {
    /// Empty tables for the selected cubes of `selection`, the near-line
    /// lists for `reach`.
    pub fn new(selection: &crate::features::Selection, reach: f64) -> Self {
        let mut row = vec![u32::MAX; selection.state.len()];
        let mut rows = 0;
        for (a, s) in selection.state.iter().enumerate() {
            if *s == crate::features::CubeState::Selected {
                row[a] = rows;
                rows += 1;
            }
        }
        Self {
            row,
            boundary: (0..rows).map(|_| OnceLock::new()).collect(),
            reach,
            near_line: (0..rows).map(|_| OnceLock::new()).collect(),
        }
    }
}

/// An active cube on the boundaries of two 3x3x3 regions: that of the
/// selected cube `c` whose list holds it, and that of another.
#[derive(Debug, Clone)]
pub(super) struct BoundaryCell {
    cube: u32,
    /// Bit `i`: the cube at offset `i` of the facet then edge offsets lies on
    /// the boundaries of `c`'s region and of one of the others this cube's
    /// facets lie on (a partner for the boundary pairs).
    partners: u32,
}

fn add(p: Coords, d: Coords) -> Coords {
    [p[0] + d[0], p[1] + d[1], p[2] + d[2]]
}

/// Offsets of the 124 cubes of the 5x5x5 region other than its centre, by
/// increasing cube distance, then number of non-zero coordinates, then z, y, x.
fn r5_offsets() -> &'static [Coords] {
    static OFFSETS: OnceLock<Vec<Coords>> = OnceLock::new();
    OFFSETS.get_or_init(|| {
        let mut out = Vec::with_capacity(124);
        for z in -2..=2i64 {
            for y in -2..=2i64 {
                for x in -2..=2i64 {
                    if [x, y, z] != [0, 0, 0] {
                        out.push([x, y, z]);
                    }
                }
            }
        }
        let key = |d: &Coords| {
            let dist = d.iter().map(|x| x.abs()).max().unwrap_or(0);
            let nonzero = d.iter().filter(|&&x| x != 0).count();
            (dist, nonzero)
        };
        out.sort_by_key(key);
        out
    })
}

/// Facets (bit `2 axis + side`) of the cube at `p` that lie on the boundary
/// of the 3x3x3 region around the cube at `s`.
pub(super) fn boundary_facets(p: Coords, s: Coords) -> u8 {
    let d = [p[0] - s[0], p[1] - s[1], p[2] - s[2]];
    // Only cubes of the 5x5x5 region around s have a facet on the boundary
    // of the 3x3x3 one; the table answers for them, since extended merging
    // asks millions of times.
    if d.iter().any(|x| x.abs() > 2) {
        return 0;
    }
    FACETS[((d[2] + 2) * 25 + (d[1] + 2) * 5 + (d[0] + 2)) as usize]
}

/// [`offset_facets`] for each offset of the 5x5x5 region, x fastest.
const FACETS: [u8; 125] = {
    let mut table = [0u8; 125];
    let mut i = 0;
    while i < 125 {
        let d = [
            (i % 5) as i64 - 2,
            ((i / 5) % 5) as i64 - 2,
            (i / 25) as i64 - 2,
        ];
        table[i] = offset_facets(d);
        i += 1;
    }
    table
};

/// [`boundary_facets`] of the cube at offset `d` from the selected cube.
const fn offset_facets(d: Coords) -> u8 {
    let mut mask = 0u8;
    let mut a = 0;
    while a < 3 {
        let (b, c) = ((a + 1) % 3, (a + 2) % 3);
        if d[b].abs() <= 1 && d[c].abs() <= 1 {
            // Facet (a, 0) is the square at p[a]; facet (a, 1) the one at
            // p[a] + 1. The region's boundary planes are at s[a] - 1 and
            // s[a] + 2.
            match d[a] {
                -1 | 2 => mask |= 1 << (2 * a),
                -2 | 1 => mask |= 1 << (2 * a + 1),
                _ => {}
            }
        }
        a += 1;
    }
    mask
}

/// True when one facet of a cube lies on the boundary of one region and a
/// different facet on the boundary of another, from the cube's
/// [`boundary_facets`] for the two regions.
#[inline]
pub(super) fn two_boundaries(m1: u8, m2: u8) -> bool {
    m1 != 0 && m2 != 0 && (m1 | m2).count_ones() >= 2
}
