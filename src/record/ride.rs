//! Ride figures over rough ground (CS/FAR 25.491): the vertical load factor at the CG and
//! at the cockpit, its RMS about its mean and its largest excursion from 1 g, over a
//! closing window of the run.
//!
//! The cockpit, `arm` metres ahead of the CG on the centreline, feels the CG's load factor
//! plus the pitch acceleration's share: n_c = n_cg + q̇·arm/g (a nose-up pitch acceleration
//! lifts the nose); the centripetal terms of the body's rates are second order and left
//! out. RMS is the standard deviation over the window in time, ∫(n − n̄)² dt / T with the
//! load factor linear between rows: an adaptive integrator's rows crowd where the
//! response is busiest, and a plain average over them would weight those stretches more.

use super::Recorder;
use crate::system::Channel;

/// One point's running time integrals, by the trapezoidal rule between rows.
#[derive(Debug, Clone, Copy, Default)]
struct Point {
    /// The previous row's time and load factor, once one is in the window.
    last: Option<(f64, f64)>,
    /// Window so far (s), ∫n dt and ∫n² dt.
    span: f64,
    sum: f64,
    sum_sq: f64,
    peak: f64,
}

impl Point {
    fn add(&mut self, t: f64, nz: f64) {
        if let Some((t0, n0)) = self.last {
            let dt = t - t0;
            self.span += dt;
            self.sum += 0.5 * dt * (n0 + nz);
            // ∫ of the linear interpolant's square over the interval, exactly.
            self.sum_sq += dt * (n0 * n0 + n0 * nz + nz * nz) / 3.0;
        }
        self.last = Some((t, nz));
        self.peak = self.peak.max((nz - 1.0).abs());
    }
    fn rms(&self) -> f64 {
        if self.span <= 0.0 {
            return f64::NAN;
        }
        let mean = self.sum / self.span;
        (self.sum_sq / self.span - mean * mean).max(0.0).sqrt()
    }
    fn peak(&self) -> f64 {
        if self.last.is_none() {
            f64::NAN
        } else {
            self.peak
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
        let mut v = vec![("cg_vertical_acceleration_rms".to_string(), "g", self.cg.rms()), ("cg_vertical_acceleration_peak".to_string(), "g", self.cg.peak())];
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
            self.cockpit.add(t, nz + row[self.idx[1]].to_radians() * arm / crate::model::G);
        }
    }
}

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
}
