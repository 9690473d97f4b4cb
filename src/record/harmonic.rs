//! The frequency response of a shaker run: the steady response of chosen channels to a
//! sine, by least squares, and the peak response of a sweep.
//!
//! Stepped sine: over the fit window — the last whole cycles of the run — each channel is
//! fitted as y ≈ c₀ + a·cos ωτ + b·sin ωτ (τ from the excitation's start, samples as the
//! output rows fall: the fit is exact for a sine whatever their spacing). Against the
//! excitation sin ωτ its response is the phasor Y = b + i·a: amplitude |Y| (the channel's
//! unit; divide by the excitation's amplitude for a transfer function) and phase arg Y (deg,
//! positive: leading).
//!
//! Sweep: the instantaneous frequency f(τ) = f₀ + (f₁ − f₀)·τ/T at the largest excursion
//! of each channel from its value before the excitation: the frequency of the peak
//! response (the resonance, for a slow sweep, lagging it by the sweep's rate).

use super::Recorder;
use crate::system::Channel;

/// What the shaker does, for its recorder.
#[derive(Debug, Clone, Copy)]
pub struct Excitation {
    /// Start (s), start and end frequency (Hz), sweep time (s; 0: a sine).
    pub start: f64,
    pub f0: f64,
    pub f1: f64,
    pub sweep: f64,
    /// The fit window's start (s), for a sine.
    pub fit_from: f64,
}

/// The harmonic recorder over named channels.
#[derive(Debug, Clone)]
pub struct HarmonicFit {
    ex: Excitation,
    names: Vec<String>,
    idx: Vec<usize>,
    /// Normal equations of the fit: Σφφᵀ and, per channel, Σφ·y.
    m: [[f64; 3]; 3],
    rhs: Vec<[f64; 3]>,
    /// Per channel: its value before the excitation, and the sweep's largest excursion
    /// with its instantaneous frequency.
    rest: Vec<f64>,
    peak: Vec<(f64, f64)>,
}

/// One channel's result.
#[derive(Debug, Clone, Copy)]
pub struct Response {
    /// Steady amplitude (the channel's unit) and phase (deg) against the excitation.
    pub amplitude: f64,
    pub phase: f64,
    /// A sweep's largest excursion and the frequency it came at (Hz).
    pub peak: f64,
    pub peak_frequency: f64,
}

impl HarmonicFit {
    pub fn new(ex: Excitation, channels: Vec<String>) -> Self {
        let n = channels.len();
        Self {
            ex,
            names: channels,
            idx: vec![0; n],
            m: [[0.0; 3]; 3],
            rhs: vec![[0.0; 3]; n],
            rest: vec![f64::NAN; n],
            peak: vec![(0.0, f64::NAN); n],
        }
    }

    pub fn channels(&self) -> &[String] {
        &self.names
    }

    /// Whether the excitation is a sweep (else a sine).
    pub fn is_sweep(&self) -> bool {
        self.ex.sweep > 0.0
    }

    /// The result for channel k: the fit's for a sine (NaN for a sweep's), the peak's for a
    /// sweep (NaN for a sine's).
    pub fn response(&self, k: usize) -> Response {
        let nan = Response { amplitude: f64::NAN, phase: f64::NAN, peak: f64::NAN, peak_frequency: f64::NAN };
        if self.is_sweep() {
            let (p, f) = self.peak[k];
            return Response { peak: p, peak_frequency: f, ..nan };
        }
        match solve3(self.m, self.rhs[k]) {
            Some([_, a, b]) => Response { amplitude: a.hypot(b), phase: a.atan2(b).to_degrees(), ..nan },
            None => nan,
        }
    }
}

/// Solves the 3×3 system M·c = r (Cramer's rule; none if singular).
fn solve3(m: [[f64; 3]; 3], r: [f64; 3]) -> Option<[f64; 3]> {
    let det = |a: [[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let d = det(m);
    if !(d.abs() > 1e-300) {
        return None;
    }
    let mut c = [0.0; 3];
    for (j, cj) in c.iter_mut().enumerate() {
        let mut a = m;
        for i in 0..3 {
            a[i][j] = r[i];
        }
        *cj = det(a) / d;
    }
    Some(c)
}

impl Recorder for HarmonicFit {
    fn begin(&mut self, c: &[Channel]) {
        for (k, n) in self.names.iter().enumerate() {
            self.idx[k] = c.iter().position(|ch| &ch.name == n).unwrap_or_else(|| panic!("HarmonicFit needs channel {n} in the row"));
        }
    }

    #[inline]
    fn record(&mut self, t: f64, row: &[f64]) {
        let tau = t - self.ex.start;
        if tau <= 0.0 {
            for (k, &i) in self.idx.iter().enumerate() {
                self.rest[k] = row[i];
            }
            return;
        }
        if self.is_sweep() {
            let f = self.ex.f0 + (self.ex.f1 - self.ex.f0) * (tau / self.ex.sweep).min(1.0);
            for (k, &i) in self.idx.iter().enumerate() {
                let dev = (row[i] - self.rest[k]).abs();
                if dev > self.peak[k].0 {
                    self.peak[k] = (dev, f);
                }
            }
            return;
        }
        if t < self.ex.fit_from {
            return;
        }
        let w = std::f64::consts::TAU * self.ex.f0;
        let phi = [1.0, (w * tau).cos(), (w * tau).sin()];
        for i in 0..3 {
            for j in 0..3 {
                self.m[i][j] += phi[i] * phi[j];
            }
        }
        for (k, &i) in self.idx.iter().enumerate() {
            for j in 0..3 {
                self.rhs[k][j] += phi[j] * row[i];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A response 5 + 2·sin(ωτ + 30°) sampled unevenly fits to amplitude 2 and phase +30°;
    /// a sweep from 1 to 5 Hz over 4 s whose channel peaks at τ = 3 s reports 4 Hz there.
    #[test]
    fn sine_fit_and_sweep_peak() {
        let ex = Excitation { start: 1.0, f0: 3.0, f1: 3.0, sweep: 0.0, fit_from: 2.0 };
        let mut h = HarmonicFit::new(ex, vec!["y".into()]);
        h.idx = vec![0];
        let mut t = 0.0;
        let mut k = 0u64;
        while t < 5.0 {
            let tau = t - 1.0;
            h.record(t, &[5.0 + 2.0 * (std::f64::consts::TAU * 3.0 * tau + 30f64.to_radians()).sin()]);
            k += 1;
            t += 1e-3 * (1.0 + 0.7 * ((k * 7919) % 13) as f64 / 13.0);
        }
        let r = h.response(0);
        assert!((r.amplitude - 2.0).abs() < 1e-9 && (r.phase - 30.0).abs() < 1e-7, "{r:?}");
        let ex = Excitation { start: 0.0, f0: 1.0, f1: 5.0, sweep: 4.0, fit_from: 0.0 };
        let mut s = HarmonicFit::new(ex, vec!["y".into()]);
        s.idx = vec![0];
        for i in 0..=4000 {
            let t = i as f64 * 1e-3;
            s.record(t, &[(-(t - 3.0).powi(2) * 10.0).exp()]);
        }
        let r = s.response(0);
        assert!((r.peak_frequency - 4.0).abs() < 1e-9 && r.amplitude.is_nan(), "{r:?}");
    }
}
