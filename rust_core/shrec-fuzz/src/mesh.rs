//! The mesh harness: one reader on the bytes, then the mesh written in every
//! format and read back.

use shrec::Mesh;
use shrec_io::mesh::{read_mesh_from_bytes, write_mesh_to, MeshFormat};

use crate::{same_f32, same_points};

/// The formats that keep a mesh's vertices and triangles as they are.
const INDEXED: [MeshFormat; 4] = [
    MeshFormat::Ply { ascii: true },
    MeshFormat::Ply { ascii: false },
    MeshFormat::Obj,
    MeshFormat::Off,
];

/// Reads `data` as a mesh file of `format` and checks:
///
/// - no panic, and an error has a message;
/// - a mesh read has every triangle index below its vertex count, and
///   feature kinds (only PLY has them) for every vertex or none;
/// - written as PLY (ascii and binary), OBJ and OFF and read back, it has
///   the same vertices (bit for bit, any NaN for a NaN), triangles, and
///   feature kinds where the format keeps them;
/// - written as STL and read back, every triangle keeps its corners'
///   positions (STL merges equal positions, 0 and -0 alike).
pub fn mesh(data: &[u8], format: MeshFormat) {
    let m = match read_mesh_from_bytes(data, format) {
        Ok(m) => m,
        Err(e) => {
            assert!(!e.to_string().is_empty(), "empty message for {e:?}");
            return;
        }
    };
    check_mesh(&m);
    if let Some(kinds) = &m.feature_kind {
        assert!(
            matches!(format, MeshFormat::Ply { .. }),
            "{format} gave feature kinds {kinds:?}"
        );
    }
    for out in INDEXED {
        let back = write_and_read(&m, out);
        assert!(
            same_points(&back.positions, &m.positions),
            "{format} -> {out}: vertices differ"
        );
        assert_eq!(back.triangles, m.triangles, "{format} -> {out}: triangles");
        let kinds = match out {
            MeshFormat::Ply { .. } => m.feature_kind.clone(),
            _ => None,
        };
        assert_eq!(back.feature_kind, kinds, "{format} -> {out}: feature kinds");
    }
    let stl = write_and_read(&m, MeshFormat::Stl);
    assert_eq!(
        stl.triangles.len(),
        m.triangles.len(),
        "{format} -> STL: triangle count"
    );
    for (t, (a, b)) in m.triangles.iter().zip(&stl.triangles).enumerate() {
        for c in 0..3 {
            let (p, q) = (m.positions[a[c] as usize], stl.positions[b[c] as usize]);
            let same = (0..3).all(|k| same_f32(p[k], q[k]) || p[k] == q[k]);
            assert!(
                same,
                "{format} -> STL: triangle {t} corner {c}: {p:?} became {q:?}"
            );
        }
    }
}

fn check_mesh(m: &Mesh) {
    let n = m.positions.len();
    for (t, tri) in m.triangles.iter().enumerate() {
        assert!(
            tri.iter().all(|&v| (v as usize) < n),
            "triangle {t} {tri:?} with {n} vertices"
        );
    }
    if let Some(k) = &m.feature_kind {
        assert_eq!(k.len(), n, "feature kinds for {n} vertices");
    }
}

fn write_and_read(m: &Mesh, format: MeshFormat) -> Mesh {
    let mut bytes = Vec::new();
    write_mesh_to(&mut bytes, m, format)
        .unwrap_or_else(|e| panic!("writing a mesh that was read as {format}: {e}"));
    let back = read_mesh_from_bytes(&bytes, format)
        .unwrap_or_else(|e| panic!("reading back the {format} just written: {e}"));
    check_mesh(&back);
    back
}
