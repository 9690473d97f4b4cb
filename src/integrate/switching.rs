//! Dormand–Prince with automatic switching to the Rosenbrock–W method where the problem is
//! stiff, and back where it is not: the idea of Petzold's LSODA (Adams ⇄ BDF), with
//! Hairer's stiffness detection of `dopri5.f` on the explicit side.
//!
//! A landing gear is stiff only in some phases. While the tyre is on the ground the steps
//! are set by accuracy; once a wheel is off the ground, the unsprung mass hangs on the
//! strut's recoil orifice, friction and extension stop, with an eigenvalue of −600 to
//! −1 400 s⁻¹, and Dormand–Prince is held to its stability limit (h·|λ| ≈ 3.3, 2–5 ms)
//! whatever its tolerance. So:
//!
//! - **explicit → stiff**: Dormand–Prince estimates h·ρ from its last two stages at every
//!   accepted step; after 15 steps in a row past 2.9 (Hairer's rule, at 3.25) the Rosenbrock
//!   method takes over at the present point, with the step Dormand–Prince had reached and a
//!   fresh Jacobian;
//! - **stiff → explicit**: at every Jacobian the Rosenbrock method estimates its spectral
//!   radius ρ (power iteration); once the step it proposes is under [`BACK_H_RHO`]/ρ —
//!   Dormand–Prince could take it stably, and a Dormand–Prince step of that length is
//!   the cheaper — for [`BACK_STEPS`] accepted steps in a row, Dormand–Prince takes over
//!   again.
//!
//! Both use the same tolerances; events and contacts are located by whichever is running.
//! The switches depend on the computed numbers only, so a case gives the same bits on any
//! thread.

use super::dopri5::STIFF_H_RHO;
use super::{AdaptiveOptions, Dopri5, EventFunctions, IntegrateError, OdeSystem, Rosenbrock, StepOutcome, Stepper};

/// h·ρ under which the stiff method's proposed step counts as one Dormand–Prince could
/// take stably (its stability boundary on the negative real axis is near 3.3).
pub const BACK_H_RHO: f64 = STIFF_H_RHO;
/// What a stiff step costs against an explicit one, for `nd` states that feed back: the
/// step's gain in length must pay for it. A Dormand–Prince step takes about 6.5 derivative
/// evaluations (rejections included); a Rosenbrock step four, a Jacobian's nd every 40
/// steps, four solves of 2·nd² and about half a factorisation of ⅔·nd³ flops — with a
/// derivative evaluation near 170 instructions a state (callgrind on the shipped 12-state
/// drop and 51-state 6-DOF touchdown). So 0.9 for the drop, 2.4 for the whole aircraft.
fn stiff_cost(nd: usize) -> f64 {
    let n = nd as f64;
    ((4.0 + n / 40.0 + 0.09 * n + 0.0022 * n * n) / 6.5).max(1.0)
}

/// Accepted stiff steps in a row under [`BACK_H_RHO`] before the explicit method takes over.
const BACK_STEPS: u32 = 3;
/// h·ρ of the probe past which Dormand–Prince's step counts as held by stability.
const PROBE_H_RHO: f64 = 2.5;
/// Accepted explicit steps between probes, at first; doubled (up to [`PROBE_MAX`]) after
/// each stiff phase whose steps were not [`GAIN`] times the explicit one on average, reset
/// after one that was.
const PROBE_EVERY: usize = 40;
const PROBE_MAX: usize = 1280;
const GAIN: f64 = 1.5;
/// Power iterations of a probe (each one derivative evaluation).
const PROBE_ITERATIONS: usize = 8;

/// Which integrator is running.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Explicit,
    Stiff,
}

/// Work counters of a switching run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SwitchingStats {
    pub accepted: usize,
    pub evaluations: usize,
    /// Hand-overs to the stiff method, and back.
    pub to_stiff: usize,
    pub to_explicit: usize,
    /// Accepted steps taken by the stiff method.
    pub stiff_steps: usize,
}

/// The switching stepper: owns both integrators; the running one owns time and state.
pub struct Switching {
    dp: Dopri5,
    ros: Rosenbrock,
    mode: Mode,
    t_end: f64,
    back_steps: u32,
    to_stiff: usize,
    to_explicit: usize,
    /// Explicit steps since the last probe, and the probe interval.
    since_probe: usize,
    probe_every: usize,
    /// At the last hand-over to the stiff method: its time, the explicit step, and the stiff
    /// method's accepted steps then.
    stiff_from: (f64, f64, usize),
    /// [`stiff_cost`] of the problem.
    cost: f64,
}

impl Switching {
    /// Both methods with `opts`, the stiff one with the absolute tolerance `stiff_atol`.
    pub fn new(dim: usize, opts: AdaptiveOptions, stiff_atol: f64) -> Self {
        let mut dp = Dopri5::new(dim, opts);
        dp.detect_stiffness(true);
        let mut ros = Rosenbrock::new(dim, AdaptiveOptions { atol: stiff_atol, ..opts });
        ros.track_spectral_radius(true);
        Self {
            dp,
            ros,
            mode: Mode::Explicit,
            t_end: 0.0,
            back_steps: 0,
            to_stiff: 0,
            to_explicit: 0,
            since_probe: 0,
            probe_every: PROBE_EVERY,
            stiff_from: (0.0, 0.0, 0),
            cost: 1.0,
        }
    }

    pub fn stats(&self) -> SwitchingStats {
        let (d, r) = (self.dp.stats(), self.ros.stats());
        SwitchingStats {
            accepted: d.accepted + r.accepted,
            evaluations: d.evaluations + r.evaluations,
            to_stiff: self.to_stiff,
            to_explicit: self.to_explicit,
            stiff_steps: r.accepted,
        }
    }

    /// Every so many explicit steps: whether a probe of the spectral radius finds the
    /// explicit step held by stability.
    fn probe<S: OdeSystem + ?Sized>(&mut self, sys: &mut S) -> bool {
        self.since_probe += 1;
        if self.since_probe < self.probe_every {
            return false;
        }
        self.since_probe = 0;
        let nd = sys.feedback_dim();
        self.dp.probe_h_rho(sys, nd, PROBE_ITERATIONS) > PROBE_H_RHO
    }

    /// Hands the present point to the other integrator when the running one says so.
    fn switch<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(&mut self, sys: &mut S, events: &mut E) {
        let to_stiff = self.mode == Mode::Explicit && (self.dp.is_stiff() || self.probe(sys));
        match self.mode {
            Mode::Explicit if to_stiff => {
                let (t, h) = (self.dp.time(), self.dp.next_step());
                self.stiff_from = (t, h, self.ros.stats().accepted);
                self.ros.take_over(sys, events, t, self.dp.state(), self.t_end, h);
                self.mode = Mode::Stiff;
                self.back_steps = 0;
                self.to_stiff += 1;
            }
            Mode::Stiff if self.back_steps >= BACK_STEPS => {
                let t = self.ros.time();
                // The step Dormand–Prince may take stably, at most the one the stiff
                // method proposed.
                let h = self.ros.next_step().min(BACK_H_RHO * self.ros.next_step() / self.ros.h_rho().max(f64::MIN_POSITIVE));
                self.dp.take_over(sys, events, t, self.ros.state(), self.t_end, h);
                self.mode = Mode::Explicit;
                self.to_explicit += 1;
                // Was the stiff phase worth it? If not, probe less often.
                let (t0, h0, n0) = self.stiff_from;
                let mean = (t - t0) / (self.ros.stats().accepted - n0).max(1) as f64;
                self.probe_every = if mean >= GAIN * self.cost * h0 { PROBE_EVERY } else { (2 * self.probe_every).min(PROBE_MAX) };
                self.since_probe = 0;
            }
            _ => {}
        }
    }
}

impl Stepper for Switching {
    const EXACT_STOPS: bool = true;

    fn start<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(&mut self, sys: &mut S, events: &mut E, t: f64, x: &[f64], t_end: f64) {
        self.t_end = t_end;
        self.mode = Mode::Explicit;
        self.dp.detect_stiffness(true);
        self.since_probe = 0;
        self.probe_every = PROBE_EVERY;
        self.cost = stiff_cost(sys.feedback_dim().min(x.len()));
        self.dp.init(sys, events, t, x, t_end);
    }

    fn resume<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(&mut self, sys: &mut S, events: &mut E, t: f64, x: &[f64], t_end: f64) {
        self.t_end = t_end;
        match self.mode {
            Mode::Explicit => self.dp.resume(sys, events, t, x, t_end),
            Mode::Stiff => self.ros.resume(sys, events, t, x, t_end),
        }
    }

    fn evaluate_current<S: OdeSystem + ?Sized>(&mut self, sys: &mut S) {
        match self.mode {
            Mode::Explicit => self.dp.refresh(sys),
            Mode::Stiff => self.ros.refresh(sys),
        }
    }

    fn advance<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(
        &mut self,
        sys: &mut S,
        events: &mut E,
    ) -> Result<StepOutcome, IntegrateError> {
        self.switch(sys, events);
        match self.mode {
            Mode::Explicit => self.dp.step(sys, events),
            Mode::Stiff => {
                let outcome = self.ros.step(sys, events)?;
                if self.ros.h_rho() < BACK_H_RHO * self.cost {
                    self.back_steps += 1;
                } else {
                    self.back_steps = 0;
                }
                Ok(outcome)
            }
        }
    }

    fn time(&self) -> f64 {
        match self.mode {
            Mode::Explicit => self.dp.time(),
            Mode::Stiff => self.ros.time(),
        }
    }
    fn state(&self) -> &[f64] {
        match self.mode {
            Mode::Explicit => self.dp.state(),
            Mode::Stiff => self.ros.state(),
        }
    }
    fn at_end(&self) -> bool {
        self.time() >= self.t_end
    }
    fn steps(&self) -> usize {
        self.stats().accepted
    }
    fn evaluations(&self) -> usize {
        self.stats().evaluations
    }
}

#[cfg(test)]
mod tests {
    use super::super::rk4::tests::Oscillator;
    use super::super::{Dopri5, NoEvents};
    use super::*;

    /// A slow oscillator (ω = 1 rad/s) beside a first-order mode whose rate a(t) =
    /// 1000·e^(−t) s⁻¹ decays from stiff to slow: the exact solution is y₀ =
    /// exp(−1000·(1 − e^(−t))), y₁ = cos t, y₂ = −sin t.
    struct Fading;
    impl OdeSystem for Fading {
        fn dim(&self) -> usize {
            3
        }
        fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
            f[0] = -1000.0 * (-t).exp() * y[0];
            f[1] = y[2];
            f[2] = -y[1];
        }
    }

    fn run<S: Stepper>(mut s: S, t_end: f64) -> (S, Vec<f64>) {
        let mut sys = Fading;
        s.start(&mut sys, &mut NoEvents, 0.0, &[1.0, 1.0, 0.0], t_end);
        while s.advance(&mut sys, &mut NoEvents).unwrap() != StepOutcome::Finished {}
        let x = s.state().to_vec();
        (s, x)
    }

    fn opts() -> AdaptiveOptions {
        AdaptiveOptions { rtol: 1e-6, atol: 1e-8, ..Default::default() }
    }

    /// While the mode is stiff (h·|a| past Dormand–Prince's stability boundary) the stiff
    /// method takes over; once a(t) has decayed, Dormand–Prince takes over again. The end
    /// state matches the closed form to the tolerance, in fewer evaluations than
    /// Dormand–Prince alone.
    #[test]
    fn hands_over_while_stiff_and_back_after() {
        let t_end = 8.0;
        let (sw, x) = run(Switching::new(3, opts(), 1e-8), t_end);
        let st = sw.stats();
        assert!(st.to_stiff >= 1 && st.to_explicit >= 1, "{st:?}");
        assert!(st.stiff_steps > 0 && st.stiff_steps < st.accepted, "{st:?}");
        let exact = [(-1000.0 * (1.0 - (-t_end).exp())).exp(), t_end.cos(), -t_end.sin()];
        for (a, b) in x.iter().zip(exact) {
            assert!((a - b).abs() < 1e-4 * b.abs().max(1.0), "{a} vs {b}");
        }
        let (dp, _) = run(Dopri5::new(3, opts()), t_end);
        assert!(
            3 * st.evaluations < 2 * dp.stats().evaluations,
            "switching {} against Dormand–Prince {}",
            st.evaluations,
            dp.stats().evaluations
        );
    }

    /// A problem that is never stiff is integrated by Dormand–Prince alone, to the same bits
    /// (the probes evaluate the derivative but change no step).
    #[test]
    fn a_non_stiff_problem_stays_explicit_to_the_bit() {
        let mut sys = Oscillator { omega: 1.0 };
        let mut a = Switching::new(2, opts(), 1e-8);
        let mut b = Dopri5::new(2, opts());
        a.start(&mut sys, &mut NoEvents, 0.0, &[1.0, 0.0], 20.0);
        Stepper::start(&mut b, &mut sys, &mut NoEvents, 0.0, &[1.0, 0.0], 20.0);
        while a.advance(&mut sys, &mut NoEvents).unwrap() != StepOutcome::Finished {}
        while Stepper::advance(&mut b, &mut sys, &mut NoEvents).unwrap() != StepOutcome::Finished {}
        assert_eq!(a.stats().to_stiff, 0);
        assert_eq!(a.stats().accepted, b.stats().accepted);
        assert_eq!(a.state(), Stepper::state(&b));
    }

    /// The cost model: a stiff step pays for itself at once on a small system, and must be
    /// more than twice as long on a whole aircraft's 51 states.
    #[test]
    fn stiff_steps_cost_more_on_bigger_systems() {
        assert_eq!(stiff_cost(12), 1.0);
        assert!(stiff_cost(51) > 2.0 && stiff_cost(51) < 3.0, "{}", stiff_cost(51));
    }
}
