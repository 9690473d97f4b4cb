//! Scenarios — what a test or flight case is — and the one driver that runs any of them.
//!
//! A scenario ([`Scenario`]) supplies the initial condition and its trim problem, its stop
//! time, its default output channels, its metric recorder (which also gives the summary)
//! and its figures. [`ScenarioSpec`] is the configuration's `[scenario]` table: adding a
//! scenario is one file here and one variant there. Nothing above `scenario/` knows a
//! particular scenario: the study runner, the optimiser and the CLI see metric names,
//! values, summary lines and figure specifications.
//!
//! [`driver`] integrates one case with any integrator through the [`crate::integrate::Stepper`]
//! trait, firing events between steps (located in time by the adaptive integrator);
//! [`run`] is the pure case run the CLI, the studies and the optimiser call.

pub mod braking;
pub mod driver;
pub mod drop_test;
pub mod linearise;
pub mod run;
pub mod shaker;
pub mod steering_rig;
pub mod takeoff;
pub mod taxi;
pub mod touchdown;
pub mod trim;
pub mod with_legs;

use serde::{Deserialize, Serialize};

use crate::model::Checks;
use crate::record::Recorder;
use crate::system::{Model, Sim};
use trim::{TrimError, TrimReport};

pub use driver::{simulate, RunOutcome, RunStatus};
pub use run::{run_case, run_case_with, run_metrics, CaseResult, Metric, RunError};

/// Integration method and its settings. The default is Dormand–Prince at rtol 1e-5: on
/// the shipped drops it gives every metric to 0.1 % of a tight solution in 2 700–5 100
/// derivative evaluations per second of drop, where RK4 at 0.4 ms takes 10 000.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum Solver {
    /// Fixed-step RK4.
    Rk4 {
        /// Step (s).
        #[serde(default = "default_step")]
        step: f64,
        /// Most steps a run may take; a configuration needing more is refused at load
        /// (raise it to run a very long or very fine case on purpose).
        #[serde(default = "default_max_steps")]
        max_steps: u64,
    },
    /// Adaptive Dormand–Prince 5(4) (the default); rows at every accepted step and every
    /// located event (contacts, end stops, triggers).
    Dopri5 {
        #[serde(default = "default_rtol")]
        rtol: f64,
        #[serde(default = "default_atol")]
        atol: f64,
        /// Largest step (s).
        #[serde(default = "default_hmax")]
        max_step: f64,
        /// Most steps a run may take before it stops as diverged.
        #[serde(default = "default_max_steps")]
        max_steps: u64,
        /// Rows each step gives the metrics and the time history (1 to 8): at 1 the step's
        /// end; at n also n − 1 evenly between, the state there from the method's
        /// continuous extension and the outputs from one derivative evaluation each, which
        /// leaves the integration itself untouched. Peaks of a response broadband beyond
        /// what the steps resolve (a rough runway's at speed) are then sampled finely
        /// without holding the integrator to short steps. The rows between are computed
        /// only in steps where the metrics could take a new peak from them (the larger end
        /// within the signal's variation over the step of a running peak); the peaks are
        /// then those of rows in every step to the bit on the shipped rough runways.
        #[serde(default = "one_row")]
        rows_per_step: usize,
    },
    /// Adaptive Dormand–Prince 5(4) that hands over to the Rosenbrock–W method where it
    /// finds the problem stiff — its steps held at the stability limit, as by a wheel
    /// hanging on its strut in the air — and takes over again where the stiffness has gone
    /// (as LSODA switches Adams and BDF). Same tolerances in both; rows and located
    /// events as Dormand–Prince.
    Auto {
        #[serde(default = "default_rtol")]
        rtol: f64,
        #[serde(default = "default_atol")]
        atol: f64,
        /// Absolute tolerance of the stiff phases (default 1e-4, as the Rosenbrock
        /// method's own default: the near-zero rates of a smooth roll resolved to 10⁻⁸
        /// would hold its step to milliseconds).
        #[serde(default = "default_stiff_atol")]
        stiff_atol: f64,
        /// Largest step (s), of either method.
        #[serde(default = "default_hmax")]
        max_step: f64,
        #[serde(default = "default_max_steps")]
        max_steps: u64,
    },
    /// Adaptive Rosenbrock–W ROS34PW2 (L-stable, order 3, a lagged finite-difference
    /// Jacobian): for long ground rolls, where the wheel-hop modes (100–150 Hz) hold
    /// Dormand–Prince to its stability limit of a few milliseconds whatever its tolerance.
    /// Rows and located events as Dormand–Prince.
    Rosenbrock {
        #[serde(default = "default_rtol")]
        rtol: f64,
        /// Absolute tolerance, in each state's unit (default 1e-4: 0.1 mm, 0.1 mm/s,
        /// 10⁻⁴ rad/s). Each state's error is held to atol + rtol·|x|; at Dormand–Prince's
        /// 1e-8 the near-zero rates of a smooth roll (a bogie's pitch rate of 10⁻⁵ rad/s)
        /// would be resolved to 10⁻⁸ and hold the step to milliseconds. On the wide-body
        /// take-off 1e-4 gives every metric Dormand–Prince's default gives, to 0.2 %.
        #[serde(default = "default_stiff_atol")]
        atol: f64,
        /// Largest step (s).
        #[serde(default = "default_stiff_hmax")]
        max_step: f64,
        #[serde(default = "default_max_steps")]
        max_steps: u64,
    },
}

/// The default bound on a run's steps: 10 million (over an hour of a drop at the default
/// step; a study case takes a few thousand).
pub fn default_max_steps() -> u64 {
    10_000_000
}

/// The default RK4 step (s): 0.4 ms resolves the tyre–unsprung-mass mode (≈ 20 Hz), the
/// 50–100 ms spin-up and the end-stop contact (≈ 100 Hz) with margin; on the shipped drops
/// halving it moves no reported metric in its fourth digit (see tests/physics.rs).
pub fn default_step() -> f64 {
    4.0e-4
}
fn one_row() -> usize {
    1
}
/// The most rows a step may give ([`Solver::Dopri5`]'s `rows_per_step`).
pub const MAX_ROWS_PER_STEP: usize = 8;
fn default_rtol() -> f64 {
    1e-5
}
fn default_atol() -> f64 {
    1e-8
}
/// The largest adaptive step (s): 10 ms, so no transient of the gear (its fastest
/// resolved modes are near 100 Hz) is stepped over between located contacts.
fn default_hmax() -> f64 {
    1e-2
}
fn default_stiff_atol() -> f64 {
    1e-4
}
/// The largest Rosenbrock step (s): 50 ms. The method's error control, not stability,
/// sets its step; the bound keeps a tyre lifting off and landing again within one step
/// from being missed by the contact location.
fn default_stiff_hmax() -> f64 {
    5e-2
}

impl Default for Solver {
    fn default() -> Self {
        Solver::Dopri5 {
            rtol: default_rtol(),
            atol: default_atol(),
            max_step: default_hmax(),
            max_steps: default_max_steps(),
            rows_per_step: one_row(),
        }
    }
}

/// A figure a scenario asks for: panels of series, each a y channel against an x channel,
/// scaled for display. `output/` renders it from the case's history.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Figure {
    /// File stem in the results folder (`time_history` → `time_history.png/.svg`).
    pub stem: String,
    pub title: String,
    pub x_label: String,
    /// Pixels, width × height.
    pub size: (u32, u32),
    pub panels: Vec<PanelSpec>,
    /// Stretches of the x axis to shade, where a channel lies in given ranges (the times
    /// the aircraft is on a wet patch, say).
    pub shade: Option<ShadeSpec>,
}

/// Shade the figure where channel `channel` lies in any of `ranges`.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct ShadeSpec {
    pub channel: String,
    pub ranges: Vec<(f64, f64)>,
    pub label: String,
}

/// One panel of a figure.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct PanelSpec {
    pub y_label: String,
    pub series: Vec<SeriesSpec>,
}

/// One curve: channel `y` × `scale` against channel `x`.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct SeriesSpec {
    pub label: String,
    pub x: String,
    pub y: String,
    pub scale: f64,
}

/// A scenario's metric recorder: reduces the case online and gives its summary.
pub trait MetricSet: Recorder {
    /// Channels it reads.
    fn required_channels(&self) -> Vec<String>;
    /// Metric names and units, in [`MetricSet::values`] order: the study's columns.
    fn catalogue(&self) -> Vec<(String, &'static str)>;
    fn values(&self) -> Vec<f64>;
    /// The summary for people, a line each.
    fn summary_lines(&self) -> Vec<String>;
    /// The summary for `summary.json`.
    fn summary_json(&self) -> serde_json::Value;
    /// The vertical travel over which the weight did work (m) — for a drop, the largest
    /// stroke plus tyre deflection — which sets the energy scale of the balance check.
    fn travel(&self) -> f64 {
        0.0
    }
    /// The energy the balance error is judged against (J), if not the default: kinetic
    /// energy at release plus the weight's work over [`MetricSet::travel`].
    fn energy_scale(&self, _model: &Model, _x0: &[f64]) -> Option<f64> {
        None
    }
}

/// A test or flight case.
pub trait Scenario {
    type Metrics: MetricSet;
    /// The scenario's own rules, on its `[scenario]` fields and the number of legs.
    fn check(&self, legs: usize, c: &mut Checks);
    /// Simulated time (s).
    fn duration(&self) -> f64;
    /// The largest ground speed of a tyre over the surface the case starts with (m/s): the
    /// speed the tyres' relaxation must be resolved at.
    fn ground_speed(&self) -> f64;
    /// Sets the inputs' initial signals, builds the initial state and trims it.
    fn initial_state(&self, sim: &mut Sim) -> Result<(Vec<f64>, TrimReport), TrimError>;
    /// The channels a time history holds unless the configuration chooses.
    fn default_channels(&self, model: &Model) -> Vec<String>;
    /// A fresh metric recorder for one case of this model.
    fn metrics(&self, model: &Model) -> Self::Metrics;
    /// The figures of a results folder.
    fn figures(&self, model: &Model, metrics: &Self::Metrics) -> Vec<Figure>;
    /// Takes the scenario's deliberate disturbance of its initial state back out (a rig's
    /// kick angle), leaving the trimmed point a linearisation is about.
    fn undisturb(&self, _model: &Model, _x: &mut [f64]) {}
}

/// The `[scenario]` table of a configuration: `kind` picks the scenario.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ScenarioSpec {
    DropTest(drop_test::DropTest),
    /// A leg on a carriage, or a dynamometer's wheel on its flywheel, braked to rest.
    Braking(braking::Braking),
    /// A steered leg on a road at speed, kicked in yaw: the shimmy rig.
    SteeringRig(steering_rig::SteeringRig),
    /// A leg at rest on a platform, shaken by the platform or by a force on its axle.
    Shaker(shaker::ShakerRig),
    /// A whole aircraft rolling at a held speed, steered into a turn to a steady state.
    Taxi(taxi::Taxi),
    /// A whole aircraft's take-off: ground roll at take-off thrust, rotation, lift-off.
    Takeoff(takeoff::TakeOff),
    Touchdown(touchdown::Touchdown),
    /// A touchdown continued along the runway to its stop condition (the same settings).
    Rollout(touchdown::Touchdown),
}

/// Calls `$body` with `$s` bound to the scenario inside a [`ScenarioSpec`].
#[macro_export]
macro_rules! with_scenario {
    ($spec:expr, $s:ident => $body:expr) => {
        match $spec {
            $crate::scenario::ScenarioSpec::DropTest($s) => $body,
            $crate::scenario::ScenarioSpec::Braking($s) => $body,
            $crate::scenario::ScenarioSpec::SteeringRig($s) => $body,
            $crate::scenario::ScenarioSpec::Shaker($s) => $body,
            $crate::scenario::ScenarioSpec::Taxi($s) => $body,
            $crate::scenario::ScenarioSpec::Takeoff($s) => $body,
            $crate::scenario::ScenarioSpec::Touchdown($s) | $crate::scenario::ScenarioSpec::Rollout($s) => $body,
        }
    };
}

impl ScenarioSpec {
    pub fn duration(&self) -> f64 {
        with_scenario!(self, s => s.duration())
    }
    pub fn check(&self, legs: usize, c: &mut Checks) {
        with_scenario!(self, s => s.check(legs, c));
        if let ScenarioSpec::Rollout(r) = self {
            c.rule(
                r.stop.is_some(),
                "stop",
                "none",
                "a roll-out runs to its stop condition: give stop = { speed_below = … } (m/s) or { pitch_below = … } (deg)",
            );
        }
    }
    pub fn ground_speed(&self) -> f64 {
        with_scenario!(self, s => s.ground_speed())
    }
    /// The airframe kinds (`kind` of the aircraft file) the scenario runs on.
    pub fn airframes(&self) -> &'static [&'static str] {
        match self {
            ScenarioSpec::DropTest(_) | ScenarioSpec::Braking(_) | ScenarioSpec::SteeringRig(_) | ScenarioSpec::Shaker(_) => &["drop_mass"],
            ScenarioSpec::Touchdown(_) | ScenarioSpec::Rollout(_) | ScenarioSpec::Takeoff(_) => &["longitudinal", "five_dof", "rigid_body"],
            ScenarioSpec::Taxi(_) => &["longitudinal", "five_dof", "rigid_body"],
        }
    }
    /// The release roll angle (deg) and side velocity (m/s) of a whole-aircraft case.
    pub fn lateral_release(&self) -> Option<(f64, f64)> {
        match self {
            ScenarioSpec::DropTest(_)
            | ScenarioSpec::Braking(_)
            | ScenarioSpec::SteeringRig(_)
            | ScenarioSpec::Shaker(_)
            | ScenarioSpec::Taxi(_)
            | ScenarioSpec::Takeoff(_) => None,
            ScenarioSpec::Touchdown(t) | ScenarioSpec::Rollout(t) => Some((t.roll.unwrap_or(0.0), t.side_velocity)),
        }
    }
    /// The metric names and units a case of this model gives.
    pub fn metric_catalogue(&self, model: &Model) -> Vec<(String, &'static str)> {
        with_scenario!(self, s => s.metrics(model).catalogue())
    }
}

impl crate::model::NumberFields for ScenarioSpec {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        with_scenario!(self, s => s.number_mut(path))
    }
}
