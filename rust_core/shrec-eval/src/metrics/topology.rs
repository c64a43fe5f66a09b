//! Connectivity shared by the validity checks and the degree test: the
//! undirected edges of the well-formed triangles with the faces on each, and
//! the faces around each vertex.

use super::geom::Prepared;
use rayon::prelude::*;

/// One incidence of a face on an undirected edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Incidence {
    /// `lo << 32 | hi` for the edge's vertex indices lo < hi.
    key: u64,
    /// The face.
    pub tri: u32,
    /// The face traverses the edge from lo to hi.
    pub forward: bool,
}

/// The undirected edges of the well-formed triangles, each with the list of
/// faces on it (a run of `incidences`).
#[derive(Debug)]
pub(crate) struct EdgeTable {
    /// Sorted by edge, then face: unique elements, so the parallel unstable
    /// sort gives the same order for any thread count.
    pub incidences: Vec<Incidence>,
    /// `(start, len)` runs of `incidences`, one per undirected edge.
    pub edges: Vec<(u32, u32)>,
}

impl EdgeTable {
    pub(crate) fn new(prep: &Prepared) -> Self {
        let mut incidences: Vec<Incidence> = (0..prep.num_triangles())
            .into_par_iter()
            .filter(|&t| prep.class[t].well_formed())
            .flat_map_iter(|t| {
                let v = prep.mesh.triangles[t];
                (0..3).map(move |k| {
                    let (a, b) = (v[k], v[(k + 1) % 3]);
                    Incidence {
                        key: (u64::from(a.min(b)) << 32) | u64::from(a.max(b)),
                        tri: t as u32,
                        forward: a < b,
                    }
                })
            })
            .collect();
        incidences.par_sort_unstable();
        let mut edges = Vec::with_capacity(incidences.len() / 2 + 1);
        let mut start = 0;
        while start < incidences.len() {
            let mut end = start + 1;
            while end < incidences.len() && incidences[end].key == incidences[start].key {
                end += 1;
            }
            edges.push((start as u32, (end - start) as u32));
            start = end;
        }
        EdgeTable { incidences, edges }
    }

    /// The faces on edge `e`.
    pub(crate) fn faces(&self, e: usize) -> &[Incidence] {
        let (s, l) = self.edges[e];
        &self.incidences[s as usize..(s + l) as usize]
    }

    /// The two vertex indices (lo < hi) of edge `e`.
    pub(crate) fn vertices(&self, e: usize) -> (u32, u32) {
        let key = self.incidences[self.edges[e].0 as usize].key;
        ((key >> 32) as u32, key as u32)
    }
}

/// Faces around each vertex (compressed rows), well-formed triangles only.
#[derive(Debug)]
pub(crate) struct VertexFaces {
    offsets: Vec<u32>,
    faces: Vec<u32>,
}

impl VertexFaces {
    pub(crate) fn new(prep: &Prepared) -> Self {
        let nv = prep.pos.len();
        let mut offsets = vec![0u32; nv + 1];
        for (t, c) in prep.class.iter().enumerate() {
            if c.well_formed() {
                for &v in &prep.mesh.triangles[t] {
                    offsets[v as usize + 1] += 1;
                }
            }
        }
        for i in 0..nv {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut faces = vec![0u32; offsets[nv] as usize];
        for (t, c) in prep.class.iter().enumerate() {
            if c.well_formed() {
                for &v in &prep.mesh.triangles[t] {
                    faces[fill[v as usize] as usize] = t as u32;
                    fill[v as usize] += 1;
                }
            }
        }
        VertexFaces { offsets, faces }
    }

    pub(crate) fn faces(&self, v: usize) -> &[u32] {
        &self.faces[self.offsets[v] as usize..self.offsets[v + 1] as usize]
    }
}
