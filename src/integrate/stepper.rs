//! The stepper trait: one interface over the fixed-step and the adaptive integrators, so a
//! single driver loop runs either (diffsol's habit: the stepper says why it returned, the
//! caller owns the loop).
//!
//! Between steps the driver reads outputs from the system's scratch record, which must
//! then hold the evaluation at the stepper's present point: [`Stepper::evaluate_current`]
//! makes sure of it, at no cost when the stepper's last evaluation was already there
//! (RK4's first stage, Dormand–Prince's first-same-as-last stage).

use super::{Dopri5, EventFunctions, IntegrateError, OdeSystem, Rk4, Rosenbrock, StepOutcome};

/// A time stepper that owns its time and state.
pub trait Stepper {
    /// Whether the stepper can end a step exactly at any instant it is given as its end
    /// (the adaptive one: sampled controllers' instants then need no root finding); a
    /// fixed-step one keeps its grid and meets them at the first step past.
    const EXACT_STOPS: bool = false;
    /// (Re)starts at (t, x), integrating towards `t_end`. Call again after an input jumps,
    /// so no step straddles the discontinuity.
    fn start<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(&mut self, sys: &mut S, events: &mut E, t: f64, x: &[f64], t_end: f64);
    /// Restarts at (t, x) after an input jumped mid-run, keeping what the stepper learnt
    /// of the problem (the adaptive step size); by default the same as [`Stepper::start`].
    fn resume<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(&mut self, sys: &mut S, events: &mut E, t: f64, x: &[f64], t_end: f64) {
        self.start(sys, events, t, x, t_end);
    }
    /// Makes the system's last evaluation be at the present point (for outputs).
    fn evaluate_current<S: OdeSystem + ?Sized>(&mut self, sys: &mut S);
    /// One step, or the located event, or [`StepOutcome::Finished`] if already at the end.
    fn advance<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(
        &mut self,
        sys: &mut S,
        events: &mut E,
    ) -> Result<StepOutcome, IntegrateError>;
    fn time(&self) -> f64;
    fn state(&self) -> &[f64];
    /// Whether the end time has been reached.
    fn at_end(&self) -> bool;
    /// The last accepted step's interval, where the stepper has a continuous extension
    /// over it that [`Stepper::dense_state`] reads (Dormand–Prince); none by default.
    fn dense_span(&self) -> Option<(f64, f64)> {
        None
    }
    /// The state at `t` inside [`Stepper::dense_span`], by the continuous extension.
    fn dense_state(&mut self, _t: f64, _out: &mut [f64]) {
        unreachable!("a stepper without a dense span has no dense state")
    }
    /// Accepted steps so far.
    fn steps(&self) -> usize;
    /// Derivative evaluations so far.
    fn evaluations(&self) -> usize;
}

/// RK4 with a fixed step: the interval is cut into equal steps no longer than `step`.
pub struct FixedStep {
    rk: Rk4,
    step: f64,
    t0: f64,
    h: f64,
    count: usize,
    i: usize,
    x: Vec<f64>,
    k1: Vec<f64>,
    k1_valid: bool,
    steps: usize,
    evaluations: usize,
}

impl FixedStep {
    pub fn new(dim: usize, step: f64) -> Self {
        Self {
            rk: Rk4::new(dim),
            step,
            t0: 0.0,
            h: step,
            count: 0,
            i: 0,
            x: vec![0.0; dim],
            k1: vec![0.0; dim],
            k1_valid: false,
            steps: 0,
            evaluations: 0,
        }
    }

    /// The number of steps an interval takes.
    pub fn step_count(duration: f64, step: f64) -> usize {
        (duration / step).round().max(1.0) as usize
    }
}

impl Stepper for FixedStep {
    fn start<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(&mut self, _sys: &mut S, _events: &mut E, t: f64, x: &[f64], t_end: f64) {
        let same_interval = self.count > 0
            && (self.t0 + self.count as f64 * self.h - t_end).abs() <= 1e-12 * t_end.abs().max(1.0)
            && (self.time() - t).abs() <= 1e-12 * t.abs().max(1.0);
        if !same_interval {
            // A fresh interval; a restart inside one keeps its step grid.
            self.t0 = t;
            self.count = Self::step_count(t_end - t, self.step);
            self.h = (t_end - t) / self.count as f64;
            self.i = 0;
        }
        self.x.copy_from_slice(x);
        self.k1_valid = false;
    }

    fn evaluate_current<S: OdeSystem + ?Sized>(&mut self, sys: &mut S) {
        if !self.k1_valid {
            sys.rhs(self.time(), &self.x, &mut self.k1);
            self.evaluations += 1;
            self.k1_valid = true;
        }
    }

    fn advance<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(
        &mut self,
        sys: &mut S,
        _events: &mut E,
    ) -> Result<StepOutcome, IntegrateError> {
        if self.at_end() {
            return Ok(StepOutcome::Finished);
        }
        self.evaluate_current(sys);
        let t = self.time();
        self.rk.step_with_k1(sys, t, &mut self.x, self.h, &self.k1);
        self.evaluations += 3;
        self.steps += 1;
        self.i += 1;
        self.k1_valid = false;
        Ok(if self.at_end() { StepOutcome::Finished } else { StepOutcome::Step })
    }

    fn time(&self) -> f64 {
        self.t0 + self.i as f64 * self.h
    }
    fn state(&self) -> &[f64] {
        &self.x
    }
    fn at_end(&self) -> bool {
        self.i >= self.count
    }
    fn steps(&self) -> usize {
        self.steps
    }
    fn evaluations(&self) -> usize {
        self.evaluations
    }
}

/// The adaptive integrators' [`Stepper`]: each owns its time, state and statistics under
/// the same inherent names (`init`, `resume`, `refresh`, `step`, `end_time`, `stats`).
macro_rules! adaptive_stepper {
    ($t:ident, dense) => {
        adaptive_stepper!($t, {
            fn dense_span(&self) -> Option<(f64, f64)> {
                $t::dense_span(self)
            }
            fn dense_state(&mut self, t: f64, out: &mut [f64]) {
                self.dense(t, out);
            }
        });
    };
    ($t:ident) => {
        adaptive_stepper!($t, {});
    };
    ($t:ident, { $($extra:item)* }) => {
        impl Stepper for $t {
            const EXACT_STOPS: bool = true;
            fn start<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(&mut self, sys: &mut S, events: &mut E, t: f64, x: &[f64], t_end: f64) {
                self.init(sys, events, t, x, t_end);
            }
            fn resume<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(&mut self, sys: &mut S, events: &mut E, t: f64, x: &[f64], t_end: f64) {
                $t::resume(self, sys, events, t, x, t_end);
            }
            fn evaluate_current<S: OdeSystem + ?Sized>(&mut self, sys: &mut S) {
                self.refresh(sys);
            }
            fn advance<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(&mut self, sys: &mut S, events: &mut E) -> Result<StepOutcome, IntegrateError> {
                self.step(sys, events)
            }
            fn time(&self) -> f64 {
                $t::time(self)
            }
            fn state(&self) -> &[f64] {
                $t::state(self)
            }
            fn at_end(&self) -> bool {
                $t::time(self) >= self.end_time()
            }
            fn steps(&self) -> usize {
                self.stats().accepted
            }
            fn evaluations(&self) -> usize {
                self.stats().evaluations
            }
            $($extra)*
        }
    };
}

adaptive_stepper!(Dopri5, dense);
adaptive_stepper!(Rosenbrock);
