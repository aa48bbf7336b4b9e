//! The report's charts as inline SVG (plotters' SVG backend): histograms, points with intervals,
//! a scatter with its fitted line, the lineage tree on a time axis, and a reliability map.

use std::ops::Range;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::Error;

/// Morphogen colours of the whole project (g1 red, g2 blue, none grey).
pub const G1: RGBColor = RGBColor(0xd7, 0x30, 0x1f);
pub const G2: RGBColor = RGBColor(0x2b, 0x5c, 0xd7);
pub const NONE: RGBColor = RGBColor(0x88, 0x88, 0x88);
const INK: RGBColor = RGBColor(0x33, 0x33, 0x33);
const SIZE: (u32, u32) = (640, 360);
/// Tick labels and axis descriptions, in pixels of the SVG.
const LABELS: (&str, u32) = ("sans-serif", 14);
const DESCRIPTIONS: (&str, u32) = ("sans-serif", 15);

/// A tick value as short as it reads: 200, 0.5 (no "200.0", no float noise).
fn tick(v: &f64) -> String {
    let rounded = (v * 1e9).round() / 1e9;
    format!("{rounded}")
}

fn failed(e: impl std::fmt::Display) -> Error {
    Error::Internal { what: "report: drawing a chart".into(), source: e.to_string().into() }
}

/// Draws with `draw` on a white SVG canvas of `size` and returns the SVG text.
fn svg(
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> Result<(), Error>,
) -> Result<String, Error> {
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        root.fill(&WHITE).map_err(failed)?;
        draw(&root)?;
        root.present().map_err(failed)?;
    }
    Ok(text)
}

/// A chart on `root` with its title and axes over the ranges (x, y), `y_area` pixels left of it
/// for the y labels.
fn chart<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, Shift>,
    title: &str,
    (x, y): (Range<f64>, Range<f64>),
    y_area: u32,
) -> Result<Chart<'a, 'b>, Error> {
    ChartBuilder::on(root)
        .caption(title, ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(y_area)
        .build_cartesian_2d(x, y)
        .map_err(failed)
}

/// A chart of two numeric axes drawn into an SVG.
type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The mesh of two numeric axes: labelled ticks (about `x_labels` across) and descriptions.
fn number_axes(chart: &mut Chart, axes: &Axes, x_labels: usize) -> Result<(), Error> {
    chart
        .configure_mesh()
        .label_style(LABELS)
        .axis_desc_style(DESCRIPTIONS)
        .x_labels(x_labels)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .x_desc(axes.x)
        .y_desc(axes.y)
        .draw()
        .map_err(failed)
}

/// A range around `values` with a margin, never empty.
fn span(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 * lo.abs().max(1.0) };
    (lo - pad, hi + pad)
}

/// Axis labels: what the axes show and in which unit.
pub struct Axes<'a> {
    pub title: &'a str,
    pub x: &'a str,
    pub y: &'a str,
}

/// A histogram of `values` in `bins` equal bins.
pub fn histogram(values: &[f64], bins: usize, axes: Axes) -> Result<String, Error> {
    let (lo, hi) = span(values.iter().copied());
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0u32; bins];
    for v in values.iter().filter(|v| v.is_finite()) {
        counts[(((v - lo) / width) as usize).min(bins - 1)] += 1;
    }
    let top = f64::from(counts.iter().copied().max().unwrap_or(0).max(1)) * 1.1;
    svg(SIZE, |root| {
        let mut chart = chart(root, axes.title, (lo..hi, 0.0..top), 50)?;
        number_axes(&mut chart, &axes, 10)?;
        let bars = counts.iter().enumerate().map(|(k, &n)| {
            let x0 = lo + k as f64 * width;
            Rectangle::new([(x0, 0.0), (x0 + width, f64::from(n))], INK.mix(0.7).filled())
        });
        chart.draw_series(bars).map_err(failed)?;
        Ok(())
    })
}

/// One estimate with its interval at `x`.
pub struct Estimate {
    pub x: f64,
    pub estimate: f64,
    pub lo: f64,
    pub hi: f64,
}

/// Estimates with their intervals as points with error bars, joined by a line.
pub fn estimates(points: &[Estimate], y_range: (f64, f64), axes: Axes) -> Result<String, Error> {
    let (x0, x1) = span(points.iter().map(|p| p.x));
    svg(SIZE, |root| {
        let mut chart = chart(root, axes.title, (x0..x1, y_range.0..y_range.1), 50)?;
        // About one label per point: whole generations, or a sweep's values.
        let labels = points.len().clamp(2, 12);
        number_axes(&mut chart, &axes, labels)?;
        let line = points.iter().map(|p| (p.x, p.estimate));
        chart.draw_series(LineSeries::new(line, INK.mix(0.5))).map_err(failed)?;
        let bars = points
            .iter()
            .map(|p| ErrorBar::new_vertical(p.x, p.lo, p.estimate, p.hi, G2.filled(), 8));
        chart.draw_series(bars).map_err(failed)?;
        Ok(())
    })
}

/// Points (x, y) with the line of slope `slope` through their means.
pub fn scatter(points: &[(f64, f64)], slope: Option<f64>, axes: Axes) -> Result<String, Error> {
    let (x0, x1) = span(points.iter().map(|p| p.0));
    let (y0, y1) = span(points.iter().map(|p| p.1));
    svg(SIZE, |root| {
        let mut chart = chart(root, axes.title, (x0..x1, y0..y1), 50)?;
        number_axes(&mut chart, &axes, 10)?;
        let dots = points.iter().map(|&p| Circle::new(p, 2, INK.mix(0.6).filled()));
        chart.draw_series(dots).map_err(failed)?;
        if let (Some(b), false) = (slope, points.is_empty()) {
            let n = points.len() as f64;
            let (mx, my) = points.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
            let line = [x0, x1].map(|x| (x, my + b * (x - mx)));
            chart.draw_series(LineSeries::new(line, G1.stroke_width(2))).map_err(failed)?;
        }
        Ok(())
    })
}

/// One cell of the lineage drawing: its life on the time axis, its row, its colour and, when it
/// divided, the rows of its daughters.
pub struct Branch {
    pub birth_s: f64,
    pub end_s: f64,
    pub row: f64,
    pub colour: RGBColor,
    pub daughters: Vec<f64>,
}

/// The lineage tree on a time axis: each cell a bar from birth to end at its row, coloured by its
/// dominant morphogen at birth, with a link to its daughters at its division.
pub fn lineage(branches: &[Branch], rows: f64, axes: Axes) -> Result<String, Error> {
    let (t0, t1) = span(branches.iter().flat_map(|b| [b.birth_s, b.end_s]));
    let height = (SIZE.1).max((rows * 6.0) as u32).min(1400);
    svg((SIZE.0 + 200, height), |root| {
        let mut chart = chart(root, axes.title, (t0..t1, -1.0..rows), 50)?;
        chart
            .configure_mesh()
            .label_style(LABELS)
            .axis_desc_style(DESCRIPTIONS)
            .disable_y_mesh()
            .y_labels(0)
            .x_label_formatter(&tick)
            .x_desc(axes.x)
            .y_desc(axes.y)
            .draw()
            .map_err(failed)?;
        for b in branches {
            let links = b.daughters.iter().map(|&d| [(b.end_s, b.row), (b.end_s, d)]);
            for link in links {
                chart.draw_series(LineSeries::new(link, NONE.stroke_width(1))).map_err(failed)?;
            }
            let bar = [(b.birth_s, b.row), (b.end_s, b.row)];
            chart.draw_series(LineSeries::new(bar, b.colour.stroke_width(3))).map_err(failed)?;
        }
        Ok(())
    })
}

/// A map of values in [0, 1] over a grid of labelled columns and rows, each cell printed.
pub fn map(
    columns: &[String],
    rows: &[String],
    cells: &[(usize, usize, f64, String)],
    axes: Axes,
) -> Result<String, Error> {
    let (nx, ny) = (columns.len().max(1), rows.len().max(1));
    svg(SIZE, |root| {
        let mut chart = chart(root, axes.title, (0.0..nx as f64, 0.0..ny as f64), 70)?;
        let label = |names: &[String], v: &f64| {
            let k = v.floor() as usize;
            if (v - k as f64 - 0.5).abs() < 1e-9 {
                names.get(k).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .label_style(LABELS)
            .axis_desc_style(DESCRIPTIONS)
            .disable_mesh()
            .x_labels(2 * nx + 1)
            .y_labels(2 * ny + 1)
            .x_label_formatter(&|v| label(columns, v))
            .y_label_formatter(&|v| label(rows, v))
            .x_desc(axes.x)
            .y_desc(axes.y)
            .draw()
            .map_err(failed)?;
        for (i, j, value, text) in cells {
            let (x, y) = (*i as f64, *j as f64);
            let shade = ViridisRGB::get_color(value.clamp(0.0, 1.0));
            let cell = Rectangle::new([(x, y), (x + 1.0, y + 1.0)], shade.filled());
            chart.draw_series([cell]).map_err(failed)?;
            let ink = if *value < 0.6 { WHITE } else { BLACK };
            let style = ("sans-serif", 13)
                .into_font()
                .color(&ink)
                .pos(Pos::new(HPos::Center, VPos::Center));
            chart
                .draw_series([Text::new(text.clone(), (x + 0.5, y + 0.5), style)])
                .map_err(failed)?;
        }
        Ok(())
    })
}
