//! Gradients estimated from the scalars alone, for volumes that come without
//! them (CT scans; paper sections 9 and 13.2).
//!
//! [`central_differences`] is the plain estimate. [`reliable_gradients`]
//! keeps a central difference only where its neighbours confirm it, with
//! one of two tests ([`ReliabilityTest`]): the neighbour test (the default)
//! or the algorithm notes' outline of the paper's reference [7] ("Reliable
//! gradients from scalar data"), the curvature test. Near a sharp feature the gradient
//! field is discontinuous, and a difference stencil that straddles the
//! discontinuity returns a blend of the two sides: a plane that is tangent to
//! neither face, which section 6.1 would turn into a wrong vertex location.
//! Section 9's gradient selection is built to live with *missing* gradients
//! (its 7x7x7 and 9x9x9 flood fill walks around them) but not with wrong ones,
//! so a vertex keeps its gradient only when its neighbours along the grid
//! axes confirm it:
//!
//! ```text
//!   direction u:          v       v+u     v+2u    v+3u
//!   unit gradients:       n       n1      n2      n3
//!
//!   distance-1 prediction   p1 = reflect n2 about n1            (a guess for n)
//!   distance-2 prediction   q  = reflect n3 about n2            (a guess for n1)
//!                           p2 = reflect n2 about q             (a guess for n)
//! ```
//!
//! Reflection continues a rotation at a constant rate: on a smooth surface the
//! normal turns steadily along a line, so p1 and p2 land close to n (off by
//! about the second derivative of the turning angle, three times it for p2).
//! Across a crease the normal jumps, and the jump shows up as a large angle
//! between the prediction and n. On a straight crease between flat faces the
//! notes' rules keep exactly the vertices three or more grid steps (counted
//! along an axis) from the plane where the gradient jumps, the paper's "at
//! least three edge lengths from any gradient discontinuity" (section 9): the
//! first pass keeps four steps and more, the extension pass the third step.
//! Where two creases meet, a vertex three steps from both has no confirmed
//! neighbours to extend from and needs four from one of them.
//!
//! The curvature test is too strict for the suite. On a face at 45 degrees to
//! two axes no axis runs across the surface, every direction must confirm n
//! three steps out, and those steps reach the next face or cross a thin
//! part: whole faces lose their gradients. On CT-like volumes the steps
//! across the surface leave the blurred step within two cubes, where noise
//! sets the direction, and 85 to 100% of the vertices near the surface are
//! lost. The neighbour test asks less and looks closer:
//!
//! ```text
//!   along each axis:      v-u     v     v+u
//!                          n-     n     n+        keep v when, on every axis,
//!                                                 n- or n+ is within 10 degrees of n
//! ```
//!
//! A central difference is wrong only where its stencil (v-u to v+u)
//! reaches across a crease. Then the neighbour on v's own side has a
//! stencil on v's face alone (or reaching less far across), so the angle
//! between the two is the error of v's difference itself; a vertex whose
//! stencil stays on its face has a neighbour on the face along every axis
//! that agrees exactly. Curved faces pass while the normal turns by less than
//! the angle per step (radii above about 6 cubes); a blend passes only when
//! it is within about the angle of its face. Along a coarse axis of an
//! anisotropic grid the normal of a curved face turns with the distance:
//! with one angle for all axes a sphere on a 1 x 1 x 2.5 grid lost 60% of
//! its gradients near the surface. There both neighbours within the angle
//! times the step (25 degrees at spacing 2.5) also confirm n, since a steady
//! turn shows on both sides while a blend beside a crease has the other
//! face on one side. Letting one neighbour within 25 degrees confirm n kept
//! blends 25 degrees off beside the creases of anisotropic TwoCubes, whose
//! corners then came out split (no degree error on 23 of 34 volumes with
//! reliable gradients at k = 7, against 28 with both neighbours). Measured on 2 seeds per family
//! (`gradient_quality` example) near the surface: the curvature test keeps 29
//! to 96% of the vertices of the distance fields and 0 to 15% on CT-like
//! volumes; the neighbour test 79 to 99% (none off by more than 10 degrees)
//! and 36 to 94% (1 to 2% off by more than 10).
//!
//! Everything works on world gradients, the crate's convention: the central
//! differences are divided by the spacing of their axis, and the angles are
//! measured between normalized world gradients (the axis directions are the
//! same in world and grid terms).
//!
//! Both functions run in parallel over z-slabs. Every output value is a pure
//! function of the input (each pass reads only the previous pass's finished
//! buffer), so the bytes do not depend on the number of rayon threads.

use crate::grid::Grid;
use crate::volume::{
    brick_dims, Gradients, Volume, BRICK, BRICK_VERTICES, MISSING_GRADIENT_MAGNITUDE,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The thresholds of the reliable-gradient test (algorithm notes, "Reliable
/// gradients from scalar data"). Angles are in degrees; values outside
/// (0, 90) make the tests meaningless (a NaN rejects everything).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ReliableParams {
    /// An axis direction within this angle of +n or -n runs across the
    /// surface ("orthogonal"); every other axis direction runs along it
    /// ("tangent"). Along a tangent direction the neighbours sample the same
    /// face, so any disagreement means a crease is near and every tangent
    /// direction must confirm n. Across the surface the steps leave the
    /// surface and may meet the interior's medial axis (thin walls), so one
    /// confirming orthogonal direction is enough. The notes' value is 20.
    pub orthogonal_angle_deg: f64,
    /// A curvature prediction matches when it is within this angle of n. On
    /// a smooth surface the predictions miss n by a few degrees for radii of
    /// curvature of several cubes, while across the creases of the benchmark
    /// families the normal jumps by 60 degrees or more (section 13.1); 20
    /// (the notes' value) sits between the two.
    pub prediction_angle_deg: f64,
    /// The orthogonal shortcut: an orthogonal direction also confirms n when
    /// the unit gradient at v+u or v+2u is within this angle of n. Along the
    /// normal of a flat face the gradient does not change at all, so a tight
    /// angle suffices, and it keeps a neighbour across a crease (60 degrees
    /// or more away) or a blend of the two faces from vouching for n. The
    /// notes' value is 5.
    pub orthogonal_agreement_angle_deg: f64,
    /// Run the notes' one extension pass, which gives back the vertices
    /// exactly three steps from a crease: their distance-2 prediction along
    /// the crease's direction reaches the blended gradients, but a tangent
    /// direction pointing away from the crease, through two vertices the
    /// first pass accepted, confirms them. Default true.
    pub extension_pass: bool,
    /// Which test decides reliability.
    pub test: ReliabilityTest,
    /// [`ReliabilityTest::Neighbours`]: the angle within which one
    /// neighbour's unit gradient confirms n; along an axis of s times the
    /// finest spacing, both neighbours within s times this angle (at most
    /// [`MAX_NEIGHBOUR_ANGLE_DEG`]) also do.
    pub neighbour_angle_deg: f64,
    /// Take the one-sided difference on the straight side of a kink instead
    /// of the central difference across it ([`kink_free_differences`]).
    pub one_sided_at_kinks: bool,
}

/// The neighbour angle, scaled by an axis's step over the finest one, stops
/// here: a neighbour further off than this is on another face.
pub const MAX_NEIGHBOUR_ANGLE_DEG: f64 = 45.0;

/// How a vertex's central difference earns trust.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReliabilityTest {
    /// The notes' curvature predictions along the axis directions.
    Curvature,
    /// Along every axis, one of the two neighbours has a unit gradient
    /// within [`ReliableParams::neighbour_angle_deg`] of n.
    Neighbours,
}

impl Default for ReliableParams {
    fn default() -> Self {
        Self {
            orthogonal_angle_deg: 20.0,
            prediction_angle_deg: 20.0,
            orthogonal_agreement_angle_deg: 5.0,
            extension_pass: true,
            test: ReliabilityTest::Neighbours,
            neighbour_angle_deg: 10.0,
            one_sided_at_kinks: true,
        }
    }
}

/// World-space gradients by central differences: per axis, the difference of
/// the two neighbours divided by twice the spacing of that axis, and at the
/// first and last vertex of an axis the one-sided difference with the single
/// neighbour divided by the spacing. The starting point of the reliable
/// gradients (algorithm notes, "Reliable gradients from scalar data"; section
/// 9). Differences are taken in f64, so fields whose samples and spacings are
/// exact binary fractions give exact results.
///
/// Vectors of magnitude at most [`crate::MISSING_GRADIENT_MAGNITUDE`] (a
/// constant region) and non-finite ones (non-finite scalars) are left in
/// place; [`Gradients::get`] reports them as missing.
pub fn central_differences(volume: &Volume) -> Gradients {
    Gradients::new(volume.grid(), difference_values(volume)).expect("one gradient per grid vertex")
}

/// Gradients from scalars that are correct away from sharp features and
/// missing (zero vectors) near them, which section 9 relies on ("the
/// algorithm returns a set of correct gradients at some of the grid vertices
/// while returning no gradient information at other vertices").
///
/// With [`ReliabilityTest::Neighbours`] (the default), a vertex off the grid
/// boundary keeps its central difference when, along each axis, one of its
/// two neighbours has a unit gradient within
/// [`ReliableParams::neighbour_angle_deg`] of its own (module docs). With
/// [`ReliabilityTest::Curvature`], the algorithm notes' outline of the
/// paper's reference [7]:
///
/// 1. Central differences ([`central_differences`]), normalized once; a
///    magnitude at most [`crate::MISSING_GRADIENT_MAGNITUDE`] is missing.
/// 2. Grid-boundary vertices are never trusted (one-sided differences).
/// 3. Each of the 6 axis directions u of vertex v is orthogonal or tangent
///    ([`ReliableParams::orthogonal_angle_deg`]).
/// 4. v is reliable when, along every tangent direction, the distance-1 and
///    distance-2 predictions (module docs) match n (a tangent direction that
///    leaves the grid rejects v), and, if there is an orthogonal direction,
///    at least one orthogonal direction matches: both of its predictions
///    match, or n is within
///    [`ReliableParams::orthogonal_agreement_angle_deg`] of the unit gradient
///    at v+u or v+2u.
/// 5. One extension pass ([`ReliableParams::extension_pass`]) accepts a
///    vertex the first pass rejected when, along its first tangent direction
///    (order -x, +x, -y, +y, -z, +z) whose next two vertices the first pass
///    accepted, both predictions match.
/// 6. Reliable vertices keep their central difference unchanged; all others
///    get a zero vector.
///
/// A prediction that needs a missing gradient does not match.
pub fn reliable_gradients(volume: &Volume, params: &ReliableParams) -> Gradients {
    let grid = volume.grid();
    let mut values = difference_values(volume);
    let keep = accepted(grid, &values, params);
    if params.one_sided_at_kinks {
        // The one-sided estimate wins where its own neighbours confirm it;
        // the central one stays where only it is confirmed (a CT step's
        // smooth profile, whose noise can make one side look straight).
        let one_sided = kink_free_differences(volume);
        let keep_one_sided = accepted(grid, &one_sided, params);
        values
            .par_iter_mut()
            .zip(one_sided.par_iter())
            .zip(keep.par_iter().zip(keep_one_sided.par_iter()))
            .for_each(|((g, &o), (&k, &ko))| {
                *g = if ko {
                    o
                } else if o == MISSING {
                    // A stencil across two creases: the central difference
                    // blends them too, whatever its neighbours say.
                    MISSING
                } else if k {
                    *g
                } else {
                    MISSING
                };
            });
    } else {
        // Rejected vertices lose their difference in place, so no second
        // gradient-sized buffer is allocated and zero-filled.
        values
            .par_iter_mut()
            .zip(keep.par_iter())
            .for_each(|(g, &k)| {
                if !k {
                    *g = MISSING;
                }
            });
    }
    Gradients::new(grid, values).expect("one gradient per grid vertex")
}

/// The neighbour test's cosines: one neighbour, and both neighbours per
/// axis. The normal of a curved face turns in proportion to the distance: a
/// step along a coarse axis may turn it by that many times more.
fn neighbour_cosines(grid: &Grid, params: &ReliableParams) -> (f32, [f32; 3]) {
    let sp = grid.spacing();
    let fine = sp[0].min(sp[1]).min(sp[2]);
    let cos_one = params.neighbour_angle_deg.to_radians().cos() as f32;
    let cos_both: [f32; 3] = std::array::from_fn(|a| {
        let angle = params.neighbour_angle_deg * sp[a] / fine;
        angle.min(MAX_NEIGHBOUR_ANGLE_DEG).to_radians().cos() as f32
    });
    (cos_one, cos_both)
}

/// [`reliable_gradients`] where an extraction reads them: the same vectors,
/// bit for bit, at every vertex within `reach` vertices of an active cube
/// (cube c reaching vertices c - reach to c + 1 + reach per axis), stored in
/// bricks of [`BRICK`]^3 vertices; every other vertex is missing.
///
/// Each vertex's gradient depends only on the scalars within three vertices
/// of it (its and its neighbours' central and kink-free differences), so a
/// brick is computed from its own neighbourhood: work and memory follow the
/// surface, not the volume. With [`ReliabilityTest::Curvature`], whose
/// passes reach further, this is the dense [`reliable_gradients`].
pub fn reliable_gradients_near(
    volume: &Volume,
    params: &ReliableParams,
    active: &[usize],
    reach: usize,
) -> Gradients {
    if params.test != ReliabilityTest::Neighbours {
        return reliable_gradients(volume, params);
    }
    let grid = volume.grid();
    let dims = grid.dims();
    let bricks = brick_dims(dims);
    let mut marked = vec![false; bricks[0] * bricks[1] * bricks[2]];
    for &cube in active {
        let c = grid.cube_coords(cube);
        let lo: [usize; 3] = std::array::from_fn(|a| c[a].saturating_sub(reach) / BRICK);
        let hi: [usize; 3] = std::array::from_fn(|a| (c[a] + 1 + reach).min(dims[a] - 1) / BRICK);
        for bz in lo[2]..=hi[2] {
            for by in lo[1]..=hi[1] {
                let row = bricks[0] * (by + bricks[1] * bz);
                marked[row + lo[0]..=row + hi[0]].fill(true);
            }
        }
    }
    let present: Vec<usize> = (0..marked.len()).filter(|&b| marked[b]).collect();
    let mut values = vec![MISSING; present.len() * BRICK_VERTICES];
    let (cos_one, cos_both) = neighbour_cosines(grid, params);
    values
        .par_chunks_mut(BRICK_VERTICES)
        .zip(present.par_iter())
        .for_each_init(
            || (Vec::new(), Vec::new()),
            |(central, one_sided), (out, &b)| {
                let o = [
                    b % bricks[0],
                    (b / bricks[0]) % bricks[1],
                    b / (bricks[0] * bricks[1]),
                ]
                .map(|x| x * BRICK);
                reliable_brick(
                    volume, params, o, cos_one, cos_both, central, one_sided, out,
                );
            },
        );
    Gradients::banded(grid, &present, values)
}

/// Reliable gradients for extracting the isosurface at `isovalue` with a
/// `neighbourhood`^3 gradient subgrid (section 9): [`reliable_gradients_near`]
/// the active cubes, one vertex further than the subgrid reaches.
pub fn reliable_gradients_for_extraction(
    volume: &Volume,
    params: &ReliableParams,
    isovalue: f64,
    neighbourhood: usize,
) -> Gradients {
    let scan = crate::scan::CubeScan::new(volume, isovalue);
    let reach = neighbourhood.saturating_sub(1) / 2 + 1;
    reliable_gradients_near(volume, params, &scan.active, reach)
}

/// One brick of [`reliable_gradients_near`], from origin vertex `o`: the
/// differences of the brick and one vertex around it, then the dense
/// path's decision at each vertex of the brick.
#[allow(clippy::too_many_arguments)]
fn reliable_brick(
    volume: &Volume,
    params: &ReliableParams,
    o: [usize; 3],
    cos_one: f32,
    cos_both: [f32; 3],
    central: &mut Vec<[f32; 3]>,
    one_sided: &mut Vec<[f32; 3]>,
    out: &mut [[f32; 3]],
) {
    let grid = volume.grid();
    let dims = grid.dims();
    let stencil = Stencil::new(volume);
    let lo: [usize; 3] = o.map(|x| x.saturating_sub(1));
    let hi: [usize; 3] = std::array::from_fn(|a| (o[a] + BRICK).min(dims[a] - 1));
    let n: [usize; 3] = std::array::from_fn(|a| hi[a] + 1 - lo[a]);
    let local = |p: [usize; 3]| (p[0] - lo[0]) + n[0] * ((p[1] - lo[1]) + n[1] * (p[2] - lo[2]));
    central.clear();
    one_sided.clear();
    for z in lo[2]..=hi[2] {
        for y in lo[1]..=hi[1] {
            for x in lo[0]..=hi[0] {
                let (c, v) = ([x, y, z], grid.vertex_index(x, y, z));
                central.push(stencil.central(v, c));
                one_sided.push(stencil.kink_free(v, c));
            }
        }
    }
    let confirmed = |values: &[[f32; 3]], p: [usize; 3]| {
        let nv = unit_or_missing(values[local(p)]);
        if !is_present(nv) {
            return false;
        }
        let m: [[f32; 3]; 6] = std::array::from_fn(|dir| {
            let mut q = p;
            q[dir / 2] = if dir % 2 == 0 {
                q[dir / 2] - 1
            } else {
                q[dir / 2] + 1
            };
            unit_or_missing(values[local(q)])
        });
        neighbours_confirm(nv, &m, cos_one, cos_both)
    };
    for dz in 0..BRICK {
        for dy in 0..BRICK {
            for dx in 0..BRICK {
                let p = [o[0] + dx, o[1] + dy, o[2] + dz];
                if p[0] >= dims[0] || p[1] >= dims[1] || p[2] >= dims[2] {
                    continue;
                }
                // Grid-boundary vertices are never trusted (dense path).
                if grid.is_boundary_vertex(p[0], p[1], p[2]) {
                    continue;
                }
                let g = central[local(p)];
                let keep = confirmed(central, p);
                let result = if params.one_sided_at_kinks {
                    let os = one_sided[local(p)];
                    if confirmed(one_sided, p) {
                        os
                    } else if os == MISSING || !keep {
                        MISSING
                    } else {
                        g
                    }
                } else if keep {
                    g
                } else {
                    MISSING
                };
                out[dx + BRICK * (dy + BRICK * dz)] = result;
            }
        }
    }
}

/// Which vertices' differences `values` pass the test of `params`.
fn accepted(grid: &Grid, values: &[[f32; 3]], params: &ReliableParams) -> Vec<bool> {
    let n = grid.num_vertices();
    let mut unit = vec![MISSING; n];
    unit.par_iter_mut()
        .zip(values.par_iter())
        .for_each(|(u, &g)| *u = unit_or_missing(g));
    let tests = DirectionTests::new(grid, &unit, params);
    let mut first = vec![false; n];
    if params.test == ReliabilityTest::Neighbours {
        let (cos_one, cos_both) = neighbour_cosines(grid, params);
        fill_by_slabs(grid, &mut first, |v, c| {
            tests.neighbours_agree(v, c, cos_one, cos_both)
        });
        return first;
    }
    fill_by_slabs(grid, &mut first, |v, c| tests.first_pass(v, c));
    if !params.extension_pass {
        return first;
    }
    let mut extended = vec![false; n];
    fill_by_slabs(grid, &mut extended, |v, c| {
        first[v] || tests.extends(v, c, &first)
    });
    extended
}

/// The zero vector: how the unit-gradient buffer and the output mark a
/// missing gradient (the notes' file convention).
const MISSING: [f32; 3] = [0.0; 3];

/// Axis directions are numbered `2 * axis + (1 if positive)`: -x, +x, -y, +y,
/// -z, +z, the order in which the extension pass tries them.
const NUM_DIRECTIONS: usize = 6;

/// The central differences of every vertex ([`central_differences`]).
fn difference_values(volume: &Volume) -> Vec<[f32; 3]> {
    per_vertex(volume, |s, v, c| s.central(v, c))
}

/// A per-vertex difference rule ([`Stencil::central`],
/// [`Stencil::kink_free`]) applied to every vertex, in parallel by slabs.
fn per_vertex(
    volume: &Volume,
    rule: impl Fn(&Stencil, usize, [usize; 3]) -> [f32; 3] + Sync,
) -> Vec<[f32; 3]> {
    let grid = volume.grid();
    let stencil = Stencil::new(volume);
    let mut values = vec![MISSING; grid.num_vertices()];
    fill_by_slabs(grid, &mut values, |v, c| rule(&stencil, v, c));
    values
}

/// What the per-vertex differences read: the scalars and the grid's shape.
struct Stencil<'a> {
    f: &'a [f32],
    dims: [usize; 3],
    strides: [usize; 3],
    spacing: [f64; 3],
}

impl<'a> Stencil<'a> {
    fn new(volume: &'a Volume) -> Self {
        let grid = volume.grid();
        Self {
            f: volume.values(),
            dims: grid.dims(),
            strides: grid.vertex_strides(),
            spacing: grid.spacing(),
        }
    }

    /// The central difference of vertex `v` at `c` ([`central_differences`]).
    #[inline]
    fn central(&self, v: usize, c: [usize; 3]) -> [f32; 3] {
        std::array::from_fn(|a| {
            axis_difference(
                self.f,
                v,
                c[a],
                self.dims[a],
                self.strides[a],
                self.spacing[a],
            )
        })
    }
}

/// A kink along an axis: the two one-sided differences at v differ by more
/// than this fraction of the larger.
pub const KINK_JUMP: f64 = 0.2;

/// A side of a kink is straight when its two successive differences differ
/// by at most this fraction of the jump at v.
pub const KINK_STRAIGHT_SIDE: f64 = 0.1;

/// A turning point between two kinks counts only when both slopes beside it
/// exceed this fraction of the central gradient's magnitude
/// ([`kink_free_differences`]). The blend beside a TwoCubes corner had 0.21;
/// the noise of a CT-like volume at 2% of the contrast gives about 0.05 near
/// the surface.
pub const EXTREMUM_SLOPE: f64 = 0.1;

/// Differences that do not reach across a kink of the field. Per axis, with
/// the backward and forward differences b = f(v) - f(v-u) and d = f(v+u) -
/// f(v) (over the spacing) and the next ones out, b2 = f(v-u) - f(v-2u) and
/// d2 = f(v+2u) - f(v+u):
///
/// ```text
///   v-2u    v-u     v      v+u    v+2u
///       b2      b       d      d2
/// ```
///
/// where b and d differ by more than [`KINK_JUMP`] (a crease between v-u and
/// v+u, or strong curvature) and one side is straight (b2 = b, or d2 = d,
/// within [`KINK_STRAIGHT_SIDE`] of the jump), that side's difference is
/// taken: it lies on v's own face, the central difference would blend two
/// faces. On a smooth field both sides bend alike (a CT step's profile
/// across the surface, a curved face) and the central difference stays. On
/// an anisotropic grid this matters most: the coarse axis's central
/// difference spans two of its steps and blends faces over a wide band.
/// At the first two and last two vertices of an axis the plain differences
/// of [`central_differences`] are kept.
///
/// Where neither side is straight and v is a turning point between two
/// opposite kinks, the vertex gets no difference at all (the zero vector):
/// b and d have opposite signs, each steeper than [`EXTREMUM_SLOPE`] of the
/// central gradient's magnitude, and the bend at v is opposite to the bend
/// on one side ((b - b2) and (d - b), or (d - b) and (d2 - d), of opposite
/// signs). The axis then runs over one crease and back over another within
/// four steps, as the coarse axis of an anisotropic grid does near a corner
/// (values 0.88, -0.05, 0.47, -0.95, -3.13 at spacing 2.5 beside a corner of
/// TwoCubes), and every difference along it blends faces: at the middle
/// vertex the central one was 22 degrees off, and its neighbours, blended
/// alike, confirmed it. A smooth turning point (an axis tangent to a curved
/// face) bends the same way on both sides and keeps its difference; so does
/// the noise of a flat CT region, whose slopes are far below the gradient
/// across the surface.
pub fn kink_free_differences(volume: &Volume) -> Vec<[f32; 3]> {
    per_vertex(volume, |s, v, c| s.kink_free(v, c))
}

impl Stencil<'_> {
    /// The kink-free difference of vertex `v` at `c` ([`kink_free_differences`]).
    #[inline]
    fn kink_free(&self, v: usize, c: [usize; 3]) -> [f32; 3] {
        let Self {
            f,
            dims,
            strides,
            spacing,
        } = *self;
        // The gentler slope beside the steepest turning point between two
        // kinks; the central gradient it is compared with is computed only
        // when there is one.
        let mut turn_slope: f64 = 0.0;
        let g = std::array::from_fn(|a| {
            let (n, s, h) = (dims[a], strides[a], spacing[a]);
            if c[a] < 2 || c[a] + 2 >= n {
                return axis_difference(f, v, c[a], n, s, h);
            }
            let at = |i: usize| f64::from(f[i]);
            let (m2, m1, p0, p1, p2) = (at(v - 2 * s), at(v - s), at(v), at(v + s), at(v + 2 * s));
            let (b2, b, d, d2) = (m1 - m2, p0 - m1, p1 - p0, p2 - p1);
            let jump = (d - b).abs();
            let one_sided = if jump > KINK_JUMP * b.abs().max(d.abs()) {
                let (bend_b, bend_d) = ((b - b2).abs(), (d2 - d).abs());
                let straight = KINK_STRAIGHT_SIDE * jump;
                match (bend_b <= straight, bend_d <= straight) {
                    (true, false) => Some(b),
                    (false, true) => Some(d),
                    (true, true) if bend_b < bend_d => Some(b),
                    (true, true) => Some(d),
                    _ => {
                        let bends = (b - b2) * (d - b) < 0.0 || (d - b) * (d2 - d) < 0.0;
                        if b * d < 0.0 && bends {
                            turn_slope = turn_slope.max(b.abs().min(d.abs()) / h);
                        }
                        None
                    }
                }
            } else {
                None
            };
            (one_sided.unwrap_or(0.5 * (b + d)) / h) as f32
        });
        let blended = turn_slope > 0.0 && {
            let central = self.central(v, c);
            turn_slope > EXTREMUM_SLOPE * f64::from(dot(central, central)).sqrt()
        };
        if blended {
            MISSING
        } else {
            g
        }
    }
}

/// Writes `f(vertex id, [i, j, k])` for every vertex, one z-slab per rayon
/// task; the coordinates come from the loops, not from divisions.
fn fill_by_slabs<T: Send>(grid: &Grid, out: &mut [T], f: impl Fn(usize, [usize; 3]) -> T + Sync) {
    let [nx, ny, _] = grid.dims();
    let slab_len = grid.vertex_strides()[2];
    out.par_chunks_mut(slab_len)
        .enumerate()
        .for_each(|(k, slab)| {
            let base = k * slab_len;
            for j in 0..ny {
                for i in 0..nx {
                    let local = i + nx * j;
                    slab[local] = f(base + local, [i, j, k]);
                }
            }
        });
}

/// The derivative along one axis at vertex `v` with coordinate `c` on an axis
/// of `n >= 2` vertices (the grid guarantees at least two).
#[inline]
fn axis_difference(scalars: &[f32], v: usize, c: usize, n: usize, stride: usize, h: f64) -> f32 {
    let (lo, hi, steps) = if c == 0 {
        (v, v + stride, 1.0)
    } else if c + 1 == n {
        (v - stride, v, 1.0)
    } else {
        (v - stride, v + stride, 2.0)
    };
    ((f64::from(scalars[hi]) - f64::from(scalars[lo])) / (steps * h)) as f32
}

/// `g / |g|`, or the zero vector when [`Gradients::get`] calls `g` missing.
/// The test is the same as there, so the two never disagree; and since it
/// rejects a non-finite squared magnitude, the division cannot overflow.
#[inline]
fn unit_or_missing(g: [f32; 3]) -> [f32; 3] {
    let m2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
    if m2.is_finite() && m2 > MISSING_GRADIENT_MAGNITUDE * MISSING_GRADIENT_MAGNITUDE {
        let r = m2.sqrt().recip();
        g.map(|x| x * r)
    } else {
        MISSING
    }
}

#[inline]
fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a` reflected about the unit vector `b`: 2 (a . b) b - a.
#[inline]
fn reflect(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    let t = 2.0 * dot(a, b);
    [t * b[0] - a[0], t * b[1] - a[1], t * b[2] - a[2]]
}

/// Unit gradients have length 1 and missing ones length 0; the half-way mark
/// tells them apart without comparing floats for equality.
#[inline]
fn is_present(n: [f32; 3]) -> bool {
    dot(n, n) > 0.5
}

/// The vertex `m` steps of index offset `offset` from `v`. Callers check
/// that the steps stay inside the grid; a mistake would index out of bounds
/// and panic, never read a wrong vertex.
#[inline(always)]
fn step(v: usize, offset: isize, m: isize) -> usize {
    v.wrapping_add_signed(m * offset)
}

/// The neighbour test at an interior vertex with unit gradient `n` (present)
/// and its six neighbours' unit gradients `m` (order -x, +x, -y, +y, -z,
/// +z): along every axis one neighbour within the one-neighbour angle, or
/// both within that axis's angle.
#[inline]
fn neighbours_confirm(n: [f32; 3], m: &[[f32; 3]; 6], cos_one: f32, cos_both: [f32; 3]) -> bool {
    (0..3).all(|axis| {
        let cos = [2 * axis, 2 * axis + 1].map(|dir| {
            if is_present(m[dir]) {
                dot(n, m[dir])
            } else {
                -1.0
            }
        });
        cos[0].max(cos[1]) >= cos_one || cos[0].min(cos[1]) >= cos_both[axis]
    })
}

/// The direction tests of the notes over a buffer of unit world gradients
/// (missing ones are zero vectors).
struct DirectionTests<'a> {
    grid: &'a Grid,
    unit: &'a [[f32; 3]],
    /// The index offset of one step along each direction.
    offsets: [isize; NUM_DIRECTIONS],
    cos_orthogonal: f32,
    cos_prediction: f32,
    cos_agreement: f32,
}

impl<'a> DirectionTests<'a> {
    fn new(grid: &'a Grid, unit: &'a [[f32; 3]], params: &ReliableParams) -> Self {
        let cos = |deg: f64| deg.to_radians().cos() as f32;
        // Grid::new keeps every vertex id (times 12 bytes) addressable, so
        // the strides fit in an isize.
        let s = grid.vertex_strides().map(|s| s as isize);
        Self {
            grid,
            unit,
            offsets: [-s[0], s[0], -s[1], s[1], -s[2], s[2]],
            cos_orthogonal: cos(params.orthogonal_angle_deg),
            cos_prediction: cos(params.prediction_angle_deg),
            cos_agreement: cos(params.orthogonal_agreement_angle_deg),
        }
    }

    /// How many vertices follow the vertex at `c` along each direction inside
    /// the grid.
    #[inline]
    fn steps_inside(&self, c: [usize; 3]) -> [usize; NUM_DIRECTIONS] {
        let d = self.grid.dims();
        [
            c[0],
            d[0] - 1 - c[0],
            c[1],
            d[1] - 1 - c[1],
            c[2],
            d[2] - 1 - c[2],
        ]
    }

    /// The axis direction is within the orthogonal angle of +n or -n; for a
    /// unit axis vector |n . u| is just |n[axis]|.
    #[inline]
    fn is_orthogonal(&self, n: [f32; 3], dir: usize) -> bool {
        n[dir / 2].abs() >= self.cos_orthogonal
    }

    /// Both curvature predictions along the direction of index offset
    /// `offset` (module docs) match `n`; needs three vertices inside the grid
    /// past v. This is the inner loop of both passes: v+3u is only read once
    /// the distance-1 prediction has passed.
    #[inline(always)]
    fn predictions_match(&self, n: [f32; 3], v: usize, offset: isize) -> bool {
        let n1 = self.unit[step(v, offset, 1)];
        let n2 = self.unit[step(v, offset, 2)];
        // Reflections preserve length, so the dot products are cosines.
        if !(is_present(n1) && is_present(n2)) || dot(reflect(n2, n1), n) < self.cos_prediction {
            return false;
        }
        let n3 = self.unit[step(v, offset, 3)];
        let at_v_plus_u = reflect(n3, n2);
        is_present(n3) && dot(reflect(n2, at_v_plus_u), n) >= self.cos_prediction
    }

    /// An orthogonal direction with `steps` vertices inside the grid confirms
    /// `n`: by both predictions, or by a gradient at v+u or v+2u within the
    /// agreement angle. Near the grid boundary only the shortcut over the
    /// vertices inside the grid is left.
    fn orthogonal_matches(&self, n: [f32; 3], v: usize, steps: usize, offset: isize) -> bool {
        if steps >= 3 && self.predictions_match(n, v, offset) {
            return true;
        }
        (1..=steps.min(2)).any(|m| {
            let nm = self.unit[step(v, offset, m as isize)];
            is_present(nm) && dot(n, nm) >= self.cos_agreement
        })
    }

    /// The first pass: the notes' reliability rule at vertex `v` (at `c`).
    fn first_pass(&self, v: usize, c: [usize; 3]) -> bool {
        let n = self.unit[v];
        if self.grid.is_boundary_vertex(c[0], c[1], c[2]) || !is_present(n) {
            return false;
        }
        let steps = self.steps_inside(c);
        // Tangent directions first: any of them can reject v outright.
        let mut orthogonal = [false; NUM_DIRECTIONS];
        for dir in 0..NUM_DIRECTIONS {
            if self.is_orthogonal(n, dir) {
                orthogonal[dir] = true;
            } else if steps[dir] < 3 || !self.predictions_match(n, v, self.offsets[dir]) {
                return false;
            }
        }
        // With no axis near the normal there is nothing across the surface
        // to consult; otherwise one witness is enough.
        !orthogonal.contains(&true)
            || (0..NUM_DIRECTIONS).any(|dir| {
                orthogonal[dir] && self.orthogonal_matches(n, v, steps[dir], self.offsets[dir])
            })
    }

    /// [`ReliabilityTest::Neighbours`] at vertex `v` (at `c`).
    ///
    /// Along an axis, one neighbour within the angle of the finest spacing
    /// (`cos_one`) confirms n: v is on a flat stretch of its face. Along a
    /// coarse axis the normal of a curved face turns further per step, so
    /// there both neighbours within that axis's scaled angle (`cos_both`)
    /// also confirm n: a steady turn shows on both sides, while a blend next
    /// to a crease has the other face's gradient on one side. Accepting one
    /// neighbour within the scaled angle instead let blends 25 degrees off
    /// through beside the creases of anisotropic volumes.
    fn neighbours_agree(&self, v: usize, c: [usize; 3], cos_one: f32, cos_both: [f32; 3]) -> bool {
        let n = self.unit[v];
        if self.grid.is_boundary_vertex(c[0], c[1], c[2]) || !is_present(n) {
            return false;
        }
        let m = self.offsets.map(|o| self.unit[step(v, o, 1)]);
        neighbours_confirm(n, &m, cos_one, cos_both)
    }

    /// The extension pass at a vertex the first pass rejected, judged only on
    /// the first pass's results (`first`) so that the order of evaluation
    /// cannot matter.
    fn extends(&self, v: usize, c: [usize; 3], first: &[bool]) -> bool {
        let n = self.unit[v];
        if self.grid.is_boundary_vertex(c[0], c[1], c[2]) || !is_present(n) {
            return false;
        }
        let steps = self.steps_inside(c);
        (0..NUM_DIRECTIONS)
            .find(|&dir| {
                let offset = self.offsets[dir];
                !self.is_orthogonal(n, dir)
                    && steps[dir] >= 2
                    && first[step(v, offset, 1)]
                    && first[step(v, offset, 2)]
            })
            // An accepted vertex is never on the grid boundary, so v+3u
            // exists; the check only keeps the indexing honest.
            .is_some_and(|dir| steps[dir] >= 3 && self.predictions_match(n, v, self.offsets[dir]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_vectors_are_missing_exactly_where_gradients_get_says_so() {
        let grid = Grid::new([2, 2, 2], [1.0; 3], [0.0; 3]).unwrap();
        let t = MISSING_GRADIENT_MAGNITUDE;
        let cases = [
            [0.0, 0.0, 0.0],
            [t, 0.0, 0.0],
            [t * 1.01, 0.0, 0.0],
            [0.0, -t * 0.99, 0.0],
            [3.0, -4.0, 12.0],
            [f32::NAN, 1.0, 0.0],
            [f32::INFINITY, 0.0, 0.0],
            [1e20, 1e20, 0.0],
        ];
        let mut values = cases.to_vec();
        values.resize(grid.num_vertices(), [0.0; 3]);
        let g = Gradients::new(&grid, values).unwrap();
        for (v, &c) in cases.iter().enumerate() {
            let u = unit_or_missing(c);
            assert_eq!(g.get(v).is_some(), is_present(u), "{c:?}");
            assert!(u.iter().all(|x| x.is_finite()), "{c:?}");
            if is_present(u) {
                assert!((dot(u, u) - 1.0).abs() < 1e-6, "{c:?}");
            }
        }
    }

    #[test]
    fn reflection_continues_a_steady_rotation() {
        // Normals turning by 10 degrees per step: reflecting n2 about n1
        // gives n0, and the distance-2 construction recovers it from n3, n2.
        let at = |k: f32| {
            let a = (10.0 * k).to_radians();
            [a.cos(), a.sin(), 0.0]
        };
        let p1 = reflect(at(2.0), at(1.0));
        let p2 = reflect(at(2.0), reflect(at(3.0), at(2.0)));
        for p in [p1, p2] {
            assert!(dot(p, at(0.0)) > 1.0 - 1e-6, "{p:?}");
        }
    }
}
