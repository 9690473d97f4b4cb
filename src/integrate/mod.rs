//! Time integration: the [`OdeSystem`] trait and the integrators.
//!
//! A system writes its state derivative into a caller-owned slice; integrators own their
//! scratch buffers, allocated once in `new`, and never allocate while stepping.
//!
//! - [`Rk4`]: classical fourth-order fixed-step Runge–Kutta, the workhorse (as in the seed
//!   design: the best compromise of accuracy and run time for landing-gear dynamics).
//! - [`Dopri5`]: the adaptive Dormand–Prince 5(4) pair with Hairer's fourth-order dense
//!   output and zero-crossing event location, for problems whose time scales change a lot.
//! - [`Rosenbrock`]: the L-stable Rosenbrock–W method ROS34PW2 (order 3(2)) with a lagged
//!   finite-difference Jacobian, for stiff runs — long ground rolls, where a wheel-hop mode
//!   of a few hundred hertz holds Dormand–Prince to its stability limit, not its accuracy.
//! - [`Switching`]: Dormand–Prince that hands over to the Rosenbrock method where it
//!   detects stiffness, and takes over again where the stiffness has gone (as LSODA).
//!
//! The caller owns the loop: each `step` returns why it stopped ([`StepOutcome`]).

mod dopri5;
mod locate;
mod lu;
mod rk4;
mod rosenbrock;
mod stepper;
mod switching;

pub use dopri5::{Dopri5, Dopri5Stats};
pub use rk4::Rk4;
pub use rosenbrock::{Rosenbrock, RosenbrockStats};
pub use stepper::{FixedStep, Stepper};
pub use switching::{Switching, SwitchingStats};

/// Tolerances and limits of the adaptive integrators ([`Dopri5`], [`Rosenbrock`]).
#[derive(Debug, Clone, Copy)]
pub struct AdaptiveOptions {
    /// Relative tolerance on each state.
    pub rtol: f64,
    /// Absolute tolerance on each state (in the state's own unit).
    pub atol: f64,
    /// Largest step (s); 0 means the whole interval.
    pub h_max: f64,
    /// First step (s); 0 lets Hairer's estimate choose it.
    pub h_init: f64,
    /// Step limit before [`IntegrateError::TooManySteps`].
    pub max_steps: usize,
    /// Time tolerance (s) to which event crossings are located.
    pub event_tolerance: f64,
}

impl Default for AdaptiveOptions {
    fn default() -> Self {
        Self { rtol: 1e-6, atol: 1e-9, h_max: 0.0, h_init: 0.0, max_steps: 1_000_000, event_tolerance: 1e-10 }
    }
}

/// A first-order system dx/dt = f(t, x).
pub trait OdeSystem {
    /// Number of states.
    fn dim(&self) -> usize;
    /// Writes f(t, x) into `dxdt` (same length as `x`). Takes `&mut self` so a system may
    /// keep scratch values of the last evaluation (forces, kinematics) for its outputs.
    fn rhs(&mut self, t: f64, x: &[f64], dxdt: &mut [f64]);
    /// The states 0..n the derivative depends on; the rest (running integrals such as an
    /// energy ledger) only accumulate, so an implicit integrator's Jacobian leaves them
    /// out. By default all of them.
    fn feedback_dim(&self) -> usize {
        self.dim()
    }
    /// Told when a trim starts and ends evaluating: a system whose laws hold anything
    /// wherever it is put (ideal-stick friction) lets go of it for the trim.
    fn set_trimming(&mut self, _on: bool) {}
}

/// Which sign changes of an event function count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// g goes from negative to positive.
    Rising,
    /// g goes from positive to negative.
    Falling,
    /// Either.
    Either,
}

impl Direction {
    pub fn matches(self, g_old: f64, g_new: f64) -> bool {
        match self {
            Direction::Rising => g_old < 0.0 && g_new >= 0.0,
            Direction::Falling => g_old > 0.0 && g_new <= 0.0,
            Direction::Either => (g_old < 0.0 && g_new >= 0.0) || (g_old > 0.0 && g_new <= 0.0),
        }
    }
}

/// A set of event functions g_i(t, x) whose zero crossings the integrator locates.
pub trait EventFunctions {
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    fn direction(&self, index: usize) -> Direction;
    /// Writes g_i(t, x) for every i into `g`.
    fn eval(&mut self, t: f64, x: &[f64], g: &mut [f64]);
    /// g_index(t, x) alone, for the location of its crossing; `g` is scratch of every
    /// function's length. By default every function is evaluated.
    fn eval_one(&mut self, index: usize, t: f64, x: &[f64], g: &mut [f64]) -> f64 {
        self.eval(t, x, g);
        g[index]
    }
}

/// No events.
pub struct NoEvents;

impl EventFunctions for NoEvents {
    fn len(&self) -> usize {
        0
    }
    fn direction(&self, _: usize) -> Direction {
        Direction::Either
    }
    fn eval(&mut self, _: f64, _: &[f64], _: &mut [f64]) {}
}

/// Why a step returned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome {
    /// An ordinary accepted step; the integrator is at a new time.
    Step,
    /// Event `index` was located at time `t`; the integrator has stopped there.
    Event { t: f64, index: usize },
    /// The end time was reached.
    Finished,
}

/// Why integration failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntegrateError {
    #[error("step size {h:e} s became too small at t = {time} s")]
    StepSizeTooSmall { time: f64, h: f64 },
    #[error("more than {limit} steps before t = {time} s")]
    TooManySteps { time: f64, limit: usize },
    #[error("state became non-finite at t = {time} s")]
    NonFinite { time: f64 },
}
