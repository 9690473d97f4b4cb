//! Plots as PNG and SVG: the multi-panel time history of a drop and the load–closure
//! (energy-absorption) curve. The font is embedded (DejaVu Sans), so no system fonts are
//! needed.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::OutputError;

/// A plotters drawing error, whatever the backend.
type DrawError = Box<dyn std::error::Error + Send + Sync>;

fn draw<E: std::error::Error + Send + Sync + 'static>(e: E) -> DrawError {
    Box::new(e)
}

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
    // A signal flat to a part in 10⁴ of its size (a rig's held load, say) is drawn flat in
    // a ±0.5 % band, not stretched over its rounding noise.
    let size = hi.abs().max(lo.abs());
    if hi - lo < 1e-4 * (1.0 + size) {
        let (mid, half) = (0.5 * (lo + hi), 5e-3 * size.max(200.0));
        return (mid - half, mid + half);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Each series' colour index: a label drawn in an earlier panel keeps its colour (the same
/// leg is the same colour in every panel of a figure), and a new one takes the first colour
/// not yet used in its panel (past the palette, the series' position cycles through it).
fn series_colours(panels: &[Panel]) -> Vec<Vec<usize>> {
    let mut known: Vec<(&str, usize)> = Vec::new();
    panels
        .iter()
        .map(|panel| {
            let mut colours: Vec<Option<usize>> = panel
                .series
                .iter()
                .map(|(label, ..)| known.iter().find(|(l, _)| !label.is_empty() && l == label).map(|&(_, c)| c))
                .collect();
            for i in 0..colours.len() {
                if colours[i].is_none() {
                    let free = (0..COLOURS.len()).find(|c| !colours.contains(&Some(*c))).unwrap_or(i % COLOURS.len());
                    colours[i] = Some(free);
                    let label = panel.series[i].0.as_str();
                    if !label.is_empty() {
                        known.push((label, free));
                    }
                }
            }
            colours.into_iter().map(|c| c.unwrap_or(0)).collect()
        })
        .collect()
}

fn draw_panels<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    panels: &[Panel],
    shade: &Shade,
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(draw)?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(draw)?;
    let areas = root.split_evenly((panels.len(), 1));
    let colours = series_colours(panels);
    for (k, (panel, area)) in panels.iter().zip(areas).enumerate() {
        let (x0, x1) = bounds(panel.series.iter().flat_map(|s| s.1.iter()));
        let (y0, y1) = bounds(panel.series.iter().flat_map(|s| s.2.iter()));
        let mut chart = ChartBuilder::on(&area)
            .margin(6)
            .x_label_area_size(if k + 1 == panels.len() { 36 } else { 18 })
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(draw)?;
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(panel.y_label.as_str()).label_style(("sans-serif", 12)).light_line_style(RGBColor(235, 235, 235));
        if k + 1 == panels.len() {
            mesh.x_desc(x_label);
        }
        mesh.draw().map_err(draw)?;
        for (n, &(a, b)) in shade.intervals.iter().enumerate() {
            let fill = RGBColor(120, 170, 230).mix(0.25).filled();
            let r = chart.draw_series(std::iter::once(Rectangle::new([(a, y0), (b, y1)], fill))).map_err(draw)?;
            if n == 0 && k == 0 && !shade.label.is_empty() {
                r.label(shade.label.as_str())
                    .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 16, y + 5)], RGBColor(120, 170, 230).mix(0.4).filled()));
            }
        }
        for (i, (label, xs, ys)) in panel.series.iter().enumerate() {
            let colour = COLOURS[colours[k][i]];
            let s = chart
                .draw_series(LineSeries::new(xs.iter().zip(ys.iter()).map(|(&x, &y)| (x, y)), colour.stroke_width(2)))
                .map_err(draw)?;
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
                .map_err(draw)?;
        }
    }
    root.present().map_err(draw)
}

/// Draws the panels to `stem.png` and `stem.svg`.
pub fn panels(stem: &Path, title: &str, x_label: &str, panels: &[Panel], size: (u32, u32)) -> Result<(), OutputError> {
    shaded_panels(stem, title, x_label, panels, size, &Shade::default())
}

/// Stretches of the x axis shaded in every panel, with a legend label.
#[derive(Debug, Clone, Default)]
pub struct Shade {
    pub intervals: Vec<(f64, f64)>,
    pub label: String,
}

/// As [`panels`], with stretches of the x axis shaded.
pub fn shaded_panels(
    stem: &Path,
    title: &str,
    x_label: &str,
    panels: &[Panel],
    size: (u32, u32),
    shade: &Shade,
) -> Result<(), OutputError> {
    register_font();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    draw_panels(BitMapBackend::new(&png, size).into_drawing_area(), title, x_label, panels, shade)
        .map_err(|e| OutputError::write(&png, e))?;
    draw_panels(SVGBackend::new(&svg, size).into_drawing_area(), title, x_label, panels, shade).map_err(|e| OutputError::write(&svg, e))?;
    Ok(())
}

/// An element of a side-view sketch, in metres: x forward, height up.
pub enum Shape {
    Line { label: String, points: Vec<(f64, f64)>, colour: usize, dashed: bool },
    Circle { centre: (f64, f64), radius: f64, colour: usize },
    Marker { label: String, at: (f64, f64), colour: usize },
}

fn draw_side_view<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    shapes: &[Shape],
    size: (u32, u32),
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(draw)?;
    let root = root.titled(title, ("sans-serif", 20)).map_err(draw)?;
    let pts: Vec<(f64, f64)> = shapes
        .iter()
        .flat_map(|s| match s {
            Shape::Line { points, .. } => points.clone(),
            Shape::Circle { centre: (x, y), radius: r, .. } => vec![(x - r, y - r), (x + r, y + r)],
            Shape::Marker { at, .. } => vec![*at],
        })
        .collect();
    let (mut x0, mut x1) = bounds(pts.iter().map(|p| &p.0));
    let (mut y0, mut y1) = bounds(pts.iter().map(|p| &p.1));
    // Equal scales: widen the short range to the plotting area's aspect.
    let (w, h) = ((size.0 as f64 - 90.0).max(1.0), (size.1 as f64 - 90.0).max(1.0));
    let (sx, sy) = (x1 - x0, y1 - y0);
    if sx / w > sy / h {
        let extra = (sx * h / w - sy) / 2.0;
        (y0, y1) = (y0 - extra, y1 + extra);
    } else {
        let extra = (sy * w / h - sx) / 2.0;
        (x0, x1) = (x0 - extra, x1 + extra);
    }
    let mut chart =
        ChartBuilder::on(&root).margin(10).x_label_area_size(36).y_label_area_size(50).build_cartesian_2d(x0..x1, y0..y1).map_err(draw)?;
    chart
        .configure_mesh()
        .x_desc("x forward (m)")
        .y_desc("height (m)")
        .label_style(("sans-serif", 12))
        .light_line_style(RGBColor(240, 240, 240))
        .draw()
        .map_err(draw)?;
    for s in shapes {
        match s {
            Shape::Line { label, points, colour, dashed } => {
                let c = if *colour == usize::MAX { RGBColor(90, 90, 90) } else { COLOURS[colour % COLOURS.len()] };
                let style = c.stroke_width(if *dashed { 1 } else { 3 });
                if *dashed {
                    // A dashed line as short segments.
                    for w in points.windows(2) {
                        let ((ax, ay), (bx, by)) = (w[0], w[1]);
                        let n = 40;
                        for k in (0..n).step_by(2) {
                            let (t0, t1) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
                            chart
                                .draw_series(LineSeries::new(
                                    [(ax + (bx - ax) * t0, ay + (by - ay) * t0), (ax + (bx - ax) * t1, ay + (by - ay) * t1)],
                                    style,
                                ))
                                .map_err(draw)?;
                        }
                    }
                } else {
                    chart.draw_series(LineSeries::new(points.iter().copied(), style)).map_err(draw)?;
                }
                if !label.is_empty() {
                    if let Some(&(x, y)) = points.last() {
                        chart
                            .draw_series(std::iter::once(Text::new(label.clone(), (x, y), ("sans-serif", 12).into_font().color(&c))))
                            .map_err(draw)?;
                    }
                }
            }
            Shape::Circle { centre, radius, colour } => {
                let c = COLOURS[colour % COLOURS.len()];
                let ring: Vec<(f64, f64)> = (0..=48)
                    .map(|k| k as f64 * std::f64::consts::TAU / 48.0)
                    .map(|a| (centre.0 + radius * a.cos(), centre.1 + radius * a.sin()))
                    .collect();
                chart.draw_series(LineSeries::new(ring, c.stroke_width(2))).map_err(draw)?;
            }
            Shape::Marker { label, at, colour } => {
                let c = if *colour == usize::MAX { BLACK } else { COLOURS[colour % COLOURS.len()] };
                chart.draw_series(std::iter::once(Cross::new(*at, 6, c.stroke_width(2)))).map_err(draw)?;
                chart
                    .draw_series(std::iter::once(Text::new(label.clone(), (at.0, at.1), ("sans-serif", 13).into_font().color(&c))))
                    .map_err(draw)?;
            }
        }
    }
    root.present().map_err(draw)
}

/// Draws a side-view sketch to `stem.png` and `stem.svg`, with equal scales on both axes.
pub fn side_view(stem: &Path, title: &str, shapes: &[Shape], size: (u32, u32)) -> Result<(), OutputError> {
    register_font();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    draw_side_view(BitMapBackend::new(&png, size).into_drawing_area(), title, shapes, size).map_err(|e| OutputError::write(&png, e))?;
    draw_side_view(SVGBackend::new(&svg, size).into_drawing_area(), title, shapes, size).map_err(|e| OutputError::write(&svg, e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn panel<'a>(labels: &[&str], x: &'a [f64]) -> Panel<'a> {
        Panel { y_label: String::new(), series: labels.iter().map(|l| (l.to_string(), x, vec![0.0])).collect() }
    }

    /// A leg drawn in several panels keeps one colour: the 3-DOF straight roll draws the
    /// nose and both mains in its load and stroke panels and only the mains in the bogie
    /// pitch panel, where the right main used to take the nose's colour (the second).
    #[test]
    fn a_label_keeps_its_colour_across_the_panels() {
        let x = [0.0];
        let legs = ["left_main", "nose", "right_main"];
        let c = series_colours(&[panel(&legs, &x), panel(&legs, &x), panel(&["left_main", "right_main"], &x)]);
        assert_eq!(c, vec![vec![0, 1, 2], vec![0, 1, 2], vec![0, 2]]);
        // New labels fill the colours their panel leaves free; past the palette they cycle.
        let c = series_colours(&[panel(&["a", "b"], &x), panel(&["c", "b", "d", "e", "f"], &x), panel(&["", ""], &x)]);
        assert_eq!(c, vec![vec![0, 1], vec![0, 1, 2, 3, 0], vec![0, 1]]);
    }
}
