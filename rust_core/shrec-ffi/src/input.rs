//! Borrowed host buffers turned into the core's volume, gradients and mesh,
//! each in one conversion pass and with every size checked first.

use crate::error::FfiError;
use rayon::prelude::*;
use shrec::{Gradients, Grid, Mesh, Volume};

/// Sample types a host can hand over (`SHREC_SCALAR_*` in `shrec.h`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalarType {
    U8,
    I16,
    U16,
    I32,
    F32,
    F64,
}

impl ScalarType {
    pub const ALL: [ScalarType; 6] = [
        ScalarType::U8,
        ScalarType::I16,
        ScalarType::U16,
        ScalarType::I32,
        ScalarType::F32,
        ScalarType::F64,
    ];

    /// The C enum value: the position in [`Self::ALL`].
    pub fn from_code(code: i32) -> Result<Self, FfiError> {
        usize::try_from(code)
            .ok()
            .and_then(|i| Self::ALL.get(i).copied())
            .ok_or_else(|| {
                FfiError::invalid(format!(
                    "scalar type {code} is not one of 0 (u8), 1 (i16), 2 (u16), 3 (i32), 4 (f32), 5 (f64)"
                ))
            })
    }

    pub fn size(self) -> usize {
        match self {
            Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::U8 => "u8",
            Self::I16 => "i16",
            Self::U16 => "u16",
            Self::I32 => "i32",
            Self::F32 => "f32",
            Self::F64 => "f64",
        }
    }

    /// One sample from its native-endian bytes, converted the way the NRRD
    /// reader converts the same type, so that a host's array and the same
    /// array in a file give the same mesh.
    #[inline]
    fn read(self, b: &[u8]) -> f32 {
        match self {
            Self::U8 => f32::from(b[0]),
            Self::I16 => f32::from(i16::from_ne_bytes([b[0], b[1]])),
            Self::U16 => f32::from(u16::from_ne_bytes([b[0], b[1]])),
            Self::I32 => i32::from_ne_bytes([b[0], b[1], b[2], b[3]]) as f32,
            Self::F32 => f32::from_ne_bytes([b[0], b[1], b[2], b[3]]),
            Self::F64 => {
                f64::from_ne_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]) as f32
            }
        }
    }
}

/// Where a volume's samples lie and how the grid is placed.
#[derive(Debug, Clone, Copy)]
pub struct VolumeInput<'a> {
    /// The samples' bytes, x fastest, in the host's byte order and at any
    /// alignment.
    pub bytes: &'a [u8],
    pub scalar_type: ScalarType,
    pub dims: [usize; 3],
    pub spacing: [f64; 3],
    pub origin: [f64; 3],
}

/// Samples converted per parallel chunk; the result does not depend on how
/// the chunks are shared out.
const CHUNK: usize = 1 << 16;

impl VolumeInput<'_> {
    pub fn grid(&self) -> Result<Grid, FfiError> {
        Ok(Grid::new(self.dims, self.spacing, self.origin)?)
    }

    /// The core's volume: the sizes checked, then one conversion pass.
    pub fn to_volume(&self) -> Result<Volume, FfiError> {
        let grid = self.grid()?;
        let n = grid.num_vertices();
        let size = self.scalar_type.size();
        check_count(
            "scalar array",
            self.bytes.len() / size,
            n,
            self.scalar_type.name(),
        )?;
        let mut values = vec![0f32; n];
        let t = self.scalar_type;
        values
            .par_chunks_mut(CHUNK)
            .zip(self.bytes.par_chunks(CHUNK * size))
            .for_each(|(out, bytes)| {
                for (v, b) in out.iter_mut().zip(bytes.chunks_exact(size)) {
                    *v = t.read(b);
                }
            });
        Ok(Volume::new(grid, values)?)
    }
}

fn check_count(what: &str, got: usize, expected: usize, unit: &str) -> Result<(), FfiError> {
    if got == expected {
        Ok(())
    } else {
        Err(FfiError::invalid(format!(
            "{what} has {got} {unit} values, expected {expected}"
        )))
    }
}

/// Gradients given as three `f32` per grid vertex (x fastest; a vector of
/// magnitude at most [`shrec::MISSING_GRADIENT_MAGNITUDE`] counts as missing).
pub fn to_gradients(grid: &Grid, xyz: &[f32]) -> Result<Gradients, FfiError> {
    let n = grid.num_vertices();
    if xyz.len() != 3 * n {
        return Err(FfiError::invalid(format!(
            "gradient array has {} f32 values, expected {} (3 per grid vertex)",
            xyz.len(),
            3 * n
        )));
    }
    let mut values = vec![[0f32; 3]; n];
    values
        .par_chunks_mut(CHUNK)
        .zip(xyz.par_chunks(3 * CHUNK))
        .for_each(|(out, xyz)| {
            for (g, v) in out.iter_mut().zip(xyz.chunks_exact(3)) {
                *g = [v[0], v[1], v[2]];
            }
        });
    let gradients = Gradients::new(grid, values)?;
    gradients.check_usable()?;
    Ok(gradients)
}

/// A triangle mesh from flat arrays: three coordinates per vertex and three
/// vertex indices per triangle. The remesher checks the indices and values.
pub fn to_mesh(positions: &[f32], triangles: &[u32]) -> Result<Mesh, FfiError> {
    if positions.len() % 3 != 0 {
        return Err(FfiError::invalid(format!(
            "position array has {} values, not a multiple of 3",
            positions.len()
        )));
    }
    if triangles.len() % 3 != 0 {
        return Err(FfiError::invalid(format!(
            "triangle index array has {} values, not a multiple of 3",
            triangles.len()
        )));
    }
    Ok(Mesh {
        positions: positions
            .chunks_exact(3)
            .map(|p| [p[0], p[1], p[2]])
            .collect(),
        triangles: triangles
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect(),
        feature_kind: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_type_converts_like_the_nrrd_reader() {
        let samples = [0.0f64, 1.0, 2.0, 100.0];
        for t in ScalarType::ALL {
            let bytes: Vec<u8> = samples
                .iter()
                .flat_map(|&x| match t {
                    ScalarType::U8 => vec![x as u8],
                    ScalarType::I16 => (x as i16).to_ne_bytes().to_vec(),
                    ScalarType::U16 => (x as u16).to_ne_bytes().to_vec(),
                    ScalarType::I32 => (x as i32).to_ne_bytes().to_vec(),
                    ScalarType::F32 => (x as f32).to_ne_bytes().to_vec(),
                    ScalarType::F64 => x.to_ne_bytes().to_vec(),
                })
                .collect();
            // An odd start: the host's buffer need not be aligned.
            let mut shifted = vec![0u8];
            shifted.extend_from_slice(&bytes);
            let input = VolumeInput {
                bytes: &shifted[1..],
                scalar_type: t,
                dims: [2, 2, 1 + 1],
                spacing: [1.0; 3],
                origin: [0.0; 3],
            };
            let err = input.to_volume().unwrap_err();
            assert_eq!(
                err.message,
                format!("scalar array has 4 {} values, expected 8", t.name())
            );
            let input = VolumeInput {
                dims: [2, 2, 1],
                ..input
            };
            // A grid one vertex thin is refused by the core, with its message.
            assert_eq!(
                input.to_volume().unwrap_err().message,
                "grid has 1 vertices along z; at least 2 are needed"
            );
            let input = VolumeInput {
                dims: [2, 1 + 1, 1 + 1],
                bytes: &[shifted[1..].to_vec(), shifted[1..].to_vec()].concat(),
                ..input
            };
            let v = input.to_volume().unwrap();
            assert_eq!(&v.values()[..4], &[0.0, 1.0, 2.0, 100.0], "{}", t.name());
        }
    }

    #[test]
    fn bad_codes_and_sizes_are_named() {
        assert_eq!(
            ScalarType::from_code(6).unwrap_err().message,
            "scalar type 6 is not one of 0 (u8), 1 (i16), 2 (u16), 3 (i32), 4 (f32), 5 (f64)"
        );
        let grid = Grid::new([2, 2, 2], [1.0; 3], [0.0; 3]).unwrap();
        assert_eq!(
            to_gradients(&grid, &[0.0; 23]).unwrap_err().message,
            "gradient array has 23 f32 values, expected 24 (3 per grid vertex)"
        );
        assert_eq!(
            to_mesh(&[0.0; 4], &[]).unwrap_err().message,
            "position array has 4 values, not a multiple of 3"
        );
        assert_eq!(
            to_mesh(&[0.0; 3], &[0, 0]).unwrap_err().message,
            "triangle index array has 2 values, not a multiple of 3"
        );
    }
}
