//! `shrec bench`: wall times of every extraction method on one volume, in
//! one run, beside VTK's Flying Edges when ParaView's VTK is installed; and a
//! scaling table of one family over grid sizes.
//!
//! Figures are medians of several runs, measured side by side in the same
//! process so that their ratios hold on a noisy, shared machine.

use crate::commands::{read_volume, recorded_isovalue, CmdResult};
use clap::Args;
use serde::{Deserialize, Serialize};
use shrec::gradient::{
    central_differences, reliable_gradients, reliable_gradients_for_extraction, ReliableParams,
};
use shrec::{Gradients, Method, NoProgress, Params, Volume};
use shrec_eval::families::{generate, Family};
use shrec_eval::suite::DEFAULT_COMPUTED_NEIGHBOURHOOD;
use shrec_io::nrrd::read_gradient_volume;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Where Debian's ParaView Python modules are importable (the first python3
/// on PATH may be another interpreter).
const SYSTEM_PYTHON: &str = "/usr/bin/python3";

/// Times `vtkFlyingEdges3D` on a raw float32 volume; prints one JSON line.
const FLYING_EDGES_SCRIPT: &str = include_str!("flying_edges.py");

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Scalar volume (NRRD or .inv3). Not needed with --scaling.
    pub volume: Option<PathBuf>,
    /// Isovalue; defaults to the value `shrec gen` recorded in the file.
    #[arg(long)]
    pub iso: Option<f64>,
    /// Exact gradients (NRRD, sizes 3 X Y Z): adds the runs with exact gradients (k = 3).
    #[arg(long)]
    pub grad: Option<PathBuf>,
    /// Runs per method; the median is reported.
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// k of the gradient neighbourhood with reliable gradients.
    #[arg(long, default_value_t = DEFAULT_COMPUTED_NEIGHBOURHOOD)]
    pub neighbourhood: usize,
    /// Write the figures as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Skip the vtkFlyingEdges3D comparison even when ParaView's VTK is installed.
    #[arg(long)]
    pub no_flying_edges: bool,
    /// Instead of one volume: the scaling table of this family (exact gradients, k = 3)
    /// over the grid sizes of --sizes, the object scaled to keep its place in the grid.
    #[arg(long)]
    pub scaling: Option<Family>,
    /// Vertices per axis of the scaling table's grids.
    #[arg(long, value_delimiter = ',', default_values_t = [100, 200, 400])]
    pub sizes: Vec<usize>,
}

/// One method and gradient source: the JSON record of the format.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct BenchRun {
    pub method: String,
    /// exact, reliable, central or none.
    pub gradients: String,
    pub median_seconds: f64,
    pub runs: usize,
    /// Peak resident set of the process during these runs (the volume and
    /// gradients already loaded included); 0 where Linux's counters are
    /// unavailable.
    pub peak_rss_bytes: u64,
    pub triangles: usize,
    #[serde(skip)]
    pub active_cubes: usize,
}

/// Gradient computation from the scalars, timed like the extractions.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct GradientTime {
    /// reliable or central.
    pub method: String,
    pub median_seconds: f64,
    pub runs: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct BenchReport {
    pub threads: usize,
    pub volume: String,
    pub dims: [usize; 3],
    pub isovalue: f64,
    pub active_cubes: usize,
    pub runs: Vec<BenchRun>,
    pub gradient_times: Vec<GradientTime>,
    /// vtkFlyingEdges3D on the same float32 samples and isovalue, median of
    /// the same number of runs; None when ParaView's VTK cannot be imported.
    pub flying_edges_seconds: Option<f64>,
    pub flying_edges_triangles: Option<usize>,
    /// Why there is no Flying Edges figure, when there is none.
    pub flying_edges_note: Option<String>,
}

/// One row of the scaling table.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ScalingRow {
    pub dims: [usize; 3],
    pub voxels: usize,
    pub active_cubes: usize,
    pub median_seconds: f64,
    pub runs: usize,
    pub peak_rss_bytes: u64,
    pub triangles: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ScalingReport {
    pub threads: usize,
    pub family: Family,
    pub rows: Vec<ScalingRow>,
    /// Least-squares slope of log(time) against log(voxels + active cubes):
    /// 1 for linear growth.
    pub fitted_exponent: Option<f64>,
}

/// Peak resident set since the last [`reset_peak_rss`], from
/// `/proc/self/status` (VmHWM); 0 when unavailable.
pub fn peak_rss_bytes() -> u64 {
    let Ok(status) = std::fs::read_to_string("/proc/self/status") else {
        return 0;
    };
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().strip_suffix("kB"))
        .and_then(|v| v.trim().parse::<u64>().ok())
        .map_or(0, |kb| kb * 1024)
}

/// Restarts the peak resident set count at the current resident set (Linux
/// 4.0 and later); a no-op elsewhere.
fn reset_peak_rss() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    match xs.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => xs[n / 2],
        n => 0.5 * (xs[n / 2 - 1] + xs[n / 2]),
    }
}

/// Runs `f` `runs` times; the median wall time and the peak resident set.
fn timed<T>(
    runs: usize,
    mut f: impl FnMut() -> Result<T, String>,
) -> Result<(f64, u64, T), String> {
    reset_peak_rss();
    let mut times = Vec::with_capacity(runs);
    let mut last = None;
    for _ in 0..runs.max(1) {
        let t = Instant::now();
        let out = f()?;
        times.push(t.elapsed().as_secs_f64());
        // Dropped outside the timed span, as a caller keeping the mesh would.
        last = Some(out);
    }
    let peak = peak_rss_bytes();
    Ok((median(times), peak, last.expect("at least one run")))
}

fn extract_run(
    volume: &Volume,
    gradients: Option<&Gradients>,
    method: Method,
    iso: f64,
    neighbourhood: usize,
    runs: usize,
    label: &str,
) -> Result<BenchRun, String> {
    let mut params = Params {
        isovalue: iso,
        method,
        ..Params::default()
    };
    params.isovert.neighbourhood = neighbourhood;
    let grads = if method.needs_gradients() {
        gradients
    } else {
        None
    };
    let (median_seconds, peak_rss_bytes, (triangles, active_cubes)) = timed(runs, || {
        shrec::extract(volume, grads, &params, &mut NoProgress)
            .map(|e| (e.mesh.num_triangles(), e.stats.active_cubes))
            .map_err(|e| format!("{method} with {label} gradients: {e}"))
    })?;
    Ok(BenchRun {
        method: method.name().into(),
        gradients: if method.needs_gradients() {
            label
        } else {
            "none"
        }
        .into(),
        median_seconds,
        runs: runs.max(1),
        peak_rss_bytes,
        triangles,
        active_cubes,
    })
}

/// Flying Edges through ParaView's VTK in a child `/usr/bin/python3`, on the
/// same float32 samples written to a temporary raw file.
fn flying_edges(volume: &Volume, iso: f64, runs: usize) -> Result<(f64, usize), String> {
    if !Path::new(SYSTEM_PYTHON).exists() {
        return Err(format!("{SYSTEM_PYTHON} not found"));
    }
    let dir = std::env::temp_dir().join(format!("shrec-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
    let raw = dir.join("volume.f32");
    let result = (|| {
        let bytes: Vec<u8> = volume
            .values()
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        std::fs::write(&raw, bytes).map_err(|e| format!("writing {}: {e}", raw.display()))?;
        let g = volume.grid();
        let [nx, ny, nz] = g.dims();
        let [sx, sy, sz] = g.spacing();
        let out = Command::new(SYSTEM_PYTHON)
            .arg("-c")
            .arg(FLYING_EDGES_SCRIPT)
            .arg(&raw)
            .args([nx, ny, nz].map(|n| n.to_string()))
            .args([sx, sy, sz].map(|s| s.to_string()))
            .arg(iso.to_string())
            .arg(runs.max(1).to_string())
            .arg(rayon::current_num_threads().to_string())
            .output()
            .map_err(|e| format!("running {SYSTEM_PYTHON}: {e}"))?;
        if !out.status.success() {
            let err = String::from_utf8_lossy(&out.stderr);
            let last = err
                .lines()
                .last()
                .unwrap_or("no message")
                .trim()
                .to_string();
            return Err(last);
        }
        let line = String::from_utf8_lossy(&out.stdout);
        let v: serde_json::Value = serde_json::from_str(line.trim())
            .map_err(|e| format!("reading the Flying Edges figures: {e}"))?;
        match (v["median_seconds"].as_f64(), v["triangles"].as_u64()) {
            (Some(s), Some(t)) => Ok((s, t as usize)),
            _ => Err(format!("unexpected Flying Edges output: {line}")),
        }
    })();
    let _ = std::fs::remove_dir_all(&dir);
    result
}

fn gib(bytes: u64) -> String {
    format!("{:.2} GiB", bytes as f64 / (1u64 << 30) as f64)
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> CmdResult {
    let json = serde_json::to_string_pretty(value).map_err(|e| e.to_string())?;
    std::fs::write(path, json + "\n").map_err(|e| format!("writing {}: {e}", path.display()))
}

pub fn bench(a: BenchArgs) -> CmdResult {
    if a.runs == 0 {
        return Err("--runs: at least 1 run".into());
    }
    if let Some(family) = a.scaling {
        return scaling(family, &a);
    }
    let Some(path) = &a.volume else {
        return Err("give a volume (VOL.nrrd) or --scaling FAMILY".into());
    };
    let file = read_volume(path)?;
    let volume = &file.volume;
    let iso = match a.iso.or_else(|| recorded_isovalue(&file)) {
        Some(v) => v,
        None => {
            return Err(format!(
                "no --iso given and {} records no isovalue",
                path.display()
            ))
        }
    };
    let exact = match &a.grad {
        Some(p) => {
            let g = read_gradient_volume(p).map_err(|e| format!("reading {}: {e}", p.display()))?;
            if g.grid.dims() != volume.grid().dims() {
                return Err(format!(
                    "gradient volume {} has {:?} vertices but the scalar volume has {:?}",
                    p.display(),
                    g.grid.dims(),
                    volume.grid().dims()
                ));
            }
            Some(g.gradients)
        }
        None => None,
    };
    let threads = rayon::current_num_threads();
    let runs = a.runs;
    say!(
        "{}: {:?} vertices, isovalue {iso}, {threads} threads, median of {runs} runs",
        path.display(),
        volume.grid().dims()
    );

    // What an extraction computes (near the surface), and every vertex's
    // (what `shrec grad` writes).
    let (reliable_s, _, reliable) = timed(runs, || {
        Ok(reliable_gradients_for_extraction(
            volume,
            &ReliableParams::default(),
            iso,
            a.neighbourhood,
        ))
    })?;
    let (dense_s, _, _) = timed(runs, || {
        Ok(reliable_gradients(volume, &ReliableParams::default()))
    })?;
    let (central_s, _, _) = timed(runs, || Ok(central_differences(volume)))?;
    let gradient_times = vec![
        GradientTime {
            method: "reliable".into(),
            median_seconds: reliable_s,
            runs,
        },
        GradientTime {
            method: "reliable-every-vertex".into(),
            median_seconds: dense_s,
            runs,
        },
        GradientTime {
            method: "central".into(),
            median_seconds: central_s,
            runs,
        },
    ];

    let mut plan: Vec<(Method, Option<&Gradients>, &str, usize)> = Vec::new();
    let exact_k = shrec::gradient::EXACT_GRADIENT_NEIGHBOURHOOD;
    if let Some(g) = &exact {
        for m in [Method::Shrec, Method::MergeSharp, Method::Dc] {
            plan.push((m, Some(g), "exact", exact_k));
        }
    }
    for m in [Method::Shrec, Method::MergeSharp, Method::Dc] {
        plan.push((m, Some(&reliable), "reliable", a.neighbourhood));
    }
    plan.push((Method::DualMc, None, "none", exact_k));
    plan.push((Method::Mc, None, "none", exact_k));
    let mut records = Vec::new();
    for (method, grads, label, k) in plan {
        records.push(extract_run(volume, grads, method, iso, k, runs, label)?);
    }
    let active_cubes = records.last().map_or(0, |r| r.active_cubes);

    let (fe_s, fe_t, fe_note) = if a.no_flying_edges {
        (None, None, Some("skipped (--no-flying-edges)".to_string()))
    } else {
        match flying_edges(volume, iso, runs) {
            Ok((s, t)) => (Some(s), Some(t), None),
            Err(e) => (None, None, Some(e)),
        }
    };

    say!(
        "{:<11} {:<9} {:>10} {:>11} {:>10}",
        "method",
        "gradients",
        "median s",
        "triangles",
        "peak RSS"
    );
    for r in &records {
        say!(
            "{:<11} {:<9} {:>10.3} {:>11} {:>10}",
            r.method,
            r.gradients,
            r.median_seconds,
            r.triangles,
            gib(r.peak_rss_bytes)
        );
    }
    say!(
        "gradients from the scalars: reliable {reliable_s:.3} s near the surface \
         ({dense_s:.3} s at every vertex), central {central_s:.3} s"
    );
    say!("active cubes: {active_cubes}");
    match (fe_s, fe_t) {
        (Some(s), Some(t)) => {
            say!("vtkFlyingEdges3D: {s:.3} s, {t} triangles");
            for r in records.iter().filter(|r| r.method == "shrec") {
                say!(
                    "shrec ({} gradients) / Flying Edges: {:.2}",
                    r.gradients,
                    r.median_seconds / s
                );
            }
        }
        _ => say!(
            "vtkFlyingEdges3D: not measured: {}",
            fe_note.as_deref().unwrap_or("unknown reason")
        ),
    }
    let report = BenchReport {
        threads,
        volume: path.display().to_string(),
        dims: volume.grid().dims(),
        isovalue: iso,
        active_cubes,
        runs: records,
        gradient_times,
        flying_edges_seconds: fe_s,
        flying_edges_triangles: fe_t,
        flying_edges_note: fe_note,
    };
    if let Some(p) = &a.json {
        write_json(p, &report)?;
    }
    Ok(())
}

/// Least-squares slope of log y against log x.
pub fn fitted_exponent(points: &[(f64, f64)]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

fn scaling(family: Family, a: &BenchArgs) -> CmdResult {
    let threads = rayon::current_num_threads();
    let n0 = family.vertices_per_axis();
    say!(
        "scaling: {family} seed 1, exact gradients, k = 3, {threads} threads, median of {} runs",
        a.runs
    );
    say!(
        "{:>16} {:>12} {:>12} {:>10} {:>11} {:>10}",
        "vertices",
        "voxels",
        "active",
        "median s",
        "triangles",
        "peak RSS"
    );
    let mut rows = Vec::new();
    for &size in &a.sizes {
        if size < 8 {
            return Err(format!(
                "--sizes: {size} vertices per axis is too few (at least 8)"
            ));
        }
        // The family's box sampled with `size` vertices per axis: the object
        // keeps its size and its place, the cubes get smaller.
        let s = (n0 - 1) as f64 / (size - 1) as f64;
        let g = generate(family, 1, [s; 3]).map_err(|e| format!("generating {family}: {e}"))?;
        let iso = g.isovalue;
        let r = extract_run(
            &g.volume,
            Some(&g.gradients),
            Method::Shrec,
            iso,
            shrec::gradient::EXACT_GRADIENT_NEIGHBOURHOOD,
            a.runs,
            "exact",
        )?;
        let dims = g.volume.grid().dims();
        let row = ScalingRow {
            dims,
            voxels: g.volume.grid().num_vertices(),
            active_cubes: r.active_cubes,
            median_seconds: r.median_seconds,
            runs: r.runs,
            peak_rss_bytes: r.peak_rss_bytes,
            triangles: r.triangles,
        };
        say!(
            "{:>16} {:>12} {:>12} {:>10.3} {:>11} {:>10}",
            format!("{}x{}x{}", dims[0], dims[1], dims[2]),
            row.voxels,
            row.active_cubes,
            row.median_seconds,
            row.triangles,
            gib(row.peak_rss_bytes)
        );
        rows.push(row);
    }
    let points: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| ((r.voxels + r.active_cubes) as f64, r.median_seconds))
        .collect();
    let fitted = fitted_exponent(&points);
    match fitted {
        Some(e) => say!("time ~ (voxels + active cubes)^{e:.2}"),
        None => say!("time exponent: needs at least two sizes"),
    }
    let report = ScalingReport {
        threads,
        family,
        rows,
        fitted_exponent: fitted,
    };
    if let Some(p) = &a.json {
        write_json(p, &report)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponent_of_a_power_law() {
        let pts: Vec<(f64, f64)> = [1e3, 1e4, 1e5]
            .iter()
            .map(|&x: &f64| (x, 2.0 * x.powf(1.1)))
            .collect();
        assert!((fitted_exponent(&pts).unwrap() - 1.1).abs() < 1e-9);
        assert_eq!(fitted_exponent(&pts[..1]), None);
    }

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), 2.5);
    }

    #[test]
    fn peak_rss_is_read_on_linux() {
        if Path::new("/proc/self/status").exists() {
            assert!(peak_rss_bytes() > 0);
        }
    }
}
