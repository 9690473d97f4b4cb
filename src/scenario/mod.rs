//! Scenarios — what a test or flight case is: initial conditions, trim targets, events and
//! stop condition — and the driver that integrates one case, pushing rows to a recorder.

pub mod drop_test;
pub mod trim;

use serde::{Deserialize, Serialize};

use crate::integrate::{Dopri5, Dopri5Options, NoEvents, OdeSystem, Rk4, StepOutcome};
use crate::record::Recorder;
use crate::system::{Channel, Source, System};

/// Integration method and its settings.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum Solver {
    /// Fixed-step RK4 (the default).
    Rk4 {
        /// Step (s).
        #[serde(default = "default_step")]
        step: f64,
    },
    /// Adaptive Dormand–Prince 5(4); rows at every accepted step.
    Dopri5 {
        #[serde(default = "default_rtol")]
        rtol: f64,
        #[serde(default = "default_atol")]
        atol: f64,
        /// Largest step (s).
        #[serde(default = "default_hmax")]
        max_step: f64,
    },
}

/// The default RK4 step (s): 0.4 ms resolves the tyre–unsprung-mass mode (≈ 20 Hz), the
/// 50–100 ms spin-up and the end-stop contact (≈ 100 Hz) with margin; on the shipped drops
/// halving it moves no reported metric in its fourth digit (see tests/physics.rs).
pub fn default_step() -> f64 {
    4.0e-4
}
fn default_rtol() -> f64 {
    1e-6
}
fn default_atol() -> f64 {
    1e-8
}
fn default_hmax() -> f64 {
    1e-3
}

impl Default for Solver {
    fn default() -> Self {
        Solver::Rk4 { step: default_step() }
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum RunStatus {
    Completed,
    /// The state went non-finite or past a physical limit; a result, not a crash.
    Diverged { time: f64, reason: String },
}

/// The end of a run.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    pub status: RunStatus,
    pub final_time: f64,
    pub final_state: Vec<f64>,
    pub steps: usize,
    pub evaluations: usize,
}

/// Resolves channel names to sources; unknown names are returned as the error.
pub fn select_channels(sys: &System, names: &[String]) -> Result<Vec<Channel>, String> {
    let mut out = Vec::with_capacity(names.len() + 1);
    if !names.iter().any(|n| n == "time") {
        out.push(sys.channels()[0].clone());
    }
    for n in names {
        match sys.channel_index(n) {
            Some(i) => out.push(sys.channels()[i].clone()),
            None => return Err(n.clone()),
        }
    }
    Ok(out)
}

/// Checks the state for divergence: non-finite values, or a stroke far outside the strut.
fn diverged(sys: &System, x: &[f64]) -> Option<String> {
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Some(format!("state {} became non-finite", sys.layout.state_name(i).0));
    }
    for l in 0..sys.leg_count() {
        let e = &sys.scratch().legs[l];
        let limit = sys.leg_oleo(l).stroke;
        if e.stroke > 1.5 * limit || e.stroke < -0.5 * limit {
            return Some(format!("gear.{} stroke {:.4} m is far outside the strut (stroke {limit} m)", sys.leg_name(l), e.stroke));
        }
    }
    None
}

/// One output instant: fire due events, evaluate the system at (t, x) into `k1` (which the
/// next RK4 step reuses), check for divergence, push the row. Returns how many events fired.
fn sample<R: Recorder>(sys: &mut System, t: f64, x: &[f64], k1: &mut [f64], sources: &[Source], row: &mut [f64], rec: &mut R) -> Result<usize, String> {
    let (dist, speed) = sys.distance_and_speed(x);
    let fired = sys.inputs.apply_events(t, dist, speed);
    sys.rhs(t, x, k1);
    if let Some(reason) = diverged(sys, x) {
        return Err(reason);
    }
    for (v, s) in row.iter_mut().zip(sources) {
        *v = sys.channel_value(*s, x);
    }
    rec.record(t, row);
    Ok(fired)
}

/// Integrates the system from (t0, x0) for `duration` seconds, pushing a row of the given
/// channels at every step to `rec`. Events fire between steps.
pub fn simulate<R: Recorder>(sys: &mut System, x0: &[f64], t0: f64, duration: f64, solver: &Solver, channels: &[Channel], rec: &mut R) -> RunOutcome {
    let sources: Vec<Source> = channels.iter().map(|c| c.source).collect();
    let mut row = vec![0.0; sources.len()];
    let mut x = x0.to_vec();
    let n = x.len();
    let mut k1 = vec![0.0; n];
    sys.inputs.reset();
    rec.begin(channels);
    let t_end = t0 + duration;
    let mut status = RunStatus::Completed;
    let mut steps = 0;
    let mut evaluations = 0;
    let mut t = t0;
    match *solver {
        Solver::Rk4 { step } => {
            let count = (duration / step).round().max(1.0) as usize;
            let h = duration / count as f64;
            let mut rk = Rk4::new(n);
            for i in 0..=count {
                t = t0 + i as f64 * h;
                evaluations += 1;
                if let Err(reason) = sample(sys, t, &x, &mut k1, &sources, &mut row, rec) {
                    status = RunStatus::Diverged { time: t, reason };
                    break;
                }
                if i == count {
                    break;
                }
                rk.step_with_k1(sys, t, &mut x, h, &k1);
                evaluations += 3;
                steps += 1;
            }
        }
        Solver::Dopri5 { rtol, atol, max_step } => {
            let opts = Dopri5Options { rtol, atol, h_max: max_step, ..Default::default() };
            let mut d = Dopri5::new(n, opts);
            let mut restart = true;
            loop {
                evaluations += 1;
                match sample(sys, t, &x, &mut k1, &sources, &mut row, rec) {
                    Err(reason) => {
                        status = RunStatus::Diverged { time: t, reason };
                        break;
                    }
                    // An input jumped: restart so no step straddles the discontinuity.
                    Ok(fired) if fired > 0 || restart => d.init(sys, &mut NoEvents, t, &x, t_end),
                    Ok(_) => {}
                }
                restart = false;
                match d.step(sys, &mut NoEvents) {
                    Ok(outcome) => {
                        steps += 1;
                        t = d.time();
                        x.copy_from_slice(d.state());
                        if outcome == StepOutcome::Finished {
                            evaluations += 1;
                            if let Err(reason) = sample(sys, t, &x, &mut k1, &sources, &mut row, rec) {
                                status = RunStatus::Diverged { time: t, reason };
                            }
                            break;
                        }
                    }
                    Err(e) => {
                        status = RunStatus::Diverged { time: d.time(), reason: e.to_string() };
                        break;
                    }
                }
            }
            evaluations += d.stats().evaluations;
        }
    }
    rec.finish();
    RunOutcome { status, final_time: t, final_state: x, steps, evaluations }
}
