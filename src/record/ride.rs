//! Ride figures over rough ground (CS/FAR 25.491): the vertical load factor at the CG and
//! at the cockpit, its RMS about its mean and its largest excursion from 1 g, over a
//! closing window of the run.
//!
//! The cockpit, `arm` metres ahead of the CG on the centreline, feels the CG's load factor
//! plus the pitch acceleration's share: n_c = n_cg + q̇·arm/g (a nose-up pitch acceleration
//! lifts the nose); the centripetal terms of the body's rates are second order and left
//! out. RMS is the standard deviation over the window in time, ∫(n − n̄)² dt / T: an
//! adaptive integrator's rows crowd where the response is busiest, and a plain average over
//! them would weight those stretches more. Between rows the load factor is the cubic
//! through the four nearest rows (the two ends of the interval and one either side; one-
//! sided at the window's ends), its integral and that of its square taken exactly by
//! four-point Gauss–Legendre. A straight line between rows, as the trapezoidal rule takes
//! it, cuts the peaks of every component the rows resolve only coarsely: its mean square
//! of a sine is (2 + cos ωh)/3 of the sine's, and on a rough runway at 70 m/s, rows 2 ms
//! apart read the RMS 0.5 % low where the cubic reads it within 0.1 %. The largest
//! excursion is refined between rows as the legs' peak loads are, by the parabola through
//! the crest and its neighbours.

use super::peak::Peak;
use super::Recorder;
use crate::system::Channel;

/// Four-point Gauss–Legendre nodes on [0, 1] and their weights: exact for the square of
/// a cubic (degree 6).
const GAUSS4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// (∫n dt, ∫n² dt) over [a, b] = [p[k].0, p[k + 1].0] of the cubic through the four rows p
/// (Lagrange's form, its four denominators once an interval).
fn cubic_interval(p: &[(f64, f64); 4], k: usize) -> (f64, f64) {
    let [(t0, n0), (t1, n1), (t2, n2), (t3, n3)] = *p;
    let w0 = n0 / ((t0 - t1) * (t0 - t2) * (t0 - t3));
    let w1 = n1 / ((t1 - t0) * (t1 - t2) * (t1 - t3));
    let w2 = n2 / ((t2 - t0) * (t2 - t1) * (t2 - t3));
    let w3 = n3 / ((t3 - t0) * (t3 - t1) * (t3 - t2));
    let (a, b) = (p[k].0, p[k + 1].0);
    let h = b - a;
    let (mut s, mut ss) = (0.0, 0.0);
    for (u, w) in GAUSS4 {
        let x = a + u * h;
        let (d0, d1, d2, d3) = (x - t0, x - t1, x - t2, x - t3);
        let v = w0 * d1 * d2 * d3 + w1 * d0 * d2 * d3 + w2 * d0 * d1 * d3 + w3 * d0 * d1 * d2;
        s += w * v;
        ss += w * v * v;
    }
    (h * s, h * ss)
}

/// (∫n dt, ∫n² dt) over [t0, t1] of the straight line between two rows.
fn linear_interval((t0, n0): (f64, f64), (t1, n1): (f64, f64)) -> (f64, f64) {
    let dt = t1 - t0;
    (0.5 * dt * (n0 + n1), dt * (n0 * n0 + n0 * n1 + n1 * n1) / 3.0)
}

/// One point's running time integrals over the rows in the window.
#[derive(Debug, Clone, Copy)]
struct Point {
    /// The last four rows (time, load factor), oldest first; `rows` of them so far in the
    /// present segment — rows since the window's start or the last jump (two rows at one
    /// instant with different values: a law switching there), which no cubic spans.
    last: [(f64, f64); 4],
    rows: usize,
    /// The window's first row's time, once it has one.
    first: Option<f64>,
    /// ∫n dt and ∫n² dt over the intervals closed so far: each interval once the row
    /// after it is in (the window's first interval with it), the last one when read.
    sum: f64,
    sum_sq: f64,
    /// The largest excursions above and below 1 g, each refined between rows by the
    /// parabola through its crest ([`Peak`]).
    up: Peak,
    down: Peak,
}

impl Default for Point {
    fn default() -> Self {
        Self { last: [(0.0, 0.0); 4], rows: 0, first: None, sum: 0.0, sum_sq: 0.0, up: Peak::new(0.0), down: Peak::new(0.0) }
    }
}

impl Point {
    fn add(&mut self, t: f64, nz: f64) {
        self.up.push(t, nz - 1.0);
        self.down.push(t, 1.0 - nz);
        if self.rows > 0 && t <= self.last[3].0 {
            // A second row at the same instant with another value is the other side of a
            // jump there: the segment before it closes, and a new one starts. The same
            // value again is the same point.
            if t == self.last[3].0 && nz != self.last[3].1 {
                let (s, ss) = self.pending();
                self.sum += s;
                self.sum_sq += ss;
                self.last[3] = (t, nz);
                self.rows = 1;
            }
            return;
        }
        self.last.rotate_left(1);
        self.last[3] = (t, nz);
        self.rows += 1;
        self.first.get_or_insert(t);
        if self.rows >= 4 {
            if self.rows == 4 {
                self.close(0);
            }
            self.close(1);
        }
    }
    fn close(&mut self, k: usize) {
        let (s, ss) = cubic_interval(&self.last, k);
        self.sum += s;
        self.sum_sq += ss;
    }
    /// (∫n dt, ∫n² dt) over the present segment's intervals not yet closed.
    fn pending(&self) -> (f64, f64) {
        match self.rows {
            0 | 1 => (0.0, 0.0),
            // Too few rows for a cubic: straight lines between them.
            2 | 3 => {
                let (mut s, mut ss) = (0.0, 0.0);
                for w in self.last[4 - self.rows..].windows(2) {
                    let (a, b) = linear_interval(w[0], w[1]);
                    s += a;
                    ss += b;
                }
                (s, ss)
            }
            _ => cubic_interval(&self.last, 2),
        }
    }
    /// (window so far, ∫n dt, ∫n² dt).
    fn integrals(&self) -> (f64, f64, f64) {
        let Some(first) = self.first else { return (0.0, 0.0, 0.0) };
        let (s, ss) = self.pending();
        (self.last[3].0 - first, self.sum + s, self.sum_sq + ss)
    }
    fn rms(&self) -> f64 {
        let (span, sum, sum_sq) = self.integrals();
        if span <= 0.0 {
            return f64::NAN;
        }
        let mean = sum / span;
        (sum_sq / span - mean * mean).max(0.0).sqrt()
    }
    fn peak(&self) -> f64 {
        if self.rows == 0 {
            f64::NAN
        } else {
            self.up.value.max(self.down.value)
        }
    }
}

/// The ride recorder.
#[derive(Debug, Clone)]
pub struct RideMetrics {
    window_start: f64,
    arm: Option<f64>,
    /// Row indices of the load factor (g) and the pitch acceleration (deg/s²).
    idx: [usize; 2],
    cg: Point,
    cockpit: Point,
}

impl RideMetrics {
    /// From `window_start` (s) on; `arm` the cockpit's distance ahead of the CG (m).
    pub fn new(window_start: f64, arm: Option<f64>) -> Self {
        Self { window_start, arm, idx: [0; 2], cg: Point::default(), cockpit: Point::default() }
    }

    pub fn required_channels(&self) -> Vec<String> {
        vec!["aircraft.load_factor".to_string(), "aircraft.pitch_acceleration".to_string()]
    }

    /// The load factor at the cockpit `arm` metres ahead of the CG, from a row: the CG's
    /// and the pitch acceleration's share.
    #[inline]
    fn cockpit_of(&self, row: &[f64], arm: f64) -> f64 {
        row[self.idx[0]] + row[self.idx[1]].to_radians() * arm / crate::model::G
    }

    /// The summary line: RMS and peak at the CG and, with an arm, at the cockpit.
    pub fn summary_line(&self) -> String {
        let mut s = format!("vertical load factor about 1 g: CG {:.3} g RMS, {:.3} g peak", self.cg.rms(), self.cg.peak());
        if self.arm.is_some() {
            s += &format!("; cockpit {:.3} g RMS, {:.3} g peak", self.cockpit.rms(), self.cockpit.peak());
        }
        s
    }

    /// (metric name, unit, value).
    pub fn fields(&self) -> Vec<(String, &'static str, f64)> {
        let mut v = vec![
            ("cg_vertical_acceleration_rms".to_string(), "g", self.cg.rms()),
            ("cg_vertical_acceleration_peak".to_string(), "g", self.cg.peak()),
        ];
        if self.arm.is_some() {
            v.push(("cockpit_vertical_acceleration_rms".to_string(), "g", self.cockpit.rms()));
            v.push(("cockpit_vertical_acceleration_peak".to_string(), "g", self.cockpit.peak()));
        }
        v
    }
}

impl Recorder for RideMetrics {
    fn begin(&mut self, c: &[Channel]) {
        let find = |n: &str| c.iter().position(|ch| ch.name == n).unwrap_or_else(|| panic!("RideMetrics needs channel {n} in the row"));
        self.idx = [find("aircraft.load_factor"), find("aircraft.pitch_acceleration")];
    }

    #[inline]
    fn record(&mut self, t: f64, row: &[f64]) {
        if t < self.window_start {
            return;
        }
        let nz = row[self.idx[0]];
        self.cg.add(t, nz);
        if let Some(arm) = self.arm {
            self.cockpit.add(t, self.cockpit_of(row, arm));
        }
    }
    /// In the window, where a peak excursion could grow (the RMS integrates the rows it
    /// gets: at one row a step it is within 0.16 % of a tight run's on the shipped rough
    /// runway at 70 m/s).
    fn needs_between(&self, _t0: f64, _start: &[f64], t1: f64, end: &[f64]) -> bool {
        if t1 < self.window_start {
            return false;
        }
        let rises = |p: &Point, n: f64| p.up.may_rise(t1, n - 1.0, RIDE_FLOOR) || p.down.may_rise(t1, 1.0 - n, RIDE_FLOOR);
        rises(&self.cg, end[self.idx[0]]) || self.arm.is_some_and(|arm| rises(&self.cockpit, self.cockpit_of(end, arm)))
    }
}

/// Below this excursion from 1 g (g) a ride peak is roundoff, not a crest to sample.
const RIDE_FLOOR: f64 = 1e-6;

#[cfg(test)]
mod tests {
    use super::*;

    /// A load factor 1 + 0.1·sin(2π·2t) and a pitch acceleration 2 deg/s²·sin(2π·2t):
    /// at the CG an RMS of 0.1/√2 and a peak of 0.1; at a cockpit 10 m ahead the two add,
    /// 0.1 + 0.0349·10/9.80665 = 0.13559 peak.
    #[test]
    fn sine_gives_its_rms_and_peak() {
        let mut m = RideMetrics::new(1.0, Some(10.0));
        m.idx = [0, 1];
        for k in 0..=40000 {
            let t = k as f64 * 1e-4;
            let s = (std::f64::consts::TAU * 2.0 * t).sin();
            m.record(t, &[1.0 + 0.1 * s, 2.0 * s]);
        }
        let f = m.fields();
        let get = |n: &str| f.iter().find(|x| x.0 == n).unwrap().2;
        assert!((get("cg_vertical_acceleration_rms") - 0.1 / 2f64.sqrt()).abs() < 1e-4);
        assert!((get("cg_vertical_acceleration_peak") - 0.1).abs() < 1e-6);
        let c = 0.1 + 2f64.to_radians() * 10.0 / crate::model::G;
        assert!((get("cockpit_vertical_acceleration_peak") - c).abs() < 1e-6, "{}", get("cockpit_vertical_acceleration_peak"));
    }

    /// Rows as an adaptive integrator gives them: ten times denser where the load factor
    /// is above 1 g than below. The RMS is the time average, so it is still 0.1/√2 (a plain
    /// average over the rows gives 0.048 about a mean pulled up to 1.052 g).
    #[test]
    fn uneven_rows_give_the_time_rms() {
        let mut m = RideMetrics::new(0.0, None);
        m.idx = [0, 1];
        let mut t = 0.0;
        while t <= 10.0 {
            let s = (std::f64::consts::TAU * 2.0 * t).sin();
            m.record(t, &[1.0 + 0.1 * s, 0.0]);
            t += if s > 0.0 { 1e-4 } else { 1e-3 };
        }
        let f = m.fields();
        let rms = f.iter().find(|x| x.0 == "cg_vertical_acceleration_rms").unwrap().2;
        assert!((rms - 0.1 / 2f64.sqrt()).abs() < 2e-4, "{rms}");
    }

    /// Rows 25 ms apart on a 2 Hz sine (ωh = 0.31, 20 rows a period, as a rough runway's
    /// wheel-hop content is resolved): the straight line between rows reads the RMS
    /// √((2 + cos ωh)/3) = 0.9918 of 0.1/√2, 0.8 % low; the cubic through four rows within
    /// 0.02 %. Also exact on a cubic in time over uneven rows, whatever the window's ends.
    #[test]
    fn coarse_rows_keep_the_rms() {
        let mut m = RideMetrics::new(0.0, None);
        m.idx = [0, 1];
        for k in 0..=400 {
            let t = k as f64 * 0.025;
            m.record(t, &[1.0 + 0.1 * (std::f64::consts::TAU * 2.0 * t).sin(), 0.0]);
        }
        let rms = m.cg.rms();
        let exact = 0.1 / 2f64.sqrt();
        assert!((rms / exact - 1.0).abs() < 2e-4, "{rms} against {exact}");
        let wh = std::f64::consts::TAU * 2.0 * 0.025;
        assert!(((2.0 + wh.cos()) / 3.0).sqrt() < 0.992, "the straight line would read it 0.8 % low");
        // n(t) = 1 + t³ − t on uneven rows over [0, 2]: ∫n = 2 + 4 − 2 = 4, ∫n² exact.
        let mut p = Point::default();
        let mut t: f64 = 0.0;
        let mut k = 0;
        while t < 2.0 {
            p.add(t, 1.0 + t.powi(3) - t);
            t = (t + if k % 3 == 0 { 0.013 } else { 0.07 }).min(2.0);
            k += 1;
        }
        p.add(2.0, 7.0);
        let (span, sum, sum_sq) = p.integrals();
        // ∫₀² (1 + t³ − t)² dt = 2 + 128/7 + 8/3 + 8 − 4 − 2·32/5 = 14.1524…
        let sq = 2.0 + 128.0 / 7.0 + 8.0 / 3.0 + 8.0 - 4.0 - 64.0 / 5.0;
        assert!(
            (span - 2.0).abs() < 1e-15 && (sum - 4.0).abs() < 1e-12 && (sum_sq - sq).abs() < 1e-11,
            "{span} {sum} {sum_sq} against {sq}"
        );
    }

    /// A ringing of 22 rows a period (15.2 Hz on rows 3 ms apart, as a bump's response on
    /// long steps) with every crest midway between two rows: the largest row misses the
    /// 0.1 g crest by 1 − cos(ωh/2) = 1 %; the parabola through the crest and its
    /// neighbours is within 0.05 %, above 1 g and below it.
    #[test]
    fn peak_is_refined_between_rows() {
        let h = 0.003;
        let w = std::f64::consts::TAU / (22.0 * h);
        for sign in [1.0, -1.0] {
            let mut m = RideMetrics::new(0.0, None);
            m.idx = [0, 1];
            let mut largest = 0.0f64;
            for k in 0..200 {
                let t = k as f64 * h;
                let n = 1.0 + sign * 0.1 * (w * (t - 5.5 * h)).cos();
                largest = largest.max((n - 1.0).abs());
                m.record(t, &[n, 0.0]);
            }
            assert!(largest < 0.099, "the rows miss the crests: {largest}");
            let p = m.cg.peak();
            assert!((p / 0.1 - 1.0).abs() < 5e-4, "{sign}: {p}");
        }
    }
}
