//! Triple merging (section 8.5; its description is omitted in the paper and
//! settled by the algorithm notes).

use super::state::{Merger, Step, NEIGHBOUR_CLASSES};

impl Merger<'_> {
    /// For each selected cube `c`, triples of unmerged active cubes around a
    /// common grid edge, at least one of them (the one the search starts
    /// from) in `R3(c)`; all three in `R3(c)` when extended merging is off.
    /// A triple merges when all three pass every test with the other two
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

    /// Try the triples containing `a` around each of its 12 grid edges.
    fn triples_from(&mut self, a: u32, c: u32) -> bool {
        for e in 0..12 {
            if !self.is_free(a) {
                return false;
            }
            let ring = self.ring(a, e);
            let others: Vec<u32> = ring
                .others()
                .filter(|&x| self.is_free(x) && (self.extended || self.in_r3(x, c)))
                .collect();
            for i in 0..others.len() {
                for j in i + 1..others.len() {
                    if self.try_group(&[a, others[i], others[j]], c) {
                        return true;
                    }
                }
            }
        }
        false
    }
}
