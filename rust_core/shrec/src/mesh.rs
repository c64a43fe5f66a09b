//! The output mesh: positions, triangles and the feature kind of each vertex.

use serde::{Deserialize, Serialize};

/// What a mesh vertex represents on the isosurface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(u8)]
pub enum FeatureKind {
    /// A smooth part of the surface.
    Smooth = 0,
    /// On a 1D feature (a sharp edge).
    Edge = 1,
    /// A 0D feature (a sharp corner).
    Corner = 2,
}

impl FeatureKind {
    pub fn from_u8(v: u8) -> Option<Self> {
        match v {
            0 => Some(Self::Smooth),
            1 => Some(Self::Edge),
            2 => Some(Self::Corner),
            _ => None,
        }
    }
}

/// A triangle mesh. Triangles are counter-clockwise seen from outside the solid.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<[f32; 3]>,
    pub triangles: Vec<[u32; 3]>,
    /// One entry per vertex when the extractor knows it.
    pub feature_kind: Option<Vec<FeatureKind>>,
}

impl Mesh {
    pub fn num_vertices(&self) -> usize {
        self.positions.len()
    }
    pub fn num_triangles(&self) -> usize {
        self.triangles.len()
    }
}
