//! A running maximum of a sampled signal, refined between samples.
//!
//! An adaptive integrator's rows are a few milliseconds apart; a load oscillating at the
//! leg's fore–aft frequency (10–20 Hz) can peak anywhere between two of them, and the
//! largest sample then falls short of the true peak by up to 1 − cos(π·h/T) (about 1 % at
//! h = 3 ms, T = 70 ms). At each interior local maximum of the samples the parabola through
//! it and its two neighbours gives the peak between them, with an error of third order in
//! the spacing; the refinement never lowers the largest sample and is bounded by the
//! parabola's vertex within the bracket.
//!
//! A parabola is only a crest's model where the crest is smooth on the scale of the
//! samples. At a kink — a strut's friction reversing as its stroke rate passes zero, a
//! contact made — the integrator shortens its step, and the parabola through a long
//! interval and a short steep one extrapolates the short one's slope over the long one:
//! on the shipped vertical drop it lifted the peak load factor 0.23 % above a 10⁻⁹
//! solution's, from samples that held it to 0.003 %. So a crest is refined only where the
//! parabola through the three samples before the new one bends the same way, with a
//! curvature within a factor [`CURVATURE_RATIO`] of it: a smooth crest's second
//! derivative changes little over one sample, while at a kink one of the two triples
//! straddles it and the other does not.

/// Largest ratio of the curvatures of two consecutive sample triples at which a crest is
/// still taken as smooth and refined. A sampled cosine's ratio is 1/cos(ωh) (1.05 at 20
/// samples a period); a kink's is ten or more, or of the other sign.
pub const CURVATURE_RATIO: f64 = 2.0;

/// How far past its ends a step's samples may reach, in units of the signal's variation
/// over the step: [`Peak::may_rise`]. A sine sampled at its Nyquist rate reaches half its
/// step-to-step change past the larger end; the whole variation leaves room for the
/// broadband signals of a rough runway. At 1 every peak of the shipped rough runways (the
/// single-aisle at 20, 40 and 70 m/s on class A and B, 6- and 3-DOF, the wide-body at 40
/// and 70 m/s) is that of rows in every step to the bit, and a fifth of the steps take
/// their rows between (at 2, a third).
pub const BETWEEN_MARGIN: f64 = 1.0;

/// Whether a running maximum `best` (unrefined, kept from the rows alone) could be passed
/// between a step's end rows y0 and y1: the larger, raised by [`BETWEEN_MARGIN`] times the
/// change between them, reaches it. [`Peak::may_rise`] is the same test with the slope
/// into the step as well.
#[inline]
pub fn may_pass(y0: f64, y1: f64, best: f64) -> bool {
    y0.max(y1) + BETWEEN_MARGIN * (y1 - y0).abs() >= best
}

/// Running maximum of y(t) with the time it occurs.
#[derive(Debug, Clone, Copy)]
pub struct Peak {
    /// The last three samples, oldest first.
    last: [(f64, f64); 3],
    n: u8,
    pub value: f64,
    pub time: f64,
}

impl Default for Peak {
    fn default() -> Self {
        Self::new(f64::NEG_INFINITY)
    }
}

impl Peak {
    /// A maximum starting from `floor` (reported if no sample exceeds it), at time 0.
    pub fn new(floor: f64) -> Self {
        Self { last: [(0.0, 0.0); 3], n: 0, value: floor, time: 0.0 }
    }

    #[inline]
    pub fn push(&mut self, t: f64, y: f64) {
        if y > self.value {
            self.value = y;
            self.time = t;
        }
        if self.n >= 2 {
            let [(tm, ym), (t0, y0), (t1, y1)] = self.last;
            if y1 >= y0 && y1 >= y && (y1 > y0 || y1 > y) && t1 > t0 && t > t1 {
                // With a sample before the bracket, the crest must be smooth there too.
                let smooth = self.n < 3 || !(t0 > tm) || {
                    let (b, b_before) = (curvature(t0, y0, t1, y1, t, y), curvature(tm, ym, t0, y0, t1, y1));
                    b < 0.0 && b_before < 0.0 && b <= b_before / CURVATURE_RATIO && b >= b_before * CURVATURE_RATIO
                };
                if smooth {
                    let (vt, vy) = vertex(t0, y0, t1, y1, t, y);
                    if vy > self.value {
                        self.value = vy;
                        self.time = vt;
                    }
                }
            }
        }
        self.last = [self.last[1], self.last[2], (t, y)];
        self.n = (self.n + 1).min(3);
    }

    /// Whether samples between the last one and the next, `(t1, y1)`, could hold a new
    /// maximum (or change its refinement): whether the larger end, raised by
    /// [`BETWEEN_MARGIN`] times the signal's variation over the interval — its change
    /// across it, or the last interval's slope times its length, the larger — reaches the
    /// running maximum, and `floor` (a signal that stays below it, a roundoff-sized side
    /// load on a straight run, has no crest worth sampling); just after a jump (two
    /// samples at one instant), its slope before it, or the jump itself, bounds the
    /// variation. Before any sample, yes.
    #[inline]
    pub fn may_rise(&self, t1: f64, y1: f64, floor: f64) -> bool {
        if self.n == 0 {
            return true;
        }
        let [(tm, ym), (tp, yp), (t0, y0)] = self.last;
        let mut d = (y1 - y0).abs();
        if self.n >= 2 && t0 > tp {
            d = d.max(((y0 - yp) / (t0 - tp)).abs() * (t1 - t0));
        } else if self.n >= 3 && tp > tm {
            // Two samples at one instant: the signal jumped there (a law switching). Its
            // slope before the jump, and the jump itself, bound its variation after it.
            d = d.max(((yp - ym) / (tp - tm)).abs() * (t1 - t0)).max((y0 - yp).abs());
        } else if self.n >= 2 {
            return true;
        }
        let top = y0.max(y1) + BETWEEN_MARGIN * d;
        top >= self.value && top >= floor
    }
}

/// The second divided difference of three points with t0 < t1 < t2: half the curvature
/// of the parabola through them.
#[inline]
fn curvature(t0: f64, y0: f64, t1: f64, y1: f64, t2: f64, y2: f64) -> f64 {
    ((y2 - y1) / (t2 - t1) - (y1 - y0) / (t1 - t0)) / (t2 - t0)
}

/// The vertex of the parabola through three points with t0 < t1 < t2 and y1 a maximum of
/// the three, kept within [t0, t2].
#[inline]
pub(crate) fn vertex(t0: f64, y0: f64, t1: f64, y1: f64, t2: f64, y2: f64) -> (f64, f64) {
    // Divided differences: p(t) = y1 + a·(t − t1) + b·(t − t1)².
    let d01 = (y1 - y0) / (t1 - t0);
    let b = curvature(t0, y0, t1, y1, t2, y2);
    if b >= 0.0 {
        return (t1, y1);
    }
    let a = d01 + b * (t1 - t0);
    let tv = (t1 - a / (2.0 * b)).clamp(t0, t2);
    let dt = tv - t1;
    (tv, y1 + a * dt + b * dt * dt)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 70 ms-period pulse sampled 3 ms apart with its crest midway between samples: the
    /// largest sample misses the peak by 0.9 %, the refined maximum by less than 0.05 %, at
    /// the right time.
    #[test]
    fn refines_a_crest_between_samples() {
        let f = |t: f64| (2.0 * std::f64::consts::PI * (t - 0.1005) / 0.07).cos() * (-((t - 0.1005) / 0.05).powi(2)).exp();
        let mut p = Peak::default();
        let mut raw = f64::NEG_INFINITY;
        for k in 0..100 {
            let t = k as f64 * 3e-3;
            p.push(t, f(t));
            raw = raw.max(f(t));
        }
        assert!(1.0 - raw > 3e-3, "{raw}");
        assert!((p.value - 1.0).abs() < 5e-4 && (p.time - 0.1005).abs() < 2e-4, "{} at {}", p.value, p.time);
    }

    /// A kinked crest — a gentle rise and a steep fall, as a strut's force at its friction
    /// reversal, sampled the way an adaptive integrator samples it (4.4 ms steps up to it,
    /// 0.74 ms past it) — is not lifted above its kink. The parabola through the crest's
    /// three samples would put it 0.18 % above (on the shipped vertical drop's load
    /// factor it put it 0.23 % above); the samples before show a straight rise, no crest
    /// to refine.
    #[test]
    fn a_kink_is_not_refined_as_a_crest() {
        let tc = 0.2838;
        let f = |t: f64| if t < tc { 1.0 - 0.5 * (tc - t) } else { 1.0 - 6.4 * (t - tc) };
        let ts = [tc - 13.6e-3, tc - 9.2e-3, tc - 4.8e-3, tc - 0.4e-3, tc + 0.34e-3, tc + 0.8e-3, tc + 1.3e-3];
        let (_, lifted) = vertex(ts[2], f(ts[2]), ts[3], f(ts[3]), ts[4], f(ts[4]));
        assert!(lifted > 1.0 + 1e-3, "the bare parabola overshoots: {lifted}");
        let mut p = Peak::default();
        for &t in &ts {
            p.push(t, f(t));
        }
        assert!(p.value <= 1.0 && p.value == f(ts[3]), "{} at {}", p.value, p.time);
    }

    /// A parabola is refined exactly; a monotone signal keeps its last sample; a flat top
    /// is not lifted.
    #[test]
    fn exact_on_a_parabola_and_quiet_elsewhere() {
        let mut p = Peak::default();
        for (t, y) in [(0.0, 0.0), (1.0, 0.75), (2.5, 0.0)] {
            p.push(t, y);
        }
        // y = 1 − (t − 1.5)²/... through the three points: fit by hand.
        let (tv, yv) = vertex(0.0, 0.0, 1.0, 0.75, 2.5, 0.0);
        assert!((p.value - yv).abs() < 1e-15 && (p.time - tv).abs() < 1e-15 && (tv - 1.25).abs() < 1e-12);
        let mut m = Peak::default();
        for k in 0..10 {
            m.push(k as f64, k as f64);
        }
        assert_eq!((m.value, m.time), (9.0, 9.0));
        let mut f = Peak::default();
        for k in 0..5 {
            f.push(k as f64, 1.0);
        }
        assert_eq!(f.value, 1.0);
    }
}
