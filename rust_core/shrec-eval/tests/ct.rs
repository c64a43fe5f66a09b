//! Integration tests of the CT-like volumes (`shrec_eval::families::ct`):
//! 16-bit integer values, pure material and air away from the surface, the
//! isovalue crossing on a flat face, the noise level, reproducibility from
//! the seeds and across thread counts, anisotropic grids and parameter
//! checks. Volumes stay small: coarse family grids or small grids placed
//! around the part of an object a test looks at.
//!
//! Run with `--nocapture` to see the measured crossing offsets and noise.

use shrec::{Grid, Volume};
use shrec_eval::families::{
    ct_volume, family_grid, generate_ct, CtError, CtParams, Family, Instance,
};

type V3 = [f64; 3];

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn norm(a: V3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn noiseless() -> CtParams {
    CtParams {
        noise_fraction: 0.0,
        ..CtParams::default()
    }
}

/// The family's object as the benchmark places it (on its spacing-1 grid).
fn instance(family: Family, seed: u64) -> Instance {
    Instance::new(family, seed, &family_grid(family, [1.0; 3]).unwrap())
}

fn field(instance: &Instance, p: V3) -> f64 {
    instance.value_and_gradient(p).0
}

fn bits(v: &Volume) -> Vec<u32> {
    v.values().iter().map(|x| x.to_bits()).collect()
}

/// How far from a vertex the voxel box and the truncated PSF reach (world
/// units): beyond this distance from the surface a noiseless voxel is pure.
fn reach(grid: &Grid, params: &CtParams) -> f64 {
    let s = grid.spacing();
    let sigma_world = params.psf_sigma_cubes * grid.finest_spacing();
    let taps = [0, 1, 2].map(|a| (3.0 * sigma_world / s[a] + 1e-9).floor() * s[a]);
    0.5 * norm(s) + norm(taps)
}

/// Every vertex of the grid with its world position.
fn vertices(grid: &Grid) -> impl Iterator<Item = (usize, V3)> + '_ {
    (0..grid.num_vertices()).map(|v| {
        let [i, j, k] = grid.vertex_coords(v);
        (v, grid.position(i, j, k))
    })
}

fn assert_16_bit_integers(volume: &Volume) {
    for &x in volume.values() {
        assert!(x.fract() == 0.0 && (0.0..=65535.0).contains(&x), "{x}");
    }
}

/// Checks that voxels farther than [`reach`] from the surface hold exactly
/// the material or air intensity, and that both kinds and partial voxels
/// occur; returns the counts (inside, outside, partial).
fn assert_pure_away_from_surface(
    instance: &Instance,
    volume: &Volume,
    params: &CtParams,
) -> (usize, usize, usize) {
    let grid = volume.grid();
    let margin = reach(grid, params) + 1e-6;
    let iso = instance.isovalue();
    let (mut inside, mut outside, mut partial) = (0, 0, 0);
    for (v, p) in vertices(grid) {
        let f = field(instance, p);
        let x = f64::from(volume.values()[v]);
        if f <= iso - margin {
            assert_eq!(x, params.material_intensity, "inside at {p:?}, f = {f}");
            inside += 1;
        } else if f >= iso + margin {
            assert_eq!(x, params.air_intensity, "outside at {p:?}, f = {f}");
            outside += 1;
        }
        if x > params.air_intensity && x < params.material_intensity {
            partial += 1;
        }
    }
    assert!(
        inside > 0 && outside > 0 && partial > 0,
        "{} on {:?}: {inside} inside, {outside} outside, {partial} partial",
        instance.family(),
        grid.spacing()
    );
    (inside, outside, partial)
}

#[test]
fn every_family_gives_pure_material_inside_and_air_outside() {
    let params = noiseless();
    for family in Family::ALL {
        let object = instance(family, 1);
        // Coarse grids for the big objects; the small Cone and Cannon need
        // the full resolution to have voxels beyond the blur's reach from
        // the surface inside.
        let spacing = match family {
            Family::TwoCubes | Family::Flange => 2.0,
            Family::Cone | Family::Cannon => 1.0,
        };
        let grid = family_grid(family, [spacing; 3]).unwrap();
        let (volume, isovalue) = ct_volume(&object, &grid, &params).unwrap();
        assert_eq!(isovalue, 2000.0);
        assert_16_bit_integers(&volume);
        let counts = assert_pure_away_from_surface(&object, &volume, &params);
        println!("{family}: (inside, outside, partial) = {counts:?}");
    }
}

#[test]
fn noisy_values_stay_16_bit_integers_even_when_clamped() {
    // Intensities at both ends of the scale with strong noise: clamping
    // must keep everything in 0..=65535 and both ends must be hit.
    let params = CtParams {
        material_intensity: 65_500.0,
        air_intensity: 30.0,
        noise_fraction: 0.01,
        ..CtParams::default()
    };
    let object = instance(Family::Cone, 2);
    let grid = family_grid(Family::Cone, [2.0; 3]).unwrap();
    let (volume, isovalue) = ct_volume(&object, &grid, &params).unwrap();
    assert_eq!(isovalue, 32_765.0);
    assert_16_bit_integers(&volume);
    let (lo, hi) = volume.range().unwrap();
    assert_eq!((lo, hi), (0.0, 65535.0));
}

/// Trilinear interpolation of the volume at a world point inside the grid.
fn trilinear(volume: &Volume, p: V3) -> f64 {
    let grid = volume.grid();
    let g = grid.world_to_grid(p);
    let dims = grid.dims();
    for a in 0..3 {
        assert!(g[a] >= 0.0 && g[a] <= (dims[a] - 1) as f64, "{p:?} outside");
    }
    let base = [0, 1, 2].map(|a| (g[a].floor() as usize).min(dims[a] - 2));
    let t = [0, 1, 2].map(|a| g[a] - base[a] as f64);
    let mut sum = 0.0;
    for corner in 0..8usize {
        let mut w = 1.0;
        let mut c = base;
        for (a, (&ta, ca)) in t.iter().zip(c.iter_mut()).enumerate() {
            if corner >> a & 1 == 1 {
                w *= ta;
                *ca += 1;
            } else {
                w *= 1.0 - ta;
            }
        }
        sum += w * f64::from(volume.value(c[0], c[1], c[2]));
    }
    sum
}

/// The first TwoCubes cube: its centre and frame axes, from the record.
fn first_cube(object: &Instance) -> (V3, [V3; 3]) {
    let d = object.describe();
    let centres: [V3; 2] = serde_json::from_value(d["centres"].clone()).unwrap();
    let frame: [V3; 3] = serde_json::from_value(d["frame"].clone()).unwrap();
    (centres[0], frame)
}

/// Points on the three faces of the first cube that point away from the
/// second cube (`-frame[k]`), with their outward normals, each checked to
/// have only that face within 5 units in the plane and 4 along the normal.
fn face_points(object: &Instance) -> Vec<(V3, V3)> {
    let (c, frame) = first_cube(object);
    let iso = object.isovalue();
    let mut points = Vec::new();
    for k in 0..3 {
        let n = scale(frame[k], -1.0);
        let (e1, e2) = (frame[(k + 1) % 3], frame[(k + 2) % 3]);
        for (u, v) in [(-6.0, -6.0), (0.0, 0.0), (6.0, 2.0), (-3.0, 5.0)] {
            let x0 = add(add(c, scale(n, iso)), add(scale(e1, u), scale(e2, v)));
            for t in [-4.0, -2.0, 0.0, 2.0, 4.0] {
                for (a, b) in [(-5.0, 0.0), (5.0, 0.0), (0.0, -5.0), (0.0, 5.0), (0.0, 0.0)] {
                    let q = add(add(x0, scale(n, t)), add(scale(e1, a), scale(e2, b)));
                    let f = field(object, q);
                    assert!((f - (iso + t)).abs() < 1e-9, "not planar at {q:?}: {f}");
                }
            }
            points.push((x0, n));
        }
    }
    points
}

/// Where the interpolated volume crosses `isovalue` on the line `x0 + s n`,
/// s in [-3, 3] world units; exactly one crossing is expected.
fn crossing(volume: &Volume, isovalue: f64, x0: V3, n: V3) -> f64 {
    let step = 0.01;
    let value = |m: i32| trilinear(volume, add(x0, scale(n, m as f64 * step))) - isovalue;
    let mut found = Vec::new();
    for m in -300..300 {
        let (a, b) = (value(m), value(m + 1));
        if (a >= 0.0) != (b >= 0.0) {
            found.push((m as f64 + a / (a - b)) * step);
        }
    }
    assert_eq!(found.len(), 1, "crossings {found:?}");
    found[0]
}

/// A small grid of `dims` vertices on the family's lattice (origin 0,
/// `spacing`) with `x0` near its centre.
fn lattice_grid_around(x0: V3, dims: [usize; 3], spacing: V3) -> Grid {
    let origin =
        [0, 1, 2].map(|a| ((x0[a] / spacing[a]).floor() - (dims[a] / 2) as f64) * spacing[a]);
    Grid::new(dims, spacing, origin).unwrap()
}

/// The largest distance from the true face to the isovalue crossing along
/// the face normal over the face points of seeds 1 to 3.
fn worst_face_crossing(spacing: V3, dims: [usize; 3]) -> f64 {
    let params = noiseless();
    let mut worst: f64 = 0.0;
    for seed in 1..=3 {
        let object = instance(Family::TwoCubes, seed);
        for (x0, n) in face_points(&object) {
            let grid = lattice_grid_around(x0, dims, spacing);
            let (volume, isovalue) = ct_volume(&object, &grid, &params).unwrap();
            let s = crossing(&volume, isovalue, x0, n);
            worst = worst.max(s.abs());
        }
    }
    worst
}

#[test]
fn isovalue_crossing_lies_on_a_flat_face() {
    let worst = worst_face_crossing([1.0; 3], [25, 25, 25]);
    println!("largest face-to-crossing distance, spacing 1: {worst:.4} cubes");
    assert!(worst < 0.25, "{worst}");
}

#[test]
fn anisotropic_spacing_keeps_the_crossing_on_the_face_and_voxels_pure() {
    let spacing = [1.0, 1.0, 2.5];
    // Trilinear interpolation over 2.5-unit steps along z bends the
    // interpolated level between the samples (0.17 units at most here,
    // against 0.03 at spacing 1), yet it stays within a quarter of the
    // finest cube.
    let worst = worst_face_crossing(spacing, [25, 25, 11]);
    println!("largest face-to-crossing distance, spacing (1, 1, 2.5): {worst:.4} world units");
    assert!(worst < 0.25, "{worst}");

    let params = noiseless();
    let g = generate_ct(Family::TwoCubes, 1, spacing, &params).unwrap();
    assert_eq!(g.volume.grid().dims(), [150, 150, 60]);
    assert_eq!(g.volume.grid().spacing(), spacing);
    assert_16_bit_integers(&g.volume);
    assert_pure_away_from_surface(&g.instance, &g.volume, &params);
    // The same object as the distance-field benchmark volume.
    let distance = shrec_eval::families::generate(Family::TwoCubes, 1, spacing).unwrap();
    assert_eq!(g.instance, distance.instance);
}

/// Mean and standard deviation of a volume's values.
fn mean_and_std(volume: &Volume) -> (f64, f64) {
    let n = volume.values().len() as f64;
    let mean = volume.values().iter().map(|&x| f64::from(x)).sum::<f64>() / n;
    let var = volume
        .values()
        .iter()
        .map(|&x| (f64::from(x) - mean).powi(2))
        .sum::<f64>()
        / n;
    (mean, var.sqrt())
}

#[test]
fn noise_level_matches_the_parameter_in_flat_regions() {
    let object = instance(Family::TwoCubes, 4);
    let (c, frame) = first_cube(&object);
    let iso = object.isovalue();
    // 14^3 vertices around the first cube's centre (all within 14 units of
    // it, so at least 6 inside the faces of the rotated cube), 20^3 around a
    // point 50 units out along -x (at least 31 outside).
    let regions = [(c, true, 14), (add(c, scale(frame[0], -50.0)), false, 20)];
    for fraction in [0.01, 0.05] {
        let params = CtParams {
            noise_fraction: fraction,
            noise_seed: 9,
            ..CtParams::default()
        };
        let sigma = params.noise_sigma();
        for (centre, solid, n) in regions {
            let grid = lattice_grid_around(centre, [n; 3], [1.0; 3]);
            let margin = reach(&grid, &params);
            for (_, p) in vertices(&grid) {
                let f = field(&object, p);
                assert!(if solid {
                    f < iso - margin
                } else {
                    f > iso + margin
                });
            }
            let (volume, _) = ct_volume(&object, &grid, &params).unwrap();
            assert_16_bit_integers(&volume);
            let (mean, std) = mean_and_std(&volume);
            let level = if solid {
                params.material_intensity
            } else {
                params.air_intensity
            };
            println!(
                "noise {fraction}, {}: mean {mean:.2} (expected {level}), std {std:.2} (expected {sigma})",
                if solid { "material" } else { "air" }
            );
            assert!(
                (std / sigma - 1.0).abs() < 0.1,
                "std {std}, expected {sigma}"
            );
            let standard_error = sigma / (grid.num_vertices() as f64).sqrt();
            assert!((mean - level).abs() < 4.0 * standard_error, "mean {mean}");
        }
    }
}

#[test]
fn same_seeds_give_the_same_bytes_and_other_seeds_other_bytes() {
    let grid = family_grid(Family::Cone, [1.5; 3]).unwrap();
    let params = CtParams::default();
    let object = instance(Family::Cone, 3);
    let (a, _) = ct_volume(&object, &grid, &params).unwrap();
    let (b, _) = ct_volume(&object, &grid, &params).unwrap();
    assert_eq!(bits(&a), bits(&b));

    let other_noise = CtParams {
        noise_seed: 1,
        ..params.clone()
    };
    let (c, _) = ct_volume(&object, &grid, &other_noise).unwrap();
    assert_ne!(bits(&a), bits(&c));

    let (d, _) = ct_volume(&instance(Family::Cone, 4), &grid, &params).unwrap();
    assert_ne!(bits(&a), bits(&d));

    // Without noise the noise seed has nothing to act on.
    let (e, _) = ct_volume(&object, &grid, &noiseless()).unwrap();
    let quiet_other = CtParams {
        noise_seed: 1,
        ..noiseless()
    };
    let (f, _) = ct_volume(&object, &grid, &quiet_other).unwrap();
    assert_eq!(bits(&e), bits(&f));
    assert_ne!(bits(&a), bits(&e));
}

#[test]
fn thread_count_does_not_change_the_bytes() {
    let params = CtParams::default();
    for (family, spacing) in [
        (Family::Flange, [2.0; 3]),
        (Family::Cannon, [1.0, 1.0, 2.5]),
    ] {
        let object = instance(family, 6);
        let grid = family_grid(family, spacing).unwrap();
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| ct_volume(&object, &grid, &params).unwrap().0)
        };
        assert_eq!(bits(&run(1)), bits(&run(2)), "{family}");
        assert_eq!(bits(&run(1)), bits(&run(3)), "{family}");
    }
}

#[test]
fn parameters_default_from_json_and_bad_values_are_named() {
    let empty: CtParams = serde_json::from_str("{}").unwrap();
    assert_eq!(empty, CtParams::default());
    let some: CtParams =
        serde_json::from_str(r#"{"psf_sigma_cubes": 1.2, "noise_seed": 5}"#).unwrap();
    assert_eq!(some.psf_sigma_cubes, 1.2);
    assert_eq!(some.noise_seed, 5);
    assert_eq!(some.material_intensity, 3000.0);
    let round_trip: CtParams =
        serde_json::from_value(serde_json::to_value(&some).unwrap()).unwrap();
    assert_eq!(round_trip, some);

    let d = CtParams::default();
    assert_eq!(
        (d.isovalue(), d.contrast(), d.noise_sigma()),
        (2000.0, 2000.0, 20.0)
    );

    let object = instance(Family::Cone, 1);
    let grid = Grid::new([4, 4, 4], [1.0; 3], [0.0; 3]).unwrap();
    let cases = [
        (
            CtParams {
                material_intensity: 900.0,
                ..CtParams::default()
            },
            "material_intensity",
            "CT parameter material_intensity is 900; it must be brighter than air_intensity",
        ),
        (
            CtParams {
                air_intensity: -1.0,
                ..CtParams::default()
            },
            "air_intensity",
            "CT parameter air_intensity is -1; it must be a number in 0..=65535",
        ),
        (
            CtParams {
                psf_sigma_cubes: f64::NAN,
                ..CtParams::default()
            },
            "psf_sigma_cubes",
            "CT parameter psf_sigma_cubes is NaN; it must be a finite number >= 0",
        ),
        (
            CtParams {
                noise_fraction: -0.5,
                ..CtParams::default()
            },
            "noise_fraction",
            "CT parameter noise_fraction is -0.5; it must be a finite number >= 0",
        ),
        (
            CtParams {
                subsamples: 0,
                ..CtParams::default()
            },
            "subsamples",
            "CT parameter subsamples is 0; it must be an integer in 1..=16",
        ),
    ];
    for (params, field_name, message) in cases {
        let e = ct_volume(&object, &grid, &params).unwrap_err();
        assert!(
            matches!(e, CtError::BadParameter { name, .. } if name == field_name),
            "{e:?}"
        );
        assert_eq!(e.to_string(), message);
    }
    assert!(matches!(
        generate_ct(Family::Cone, 1, [1.0, 0.0, 1.0], &CtParams::default()),
        Err(CtError::Grid(shrec::Error::BadSpacing { axis: 'y', .. }))
    ));
}

#[test]
fn no_blur_and_one_subsample_give_a_binary_volume() {
    // The limits of the model: without PSF and with one sub-sample, each
    // voxel is pure material or air, decided by the field at its vertex.
    let params = CtParams {
        psf_sigma_cubes: 0.0,
        subsamples: 1,
        ..noiseless()
    };
    let object = instance(Family::Cannon, 2);
    let grid = family_grid(Family::Cannon, [2.0; 3]).unwrap();
    let (volume, _) = ct_volume(&object, &grid, &params).unwrap();
    for (v, p) in vertices(&grid) {
        let expected = if field(&object, p) <= object.isovalue() {
            3000.0
        } else {
            1000.0
        };
        assert_eq!(volume.values()[v], expected);
    }
}
