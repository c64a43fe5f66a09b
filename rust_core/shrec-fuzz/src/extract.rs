//! The extraction harness: a small grid, its scalars, an isovalue,
//! gradients, a method and parameters decoded from the bytes, then
//! `shrec::extract`.
//!
//! # Byte layout of a [`Case`]
//!
//! Read in this order through [`arbitrary::Unstructured`] (integers little
//! endian; bytes past the end read as zero, so every input decodes):
//!
//! ```text
//! u8  method % 5 (bits 0-2, Method::ALL), inside % 3 (bits 3-4: auto,
//!     below, above), manifold rule off (bit 5), quantized scalars (bit 6),
//!     thread check (bit 7)
//! u16 parameters switched off, one bit each (see OFF_NORMALIZE ...)
//!     and, in bits 13-14, the gradient neighbourhood (3, 5, 7, 9)
//!     and, in bit 15, the isovalue taken from a sample
//! u8  the progress report that asks to stop (0: none)
//! u8 x3    vertices per axis: 2 + b % 9
//! u16 x3   spacing per axis: (v + 1) / 4096
//! i16 x3   origin per axis: v / 16
//! isovalue: u16 sample index (mod vertex count) or f64 bits
//! scalars, x fastest: i8 (value / 8) when quantized, else f32 bits
//! u8  gradients: source % 6 (bits 0-2: none, f32 vectors, i8 vectors
//!     / 16, central differences, reliable, reliable near the surface),
//!     missing mask (bit 3), banded (bit 4)
//! vectors of the source: 3 f32 bits or 3 i8 per vertex
//! missing mask: one bit per vertex (set: the vector is zeroed)
//! banded: u32, one bit per brick of 4^3 vertices (set: stored)
//! ```
//!
//! Grids are tiny (at most 10^3 vertices) so that a case takes tens of
//! milliseconds at most under the fuzzer's instrumentation; spacing and origin stay in a range where positions
//! fit in `f32`, so that every finite location gives a finite vertex.

use std::sync::OnceLock;

use arbitrary::Unstructured;
use shrec::gradient::{
    central_differences, reliable_gradients, reliable_gradients_for_extraction, ReliableParams,
};
use shrec::volume::BRICK;
use shrec::{Error, Extraction, Gradients, Grid, Inside, Method, Params, Volume};

use crate::same_points;

/// Parameters the harness can switch off (bits of [`Case::off`]).
pub const OFF_NORMALIZE: u16 = 1 << 0;
pub const OFF_SWAP: u16 = 1 << 1;
pub const OFF_PLANE_LOCATIONS: u16 = 1 << 2;
pub const OFF_PAIR_MERGING: u16 = 1 << 3;
pub const OFF_TRIPLE_MERGING: u16 = 1 << 4;
pub const OFF_EXTENDED: u16 = 1 << 5;
pub const OFF_PER_VERTEX: u16 = 1 << 6;
pub const OFF_SETTLE: u16 = 1 << 7;
pub const OFF_CORNER_CLAIMS: u16 = 1 << 8;
pub const OFF_FLIP: u16 = 1 << 9;
pub const OFF_CREASE_REPAIR: u16 = 1 << 10;
pub const OFF_NEEDLES: u16 = 1 << 11;
pub const OFF_FINAL_PASS: u16 = 1 << 12;
const OFF_MASK: u16 = (1 << 13) - 1;
const NEIGHBOURHOOD_SHIFT: u32 = 13;
const ISO_FROM_SAMPLE: u16 = 1 << 15;

/// The gradient neighbourhoods that extraction supports (section 11).
pub const NEIGHBOURHOODS: [usize; 4] = [3, 5, 7, 9];
const INSIDE: [Inside; 3] = [Inside::Auto, Inside::Below, Inside::Above];
/// Vertices per axis: at least 2 (a grid needs a cube), at most 10.
pub const MIN_DIM: usize = 2;
pub const MAX_DIM: usize = 10;
/// Spacing is a multiple of this, from one to 65536 of them.
pub const SPACING_STEP: f64 = 1.0 / 4096.0;
/// Origin is a multiple of this.
pub const ORIGIN_STEP: f64 = 1.0 / 16.0;
/// Quantized scalars are multiples of this, quantized vectors of
/// [`VECTOR_STEP`]: few distinct values make ties with the isovalue and
/// zero (missing) vectors common.
pub const SCALAR_STEP: f32 = 1.0 / 8.0;
pub const VECTOR_STEP: f32 = 1.0 / 16.0;

/// The scalars of a case, x fastest.
#[derive(Debug, Clone, PartialEq)]
pub enum Scalars {
    /// Multiples of [`SCALAR_STEP`].
    Quantized(Vec<i8>),
    /// Any `f32`, NaN and infinities included.
    Raw(Vec<f32>),
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Isovalue {
    /// The value of one sample (index modulo the vertex count): the
    /// isovalue ties with some samples.
    Sample(u16),
    /// Any `f64`.
    Raw(f64),
}

/// Where the gradients come from.
#[derive(Debug, Clone, PartialEq)]
pub enum GradientSource {
    None,
    Raw(Vec<[f32; 3]>),
    /// Multiples of [`VECTOR_STEP`].
    Quantized(Vec<[i8; 3]>),
    Central,
    Reliable,
    /// Banded reliable gradients near the surface, as the command line
    /// computes them for an extraction (needs a finite isovalue; reliable
    /// gradients everywhere otherwise). The mask and bricks do not apply.
    ReliableNear,
}

impl GradientSource {
    fn code(&self) -> u8 {
        match self {
            Self::None => 0,
            Self::Raw(_) => 1,
            Self::Quantized(_) => 2,
            Self::Central => 3,
            Self::Reliable => 4,
            Self::ReliableNear => 5,
        }
    }
}

/// One extraction to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub method: Method,
    pub inside: Inside,
    pub manifold_rule: bool,
    /// Parameters switched off, `OFF_*` bits.
    pub off: u16,
    pub neighbourhood: usize,
    /// Run again in a one-thread pool; the mesh must be the same.
    pub check_threads: bool,
    /// The progress report (from 1) that asks to stop; 0 for none.
    pub cancel_at: u8,
    pub dims: [usize; 3],
    /// Spacing in steps of [`SPACING_STEP`], minus one.
    pub spacing: [u16; 3],
    /// Origin in steps of [`ORIGIN_STEP`].
    pub origin: [i16; 3],
    pub isovalue: Isovalue,
    pub scalars: Scalars,
    pub gradients: GradientSource,
    /// Per vertex, whether its vector is zeroed (missing).
    pub missing: Option<Vec<bool>>,
    /// Bricks stored, one bit each, for banded gradients.
    pub bricks: Option<u32>,
}

fn take<'a, T: arbitrary::Arbitrary<'a> + Default>(u: &mut Unstructured<'a>) -> T {
    // Integers pad a short input with zeros, so this default is never
    // needed; it keeps decoding total should that change.
    u.arbitrary().unwrap_or_default()
}

/// `f32` from its bits: every bit pattern, NaNs and infinities included.
fn take_f32(u: &mut Unstructured) -> f32 {
    f32::from_bits(take(u))
}

impl Case {
    /// Decodes any bytes (see the module docs for the layout).
    pub fn decode(data: &[u8]) -> Case {
        let mut u = Unstructured::new(data);
        let u = &mut u;
        let b0: u8 = take(u);
        let bits: u16 = take(u);
        let cancel_at = take(u);
        let dims = [0; 3].map(|_: usize| MIN_DIM + take::<u8>(u) as usize % (MAX_DIM - 1));
        let spacing = [0; 3].map(|_: u8| take::<u16>(u));
        let origin = [0; 3].map(|_: u8| take::<i16>(u));
        let isovalue = if bits & ISO_FROM_SAMPLE != 0 {
            Isovalue::Sample(take(u))
        } else {
            Isovalue::Raw(f64::from_bits(take(u)))
        };
        let n = dims.iter().product::<usize>();
        let scalars = if b0 & (1 << 6) != 0 {
            Scalars::Quantized((0..n).map(|_| take(u)).collect())
        } else {
            Scalars::Raw((0..n).map(|_| take_f32(u)).collect())
        };
        let g: u8 = take(u);
        let gradients = match g & 7 {
            0 | 6 => GradientSource::None,
            1 | 7 => GradientSource::Raw((0..n).map(|_| [0; 3].map(|_: u8| take_f32(u))).collect()),
            2 => GradientSource::Quantized((0..n).map(|_| [0; 3].map(|_: u8| take(u))).collect()),
            3 => GradientSource::Central,
            4 => GradientSource::Reliable,
            _ => GradientSource::ReliableNear,
        };
        let missing = (g & (1 << 3) != 0).then(|| {
            let bytes: Vec<u8> = (0..n.div_ceil(8)).map(|_| take(u)).collect();
            (0..n).map(|v| bytes[v / 8] >> (v % 8) & 1 == 1).collect()
        });
        let bricks = (g & (1 << 4) != 0).then(|| take(u));
        Case {
            method: Method::ALL[(b0 & 7) as usize % Method::ALL.len()],
            inside: INSIDE[(b0 >> 3 & 3) as usize % INSIDE.len()],
            manifold_rule: b0 & (1 << 5) == 0,
            off: bits & OFF_MASK,
            neighbourhood: NEIGHBOURHOODS[(bits >> NEIGHBOURHOOD_SHIFT & 3) as usize],
            check_threads: b0 & (1 << 7) != 0,
            cancel_at,
            dims,
            spacing,
            origin,
            isovalue,
            scalars,
            gradients,
            missing,
            bricks,
        }
    }

    /// The bytes that [`Case::decode`] turns into this case. Panics when
    /// the case cannot be encoded: dims outside `MIN_DIM..=MAX_DIM`, or
    /// per-vertex arrays of the wrong length.
    pub fn encode(&self) -> Vec<u8> {
        let n = self.dims.iter().product::<usize>();
        let index = |what: &str, found: Option<usize>| {
            found.unwrap_or_else(|| panic!("{what} cannot be encoded"))
        };
        let method = index("method", Method::ALL.iter().position(|&m| m == self.method));
        let inside = index("inside", INSIDE.iter().position(|&i| i == self.inside));
        let k = index(
            "neighbourhood",
            NEIGHBOURHOODS.iter().position(|&k| k == self.neighbourhood),
        );
        let quantized = matches!(self.scalars, Scalars::Quantized(_));
        let mut out = vec![
            method as u8
                | (inside as u8) << 3
                | u8::from(!self.manifold_rule) << 5
                | u8::from(quantized) << 6
                | u8::from(self.check_threads) << 7,
        ];
        let from_sample = matches!(self.isovalue, Isovalue::Sample(_));
        let bits = (self.off & OFF_MASK)
            | (k as u16) << NEIGHBOURHOOD_SHIFT
            | if from_sample { ISO_FROM_SAMPLE } else { 0 };
        out.extend_from_slice(&bits.to_le_bytes());
        out.push(self.cancel_at);
        for d in self.dims {
            assert!(
                (MIN_DIM..=MAX_DIM).contains(&d),
                "dims {:?} cannot be encoded",
                self.dims
            );
            out.push((d - MIN_DIM) as u8);
        }
        for s in self.spacing {
            out.extend_from_slice(&s.to_le_bytes());
        }
        for o in self.origin {
            out.extend_from_slice(&o.to_le_bytes());
        }
        match self.isovalue {
            Isovalue::Sample(i) => out.extend_from_slice(&i.to_le_bytes()),
            Isovalue::Raw(x) => out.extend_from_slice(&x.to_bits().to_le_bytes()),
        }
        match &self.scalars {
            Scalars::Quantized(v) => {
                assert_eq!(v.len(), n, "scalars per vertex");
                out.extend(v.iter().map(|&x| x as u8));
            }
            Scalars::Raw(v) => {
                assert_eq!(v.len(), n, "scalars per vertex");
                for x in v {
                    out.extend_from_slice(&x.to_bits().to_le_bytes());
                }
            }
        }
        out.push(
            self.gradients.code()
                | u8::from(self.missing.is_some()) << 3
                | u8::from(self.bricks.is_some()) << 4,
        );
        match &self.gradients {
            GradientSource::Raw(v) => {
                assert_eq!(v.len(), n, "gradients per vertex");
                for x in v.iter().flatten() {
                    out.extend_from_slice(&x.to_bits().to_le_bytes());
                }
            }
            GradientSource::Quantized(v) => {
                assert_eq!(v.len(), n, "gradients per vertex");
                out.extend(v.iter().flatten().map(|&x| x as u8));
            }
            _ => {}
        }
        if let Some(m) = &self.missing {
            assert_eq!(m.len(), n, "missing flags per vertex");
            let mut bytes = vec![0u8; n.div_ceil(8)];
            for (v, _) in m.iter().enumerate().filter(|(_, &x)| x) {
                bytes[v / 8] |= 1 << (v % 8);
            }
            out.extend(bytes);
        }
        if let Some(b) = self.bricks {
            out.extend_from_slice(&b.to_le_bytes());
        }
        out
    }

    pub fn grid(&self) -> Grid {
        let spacing = self.spacing.map(|s| (f64::from(s) + 1.0) * SPACING_STEP);
        let origin = self.origin.map(|o| f64::from(o) * ORIGIN_STEP);
        // Dims of at least 2 and the spacing and origin above always make a
        // valid grid.
        Grid::new(self.dims, spacing, origin)
            .unwrap_or_else(|e| panic!("the decoded grid {self:?} is invalid: {e}"))
    }

    pub fn scalar_values(&self) -> Vec<f32> {
        match &self.scalars {
            Scalars::Quantized(v) => v.iter().map(|&x| f32::from(x) * SCALAR_STEP).collect(),
            Scalars::Raw(v) => v.clone(),
        }
    }

    pub fn isovalue_of(&self, values: &[f32]) -> f64 {
        match self.isovalue {
            Isovalue::Sample(i) => f64::from(values[i as usize % values.len()]),
            Isovalue::Raw(x) => x,
        }
    }

    pub fn params(&self, isovalue: f64) -> Params {
        let on = |bit: u16| self.off & bit == 0;
        let mut p = Params {
            isovalue,
            method: self.method,
            inside: self.inside,
            manifold_rule: self.manifold_rule,
            ..Params::default()
        };
        p.isovert.neighbourhood = self.neighbourhood;
        p.isovert.normalize_gradients = on(OFF_NORMALIZE);
        p.isovert.swap = on(OFF_SWAP);
        p.isovert.plane_locations = on(OFF_PLANE_LOCATIONS);
        p.merge.pair_merging = on(OFF_PAIR_MERGING);
        p.merge.triple_merging = on(OFF_TRIPLE_MERGING);
        p.merge.extended = on(OFF_EXTENDED);
        p.merge.per_vertex = on(OFF_PER_VERTEX);
        p.merge.settle = on(OFF_SETTLE);
        p.merge.corner_claims = on(OFF_CORNER_CLAIMS);
        p.flip.enabled = on(OFF_FLIP);
        p.crease_repair.enabled = on(OFF_CREASE_REPAIR);
        p.needles.enabled = on(OFF_NEEDLES);
        p.select.final_unrestricted_pass = on(OFF_FINAL_PASS);
        p
    }

    /// The gradients of this case for `volume` (whose grid is
    /// [`Case::grid`]) at `isovalue`.
    pub fn gradients_for(&self, volume: &Volume, isovalue: f64) -> Option<Gradients> {
        let grid = volume.grid();
        let mut dense: Vec<[f32; 3]> = match &self.gradients {
            GradientSource::None => return None,
            GradientSource::Raw(v) => v.clone(),
            GradientSource::Quantized(v) => v
                .iter()
                .map(|g| g.map(|x| f32::from(x) * VECTOR_STEP))
                .collect(),
            GradientSource::Central => central_differences(volume).values().into_owned(),
            GradientSource::ReliableNear if isovalue.is_finite() => {
                return Some(reliable_gradients_for_extraction(
                    volume,
                    &ReliableParams::default(),
                    isovalue,
                    self.neighbourhood,
                ));
            }
            GradientSource::Reliable | GradientSource::ReliableNear => {
                reliable_gradients(volume, &ReliableParams::default())
                    .values()
                    .into_owned()
            }
        };
        if let Some(m) = &self.missing {
            for (g, _) in dense.iter_mut().zip(m).filter(|(_, &x)| x) {
                *g = [0.0; 3];
            }
        }
        let made = match self.bricks {
            None => Gradients::new(grid, dense),
            Some(mask) => {
                let [nx, ny, nz] = grid.dims();
                let per_axis = [nx, ny, nz].map(|n| n.div_ceil(BRICK));
                let count = per_axis.iter().product::<usize>();
                let kept: Vec<usize> = (0..count).filter(|&b| mask >> (b % 32) & 1 == 1).collect();
                let mut values = Vec::with_capacity(kept.len() * BRICK * BRICK * BRICK);
                for &b in &kept {
                    let (bx, by, bz) = (
                        b % per_axis[0],
                        b / per_axis[0] % per_axis[1],
                        b / (per_axis[0] * per_axis[1]),
                    );
                    for k in 0..BRICK {
                        for j in 0..BRICK {
                            for i in 0..BRICK {
                                let (x, y, z) = (BRICK * bx + i, BRICK * by + j, BRICK * bz + k);
                                values.push(if x < nx && y < ny && z < nz {
                                    dense[grid.vertex_index(x, y, z)]
                                } else {
                                    [0.0; 3]
                                });
                            }
                        }
                    }
                }
                Gradients::from_bricks(grid, &kept, values)
            }
        };
        // One vector per vertex, or per stored brick in increasing order.
        Some(made.unwrap_or_else(|e| panic!("building the gradients: {e}")))
    }
}

/// Decodes `data` into a [`Case`] and runs [`shrec::extract`] on it. Checks:
///
/// - no panic;
/// - progress fractions lie in [0, 1] and never decrease, and extraction
///   stops exactly at the report that asks it to;
/// - an error has a message and a reason the input gives: a non-finite
///   scalar or isovalue, an isovalue outside the scalars' range, missing
///   gradients for a method that needs them, cancellation, or an empty
///   surface (the only possible reason for valid input besides
///   cancellation);
/// - a mesh has triangles, finite vertices, indices in range and three
///   different vertices per triangle, feature kinds (for SHREC and
///   MergeSharp) for every vertex, and statistics that count it;
/// - with the thread check on, a run in a one-thread pool gives the same
///   outcome.
pub fn extract(data: &[u8]) {
    let case = Case::decode(data);
    let grid = case.grid();
    let values = case.scalar_values();
    let isovalue = case.isovalue_of(&values);
    let volume =
        Volume::new(grid, values.clone()).unwrap_or_else(|e| panic!("one scalar per vertex: {e}"));
    let gradients = case.gradients_for(&volume, isovalue);
    let params = case.params(isovalue);
    let outcome = run(&case, &volume, gradients.as_ref(), &params, &values);
    if case.check_threads {
        let again = single_thread_pool().install(|| {
            let mut progress = counting_progress(case.cancel_at);
            shrec::extract(&volume, gradients.as_ref(), &params, &mut progress)
        });
        match (&outcome, &again) {
            (Ok(a), Ok(b)) => {
                assert!(
                    same_points(&a.mesh.positions, &b.mesh.positions),
                    "one thread moves vertices"
                );
                assert_eq!(a.mesh.triangles, b.mesh.triangles, "one thread: triangles");
                assert_eq!(
                    a.mesh.feature_kind, b.mesh.feature_kind,
                    "one thread: feature kinds"
                );
            }
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "one thread: error"),
            (a, b) => panic!(
                "one thread changes the outcome: {:?} vs {:?}",
                a.as_ref().map(|x| x.mesh.triangles.len()),
                b.as_ref().map(|x| x.mesh.triangles.len())
            ),
        }
    }
}

fn single_thread_pool() -> &'static rayon::ThreadPool {
    static POOL: OnceLock<rayon::ThreadPool> = OnceLock::new();
    POOL.get_or_init(|| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap_or_else(|e| panic!("a one-thread pool: {e}"))
    })
}

/// A progress sink that asks to stop at report `cancel_at` (never for 0).
fn counting_progress(cancel_at: u8) -> impl FnMut(&str, f64) -> bool {
    let mut reports = 0u32;
    move |_, _| {
        reports += 1;
        cancel_at == 0 || reports < u32::from(cancel_at)
    }
}

fn run(
    case: &Case,
    volume: &Volume,
    gradients: Option<&Gradients>,
    params: &Params,
    values: &[f32],
) -> Result<Extraction, Error> {
    let mut reports = 0u32;
    let mut last = 0.0f64;
    let cancel_at = u32::from(case.cancel_at);
    let mut progress = |stage: &str, fraction: f64| {
        assert!(
            (0.0..=1.0).contains(&fraction) && fraction >= last,
            "stage {stage:?} reports {fraction} after {last}"
        );
        last = fraction;
        reports += 1;
        cancel_at == 0 || reports < cancel_at
    };
    let result = shrec::extract(volume, gradients, params, &mut progress);
    let asked_to_stop = cancel_at != 0 && reports >= cancel_at;
    match &result {
        Ok(x) => {
            assert!(
                !asked_to_stop,
                "went on after report {reports} asked to stop"
            );
            check_extraction(x, params);
        }
        Err(Error::Cancelled) => assert!(
            asked_to_stop && reports == cancel_at,
            "cancelled after {reports} reports, asked at {cancel_at}"
        ),
        Err(e) => {
            assert!(!asked_to_stop, "{e} after report {reports} asked to stop");
            check_error(e, params, gradients.is_some(), values);
        }
    }
    result
}

/// The error must have a reason in the input.
fn check_error(e: &Error, params: &Params, has_gradients: bool, values: &[f32]) {
    assert!(!e.to_string().is_empty(), "empty message for {e:?}");
    let iso = params.isovalue;
    let finite = values.iter().all(|x| x.is_finite());
    let (lo, hi) = values
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        });
    let in_range = iso >= f64::from(lo) && iso <= f64::from(hi);
    let needs = params.method.needs_gradients() && !has_gradients;
    match e {
        Error::NonFiniteIsovalue { .. } => assert!(!iso.is_finite(), "{e}"),
        Error::MissingGradients { .. } => assert!(needs, "{e}"),
        Error::NonFiniteScalar { .. } => assert!(!finite, "{e}"),
        Error::IsovalueOutOfRange { .. } => assert!(finite && !in_range, "{e}"),
        Error::EmptySurface { .. } => assert!(iso.is_finite() && finite && in_range, "{e}"),
        other => panic!("extraction failed on valid input: {other}"),
    }
}

fn check_extraction(x: &Extraction, params: &Params) {
    let m = &x.mesh;
    let n = m.positions.len();
    assert!(!m.triangles.is_empty(), "a mesh without triangles");
    for (v, p) in m.positions.iter().enumerate() {
        assert!(p.iter().all(|c| c.is_finite()), "vertex {v} at {p:?}");
    }
    for (t, tri) in m.triangles.iter().enumerate() {
        assert!(
            tri.iter().all(|&v| (v as usize) < n),
            "triangle {t} {tri:?} with {n} vertices"
        );
        assert!(
            tri[0] != tri[1] && tri[1] != tri[2] && tri[2] != tri[0],
            "triangle {t} {tri:?} repeats a vertex"
        );
    }
    let sharp = matches!(params.method, Method::Shrec | Method::MergeSharp);
    match &m.feature_kind {
        Some(k) => {
            assert!(sharp, "{} gave feature kinds", params.method);
            assert_eq!(k.len(), n, "feature kinds for {n} vertices");
        }
        None => assert!(!sharp, "{} gave no feature kinds", params.method),
    }
    let s = &x.stats;
    assert_eq!(s.method, params.method, "stats method");
    assert_eq!(s.vertices, n, "stats vertices");
    assert_eq!(s.triangles, m.triangles.len(), "stats triangles");
    assert_ne!(s.inside, Inside::Auto, "stats inside unresolved");
    if params.inside != Inside::Auto {
        assert_eq!(s.inside, params.inside, "stats inside");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_case() -> Case {
        let dims = [3, 4, 2];
        let n = 24;
        Case {
            method: Method::MergeSharp,
            inside: Inside::Above,
            manifold_rule: false,
            off: OFF_SWAP | OFF_FINAL_PASS,
            neighbourhood: 7,
            check_threads: true,
            cancel_at: 3,
            dims,
            spacing: [4095, 10239, 0],
            origin: [-16, 0, 7],
            isovalue: Isovalue::Raw(0.25),
            scalars: Scalars::Raw((0..n).map(|v| v as f32 - 11.5).collect()),
            gradients: GradientSource::Quantized((0..n).map(|v| [v as i8, -1, 0]).collect()),
            missing: Some((0..n).map(|v| v % 3 == 0).collect()),
            bricks: Some(0b101),
        }
    }

    #[test]
    fn decoding_inverts_encoding() {
        let case = sample_case();
        assert_eq!(Case::decode(&case.encode()), case);
        let mut other = sample_case();
        other.scalars = Scalars::Quantized(vec![-3; 24]);
        other.isovalue = Isovalue::Sample(5);
        other.gradients = GradientSource::Raw(vec![[f32::NAN.abs(), 0.0, -1.0]; 24]);
        other.missing = None;
        // NaN is not equal to itself: compare the encodings.
        assert_eq!(Case::decode(&other.encode()).encode(), other.encode());
    }

    #[test]
    fn decoded_geometry_and_values() {
        let case = sample_case();
        let grid = case.grid();
        assert_eq!(grid.dims(), [3, 4, 2]);
        assert_eq!(grid.spacing(), [1.0, 2.5, SPACING_STEP]);
        assert_eq!(grid.origin(), [-1.0, 0.0, 7.0 / 16.0]);
        let p = case.params(0.25);
        assert!(!p.isovert.swap && p.isovert.plane_locations);
        assert!(!p.select.final_unrestricted_pass && p.merge.settle);
        assert_eq!(p.isovert.neighbourhood, 7);
        let values = case.scalar_values();
        let volume = Volume::new(grid, values).unwrap();
        let g = case.gradients_for(&volume, 0.25).unwrap();
        assert!(g.is_banded());
        // Vertex 1 is in brick 0, stored and not masked: (1, -1, 0) / 16.
        assert_eq!(g.get(1), Some([VECTOR_STEP, -VECTOR_STEP, 0.0]));
        // Vertex 0 is masked.
        assert_eq!(g.get(0), None);
    }

    #[test]
    fn empty_and_short_inputs_decode() {
        let c = Case::decode(&[]);
        assert_eq!(c.dims, [2, 2, 2]);
        assert_eq!(c.method, Method::ALL[0]);
        assert_eq!(c.scalar_values(), vec![0.0; 8]);
        // Zero scalars at isovalue 0: no cube changes sign.
        extract(&[]);
        extract(&[0xff; 7]);
    }
}
