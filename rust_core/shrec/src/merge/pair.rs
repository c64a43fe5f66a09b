//! Group merging: the pair merging of section 8.4 and the procedure that
//! pairs and triples share.

use super::state::{Merger, Step, Vert, EDGE_OFFSETS, FACET_OFFSETS, NEIGHBOUR_CLASSES};

impl Merger<'_> {
    /// Merge every vertex of `group` with `c` when each passes all tests with
    /// the others tentatively mapped to `c`, and the group hangs together with
    /// `c` (see the module documentation). Returns true when it merged.
    pub fn try_group(&mut self, group: &[Vert], c: u32) -> bool {
        for (i, &g) in group.iter().enumerate() {
            if !self.is_free(g) || group[..i].contains(&g) {
                return false;
            }
        }
        if !self.group_reaches(group, c) {
            return false;
        }
        for &g in group {
            for &h in group {
                if h != g {
                    self.assign_tentative(h, c);
                }
            }
            let ok = self.check(g, c).is_ok();
            self.clear_tentative();
            if !ok {
                return false;
            }
        }
        for &g in group {
            self.assign(g, c);
        }
        true
    }

    /// True when some member is connected to `c` as the map stands and every
    /// member can be reached from such members through quadrilaterals shared
    /// inside the group or through a vertex of the same cube (a cube merging
    /// whole hangs together through any of its vertices, as in section 8.2's
    /// cube-level connection; test 1 still asks each vertex for a
    /// quadrilateral reaching `c` once the others are mapped).
    fn group_reaches(&self, group: &[Vert], c: u32) -> bool {
        let mut reached: Vec<bool> = group.iter().map(|&g| self.connected(g, c)).collect();
        loop {
            let mut grew = false;
            for i in 0..group.len() {
                if reached[i] {
                    continue;
                }
                let touches = (0..group.len()).any(|j| {
                    reached[j]
                        && (self.share_quad(group[i], group[j])
                            || self.cube_of(group[i]) == self.cube_of(group[j]))
                });
                if touches {
                    reached[i] = true;
                    grew = true;
                }
            }
            if !grew {
                return reached.iter().all(|&r| r);
            }
        }
    }

    /// One round of pair merging (8.4): for each selected cube `c` (0D first),
    /// pairs of free vertices of two cubes of `R3(c)` sharing a facet or an edge.
    pub fn pair_pass(&mut self) -> bool {
        let mut changed = false;
        for c in self.selected_in_order() {
            if !self.should_run(c, Step::Pair) {
                continue;
            }
            for offsets in NEIGHBOUR_CLASSES {
                for &d in offsets {
                    let Some(a) = self.neighbour(c, d) else {
                        continue;
                    };
                    for &d2 in FACET_OFFSETS.iter().chain(&EDGE_OFFSETS) {
                        if self.free_vertices(a).is_empty() {
                            break;
                        }
                        let Some(b) = self.neighbour(a, d2) else {
                            continue;
                        };
                        if self.in_r3(b, c) {
                            changed |= self.try_cube_pair(a, b, c);
                        }
                    }
                }
            }
        }
        changed
    }

    /// Merge each unit of cube `a` with `c` when it passes every test.
    pub fn try_units(&mut self, a: u32, c: u32) -> bool {
        let mut changed = false;
        for unit in self.units(a).iter() {
            changed |= self.try_unit(unit, c);
        }
        changed
    }

    /// Merge one unit (a vertex, or the free vertices of one cube) with `c`
    /// when it passes every test.
    pub fn try_unit(&mut self, unit: &[Vert], c: u32) -> bool {
        match *unit {
            [v] if self.is_free(v) && self.check(v, c).is_ok() => {
                self.assign(v, c);
                true
            }
            [_] => false,
            _ => self.try_group(unit, c),
        }
    }

    /// Try every pair of a unit of cube `a` and one of cube `b`.
    pub fn try_cube_pair(&mut self, a: u32, b: u32, c: u32) -> bool {
        let mut changed = false;
        let (units_a, units_b) = (self.units(a), self.units(b));
        for ua in units_a.iter() {
            for ub in units_b.iter() {
                let group = ua.with(ub);
                if group.iter().all(|&v| self.is_free(v)) && self.try_group(&group, c) {
                    changed = true;
                }
            }
        }
        changed
    }
}
