//! Plots as PNG and SVG: the multi-panel time history of a drop and the load–closure
//! (energy-absorption) curve. The font is embedded (DejaVu Sans), so no system fonts are
//! needed.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::OutputError;

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// One panel: a y label and one or more (label, x, y) series.
pub struct Panel<'a> {
    pub y_label: String,
    pub series: Vec<(String, &'a [f64], Vec<f64>)>,
}

const COLOURS: [RGBColor; 4] = [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(148, 103, 189)];

fn bounds<'a>(it: impl Iterator<Item = &'a f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in it {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + hi.abs()) {
        return (lo - 1.0, hi + 1.0);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

fn draw_panels<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, title: &str, x_label: &str, panels: &[Panel]) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((panels.len(), 1));
    for (k, (panel, area)) in panels.iter().zip(areas).enumerate() {
        let (x0, x1) = bounds(panel.series.iter().flat_map(|s| s.1.iter()));
        let (y0, y1) = bounds(panel.series.iter().flat_map(|s| s.2.iter()));
        let mut chart = ChartBuilder::on(&area)
            .margin(6)
            .x_label_area_size(if k + 1 == panels.len() { 36 } else { 18 })
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(panel.y_label.as_str()).label_style(("sans-serif", 12)).light_line_style(RGBColor(235, 235, 235));
        if k + 1 == panels.len() {
            mesh.x_desc(x_label);
        }
        mesh.draw().map_err(|e| e.to_string())?;
        for (i, (label, xs, ys)) in panel.series.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            let s = chart
                .draw_series(LineSeries::new(xs.iter().zip(ys.iter()).map(|(&x, &y)| (x, y)), colour.stroke_width(2)))
                .map_err(|e| e.to_string())?;
            if !label.is_empty() {
                s.label(label.as_str()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2)));
            }
        }
        if panel.series.iter().any(|s| !s.0.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 12))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| e.to_string())?;
        }
    }
    root.present().map_err(|e| e.to_string())
}

/// Draws the panels to `stem.png` and `stem.svg`.
pub fn panels(stem: &Path, title: &str, x_label: &str, panels: &[Panel], size: (u32, u32)) -> Result<(), OutputError> {
    register_font();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    draw_panels(BitMapBackend::new(&png, size).into_drawing_area(), title, x_label, panels).map_err(|e| OutputError::write(&png, e))?;
    draw_panels(SVGBackend::new(&svg, size).into_drawing_area(), title, x_label, panels).map_err(|e| OutputError::write(&svg, e))?;
    Ok(())
}
