//! What the adaptive integrators share: the event functions' values at the ends of the
//! last step, the location of a crossing on the step's dense output (Illinois regula
//! falsi), the step limit, and the first step of a (re)start.

use super::{AdaptiveOptions, EventFunctions, OdeSystem};

/// The event functions' values at the start and end of the last step, and the scratch
/// the location needs; sized once per run.
#[derive(Default)]
pub(crate) struct EventTracker {
    g_old: Vec<f64>,
    g_new: Vec<f64>,
    g_probe: Vec<f64>,
    xs: Vec<f64>,
}

impl EventTracker {
    /// Evaluates the functions at the start point (t0, x0) of an integration.
    pub fn start<E: EventFunctions + ?Sized>(&mut self, events: &mut E, t0: f64, x0: &[f64]) {
        self.g_old.resize(events.len(), 0.0);
        self.g_new.resize(events.len(), 0.0);
        self.g_probe.resize(events.len(), 0.0);
        self.xs.resize(x0.len(), 0.0);
        events.eval(t0, x0, &mut self.g_old);
    }

    /// Evaluates the functions at the end (t1, x1) of an accepted step; whether any of
    /// them crossed zero in its direction (then call [`EventTracker::locate`], else the
    /// end values become the next step's start values).
    pub fn crossed<E: EventFunctions + ?Sized>(&mut self, events: &mut E, t1: f64, x1: &[f64]) -> bool {
        events.eval(t1, x1, &mut self.g_new);
        let any = (0..events.len()).any(|i| events.direction(i).matches(self.g_old[i], self.g_new[i]));
        if !any {
            self.g_old.copy_from_slice(&self.g_new);
        }
        any
    }

    /// The earliest crossing in the step [t0, t1], located on the dense output `dense` to
    /// `tolerance` in time; the time reported is the end of the final bracket past the
    /// crossing, so the state there is on the far side. The caller then moves the
    /// integrator there and calls [`EventTracker::restart_past`].
    pub fn locate<E: EventFunctions + ?Sized>(
        &mut self,
        events: &mut E,
        t0: f64,
        t1: f64,
        tolerance: f64,
        mut dense: impl FnMut(f64, &mut [f64]),
    ) -> (f64, usize) {
        let mut best: Option<(f64, usize)> = None;
        for i in 0..events.len() {
            let (g0, g1) = (self.g_old[i], self.g_new[i]);
            if !events.direction(i).matches(g0, g1) {
                continue;
            }
            // Illinois regula falsi on [a, b] with g(a)·g(b) ≤ 0.
            let (mut a, mut b, mut ga, mut gb) = (t0, t1, g0, g1);
            let mut side = 0i8;
            for _ in 0..200 {
                if (b - a).abs() <= tolerance {
                    break;
                }
                let mut tc = if gb != ga { b - gb * (b - a) / (gb - ga) } else { 0.5 * (a + b) };
                if !(tc > a && tc < b) {
                    tc = 0.5 * (a + b);
                }
                dense(tc, &mut self.xs);
                let gc = events.eval_one(i, tc, &self.xs, &mut self.g_probe);
                if gc == 0.0 {
                    b = tc;
                    break;
                }
                if (gc < 0.0) == (gb < 0.0) {
                    b = tc;
                    gb = gc;
                    if side == 1 {
                        ga *= 0.5;
                    }
                    side = 1;
                } else {
                    a = tc;
                    ga = gc;
                    if side == -1 {
                        gb *= 0.5;
                    }
                    side = -1;
                }
            }
            if best.is_none_or(|(tb, _)| b < tb) {
                best = Some((b, i));
            }
        }
        best.expect("a crossing was found by `crossed`")
    }

    /// Re-evaluates the functions at the located point, marking event `index` as passed
    /// so the same crossing is not found again.
    pub fn restart_past<E: EventFunctions + ?Sized>(&mut self, events: &mut E, t: f64, x: &[f64], index: usize) {
        events.eval(t, x, &mut self.g_old);
        self.g_old[index] = 0.0;
    }
}

/// Hairer's `hinit`: a first step whose explicit-Euler error is about the tolerance, for a
/// method of the given order; `f0` is the derivative at (t, x), `tmp` and `f1` scratch.
/// Returns the step; it costs one derivative evaluation.
///
/// The norms run over the states the derivative depends on ([`OdeSystem::feedback_dim`]).
/// A running integral (an energy ledger) starts at zero with its rate already large — the
/// weight's work at the sink rate, 10⁶ W on a drop — so its ratio ‖x‖/‖f‖ is its absolute
/// tolerance over that rate, which says nothing of the dynamics' time scale: counted, it
/// set a drop's first step to 2 ns, and six steps went to growing it back to 0.1 ms.
#[allow(clippy::too_many_arguments)]
pub(crate) fn initial_step<S: OdeSystem + ?Sized>(
    sys: &mut S,
    opts: &AdaptiveOptions,
    order: i32,
    h_max: f64,
    t: f64,
    x: &[f64],
    f0: &[f64],
    tmp: &mut [f64],
    f1: &mut [f64],
) -> f64 {
    let n = x.len();
    let nd = sys.feedback_dim().min(n);
    let (mut dnf, mut dny) = (0.0, 0.0);
    for i in 0..nd {
        let sk = opts.atol + opts.rtol * x[i].abs();
        dnf += (f0[i] / sk).powi(2);
        dny += (x[i] / sk).powi(2);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 { 1e-6 } else { (dny / dnf).sqrt() * 0.01 };
    h = h.min(h_max);
    for i in 0..n {
        tmp[i] = x[i] + h * f0[i];
    }
    sys.rhs(t + h, tmp, f1);
    let mut der2 = 0.0;
    for i in 0..nd {
        let sk = opts.atol + opts.rtol * x[i].abs();
        der2 += ((f1[i] - f0[i]) / sk).powi(2);
    }
    let der2 = der2.sqrt() / h;
    let der12 = der2.max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 { (1e-6f64).max(h.abs() * 1e-3) } else { (0.01 / der12).powf(1.0 / order as f64) };
    (100.0 * h).min(h1).min(h_max)
}

/// The largest step from t towards t_end: the configured limit, else the whole interval.
pub(crate) fn step_limit(opts: &AdaptiveOptions, t: f64, t_end: f64) -> f64 {
    if opts.h_max > 0.0 {
        opts.h_max
    } else {
        (t_end - t).abs().max(f64::MIN_POSITIVE)
    }
}

/// The first step of a (re)start: the step kept from before (a restart after an input
/// jump, capped to `h_max`), else the configured first step, else `estimate` (Hairer's,
/// which evaluates the system once away from the start). Returns the step and whether
/// it was estimated — the system's last evaluation is then no longer at the start.
pub(crate) fn restart_step(kept: Option<f64>, opts: &AdaptiveOptions, h_max: f64, estimate: impl FnOnce() -> f64) -> (f64, bool) {
    match kept {
        Some(h) => (h.min(h_max), false),
        None if opts.h_init > 0.0 => (opts.h_init, false),
        None => (estimate(), true),
    }
}

/// Component i of the fixed start of a power iteration for a spectral radius: 0.5 plus the
/// fractional part of i·φ⁻¹, so every component differs and the start has a part along
/// every eigenvector whatever the problem's symmetry (a vector of ones would miss a
/// left–right antisymmetric mode), and the same problem gives the same bits.
pub(crate) fn power_start(i: usize) -> f64 {
    0.5 + (i as f64 * 0.618_033_988_749_895).fract()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mass falling onto a spring (10 Hz) at 3 m/s, with and without a running integral
    /// of the weight's work appended as a state (10⁶ W from zero, as a drop's energy
    /// ledger): the first step is the same, and it is a fraction of the oscillation's
    /// period, not the nanoseconds the integral's ‖x‖/‖f‖ = atol/10⁶ gave when counted.
    #[test]
    fn a_running_integral_does_not_set_the_first_step() {
        struct Drop {
            ledger: bool,
        }
        impl OdeSystem for Drop {
            fn dim(&self) -> usize {
                if self.ledger {
                    3
                } else {
                    2
                }
            }
            fn feedback_dim(&self) -> usize {
                2
            }
            fn rhs(&mut self, _t: f64, x: &[f64], d: &mut [f64]) {
                let w = 2.0 * std::f64::consts::PI * 10.0;
                d[0] = x[1];
                d[1] = -9.81 - w * w * x[0].min(0.0);
                if self.ledger {
                    d[2] = 34_000.0 * 9.81 * -x[1];
                }
            }
        }
        let opts = AdaptiveOptions { rtol: 1e-5, atol: 1e-8, ..Default::default() };
        let first = |ledger: bool| {
            let mut sys = Drop { ledger };
            let n = sys.dim();
            let x: Vec<f64> = [0.0, -3.0, 0.0][..n].to_vec();
            let mut f0 = vec![0.0; n];
            sys.rhs(0.0, &x, &mut f0);
            let (mut tmp, mut f1) = (vec![0.0; n], vec![0.0; n]);
            initial_step(&mut sys, &opts, 5, 1e-2, 0.0, &x, &f0, &mut tmp, &mut f1)
        };
        let (bare, with_ledger) = (first(false), first(true));
        assert_eq!(bare.to_bits(), with_ledger.to_bits(), "{bare} vs {with_ledger}");
        assert!(bare > 1e-5 && bare < 1e-2, "{bare}");
    }
}
