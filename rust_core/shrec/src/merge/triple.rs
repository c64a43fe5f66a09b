//! Triple merging (section 8.5; its description is omitted in the paper and
//! settled by the algorithm notes).

use super::state::{Merger, Step, Verts, NEIGHBOUR_CLASSES};
use crate::table::MAX_CYCLES;

impl Merger<'_> {
    /// For each selected cube `c`, triples of free vertices of three active
    /// cubes around a common grid edge, at least one cube (the one the search
    /// starts from) in `R3(c)`; all three in `R3(c)` when extended merging is
    /// off. A triple merges when all three pass every test with the other two
    /// mapped to `c`.
    pub fn triple_pass(&mut self) -> bool {
        let mut changed = false;
        for c in self.selected_in_order() {
            if !self.should_run(c, Step::Triple) {
                continue;
            }
            for offsets in NEIGHBOUR_CLASSES {
                for &d in offsets {
                    let Some(a) = self.neighbour(c, d) else {
                        continue;
                    };
                    changed |= self.triples_from(a, c);
                }
            }
        }
        changed
    }

    /// Try the triples of units of `a` and of two other cubes around each of
    /// its 12 grid edges. Single vertices around an active edge are the
    /// corners of its quadrilateral; otherwise a cube offers its units.
    fn triples_from(&mut self, a: u32, c: u32) -> bool {
        let mut changed = false;
        for ua in self.units(a).iter() {
            for e in 0..12 {
                if !ua.iter().all(|&v| self.is_free(v)) {
                    break;
                }
                let ring = self.ring(a, e);
                let on_quad = self.per_vertex && self.entry(a).edge_vertex(e).is_some();
                if on_quad && self.vertex(a, e) != ua[0] {
                    continue;
                }
                let mut others = [(0u32, Verts::EMPTY); 3 * MAX_CYCLES];
                let mut n = 0;
                for s in 1..4 {
                    let Some(x) = ring.cubes[s] else {
                        continue;
                    };
                    if !(self.extended || self.in_r3(x, c)) {
                        continue;
                    }
                    if on_quad {
                        let u = self.vertex(x, ring.edges[s]);
                        if self.is_free(u) {
                            others[n] = (x, Verts::one(u));
                            n += 1;
                        }
                    } else {
                        for u in self.units(x).iter() {
                            others[n] = (x, *u);
                            n += 1;
                        }
                    }
                }
                'pairs: for i in 0..n {
                    for j in i + 1..n {
                        if others[i].0 == others[j].0 {
                            continue;
                        }
                        let group = ua.with(&others[i].1).with(&others[j].1);
                        if self.try_group(&group, c) {
                            changed = true;
                            break 'pairs;
                        }
                    }
                }
            }
        }
        changed
    }
}
