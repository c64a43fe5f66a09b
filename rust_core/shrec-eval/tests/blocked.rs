//! Blocked extraction gives the whole grid's mesh, byte for byte: on every
//! benchmark family, with exact and computed gradients, with every dual
//! method, with thin blocks that put many seams through features, and under
//! a memory budget. Bad requests fail with their message.

use shrec::blocks::{BlockGradients, BlockParams, VolumeLayers};
use shrec::gradient::{reliable_gradients_for_extraction, ReliableParams};
use shrec::{extract, extract_blocked, Error, Mesh, Method, NoProgress, Params, Volume};
use shrec_eval::families::{generate, generate_ct, CtParams, Family};

fn params(method: Method, iso: f64, k: usize) -> Params {
    let mut p = Params {
        isovalue: iso,
        method,
        ..Params::default()
    };
    p.isovert.neighbourhood = k;
    p
}

/// Positions compared by their bits: "the same mesh" means the same file.
fn assert_same(name: &str, whole: &Mesh, blocked: &Mesh) {
    assert_eq!(
        whole.num_vertices(),
        blocked.num_vertices(),
        "{name}: vertices"
    );
    assert_eq!(whole.triangles, blocked.triangles, "{name}: triangles");
    for (v, (a, b)) in whole.positions.iter().zip(&blocked.positions).enumerate() {
        assert_eq!(
            a.map(f32::to_bits),
            b.map(f32::to_bits),
            "{name}: vertex {v}"
        );
    }
    assert_eq!(
        whole.feature_kind, blocked.feature_kind,
        "{name}: feature kinds"
    );
}

/// Whole-grid and blocked runs of one case; returns the blocked run's
/// (blocks, halo).
fn compare(
    name: &str,
    volume: &Volume,
    exact: Option<&shrec::Gradients>,
    p: &Params,
    blocks: &BlockParams,
) -> (usize, usize) {
    let reliable;
    let whole_grads = match (exact, p.method.needs_gradients()) {
        (_, false) => None,
        (Some(g), true) => Some(g),
        (None, true) => {
            reliable = reliable_gradients_for_extraction(
                volume,
                &ReliableParams::default(),
                p.isovalue,
                p.isovert.neighbourhood,
            );
            Some(&reliable)
        }
    };
    let whole = extract(volume, whole_grads, p, &mut NoProgress).unwrap();
    let mut scalars = VolumeLayers {
        volume,
        gradients: exact,
    };
    let mut grads = scalars;
    let source = match (exact, p.method.needs_gradients()) {
        (_, false) => BlockGradients::None,
        (Some(_), true) => BlockGradients::Layers(&mut grads),
        (None, true) => BlockGradients::Reliable(ReliableParams::default()),
    };
    let blocked = extract_blocked(&mut scalars, source, p, blocks, &mut NoProgress)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_same(name, &whole.mesh, &blocked.mesh);
    assert_eq!(
        blocked.stats.active_cubes, whole.stats.active_cubes,
        "{name}"
    );
    assert_eq!(blocked.stats.triangles, whole.stats.triangles, "{name}");
    assert!(blocked.stats.blocks >= 1);
    (blocked.stats.blocks, blocked.stats.block_halo)
}

fn thin(layers: usize) -> BlockParams {
    BlockParams {
        layers,
        ..BlockParams::default()
    }
}

#[test]
fn every_family_blocked_equals_whole_with_exact_and_reliable_gradients() {
    for (family, seed, spacing) in [
        (Family::TwoCubes, 3, [1.0, 1.0, 1.0]),
        (Family::Flange, 2, [1.0, 1.0, 1.0]),
        (Family::Cone, 4, [1.0, 1.0, 1.0]),
        (Family::Cannon, 1, [1.0, 1.0, 2.5]),
    ] {
        let g = generate(family, seed, spacing).unwrap();
        let exact = params(Method::Shrec, g.isovalue, 3);
        let (blocks, _) = compare(
            &format!("{family} exact"),
            &g.volume,
            Some(&g.gradients),
            &exact,
            &thin(13),
        );
        assert!(blocks >= 3, "{family}: {blocks} blocks");
        let reliable = params(Method::Shrec, g.isovalue, 7);
        compare(
            &format!("{family} reliable"),
            &g.volume,
            None,
            &reliable,
            &thin(13),
        );
    }
}

#[test]
fn the_baselines_blocked_equal_whole() {
    let g = generate(Family::Flange, 5, [1.0, 1.0, 1.0]).unwrap();
    for method in [Method::Dc, Method::MergeSharp, Method::DualMc] {
        let p = params(method, g.isovalue, 3);
        compare(
            &format!("flange {method}"),
            &g.volume,
            Some(&g.gradients),
            &p,
            &thin(9),
        );
    }
}

#[test]
fn a_ct_like_scan_blocked_equals_whole() {
    let g = generate_ct(Family::TwoCubes, 6, [1.0; 3], &CtParams::default()).unwrap();
    let p = params(Method::Shrec, g.isovalue, 7);
    compare("ct twocubes", &g.volume, None, &p, &thin(17));
}

#[test]
fn blocks_side_by_side_give_the_same_mesh() {
    let g = generate(Family::Cannon, 2, [1.0; 3]).unwrap();
    let p = params(Method::Shrec, g.isovalue, 7);
    for concurrent in [2, 3] {
        let blocks = BlockParams {
            layers: 12,
            concurrent,
            ..BlockParams::default()
        };
        let (n, _) = compare(
            &format!("{concurrent} at once"),
            &g.volume,
            None,
            &p,
            &blocks,
        );
        assert!(n > concurrent);
    }
}

#[test]
fn a_halo_too_narrow_is_found_at_the_seams_and_widened() {
    let g = generate(Family::TwoCubes, 3, [1.0; 3]).unwrap();
    let p = params(Method::Shrec, g.isovalue, 3);
    let blocks = BlockParams {
        layers: 11,
        halo: 1,
        ..BlockParams::default()
    };
    let (_, halo) = compare("halo 1", &g.volume, Some(&g.gradients), &p, &blocks);
    assert!(halo > 1, "the seams agreed with a halo of one layer");
}

#[test]
fn a_memory_budget_cuts_the_grid_and_keeps_the_mesh() {
    let g = generate(Family::Flange, 2, [1.0; 3]).unwrap();
    let p = params(Method::Shrec, g.isovalue, 7);
    let bytes = 4 * g.volume.grid().num_vertices();
    let blocks = BlockParams {
        max_memory: bytes * 3,
        ..BlockParams::default()
    };
    let (n, _) = compare("budget", &g.volume, None, &p, &blocks);
    assert!(n >= 2, "{n} blocks under a budget of {bytes} bytes");
}

#[test]
fn bad_requests_fail_with_their_message() {
    let g = generate(Family::Cone, 1, [1.0; 3]).unwrap();
    let run = |p: &Params, blocks: &BlockParams, progress: &mut dyn shrec::Progress| {
        let mut scalars = VolumeLayers {
            volume: &g.volume,
            gradients: None,
        };
        let source = if p.method.needs_gradients() {
            BlockGradients::Reliable(ReliableParams::default())
        } else {
            BlockGradients::None
        };
        extract_blocked(&mut scalars, source, p, blocks, progress).unwrap_err()
    };
    let p = params(Method::Shrec, g.isovalue, 7);
    let tiny = BlockParams {
        max_memory: 1 << 16,
        ..BlockParams::default()
    };
    let e = run(&p, &tiny, &mut NoProgress);
    assert!(matches!(e, Error::MemoryBudget { .. }), "{e}");
    assert!(
        e.to_string()
            .contains("a memory budget of 64 KiB is too small"),
        "{e}"
    );

    let e = run(
        &params(Method::Mc, g.isovalue, 3),
        &thin(10),
        &mut NoProgress,
    );
    assert_eq!(
        e.to_string(),
        "mc is not a dual method; blocked extraction needs one (shrec, mergesharp, dc or dualmc)"
    );

    let e = run(&params(Method::Shrec, 1e9, 7), &thin(10), &mut NoProgress);
    assert!(matches!(e, Error::IsovalueOutOfRange { .. }), "{e}");

    // Cancel once the first block has started.
    let mut calls = 0;
    let mut cancel = |_stage: &str, _f: f64| {
        calls += 1;
        calls < 8
    };
    let e = run(&p, &thin(10), &mut cancel);
    assert!(matches!(e, Error::Cancelled), "{e}");

    // A non-finite scalar is named with its vertex, wherever its layer is.
    let mut values = g.volume.values().to_vec();
    let grid = *g.volume.grid();
    values[grid.vertex_index(3, 4, grid.dims()[2] - 2)] = f32::NAN;
    let bad = Volume::new(grid, values).unwrap();
    let mut scalars = VolumeLayers {
        volume: &bad,
        gradients: None,
    };
    let e = extract_blocked(
        &mut scalars,
        BlockGradients::Reliable(ReliableParams::default()),
        &p,
        &thin(10),
        &mut NoProgress,
    )
    .unwrap_err();
    assert!(
        e.to_string().starts_with(&format!(
            "scalar value at vertex (3, 4, {})",
            grid.dims()[2] - 2
        )),
        "{e}"
    );
}

/// A source that remembers what it was asked for.
struct Recording<'a> {
    inner: VolumeLayers<'a>,
    reads: Vec<(usize, usize)>,
}

impl shrec::LayerSource for Recording<'_> {
    fn grid(&self) -> shrec::Grid {
        self.inner.grid()
    }
    fn scalars(&mut self, z0: usize, z1: usize) -> Result<Vec<f32>, String> {
        self.reads.push((z0, z1));
        self.inner.scalars(z0, z1)
    }
    /// Like a gzip stream: going back means starting again.
    fn seeks(&self) -> bool {
        false
    }
}

#[test]
fn a_stream_is_read_once_per_pass_and_forward_only() {
    let g = generate(Family::Cone, 2, [1.0; 3]).unwrap();
    let p = params(Method::Shrec, g.isovalue, 7);
    let nz = g.volume.grid().dims()[2];
    let mut source = Recording {
        inner: VolumeLayers {
            volume: &g.volume,
            gradients: None,
        },
        reads: Vec::new(),
    };
    let blocks = thin(10);
    let out = extract_blocked(
        &mut source,
        BlockGradients::Reliable(ReliableParams::default()),
        &p,
        &blocks,
        &mut NoProgress,
    )
    .unwrap();
    assert!(out.stats.blocks >= 5);
    // The first pass, then the windows, each read starting where the one
    // before stopped (a window held whole by the layers kept from the one
    // before reads nothing).
    let second = 1 + source.reads[1..].iter().position(|r| r.0 == 0).unwrap();
    let (survey, windows) = source.reads.split_at(second);
    assert_eq!(survey.first().unwrap().0, 0);
    assert_eq!(survey.last().unwrap().1, nz);
    for w in survey.windows(2) {
        assert_eq!(w[1].0, w[0].1, "survey reads {survey:?}");
    }
    assert_eq!(windows[0].0, 0);
    assert_eq!(windows.last().unwrap().1, nz);
    for w in windows.windows(2) {
        assert_eq!(w[1].0, w[0].1, "window reads {windows:?}");
    }
}
