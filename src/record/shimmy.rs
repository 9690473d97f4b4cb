//! Shimmy from a time response: the damping of the swivel's oscillation after a kick,
//! fitted from its successive crests, and the peak side load and torsion.
//!
//! Each crest of ψ(t) (a local maximum of the samples, refined by the parabola through it
//! and its neighbours, as [`super::Peak`] does) after the fit's start time is kept. The
//! logarithmic decrement of a linear mode e^{−ζω_n·t}·cos(ω_d·t) is δ = ln(A_k/A_{k+1}) =
//! 2πζ/√(1 − ζ²) per period, so a least-squares line through ln A_k against the crest
//! times t_k gives the decay rate σ = ζ·ω_n, the crest spacing the damped frequency ω_d,
//! and ζ = σ/√(σ² + ω_d²) (negative: the oscillation grows). The first crest after the
//! kick is left out (the relaxation's real mode still shapes it), and so are crests below
//! 10⁻⁶ of the largest (the integrator's noise floor) and beyond the 24th.

use serde::Serialize;

use super::peak::vertex;
use super::Recorder;
use crate::system::Channel;

/// Most crests kept for the fit.
const MAX_CRESTS: usize = 24;

/// The shimmy figures of one steered leg.
#[derive(Debug, Clone)]
pub struct ShimmyMetrics {
    leg: String,
    /// Fit from this time on (s): the end of the kick.
    fit_from: f64,
    /// Row indices: swivel angle, torsion, then each wheel's side force.
    idx: Vec<usize>,
    wheels: usize,
    last: [(f64, f64); 2],
    n: u8,
    crests: Vec<(f64, f64)>,
    peak_angle: f64,
    peak_side: f64,
    peak_torsion: f64,
}

/// The shimmy figures.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct ShimmySummary {
    /// Damping ratio fitted from the crests (–; NaN with fewer than three).
    pub damping_ratio: f64,
    /// Damped frequency from the crest spacing (Hz).
    pub frequency: f64,
    /// Crests the fit used.
    pub crests: usize,
    /// Largest |ψ| after the kick (deg), largest |Σ F_y| (N) and |torsion| (N·m) over the run.
    pub peak_swivel_angle: f64,
    pub peak_side_load: f64,
    pub peak_torsion: f64,
}

impl ShimmyMetrics {
    pub fn new(leg: &str, wheels: usize, fit_from: f64) -> Self {
        Self {
            leg: leg.to_string(),
            fit_from,
            idx: Vec::new(),
            wheels,
            last: [(0.0, 0.0); 2],
            n: 0,
            crests: Vec::with_capacity(MAX_CRESTS + 1),
            peak_angle: 0.0,
            peak_side: 0.0,
            peak_torsion: 0.0,
        }
    }

    pub fn leg(&self) -> &str {
        &self.leg
    }

    pub fn required_channels(&self) -> Vec<String> {
        let p = format!("gear.{}.", self.leg);
        let mut v = vec![format!("{p}steering.angle"), format!("{p}steering.torsion")];
        v.extend((0..self.wheels).map(|w| format!("{p}wheel[{w}].tyre.side_force")));
        v
    }

    pub fn summary(&self) -> ShimmySummary {
        let (damping_ratio, frequency, crests) = fit_decay(&self.crests);
        ShimmySummary {
            damping_ratio,
            frequency,
            crests,
            peak_swivel_angle: self.peak_angle.to_degrees(),
            peak_side_load: self.peak_side,
            peak_torsion: self.peak_torsion,
        }
    }

    /// (metric name, unit, value), named under the leg.
    pub fn fields(&self) -> Vec<(String, &'static str, f64)> {
        let s = self.summary();
        let l = &self.leg;
        vec![
            (format!("{l}_shimmy_damping"), "-", s.damping_ratio),
            (format!("{l}_shimmy_frequency"), "Hz", s.frequency),
            (format!("{l}_peak_swivel_angle"), "deg", s.peak_swivel_angle),
            (format!("{l}_peak_tyre_side_force"), "N", s.peak_side_load),
            (format!("{l}_peak_torsion"), "N·m", s.peak_torsion),
        ]
    }
}

/// (ζ, f_d in Hz, crests used) from crests (t_k, A_k), the first left out.
pub fn fit_decay(crests: &[(f64, f64)]) -> (f64, f64, usize) {
    let top = crests.iter().map(|c| c.1).fold(0.0, f64::max);
    let used: Vec<(f64, f64)> = crests.iter().skip(1).copied().take_while(|c| c.1 > 1e-6 * top && c.1 > 0.0).collect();
    let n = used.len();
    if n < 3 {
        return (f64::NAN, f64::NAN, n);
    }
    let (st, sy) = used.iter().fold((0.0, 0.0), |(a, b), c| (a + c.0, b + c.1.ln()));
    let (mt, my) = (st / n as f64, sy / n as f64);
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (t, a) in &used {
        sxy += (t - mt) * (a.ln() - my);
        sxx += (t - mt).powi(2);
    }
    let sigma = -sxy / sxx;
    let period = (used[n - 1].0 - used[0].0) / (n - 1) as f64;
    let wd = 2.0 * std::f64::consts::PI / period;
    (sigma / (sigma * sigma + wd * wd).sqrt(), 1.0 / period, n)
}

impl Recorder for ShimmyMetrics {
    fn begin(&mut self, channels: &[Channel]) {
        let names = self.required_channels();
        self.idx = names
            .iter()
            .map(|n| channels.iter().position(|c| &c.name == n).unwrap_or_else(|| panic!("ShimmyMetrics needs channel {n} in the row")))
            .collect();
    }

    #[inline]
    fn record(&mut self, t: f64, row: &[f64]) {
        let psi = row[self.idx[0]];
        self.peak_torsion = self.peak_torsion.max(row[self.idx[1]].abs());
        let side: f64 = self.idx[2..].iter().map(|&i| row[i]).sum();
        self.peak_side = self.peak_side.max(side.abs());
        if t < self.fit_from {
            return;
        }
        self.peak_angle = self.peak_angle.max(psi.abs());
        if self.n == 2 && self.crests.len() < MAX_CRESTS {
            let [(t0, y0), (t1, y1)] = self.last;
            if y1 > y0 && y1 >= psi && y1 > 0.0 && t1 > t0 && t > t1 {
                self.crests.push(vertex(t0, y0, t1, y1, t, psi));
            }
        }
        self.last = [self.last[1], (t, psi)];
        self.n = (self.n + 1).min(2);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sampled decaying (and a growing) cosine gives back its damping ratio and
    /// frequency: ζ = 0.02 at 20 Hz sampled every 1 ms to 1e-3 in ζ.
    #[test]
    fn fits_a_decaying_sinusoid() {
        for zeta in [0.02, -0.01] {
            let wn = 2.0 * std::f64::consts::PI * 20.0;
            let wd = wn * (1.0f64 - zeta * zeta).sqrt();
            let mut m = ShimmyMetrics::new("nose", 1, 0.0);
            m.idx = vec![0, 1, 2];
            for k in 0..1000 {
                let t = k as f64 * 1e-3;
                let y = (-zeta * wn * t).exp() * (wd * t).cos();
                m.record(t, &[y, 0.0, 0.0]);
            }
            let s = m.summary();
            assert!((s.damping_ratio - zeta).abs() < 1e-3, "{} vs {zeta}", s.damping_ratio);
            assert!((s.frequency - wd / (2.0 * std::f64::consts::PI)).abs() < 0.02, "{}", s.frequency);
        }
    }
}
