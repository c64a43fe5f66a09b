//! Group merging: the pair merging of section 8.4 and the procedure that
//! pairs and triples share.

use super::state::{Merger, Step, EDGE_OFFSETS, FACET_OFFSETS, NEIGHBOUR_CLASSES};

impl Merger<'_> {
    /// Merge every cube of `group` with `c` when each passes all tests with
    /// the others tentatively mapped to `c`, and the group hangs together with
    /// `c` (see the module documentation). Returns true when it merged.
    pub fn try_group(&mut self, group: &[u32], c: u32) -> bool {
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
    /// member can be reached from such members through active facets or
    /// edges shared inside the group.
    fn group_reaches(&self, group: &[u32], c: u32) -> bool {
        let mut reached: Vec<bool> = group.iter().map(|&g| self.connected(g, c)).collect();
        loop {
            let mut grew = false;
            for i in 0..group.len() {
                if reached[i] {
                    continue;
                }
                let touches = (0..group.len())
                    .any(|j| reached[j] && self.shares_active_edge(group[i], group[j]));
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
    /// pairs of unmerged cubes of `R3(c)` sharing a facet or an edge.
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
                        if !self.is_free(a) {
                            break;
                        }
                        let Some(b) = self.neighbour(a, d2) else {
                            continue;
                        };
                        if self.in_r3(b, c) && self.try_group(&[a, b], c) {
                            changed = true;
                        }
                    }
                }
            }
        }
        changed
    }
}
