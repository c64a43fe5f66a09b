//! The benchmark suite runner (../shared/spec/benchmark.md, "Runs" and "Output").
//!
//! Each family is generated from a seed, extracted by each method, and
//! measured against its ideal mesh. A run that fails records its message and
//! the suite goes on.

use crate::families::{generate, generate_ct, CtParams, Family, DEFAULT_IDEAL_RESOLUTION};
use crate::metrics::{evaluate, EvalOptions, Report};
use serde::{Deserialize, Serialize};
use shrec::gradient::{central_differences, reliable_gradients_for_extraction, ReliableParams};
use shrec::{extract, Gradients, Method, NoProgress, Params};
use std::time::Instant;

pub use shrec::gradient::DEFAULT_COMPUTED_NEIGHBOURHOOD;

/// Where the gradients of a run come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GradientSource {
    /// The analytic gradients of the field, with the 3x3x3 neighbourhood.
    Exact,
    /// Central differences of the scalars, with neighbourhood k.
    Central(usize),
    /// Reliable gradients of the scalars (missing near features), with
    /// neighbourhood k (section 9, the algorithm notes).
    Reliable(usize),
}

impl GradientSource {
    /// How runs name the source: `exact`, `central-k7`, `reliable-k9`.
    pub fn name(self) -> String {
        match self {
            Self::Exact => "exact".into(),
            Self::Central(k) => format!("central-k{k}"),
            Self::Reliable(k) => format!("reliable-k{k}"),
        }
    }

    /// The gradient neighbourhood k of section 9.
    pub fn neighbourhood(self) -> usize {
        match self {
            Self::Exact => shrec::gradient::EXACT_GRADIENT_NEIGHBOURHOOD,
            Self::Central(k) | Self::Reliable(k) => k,
        }
    }
}

impl std::str::FromStr for GradientSource {
    type Err = String;
    /// `exact`, `central`, `reliable` (k = 7), or `central-kN`, `reliable-kN`.
    fn from_str(s: &str) -> Result<Self, String> {
        let lower = s.to_ascii_lowercase();
        let (kind, k) = match lower.split_once("-k") {
            Some((kind, k)) => {
                let k: usize = k
                    .parse()
                    .map_err(|_| format!("gradient source \"{s}\": k must be a number"))?;
                (kind.to_string(), Some(k))
            }
            None => (lower, None),
        };
        let k_ok = |k: usize| -> Result<usize, String> {
            shrec::gradient::check_neighbourhood(k)
                .map(|_| k)
                .map_err(|e| format!("gradient source \"{s}\": {e}"))
        };
        match (kind.as_str(), k) {
            ("exact", None) => Ok(Self::Exact),
            ("central", k) => Ok(Self::Central(k_ok(k.unwrap_or(DEFAULT_COMPUTED_NEIGHBOURHOOD))?)),
            ("reliable", k) => Ok(Self::Reliable(k_ok(
                k.unwrap_or(DEFAULT_COMPUTED_NEIGHBOURHOOD),
            )?)),
            _ => Err(format!(
                "unknown gradient source \"{s}\": expected exact, central, reliable, central-kN or reliable-kN"
            )),
        }
    }
}

/// One run of one method on one volume: the run object of the spec's JSON.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct RunRecord {
    pub family: Option<Family>,
    pub seed: Option<u64>,
    pub gradients: Option<String>,
    pub method: Option<String>,
    pub dims: Option<[usize; 3]>,
    pub spacing: Option<[f64; 3]>,
    pub isovalue: Option<f64>,
    #[serde(flatten)]
    pub metrics: Option<Report>,
    pub gradient_seconds: Option<f64>,
    pub extract_seconds: Option<f64>,
    /// Seconds to evaluate the mesh (not part of the spec; useful to budget suites).
    pub eval_seconds: Option<f64>,
    pub error: Option<String>,
}

/// The whole suite: the JSON document of the spec.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SuiteReport {
    pub suite: String,
    pub threads: usize,
    pub runs: Vec<RunRecord>,
}

/// What to run.
#[derive(Debug, Clone)]
pub struct SuiteConfig {
    pub name: String,
    pub families: Vec<Family>,
    /// Volumes per family (seeds 1..=n).
    pub seeds_per_family: Option<usize>,
    pub methods: Vec<Method>,
    pub gradients: Vec<GradientSource>,
    /// Grid spacings to run each volume at (isotropic first).
    pub spacings: Vec<[f64; 3]>,
    /// Extractions per run; the median time is reported.
    pub repeats: usize,
    pub eps: f64,
    /// Noise levels (fractions of the material/air contrast) of CT-like
    /// volumes to run instead of the distance fields; empty for the fields.
    pub ct_noise: Vec<f64>,
    /// Point-spread sigma of the CT-like volumes, in cubes.
    pub ct_psf: f64,
    /// The thresholds of the reliable gradients.
    pub reliable: ReliableParams,
}

/// The spacing the suite uses to exercise section 10.1.
pub const ANISOTROPIC_SPACING: [f64; 3] = [1.0, 1.0, 2.5];

impl SuiteConfig {
    /// 3 volumes per family, each at spacing (1, 1, 1) and at the anisotropic
    /// spacing, with shrec and the dualmc baseline (pass methods for more):
    /// small enough to run in well under a minute on 2 cores.
    pub fn quick() -> Self {
        Self {
            name: "quick".into(),
            families: Family::ALL.to_vec(),
            seeds_per_family: Some(3),
            methods: vec![Method::Shrec, Method::DualMc],
            gradients: vec![GradientSource::Exact],
            spacings: vec![[1.0; 3], ANISOTROPIC_SPACING],
            repeats: 1,
            eps: 0.01,
            ct_noise: Vec::new(),
            ct_psf: CtParams::default().psf_sigma_cubes,
            reliable: ReliableParams::default(),
        }
    }

    /// The paper's counts (34, 39, 14, 15), isotropic and anisotropic, every
    /// method, timings over 5 runs.
    pub fn full() -> Self {
        Self {
            name: "full".into(),
            seeds_per_family: None,
            methods: Method::ALL.to_vec(),
            repeats: 5,
            ..Self::quick()
        }
    }

    fn seeds(&self, family: Family) -> usize {
        self.seeds_per_family.unwrap_or(family.paper_count())
    }

    /// Number of runs this configuration makes.
    pub fn num_runs(&self) -> usize {
        let per_volume = self.methods.len()
            * self.gradients.len()
            * self.spacings.len()
            * self.ct_noise.len().max(1);
        self.families
            .iter()
            .map(|&f| self.seeds(f) * per_volume)
            .sum()
    }
}

/// Run the suite; `on_run` sees each record as it completes (for progress bars).
pub fn run_suite(config: &SuiteConfig, mut on_run: impl FnMut(&RunRecord)) -> SuiteReport {
    let mut runs = Vec::with_capacity(config.num_runs());
    for &family in &config.families {
        for seed in 1..=config.seeds(family) as u64 {
            for &spacing in &config.spacings {
                for record in run_volume(config, family, seed, spacing) {
                    on_run(&record);
                    runs.push(record);
                }
            }
        }
    }
    SuiteReport {
        suite: config.name.clone(),
        threads: rayon::current_num_threads(),
        runs,
    }
}

/// All methods and gradient sources on one generated volume: the family's
/// distance field, or one CT-like volume per noise level of
/// [`SuiteConfig::ct_noise`].
fn run_volume(
    config: &SuiteConfig,
    family: Family,
    seed: u64,
    spacing: [f64; 3],
) -> Vec<RunRecord> {
    if config.ct_noise.is_empty() {
        let generated = generate(family, seed, spacing).map_err(|e| e.to_string());
        let data = generated.as_ref().map(|g| Data {
            instance: &g.instance,
            volume: &g.volume,
            exact: Some(&g.gradients),
            isovalue: g.isovalue,
            label: String::new(),
        });
        return run_data(config, family, seed, spacing, data);
    }
    let mut out = Vec::new();
    for &noise in &config.ct_noise {
        let params = CtParams {
            psf_sigma_cubes: config.ct_psf,
            noise_fraction: noise,
            ..CtParams::default()
        };
        let generated = generate_ct(family, seed, spacing, &params).map_err(|e| e.to_string());
        let data = generated.as_ref().map(|g| Data {
            instance: &g.instance,
            volume: &g.volume,
            exact: None,
            isovalue: g.isovalue,
            label: ct_label(config.ct_psf, noise),
        });
        out.extend(run_data(config, family, seed, spacing, data));
    }
    out
}

/// How runs on CT-like volumes name their gradients' data: `-ct1` for 1%
/// noise, `-ct0.5psf1` when the point-spread sigma is not 0.7 cubes.
fn ct_label(psf: f64, noise: f64) -> String {
    let psf_part = if psf == CtParams::default().psf_sigma_cubes {
        String::new()
    } else {
        format!("psf{psf}")
    };
    format!("-ct{}{psf_part}", noise * 100.0)
}

/// One volume to run: its object, scalars, exact gradients if it has them.
struct Data<'a> {
    instance: &'a crate::families::Instance,
    volume: &'a shrec::Volume,
    exact: Option<&'a Gradients>,
    isovalue: f64,
    /// Appended to the gradient source's name (empty for distance fields).
    label: String,
}

fn run_data(
    config: &SuiteConfig,
    family: Family,
    seed: u64,
    spacing: [f64; 3],
    data: Result<Data, &String>,
) -> Vec<RunRecord> {
    let label = data.as_ref().map(|d| d.label.clone()).unwrap_or_default();
    let base = RunRecord {
        family: Some(family),
        seed: Some(seed),
        spacing: Some(spacing),
        isovalue: Some(data.as_ref().map_or(family.isovalue(), |d| d.isovalue)),
        ..RunRecord::default()
    };
    let each = |f: &dyn Fn(&mut RunRecord)| -> Vec<RunRecord> {
        let mut out = Vec::new();
        for &g in &config.gradients {
            for &m in &config.methods {
                let mut r = base.clone();
                r.gradients = Some(g.name() + &label);
                r.method = Some(m.name().into());
                f(&mut r);
                out.push(r);
            }
        }
        out
    };
    let data = match data {
        Ok(d) => d,
        Err(e) => return each(&|r| r.error = Some(format!("generating the volume: {e}"))),
    };
    let grid = *data.volume.grid();
    let ideal = data
        .instance
        .ideal_mesh(DEFAULT_IDEAL_RESOLUTION * min3(spacing));
    let opts = EvalOptions {
        eps: config.eps,
        bounds: Some(grid.bounds()),
        cube_size: min3(spacing),
        expected_corners: Some(family.expected_corners()),
        ..EvalOptions::default()
    };
    let mut out = Vec::new();
    for &g in &config.gradients {
        // Computed gradients see the scalars only, as a scan's would.
        let t = Instant::now();
        let computed: Option<Gradients> = match g {
            GradientSource::Exact => None,
            GradientSource::Central(_) => Some(central_differences(data.volume)),
            // Only near the surface, as `shrec extract` computes them: the
            // same vectors wherever the extraction reads one.
            GradientSource::Reliable(k) => Some(reliable_gradients_for_extraction(
                data.volume,
                &config.reliable,
                data.isovalue,
                k,
            )),
        };
        let gradient_seconds = if computed.is_some() {
            t.elapsed().as_secs_f64()
        } else {
            0.0
        };
        let Some(gradients) = computed.as_ref().or(data.exact) else {
            for &m in &config.methods {
                let mut r = base.clone();
                r.gradients = Some(g.name() + &label);
                r.method = Some(m.name().into());
                r.error = Some("exact gradients are not defined for CT-like volumes".into());
                out.push(r);
            }
            continue;
        };
        for &m in &config.methods {
            let mut r = base.clone();
            r.dims = Some(grid.dims());
            r.gradients = Some(g.name() + &label);
            r.method = Some(m.name().into());
            r.gradient_seconds = Some(gradient_seconds);
            let mut params = Params {
                isovalue: data.isovalue,
                method: m,
                ..Params::default()
            };
            params.isovert.neighbourhood = g.neighbourhood();
            let mut times = Vec::new();
            let mut result = None;
            for _ in 0..config.repeats.max(1) {
                let t = Instant::now();
                let e = extract(data.volume, Some(gradients), &params, &mut NoProgress);
                times.push(t.elapsed().as_secs_f64());
                result = Some(e);
            }
            r.extract_seconds = Some(median(&mut times));
            match result.expect("at least one repeat") {
                Ok(extraction) => {
                    let t = Instant::now();
                    r.metrics = Some(evaluate(&extraction.mesh, Some(&ideal), &opts));
                    r.eval_seconds = Some(t.elapsed().as_secs_f64());
                }
                Err(e) => r.error = Some(e.to_string()),
            }
            out.push(r);
        }
    }
    out
}

fn min3(s: [f64; 3]) -> f64 {
    s[0].min(s[1]).min(s[2])
}

/// Median of a non-empty list (the mean of the middle two for even lengths).
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// One line of the terminal table: a family and method over its runs.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Summary {
    pub family: Family,
    pub method: String,
    pub gradients: String,
    pub spacing: [f64; 3],
    pub datasets: usize,
    pub failed: usize,
    pub zero_degree_errors: usize,
    pub max_degree_errors: usize,
    pub mean_degree_errors: f64,
    pub max_angle_distance_deg: f64,
    pub mean_angle_distance_deg: f64,
    pub max_over_30: usize,
    pub max_over_40: usize,
    pub max_over_50: usize,
    pub non_manifold: usize,
    pub boundary_edges: usize,
    pub orientation_errors: usize,
    /// Closed manifold meshes that face inward (enclosed volume not
    /// positive): the orientation rule got the inside wrong.
    pub inward: usize,
    pub degenerate: usize,
    pub under_1_deg: usize,
    pub median_seconds: f64,
}

/// Group runs by (family, method, gradients, spacing), in first-seen order.
pub fn summarize(report: &SuiteReport) -> Vec<Summary> {
    let mut out: Vec<(Summary, Vec<f64>, Vec<f64>)> = Vec::new();
    for r in &report.runs {
        let (Some(family), Some(method), Some(grad), Some(spacing)) =
            (r.family, r.method.clone(), r.gradients.clone(), r.spacing)
        else {
            continue;
        };
        let pos = out.iter().position(|(s, _, _)| {
            s.family == family && s.method == method && s.gradients == grad && s.spacing == spacing
        });
        let idx = pos.unwrap_or_else(|| {
            out.push((
                Summary {
                    family,
                    method,
                    gradients: grad,
                    spacing,
                    datasets: 0,
                    failed: 0,
                    zero_degree_errors: 0,
                    max_degree_errors: 0,
                    mean_degree_errors: 0.0,
                    max_angle_distance_deg: 0.0,
                    mean_angle_distance_deg: 0.0,
                    max_over_30: 0,
                    max_over_40: 0,
                    max_over_50: 0,
                    non_manifold: 0,
                    boundary_edges: 0,
                    orientation_errors: 0,
                    inward: 0,
                    degenerate: 0,
                    under_1_deg: 0,
                    median_seconds: 0.0,
                },
                Vec::new(),
                Vec::new(),
            ));
            out.len() - 1
        });
        let (s, times, angles) = &mut out[idx];
        s.datasets += 1;
        if let Some(t) = r.extract_seconds {
            times.push(t);
        }
        let Some(m) = &r.metrics else {
            s.failed += 1;
            continue;
        };
        if m.degree_errors == 0 {
            s.zero_degree_errors += 1;
        }
        s.max_degree_errors = s.max_degree_errors.max(m.degree_errors);
        s.mean_degree_errors += m.degree_errors as f64;
        if let Some(a) = m.angle_distance_oriented_deg {
            angles.push(a);
        }
        s.max_over_30 = s.max_over_30.max(m.triangles_over_30_deg.unwrap_or(0));
        s.max_over_40 = s.max_over_40.max(m.triangles_over_40_deg.unwrap_or(0));
        s.max_over_50 = s.max_over_50.max(m.triangles_over_50_deg.unwrap_or(0));
        s.non_manifold += m.non_manifold_edges + m.non_manifold_vertices;
        s.boundary_edges += m.boundary_edges;
        s.orientation_errors += m.orientation_errors;
        s.inward += usize::from(m.enclosed_volume.is_some_and(|v| v <= 0.0));
        s.degenerate += m.degenerate_triangles;
        s.under_1_deg += m.triangles_under_1_deg;
    }
    out.into_iter()
        .map(|(mut s, mut times, angles)| {
            let ok = (s.datasets - s.failed).max(1) as f64;
            s.mean_degree_errors /= ok;
            s.max_angle_distance_deg = angles.iter().copied().fold(0.0, f64::max);
            s.mean_angle_distance_deg = if angles.is_empty() {
                0.0
            } else {
                angles.iter().sum::<f64>() / angles.len() as f64
            };
            s.median_seconds = median(&mut times);
            s
        })
        .collect()
}

/// The terminal table of the spec's "Output" section.
pub fn format_table(summaries: &[Summary], threads: usize) -> String {
    use std::fmt::Write;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{:<9} {:<7} {:<6} {:<11} {:>4} {:>7} {:>9} {:>9} {:>8} {:>8} {:>5} {:>5} {:>5} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>8}",
        "family", "method", "grad", "spacing", "runs", "deg=0", "deg max", "deg mean", "ang max", "ang mean",
        ">30", ">40", ">50", "nonman", "bound", "orient", "inward", "degen", "<1deg", "median s"
    );
    for s in summaries {
        let spacing = if s.spacing == [1.0; 3] {
            "1,1,1".to_string()
        } else {
            format!("{},{},{}", s.spacing[0], s.spacing[1], s.spacing[2])
        };
        let _ = writeln!(
            t,
            "{:<9} {:<7} {:<6} {:<11} {:>4} {:>7} {:>9} {:>9.1} {:>8.1} {:>8.1} {:>5} {:>5} {:>5} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>8.3}",
            s.family.name(),
            s.method,
            s.gradients,
            spacing,
            s.datasets,
            format!("{}/{}", s.zero_degree_errors, s.datasets - s.failed),
            s.max_degree_errors,
            s.mean_degree_errors,
            s.max_angle_distance_deg,
            s.mean_angle_distance_deg,
            s.max_over_30,
            s.max_over_40,
            s.max_over_50,
            s.non_manifold,
            s.boundary_edges,
            s.orientation_errors,
            s.inward,
            s.degenerate,
            s.under_1_deg,
            s.median_seconds,
        );
        if s.failed > 0 {
            let _ = writeln!(
                t,
                "  ({} runs failed: see the JSON for their messages)",
                s.failed
            );
        }
    }
    let _ = writeln!(t, "threads: {threads}; angle distances in degrees; >30/>40/>50: most triangles over that angle in one run; inward: closed meshes facing inward");
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_sources_parse_with_their_neighbourhood() {
        let parse = |s: &str| s.parse::<GradientSource>();
        assert_eq!(parse("exact"), Ok(GradientSource::Exact));
        assert_eq!(parse("Reliable"), Ok(GradientSource::Reliable(7)));
        assert_eq!(parse("central"), Ok(GradientSource::Central(7)));
        assert_eq!(parse("reliable-k9"), Ok(GradientSource::Reliable(9)));
        assert_eq!(parse("central-k5"), Ok(GradientSource::Central(5)));
        for (s, k) in [("exact", 3), ("reliable-k9", 9), ("central", 7)] {
            let g = parse(s).unwrap();
            assert_eq!(g.neighbourhood(), k);
            assert_eq!(parse(&g.name()), Ok(g), "{s}");
        }
        assert!(parse("reliable-k4")
            .unwrap_err()
            .contains("k must be 3, 5, 7 or 9"));
        assert!(parse("reliable-kx")
            .unwrap_err()
            .contains("k must be a number"));
        assert!(parse("exact-k5")
            .unwrap_err()
            .contains("unknown gradient source"));
        assert!(parse("sobel")
            .unwrap_err()
            .contains("unknown gradient source"));
    }
}
