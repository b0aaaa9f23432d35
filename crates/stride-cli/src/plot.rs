//! A small line-chart toolkit over `plotters`: every figure of the tool is a [`Chart`] of
//! [`Series`], written as SVG and PNG. The bundled DejaVu Sans font is registered once, so no
//! system font library is needed. The legend stands to the right of the plot, so it never
//! hides a curve, with one entry per distinct label, drawn in the style of its series.

use std::path::{Path, PathBuf};
use std::sync::Once;

use anyhow::{anyhow, Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use stride_dynamics::Num;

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

/// How a series is drawn (and its legend glyph).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A solid polyline.
    Line,
    /// A dashed polyline (limits, reference values, branches over the solution).
    Dashed,
    /// A thick solid polyline (the solution).
    Bold,
    /// A wide pale polyline, drawn first so the curves over it stay visible (a total).
    Band,
    /// Filled circles (critical points, grid points).
    Points,
    /// Filled triangles (switch points, refined optima).
    Triangles,
    /// Crosses (points without a result).
    Crosses,
    /// Large hollow circles around a point (the best of a sweep).
    Rings,
}

/// Palette indices for [`Series::color`]: ten colours that differ in hue or lightness.
pub mod palette {
    /// Blue.
    pub const BLUE: usize = 0;
    /// Red.
    pub const RED: usize = 1;
    /// Green.
    pub const GREEN: usize = 2;
    /// Orange.
    pub const ORANGE: usize = 3;
    /// Purple.
    pub const PURPLE: usize = 4;
    /// Brown.
    pub const BROWN: usize = 5;
    /// Mid grey.
    pub const GREY: usize = 6;
    /// Cyan.
    pub const CYAN: usize = 7;
    /// Black.
    pub const BLACK: usize = 8;
    /// Pink.
    pub const PINK: usize = 9;
}

const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(127, 127, 127),
    RGBColor(23, 190, 207),
    RGBColor(0, 0, 0),
    RGBColor(227, 119, 194),
];

fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// One named curve of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text; an empty label keeps the series out of the legend, and series with the
    /// same label share the entry of the first. A series without points has no entry
    /// (nothing of it is drawn) unless it is a legend entry only ([`Series::key`]).
    pub label: String,
    /// `(x, y)` points in drawing order; a NaN `y` breaks the polyline.
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub style: Style,
    /// Index into the palette ([`palette`]).
    pub color: usize,
    /// A legend entry only, explaining marks drawn by unlabelled series.
    pub key_only: bool,
}

impl Series {
    /// A series from parts.
    pub fn new(label: &str, points: Vec<(f64, f64)>, style: Style, color: usize) -> Series {
        Series {
            label: label.to_string(),
            points,
            style,
            color,
            key_only: false,
        }
    }

    /// A legend entry without points: what marks of `style` mean (drawn by other,
    /// unlabelled series in their own colours).
    pub fn key(label: &str, style: Style, color: usize) -> Series {
        Series {
            key_only: true,
            ..Series::new(label, Vec::new(), style, color)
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
    /// The curves, drawn in this order (a later one over an earlier one).
    pub series: Vec<Series>,
    /// Fixed x range, or `None` to fit the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range, or `None` to fit the data (with a margin).
    pub y_range: Option<(f64, f64)>,
    /// Keep one unit of x as long as one unit of y (stick diagrams).
    pub equal_aspect: bool,
    /// Named rows `(y, name)` labelling the y axis in place of numbers (empty: numbers).
    pub rows: Vec<(f64, String)>,
    /// No number is written on the y axis below this value (a band of markers beneath).
    pub y_floor: Option<f64>,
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
            rows: Vec::new(),
            y_floor: None,
        }
    }

    /// Add a series.
    pub fn with(mut self, s: Series) -> Chart {
        self.series.push(s);
        self
    }

    /// The legend: the first series of each distinct non-empty label that draws something
    /// or is a key, in drawing order.
    pub fn legend(&self) -> Vec<&Series> {
        let mut out: Vec<&Series> = Vec::new();
        let drawn =
            |s: &Series| s.key_only || s.points.iter().any(|(x, y)| x.is_finite() && y.is_finite());
        for s in self.series.iter().filter(|s| drawn(s)) {
            if !s.label.is_empty() && !out.iter().any(|e| e.label == s.label) {
                out.push(s);
            }
        }
        out
    }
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

/// A tick label: the value to 12 significant digits, shortest form, a value within 1e-9 of
/// the axis span of zero written `0` (never `-0.0` or `1e-17`).
fn tick(v: f64, span: f64) -> String {
    let v = if v.abs() <= 1e-9 * span.abs() {
        0.0
    } else {
        stride_dynamics::error::significant(v, 12)
    };
    Num(v + 0.0).to_string()
}

const LABEL_FONT: u32 = 14;
const LEGEND_ROW: i32 = 22;
const GLYPH_W: i32 = 30;
const TITLE_H: i32 = 34;

/// Width in pixels of `text` in the label font (an estimate if the font cannot lay it out).
fn text_width(text: &str) -> i32 {
    ("sans-serif", LABEL_FONT)
        .into_font()
        .box_size(text)
        .map_or(8 * text.len() as i32, |(w, _)| w as i32)
}

/// Width of the legend strip (0 without a legend).
fn legend_width(chart: &Chart) -> i32 {
    let widest = chart.legend().iter().map(|s| text_width(&s.label)).max();
    widest.map_or(0, |w| w + GLYPH_W + 48)
}

/// Width of the area left of the plot: the numbers or the row names, and the axis label.
fn y_area_width(chart: &Chart) -> i32 {
    let rows = chart.rows.iter().map(|(_, t)| text_width(t)).max();
    rows.map_or(64, |w| {
        w + 20 + if chart.y_label.is_empty() { 0 } else { 28 }
    })
}

type Area<DB> = DrawingArea<DB, Shift>;

fn err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("{e:?}")
}

fn draw<DB: DrawingBackend>(root: Area<DB>, chart: &Chart) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let body = root.titled(&chart.title, ("sans-serif", 22)).map_err(err)?;
    let (w, _) = body.dim_in_pixel();
    let (plot, legend) = body.split_horizontally(w as i32 - legend_width(chart));
    let ((x0, x1), (y0, y1)) = data_range(chart);
    let mut cc = ChartBuilder::on(&plot)
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(y_area_width(chart))
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let floor = chart.y_floor.unwrap_or(f64::NEG_INFINITY);
    let fx = |v: &f64| tick(*v, x1 - x0);
    let fy = |v: &f64| {
        if *v < floor - 1e-9 * (y1 - y0) {
            String::new()
        } else {
            tick(*v, y1 - y0)
        }
    };
    let mut mesh = cc.configure_mesh();
    mesh.x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(("sans-serif", LABEL_FONT))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235));
    if !chart.rows.is_empty() {
        mesh.y_labels(0);
    }
    mesh.draw().map_err(err)?;
    for (y, name) in &chart.rows {
        cc.draw_series(LineSeries::new(
            [(x0, *y), (x1, *y)],
            RGBColor(215, 215, 215),
        ))
        .map_err(err)?;
        let (px, py) = cc.backend_coord(&(x0, *y));
        let style = ("sans-serif", LABEL_FONT)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Right, VPos::Center));
        root.draw_text(name, &style, (px - 8, py)).map_err(err)?;
    }
    for s in &chart.series {
        draw_series(&mut cc, s)?;
    }
    draw_legend(&legend, chart)?;
    root.present().map_err(err)?;
    Ok(())
}

type Cartesian<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

fn draw_series<DB: DrawingBackend>(cc: &mut Cartesian<'_, DB>, s: &Series) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let c = color(s.color);
    for seg in split_at_nan(&s.points) {
        match s.style {
            Style::Line => cc.draw_series(LineSeries::new(seg, c.stroke_width(2))),
            Style::Bold => cc.draw_series(LineSeries::new(seg, c.stroke_width(4))),
            Style::Band => cc.draw_series(LineSeries::new(seg, c.mix(0.35).stroke_width(9))),
            Style::Dashed => cc.draw_series(DashedLineSeries::new(seg, 8, 5, c.stroke_width(2))),
            Style::Points => cc.draw_series(seg.into_iter().map(|p| Circle::new(p, 5, c.filled()))),
            Style::Triangles => cc.draw_series(
                seg.into_iter()
                    .map(|p| TriangleMarker::new(p, 7, c.filled())),
            ),
            Style::Crosses => {
                cc.draw_series(seg.into_iter().map(|p| Cross::new(p, 6, c.stroke_width(2))))
            }
            Style::Rings => cc.draw_series(
                seg.into_iter()
                    .map(|p| Circle::new(p, 10, c.stroke_width(2))),
            ),
        }
        .map_err(err)?;
    }
    Ok(())
}

/// The legend entries in a column, each its series' glyph and label.
fn draw_legend<DB: DrawingBackend>(area: &Area<DB>, chart: &Chart) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let font = ("sans-serif", LABEL_FONT)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (i, s) in chart.legend().into_iter().enumerate() {
        let y = 24 + i as i32 * LEGEND_ROW;
        glyph(area, s.style, color(s.color), (6, y))?;
        area.draw_text(&s.label, &font, (6 + GLYPH_W + 8, y))
            .map_err(err)?;
    }
    Ok(())
}

/// The legend glyph of `style` from `(x, y)` to `(x + GLYPH_W, y)`.
fn glyph<DB: DrawingBackend>(
    area: &Area<DB>,
    style: Style,
    c: RGBColor,
    (x, y): (i32, i32),
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let line = |width: u32| PathElement::new(vec![(x, y), (x + GLYPH_W, y)], c.stroke_width(width));
    let mid = (x + GLYPH_W / 2, y);
    match style {
        Style::Line => area.draw(&line(2)),
        Style::Bold => area.draw(&line(4)),
        Style::Band => area.draw(&Rectangle::new(
            [(x, y - 4), (x + GLYPH_W, y + 4)],
            c.mix(0.35).filled(),
        )),
        Style::Dashed => (0..3).try_for_each(|k| {
            let x = x + 12 * k;
            area.draw(&PathElement::new(
                vec![(x, y), (x + 7, y)],
                c.stroke_width(2),
            ))
        }),
        Style::Points => area.draw(&Circle::new(mid, 5, c.filled())),
        Style::Triangles => area.draw(&TriangleMarker::new(mid, 7, c.filled())),
        Style::Crosses => area.draw(&Cross::new(mid, 6, c.stroke_width(2))),
        Style::Rings => area.draw(&Circle::new(mid, 9, c.stroke_width(2))),
    }
    .map_err(err)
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

/// Pixel size of a chart: a 900x560 plot, or one as high as its units need for an
/// equal-aspect chart, with the legend strip beside it, high enough for every entry.
fn size(chart: &Chart) -> (u32, u32) {
    let legend = legend_width(chart);
    let entries = chart.legend().len() as i32;
    let (w, h) = if chart.equal_aspect {
        let ((x0, x1), (y0, y1)) = data_range(chart);
        let w = 1100.0;
        let h = (w - 100.0) * (y1 - y0) / (x1 - x0) + 100.0 + f64::from(TITLE_H);
        (w as i32, h.clamp(200.0, 1400.0) as i32)
    } else {
        (900, 560)
    };
    let h = h.max(TITLE_H + 40 + entries * LEGEND_ROW);
    ((w + legend) as u32, h as u32)
}

/// Write `stem.svg` and `stem.png` (written to temporary names that carry the process id,
/// then renamed). Returns the two paths.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_short_and_never_negative_zero() {
        assert_eq!(tick(-1e-17, 0.4), "0");
        assert_eq!(tick(-0.0, 1.0), "0");
        assert_eq!(tick(0.15000000000000002, 0.5), "0.15");
        assert_eq!(tick(-0.05, 0.5), "-0.05");
        assert_eq!(tick(80.0, 160.0), "80");
    }

    #[test]
    fn the_legend_has_one_entry_per_label_drawn_in_order() {
        let chart = Chart::new("t", "x", "y")
            .with(Series::new("a", vec![(0.0, 0.0)], Style::Line, 0))
            .with(Series::new("", vec![(0.0, 1.0)], Style::Line, 1))
            .with(Series::key("b", Style::Crosses, 2))
            .with(Series::new("c", vec![], Style::Line, 4))
            .with(Series::new("d", vec![(f64::NAN, 1.0)], Style::Line, 5))
            .with(Series::new("a", vec![(1.0, 0.0)], Style::Dashed, 3));
        let labels: Vec<&str> = chart.legend().iter().map(|s| s.label.as_str()).collect();
        assert_eq!(labels, ["a", "b"]);
    }
}
