//! Inline SVG charts for the HTML report: histograms, sampled scatter plots, bars with
//! confidence intervals, and stacked line panels. Each chart is a string of SVG with its
//! styling in the page's style sheet (class names), so a chart costs few bytes: a scatter
//! plot's points are one `<path>` of zero-length round-capped strokes, and a line series is
//! thinned to the minimum and maximum of each pixel column, which keeps every peak.

use std::fmt::Write;

use super::html::esc;

/// Plot area margins in pixels: left, right, top, bottom.
const MARGIN: (f64, f64, f64, f64) = (58.0, 12.0, 22.0, 36.0);

/// A number as a short tick or table label.
pub fn num(v: f64) -> String {
    if !v.is_finite() {
        return if v.is_nan() {
            "–".into()
        } else if v > 0.0 {
            "∞".into()
        } else {
            "−∞".into()
        };
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e6).contains(&a) {
        let s = format!("{v:.3e}");
        // 4.500e5 → 4.5e5
        match s.split_once('e') {
            Some((m, e)) => {
                let m = if m.contains('.') { m.trim_end_matches('0').trim_end_matches('.') } else { m };
                format!("{m}e{e}")
            }
            None => s,
        }
    } else {
        // About six significant figures, at most four decimals.
        let decimals = (5 - a.max(1e-300).log10().floor() as i32).clamp(0, 4) as usize;
        let s = format!("{v:.decimals$}");
        let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
        if s == "-0" {
            "0".into()
        } else {
            s
        }
    }
}

/// Tick positions at 1, 2 or 5 × 10ⁿ covering [lo, hi], about `n` of them.
pub fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    // Of 1, 2 and 5 × 10ⁿ, the step whose tick count is nearest to n.
    let count = |s: f64| ((hi / s).floor() - (lo / s).ceil() + 1.0).max(0.0);
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .min_by(|a, b| (count(*a) - n as f64).abs().total_cmp(&(count(*b) - n as f64).abs()))
        .unwrap_or(mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    // k·m / 10^-e rather than k·(m·10^e): 3 × 0.2 is 0.6, not 0.6000000000000001.
    let e = raw.log10().floor() as i32;
    let m = (step / mag).round();
    let at = |k: i64| if e < 0 { k as f64 * m / 10f64.powi(-e) } else { k as f64 * m * 10f64.powi(e) };
    (first..=last).map(at).collect()
}

/// Finite range of values, padded by 4 %; a flat set gets a band around its value.
pub fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-12 * (1.0 + hi.abs().max(lo.abs())) {
        let half = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - half, hi + half);
    }
    let pad = 0.04 * (hi - lo);
    (lo - pad, hi + pad)
}

/// The mapping of data to pixels of one plot area.
#[derive(Debug, Clone, Copy)]
struct Frame {
    x: (f64, f64),
    y: (f64, f64),
    /// Plot area: left, top, width, height (pixels).
    left: f64,
    top: f64,
    w: f64,
    h: f64,
}

impl Frame {
    fn new(width: f64, height: f64, top: f64, x: (f64, f64), y: (f64, f64)) -> Self {
        Frame { x, y, left: MARGIN.0, top: top + MARGIN.2, w: width - MARGIN.0 - MARGIN.1, h: height - MARGIN.2 - MARGIN.3 }
    }
    fn px(&self, v: f64) -> f64 {
        self.left + (v - self.x.0) / (self.x.1 - self.x.0) * self.w
    }
    fn py(&self, v: f64) -> f64 {
        self.top + self.h - (v - self.y.0) / (self.y.1 - self.y.0) * self.h
    }
    /// Axes box, grid, tick labels and axis titles.
    fn axes(&self, s: &mut String, x_label: &str, y_label: &str, x_ticks: bool) {
        let (l, t, w, h) = (self.left, self.top, self.w, self.h);
        for v in ticks(self.y.0, self.y.1, 4) {
            let y = self.py(v);
            let _ = write!(
                s,
                r#"<path class="grid" d="M{l:.1} {y:.1}h{w:.1}"/><text class="tick" x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"#,
                l - 4.0,
                y + 3.5,
                num(v)
            );
        }
        if x_ticks {
            // As many ticks as the widest label leaves room for (about 6.5 px a character),
            // two to six.
            let chars = [self.x.0, self.x.1, 0.5 * (self.x.0 + self.x.1)].iter().map(|&v| num(v).chars().count()).max().unwrap_or(4) as f64;
            let n = ((w / (6.5 * chars + 16.0)) as usize).clamp(2, 6);
            for v in ticks(self.x.0, self.x.1, n) {
                let x = self.px(v);
                let _ = write!(
                    s,
                    r#"<path class="grid" d="M{x:.1} {t:.1}v{h:.1}"/><text class="tick" x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                    t + h + 13.0,
                    num(v)
                );
            }
        }
        let _ = write!(s, r#"<rect class="frame" x="{l:.1}" y="{t:.1}" width="{w:.1}" height="{h:.1}"/>"#);
        if !x_label.is_empty() {
            let _ = write!(
                s,
                r#"<text class="label" x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                l + w / 2.0,
                t + h + 29.0,
                esc(x_label)
            );
        }
        if !y_label.is_empty() {
            let _ = write!(s, r#"<text class="label" x="{:.1}" y="{:.1}">{}</text>"#, 4.0, t - 7.0, esc(y_label));
        }
    }
}

fn open(s: &mut String, width: f64, height: f64, title: &str) {
    let _ = write!(
        s,
        r#"<svg class="chart" xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" role="img"><title>{}</title>"#,
        esc(title)
    );
}

/// A histogram of `values` (non-finite ones left out) in `bins` equal bins, with vertical
/// marks at `marks` (value, label), e.g. the envelope's extremes.
pub fn histogram(title: &str, values: &[f64], bins: usize, x_label: &str, marks: &[(f64, &str)]) -> String {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let (w, h) = (300.0, 200.0);
    let mut s = String::new();
    open(&mut s, w, h, title);
    let (lo, hi) = range(finite.iter().copied());
    let mut counts = vec![0usize; bins.max(1)];
    for &v in &finite {
        let last = counts.len() as isize - 1;
        let k = (((v - lo) / (hi - lo)) * counts.len() as f64).floor() as isize;
        counts[k.clamp(0, last) as usize] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
    let f = Frame::new(w, h, 0.0, (lo, hi), (0.0, top * 1.05));
    f.axes(&mut s, x_label, "cases", true);
    let bw = f.w / counts.len() as f64;
    s.push_str(r#"<path class="bar" d=""#);
    for (k, &c) in counts.iter().enumerate().filter(|(_, &c)| c > 0) {
        let (x, y) = (f.left + k as f64 * bw, f.py(c as f64));
        let _ = write!(s, "M{x:.1} {:.1}V{y:.1}h{:.1}V{:.1}z", f.top + f.h, (bw - 0.6).max(0.4), f.top + f.h);
    }
    s.push_str(r#""/>"#);
    for &(v, label) in marks {
        if v.is_finite() {
            let x = f.px(v);
            let _ = write!(
                s,
                r#"<path class="mark" d="M{x:.1} {:.1}v{:.1}"><title>{}</title></path>"#,
                f.top,
                f.h,
                esc(&format!("{label} {}", num(v)))
            );
        }
    }
    let _ = write!(s, r#"<text class="note" x="{:.1}" y="14" text-anchor="end">{} cases</text></svg>"#, w - MARGIN.1, finite.len());
    s
}

/// The x positions of a scatter plot: numbers, or categories (file-valued parameters)
/// placed at 0, 1, 2, … with their names as ticks.
pub enum XAxis<'a> {
    Numbers(&'a [f64]),
    Categories { index: &'a [usize], names: &'a [String] },
}

/// A scatter plot of `y` against `x` over the rows `sample` (a thinned set of the cases),
/// with `marked` rows drawn on top as labelled points (the critical cases).
pub fn scatter(title: &str, x: XAxis, y: &[f64], sample: &[usize], marked: &[(usize, &str)], x_label: &str, y_label: &str) -> String {
    let (w, h) = (260.0, 190.0);
    let mut s = String::new();
    open(&mut s, w, h, title);
    let xv = |i: usize| match &x {
        XAxis::Numbers(v) => v[i],
        // A small deterministic jitter spreads a category's points.
        XAxis::Categories { index, .. } => {
            index[i] as f64 + 0.3 * ((((i as u64).wrapping_mul(2_654_435_761) % 1000) as f64 / 1000.0) - 0.5)
        }
    };
    let rows = || sample.iter().copied().chain(marked.iter().map(|m| m.0));
    let xr = match &x {
        XAxis::Numbers(_) => range(rows().map(xv)),
        XAxis::Categories { names, .. } => (-0.5, names.len() as f64 - 0.5),
    };
    let f = Frame::new(w, h, 0.0, xr, range(rows().map(|i| y[i])));
    f.axes(&mut s, "", y_label, matches!(x, XAxis::Numbers(_)));
    if let XAxis::Categories { names, .. } = &x {
        for (k, n) in names.iter().enumerate() {
            let _ = write!(
                s,
                r#"<text class="tick" x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                f.px(k as f64),
                f.top + f.h + 13.0,
                esc(n)
            );
        }
    }
    let _ = write!(
        s,
        r#"<text class="label" x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
        f.left + f.w / 2.0,
        f.top + f.h + 29.0,
        esc(x_label)
    );
    s.push_str(r#"<path class="dots" d=""#);
    for &i in sample {
        let (px, py) = (xv(i), y[i]);
        if px.is_finite() && py.is_finite() {
            let _ = write!(s, "M{:.1} {:.1}h0", f.px(px), f.py(py));
        }
    }
    s.push_str(r#""/>"#);
    for &(i, label) in marked {
        if xv(i).is_finite() && y[i].is_finite() {
            let _ = write!(
                s,
                r#"<circle class="critical" cx="{:.1}" cy="{:.1}" r="4"><title>{}</title></circle>"#,
                f.px(xv(i)),
                f.py(y[i]),
                esc(label)
            );
        }
    }
    s.push_str("</svg>");
    s
}

/// One group of bars: a value with its confidence interval.
pub struct Bar {
    pub value: f64,
    pub low: f64,
    pub high: f64,
}

/// Grouped bars with interval whiskers: one group per `labels` entry, one bar per series
/// (`series[k].0` its name, `series[k].1` one bar per label).
pub fn bars(title: &str, labels: &[String], series: &[(&str, Vec<Bar>)], y_label: &str) -> String {
    // Each group wide enough for its label at about 6.6 px a character.
    let group_w = labels.iter().map(|l| 6.6 * l.chars().count() as f64 + 14.0).fold(70.0, f64::max);
    let (w, h) = ((MARGIN.0 + MARGIN.1 + group_w * labels.len() as f64).max(360.0), 230.0);
    let mut s = String::new();
    open(&mut s, w, h, title);
    let all = series.iter().flat_map(|(_, b)| b.iter().flat_map(|b| [b.value, b.low, b.high]));
    let (lo, hi) = range(all.chain([0.0, 1.0]));
    let f = Frame::new(w, h - 14.0, 0.0, (0.0, labels.len() as f64), (lo.min(0.0), hi));
    f.axes(&mut s, "", y_label, false);
    let group = f.w / labels.len().max(1) as f64;
    let bw = group * 0.8 / series.len().max(1) as f64;
    for (k, l) in labels.iter().enumerate() {
        let _ = write!(
            s,
            r#"<text class="tick" x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            f.left + (k as f64 + 0.5) * group,
            f.top + f.h + 13.0,
            esc(l)
        );
    }
    for (j, (name, bars)) in series.iter().enumerate() {
        for (k, b) in bars.iter().enumerate() {
            let x = f.left + k as f64 * group + group * 0.1 + j as f64 * bw;
            let (y0, y1) = (f.py(0.0), f.py(b.value));
            let _ = write!(
                s,
                r#"<rect class="s{j}" x="{x:.1}" y="{:.1}" width="{:.1}" height="{:.1}"><title>{} {}: {} [{}, {}]</title></rect>"#,
                y0.min(y1),
                bw - 1.0,
                (y0 - y1).abs(),
                esc(name),
                esc(&labels[k]),
                num(b.value),
                num(b.low),
                num(b.high)
            );
            if b.low.is_finite() && b.high.is_finite() {
                let cx = x + bw / 2.0 - 0.5;
                let _ = write!(
                    s,
                    r#"<path class="whisker" d="M{cx:.1} {:.1}V{:.1}M{:.1} {:.1}h6M{:.1} {:.1}h6"/>"#,
                    f.py(b.low),
                    f.py(b.high),
                    cx - 3.0,
                    f.py(b.low),
                    cx - 3.0,
                    f.py(b.high)
                );
            }
        }
    }
    legend(&mut s, f.left + 8.0, h - 6.0, &series.iter().map(|s| s.0).collect::<Vec<_>>());
    s.push_str("</svg>");
    s
}

fn legend(s: &mut String, mut x: f64, y: f64, names: &[&str]) {
    for (j, n) in names.iter().enumerate() {
        let _ = write!(
            s,
            r#"<rect class="s{j}" x="{x:.1}" y="{:.1}" width="10" height="8"/><text class="tick" x="{:.1}" y="{y:.1}">{}</text>"#,
            y - 8.0,
            x + 14.0,
            esc(n)
        );
        x += 22.0 + 6.5 * n.chars().count() as f64;
    }
}

/// One line: its label and points.
pub struct Line<'a> {
    pub label: String,
    pub x: &'a [f64],
    pub y: Vec<f64>,
}

/// One panel of a stacked line chart.
pub struct LinePanel<'a> {
    pub y_label: String,
    pub lines: Vec<Line<'a>>,
}

/// Stacked panels sharing an x label, each series thinned to the extremes of each pixel
/// column (so a 20 000-point history costs a few hundred points and keeps its peaks).
pub fn line_panels(title: &str, x_label: &str, panels: &[LinePanel], width: f64) -> String {
    let ph = 140.0;
    let h = ph * panels.len() as f64 + 24.0;
    let mut s = String::new();
    open(&mut s, width, h, title);
    let _ = write!(s, r#"<text class="head" x="{:.1}" y="14">{}</text>"#, MARGIN.0, esc(title));
    for (k, p) in panels.iter().enumerate() {
        let last = k + 1 == panels.len();
        let xr = range(p.lines.iter().flat_map(|l| l.x.iter().copied()));
        let xr = (xr.0 + 0.04 / 1.08 * (xr.1 - xr.0), xr.1 - 0.04 / 1.08 * (xr.1 - xr.0));
        let yr = range(p.lines.iter().flat_map(|l| l.y.iter().copied()));
        let f = Frame::new(width, ph, 18.0 + ph * k as f64, xr, yr);
        f.axes(&mut s, if last { x_label } else { "" }, &p.y_label, true);
        let mut names = Vec::new();
        for (j, l) in p.lines.iter().enumerate() {
            let _ = write!(s, r#"<path class="l{}" d=""#, j % 4);
            let mut first = true;
            for (px, py) in thin(l.x, &l.y, &f) {
                let _ = write!(s, "{}{px:.1} {py:.1}", if first { "M" } else { "L" });
                first = false;
            }
            s.push_str(r#""/>"#);
            names.push(l.label.as_str());
        }
        if names.iter().any(|n| !n.is_empty()) {
            let mut x = f.left + f.w - 8.0 - names.iter().map(|n| 22.0 + 6.5 * n.chars().count() as f64).sum::<f64>();
            for (j, n) in names.iter().enumerate() {
                let _ = write!(
                    s,
                    r#"<path class="l{}" d="M{x:.1} {:.1}h12"/><text class="tick" x="{:.1}" y="{:.1}">{}</text>"#,
                    j % 4,
                    f.top + 10.0,
                    x + 15.0,
                    f.top + 13.5,
                    esc(n)
                );
                x += 22.0 + 6.5 * n.chars().count() as f64;
            }
        }
    }
    s.push_str("</svg>");
    s
}

/// Pixel points of a series: within each pixel column its lowest and highest points, in
/// the order they came (the extremes of a 20 000-point history survive at two points a
/// column).
fn thin(x: &[f64], y: &[f64], f: &Frame) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    // (column, lowest on screen = highest value, highest on screen)
    type Bucket = (i64, (f64, f64), (f64, f64));
    let mut bucket: Option<Bucket> = None;
    let flush = |out: &mut Vec<(f64, f64)>, (_, a, b): Bucket| {
        let (first, second) = if a.0 <= b.0 { (a, b) } else { (b, a) };
        out.push(first);
        if second != first {
            out.push(second);
        }
    };
    for (&xv, &yv) in x.iter().zip(y) {
        if !(xv.is_finite() && yv.is_finite()) {
            continue;
        }
        let p = (f.px(xv), f.py(yv));
        let col = p.0.floor() as i64;
        match &mut bucket {
            Some(b) if b.0 == col => {
                if p.1 < b.1 .1 {
                    b.1 = p;
                }
                if p.1 > b.2 .1 {
                    b.2 = p;
                }
            }
            _ => {
                if let Some(b) = bucket.take() {
                    flush(&mut out, b);
                }
                bucket = Some((col, p, p));
            }
        }
    }
    if let Some(b) = bucket {
        flush(&mut out, b);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ticks are round numbers inside the range.
    #[test]
    fn ticks_are_round_and_inside() {
        let t = ticks(0.13, 0.97, 4);
        assert_eq!(t, vec![0.2, 0.4, 0.6, 0.8]);
        let t = ticks(-3.0e5, 6.1e5, 5);
        assert!(t.iter().all(|v| (v / 2e5).fract().abs() < 1e-9), "{t:?}");
        assert_eq!(num(450000.0), "450000");
        assert_eq!(num(4.5e6), "4.5e6");
        assert_eq!(num(0.000125), "1.25e-4");
        assert_eq!(num(-0.0), "0");
    }

    /// Thinning a 100 000-point sine to pixel columns keeps its peak values exactly and
    /// leaves at most two points a column.
    #[test]
    fn thinning_keeps_peaks() {
        let x: Vec<f64> = (0..100_000).map(|i| i as f64 * 1e-4).collect();
        let y: Vec<f64> = x.iter().map(|t| (20.0 * t).sin() + if (*t - 3.3).abs() < 1e-4 { 5.0 } else { 0.0 }).collect();
        let f = Frame::new(600.0, 200.0, 0.0, (0.0, 10.0), range(y.iter().copied()));
        let pts = thin(&x, &y, &f);
        assert!(pts.len() <= 2 * 600, "{}", pts.len());
        let top = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        assert!((top - f.py(y.iter().copied().fold(f64::MIN, f64::max))).abs() < 1e-9);
    }
}
