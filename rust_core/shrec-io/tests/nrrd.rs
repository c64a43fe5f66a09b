//! NRRD reader and writer: round trips, hand-built files in the layouts the
//! reference data and other tools use, and malformed files with their exact
//! error messages.

use std::io::Write;
use std::path::Path;
use std::time::Instant;

use flate2::write::GzEncoder;
use flate2::Compression;
use shrec::{Gradients, Grid, Volume};
use shrec_io::nrrd::{
    parse_gradient_volume, parse_scalar_volume, read_gradient_volume, read_scalar_volume,
    write_detached, write_gradient_volume, write_scalar_data, write_scalar_volume, Encoding,
    NrrdError, ScalarData, ScalarType, WriteOptions,
};

fn grid(dims: [usize; 3], spacing: [f64; 3], origin: [f64; 3]) -> Grid {
    Grid::new(dims, spacing, origin).unwrap()
}

fn opts(encoding: Encoding) -> WriteOptions {
    WriteOptions {
        encoding,
        key_values: Vec::new(),
    }
}

/// A header from field lines, ended by the blank line, then `data`.
fn file(fields: &[&str], data: &[u8]) -> Vec<u8> {
    let mut out = b"NRRD0004\n".to_vec();
    for f in fields {
        out.extend_from_slice(f.as_bytes());
        out.push(b'\n');
    }
    out.push(b'\n');
    out.extend_from_slice(data);
    out
}

fn le_floats(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut enc = GzEncoder::new(Vec::new(), Compression::default());
    enc.write_all(bytes).unwrap();
    enc.finish().unwrap()
}

fn scalar_error(bytes: &[u8]) -> String {
    parse_scalar_volume(bytes, None).unwrap_err().to_string()
}

fn gradient_error(bytes: &[u8]) -> String {
    parse_gradient_volume(bytes, None).unwrap_err().to_string()
}

/// Values that exercise each type's range, including both extremes.
fn sample_data(t: ScalarType, n: usize) -> ScalarData {
    let idx = 0..n;
    match t {
        ScalarType::Int8 => ScalarData::Int8(idx.map(|i| (i as i64 * 37 - 128) as i8).collect()),
        ScalarType::UInt8 => ScalarData::UInt8(idx.map(|i| (i * 53 % 256) as u8).collect()),
        ScalarType::Int16 => ScalarData::Int16(
            idx.map(|i| match i {
                0 => i16::MIN,
                1 => i16::MAX,
                _ => (i as i16).wrapping_mul(-311),
            })
            .collect(),
        ),
        ScalarType::UInt16 => ScalarData::UInt16(
            idx.map(|i| if i == 0 { u16::MAX } else { (i * 977) as u16 })
                .collect(),
        ),
        ScalarType::Int32 => ScalarData::Int32(
            idx.map(|i| match i {
                0 => i32::MIN,
                1 => i32::MAX,
                _ => i as i32 * -100_003,
            })
            .collect(),
        ),
        ScalarType::UInt32 => ScalarData::UInt32(
            idx.map(|i| {
                if i == 0 {
                    u32::MAX
                } else {
                    i as u32 * 7_000_001
                }
            })
            .collect(),
        ),
        ScalarType::Float => ScalarData::Float(
            idx.map(|i| {
                if i == 0 {
                    f32::MAX
                } else {
                    i as f32 * -0.37 + 1e-6
                }
            })
            .collect(),
        ),
        ScalarType::Double => ScalarData::Double(
            idx.map(|i| if i == 0 { 1e30 } else { i as f64 / 3.0 - 5.0 })
                .collect(),
        ),
    }
}

#[test]
fn round_trip_every_type_and_encoding() {
    let dir = tempfile::tempdir().unwrap();
    let g = grid([5, 4, 3], [0.5, 1.0, 2.0], [0.0; 3]);
    for t in ScalarType::ALL {
        let data = sample_data(t, g.num_vertices());
        for enc in [Encoding::Raw, Encoding::Gzip] {
            let path = dir.path().join(format!("{t}-{enc}.nrrd"));
            write_scalar_data(&path, &g, &data, &opts(enc)).unwrap();
            let read = read_scalar_volume(&path).unwrap();
            assert_eq!(read.scalar_type, t, "{t} {enc}");
            assert_eq!(*read.volume.grid(), g, "{t} {enc}");
            assert_eq!(read.volume.values(), &data.to_f32()[..], "{t} {enc}");
            assert!(read.key_values.is_empty());
        }
    }
}

#[test]
fn float_volume_round_trip_keeps_bits() {
    let dir = tempfile::tempdir().unwrap();
    let g = grid([3, 3, 3], [1.0; 3], [0.0; 3]);
    let values: Vec<f32> = (0..27)
        .map(|i| f32::from_bits(0x3f80_0001 + i * 12_345))
        .collect();
    let volume = Volume::new(g, values.clone()).unwrap();
    let path = dir.path().join("v.nrrd");
    write_scalar_volume(&path, &volume, &WriteOptions::default()).unwrap();
    let read = read_scalar_volume(&path).unwrap();
    assert_eq!(read.scalar_type, ScalarType::Float);
    assert_eq!(read.volume, volume);
}

#[test]
fn big_endian_files_built_by_hand() {
    let values_i16: [i16; 8] = [-32768, -1, 0, 1, 255, 256, 1000, 32767];
    let data: Vec<u8> = values_i16.iter().flat_map(|v| v.to_be_bytes()).collect();
    let bytes = file(
        &[
            "type: short",
            "dimension: 3",
            "sizes: 2 2 2",
            "encoding: raw",
            "endian: big",
        ],
        &data,
    );
    let read = parse_scalar_volume(&bytes, None).unwrap();
    assert_eq!(read.scalar_type, ScalarType::Int16);
    let expected: Vec<f32> = values_i16.iter().map(|&v| v as f32).collect();
    assert_eq!(read.volume.values(), &expected[..]);

    let values_f64 = [0.5f64, -1.25, 3.0e10, 7.0, -0.0, 1e-3, 2.0, 9.5];
    let data: Vec<u8> = values_f64.iter().flat_map(|v| v.to_be_bytes()).collect();
    let bytes = file(
        &[
            "type: double",
            "dimension: 3",
            "sizes: 2 2 2",
            "encoding: gzip",
            "endian: big",
        ],
        &gzip(&data),
    );
    let read = parse_scalar_volume(&bytes, None).unwrap();
    let expected: Vec<f32> = values_f64.iter().map(|&v| v as f32).collect();
    assert_eq!(read.volume.values(), &expected[..]);

    let values_u32 = [0u32, 1, 2, 3, 70_000, 1 << 24, 5, u32::MAX];
    let data: Vec<u8> = values_u32.iter().flat_map(|v| v.to_be_bytes()).collect();
    let bytes = file(
        &[
            "type: unsigned int",
            "dimension: 3",
            "sizes: 2 2 2",
            "encoding: raw",
            "endian: big",
        ],
        &data,
    );
    let read = parse_scalar_volume(&bytes, None).unwrap();
    let expected: Vec<f32> = values_u32.iter().map(|&v| v as f32).collect();
    assert_eq!(read.volume.values(), &expected[..]);
}

#[test]
fn reference_scalar_layout_byte_by_byte() {
    let (nx, ny, nz) = (3, 4, 5);
    let values: Vec<f32> = (0..nx * ny * nz).map(|i| i as f32 * 0.25 - 3.0).collect();
    let mut bytes = Vec::new();
    bytes.extend_from_slice(b"NRRD0004\n");
    bytes.extend_from_slice(b"type: float\n");
    bytes.extend_from_slice(b"dimension: 3\n");
    bytes.extend_from_slice(format!("sizes: {nx} {ny} {nz}\n").as_bytes());
    bytes.extend_from_slice(b"spacings: 1 1 1\n");
    bytes.extend_from_slice(b"encoding: raw\n");
    bytes.extend_from_slice(b"endian: little\n");
    bytes.extend_from_slice(b"\n");
    bytes.extend_from_slice(&le_floats(&values));

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ref.nrrd");
    std::fs::write(&path, &bytes).unwrap();
    let read = read_scalar_volume(&path).unwrap();
    let g = read.volume.grid();
    assert_eq!(g.dims(), [nx, ny, nz]);
    assert_eq!(g.spacing(), [1.0; 3]);
    assert_eq!(g.origin(), [0.0; 3]);
    assert_eq!(read.volume.values(), &values[..]);
    // x is fastest: sample (1, 2, 3) is at 1 + 3 (2 + 4 * 3).
    assert_eq!(read.volume.value(1, 2, 3), values[1 + 3 * (2 + 4 * 3)]);
}

#[test]
fn reference_gradient_layout_byte_by_byte() {
    let (nx, ny, nz) = (2, 3, 4);
    let n = nx * ny * nz;
    let flat: Vec<f32> = (0..3 * n).map(|i| i as f32 * 0.5).collect();
    let mut bytes = Vec::new();
    bytes.extend_from_slice(b"NRRD0004\n");
    bytes.extend_from_slice(b"type: float\n");
    bytes.extend_from_slice(b"dimension: 4\n");
    bytes.extend_from_slice(format!("sizes: 3 {nx} {ny} {nz}\n").as_bytes());
    bytes.extend_from_slice(b"spacings: nan 1 1 1\n");
    bytes.extend_from_slice(b"encoding: raw\n");
    bytes.extend_from_slice(b"endian: little\n");
    bytes.extend_from_slice(b"\n");
    bytes.extend_from_slice(&le_floats(&flat));

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ref_grad.nrrd");
    std::fs::write(&path, &bytes).unwrap();
    let read = read_gradient_volume(&path).unwrap();
    assert_eq!(read.grid.dims(), [nx, ny, nz]);
    assert_eq!(read.grid.spacing(), [1.0; 3]);
    assert_eq!(read.scalar_type, ScalarType::Float);
    let g = read.gradients.values();
    assert_eq!(g.len(), n);
    // The component is fastest: vertex 5 holds flat[15..18].
    assert_eq!(g[5], [7.5, 8.0, 8.5]);
    assert_eq!(g.as_flattened(), &flat[..]);
}

#[test]
fn gradient_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    for (enc, origin) in [
        (Encoding::Raw, [0.0; 3]),
        (Encoding::Gzip, [-1.5, 2.0, 1e-9]),
    ] {
        let g = grid([4, 3, 2], [0.25, 1.5, 3.0], origin);
        let vectors: Vec<[f32; 3]> = (0..g.num_vertices())
            .map(|v| {
                [
                    v as f32,
                    -(v as f32) * 0.1,
                    if v % 3 == 0 { 0.0 } else { 1.0 },
                ]
            })
            .collect();
        let gradients = Gradients::new(&g, vectors).unwrap();
        let path = dir.path().join(format!("grad-{enc}.nrrd"));
        let o = WriteOptions {
            encoding: enc,
            key_values: vec![("source".into(), "central differences".into())],
        };
        write_gradient_volume(&path, &g, &gradients, &o).unwrap();
        let read = read_gradient_volume(&path).unwrap();
        assert_eq!(read.grid, g);
        assert_eq!(read.gradients, gradients);
        assert_eq!(read.scalar_type, ScalarType::Float);
        assert_eq!(read.key_values, o.key_values);
        // A gradient file is not a scalar volume.
        let e = read_scalar_volume(&path).unwrap_err().to_string();
        assert_eq!(
            e,
            "NRRD header: dimension is 4, expected 3 for a scalar volume \
             (a 4-axis file with sizes 3 X Y Z is a gradient volume)"
        );
    }
}

#[test]
fn origin_and_anisotropic_spacing_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let g = grid([3, 4, 5], [0.1, 2.5, 1.0 / 3.0], [-12.75, 0.3, 1e20]);
    let volume = Volume::new(g, (0..60).map(|i| i as f32).collect()).unwrap();
    let path = dir.path().join("aniso.nrrd");
    write_scalar_volume(&path, &volume, &WriteOptions::default()).unwrap();
    let text = std::fs::read(&path).unwrap();
    let header = String::from_utf8_lossy(&text[..text.len() - 240]);
    assert!(header.contains("space directions: (0.1,0,0) (0,2.5,0) (0,0,0.3333333333333333)"));
    assert!(header.contains("space origin: (-12.75,0.3,1e20)"));
    let read = read_scalar_volume(&path).unwrap();
    assert_eq!(read.volume.grid().spacing(), g.spacing());
    assert_eq!(read.volume.grid().origin(), g.origin());
    assert_eq!(read.volume, volume);
}

#[test]
fn key_values_round_trip_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let g = grid([2, 2, 2], [1.0; 3], [0.0; 3]);
    let pairs = vec![
        ("shrec_isovalue".to_string(), "20.1".to_string()),
        (
            "note".to_string(),
            "two\nlines with a \\ backslash".to_string(),
        ),
        ("with:colon".to_string(), "a := b: c".to_string()),
        ("shrec_isovalue".to_string(), "again".to_string()),
    ];
    let o = WriteOptions {
        encoding: Encoding::Raw,
        key_values: pairs.clone(),
    };
    let path = dir.path().join("kv.nrrd");
    write_scalar_data(&path, &g, &ScalarData::UInt8(vec![1; 8]), &o).unwrap();
    let text = std::fs::read(&path).unwrap();
    assert!(String::from_utf8_lossy(&text).contains("\nshrec_isovalue:=20.1\n"));
    let read = read_scalar_volume(&path).unwrap();
    assert_eq!(read.key_values, pairs);
}

#[test]
fn detached_headers_with_raw_and_gzip_data() {
    let dir = tempfile::tempdir().unwrap();
    let g = grid([3, 2, 2], [1.0, 2.0, 3.0], [0.0; 3]);
    let data = ScalarData::Int16((0..12).map(|i| i * 1000 - 6000).collect());
    for (enc, data_name) in [(Encoding::Raw, "vol.raw"), (Encoding::Gzip, "vol.raw.gz")] {
        let header = dir.path().join("vol.nhdr");
        write_detached(&header, &g, &data, &opts(enc)).unwrap();
        assert!(dir.path().join(data_name).is_file());
        let text = std::fs::read_to_string(&header).unwrap();
        assert!(
            text.contains(&format!("data file: {data_name}\n")),
            "{text}"
        );
        let read = read_scalar_volume(&header).unwrap();
        assert_eq!(*read.volume.grid(), g);
        assert_eq!(read.volume.values(), &data.to_f32()[..]);
        assert_eq!(read.scalar_type, ScalarType::Int16);
    }

    // By hand: a data file in a subfolder, with skipped lines and bytes.
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let values: Vec<f32> = (0..8).map(|i| i as f32).collect();
    let mut raw = b"junk line\nmore junk\nXYZ".to_vec();
    raw.extend_from_slice(&le_floats(&values));
    std::fs::write(dir.path().join("sub/data.bin"), &raw).unwrap();
    std::fs::write(
        dir.path().join("hand.nhdr"),
        "NRRD0005\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\
         endian: little\nline skip: 2\nbyte skip: 3\ndatafile: sub/data.bin\n",
    )
    .unwrap();
    let read = read_scalar_volume(&dir.path().join("hand.nhdr")).unwrap();
    assert_eq!(read.volume.values(), &values[..]);

    // Gzip data, named by absolute path, with a byte skip inside the stream.
    let mut plain = vec![0xAA; 5];
    plain.extend_from_slice(&le_floats(&values));
    let gz_path = dir.path().join("abs.raw.gz");
    std::fs::write(&gz_path, gzip(&plain)).unwrap();
    let header = format!(
        "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: gz\nendian: little\n\
         byte skip: 5\ndata file: {}\n",
        gz_path.display()
    );
    let read = parse_scalar_volume(header.as_bytes(), None).unwrap();
    assert_eq!(read.volume.values(), &values[..]);
}

#[test]
fn byte_skip_minus_one_reads_the_end_and_trailing_data_is_accepted() {
    let values: Vec<f32> = (0..8).map(|i| i as f32 * 2.0).collect();
    let mut data = b"some preamble of any length".to_vec();
    data.extend_from_slice(&le_floats(&values));
    let bytes = file(
        &[
            "type: float",
            "dimension: 3",
            "sizes: 2 2 2",
            "encoding: raw",
            "endian: little",
            "byte skip: -1",
        ],
        &data,
    );
    let read = parse_scalar_volume(&bytes, None).unwrap();
    assert_eq!(read.volume.values(), &values[..]);

    let mut data = le_floats(&values);
    data.extend_from_slice(b"trailing bytes");
    let bytes = file(
        &[
            "type: float",
            "dimension: 3",
            "sizes: 2 2 2",
            "encoding: raw",
            "endian: little",
        ],
        &data,
    );
    assert_eq!(
        parse_scalar_volume(&bytes, None).unwrap().volume.values(),
        &values[..]
    );
}

#[test]
fn ascii_and_hex_encodings_are_read() {
    let bytes = file(
        &[
            "type: int",
            "dimension: 3",
            "sizes: 2 2 2",
            "encoding: ascii",
        ],
        b"1 2 3\n4, 5, 6\n-7 8.5\n",
    );
    let read = parse_scalar_volume(&bytes, None).unwrap();
    assert_eq!(
        read.volume.values(),
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, -7.0, 8.5]
    );

    let bytes = file(
        &[
            "type: ushort",
            "dimension: 3",
            "sizes: 2 2 2",
            "encoding: hex",
            "endian: big",
        ],
        b"0001 0002 0003 0004\n0005 0006 0007 ffff\n",
    );
    let read = parse_scalar_volume(&bytes, None).unwrap();
    assert_eq!(
        read.volume.values(),
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 65535.0]
    );
}

#[test]
fn space_directions_with_named_space_and_flipped_axis() {
    let values: Vec<f32> = (0..8).map(|i| i as f32).collect();
    let bytes = file(
        &[
            "type: float",
            "dimension: 3",
            "space: left-posterior-superior",
            "sizes: 2 2 2",
            "space directions: (-0.5,0,0) (0,2,0) (0,0,3)",
            "space origin: (10, 20, 30)",
            "kinds: space space space",
            "measurement frame: (1,0,0) (0,1,0) (0,0,1)",
            "labels: \"x\" \"y\" \"z\"",
            "encoding: raw",
            "endian: little",
        ],
        &le_floats(&values),
    );
    let read = parse_scalar_volume(&bytes, None).unwrap();
    let g = *read.volume.grid();
    assert_eq!(g.spacing(), [0.5, 2.0, 3.0]);
    assert_eq!(g.origin(), [9.5, 20.0, 30.0]);
    // File sample 0 (at x = 10) is now the grid's last sample along x.
    assert_eq!(read.volume.value(1, 0, 0), 0.0);
    assert_eq!(read.volume.value(0, 0, 0), 1.0);
    assert_eq!(g.position(1, 0, 0), [10.0, 20.0, 30.0]);
    assert_eq!(read.volume.value(1, 1, 1), 6.0);

    let grad = file(
        &[
            "type: float",
            "dimension: 4",
            "sizes: 3 2 2 2",
            "space directions: none (-1,0,0) (0,1,0) (0,0,1)",
            "encoding: raw",
            "endian: little",
        ],
        &le_floats(&[0.0; 24]),
    );
    assert_eq!(
        gradient_error(&grad),
        "NRRD header: axis 1 has a negative step -1: flipped axes are not supported in gradient volumes"
    );
}

#[test]
fn crlf_headers_and_axis_mins() {
    let values: Vec<f32> = (0..8).map(|i| i as f32).collect();
    let mut bytes = b"NRRD0003\r\ntype: float\r\ndimension: 3\r\nsizes: 2 2 2\r\nspacings: 2 2 2\r\naxis mins: 1 2 3\r\nencoding: raw\r\nendian: little\r\n\r\n".to_vec();
    bytes.extend_from_slice(&le_floats(&values));
    let read = parse_scalar_volume(&bytes, None).unwrap();
    assert_eq!(read.volume.grid().origin(), [1.0, 2.0, 3.0]);
    assert_eq!(read.volume.grid().spacing(), [2.0; 3]);
    assert_eq!(read.volume.values(), &values[..]);
}

#[test]
fn reading_200_cubed_floats_is_fast() {
    let dir = tempfile::tempdir().unwrap();
    let g = grid([200, 200, 200], [1.0; 3], [0.0; 3]);
    let volume = Volume::new(g, (0..g.num_vertices()).map(|i| i as f32).collect()).unwrap();
    let path = dir.path().join("big.nrrd");
    write_scalar_volume(&path, &volume, &WriteOptions::default()).unwrap();
    let start = Instant::now();
    let read = read_scalar_volume(&path).unwrap();
    let elapsed = start.elapsed();
    assert_eq!(read.volume, volume);
    // A figure to read with --nocapture, not an assertion: timings belong to benchmarks.
    eprintln!("reading a 200^3 float NRRD took {elapsed:?}");
}

// ---------------------------------------------------------------------------
// Malformed files: each error names the field and the value.

const GOOD: [&str; 5] = [
    "type: float",
    "dimension: 3",
    "sizes: 2 2 2",
    "encoding: raw",
    "endian: little",
];

/// `GOOD` with the field `name` replaced by `line` (or removed when empty).
fn with(name: &str, line: &str) -> Vec<String> {
    let mut out: Vec<String> = GOOD
        .iter()
        .filter(|l| !l.starts_with(&format!("{name}:")))
        .map(|l| l.to_string())
        .collect();
    if !line.is_empty() {
        out.push(line.to_string());
    }
    out
}

fn file_with(name: &str, line: &str, data: &[u8]) -> Vec<u8> {
    let lines = with(name, line);
    let refs: Vec<&str> = lines.iter().map(|s| s.as_str()).collect();
    file(&refs, data)
}

fn eight_floats() -> Vec<u8> {
    le_floats(&[1.0; 8])
}

#[test]
fn error_bad_magic() {
    assert_eq!(
        scalar_error(b"P5 2 2\n255\n"),
        "not a NRRD file: the first line is \"P5 2 2\"; expected NRRD0001 to NRRD0005"
    );
    assert_eq!(
        scalar_error(b""),
        "not a NRRD file: the first line is \"\"; expected NRRD0001 to NRRD0005"
    );
    assert_eq!(
        scalar_error(b"NRRD0009\ntype: float\n"),
        "NRRD version \"NRRD0009\" is not supported; expected NRRD0001 to NRRD0005"
    );
}

#[test]
fn error_missing_sizes() {
    let bytes = file_with("sizes", "", &eight_floats());
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: required field \"sizes\" is missing"
    );
    let bytes = file_with("encoding", "", &eight_floats());
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: required field \"encoding\" is missing"
    );
}

#[test]
fn error_sizes_count_mismatch() {
    let bytes = file_with("sizes", "sizes: 2 2", &eight_floats());
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: sizes has 2 values, expected 3"
    );
    let bytes = file_with("sizes", "sizes: 2 x 2", &eight_floats());
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: sizes value \"x\" is not a positive integer"
    );
}

#[test]
fn error_unknown_type() {
    let bytes = file_with("type", "type: int128", &eight_floats());
    assert_eq!(scalar_error(&bytes), "NRRD header: unknown type \"int128\"");
    let bytes = file_with("type", "type: int64", &eight_floats());
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: type \"int64\" is not supported \
         (supported: int8, uint8, int16, uint16, int32, uint32, float, double)"
    );
}

#[test]
fn error_unsupported_encoding() {
    let bytes = file_with("encoding", "encoding: bzip2", &eight_floats());
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: encoding \"bzip2\" is not supported (supported: raw, gzip, ascii, hex)"
    );
    let bytes = file_with("encoding", "encoding: morse", &eight_floats());
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: unknown encoding \"morse\" (supported: raw, gzip, ascii, hex)"
    );
}

#[test]
fn error_truncated_raw_data() {
    let data = eight_floats();
    let bytes = file(&GOOD, &data[..31]);
    assert_eq!(
        scalar_error(&bytes),
        "NRRD data: expected 32 bytes of raw data, found 31: the data are truncated"
    );
    let bytes = file_with("byte skip", "byte skip: 4", &data);
    assert_eq!(
        scalar_error(&bytes),
        "NRRD data: expected 32 bytes of raw data after the byte skip, found 28: the data are truncated"
    );
}

#[test]
fn error_truncated_and_corrupt_gzip() {
    // Incompressible data so that cutting the stream cuts the samples.
    let mut state = 12345u32;
    let noise: Vec<f32> = (0..1000)
        .map(|_| {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            f32::from_bits(state >> 2)
        })
        .collect();
    let gz = gzip(&le_floats(&noise));
    let fields = [
        "type: float",
        "dimension: 3",
        "sizes: 10 10 10",
        "encoding: gzip",
        "endian: little",
    ];

    let e = parse_scalar_volume(&file(&fields, &gz[..gz.len() / 2]), None).unwrap_err();
    match &e {
        NrrdError::Truncated {
            expected, found, ..
        } => {
            assert_eq!(*expected, 4000);
            assert!(*found < 4000, "{found}");
        }
        other => panic!("expected a truncation error, got {other}"),
    }
    let msg = e.to_string();
    assert!(
        msg.starts_with("NRRD data: expected 4000 bytes of gzip-decompressed data, found ")
            && msg.ends_with(": the data are truncated"),
        "{msg}"
    );

    // A valid stream that holds too few samples.
    let short = gzip(&le_floats(&noise[..10]));
    assert_eq!(
        scalar_error(&file(&fields, &short)),
        "NRRD data: expected 4000 bytes of gzip-decompressed data, found 40: the data are truncated"
    );

    let mut corrupt = gz.clone();
    for b in &mut corrupt[20..60] {
        *b ^= 0x5a;
    }
    let msg = scalar_error(&file(&fields, &corrupt));
    assert!(
        msg.starts_with("NRRD data: the gzip stream is corrupt: "),
        "{msg}"
    );

    let msg = scalar_error(&file(&fields, b"this is not gzip at all"));
    assert!(
        msg.starts_with("NRRD data: the gzip stream is corrupt: "),
        "{msg}"
    );
}

#[test]
fn error_rotated_space_directions() {
    let bytes = file_with(
        "space directions",
        "space directions: (0.7071,0.7071,0) (-0.7071,0.7071,0) (0,0,1)",
        &eight_floats(),
    );
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: space directions vector \"(0.7071,0.7071,0)\" of axis 0 is not along x: \
         rotated frames are not supported"
    );
    let bytes = file_with(
        "space directions",
        "space directions: (1,0,0) (0,1,0)",
        &eight_floats(),
    );
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: space directions has 2 values, expected 3"
    );
    let bytes = file_with(
        "space directions",
        "space directions: (1,0,0) (0,1) (0,0,1)",
        &eight_floats(),
    );
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: space directions vector \"(0,1)\" has 2 components, expected 3"
    );
}

#[test]
fn error_non_numeric_spacing() {
    let bytes = file_with("spacings", "spacings: 1 abc 1", &eight_floats());
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: spacings value \"abc\" is not a number"
    );
}

#[test]
fn error_zero_spacing() {
    let bytes = file_with("spacings", "spacings: 1 0 1", &eight_floats());
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: spacings value 0 of axis 1 must be a non-zero finite number"
    );
    let bytes = file_with(
        "space directions",
        "space directions: (1,0,0) (0,0,0) (0,0,1)",
        &eight_floats(),
    );
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: space directions vector \"(0,0,0)\" of axis 1 is zero"
    );
}

#[test]
fn error_missing_detached_data_file() {
    let dir = tempfile::tempdir().unwrap();
    let header = dir.path().join("lonely.nhdr");
    let mut text = format!("NRRD0004\n{}", GOOD.join("\n"));
    text.push_str("\ndata file: missing.raw\n");
    std::fs::write(&header, text).unwrap();
    let msg = read_scalar_volume(&header).unwrap_err().to_string();
    let expected_path = dir.path().join("missing.raw");
    assert!(
        msg.starts_with(&format!(
            "NRRD header: data file \"missing.raw\" cannot be read ({}): ",
            expected_path.display()
        )),
        "{msg}"
    );
    let absent = dir.path().join("absent.nrrd");
    let msg = read_scalar_volume(&absent).unwrap_err().to_string();
    assert!(
        msg.starts_with(&format!("cannot read {}: ", absent.display())),
        "{msg}"
    );

    let mut text = format!("NRRD0004\n{}", GOOD.join("\n"));
    text.push_str("\ndata file: LIST\nslice0.raw\n");
    assert_eq!(
        scalar_error(text.as_bytes()),
        "NRRD header: data file: LIST (several data files) is not supported"
    );
}

#[test]
fn error_huge_sizes() {
    let bytes = file_with("sizes", "sizes: 18446744073709551615 2 2", &eight_floats());
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: sizes 18446744073709551615 2 2 overflow the addressable number of bytes"
    );
    // 10^12 samples that do not overflow: must fail on the data length at once.
    let bytes = file_with("sizes", "sizes: 10000 10000 10000", &eight_floats());
    assert_eq!(
        scalar_error(&bytes),
        "NRRD data: expected 4000000000000 bytes of raw data, found 32: the data are truncated"
    );
    let gz_huge = file(
        &[
            "type: float",
            "dimension: 3",
            "sizes: 10000 10000 10000",
            "encoding: gzip",
            "endian: little",
        ],
        &gzip(&eight_floats()),
    );
    assert_eq!(
        scalar_error(&gz_huge),
        "NRRD data: expected 4000000000000 bytes of gzip-decompressed data, found 32: the data are truncated"
    );
    // Reaching this line at all shows nothing was allocated for the claimed size.
}

#[test]
fn error_missing_endian_for_int16() {
    let bytes = file(
        &[
            "type: int16",
            "dimension: 3",
            "sizes: 2 2 2",
            "encoding: raw",
        ],
        &[0; 16],
    );
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: endian is missing; it is required for type int16 with raw encoding"
    );
    // One-byte samples need no byte order.
    let bytes = file(
        &[
            "type: uchar",
            "dimension: 3",
            "sizes: 2 2 2",
            "encoding: raw",
        ],
        &[7; 8],
    );
    assert_eq!(
        parse_scalar_volume(&bytes, None).unwrap().volume.values(),
        &[7.0; 8]
    );
    let bytes = file_with("endian", "endian: middle", &eight_floats());
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: unknown endian \"middle\" (expected little or big)"
    );
}

#[test]
fn error_thin_axis_and_zero_size() {
    let bytes = file_with("sizes", "sizes: 4 1 2", &eight_floats());
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: grid has 1 vertices along y; at least 2 are needed"
    );
    let bytes = file_with("sizes", "sizes: 4 0 2", &eight_floats());
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: sizes value 0 of axis 1 must be at least 1"
    );
}

#[test]
fn error_malformed_lines_and_dimension() {
    let mut lines = with("", "");
    lines.insert(2, "this line has no colon".to_string());
    let refs: Vec<&str> = lines.iter().map(|s| s.as_str()).collect();
    assert_eq!(
        scalar_error(&file(&refs, &eight_floats())),
        "NRRD header: line 4 \"this line has no colon\" is neither \"field: value\" nor \"key:=value\""
    );
    let bytes = file_with("dimension", "dimension: three", &eight_floats());
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: dimension \"three\" is not a non-negative integer"
    );
    let bytes = file_with("dimension", "dimension: 2", &eight_floats());
    assert_eq!(
        scalar_error(&bytes),
        "NRRD header: sizes has 3 values, expected 2"
    );
    let bytes = b"NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nendian: little";
    assert_eq!(
        scalar_error(bytes),
        "NRRD header: the header has neither a blank line before attached data nor a data file"
    );
    let bytes = file_with("byte skip", "byte skip: -1", &eight_floats());
    let gz = String::from_utf8_lossy(&bytes).replace("encoding: raw", "encoding: gzip");
    assert_eq!(
        scalar_error(gz.as_bytes()),
        "NRRD header: byte skip -1 is only allowed with raw encoding, not gzip"
    );
}

#[test]
fn error_gradient_layout() {
    let data = le_floats(&[0.0; 32]);
    let bytes = file(
        &[
            "type: float",
            "dimension: 4",
            "sizes: 4 2 2 2",
            "encoding: raw",
            "endian: little",
        ],
        &data,
    );
    assert_eq!(
        gradient_error(&bytes),
        "NRRD header: sizes starts with 4, expected 3 (one per gradient component) for a gradient volume"
    );
    assert_eq!(
        gradient_error(&file(&GOOD, &eight_floats())),
        "NRRD header: dimension is 3, expected 4 for a gradient volume (sizes 3 X Y Z)"
    );
    let bytes = file(
        &[
            "type: float",
            "dimension: 4",
            "sizes: 3 2 2 2",
            "kinds: domain domain domain domain",
            "encoding: raw",
            "endian: little",
        ],
        &data,
    );
    assert_eq!(
        gradient_error(&bytes),
        "NRRD header: kinds value \"domain\" of axis 0 does not fit the gradient component axis \
         (expected one of vector, covariant-vector, normal, 3-vector, 3-gradient, 3-normal, list, point, none, ???)"
    );
    let bytes = file(
        &[
            "type: float",
            "dimension: 4",
            "sizes: 3 2 2 2",
            "space directions: (1,0,0) (1,0,0) (0,1,0) (0,0,1)",
            "encoding: raw",
            "endian: little",
        ],
        &data,
    );
    assert_eq!(
        gradient_error(&bytes),
        "NRRD header: space directions of the gradient component axis 0 is \"(1,0,0)\", expected none"
    );
    // The accepted variants: a vector kind, `none` direction.
    let bytes = file(
        &[
            "type: float",
            "dimension: 4",
            "sizes: 3 2 2 2",
            "kinds: covariant-vector space space space",
            "space directions: none (2,0,0) (0,2,0) (0,0,2)",
            "space origin: (1,1,1)",
            "encoding: raw",
            "endian: little",
        ],
        &le_floats(&[0.5; 24]),
    );
    let read = parse_gradient_volume(&bytes, None).unwrap();
    assert_eq!(read.grid.spacing(), [2.0; 3]);
    assert_eq!(read.grid.origin(), [1.0; 3]);
}

/// Every prefix and many byte flips of valid files: errors, never panics.
#[test]
fn never_panics_on_damaged_files() {
    let values: Vec<f32> = (0..24).map(|i| i as f32).collect();
    let files = [
        file(
            &[
                "type: float",
                "dimension: 4",
                "sizes: 3 2 2 2",
                "space directions: none (2,0,0) (0,2,0) (0,0,2)",
                "space origin: (1,1,1)",
                "kinds: 3-vector domain domain domain",
                "encoding: raw",
                "endian: little",
                "a:=b",
            ],
            &le_floats(&values),
        ),
        file(
            &[
                "type: short",
                "dimension: 3",
                "sizes: 2 3 2",
                "encoding: gzip",
                "endian: big",
                "byte skip: 2",
            ],
            &gzip(&[1u8; 26]),
        ),
        file(
            &[
                "type: int",
                "dimension: 3",
                "sizes: 2 2 2",
                "encoding: ascii",
                "line skip: 1",
            ],
            b"skip me\n1 2 3 4 5 6 7 8\n",
        ),
    ];
    let mut state = 99u64;
    let mut rand = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1);
        (state >> 33) as usize
    };
    for f in &files {
        for cut in 0..=f.len() {
            let _ = parse_scalar_volume(&f[..cut], None);
            let _ = parse_gradient_volume(&f[..cut], None);
        }
        for _ in 0..2000 {
            let mut g = f.clone();
            for _ in 0..1 + rand() % 4 {
                let at = rand() % g.len();
                g[at] = match rand() % 4 {
                    0 => b'\n',
                    1 => b'-',
                    2 => b'0' + (rand() % 10) as u8,
                    _ => rand() as u8,
                };
            }
            let _ = parse_scalar_volume(&g, None);
            let _ = parse_gradient_volume(&g, None);
        }
    }
}

#[test]
fn writer_rejects_wrong_lengths_and_colliding_names() {
    let dir = tempfile::tempdir().unwrap();
    let g = grid([2, 2, 2], [1.0; 3], [0.0; 3]);
    let e = write_scalar_data(
        &dir.path().join("x.nrrd"),
        &g,
        &ScalarData::Float(vec![0.0; 7]),
        &WriteOptions::default(),
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "cannot write NRRD: scalar data has 7 samples, expected 8 (one per grid vertex)"
    );
    let e = write_detached(
        &dir.path().join("x.raw"),
        &g,
        &ScalarData::Float(vec![0.0; 8]),
        &WriteOptions::default(),
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("would be overwritten by its own data file"),
        "{e}"
    );
    let e = write_scalar_data(
        Path::new("/nonexistent-folder/x.nrrd"),
        &g,
        &ScalarData::Float(vec![0.0; 8]),
        &WriteOptions::default(),
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("cannot write /nonexistent-folder/x.nrrd: "),
        "{e}"
    );
}
