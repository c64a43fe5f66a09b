//! The initial location of each active cube's isosurface vertex: sections
//! 6.1 and 6.2.

use super::face_point::two_face_point_in_cube;
use super::linf::linf_closest_point_on_line;
use super::svd::PlaneSvd;
use super::{
    centre_of, contains, cube_low, distance_outside, IsovertParams, CONTAINMENT_TOLERANCE,
    SURFACE_POINT_LINE_REACH,
};
use crate::cube::{corner_offset, edge_corners};
use crate::error::Result;
use crate::features::{IsoVertex, Line};
use crate::gradient::{GradientPlane, GradientSelector};
use crate::mesh::FeatureKind;
use crate::scan::CubeScan;
use crate::vec3::dot;
use crate::volume::{Gradients, Volume};
use rayon::prelude::*;

/// Section 6.1 and 6.2 for every active cube, in the order of
/// [`CubeScan::active`]. Runs in parallel; each cube's result depends only on
/// the input, so the output is the same for any number of threads.
///
/// Fails with [`crate::Error::UnsupportedNeighbourhood`] when
/// `params.neighbourhood` is not 3, 5, 7 or 9, and with [`crate::Error::WrongLength`]
/// when the gradient array does not match the grid.
pub fn compute_isovertices(
    volume: &Volume,
    gradients: &Gradients,
    scan: &CubeScan,
    params: &IsovertParams,
) -> Result<Vec<IsoVertex>> {
    // Validate once up front; the per-thread selectors below cannot fail then.
    GradientSelector::new(volume, gradients, params.isovalue, params.neighbourhood)?;
    let out = scan
        .active
        .par_iter()
        .map_init(
            || {
                let selector =
                    GradientSelector::new(volume, gradients, params.isovalue, params.neighbourhood)
                        .ok()
                        .map(|s| s.with_scan(scan));
                (selector, Vec::new(), Scratch::default())
            },
            |(selector, planes, scratch), &cube| {
                if let Some(selector) = selector.as_mut() {
                    selector.select(cube, planes);
                }
                let low = cube_low(volume.grid(), cube);
                let centroid = cube_centroid(volume, cube, params.isovalue);
                let spacing = volume.grid().spacing();
                locate_with(planes, low, centroid, params, spacing, scratch)
            },
        )
        .collect();
    Ok(out)
}

/// Fill `kept` with the planes whose normals lie within
/// [`IsovertParams::smooth_plane_agreement_deg`] of the fitted normal `n` of
/// a smooth cube; true when that excludes some but not all of them.
///
/// Near a sharp edge a smooth cube can pick up a plane or two of the other
/// face: too few to make a second large singular value, enough to tilt the
/// fitted plane and put the vertex off both faces by a fraction of a cube,
/// which the small triangles there turn into normal errors of several
/// degrees. Dropping the planes that disagree with the fit puts the vertex
/// back on the face the majority describes. On a curved surface the planes
/// of a 3x3x3 neighbourhood differ by a few degrees and all are kept.
fn agreeing_planes(
    planes: &[GradientPlane],
    n: [f64; 3],
    params: &IsovertParams,
    kept: &mut Vec<GradientPlane>,
) -> bool {
    kept.clear();
    let limit = params.smooth_plane_agreement_deg;
    if !(limit > 0.0 && limit < 90.0) {
        return false;
    }
    let cos_limit = limit.to_radians().cos();
    let agree = |p: &GradientPlane| {
        let len = dot(p.gradient, p.gradient).sqrt();
        len > 0.0 && (dot(p.gradient, n) / len).abs() >= cos_limit
    };
    kept.extend(planes.iter().filter(|p| agree(p)));
    !kept.is_empty() && kept.len() < planes.len()
}

/// Fill `kept` with the planes whose foot points lie within `reach` of the
/// nearest foot point to `p` (all in world proportions); true when that
/// excludes some of them.
///
/// The plane of grid vertex v, g . (x - v) + s - sigma = 0, is the tangent
/// plane at its foot point f = v - (s - sigma) g / |g|^2, which for the
/// distance-like fields of exact data is v's nearest surface point. On a
/// curved surface a plane fitted to tangent planes whose foot points spread
/// over a distance d lies outside the surface by about d^2 / 2R (R the
/// radius of curvature): a few tenths of a cube on the benchmark's balls and
/// cones where 1,1,2.5 spacing makes the cubes long, enough to bend the
/// triangles between neighbouring smooth vertices past the sharp-edge limit.
/// The planes touching the surface nearest the vertex describe it best.
fn nearest_foot_planes(
    planes: &[GradientPlane],
    p: [f64; 3],
    reach: f64,
    distances: &mut Vec<f64>,
    kept: &mut Vec<GradientPlane>,
) -> bool {
    kept.clear();
    if reach.is_nan() || reach < 0.0 {
        return false;
    }
    let distance = |q: &GradientPlane| {
        let f = q.foot();
        let d: [f64; 3] = std::array::from_fn(|t| f[t] - p[t]);
        dot(d, d).sqrt()
    };
    distances.clear();
    distances.extend(planes.iter().map(distance));
    let nearest = distances.iter().copied().fold(f64::INFINITY, f64::min);
    if !nearest.is_finite() {
        return false;
    }
    kept.extend(
        planes
            .iter()
            .zip(distances.iter())
            .filter(|(_, &d)| d <= nearest + reach)
            .map(|(q, _)| *q),
    );
    kept.len() < planes.len()
}

/// [`IsovertParams::smooth_foot_reach`] in world units: cubes of the finest
/// axis.
fn foot_reach(params: &IsovertParams, spacing: [f64; 3]) -> f64 {
    params.smooth_foot_reach * crate::grid::finest_spacing(spacing)
}

/// [`IsoVertex::surface_point`] of a 1D or 0D feature cube (`world` planes,
/// unit-grid `low` and `centroid`). The planes whose foot points lie within
/// [`IsovertParams::smooth_foot_reach`] of the one nearest the centroid (all
/// of them when none is farther) are fitted again:
/// - one large singular value (one face): `centroid` projected onto the
///   fitted plane (phi of equation 2), when that stays in the cube;
/// - two (the cube holds both faces of an edge): `centroid` projected onto
///   the line where they meet, when that lies at most
///   [`SURFACE_POINT_LINE_REACH`] outside the cube.
///
/// Otherwise, when all the planes fall into two faces, the point of one of
/// them nearest the centroid within the cube that the other face does not
/// cut off (`face_point`): a long cube beside an edge that passes outside it
/// sees both flanks, and its centroid, which recompute would otherwise use,
/// lies up to 0.9 cubes inside the solid (anisotropic Flange seeds 6, 20,
/// 22, 26 and 36: angle distance 40 to 55 degrees there, 6 to 12 with the
/// face point).
///
/// A cube whose sharp line passes outside it still sees both faces' planes,
/// and its crossings lie on edges whose far corners take their values from
/// the other face, where linear interpolation misplaces them: the centroid
/// sits a tenth of a cube inside the solid on 1,1,2.5 grids, which the small
/// triangles beside a sharp edge turn into normal errors of 10 to 20 degrees.
/// Where both faces cross the cube and one isosurface vertex joins them (a
/// thin wedge of solid under a long anisotropic cube), the centroid lies
/// between the sheets, up to 0.9 inside; the edge they meet on is the
/// surface point the two sheets share.
fn surface_point_near(
    world: &[GradientPlane],
    low: [f64; 3],
    centroid: [f64; 3],
    params: &IsovertParams,
    spacing: [f64; 3],
) -> Option<([f64; 3], Option<[f64; 3]>)> {
    let to_w = |p: [f64; 3]| std::array::from_fn(|t| p[t] * spacing[t]);
    let to_g = |p: [f64; 3]| std::array::from_fn(|t| p[t] / spacing[t]);
    let reach = foot_reach(params, spacing);
    if reach.is_nan() || reach < 0.0 {
        return None;
    }
    let (mut distances, mut near) = (Vec::new(), Vec::new());
    let some_far = nearest_foot_planes(world, to_w(centroid), reach, &mut distances, &mut near);
    let fit = PlaneSvd::new(
        if some_far { &near } else { world },
        to_w(centre_of(low)),
        params.normalize_gradients,
        params.singular_value_threshold,
    );
    let direct = fit.and_then(|fit| {
        let q = to_g(fit.phi(to_w(centroid)));
        let (allowed, normal) = match fit.num_large() {
            1 => (CONTAINMENT_TOLERANCE, Some(fit.principal_direction())),
            2 => (SURFACE_POINT_LINE_REACH, None),
            _ => return None,
        };
        (q.iter().all(|x| x.is_finite()) && distance_outside(low, q) <= allowed)
            .then_some((q, normal))
    });
    direct.or_else(|| {
        let high = low.map(|x| x + 1.0);
        two_face_point_in_cube(
            world,
            to_w(low),
            to_w(high),
            to_w(centroid),
            params.smooth_plane_agreement_deg,
        )
        .map(|(q, n)| (to_g(q), Some(n)))
    })
}

/// [`locate_from_planes`] with the fit done in world proportions.
///
/// The planes, centroid and cube come in unit-grid coordinates, where an
/// anisotropic spacing stretches the angles between normals: two world
/// normals 23 degrees apart in z become 53 degrees apart when z is 2.5 times
/// coarser, and a smoothly curved patch is then taken for a sharp edge.
/// Whether normals are one, two or three distinct directions is a property
/// of the surface, so the fit runs in coordinates `spacing * q` (world up to
/// the origin), and only the containment tests and the L-infinity closest
/// point, which are about the cube, stay in unit-grid coordinates (10.1).
pub fn locate_in_world_metric(
    planes: &[GradientPlane],
    low: [f64; 3],
    centroid: [f64; 3],
    params: &IsovertParams,
    spacing: [f64; 3],
) -> IsoVertex {
    locate_with(
        planes,
        low,
        centroid,
        params,
        spacing,
        &mut Scratch::default(),
    )
}

/// Buffers [`locate_with`] reuses from cube to cube.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    world: Vec<GradientPlane>,
    kept: Vec<GradientPlane>,
    distances: Vec<f64>,
}

/// [`locate_in_world_metric`] with buffers kept between cubes.
pub(crate) fn locate_with(
    planes: &[GradientPlane],
    low: [f64; 3],
    centroid: [f64; 3],
    params: &IsovertParams,
    spacing: [f64; 3],
    scratch: &mut Scratch,
) -> IsoVertex {
    let to_w = |p: [f64; 3]| std::array::from_fn(|t| p[t] * spacing[t]);
    let to_g = |p: [f64; 3]| std::array::from_fn(|t| p[t] / spacing[t]);
    let Scratch {
        world,
        kept,
        distances,
    } = scratch;
    // On a unit grid the planes are already in world proportions (x * 1
    // and x / 1 are x).
    let world: &[GradientPlane] = if spacing == [1.0; 3] {
        planes
    } else {
        world.clear();
        world.extend(planes.iter().map(|p| GradientPlane {
            vertex: p.vertex,
            position: to_w(p.position),
            gradient: to_g(p.gradient),
            offset: p.offset,
        }));
        world
    };
    let centre = centre_of(low);
    let smooth_at_centroid = IsoVertex {
        location: centroid,
        kind: FeatureKind::Smooth,
        sharp_line: None,
        centroid,
        surface_point: centroid,
        normal: None,
    };
    let Some(svd) = PlaneSvd::new(
        world,
        to_w(centre),
        params.normalize_gradients,
        params.singular_value_threshold,
    ) else {
        return smooth_at_centroid;
    };
    let phi = |q: [f64; 3]| to_g(svd.phi(to_w(q)));
    let mut normal = None;
    let (location, kind, sharp_line) = match svd.num_large() {
        1 => {
            normal = Some(svd.principal_direction());
            let refit = agreeing_planes(world, svd.principal_direction(), params, kept)
                .then(|| {
                    PlaneSvd::new(
                        kept,
                        to_w(centre),
                        params.normalize_gradients,
                        params.singular_value_threshold,
                    )
                })
                .flatten();
            let mut location = match refit {
                Some(fit) if fit.num_large() == 1 => {
                    normal = Some(fit.principal_direction());
                    to_g(fit.phi(to_w(centroid)))
                }
                _ => phi(centroid),
            };
            let reach = foot_reach(params, spacing);
            if nearest_foot_planes(world, to_w(location), reach, distances, kept) {
                let fit = PlaneSvd::new(
                    kept,
                    to_w(centre),
                    params.normalize_gradients,
                    params.singular_value_threshold,
                );
                if let Some(fit) = fit.filter(|f| f.num_large() == 1) {
                    location = to_g(fit.phi(to_w(centroid)));
                    normal = Some(fit.principal_direction());
                }
            }
            (location, FeatureKind::Smooth, None)
        }
        2 => {
            let dir = if spacing == [1.0; 3] {
                svd.line_direction()
            } else {
                let d = to_g(svd.line_direction());
                let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                [d[0] / n, d[1] / n, d[2] / n]
            };
            let p0 = phi(centroid);
            let location = if contains(low, p0) {
                p0
            } else {
                let p1 = phi(centre);
                if contains(low, p1) {
                    p1
                } else {
                    // Any point of the line serves as its base: p1 is on it.
                    linf_closest_point_on_line(p1, dir, centre)
                }
            };
            (
                location,
                FeatureKind::Edge,
                Some(Line {
                    point: location,
                    dir,
                }),
            )
        }
        _ => (phi(centre), FeatureKind::Corner, None),
    };
    if !location.iter().all(|x| x.is_finite()) {
        return smooth_at_centroid;
    }
    let (surface_point, normal) = match kind {
        FeatureKind::Smooth => (location, normal),
        _ => surface_point_near(world, low, centroid, params, spacing).unwrap_or((centroid, None)),
    };
    IsoVertex {
        location,
        kind,
        sharp_line,
        centroid,
        surface_point,
        normal,
    }
}

/// Sections 6.1 and 6.2 for one cube (lowest corner `low`, unit grid) from
/// its selected gradient planes and its `centroid`.
///
/// - No usable plane: smooth, at the centroid.
/// - One large singular value (smooth): phi(centroid), the point of the
///   fitted tangent plane closest to the centroid (equation 2).
/// - Three (0D feature, corner): the solution of A p = b'.
/// - Two (1D feature, edge): the first of p0 = phi(centroid), p1 =
///   phi(cube centre) that lies in the cube, else p2, the point of the line
///   closest to the cube centre under the L-infinity distance (appendix A),
///   which lies in the cube whenever the line meets it.
pub fn locate_from_planes(
    planes: &[GradientPlane],
    low: [f64; 3],
    centroid: [f64; 3],
    params: &IsovertParams,
) -> IsoVertex {
    locate_in_world_metric(planes, low, centroid, params, [1.0; 3])
}

/// `c.centroid` (section 4) in unit-grid coordinates: the centroid of the
/// crossings on all active edges of `cube`, with the interpolation of
/// [`crate::scan::edge_crossing`] (alpha = (sigma - s_a) / (s_b - s_a),
/// clamped, 0.5 for equal values). The centre of the cube when no edge is
/// active.
pub(crate) fn cube_centroid(volume: &Volume, cube: usize, isovalue: f64) -> [f64; 3] {
    let grid = volume.grid();
    let c = grid.cube_coords(cube);
    // A cube past a window's last layers reads as one without crossings.
    if !volume.cube_layer_range().contains(&c[2]) {
        return c.map(|x| x as f64 + super::HALF_CUBE);
    }
    let s = grid.vertex_strides();
    let base = grid.vertex_index(c[0], c[1], c[2]);
    let mut sum = [0.0f64; 3];
    let mut count = 0usize;
    for e in 0..12 {
        let (lo, hi) = edge_corners(e);
        let (oa, ob) = (corner_offset(lo), corner_offset(hi));
        let va = base + oa[0] * s[0] + oa[1] * s[1] + oa[2] * s[2];
        let vb = base + ob[0] * s[0] + ob[1] * s[1] + ob[2] * s[2];
        let sa = f64::from(volume.at(va));
        let sb = f64::from(volume.at(vb));
        if (sa >= isovalue) == (sb >= isovalue) {
            continue;
        }
        let alpha = if sb != sa {
            ((isovalue - sa) / (sb - sa)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        for t in 0..3 {
            let pa = (c[t] + oa[t]) as f64;
            let pb = (c[t] + ob[t]) as f64;
            sum[t] += pa + alpha * (pb - pa);
        }
        count += 1;
    }
    if count == 0 {
        return c.map(|x| x as f64 + super::HALF_CUBE);
    }
    sum.map(|x| x / count as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plane n . x = d as a gradient plane at the origin.
    fn plane(n: [f64; 3], d: f64) -> GradientPlane {
        GradientPlane {
            vertex: 0,
            position: [0.0; 3],
            gradient: n,
            offset: -d,
        }
    }

    /// Two planes containing the line through `q` with direction `u`.
    fn line_planes(q: [f64; 3], u: [f64; 3]) -> Vec<GradientPlane> {
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        // Any vector not parallel to u gives a first normal.
        let helper = if u[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let n1 = cross(u, helper);
        let n2 = cross(u, n1);
        vec![plane(n1, dot(n1, q)), plane(n2, dot(n2, q))]
    }

    fn inside(p: [f64; 3]) -> bool {
        p.iter().all(|&x| (-1e-12..=1.0 + 1e-12).contains(&x))
    }

    fn dist_to_line(p: [f64; 3], q: [f64; 3], u: [f64; 3]) -> f64 {
        let n = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
        let w = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
        let t = (w[0] * u[0] + w[1] * u[1] + w[2] * u[2]) / (n * n);
        let r = [w[0] - t * u[0], w[1] - t * u[1], w[2] - t * u[2]];
        (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
    }

    fn assert_close(a: [f64; 3], b: [f64; 3]) {
        assert!((0..3).all(|i| (a[i] - b[i]).abs() < 1e-9), "{a:?} != {b:?}");
    }

    const P: IsovertParams = IsovertParams {
        isovalue: 0.0,
        singular_value_threshold: 0.1,
        neighbourhood: 3,
        max_outside: 1.0,
        normalize_gradients: true,
        swap: true,
        plane_locations: true,
        smooth_plane_agreement_deg: 20.0,
        smooth_foot_reach: super::super::DEFAULT_SMOOTH_FOOT_REACH,
        unmerged_reach_outside: super::super::DEFAULT_UNMERGED_REACH_OUTSIDE,
    };

    #[test]
    fn a_smooth_cube_ignores_the_few_planes_of_another_face() {
        // Twelve planes of the face z = 0.4 and one of a face meeting it at
        // 120 degrees (normal 60 degrees away): one large singular value,
        // smooth, but the plain fit tilts toward the odd plane.
        let mut planes = vec![plane([0.0, 0.0, 1.0], 0.4); 12];
        let (s60, c60) = (60f64.to_radians().sin(), 60f64.to_radians().cos());
        planes.push(plane([s60, 0.0, c60], 0.9));
        let centroid = [0.5, 0.5, 0.5];
        let v = locate_from_planes(&planes, [0.0; 3], centroid, &P);
        assert_eq!(v.kind, FeatureKind::Smooth);
        // On the majority face, straight below the centroid.
        assert_close(v.location, [0.5, 0.5, 0.4]);
        // The plain fit of 6.1 is pulled off the face.
        let plain = IsovertParams {
            smooth_plane_agreement_deg: 0.0,
            ..P
        };
        let w = locate_from_planes(&planes, [0.0; 3], centroid, &plain);
        assert_eq!(w.kind, FeatureKind::Smooth);
        assert!((w.location[2] - 0.4).abs() > 1e-3, "{:?}", w.location);
    }

    /// The gradient plane `field(v) = (gradient, offset)` at every grid
    /// vertex -1..=2 around the cube [0,1]^3.
    fn grid_planes(field: impl Fn([f64; 3]) -> ([f64; 3], f64)) -> Vec<GradientPlane> {
        let mut planes = Vec::new();
        for k in -1..=2 {
            for j in -1..=2 {
                for i in -1..=2 {
                    let position = [i as f64, j as f64, k as f64];
                    let (gradient, offset) = field(position);
                    planes.push(GradientPlane {
                        vertex: 0,
                        position,
                        gradient,
                        offset,
                    });
                }
            }
        }
        planes
    }

    /// Exact distance-field planes of the solid z <= top, x <= side: a
    /// convex edge along y.
    fn wedge_planes(top: f64, side: f64) -> Vec<GradientPlane> {
        grid_planes(|v| {
            let (up, out) = (v[2] - top, v[0] - side);
            if up >= out {
                ([0.0, 0.0, 1.0], up)
            } else {
                ([1.0, 0.0, 0.0], out)
            }
        })
    }

    #[test]
    fn a_cube_beside_a_sharp_edge_falls_back_onto_its_face() {
        // The edge x = 1.9, z = 0.3 runs outside the cube, whose surface is
        // the top face only; the crossings' centroid sits 0.1 inside.
        let planes = wedge_planes(0.3, 1.9);
        let centroid = [0.5, 0.5, 0.2];
        let v = locate_from_planes(&planes, [0.0; 3], centroid, &P);
        assert_eq!(v.kind, FeatureKind::Edge);
        assert!(!inside(v.location), "{:?}", v.location);
        assert_close(v.surface_point, [0.5, 0.5, 0.3]);
        assert_eq!(v.centroid, centroid);
        // The fallback lies on one face, so its plane is known.
        let n = v.normal.expect("normal of the top face");
        assert_close(n.map(f64::abs), [0.0, 0.0, 1.0]);
    }

    #[test]
    fn a_cube_on_a_sharp_edge_falls_back_onto_the_edge() {
        // The edge x = z = 0.6 runs through the cube: planes of both faces
        // touch the surface near the centroid; the fallback is the point of
        // the edge nearest the centroid.
        let planes = wedge_planes(0.6, 0.6);
        let centroid = [0.45, 0.5, 0.45];
        let v = locate_from_planes(&planes, [0.0; 3], centroid, &P);
        assert_eq!(v.kind, FeatureKind::Edge);
        assert_close(v.surface_point, [0.6, 0.5, 0.6]);
        // On the edge no single tangent plane holds.
        assert_eq!(v.normal, None);
        // A smooth cube's fallback is its location, on its fitted plane.
        let flat = vec![plane([0.0, 0.0, 1.0], 0.4); 8];
        let w = locate_from_planes(&flat, [0.0; 3], centroid, &P);
        assert_eq!(w.kind, FeatureKind::Smooth);
        assert_eq!(w.surface_point, w.location);
        let n = w.normal.expect("normal of the plane");
        assert_close(n.map(f64::abs), [0.0, 0.0, 1.0]);
    }

    #[test]
    fn a_thin_wedge_whose_edge_is_far_gets_a_point_of_a_face_in_the_cube() {
        // Solid between z = 0.5 -+ 0.35 (y + 0.9): both faces cross the
        // cube, their edge y = -0.9 lies 0.9 cubes away, and the centroid
        // lies inside the solid between them.
        let k = 0.35;
        let c = 1.0 / (1.0f64 + k * k).sqrt();
        let below = |v: [f64; 3]| c * (0.5 - k * (v[1] + 0.9) - v[2]);
        let above = |v: [f64; 3]| c * (v[2] - 0.5 - k * (v[1] + 0.9));
        let planes = grid_planes(|v| {
            if below(v) >= above(v) {
                ([0.0, -k * c, -c], below(v))
            } else {
                ([0.0, -k * c, c], above(v))
            }
        });
        let centroid = [0.5, 0.5, 0.5];
        let v = locate_from_planes(&planes, [0.0; 3], centroid, &P);
        assert_eq!(v.kind, FeatureKind::Edge);
        let q = v.surface_point;
        assert!(inside(q), "{q:?}");
        // On the surface max(below, above) = 0 of this convex wedge, on the
        // face nearer the centroid, with that face's normal.
        let (b, a) = (below(q), above(q));
        assert!(b.max(a).abs() < 1e-9, "{b} {a}");
        let n = v.normal.expect("the face's normal");
        let expected = if b.abs() < 1e-9 { -c } else { c };
        assert!((n[2] - expected).abs() < 1e-9, "{n:?}");
    }

    #[test]
    fn a_smooth_cube_on_a_ball_stays_on_it() {
        // Exact distance-field planes of a ball of radius 4 at the grid
        // vertices -1..=2 around the cube [0,1]^3; the centroid (0.5, 0.5,
        // 0.5) lies on the sphere.
        let r = 4.0;
        let c = [0.5, 0.5, 0.5 - r];
        let mut planes = Vec::new();
        for k in -1..=2 {
            for j in -1..=2 {
                for i in -1..=2 {
                    let v = [i as f64, j as f64, k as f64];
                    let d = [v[0] - c[0], v[1] - c[1], v[2] - c[2]];
                    let len = dot(d, d).sqrt();
                    planes.push(GradientPlane {
                        vertex: 0,
                        position: v,
                        gradient: [d[0] / len, d[1] / len, d[2] / len],
                        offset: len - r,
                    });
                }
            }
        }
        let off_sphere = |p: [f64; 3]| {
            let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
            (dot(d, d).sqrt() - r).abs()
        };
        let centroid = [0.5, 0.5, 0.5];
        let v = locate_from_planes(&planes, [0.0; 3], centroid, &P);
        assert_eq!(v.kind, FeatureKind::Smooth);
        let all = IsovertParams {
            smooth_foot_reach: -1.0,
            ..P
        };
        let w = locate_from_planes(&planes, [0.0; 3], centroid, &all);
        // All 64 planes: 0.14 outside the ball; the planes touching it
        // within half a cube of the nearest: 0.054.
        let (near, every) = (off_sphere(v.location), off_sphere(w.location));
        assert!(every > 0.1, "{:?}", w.location);
        assert!(near < 0.06 && near < 0.5 * every, "{near} vs {every}");
    }

    #[test]
    fn p0_when_the_projection_of_the_centroid_is_inside() {
        // Line x = 0.3, y = 0.6 along z; the centroid projects into the cube.
        let planes = [plane([1.0, 0.0, 0.0], 0.3), plane([0.0, 1.0, 0.0], 0.6)];
        let v = locate_from_planes(&planes, [0.0; 3], [0.5, 0.5, 0.8], &P);
        assert_eq!(v.kind, FeatureKind::Edge);
        assert_close(v.location, [0.3, 0.6, 0.8]);
        let line = v.sharp_line.unwrap();
        assert_close(line.dir, [0.0, 0.0, 1.0]);
    }

    #[test]
    fn p1_when_only_the_projection_of_the_centre_is_inside() {
        // Through the centre along (1, 0.2, 0): the centroid (1, 1, 0.5)
        // projects to x = 1.077, outside; the centre projects to itself.
        let u = [1.0, 0.2, 0.0];
        let planes = line_planes([0.5; 3], u);
        let centroid = [1.0, 1.0, 0.5];
        let t = (0.5 * u[0] + 0.5 * u[1]) / (u[0] * u[0] + u[1] * u[1]);
        let p0 = [0.5 + t * u[0], 0.5 + t * u[1], 0.5];
        assert!(!inside(p0));
        let v = locate_from_planes(&planes, [0.0; 3], centroid, &P);
        assert_eq!(v.kind, FeatureKind::Edge);
        assert_close(v.location, [0.5; 3]);
    }

    #[test]
    fn p2_when_the_line_only_grazes_a_corner_of_the_cube() {
        // Figure 5(b): the line enters the cube only near corner (1, 1, 1);
        // both Euclidean projections fall outside, the L-infinity closest
        // point to the centre inside.
        let q = [0.98, 0.98, 0.98];
        let u = [1.0, 1.0, -1.5];
        let planes = line_planes(q, u);
        let centroid = [0.9, 0.9, 0.2];
        let proj = |p: [f64; 3]| {
            let w = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
            let t = (w[0] * u[0] + w[1] * u[1] + w[2] * u[2])
                / (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
            [q[0] + t * u[0], q[1] + t * u[1], q[2] + t * u[2]]
        };
        assert!(!inside(proj(centroid)), "{:?}", proj(centroid));
        assert!(!inside(proj([0.5; 3])), "{:?}", proj([0.5; 3]));
        let v = locate_from_planes(&planes, [0.0; 3], centroid, &P);
        assert_eq!(v.kind, FeatureKind::Edge);
        assert!(inside(v.location), "{:?}", v.location);
        assert!(dist_to_line(v.location, q, u) < 1e-9);
    }

    #[test]
    fn p2_outside_when_the_line_misses_the_cube() {
        // The line x = 1.4, y = 0.5 misses the cube: p2 is the L-infinity
        // closest point to the centre, 0.4 outside.
        let planes = [plane([1.0, 0.0, 0.0], 1.4), plane([0.0, 1.0, 0.0], 0.5)];
        let v = locate_from_planes(&planes, [0.0; 3], [0.9, 0.5, 0.5], &P);
        assert_eq!(v.kind, FeatureKind::Edge);
        assert!((v.location[0] - 1.4).abs() < 1e-9 && (v.location[1] - 0.5).abs() < 1e-9);
        assert!((v.location[2] - 0.5).abs() <= 0.4 + 1e-9);
    }

    #[test]
    fn corner_and_smooth_and_no_planes() {
        let planes = [
            plane([1.0, 0.0, 0.0], 0.3),
            plane([0.0, 1.0, 0.0], 0.6),
            plane([0.0, 0.0, 1.0], 1.2),
        ];
        let v = locate_from_planes(&planes, [0.0; 3], [0.5; 3], &P);
        assert_eq!(v.kind, FeatureKind::Corner);
        assert_close(v.location, [0.3, 0.6, 1.2]);
        assert!(v.sharp_line.is_none());

        let v = locate_from_planes(&planes[2..], [0.0; 3], [0.2, 0.4, 0.7], &P);
        assert_eq!(v.kind, FeatureKind::Smooth);
        assert_close(v.location, [0.2, 0.4, 1.2]);

        let v = locate_from_planes(&[], [0.0; 3], [0.2, 0.4, 0.7], &P);
        assert_eq!(v.kind, FeatureKind::Smooth);
        assert_eq!(v.location, [0.2, 0.4, 0.7]);
        assert_eq!(v.centroid, [0.2, 0.4, 0.7]);
    }
}
