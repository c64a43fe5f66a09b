//! PNG charts of a suite, in the manner of the SHREC paper's Figures 23 and
//! 26: per-volume oriented angle distance and degree errors, one series per
//! method, one pair of charts per family, gradient source and spacing.

use plotters::prelude::*;
use shrec_eval::suite::{RunRecord, SuiteReport};
use std::path::{Path, PathBuf};

/// Colours of the methods, in the order they first appear in the report.
const PALETTE: [RGBColor; 6] = [
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(90, 90, 90),
];

/// One method's points: (colour index, method name, (x, y) per volume).
type Series<'a> = (usize, &'a String, Vec<(f64, f64)>);

struct Group<'a> {
    key: (String, String, [f64; 3]),
    runs: Vec<&'a RunRecord>,
}

/// Draw every chart of `report` into `dir`; returns the files written.
pub fn plot_suite(report: &SuiteReport, dir: &Path) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
    let mut groups: Vec<Group> = Vec::new();
    for r in &report.runs {
        let (Some(f), Some(g), Some(s)) = (r.family, r.gradients.clone(), r.spacing) else {
            continue;
        };
        let key = (f.name().to_string(), g, s);
        match groups.iter_mut().find(|x| x.key == key) {
            Some(x) => x.runs.push(r),
            None => groups.push(Group { key, runs: vec![r] }),
        }
    }
    let mut methods: Vec<String> = Vec::new();
    for r in &report.runs {
        if let Some(m) = &r.method {
            if !methods.contains(m) {
                methods.push(m.clone());
            }
        }
    }
    let mut written = Vec::new();
    for g in &groups {
        let (family, grad, s) = &g.key;
        let spacing = format!("{}x{}x{}", s[0], s[1], s[2]);
        let title = format!("{family}, {grad} gradients, spacing {spacing}");
        let stem = format!("{family}-{grad}-{spacing}");
        let angle = dir.join(format!("{stem}-angle.png"));
        chart(
            &angle,
            &format!("Oriented angle distance: {title}"),
            "degrees",
            false,
            g,
            &methods,
            |r| {
                r.metrics
                    .as_ref()
                    .and_then(|m| m.angle_distance_oriented_deg)
            },
        )?;
        written.push(angle);
        let degree = dir.join(format!("{stem}-degree.png"));
        // Baselines make thousands of degree errors and SHREC a handful: a
        // log scale of (errors + 1) keeps both readable, zero at the bottom.
        chart(
            &degree,
            &format!("Degree errors: {title}"),
            "degree errors + 1 (log scale)",
            true,
            g,
            &methods,
            |r| r.metrics.as_ref().map(|m| m.degree_errors as f64 + 1.0),
        )?;
        written.push(degree);
    }
    Ok(written)
}

/// One chart: x is the volume (seed order), y the value, one series per method.
fn chart(
    path: &Path,
    title: &str,
    y_label: &str,
    log_y: bool,
    group: &Group,
    methods: &[String],
    value: impl Fn(&RunRecord) -> Option<f64>,
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("drawing {}: {e}", path.display());
    let mut seeds: Vec<u64> = group.runs.iter().filter_map(|r| r.seed).collect();
    seeds.sort_unstable();
    seeds.dedup();
    let series: Vec<Series> = methods
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let pts = group
                .runs
                .iter()
                .filter(|r| r.method.as_ref() == Some(m))
                .filter_map(|r| {
                    let x = seeds.iter().position(|&s| Some(s) == r.seed)? as f64 + 1.0;
                    Some((x, value(r)?))
                })
                .collect();
            (i, m, pts)
        })
        .filter(|(_, _, pts): &Series| !pts.is_empty())
        .collect();
    let y_max = series
        .iter()
        .flat_map(|(_, _, p)| p.iter().map(|q| q.1))
        .fold(1.0f64, f64::max)
        * 1.1;
    let root = BitMapBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let x_range = 0.5..seeds.len().max(1) as f64 + 0.5;
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60);
    if log_y {
        let mut c = builder
            .build_cartesian_2d(x_range, (1.0..y_max.max(10.0)).log_scale())
            .map_err(|e| err(&e))?;
        draw_into(&mut c, seeds.len(), y_label, series).map_err(|e| err(&e))?;
    } else {
        let mut c = builder
            .build_cartesian_2d(x_range, 0.0..y_max)
            .map_err(|e| err(&e))?;
        draw_into(&mut c, seeds.len(), y_label, series).map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// Mesh, series and legend of one chart, on a linear or a log y axis.
fn draw_into<'a, Y>(
    c: &mut ChartContext<
        'a,
        BitMapBackend<'a>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, Y>,
    >,
    volumes: usize,
    y_label: &str,
    series: Vec<Series>,
) -> Result<(), String>
where
    Y: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let err = |e: &dyn std::fmt::Display| e.to_string();
    c.configure_mesh()
        .x_desc("volume (seed order)")
        .y_desc(y_label)
        .x_labels(volumes.clamp(2, 20))
        .x_label_formatter(&|x| format!("{}", x.round() as i64))
        .draw()
        .map_err(|e| err(&e))?;
    for (i, m, pts) in series {
        let colour = PALETTE[i % PALETTE.len()];
        c.draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(m.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        c.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
            .map_err(|e| err(&e))?;
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    Ok(())
}
