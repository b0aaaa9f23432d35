//! The figures of `stride optimize`: the convergence of each start and the 1-D slices
//! through the best gait, drawn with the chart toolkit of [`crate::plot`].

use std::path::Path;

use anyhow::Result;
use stride_sweep::optimize::{Key, Optimized, SlicePoint};

use crate::figures::Figure;
use crate::plot::{render, Chart, Series, Style};

fn write(dir: &Path, name: &str, caption: &str, chart: &Chart) -> Result<Figure> {
    let stem = dir.join(name);
    render(chart, &stem)?;
    Ok(Figure {
        stem,
        caption: caption.to_string(),
    })
}

/// `convergence`: the best certified speed so far against the evaluations of each start,
/// with the paper-pattern optimum dashed.
pub fn convergence_figure(dir: &Path, result: &Optimized) -> Result<Figure> {
    let mut chart = Chart::new(
        "best speed found against evaluations",
        "evaluations of the start",
        "best certified speed (km/h)",
    );
    let mut longest = 1;
    for run in &result.runs {
        let mut best = f64::NAN;
        let points: Vec<(f64, f64)> = run
            .trials
            .iter()
            .enumerate()
            .map(|(i, t)| {
                if let Some(v) = t.value {
                    best = if best.is_nan() { v } else { best.max(v) };
                }
                ((i + 1) as f64, best)
            })
            .collect();
        longest = longest.max(points.len());
        let label = format!("start {}", run.start);
        chart = chart.with(Series::new(&label, points, Style::Line, run.start));
    }
    if let Some(v) = result
        .report
        .baseline
        .as_ref()
        .and_then(|b| b.certified_speed())
    {
        chart = chart.with(Series::new(
            "paper pattern, best step length",
            vec![(1.0, v), (longest as f64, v)],
            Style::Dashed,
            6,
        ));
    }
    write(
        dir,
        "convergence",
        "best certified speed against evaluations, each start",
        &chart,
    )
}

/// `slice_<key>` for each varied key: the speed along the key through the best gait, the
/// points that are not certified at 0, the best gait marked.
pub fn slice_figures(dir: &Path, result: &Optimized) -> Result<Vec<Figure>> {
    let Some(best) = &result.report.best else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for k in &best.keys {
        let slice: Vec<&SlicePoint> = result.slices.iter().filter(|p| p.key == k.key).collect();
        out.push(slice_figure(dir, k.key, &slice, (k.value, best.speed_kmh))?);
    }
    Ok(out)
}

fn slice_figure(dir: &Path, key: Key, slice: &[&SlicePoint], best: (f64, f64)) -> Result<Figure> {
    let speed = |p: &SlicePoint| p.point.certified_speed().unwrap_or(f64::NAN);
    let line: Vec<(f64, f64)> = slice.iter().map(|p| (p.value, speed(p))).collect();
    let unit = match key.unit() {
        "" => String::new(),
        u => format!(" ({u})"),
    };
    let mut chart = Chart::new(
        &format!("speed along {key} through the best gait"),
        &format!("{key}{unit}"),
        "speed (km/h)",
    )
    .with(Series::new("certified", line.clone(), Style::Line, 0))
    .with(Series::new("", line, Style::Points, 0));
    let bad: Vec<(f64, f64)> = slice
        .iter()
        .filter(|p| p.point.certified_speed().is_none())
        .map(|p| (p.value, 0.0))
        .collect();
    if !bad.is_empty() {
        chart = chart.with(Series::new(
            "not certified (plotted at 0)",
            bad,
            Style::Points,
            1,
        ));
    }
    chart = chart.with(Series::new("best gait", vec![best], Style::Points, 2));
    write(
        dir,
        &format!("slice_{key}"),
        &format!("speed along {key} through the best gait"),
        &chart,
    )
}
