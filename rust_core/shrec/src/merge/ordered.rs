//! Ordered merging (section 8.1).

use super::state::{Merger, Step, NEIGHBOUR_CLASSES};

impl Merger<'_> {
    /// One round of ordered merging: for the selected 0D cubes, first all
    /// facet neighbours, then all edge neighbours, then all vertex
    /// neighbours; then the same for the selected 1D cubes. Returns true when
    /// some vertex merged.
    pub fn ordered_pass(&mut self) -> bool {
        let mut changed = false;
        let steps = [Step::Facet, Step::Edge, Step::Vertex];
        for list in [self.zero_d.clone(), self.one_d.clone()] {
            for (offsets, step) in NEIGHBOUR_CLASSES.into_iter().zip(steps) {
                for &c in &list {
                    if !self.should_run(c, step) {
                        continue;
                    }
                    for &d in offsets {
                        changed |= self.try_single(c, d);
                    }
                }
            }
        }
        changed
    }

    /// Merge the free vertices of the active cube at offset `d` from `c`
    /// with `c`, as one unit or one by one (see [`Merger::units`]).
    fn try_single(&mut self, c: u32, d: [i64; 3]) -> bool {
        match self.neighbour(c, d) {
            Some(a) => self.try_units(a, c),
            None => false,
        }
    }
}
