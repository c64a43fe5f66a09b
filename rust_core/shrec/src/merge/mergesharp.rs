//! MergeSharp's merging (section 5), the baseline SHREC improves on.

use super::MergeInput;
use crate::features::{CubeState, MergeMap};

/// Each covered cube merges with the first selected cube that covered it
/// (`CubeState::Covered { by }`), without any test; selected cubes map to
/// themselves and free cubes keep their vertices.
pub fn merge_mergesharp(input: &MergeInput) -> MergeMap {
    let target: Vec<Option<u32>> = input
        .selection
        .state
        .iter()
        .enumerate()
        .map(|(a, state)| match *state {
            CubeState::Free => None,
            CubeState::Selected => Some(a as u32),
            CubeState::Covered { by } => Some(by),
        })
        .collect();
    MergeMap::from_cubes(input.dual, target)
}
