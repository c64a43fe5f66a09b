//! The mod-6 order in which section 7 visits 1D feature cubes (Figure 15).
//!
//! A cube (x0, x1, x2) belongs to the residue class (x0 mod 6, x1 mod 6,
//! x2 mod 6). Folding each residue r to min(r, 6 - r) gives its distance to
//! 0 modulo 6 (0, 1, 2, 3, 2, 1): residues 1 and 5 are "+-1", 2 and 4 are
//! "+-2". The classes are visited in this order:
//!
//! ```text
//!   (0,0,0)
//!   (+-1,0,0) and permutations, (+-2,0,0) ..., (3,0,0) ...
//!   (+-1,+-1,0) ..., (+-1,+-2,0), (+-1,3,0), (+-2,+-2,0), (+-2,3,0), (3,3,0)
//!   (+-1,+-1,+-1), (+-1,+-1,+-2), (+-1,+-1,3), (+-1,+-2,+-2), (+-1,+-2,3),
//!   (+-1,3,3), (+-2,+-2,+-2), (+-2,+-2,3), (+-2,3,3), (3,3,3)
//! ```
//!
//! that is by the number of coordinates not congruent to 0, then by the
//! sorted folded residues in lexicographic order. Residue classes of the same
//! folded type (for example (1,0,0), (5,0,0), (0,1,0), ...) are distinct
//! classes, visited one after the other in lexicographic order of
//! (x0 mod 6, x1 mod 6, x2 mod 6). Two cubes of one class differ by a
//! nonzero multiple of 6 along some axis, so their cube distance is at least
//! 6; this is what makes the cubes of one class independent (see
//! [`super`]'s documentation).

/// The modulus of the order.
pub(crate) const MODULUS: usize = 6;

/// Number of residue classes.
pub(crate) const NUM_CLASSES: usize = MODULUS * MODULUS * MODULUS;

/// Distance of residue `r` (in `0..6`) to 0 modulo 6.
fn fold(r: usize) -> usize {
    r.min(MODULUS - r)
}

/// Sort key of a residue class: (number of nonzero folded residues, folded
/// residues sorted ascending, the residue itself).
fn key(r: [usize; 3]) -> (usize, [usize; 3], [usize; 3]) {
    let mut f = r.map(fold);
    f.sort_unstable();
    let nonzero = f.iter().filter(|&&x| x != 0).count();
    (nonzero, f, r)
}

/// The residue classes in visiting order.
pub(crate) fn ordered_classes() -> Vec<[usize; 3]> {
    let mut classes: Vec<[usize; 3]> = (0..NUM_CLASSES)
        .map(|i| {
            [
                i % MODULUS,
                (i / MODULUS) % MODULUS,
                i / (MODULUS * MODULUS),
            ]
        })
        .collect();
    classes.sort_by_key(|&r| key(r));
    classes
}

/// For each residue class its rank in the visiting order.
#[derive(Debug, Clone)]
pub(crate) struct Mod6Order {
    rank: Vec<usize>,
}

impl Mod6Order {
    pub(crate) fn new() -> Self {
        let mut rank = vec![0; NUM_CLASSES];
        for (k, r) in ordered_classes().iter().enumerate() {
            rank[Self::slot(*r)] = k;
        }
        Self { rank }
    }

    fn slot(r: [usize; 3]) -> usize {
        r[0] + MODULUS * (r[1] + MODULUS * r[2])
    }

    /// Rank (visiting position, `0..216`) of the class of cube `coords`.
    pub(crate) fn rank_of_cube(&self, coords: [usize; 3]) -> usize {
        self.rank[Self::slot(coords.map(|x| x % MODULUS))]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_is_a_permutation_with_the_papers_groups() {
        let o = Mod6Order::new();
        let c = ordered_classes();
        assert_eq!(c.len(), 216);
        let mut seen = c.clone();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), 216);
        assert_eq!(c[0], [0, 0, 0]);
        // (+-1,0,0) permutations, then (+-2,0,0), then (3,0,0).
        let f = |r: [usize; 3]| {
            let mut f = r.map(fold);
            f.sort_unstable();
            f
        };
        for r in &c[1..7] {
            assert_eq!(f(*r), [0, 0, 1]);
        }
        for r in &c[7..13] {
            assert_eq!(f(*r), [0, 0, 2]);
        }
        for r in &c[13..16] {
            assert_eq!(f(*r), [0, 0, 3]);
        }
        // (ka,kb,0): first (+-1,+-1,0) (3 axis pairs x 4 signs), last (3,3,0).
        for r in &c[16..28] {
            assert_eq!(f(*r), [0, 1, 1]);
        }
        let first3 = c.iter().position(|r| f(*r)[0] != 0).unwrap();
        assert_eq!(f(c[first3 - 1]), [0, 3, 3]);
        assert_eq!(f(c[first3]), [1, 1, 1]);
        assert_eq!(c[215], [3, 3, 3]);
        // Keys never decrease along the order.
        for w in c.windows(2) {
            assert!(key(w[0]) < key(w[1]));
        }
        assert_eq!(o.rank_of_cube([6, 12, 18]), 0);
        assert_eq!(o.rank_of_cube([9, 9, 9]), 215);
        assert_eq!(c[o.rank_of_cube([7, 0, 5])], [1, 0, 5]);
    }
}
