//! Mesh readers and writers: round trips, files from other writers, and
//! malformed inputs that must give clear errors.

use std::path::Path;

use shrec::{FeatureKind, Mesh};
use shrec_io::mesh::{
    read_mesh, read_mesh_from_bytes, write_mesh, write_mesh_to, MeshFormat, MeshIoError,
};

const PLY_BINARY: MeshFormat = MeshFormat::Ply { ascii: false };
const PLY_ASCII: MeshFormat = MeshFormat::Ply { ascii: true };

/// A tetrahedron whose coordinates are awkward for text round trips.
fn tetrahedron(with_kinds: bool) -> Mesh {
    Mesh {
        positions: vec![
            [0.1, -0.0, 1.0e-30],
            [3.402_823_5e38, 1.0e-45, -7.25],
            [1.0 / 3.0, f32::INFINITY, 123_456.79],
            [-2.5e-7, 0.3, f32::NEG_INFINITY],
        ],
        triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        feature_kind: with_kinds.then(|| {
            vec![
                FeatureKind::Smooth,
                FeatureKind::Edge,
                FeatureKind::Corner,
                FeatureKind::Edge,
            ]
        }),
    }
}

fn bits(mesh: &Mesh) -> Vec<[u32; 3]> {
    mesh.positions.iter().map(|p| p.map(f32::to_bits)).collect()
}

fn to_bytes(mesh: &Mesh, format: MeshFormat) -> Vec<u8> {
    let mut out = Vec::new();
    write_mesh_to(&mut out, mesh, format).unwrap();
    out
}

fn read_err(bytes: &[u8], format: MeshFormat) -> MeshIoError {
    match read_mesh_from_bytes(bytes, format) {
        Ok(m) => panic!("expected an error, read {m:?}"),
        Err(e) => e,
    }
}

fn assert_msg(e: &MeshIoError, expected: &str) {
    assert_eq!(e.to_string(), expected);
}

#[test]
fn ply_round_trip_binary_and_ascii_keeps_everything() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = tetrahedron(true);
    for (name, format) in [("bin.ply", PLY_BINARY), ("ascii.PLY", PLY_ASCII)] {
        let path = dir.path().join(name);
        write_mesh(&path, &mesh, format).unwrap();
        let back = read_mesh(&path).unwrap();
        assert_eq!(bits(&back), bits(&mesh), "{name}");
        assert_eq!(back.triangles, mesh.triangles, "{name}");
        assert_eq!(back.feature_kind, mesh.feature_kind, "{name}");
    }
    let ascii = String::from_utf8(to_bytes(&mesh, PLY_ASCII)).unwrap();
    assert!(ascii.starts_with("ply\nformat ascii 1.0\ncomment written by shrec\n"));
    assert!(ascii.contains("property uchar feature_kind\n"));
    assert!(ascii.contains("property list uchar int vertex_indices\n"));
    let binary = to_bytes(&mesh, PLY_BINARY);
    let header = b"end_header\n";
    let body = binary
        .windows(header.len())
        .position(|w| w == header)
        .unwrap()
        + header.len();
    assert_eq!(binary.len() - body, 4 * 13 + 4 * 13);
}

#[test]
fn ply_without_feature_kinds_reads_none() {
    let mesh = tetrahedron(false);
    for format in [PLY_BINARY, PLY_ASCII] {
        let bytes = to_bytes(&mesh, format);
        assert!(!String::from_utf8_lossy(&bytes).contains("feature_kind"));
        let back = read_mesh_from_bytes(&bytes, format).unwrap();
        assert_eq!(back.feature_kind, None);
        assert_eq!(bits(&back), bits(&mesh));
    }
}

#[test]
fn obj_and_off_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = tetrahedron(true);
    for (name, format) in [("m.obj", MeshFormat::Obj), ("m.off", MeshFormat::Off)] {
        let path = dir.path().join(name);
        write_mesh(&path, &mesh, format).unwrap();
        let back = read_mesh(&path).unwrap();
        assert_eq!(bits(&back), bits(&mesh), "{name}");
        assert_eq!(back.triangles, mesh.triangles, "{name}");
        assert_eq!(back.feature_kind, None, "{name}");
    }
    let obj = String::from_utf8(to_bytes(&mesh, MeshFormat::Obj)).unwrap();
    assert!(obj.contains("\nf 1 3 2\n"), "{obj}");
    let off = String::from_utf8(to_bytes(&mesh, MeshFormat::Off)).unwrap();
    assert!(off.starts_with("OFF\n4 4 0\n"), "{off}");
    assert!(off.ends_with("3 0 3 2\n"), "{off}");
}

#[test]
fn stl_size_normal_and_welded_read_back() {
    let mesh = tetrahedron(false);
    let bytes = to_bytes(&mesh, MeshFormat::Stl);
    assert_eq!(bytes.len(), 84 + 50 * mesh.triangles.len());
    assert!(!bytes.starts_with(b"solid"));
    assert_eq!(u32::from_le_bytes(bytes[80..84].try_into().unwrap()), 4);

    let known = Mesh {
        positions: vec![
            [1.0, 0.0, 0.0],
            [1.0, 2.0, 0.0],
            [1.0, 0.0, 2.0],
            [5.0, 5.0, 5.0],
        ],
        triangles: vec![[0, 1, 2], [3, 3, 3]],
        feature_kind: None,
    };
    let bytes = to_bytes(&known, MeshFormat::Stl);
    let f = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    // (b - a) x (c - a) = (0,2,0) x (0,0,2) = (4,0,0): the normal is +x.
    assert_eq!([f(84), f(88), f(92)], [1.0, 0.0, 0.0]);
    assert_eq!([f(96), f(100), f(104)], [1.0, 0.0, 0.0]);
    assert_eq!(&bytes[84 + 48..84 + 50], &[0, 0]);
    // The degenerate triangle gets a zero normal.
    assert_eq!([f(134), f(138), f(142)], [0.0, 0.0, 0.0]);

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tet.stl");
    write_mesh(&path, &mesh, MeshFormat::Stl).unwrap();
    let back = read_mesh(&path).unwrap();
    // Welding numbers vertices in order of first use; the corners of each
    // triangle must still be the same, bit for bit.
    assert_eq!(back.positions.len(), mesh.positions.len());
    let corners = |m: &Mesh| -> Vec<[[u32; 3]; 3]> {
        m.triangles
            .iter()
            .map(|t| t.map(|v| m.positions[v as usize].map(f32::to_bits)))
            .collect()
    };
    assert_eq!(corners(&back), corners(&mesh));
}

#[test]
fn ply_from_another_writer_with_extra_properties_and_elements() {
    let text = b"ply\r\n\
        format ascii 1.0\r\n\
        comment made by hand\r\n\
        obj_info nothing\r\n\
        element material 2\r\n\
        property uchar red\r\n\
        property list uint8 float32 weights\r\n\
        element vertex 4\r\n\
        property float nx\r\n\
        property double x\r\n\
        property float y\r\n\
        property int z\r\n\
        property float ny\r\n\
        property float nz\r\n\
        property uchar red\r\n\
        property uchar green\r\n\
        property uchar blue\r\n\
        element face 2\r\n\
        property uchar flags\r\n\
        property list uchar uint vertex_index\r\n\
        property list int int texnumber\r\n\
        element edge 1\r\n\
        property int vertex1\r\n\
        property int vertex2\r\n\
        end_header\r\n\
        255 2 0.5 0.25\r\n\
        0 0\r\n\
        0 0.5 0 0 0 1 255 0 0\r\n\
        0 1.5 0 0 0 1 0 255 0\r\n\
        0 1.5 1 0 0 1 0 0 255\r\n\
        0 0.5 1 -3 0 1 9 9 9\r\n\
        7 4 0 1 2 3 1 5\r\n\
        0 3 3 1 0 0\r\n\
        0 1\r\n";
    let m = read_mesh_from_bytes(text, PLY_ASCII).unwrap();
    assert_eq!(
        m.positions,
        vec![
            [0.5, 0.0, 0.0],
            [1.5, 0.0, 0.0],
            [1.5, 1.0, 0.0],
            [0.5, 1.0, -3.0]
        ]
    );
    // The quad is fanned around its first vertex.
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [3, 1, 0]]);
    assert_eq!(m.feature_kind, None);
}

/// Builds a big-endian PLY with mixed types and an element between vertices
/// and faces, as a writer on another machine might.
fn big_endian_ply(face_indices: &[u32], vertex_count: u32) -> Vec<u8> {
    let mut b = format!(
        "ply\nformat binary_big_endian 1.0\nelement vertex {vertex_count}\n\
         property double x\nproperty float y\nproperty short z\nproperty char feature_kind\n\
         property list uchar ushort junk\n\
         element camera 1\nproperty float view\n\
         element face 1\nproperty list ushort int vertex_indices\nend_header\n"
    )
    .into_bytes();
    let coords = [
        (0.25f64, -1.5f32, -2i16, 2i8),
        (1.0, 0.0, 7, 0),
        (0.0, 1.0e-3, 300, 1),
    ];
    for (x, y, z, k) in coords.iter().cycle().take(vertex_count as usize) {
        b.extend_from_slice(&x.to_be_bytes());
        b.extend_from_slice(&y.to_be_bytes());
        b.extend_from_slice(&z.to_be_bytes());
        b.extend_from_slice(&k.to_be_bytes());
        b.push(2);
        b.extend_from_slice(&0xBEEFu16.to_be_bytes());
        b.extend_from_slice(&0xCAFEu16.to_be_bytes());
    }
    b.extend_from_slice(&42.0f32.to_be_bytes());
    b.extend_from_slice(&(face_indices.len() as u16).to_be_bytes());
    for &i in face_indices {
        b.extend_from_slice(&(i as i32).to_be_bytes());
    }
    b
}

#[test]
fn big_endian_binary_ply() {
    let m = read_mesh_from_bytes(&big_endian_ply(&[0, 1, 2], 3), PLY_BINARY).unwrap();
    assert_eq!(
        m.positions,
        vec![[0.25, -1.5, -2.0], [1.0, 0.0, 7.0], [0.0, 1.0e-3, 300.0]]
    );
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    assert_eq!(
        m.feature_kind,
        Some(vec![
            FeatureKind::Corner,
            FeatureKind::Smooth,
            FeatureKind::Edge
        ])
    );
    // A pentagon becomes a fan of three triangles.
    let m = read_mesh_from_bytes(&big_endian_ply(&[4, 0, 1, 2, 3], 5), PLY_BINARY).unwrap();
    assert_eq!(m.triangles, vec![[4, 0, 1], [4, 1, 2], [4, 2, 3]]);
}

#[test]
fn obj_corner_forms_negative_indices_and_polygons() {
    let text = b"# exported\nmtllib m.mtl\no quad\n\
        v 0 0 0\nv 1 0 0 1.0\nv 1 1 0\nv 0 1 0 0.5 0.5 0.5\n\
        vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n\
        g side\nusemtl red\ns 1\n\
        f 1/1/1 2/2/2 3/3/3 4/4/4\n\
        v 0 0 1\n\
        f -5//1 -4//1 -1//1\n\
        f 2/2 3/3 -1/1\n\
        l 1 2\n";
    let m = read_mesh_from_bytes(text, MeshFormat::Obj).unwrap();
    assert_eq!(m.positions.len(), 5);
    assert_eq!(m.positions[1], [1.0, 0.0, 0.0]);
    assert_eq!(
        m.triangles,
        vec![[0, 1, 2], [0, 2, 3], [0, 1, 4], [1, 2, 4]]
    );
    assert_eq!(m.feature_kind, None);
}

#[test]
fn off_with_comments_and_polygons() {
    let text = b"OFF\n# a unit square and a triangle\n\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0 # four\n\
                 0 0 1\n4 0 1 2 3\n3 0 1 4\n";
    let m = read_mesh_from_bytes(text, MeshFormat::Off).unwrap();
    assert_eq!(m.positions.len(), 5);
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 4]]);
}

// ---- malformed inputs: each gives its own clear error ----

const PLY_TRIANGLE_HEADER: &str = "ply\nformat ascii 1.0\nelement vertex 3\n\
    property float x\nproperty float y\nproperty float z\n\
    element face 1\nproperty list uchar int vertex_indices\nend_header\n";

#[test]
fn malformed_truncated_binary_ply() {
    let bytes = to_bytes(&tetrahedron(true), PLY_BINARY);
    // Cut in the middle of the third vertex.
    let header_len = bytes.len() - 8 * 13;
    let e = read_err(&bytes[..header_len + 2 * 13 + 5], PLY_BINARY);
    assert!(matches!(
        e,
        MeshIoError::Truncated {
            expected: 4,
            read: 2,
            ..
        }
    ));
    assert_msg(
        &e,
        "PLY: data ends early: expected 4 vertex elements, read 2",
    );
    // Cut in the faces.
    let e = read_err(&bytes[..bytes.len() - 1], PLY_BINARY);
    assert_msg(&e, "PLY: data ends early: expected 4 face elements, read 3");
}

#[test]
fn malformed_index_out_of_range() {
    let text = format!("{PLY_TRIANGLE_HEADER}0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
    let e = read_err(text.as_bytes(), PLY_ASCII);
    assert_msg(
        &e,
        "PLY: face 0: vertex index 3 is out of range (the mesh has 3 vertices)",
    );
    let text = format!("{PLY_TRIANGLE_HEADER}0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n");
    assert!(matches!(
        read_err(text.as_bytes(), PLY_ASCII),
        MeshIoError::IndexOutOfRange { index: -1, .. }
    ));
    let e = read_err(
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 -4 2\n",
        MeshFormat::Obj,
    );
    assert_msg(
        &e,
        "OBJ: face 1 (line 5): vertex index -4 is out of range (the mesh has 3 vertices)",
    );
    let e = read_err(
        b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
        MeshFormat::Off,
    );
    assert_msg(
        &e,
        "OFF: face 0 (line 6): vertex index 7 is out of range (the mesh has 3 vertices)",
    );
}

#[test]
fn malformed_bad_tokens() {
    let text = format!("{PLY_TRIANGLE_HEADER}0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n");
    let e = read_err(text.as_bytes(), PLY_ASCII);
    assert!(matches!(e, MeshIoError::BadNumber { line: 11, .. }));
    assert_msg(&e, "PLY line 11: expected a number, found 'zero'");
    let e = read_err(b"v 0 0 0\nv 1 0,5 0\n", MeshFormat::Obj);
    assert_msg(&e, "OBJ line 2: expected a number, found '0,5'");
    let e = read_err(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x3\n", MeshFormat::Obj);
    assert_msg(&e, "OBJ line 4: expected a number, found 'x3'");
    let e = read_err(
        b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2.0\n",
        MeshFormat::Off,
    );
    assert_msg(&e, "OFF line 6: expected a number, found '2.0'");
}

#[test]
fn malformed_unknown_format_line() {
    let e = read_err(
        b"ply\nformat binary_middle_endian 1.0\nelement vertex 0\nend_header\n",
        PLY_BINARY,
    );
    assert_msg(
        &e,
        "PLY line 2: unknown format 'binary_middle_endian', expected ascii, \
         binary_little_endian or binary_big_endian",
    );
}

#[test]
fn malformed_missing_vertex_element() {
    let e = read_err(
        b"ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n",
        PLY_ASCII,
    );
    assert!(matches!(e, MeshIoError::MissingVertexElement));
    assert_msg(&e, "PLY header has no 'element vertex'");
}

#[test]
fn malformed_face_with_two_vertices() {
    let text = format!("{PLY_TRIANGLE_HEADER}0 0 0\n1 0 0\n0 1 0\n2 0 1\n");
    let e = read_err(text.as_bytes(), PLY_ASCII);
    assert_msg(&e, "PLY: face 0: has 2 vertices, a face needs at least 3");
    let e = read_err(b"v 0 0 0\nv 1 0 0\nf 1 2\n", MeshFormat::Obj);
    assert_msg(
        &e,
        "OBJ: face 0 (line 3): has 2 vertices, a face needs at least 3",
    );
    let e = read_err(b"OFF\n2 1 0\n0 0 0\n1 0 0\n2 0 1\n", MeshFormat::Off);
    assert_msg(
        &e,
        "OFF: face 0 (line 5): has 2 vertices, a face needs at least 3",
    );
}

#[test]
fn malformed_huge_counts_do_not_allocate() {
    // Claims 10^18 vertices but holds 2: must fail fast, not allocate.
    let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000000000\n\
        property float x\nproperty float y\nproperty float z\nend_header\n"
        .to_vec();
    b.extend_from_slice(&[0u8; 24]);
    let e = read_err(&b, PLY_BINARY);
    assert!(e.to_string().contains("exceeds 32-bit indices"), "{e}");
    let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 4294967296\n\
        property float x\nproperty float y\nproperty float z\nend_header\n"
        .to_vec();
    b.extend_from_slice(&[0u8; 24]);
    let e = read_err(&b, PLY_BINARY);
    assert_msg(
        &e,
        "PLY: data ends early: expected 4294967296 vertex elements, read 2",
    );
    // A huge face count and a huge list length.
    let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 0\n\
        property float x\nproperty float y\nproperty float z\n\
        element face 4000000000\nproperty list uint uint vertex_indices\nend_header\n"
        .to_vec();
    b.extend_from_slice(&u32::MAX.to_le_bytes());
    let e = read_err(&b, PLY_BINARY);
    assert_msg(
        &e,
        "PLY: data ends early: expected 4000000000 face elements, read 0",
    );
    let e = read_err(
        b"ply\nformat ascii 1.0\nelement face 4000000000\nproperty list uint int vertex_indices\n\
          element vertex 4294967296\nproperty float x\nproperty float y\nproperty float z\n\
          end_header\n",
        PLY_ASCII,
    );
    assert_msg(
        &e,
        "PLY: data ends early: expected 4000000000 face elements, read 0",
    );
    let e = read_err(
        b"ply\nformat ascii 1.0\nelement vertex 4294967296\nproperty float x\nproperty float y\n\
          property float z\nend_header\n1 2 3\n",
        PLY_ASCII,
    );
    assert_msg(
        &e,
        "PLY: data ends early: expected 4294967296 vertex elements, read 1",
    );
    let e = read_err(
        b"ply\nformat ascii 1.0\nelement vertex 184467440737095516160\n",
        PLY_ASCII,
    );
    assert!(
        e.to_string().contains("is not a non-negative integer"),
        "{e}"
    );
    let e = read_err(b"OFF\n3000000000 3000000000 0\n0 0 0\n", MeshFormat::Off);
    assert_msg(
        &e,
        "OFF: data ends early: expected 3000000000 vertex elements, read 1",
    );
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&u32::MAX.to_le_bytes());
    stl.extend_from_slice(&[0u8; 120]);
    let e = read_err(&stl, MeshFormat::Stl);
    assert_msg(
        &e,
        "STL: data ends early: expected 4294967295 triangle elements, read 2",
    );
}

#[test]
fn malformed_bad_feature_kind() {
    let mut bytes = to_bytes(&tetrahedron(true), PLY_BINARY);
    let vertices_start = bytes.len() - 8 * 13;
    // The feature kind of vertex 2 is the last byte of its 13.
    bytes[vertices_start + 3 * 13 - 1] = 3;
    let e = read_err(&bytes, PLY_BINARY);
    assert!(matches!(e, MeshIoError::BadFeatureKind { vertex: 2, .. }));
    assert_msg(
        &e,
        "PLY: vertex 2: feature_kind 3 is not 0 (smooth), 1 (edge) or 2 (corner)",
    );
    let text = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
                property float z\nproperty float feature_kind\nend_header\n0 0 0 1.5\n";
    let e = read_err(text.as_bytes(), PLY_ASCII);
    assert_msg(
        &e,
        "PLY: vertex 0: feature_kind 1.5 is not 0 (smooth), 1 (edge) or 2 (corner)",
    );
}

#[test]
fn malformed_other_inputs() {
    let e = read_err(b"solid\n", PLY_BINARY);
    assert_msg(&e, "PLY: not a PLY file: the first line is not 'ply'");
    let e = read_err(
        b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n",
        PLY_ASCII,
    );
    assert_msg(&e, "PLY: the header has no end_header line");
    let e = read_err(
        b"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n\
          property float z\nelement face 0\nproperty int vertex_indices\nend_header\n",
        PLY_ASCII,
    );
    assert_msg(&e, "PLY: face property 'vertex_indices' is not a list");
    let e = read_err(b"OFF\n3 1 0\n0 0 0\n1 0 0\n", MeshFormat::Off);
    assert_msg(
        &e,
        "OFF: data ends early: expected 3 vertex elements, read 2",
    );
    let e = read_err(b"OFF\n", MeshFormat::Off);
    assert_msg(&e, "OFF: the file ends before the vertex and face counts");
    let e = read_err(b"v 1 2\n", MeshFormat::Obj);
    assert_msg(&e, "OBJ line 1: a vertex needs 3 coordinates");
    let mut stl = to_bytes(&tetrahedron(false), MeshFormat::Stl);
    stl.truncate(stl.len() - 10);
    let e = read_err(&stl, MeshFormat::Stl);
    assert_msg(
        &e,
        "STL: data ends early: expected 4 triangle elements, read 3",
    );
}

#[test]
fn file_errors_name_the_path() {
    let e = MeshFormat::from_path(Path::new("out/mesh.vtk")).unwrap_err();
    assert_msg(
        &e,
        "cannot tell the mesh format of out/mesh.vtk: unknown extension '.vtk', \
         expected .ply, .obj, .off or .stl",
    );
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.ply");
    let e = read_mesh(&missing).unwrap_err();
    assert!(matches!(e, MeshIoError::Read { .. }));
    assert!(e.to_string().contains("missing.ply"), "{e}");
    let e = write_mesh(
        &dir.path().join("no/such/dir.obj"),
        &tetrahedron(false),
        MeshFormat::Obj,
    )
    .unwrap_err();
    assert!(e.to_string().starts_with("cannot write "), "{e}");
}

#[test]
fn non_finite_coordinates_are_read_as_they_are() {
    let m = read_mesh_from_bytes(b"v nan inf -inf\n", MeshFormat::Obj).unwrap();
    let p = m.positions[0];
    assert!(p[0].is_nan() && p[1] == f32::INFINITY && p[2] == f32::NEG_INFINITY);
}

/// A small deterministic generator, so the test needs no dependency.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        self.0 >> 33
    }
}

#[test]
fn corrupted_inputs_never_panic() {
    let mesh = tetrahedron(true);
    let mut rng = Lcg(7);
    for format in [
        PLY_BINARY,
        PLY_ASCII,
        MeshFormat::Obj,
        MeshFormat::Off,
        MeshFormat::Stl,
    ] {
        let good = to_bytes(&mesh, format);
        // Every prefix.
        for n in 0..good.len() {
            let _ = read_mesh_from_bytes(&good[..n], format);
        }
        // Random byte changes, including digits and separators that keep a
        // text file plausible.
        const SPICE: &[u8] = b"0123456789 -\n/.#e";
        // SHREC_FUZZ_ITERATIONS raises the count for a longer local run.
        let iterations = std::env::var("SHREC_FUZZ_ITERATIONS")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(3000);
        for _ in 0..iterations {
            let mut bad = good.clone();
            for _ in 0..1 + rng.next() % 4 {
                let i = rng.next() as usize % bad.len();
                bad[i] = if rng.next() % 2 == 0 {
                    rng.next() as u8
                } else {
                    SPICE[rng.next() as usize % SPICE.len()]
                };
            }
            if let Ok(m) = read_mesh_from_bytes(&bad, format) {
                let n = m.positions.len() as u32;
                assert!(m.triangles.iter().flatten().all(|&v| v < n));
                if let Some(k) = &m.feature_kind {
                    assert_eq!(k.len(), m.positions.len());
                }
            }
        }
    }
}

#[test]
fn large_binary_ply_writes_fast() {
    // A grid of 500k vertices and about 1M triangles.
    let n = 708u32;
    let positions = (0..n * n)
        .map(|i| [(i % n) as f32 * 0.01, (i / n) as f32 * 0.01, 0.5])
        .collect();
    let mut triangles = Vec::new();
    for y in 0..n - 1 {
        for x in 0..n - 1 {
            let v = y * n + x;
            triangles.push([v, v + 1, v + n + 1]);
            triangles.push([v, v + n + 1, v + n]);
        }
    }
    let mesh = Mesh {
        positions,
        feature_kind: Some(vec![FeatureKind::Smooth; (n * n) as usize]),
        triangles,
    };
    assert!(mesh.triangles.len() > 990_000);
    let start = std::time::Instant::now();
    let mut out = Vec::new();
    write_mesh_to(&mut out, &mesh, PLY_BINARY).unwrap();
    let elapsed = start.elapsed();
    let start = std::time::Instant::now();
    let back = read_mesh_from_bytes(&out, PLY_BINARY).unwrap();
    eprintln!(
        "1M-triangle binary PLY: write {elapsed:?}, read {:?}",
        start.elapsed()
    );
    assert_eq!(back, mesh);
}
