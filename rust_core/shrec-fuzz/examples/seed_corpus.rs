//! Writes the seed corpus of the fuzz targets from the benchmark families:
//!
//! ```text
//! cargo run --release -p shrec-fuzz --example seed_corpus [-- OUT]
//! ```
//!
//! OUT defaults to `rust_core/shrec-fuzz/fuzz/corpus`; each target gets a
//! folder (`nrrd`, `ply`, `obj`, `off`, `stl`, `extract`) of files named
//! `seed-...`. Seeds are kept to a few KB: families on coarse grids, small
//! windows of the full-resolution fields around a corner, an edge and a
//! smooth point, and ideal meshes at a coarse resolution.
//!
//! - nrrd: every sample type, raw and gzip as the writer writes them;
//!   ascii, hex, big endian, detached data (a header that names its own
//!   file), old field spellings, named spaces with a mirrored axis, cell
//!   centres, CRLF lines and key/values with escapes, built by hand; and
//!   gradient volumes.
//! - ply, obj, off, stl: ideal and extracted meshes as the writers write
//!   them, and by hand the variants other programs write (big-endian PLY
//!   with extra properties, OBJ with slashes, negative indices and quads,
//!   COFF with colours and polygons, ASCII STL).
//! - extract: encoded [`Case`]s of family windows with exact, computed,
//!   quantized, partly missing and banded gradients, every method, both
//!   orientations, isotropic and anisotropic spacing.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use shrec::{FeatureKind, Grid, Inside, Mesh, Method, NoProgress, Params, Volume};
use shrec_eval::families::{family_grid, generate, Family, Instance};
use shrec_fuzz::extract::{
    Case, GradientSource, Isovalue, Scalars, OFF_CREASE_REPAIR, OFF_FLIP, OFF_NEEDLES, OFF_SWAP,
    ORIGIN_STEP, SCALAR_STEP, SPACING_STEP, VECTOR_STEP,
};
use shrec_io::mesh::{write_mesh_to, MeshFormat};
use shrec_io::nrrd::{
    write_detached, write_gradient_volume, write_scalar_data, write_scalar_volume, Encoding,
    ScalarData, ScalarType, WriteOptions,
};

type Result<T> = std::result::Result<T, String>;

fn main() {
    let out = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus"));
    if let Err(e) = run(&out) {
        eprintln!("seed_corpus: {e}");
        std::process::exit(1);
    }
}

fn run(out: &Path) -> Result<()> {
    let mut seeds = Seeds::new(out)?;
    nrrd_seeds(&mut seeds)?;
    mesh_seeds(&mut seeds)?;
    extract_seeds(&mut seeds)?;
    seeds.report();
    Ok(())
}

/// The corpus being written, with counts for the report.
struct Seeds {
    root: PathBuf,
    tmp: tempfile::TempDir,
    written: Vec<(String, usize)>,
}

impl Seeds {
    fn new(root: &Path) -> Result<Self> {
        Ok(Self {
            root: root.to_path_buf(),
            tmp: tempfile::tempdir().map_err(|e| format!("temporary folder: {e}"))?,
            written: Vec::new(),
        })
    }

    fn put(&mut self, target: &str, name: &str, bytes: &[u8]) -> Result<()> {
        let dir = self.root.join(target);
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let path = dir.join(format!("seed-{name}"));
        std::fs::write(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        self.written.push((target.to_string(), bytes.len()));
        Ok(())
    }

    /// A scratch path for the writers, which only write files.
    fn scratch(&self, name: &str) -> PathBuf {
        self.tmp.path().join(name)
    }

    fn report(&self) {
        let mut targets: Vec<&str> = self.written.iter().map(|(t, _)| t.as_str()).collect();
        targets.sort_unstable();
        targets.dedup();
        for t in targets {
            let sizes: Vec<usize> = self
                .written
                .iter()
                .filter(|(x, _)| x == t)
                .map(|&(_, n)| n)
                .collect();
            println!(
                "{t}: {} seeds, {} bytes, largest {}",
                sizes.len(),
                sizes.iter().sum::<usize>(),
                sizes.iter().max().unwrap_or(&0)
            );
        }
    }
}

fn read(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))
}

/// A family's instance sampled on a coarse grid of `per_axis` vertices per
/// axis, the object filling most of it.
fn coarse(family: Family, seed: u64, per_axis: usize) -> Result<(Volume, shrec::Gradients, f64)> {
    let spacing = (family.vertices_per_axis() - 1) as f64 / (per_axis - 1) as f64;
    let g = generate(family, seed, [spacing; 3]).map_err(|e| format!("{family}: {e}"))?;
    Ok((g.volume, g.gradients, g.isovalue))
}

// ---------------------------------------------------------------- NRRD

/// Vertices per axis of the volumes of the NRRD seeds (4 KB of floats) and
/// of the volumes whose extracted meshes seed the mesh targets (fine enough
/// for the Flange's thin annuli to show).
const NRRD_VERTICES: usize = 10;
const MESH_VERTICES: usize = 16;

fn nrrd_seeds(s: &mut Seeds) -> Result<()> {
    for (i, family) in Family::ALL.into_iter().enumerate() {
        let (volume, gradients, iso) = coarse(family, i as u64 + 1, NRRD_VERTICES)?;
        let grid = *volume.grid();
        let keys = vec![
            ("shrec_isovalue".to_string(), format!("{iso}")),
            ("shrec_family".to_string(), family.name().to_string()),
            (
                "note".to_string(),
                "two\nlines and a \\ backslash".to_string(),
            ),
        ];
        for encoding in [Encoding::Raw, Encoding::Gzip] {
            let opts = WriteOptions {
                encoding,
                key_values: keys.clone(),
            };
            let p = s.scratch("v.nrrd");
            write_scalar_volume(&p, &volume, &opts).map_err(|e| e.to_string())?;
            s.put(
                "nrrd",
                &format!("{family}-float-{encoding}.nrrd"),
                &read(&p)?,
            )?;
            let p = s.scratch("g.nrrd");
            write_gradient_volume(&p, &grid, &gradients, &opts).map_err(|e| e.to_string())?;
            s.put(
                "nrrd",
                &format!("{family}-gradients-{encoding}.nrrd"),
                &read(&p)?,
            )?;
        }
        // Every sample type, values scaled into the type's range.
        let t = ScalarType::ALL[i * 2 % ScalarType::ALL.len()];
        let u = ScalarType::ALL[(i * 2 + 1) % ScalarType::ALL.len()];
        for (ty, encoding) in [(t, Encoding::Raw), (u, Encoding::Gzip)] {
            let data = ScalarData::from_f32(ty, &scaled(volume.values(), ty));
            let opts = WriteOptions {
                encoding,
                key_values: Vec::new(),
            };
            let p = s.scratch("t.nrrd");
            write_scalar_data(&p, &grid, &data, &opts).map_err(|e| e.to_string())?;
            s.put(
                "nrrd",
                &format!("{family}-{ty}-{encoding}.nrrd"),
                &read(&p)?,
            )?;
        }
    }
    // A volume with an origin (space directions in the header) and a
    // detached header as the writer makes it (its data file is missing
    // where the harness reads: the header's error paths).
    let (volume, _, _) = coarse(Family::Cone, 9, NRRD_VERTICES)?;
    let grid = Grid::new(volume.grid().dims(), [0.5, 1.0, 2.5], [-3.0, 1.25, 40.0])
        .map_err(|e| e.to_string())?;
    let data = ScalarData::Float(volume.values().to_vec());
    let p = s.scratch("o.nrrd");
    write_scalar_data(&p, &grid, &data, &WriteOptions::default()).map_err(|e| e.to_string())?;
    s.put("nrrd", "cone-origin-anisotropic.nrrd", &read(&p)?)?;
    let p = s.scratch("d.nhdr");
    write_detached(&p, &grid, &data, &WriteOptions::default()).map_err(|e| e.to_string())?;
    s.put("nrrd", "cone-detached-missing-data.nhdr", &read(&p)?)?;

    hand_made_nrrd(s)
}

/// Samples mapped into the range of an integer type (floats unchanged).
fn scaled(values: &[f32], ty: ScalarType) -> Vec<f32> {
    let (lo, hi) = match ty {
        ScalarType::Int8 => (-120.0, 120.0),
        ScalarType::UInt8 => (0.0, 250.0),
        ScalarType::Int16 => (-30000.0, 30000.0),
        ScalarType::UInt16 => (0.0, 60000.0),
        ScalarType::Int32 => (-2e9, 2e9),
        ScalarType::UInt32 => (0.0, 4e9),
        ScalarType::Float | ScalarType::Double => return values.to_vec(),
    };
    let (vlo, vhi) = values
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let span = (vhi - vlo).max(f32::MIN_POSITIVE);
    values
        .iter()
        .map(|&x| (lo + (x - vlo) / span * (hi - lo)).round())
        .collect()
}

/// Small volumes whose values come from a family, in the header forms the
/// writer does not produce.
fn hand_made_nrrd(s: &mut Seeds) -> Result<()> {
    let (volume, gradients, _) = coarse(Family::TwoCubes, 4, NRRD_VERTICES)?;
    // A 5 x 4 x 3 corner of the coarse volume keeps these seeds tiny.
    let (dims, values) = corner_block(&volume, [5, 4, 3]);
    let sizes = format!("{} {} {}", dims[0], dims[1], dims[2]);
    let le: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    let be: Vec<u8> = values.iter().flat_map(|v| v.to_be_bytes()).collect();
    let shorts: Vec<i16> = values.iter().map(|&v| (v * 100.0) as i16).collect();
    let ascii: String = values
        .iter()
        .enumerate()
        .map(|(i, v)| {
            format!(
                "{v}{}",
                if i % dims[0] + 1 == dims[0] {
                    "\n"
                } else {
                    " "
                }
            )
        })
        .collect();

    let header = |fields: &[&str]| {
        let mut h = String::new();
        for f in fields {
            let _ = writeln!(h, "{f}");
        }
        h
    };
    let mut put = |name: &str, head: String, data: &[u8]| {
        let mut bytes = head.into_bytes();
        bytes.extend_from_slice(data);
        s.put("nrrd", name, &bytes)
    };
    let sz = format!("sizes: {sizes}");
    put(
        "big-endian-float-lps.nrrd",
        header(&[
            "NRRD0005",
            "# a comment",
            "type: float",
            "dimension: 3",
            "space: left-posterior-superior",
            &sz,
            "space directions: (-1.5,0,0) (0,2,0) (0,0,0.75)",
            "space origin: (10,-20,30.5)",
            "kinds: domain domain domain",
            "endian: big",
            "encoding: raw",
            "",
        ]),
        // Data beyond the samples are ignored.
        &[be.as_slice(), b"trailing bytes"].concat(),
    )?;
    put(
        "ascii-old-spellings.nrrd",
        header(&[
            "NRRD0001",
            "type: float",
            "dimension: 3",
            &sz,
            "spacings: 1 1 2.5",
            "axismins: -2 -2 -5",
            "centerings: cell cell node",
            "encoding: text",
            "content: twocubes corner",
            "",
        ]),
        ascii.as_bytes(),
    )?;
    let hex: String = shorts
        .iter()
        .flat_map(|v| v.to_be_bytes())
        .enumerate()
        .map(|(i, b)| format!("{b:02x}{}", if i % 16 == 15 { "\n" } else { "" }))
        .collect();
    put(
        "hex-short-big-endian.nrrd",
        header(&[
            "NRRD0004",
            "type: short",
            "dimension: 3",
            &sz,
            "endian: big",
            "encoding: hex",
            "byte skip: 0",
            "old min: -3000",
            "old max: 3000",
            "",
        ]),
        hex.as_bytes(),
    )?;
    let mut crlf = String::new();
    for f in [
        "NRRD0003",
        "type: double",
        "dimension: 3",
        &sz,
        "endian: little",
        "encoding: raw",
        "spacings: 0.5 nan 2",
        "units: mm mm mm",
        "labels: \"x\" \"y\" \"z\"",
        "key with spaces:=a value: with a colon",
        "escaped:=line\\nbreak \\\\ done",
        "",
    ] {
        crlf.push_str(f);
        crlf.push_str("\r\n");
    }
    let doubles: Vec<u8> = values
        .iter()
        .flat_map(|&v| f64::from(v).to_le_bytes())
        .collect();
    put("double-crlf-key-values.nrrd", crlf, &doubles)?;
    // Detached headers that name the harness's own input file: the data are
    // the end of the same file, or follow a line skip.
    put(
        "detached-self-byte-skip.nrrd",
        header(&[
            "NRRD0004",
            "type: float",
            "dimension: 3",
            &sz,
            "endian: little",
            "encoding: raw",
            "data file: input.nrrd",
            "byte skip: -1",
            "",
        ]),
        &le,
    )?;
    let head = header(&[
        "NRRD0004",
        "type: float",
        "dimension: 3",
        &sz,
        "encoding: ascii",
        "datafile: input.nrrd",
        "lineskip: 8",
        "",
    ]);
    put("detached-self-line-skip.nrrd", head, ascii.as_bytes())?;
    let gz = gzip(&le)?;
    put(
        "gzip-mirrored.nrrd",
        header(&[
            "NRRD0004",
            "type: float",
            "dimension: 3",
            &sz,
            "endian: little",
            "encoding: gz",
            "space dimension: 3",
            "space directions: (1,0,0) (0,-1,0) (0,0,-2)",
            "measurement frame: (1,0,0) (0,1,0) (0,0,1)",
            "",
        ]),
        &gz,
    )?;
    // A gradient volume of int16 vectors, big endian, with a byte skip.
    let (gdims, gvalues) = corner_block_gradients(volume.grid(), &gradients, [3, 3, 2]);
    let gbytes: Vec<u8> = [0u8; 6]
        .into_iter()
        .chain(
            gvalues
                .iter()
                .flatten()
                .flat_map(|&c| ((c * 1000.0) as i16).to_be_bytes()),
        )
        .collect();
    let gsz = format!("sizes: 3 {} {} {}", gdims[0], gdims[1], gdims[2]);
    put(
        "gradients-int16-big-byte-skip.nrrd",
        header(&[
            "NRRD0004",
            "type: int16",
            "dimension: 4",
            &gsz,
            "kinds: covariant-vector space space space",
            "space directions: none (1,0,0) (0,1,0) (0,0,1)",
            "endian: big",
            "encoding: raw",
            "byte skip: 6",
            "",
        ]),
        &gbytes,
    )?;
    Ok(())
}

fn gzip(bytes: &[u8]) -> Result<Vec<u8>> {
    use std::io::Write;
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    e.write_all(bytes).map_err(|e| e.to_string())?;
    e.finish().map_err(|e| e.to_string())
}

/// The values of a block of `d` vertices around the centre of `volume`,
/// x fastest.
fn corner_block(volume: &Volume, d: [usize; 3]) -> ([usize; 3], Vec<f32>) {
    let mut out = Vec::with_capacity(d[0] * d[1] * d[2]);
    // The block around the grid centre, where the object is.
    let c = volume.grid().dims().map(|n| n / 2);
    for k in 0..d[2] {
        for j in 0..d[1] {
            for i in 0..d[0] {
                out.push(volume.value(
                    c[0] + i - d[0] / 2,
                    c[1] + j - d[1] / 2,
                    c[2] + k - d[2] / 2,
                ));
            }
        }
    }
    (d, out)
}

fn corner_block_gradients(
    grid: &Grid,
    g: &shrec::Gradients,
    d: [usize; 3],
) -> ([usize; 3], Vec<[f32; 3]>) {
    let all = g.values();
    let c = grid.dims().map(|n| n / 2);
    let mut out = Vec::with_capacity(d[0] * d[1] * d[2]);
    for k in 0..d[2] {
        for j in 0..d[1] {
            for i in 0..d[0] {
                out.push(all[grid.vertex_index(c[0] + i, c[1] + j, c[2] + k)]);
            }
        }
    }
    (d, out)
}

// ---------------------------------------------------------------- meshes

const PLY_ASCII: MeshFormat = MeshFormat::Ply { ascii: true };
const PLY_BINARY: MeshFormat = MeshFormat::Ply { ascii: false };

fn mesh_bytes(m: &Mesh, format: MeshFormat) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    write_mesh_to(&mut out, m, format).map_err(|e| e.to_string())?;
    Ok(out)
}

/// Triangles per mesh seed: a patch of a few KB.
const MESH_TRIANGLES: usize = 160;

/// The first `max` triangles of `m` and the vertices they use, in their
/// order, with their feature kinds.
fn crop(m: &Mesh, max: usize) -> Mesh {
    let mut new_id = vec![u32::MAX; m.positions.len()];
    let mut out = Mesh {
        feature_kind: m.feature_kind.as_ref().map(|_| Vec::new()),
        ..Mesh::default()
    };
    for t in m.triangles.iter().take(max) {
        out.triangles.push(t.map(|v| {
            let v = v as usize;
            if new_id[v] == u32::MAX {
                new_id[v] = out.positions.len() as u32;
                out.positions.push(m.positions[v]);
                if let (Some(k), Some(all)) = (&mut out.feature_kind, &m.feature_kind) {
                    k.push(all[v]);
                }
            }
            new_id[v]
        }));
    }
    out
}

fn put_mesh(s: &mut Seeds, name: &str, m: &Mesh) -> Result<()> {
    let m = &crop(m, MESH_TRIANGLES);
    s.put(
        "ply",
        &format!("{name}-ascii.ply"),
        &mesh_bytes(m, PLY_ASCII)?,
    )?;
    s.put(
        "ply",
        &format!("{name}-binary.ply"),
        &mesh_bytes(m, PLY_BINARY)?,
    )?;
    s.put(
        "obj",
        &format!("{name}.obj"),
        &mesh_bytes(m, MeshFormat::Obj)?,
    )?;
    s.put(
        "off",
        &format!("{name}.off"),
        &mesh_bytes(m, MeshFormat::Off)?,
    )?;
    s.put(
        "stl",
        &format!("{name}.stl"),
        &mesh_bytes(m, MeshFormat::Stl)?,
    )
}

fn mesh_seeds(s: &mut Seeds) -> Result<()> {
    for (i, family) in Family::ALL.into_iter().enumerate() {
        let (volume, gradients, iso) = coarse(family, i as u64 + 11, MESH_VERTICES)?;
        for method in [Method::Shrec, Method::Mc] {
            let params = Params {
                isovalue: iso,
                method,
                ..Params::default()
            };
            let x = shrec::extract(&volume, Some(&gradients), &params, &mut NoProgress)
                .map_err(|e| format!("{family} {method}: {e}"))?;
            put_mesh(s, &format!("{family}-{method}"), &x.mesh)?;
        }
        // A patch of the ideal mesh at a resolution of several cubes: its
        // feature kinds go into the PLY files.
        let grid = family_grid(family, [1.0; 3]).map_err(|e| e.to_string())?;
        let ideal = Instance::new(family, i as u64 + 11, &grid).ideal_mesh(4.0);
        put_mesh(s, &format!("{family}-ideal"), &ideal)?;
    }
    hand_made_meshes(s)
}

/// A square pyramid in the forms other programs write.
fn hand_made_meshes(s: &mut Seeds) -> Result<()> {
    let p: [[f32; 3]; 5] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.5, 0.5, 0.75],
    ];
    let quads = [vec![0u32, 3, 2, 1]];
    let tris = [[0u32, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]];

    // PLY big endian, double coordinates, normals, a colour, a uint index
    // list, an extra element before the faces and a per-face property.
    let mut ply = b"ply\nformat binary_big_endian 1.0\ncomment by hand\nobj_info pyramid\n\
        element vertex 5\nproperty double x\nproperty double y\nproperty double z\n\
        property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\n\
        property uchar feature_kind\n\
        element edge 1\nproperty int vertex1\nproperty int vertex2\n\
        element face 5\nproperty list uint8 uint32 vertex_index\nproperty short flags\n\
        end_header\n"
        .to_vec();
    for (i, q) in p.iter().enumerate() {
        for c in q {
            ply.extend_from_slice(&f64::from(*c).to_be_bytes());
        }
        for c in [0.0f32, 0.0, 1.0] {
            ply.extend_from_slice(&c.to_be_bytes());
        }
        ply.push(200);
        ply.push(if i == 4 {
            FeatureKind::Corner
        } else {
            FeatureKind::Edge
        } as u8);
    }
    ply.extend_from_slice(&0i32.to_be_bytes());
    ply.extend_from_slice(&4i32.to_be_bytes());
    for f in quads
        .iter()
        .map(|q| q.as_slice())
        .chain(tris.iter().map(|t| t.as_slice()))
    {
        ply.push(f.len() as u8);
        for &v in f {
            ply.extend_from_slice(&v.to_be_bytes());
        }
        ply.extend_from_slice(&7i16.to_be_bytes());
    }
    s.put("ply", "pyramid-big-endian.ply", &ply)?;
    let mut ascii = String::from(
        "ply\nformat ascii 1.0\nelement vertex 5\nproperty float32 x\nproperty float32 y\n\
         property float32 z\nproperty float32 confidence\nelement face 5\n\
         property list uchar int vertex_indices\nend_header\n",
    );
    for q in &p {
        let _ = writeln!(ascii, "{} {} {} 0.5", q[0], q[1], q[2]);
    }
    let _ = writeln!(ascii, "4 0 3 2 1");
    for t in &tris {
        let _ = writeln!(ascii, "3 {} {} {}", t[0], t[1], t[2]);
    }
    s.put("ply", "pyramid-ascii-quad.ply", ascii.as_bytes())?;

    let mut obj = String::from("# by hand\nmtllib pyramid.mtl\no pyramid\ng base\n");
    for q in &p {
        let _ = writeln!(obj, "v {} {} {} 1.0", q[0], q[1], q[2]);
        let _ = writeln!(obj, "vt {} {}", q[0], q[1]);
        let _ = writeln!(obj, "vn 0 0 1");
    }
    let _ = writeln!(obj, "usemtl stone\ns off\nf 1/1/1 4/4/4 3/3/3 2/2/2");
    let _ = writeln!(obj, "g sides");
    for t in &tris {
        // Negative indices count back from the last vertex.
        let _ = writeln!(
            obj,
            "f {}//{} -{} {}/{}",
            t[0] + 1,
            t[0] + 1,
            5 - t[1],
            t[2] + 1,
            t[2] + 1
        );
    }
    let _ = writeln!(obj, "l 1 5\np 3");
    s.put("obj", "pyramid-slashes-negative.obj", obj.as_bytes())?;

    let mut off = String::from("# by hand\nCOFF\n# counts\n5 5 8\n");
    for q in &p {
        let _ = writeln!(off, "{} {} {} 255 128 0 255", q[0], q[1], q[2]);
    }
    let _ = writeln!(off, "4 0 3 2 1 0.5 0.5 0.5");
    for t in &tris {
        let _ = writeln!(off, "3 {} {} {}", t[0], t[1], t[2]);
    }
    s.put("off", "pyramid-coff-quad.off", off.as_bytes())?;
    let mut noff = String::from("NOFF 5 4 0\n");
    for q in &p {
        let _ = writeln!(noff, "{} {} {} 0 0 1", q[0], q[1], q[2]);
    }
    for t in &tris {
        let _ = writeln!(noff, "3 {} {} {}", t[0], t[1], t[2]);
    }
    s.put("off", "pyramid-noff-inline-counts.off", noff.as_bytes())?;

    let mut stl = String::from("solid pyramid\n");
    for t in &tris {
        let _ = writeln!(stl, "  facet normal 0 0 0\n    outer loop");
        for &v in t {
            let q = p[v as usize];
            let _ = writeln!(stl, "      vertex {} {} {}", q[0], q[1], q[2]);
        }
        let _ = writeln!(stl, "    endloop\n  endfacet");
    }
    stl.push_str("endsolid pyramid\n");
    s.put("stl", "pyramid-ascii.stl", stl.as_bytes())
}

// ---------------------------------------------------------------- extract

/// Where a window is centred.
#[derive(Debug, Clone, Copy)]
enum Feature {
    Corner,
    Edge,
    Smooth,
}

/// A vertex of the ideal mesh of the given kind: a point on the surface.
fn feature_point(instance: &Instance, feature: Feature) -> Option<[f64; 3]> {
    let ideal = instance.ideal_mesh(4.0);
    let want = match feature {
        Feature::Corner => FeatureKind::Corner,
        Feature::Edge => FeatureKind::Edge,
        Feature::Smooth => FeatureKind::Smooth,
    };
    let kinds = ideal.feature_kind.as_ref()?;
    let v = kinds.iter().position(|&k| k == want)?;
    Some(ideal.positions[v].map(f64::from))
}

/// How the window's gradients are given.
#[derive(Debug, Clone, Copy)]
enum Grads {
    Exact,
    Quantized,
    Central,
    Reliable,
    ReliableNear,
    /// Exact, every third vertex missing, half the bricks stored.
    Holes,
    None,
}

/// A window of a family's field: where, how large, how fine, and what runs
/// on it.
type Window = (Family, Feature, [usize; 3], [f64; 3], Method, Grads);

fn extract_seeds(s: &mut Seeds) -> Result<()> {
    let plan: &[Window] = &[
        (
            Family::TwoCubes,
            Feature::Corner,
            [8, 8, 8],
            [1.0; 3],
            Method::Shrec,
            Grads::Exact,
        ),
        (
            Family::TwoCubes,
            Feature::Corner,
            [9, 9, 6],
            [1.0, 1.0, 2.5],
            Method::Shrec,
            Grads::Exact,
        ),
        (
            Family::TwoCubes,
            Feature::Corner,
            [8, 8, 8],
            [1.0; 3],
            Method::Shrec,
            Grads::Reliable,
        ),
        (
            Family::TwoCubes,
            Feature::Corner,
            [7, 7, 7],
            [1.0; 3],
            Method::MergeSharp,
            Grads::Exact,
        ),
        (
            Family::TwoCubes,
            Feature::Corner,
            [7, 7, 7],
            [0.5; 3],
            Method::Dc,
            Grads::Quantized,
        ),
        (
            Family::TwoCubes,
            Feature::Edge,
            [8, 8, 8],
            [1.0; 3],
            Method::Shrec,
            Grads::Holes,
        ),
        (
            Family::TwoCubes,
            Feature::Edge,
            [10, 10, 4],
            [1.0, 1.0, 2.5],
            Method::Mc,
            Grads::None,
        ),
        (
            Family::Flange,
            Feature::Edge,
            [8, 8, 8],
            [1.0; 3],
            Method::Shrec,
            Grads::Exact,
        ),
        (
            Family::Flange,
            Feature::Edge,
            [9, 9, 6],
            [1.0, 1.0, 2.5],
            Method::Shrec,
            Grads::ReliableNear,
        ),
        (
            Family::Flange,
            Feature::Smooth,
            [8, 8, 8],
            [1.0; 3],
            Method::DualMc,
            Grads::None,
        ),
        (
            Family::Flange,
            Feature::Edge,
            [7, 7, 7],
            [1.0; 3],
            Method::Dc,
            Grads::Central,
        ),
        (
            Family::Cone,
            Feature::Edge,
            [8, 8, 8],
            [1.0; 3],
            Method::Shrec,
            Grads::Exact,
        ),
        (
            Family::Cone,
            Feature::Edge,
            [8, 8, 8],
            [1.0; 3],
            Method::Shrec,
            Grads::Quantized,
        ),
        (
            Family::Cone,
            Feature::Smooth,
            [7, 7, 7],
            [1.0; 3],
            Method::MergeSharp,
            Grads::Central,
        ),
        (
            Family::Cone,
            Feature::Edge,
            [9, 9, 6],
            [1.0, 1.0, 2.5],
            Method::Mc,
            Grads::None,
        ),
        (
            Family::Cannon,
            Feature::Edge,
            [8, 8, 8],
            [1.0; 3],
            Method::Shrec,
            Grads::Exact,
        ),
        (
            Family::Cannon,
            Feature::Edge,
            [9, 9, 6],
            [1.0, 1.0, 2.5],
            Method::Shrec,
            Grads::Holes,
        ),
        (
            Family::Cannon,
            Feature::Smooth,
            [8, 8, 8],
            [1.0; 3],
            Method::Shrec,
            Grads::Reliable,
        ),
        (
            Family::Cannon,
            Feature::Edge,
            [7, 7, 7],
            [1.0; 3],
            Method::DualMc,
            Grads::Quantized,
        ),
    ];
    for (n, &(family, feature, dims, spacing, method, grads)) in plan.iter().enumerate() {
        let grid = family_grid(family, [1.0; 3]).map_err(|e| e.to_string())?;
        let instance = Instance::new(family, n as u64 + 21, &grid);
        let centre = feature_point(&instance, feature)
            .ok_or_else(|| format!("{family} has no {feature:?} vertex"))?;
        let quantized = matches!(grads, Grads::Quantized);
        let mut case = window_case(&instance, centre, dims, spacing, method, grads, quantized)?;
        // Variety in the switches: the other orientation, some stages off,
        // a thread check, a cancellation.
        match n % 4 {
            1 => case.inside = Inside::Above,
            2 => case.off = OFF_SWAP | OFF_FLIP | OFF_NEEDLES,
            3 => {
                case.check_threads = true;
                case.off = OFF_CREASE_REPAIR;
            }
            _ => case.cancel_at = if n % 8 == 0 { 0 } else { 3 },
        }
        if n % 5 == 4 {
            case.neighbourhood = 5;
        }
        let name = format!(
            "{family}-{feature:?}-{}x{}x{}-{method}-{grads:?}",
            dims[0], dims[1], dims[2]
        )
        .to_lowercase();
        s.put("extract", &name, &case.encode())?;
    }
    Ok(())
}

/// The nearest spacing code: spacings of the plan are multiples of
/// [`SPACING_STEP`].
fn spacing_code(s: f64) -> Result<u16> {
    let c = s / SPACING_STEP - 1.0;
    if c.fract() != 0.0 || !(0.0..=65535.0).contains(&c) {
        return Err(format!("spacing {s} cannot be encoded"));
    }
    Ok(c as u16)
}

/// The case of a `dims` window of `instance`'s field centred on `centre`.
fn window_case(
    instance: &Instance,
    centre: [f64; 3],
    dims: [usize; 3],
    spacing: [f64; 3],
    method: Method,
    grads: Grads,
    quantized: bool,
) -> Result<Case> {
    let origin: [i16; 3] = std::array::from_fn(|a| {
        let o = centre[a] - spacing[a] * (dims[a] - 1) as f64 / 2.0;
        (o / ORIGIN_STEP).round() as i16
    });
    let mut case = Case {
        method,
        inside: Inside::Auto,
        manifold_rule: true,
        off: 0,
        neighbourhood: 3,
        check_threads: false,
        cancel_at: 0,
        dims,
        spacing: [
            spacing_code(spacing[0])?,
            spacing_code(spacing[1])?,
            spacing_code(spacing[2])?,
        ],
        origin,
        isovalue: Isovalue::Raw(instance.isovalue()),
        scalars: Scalars::Raw(Vec::new()),
        gradients: GradientSource::None,
        missing: None,
        bricks: None,
    };
    let grid = case.grid();
    let n = grid.num_vertices();
    let (mut values, mut vectors) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for v in 0..n {
        let [i, j, k] = grid.vertex_coords(v);
        let (f, g) = instance.value_and_gradient(grid.position(i, j, k));
        values.push(f as f32);
        vectors.push(g.map(|x| x as f32));
    }
    if quantized {
        // Values relative to the isovalue, on the harness's steps; the
        // isovalue then is 0, which many samples equal.
        let iso = instance.isovalue();
        let q: Vec<i8> = values
            .iter()
            .map(|&f| {
                ((f64::from(f) - iso) / f64::from(SCALAR_STEP))
                    .round()
                    .clamp(-128.0, 127.0) as i8
            })
            .collect();
        case.scalars = Scalars::Quantized(q);
        case.isovalue = Isovalue::Raw(0.0);
    } else {
        case.scalars = Scalars::Raw(values);
    }
    case.gradients = match grads {
        Grads::Exact | Grads::Holes => GradientSource::Raw(vectors),
        Grads::Quantized => GradientSource::Quantized(
            vectors
                .iter()
                .map(|g| g.map(|x| (x / VECTOR_STEP).round().clamp(-128.0, 127.0) as i8))
                .collect(),
        ),
        Grads::Central => GradientSource::Central,
        Grads::Reliable => GradientSource::Reliable,
        Grads::ReliableNear => GradientSource::ReliableNear,
        Grads::None => GradientSource::None,
    };
    if matches!(grads, Grads::Holes) {
        case.missing = Some((0..n).map(|v| v % 3 == 0).collect());
        case.bricks = Some(0x5555_5555);
    }
    Ok(case)
}
