//! Dormand–Prince 5(4) with step-size control, dense output and event location.
//!
//! Coefficients, error estimator, step-size controller (with Hairer's β = 0.04
//! stabilisation), initial-step guess and the fourth-order continuous extension follow
//! Hairer, Nørsett & Wanner, *Solving ODEs I*, and their code `dopri5.f`. The error norm is
//! the RMS of the local error scaled by `atol + rtol·max(|x_old|, |x_new|)`.
//!
//! Event functions are evaluated at the end of each accepted step; a sign change in the
//! requested direction is located on the dense output by the Illinois variant of regula
//! falsi to `event_tolerance` in time, and the integrator stops exactly there.

use super::locate::{initial_step, power_start, restart_step, step_limit, EventTracker};
use super::{AdaptiveOptions, EventFunctions, IntegrateError, OdeSystem, StepOutcome};

/// ln 10⁻⁴: the floor of the error norm the step controller's memory keeps.
const LN_ERR_FLOOR: f64 = -9.210_340_371_976_182;

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Work counters, pinned in tests so a change to the controller shows.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Dopri5Stats {
    pub accepted: usize,
    pub rejected: usize,
    pub evaluations: usize,
}

/// The adaptive Dormand–Prince integrator; it owns the current time and state.
pub struct Dopri5 {
    opts: AdaptiveOptions,
    n: usize,
    t: f64,
    t_end: f64,
    h: f64,
    x: Vec<f64>,
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    x_new: Vec<f64>,
    /// Dense-output coefficients of the last accepted step on [t_old, t_old + h_old], built
    /// only when something asks for them (an event crossing, a dense read).
    cont: [Vec<f64>; 5],
    dense_ready: bool,
    t_old: f64,
    h_old: f64,
    /// ln of the last accepted step's error norm (floored at 10⁻⁴), for the controller's
    /// β term.
    ln_fac_old: f64,
    k1_valid: bool,
    /// Whether the system's last evaluation was at (t, x): after an accepted step its
    /// last stage is there (first same as last).
    current: bool,
    tracker: EventTracker,
    stats: Dopri5Stats,
    /// Hairer's stiffness detection (`dopri5.f`), when asked for: accepted steps in a row
    /// with h·ρ past the stability boundary, and since the last such step.
    detect: bool,
    stiff_steps: u32,
    nonstiff_steps: u32,
}

/// h·ρ past which a step counts as held by stability. The boundary of the method's
/// stability region on the negative real axis is near 3.3 and Hairer's dopri5.f uses 3.25;
/// a step held there reads 3.0–3.3 by this estimate, so at 3.25 the count keeps being
/// cleared (on the shipped vertical drop it handed over only at 0.56 s, with the wheels
/// long off the platform).
pub(crate) const STIFF_H_RHO: f64 = 2.9;
/// Accepted steps in a row past [`STIFF_H_RHO`] before the problem is called stiff, and
/// steps under it that clear the count (Hairer's 15 and 6).
const STIFF_STEPS: u32 = 15;
const NONSTIFF_STEPS: u32 = 6;

impl Dopri5 {
    pub fn new(dim: usize, opts: AdaptiveOptions) -> Self {
        let v = || vec![0.0; dim];
        Self {
            opts,
            n: dim,
            t: 0.0,
            t_end: 0.0,
            h: 0.0,
            x: v(),
            k: [v(), v(), v(), v(), v(), v(), v()],
            tmp: v(),
            x_new: v(),
            cont: [v(), v(), v(), v(), v()],
            dense_ready: false,
            t_old: 0.0,
            h_old: 0.0,
            ln_fac_old: LN_ERR_FLOOR,
            k1_valid: false,
            current: false,
            tracker: EventTracker::default(),
            stats: Dopri5Stats::default(),
            detect: false,
            stiff_steps: 0,
            nonstiff_steps: 0,
        }
    }

    /// Turns Hairer's stiffness detection on or off (off by default) and clears its count.
    pub(crate) fn detect_stiffness(&mut self, on: bool) {
        self.detect = on;
        self.stiff_steps = 0;
        self.nonstiff_steps = 0;
    }

    /// Whether the last [`STIFF_STEPS`] accepted steps were all held by stability: h·ρ past
    /// [`STIFF_H_RHO`], with ρ = ‖f(x₁) − f(x̃₆)‖ / ‖x₁ − x̃₆‖ from the step's last two
    /// stages, both at t + h (Hairer & Wanner, *Solving ODEs II*, IV.2).
    pub(crate) fn is_stiff(&self) -> bool {
        self.stiff_steps >= STIFF_STEPS
    }

    /// h·ρ at the present point, with ρ the spectral radius of ∂f/∂x over the first `nd`
    /// states estimated by `iterations` matrix-free power iterations (each one derivative
    /// evaluation, J·v by a forward difference from f(t, x)), in the error-weighted norm,
    /// from a fixed start with a part along every eigenvector; h is the last accepted step.
    /// Hairer's estimate from the stages sees a stiff mode only while it is excited; this
    /// one sees it whenever it holds the step. Call after an accepted step; the system's
    /// last evaluation is then no longer at the present point.
    pub(crate) fn probe_h_rho<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, nd: usize, iterations: usize) -> f64 {
        let (n, t) = (self.n, self.t);
        if !self.k1_valid {
            sys.rhs(t, &self.x, &mut self.k[0]);
            self.stats.evaluations += 1;
            self.k1_valid = true;
        }
        let nd = nd.min(n);
        let [f0, u, w, ..] = &mut self.k;
        // k[1], k[2] are free between steps: u the direction, w the perturbed derivative.
        for (i, ui) in u[..n].iter_mut().enumerate() {
            *ui = if i < nd { power_start(i) } else { 0.0 };
        }
        let scale = |i: usize, x: &[f64]| self.opts.atol + self.opts.rtol * x[i].abs();
        let mut norm_u = (0..nd).map(|i| u[i] * u[i]).sum::<f64>().sqrt();
        let (mut log_sum, mut counted) = (0.0, 0usize);
        for it in 0..iterations {
            for i in 0..n {
                self.tmp[i] = self.x[i] + if i < nd { scale(i, &self.x) * u[i] / norm_u } else { 0.0 };
            }
            sys.rhs(t, &self.tmp, w);
            self.stats.evaluations += 1;
            let mut norm = 0.0;
            for i in 0..nd {
                u[i] = (w[i] - f0[i]) / scale(i, &self.x);
                norm += u[i] * u[i];
            }
            norm_u = norm.sqrt();
            if !(norm_u > 0.0 && norm_u.is_finite()) {
                self.current = false;
                return if norm_u == 0.0 { 0.0 } else { f64::INFINITY };
            }
            if 2 * it >= iterations {
                log_sum += norm_u.ln();
                counted += 1;
            }
        }
        self.current = false;
        self.h_old * (log_sum / counted.max(1) as f64).exp()
    }

    /// Restarts at (t0, x0) with the step `h` (a hand-over from another integrator).
    pub(crate) fn take_over<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(
        &mut self,
        sys: &mut S,
        events: &mut E,
        t0: f64,
        x0: &[f64],
        t_end: f64,
        h: f64,
    ) {
        self.place(sys, events, t0, x0, t_end, Some(h));
        self.stiff_steps = 0;
        self.nonstiff_steps = 0;
    }

    /// Starts (or restarts) at (t0, x0), integrating towards t_end.
    pub fn init<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(
        &mut self,
        sys: &mut S,
        events: &mut E,
        t0: f64,
        x0: &[f64],
        t_end: f64,
    ) {
        self.place(sys, events, t0, x0, t_end, None);
    }

    /// Restarts at (t0, x0) as [`Dopri5::init`] does, but with the step size the controller
    /// had reached (within the new interval) instead of a fresh estimate: a restart after
    /// an input jump — a sampled controller's output, say — costs one evaluation, the
    /// first stage at the restart point, which the outputs then read.
    pub fn resume<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(
        &mut self,
        sys: &mut S,
        events: &mut E,
        t0: f64,
        x0: &[f64],
        t_end: f64,
    ) {
        let h = (self.h > 0.0).then_some(self.h);
        self.place(sys, events, t0, x0, t_end, h);
    }

    /// Sets the integrator at (t0, x0) towards t_end with its first stage evaluated, and
    /// the step size `h` (capped to the interval), or a fresh estimate when none.
    fn place<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(
        &mut self,
        sys: &mut S,
        events: &mut E,
        t0: f64,
        x0: &[f64],
        t_end: f64,
        h: Option<f64>,
    ) {
        self.t = t0;
        self.t_end = t_end;
        self.x.copy_from_slice(x0);
        sys.rhs(t0, &self.x, &mut self.k[0]);
        self.stats.evaluations += 1;
        self.k1_valid = true;
        let h_max = self.h_max();
        let (k0, rest) = self.k.split_at_mut(1);
        let (h, estimated) = restart_step(h, &self.opts, h_max, || {
            initial_step(sys, &self.opts, 5, h_max, t0, &self.x, &k0[0], &mut self.tmp, &mut rest[0])
        });
        self.h = h;
        self.stats.evaluations += estimated as usize;
        self.current = !estimated;
        self.tracker.start(events, t0, &self.x);
        self.ln_fac_old = LN_ERR_FLOOR;
    }

    /// Makes the system's last evaluation be at the present point.
    pub fn refresh<S: OdeSystem + ?Sized>(&mut self, sys: &mut S) {
        if !self.current {
            sys.rhs(self.t, &self.x, &mut self.k[0]);
            self.stats.evaluations += 1;
            self.k1_valid = true;
            self.current = true;
        }
    }

    /// The end of the interval being integrated.
    pub fn end_time(&self) -> f64 {
        self.t_end
    }

    pub fn time(&self) -> f64 {
        self.t
    }
    pub fn state(&self) -> &[f64] {
        &self.x
    }
    pub fn stats(&self) -> Dopri5Stats {
        self.stats
    }
    /// The step size the controller proposes next.
    pub fn next_step(&self) -> f64 {
        self.h
    }

    fn h_max(&self) -> f64 {
        step_limit(&self.opts, self.t, self.t_end)
    }

    /// The last accepted step's interval [t_old, t_old + h_old], once there is one.
    pub fn dense_span(&self) -> Option<(f64, f64)> {
        (self.stats.accepted > 0 && self.h_old > 0.0).then_some((self.t_old, self.t_old + self.h_old))
    }

    /// The dense-output state at time `t` inside the last accepted step (call before the
    /// next step).
    pub fn dense(&mut self, t: f64, out: &mut [f64]) {
        self.build_dense();
        self.dense_at(t, out);
    }

    /// Hairer's continuous-extension coefficients of the last accepted step, from its
    /// stages: after the step's first-same-as-last swap, `x_new` holds the step's start,
    /// `x` its end, `k[0]` its last stage and `k[6]` its first.
    fn build_dense(&mut self) {
        if self.dense_ready {
            return;
        }
        let n = self.n;
        let h = self.h_old;
        let (x, x_new) = (&self.x_new[..n], &self.x[..n]);
        let [k7, _, k3, k4, k5, k6, k1] = &self.k;
        let (a1, a3, a4, a5, a6, a7) = (&k1[..n], &k3[..n], &k4[..n], &k5[..n], &k6[..n], &k7[..n]);
        let [c0, c1, c2, c3, c4] = &mut self.cont;
        let (c0, c1, c2, c3, c4) = (&mut c0[..n], &mut c1[..n], &mut c2[..n], &mut c3[..n], &mut c4[..n]);
        for i in 0..n {
            let ydiff = x_new[i] - x[i];
            let bspl = h * a1[i] - ydiff;
            c0[i] = x[i];
            c1[i] = ydiff;
            c2[i] = bspl;
            c3[i] = ydiff - h * a7[i] - bspl;
            c4[i] = h * (D1 * a1[i] + D3 * a3[i] + D4 * a4[i] + D5 * a5[i] + D6 * a6[i] + D7 * a7[i]);
        }
        self.dense_ready = true;
    }

    fn dense_at(&self, t: f64, out: &mut [f64]) {
        debug_assert!(self.dense_ready);
        dense_eval(&self.cont, self.t_old, self.h_old, t, out);
    }

    /// One accepted step (retrying rejected ones), or the located event, or the end.
    pub fn step<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(
        &mut self,
        sys: &mut S,
        events: &mut E,
    ) -> Result<StepOutcome, IntegrateError> {
        let n = self.n;
        if self.t >= self.t_end {
            return Ok(StepOutcome::Finished);
        }
        if !self.k1_valid {
            sys.rhs(self.t, &self.x, &mut self.k[0]);
            self.stats.evaluations += 1;
            self.k1_valid = true;
        }
        self.current = false;
        let beta = 0.04;
        let expo1 = 0.2 - beta * 0.75;
        let mut rejected = false;
        loop {
            if self.stats.accepted + self.stats.rejected >= self.opts.max_steps {
                return Err(IntegrateError::TooManySteps { time: self.t, limit: self.opts.max_steps });
            }
            let mut h = self.h.min(self.h_max());
            let last = self.t + 1.01 * h >= self.t_end;
            if last {
                h = self.t_end - self.t;
            }
            if h.abs() <= 1e-14 * self.t.abs().max(1.0) {
                if last {
                    // The end lies a roundoff-sized interval ahead (an event or a sample
                    // located just short of it): one Euler step, whose error h²·|ẍ|/2 is far
                    // below any tolerance, reaches it, where a step this short is refused.
                    for (xi, fi) in self.x.iter_mut().zip(&self.k[0]) {
                        *xi += h * fi;
                    }
                    self.t = self.t_end;
                    self.k1_valid = false;
                    self.current = false;
                    self.dense_ready = false;
                    return Ok(StepOutcome::Finished);
                }
                return Err(IntegrateError::StepSizeTooSmall { time: self.t, h });
            }
            let t = self.t;
            let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
            // Slices of the known length n, so the loops carry no bounds checks.
            let x = &self.x[..n];
            let tmp = &mut self.tmp[..n];
            let x_new = &mut self.x_new[..n];
            {
                let a1 = &k1[..n];
                for i in 0..n {
                    tmp[i] = x[i] + h * A21 * a1[i];
                }
            }
            sys.rhs(t + C2 * h, tmp, k2);
            {
                let (a1, a2) = (&k1[..n], &k2[..n]);
                for i in 0..n {
                    tmp[i] = x[i] + h * (A31 * a1[i] + A32 * a2[i]);
                }
            }
            sys.rhs(t + C3 * h, tmp, k3);
            {
                let (a1, a2, a3) = (&k1[..n], &k2[..n], &k3[..n]);
                for i in 0..n {
                    tmp[i] = x[i] + h * (A41 * a1[i] + A42 * a2[i] + A43 * a3[i]);
                }
            }
            sys.rhs(t + C4 * h, tmp, k4);
            {
                let (a1, a2, a3, a4) = (&k1[..n], &k2[..n], &k3[..n], &k4[..n]);
                for i in 0..n {
                    tmp[i] = x[i] + h * (A51 * a1[i] + A52 * a2[i] + A53 * a3[i] + A54 * a4[i]);
                }
            }
            sys.rhs(t + C5 * h, tmp, k5);
            {
                let (a1, a2, a3, a4, a5) = (&k1[..n], &k2[..n], &k3[..n], &k4[..n], &k5[..n]);
                for i in 0..n {
                    tmp[i] = x[i] + h * (A61 * a1[i] + A62 * a2[i] + A63 * a3[i] + A64 * a4[i] + A65 * a5[i]);
                }
            }
            sys.rhs(t + h, tmp, k6);
            {
                let (a1, a3, a4, a5, a6) = (&k1[..n], &k3[..n], &k4[..n], &k5[..n], &k6[..n]);
                for i in 0..n {
                    x_new[i] = x[i] + h * (A71 * a1[i] + A73 * a3[i] + A74 * a4[i] + A75 * a5[i] + A76 * a6[i]);
                }
            }
            sys.rhs(t + h, x_new, k7);
            self.stats.evaluations += 6;
            let mut err = 0.0;
            let mut finite = true;
            {
                let (a1, a3, a4, a5, a6, a7) = (&k1[..n], &k3[..n], &k4[..n], &k5[..n], &k6[..n], &k7[..n]);
                for i in 0..n {
                    let e = h * (E1 * a1[i] + E3 * a3[i] + E4 * a4[i] + E5 * a5[i] + E6 * a6[i] + E7 * a7[i]);
                    let sk = self.opts.atol + self.opts.rtol * x[i].abs().max(x_new[i].abs());
                    err += (e / sk).powi(2);
                    finite &= x_new[i].is_finite();
                }
            }
            if !finite {
                return Err(IntegrateError::NonFinite { time: t + h });
            }
            let err = (err / n as f64).sqrt();
            // Hairer's controller, err^(1/5 − 3β/4) over the last accepted step's err^β,
            // through one logarithm and one exponential a step in place of two powers (a
            // power took 3 % of a drop study's time).
            let ln_err = err.ln();
            if err <= 1.0 {
                if self.detect {
                    // tmp holds the sixth stage's argument x̃₆, k6 = f(x̃₆), k7 = f(x₁).
                    let (mut num, mut den) = (0.0, 0.0);
                    for i in 0..n {
                        num += (k7[i] - k6[i]).powi(2);
                        den += (x_new[i] - tmp[i]).powi(2);
                    }
                    if den > 0.0 && h * (num / den).sqrt() > STIFF_H_RHO {
                        self.stiff_steps += 1;
                        self.nonstiff_steps = 0;
                    } else {
                        self.nonstiff_steps += 1;
                        if self.nonstiff_steps >= NONSTIFF_STEPS {
                            self.stiff_steps = 0;
                        }
                    }
                }
                // Accept; the dense output is built only if an event needs it.
                let fac = ((expo1 * ln_err - beta * self.ln_fac_old).exp() / 0.9).clamp(0.1, 5.0);
                self.ln_fac_old = ln_err.max(LN_ERR_FLOOR);
                self.dense_ready = false;
                self.t_old = t;
                self.h_old = h;
                self.stats.accepted += 1;
                // FSAL: k7 at the new point is the next step's k1.
                std::mem::swap(k1, k7);
                std::mem::swap(&mut self.x, &mut self.x_new);
                self.t = if last { self.t_end } else { t + h };
                self.current = true;
                // No growth straight after a rejection (as Hairer's DOPRI5): where a stiff
                // mode holds the step to the stability limit, growing again at once is
                // rejected again. On the shipped 6-DOF touchdown a quarter fewer
                // rejections and 5 % fewer evaluations.
                self.h = if rejected { h / fac.max(1.0) } else { h / fac };
                if !events.is_empty() && self.tracker.crossed(events, t + h, &self.x) {
                    self.build_dense();
                    let (te, index) = self.tracker.locate(events, t, t + h, self.opts.event_tolerance, |tc, out| {
                        dense_eval(&self.cont, self.t_old, self.h_old, tc, out)
                    });
                    let mut xe = std::mem::take(&mut self.tmp);
                    self.dense_at(te, &mut xe);
                    self.x.copy_from_slice(&xe);
                    self.tmp = xe;
                    self.t = te;
                    self.k1_valid = false;
                    self.current = false;
                    self.tracker.restart_past(events, te, &self.x, index);
                    return Ok(StepOutcome::Event { t: te, index });
                }
                return Ok(if last { StepOutcome::Finished } else { StepOutcome::Step });
            }
            self.h = h / ((expo1 * ln_err).exp() / 0.9).min(5.0);
            self.stats.rejected += 1;
            rejected = true;
        }
    }

    /// Integrates to t_end without events; returns the final state in `x`.
    pub fn solve<S: OdeSystem + ?Sized>(
        sys: &mut S,
        t0: f64,
        x: &mut [f64],
        t_end: f64,
        opts: AdaptiveOptions,
    ) -> Result<Dopri5Stats, IntegrateError> {
        let mut d = Dopri5::new(x.len(), opts);
        let mut none = super::NoEvents;
        d.init(sys, &mut none, t0, x, t_end);
        while d.step(sys, &mut none)? != StepOutcome::Finished {}
        x.copy_from_slice(&d.x);
        Ok(d.stats)
    }
}

/// The continuous extension of the step [t_old, t_old + h_old] at t.
fn dense_eval(cont: &[Vec<f64>; 5], t_old: f64, h_old: f64, t: f64, out: &mut [f64]) {
    let theta = (t - t_old) / h_old;
    let th1 = 1.0 - theta;
    for i in 0..out.len() {
        out[i] = cont[0][i] + theta * (cont[1][i] + th1 * (cont[2][i] + theta * (cont[3][i] + th1 * cont[4][i])));
    }
}

#[cfg(test)]
mod tests {
    use super::super::rk4::tests::{burden_faires_error_held, cosine_crossings, Oscillator};
    use super::super::OdeSystem;
    use super::*;

    /// The Arenstorf orbit (Hairer I, II.0): a restricted three-body problem whose
    /// solution is periodic with period T = 17.0652165601579625588917206249.
    struct Arenstorf;
    impl OdeSystem for Arenstorf {
        fn dim(&self) -> usize {
            4
        }
        fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
            let mu = 0.012277471;
            let mup = 1.0 - mu;
            let d1 = ((y[0] + mu).powi(2) + y[1] * y[1]).powf(1.5);
            let d2 = ((y[0] - mup).powi(2) + y[1] * y[1]).powf(1.5);
            f[0] = y[2];
            f[1] = y[3];
            f[2] = y[0] + 2.0 * y[3] - mup * (y[0] + mu) / d1 - mu * (y[0] - mup) / d2;
            f[3] = y[1] - 2.0 * y[2] - mup * y[1] / d1 - mu * y[1] / d2;
        }
    }
    const ARENSTORF_T: f64 = 17.0652165601579625588917206249;
    const ARENSTORF_Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.00158510637908252240537862224];

    /// After one period the orbit closes on its start; the global error falls with the
    /// tolerance. The work counts reproduce Hairer's `dopri5.f` driver output for this
    /// problem at rtol = atol = 1e-7 exactly — fcn = 1442, accpt = 216, rejct = 24 — so a
    /// change to the controller or the coefficients shows here first.
    #[test]
    fn arenstorf_orbit_closes_with_pinned_step_counts() {
        let opts = AdaptiveOptions { rtol: 1e-7, atol: 1e-7, ..Default::default() };
        let mut y = ARENSTORF_Y0;
        let stats = Dopri5::solve(&mut Arenstorf, 0.0, &mut y, ARENSTORF_T, opts).unwrap();
        let err = ((y[0] - ARENSTORF_Y0[0]).powi(2) + y[1].powi(2)).sqrt();
        assert!(err < 2e-3, "closure error {err}");
        assert_eq!(stats, PINNED_ARENSTORF, "step counts changed: {stats:?}");
        let mut y = ARENSTORF_Y0;
        let tight = AdaptiveOptions { rtol: 1e-10, atol: 1e-10, ..Default::default() };
        Dopri5::solve(&mut Arenstorf, 0.0, &mut y, ARENSTORF_T, tight).unwrap();
        let err_tight = ((y[0] - ARENSTORF_Y0[0]).powi(2) + y[1].powi(2)).sqrt();
        assert!(err_tight < err / 50.0, "{err_tight} vs {err}");
    }
    /// An interval left at the end that is shorter than the smallest step (an event or a
    /// controller sample located 2e-14 s before an 8 s end) is closed, not refused as a
    /// step too small: both adaptive integrators reach the end, the state moved by the
    /// derivative times the interval.
    #[test]
    fn a_roundoff_sized_last_interval_finishes() {
        let (t0, t_end) = (8.0 - 2e-14, 8.0);
        let x0 = [1.0, 0.5];
        let opts = AdaptiveOptions::default();
        let mut sys = Oscillator { omega: 3.0 };
        let mut dp = Dopri5::new(2, opts);
        dp.init(&mut sys, &mut super::super::NoEvents, t0, &x0, t_end);
        assert_eq!(dp.step(&mut sys, &mut super::super::NoEvents), Ok(StepOutcome::Finished));
        assert_eq!(dp.time(), t_end);
        let mut ros = super::super::Rosenbrock::new(2, opts);
        ros.init(&mut sys, &mut super::super::NoEvents, t0, &x0, t_end);
        assert_eq!(ros.step(&mut sys, &mut super::super::NoEvents), Ok(StepOutcome::Finished));
        assert_eq!(ros.time(), t_end);
        for x in [dp.state(), ros.state()] {
            let h = t_end - t0;
            assert!((x[0] - (1.0 + h * 0.5)).abs() < 1e-15 && (x[1] - (0.5 - h * 9.0)).abs() < 1e-15, "{x:?}");
        }
    }

    const PINNED_ARENSTORF: Dopri5Stats = Dopri5Stats { accepted: 216, rejected: 24, evaluations: 1442 };

    /// Fifth order: with the steps fixed (rtol huge so every step is accepted), halving
    /// the step divides the global error by about 2⁵.
    #[test]
    fn observed_order_is_five() {
        let err = |n| burden_faires_error_held(n, |o| Dopri5::new(1, o));
        let p = (err(10) / err(20)).log2();
        assert!((p - 5.0).abs() < 0.3, "order {p}");
    }

    /// Dense output is fourth-order accurate between steps: on the oscillator its error
    /// anywhere in the interval is of the order of the tolerance.
    #[test]
    fn dense_output_tracks_exact_solution() {
        let mut sys = Oscillator { omega: 1.0 };
        let opts = AdaptiveOptions { rtol: 1e-9, atol: 1e-9, ..Default::default() };
        let mut d = Dopri5::new(2, opts);
        let mut none = super::super::NoEvents;
        d.init(&mut sys, &mut none, 0.0, &[1.0, 0.0], 10.0);
        let mut worst: f64 = 0.0;
        let mut out = [0.0; 2];
        while d.step(&mut sys, &mut none).unwrap() != StepOutcome::Finished {
            for k in 1..10 {
                let t = d.t_old + d.h_old * k as f64 / 10.0;
                d.dense(t, &mut out);
                worst = worst.max((out[0] - t.cos()).abs());
            }
        }
        assert!(worst < 1e-7, "dense error {worst}");
    }

    /// x = cos t falls through zero at π/2 and rises through it at 3π/2; both are located
    /// to 1e-8 with the right direction and index.
    #[test]
    fn locates_zero_crossings_with_direction() {
        let opts = AdaptiveOptions { rtol: 1e-10, atol: 1e-12, event_tolerance: 1e-12, ..Default::default() };
        let found = cosine_crossings(Dopri5::new(2, opts));
        assert_eq!(found.len(), 2, "{found:?}");
        assert!((found[0].0 - std::f64::consts::FRAC_PI_2).abs() < 1e-8 && found[0].1 == 0);
        assert!((found[1].0 - 1.5 * std::f64::consts::PI).abs() < 1e-8 && found[1].1 == 1);
    }
}
