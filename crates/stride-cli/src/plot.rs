//! A small line-chart toolkit over `plotters`: every figure of the tool is a [`Chart`] of
//! [`Series`], written as SVG and PNG. The bundled DejaVu Sans font is registered once, so no
//! system font library is needed.

use std::path::{Path, PathBuf};
use std::sync::Once;

use anyhow::{anyhow, Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::output::temp_sibling;

static FONT: Once = Once::new();
const FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn register_font() {
    FONT.call_once(|| {
        // The bytes are bundled and known to be a valid TrueType font; a failure here would
        // only make text invisible, never wrong numbers.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT_BYTES);
    });
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A solid polyline.
    Line,
    /// A dashed polyline (limits, reference values).
    Dashed,
    /// Markers only (critical points, switch points).
    Points,
    /// A thick solid polyline (the solution).
    Bold,
}

/// One named curve of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text; an empty label keeps the series out of the legend.
    pub label: String,
    /// `(x, y)` points in drawing order; a NaN `y` breaks the polyline.
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub style: Style,
    /// Index into the palette.
    pub color: usize,
}

impl Series {
    /// A series from parts.
    pub fn new(label: &str, points: Vec<(f64, f64)>, style: Style, color: usize) -> Series {
        Series {
            label: label.to_string(),
            points,
            style,
            color,
        }
    }
}

/// A 2-D chart with labelled axes.
#[derive(Debug, Clone)]
pub struct Chart {
    /// Title above the plot.
    pub title: String,
    /// x-axis label, with units.
    pub x_label: String,
    /// y-axis label, with units.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Fixed x range, or `None` to fit the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range, or `None` to fit the data (with a margin).
    pub y_range: Option<(f64, f64)>,
    /// Keep one unit of x as long as one unit of y (stick diagrams).
    pub equal_aspect: bool,
    /// Text labels at data coordinates `(x, y)`, drawn in the palette colour given.
    pub annotations: Vec<(f64, f64, String, usize)>,
}

impl Chart {
    /// An empty chart with a title and axis labels.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Chart {
        Chart {
            title: title.to_string(),
            x_label: x_label.to_string(),
            y_label: y_label.to_string(),
            series: Vec::new(),
            x_range: None,
            y_range: None,
            equal_aspect: false,
            annotations: Vec::new(),
        }
    }

    /// Add a series.
    pub fn with(mut self, s: Series) -> Chart {
        self.series.push(s);
        self
    }
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(127, 127, 127),
    RGBColor(23, 190, 207),
];

fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn data_range(chart: &Chart) -> ((f64, f64), (f64, f64)) {
    let finite = || {
        chart
            .series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    };
    let fit = |vals: Vec<f64>| -> (f64, f64) {
        let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if !lo.is_finite() {
            return (0.0, 1.0);
        }
        let pad = if hi > lo {
            0.05 * (hi - lo)
        } else {
            0.5 * lo.abs().max(1.0)
        };
        (lo - pad, hi + pad)
    };
    let xr = chart
        .x_range
        .unwrap_or_else(|| fit(finite().map(|p| p.0).collect()));
    let yr = chart
        .y_range
        .unwrap_or_else(|| fit(finite().map(|p| p.1).collect()));
    (xr, yr)
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, chart: &Chart) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow!("{e:?}"))?;
    let ((x0, x1), (y0, y1)) = data_range(chart);
    let mut cc = ChartBuilder::on(&root)
        .caption(&chart.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| anyhow!("{e:?}"))?;
    cc.configure_mesh()
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| anyhow!("{e:?}"))?;
    for s in &chart.series {
        let c = color(s.color);
        let segments = split_at_nan(&s.points);
        let mut first = true;
        for seg in segments {
            let anno = match s.style {
                Style::Line => cc.draw_series(LineSeries::new(seg, c.stroke_width(2))),
                Style::Bold => cc.draw_series(LineSeries::new(seg, c.stroke_width(4))),
                Style::Dashed => {
                    cc.draw_series(DashedLineSeries::new(seg, 8, 5, c.stroke_width(2)))
                }
                Style::Points => {
                    cc.draw_series(seg.into_iter().map(|p| Circle::new(p, 5, c.filled())))
                }
            }
            .map_err(|e| anyhow!("{e:?}"))?;
            if first && !s.label.is_empty() {
                anno.label(s.label.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(3))
                });
            }
            first = false;
        }
    }
    for (x, y, text, c) in &chart.annotations {
        cc.draw_series(std::iter::once(Text::new(
            text.clone(),
            (*x, *y),
            ("sans-serif", 13).into_font().color(&color(*c)),
        )))
        .map_err(|e| anyhow!("{e:?}"))?;
    }
    if chart.series.iter().any(|s| !s.label.is_empty()) {
        cc.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| anyhow!("{e:?}"))?;
    }
    root.present().map_err(|e| anyhow!("{e:?}"))?;
    Ok(())
}

fn split_at_nan(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![Vec::new()];
    for &(x, y) in points {
        if x.is_finite() && y.is_finite() {
            if let Some(last) = out.last_mut() {
                last.push((x, y));
            }
        } else if out.last().is_some_and(|l| !l.is_empty()) {
            out.push(Vec::new());
        }
    }
    out.retain(|s| !s.is_empty());
    out
}

/// Pixel size of a chart: 900x560, or square-ish units for an equal-aspect chart.
fn size(chart: &Chart) -> (u32, u32) {
    if chart.equal_aspect {
        let ((x0, x1), (y0, y1)) = data_range(chart);
        let w = 1100.0;
        let h = (w - 80.0) * (y1 - y0) / (x1 - x0) + 100.0;
        (w as u32, h.clamp(200.0, 1400.0) as u32)
    } else {
        (900, 560)
    }
}

/// Write `stem.svg` and `stem.png` (written to temporary names that carry the process id,
/// then renamed). Returns the
/// two paths.
pub fn render(chart: &Chart, stem: &Path) -> Result<(PathBuf, PathBuf)> {
    register_font();
    let (w, h) = size(chart);
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    let tmp_svg = temp_sibling(&svg, None);
    let tmp_png = temp_sibling(&png, Some("png"));
    draw(SVGBackend::new(&tmp_svg, (w, h)).into_drawing_area(), chart)
        .with_context(|| format!("drawing {}", svg.display()))?;
    draw(
        BitMapBackend::new(&tmp_png, (w, h)).into_drawing_area(),
        chart,
    )
    .with_context(|| format!("drawing {}", png.display()))?;
    std::fs::rename(&tmp_svg, &svg).with_context(|| format!("writing {}", svg.display()))?;
    std::fs::rename(&tmp_png, &png).with_context(|| format!("writing {}", png.display()))?;
    Ok((svg, png))
}
