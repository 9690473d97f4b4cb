//! The simulation driver: one loop for every integrator.
//!
//! Each pass: fire the events due at the present point (an input that jumps restarts the
//! stepper, so no step straddles it), make the system's scratch record current, check for
//! divergence, push one row of channel values to the recorder, then step (with
//! Dormand–Prince's `rows_per_step` above 1, also push the rows between the step's ends,
//! from its continuous extension, before the next pass). With the
//! adaptive integrator the event triggers (time, distance, speed) and the contact changes
//! (each tyre touching or leaving the ground, each strut reaching an end stop) are event
//! functions located in time on the dense output, so a step ends where the force law
//! changes and an event fires at its instant; with fixed-step RK4 a trigger is seen at the
//! first step boundary at or past it.
//!
//! An [`Observer`] sees the progress of long runs and may cancel them.

use std::sync::Arc;

use serde::Serialize;

use super::Solver;
use crate::integrate::{
    AdaptiveOptions, Direction, Dopri5, EventFunctions, FixedStep, NoEvents, OdeSystem, Rosenbrock, Stepper, Switching,
};
use crate::record::Recorder;
use crate::system::{Channel, Model, Scratch, Signal, Sim, Source, Trigger};

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum RunStatus {
    Completed,
    /// The state went non-finite or past a physical limit; a result, not a crash.
    Diverged {
        time: f64,
        reason: String,
    },
    /// The observer asked to stop.
    Cancelled {
        time: f64,
    },
}

/// The end of a run.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    pub status: RunStatus,
    pub final_time: f64,
    pub final_state: Vec<f64>,
    pub steps: usize,
    /// Derivative evaluations, the rows between steps' ends (`rows_per_step`) included.
    pub evaluations: usize,
}

/// Sees a run's progress every few hundred steps; returning false cancels it.
pub trait Observer {
    fn progress(&mut self, t: f64, t_end: f64) -> bool;
}

/// Observes nothing.
pub struct Quiet;

impl Observer for Quiet {
    fn progress(&mut self, _: f64, _: f64) -> bool {
        true
    }
}

/// Steps between observer calls.
const OBSERVE_EVERY: usize = 512;

/// How near its instant (s) a controller's sample counts as due.
const SAMPLE_TOLERANCE: f64 = 1e-9;

/// Integrates the case from (t0, x0) for `duration` seconds, pushing a row of the given
/// channels at every stop of the stepper to `rec`.
#[allow(clippy::too_many_arguments)]
pub fn simulate<R: Recorder>(
    sim: &mut Sim,
    x0: &[f64],
    t0: f64,
    duration: f64,
    solver: &Solver,
    channels: &[Channel],
    rec: &mut R,
    observer: &mut dyn Observer,
) -> RunOutcome {
    let n = x0.len();
    match *solver {
        Solver::Rk4 { step, .. } => drive(sim, FixedStep::new(n, step), &mut NoEvents, x0, t0, duration, channels, 1, rec, observer),
        Solver::Dopri5 { rtol, atol, max_step, max_steps, rows_per_step } => {
            let opts = adaptive(rtol, atol, max_step, max_steps);
            let mut events = Located::new(sim);
            drive(sim, Dopri5::new(n, opts), &mut events, x0, t0, duration, channels, rows_per_step, rec, observer)
        }
        Solver::Auto { rtol, atol, stiff_atol, max_step, max_steps } => {
            let opts = adaptive(rtol, atol, max_step, max_steps);
            let mut events = Located::new(sim);
            drive(sim, Switching::new(n, opts, stiff_atol), &mut events, x0, t0, duration, channels, 1, rec, observer)
        }
        Solver::Rosenbrock { rtol, atol, max_step, max_steps } => {
            let opts = adaptive(rtol, atol, max_step, max_steps);
            let mut events = Located::new(sim);
            drive(sim, Rosenbrock::new(n, opts), &mut events, x0, t0, duration, channels, 1, rec, observer)
        }
    }
}

/// The adaptive integrators' options from a configuration's solver fields.
fn adaptive(rtol: f64, atol: f64, max_step: f64, max_steps: u64) -> AdaptiveOptions {
    AdaptiveOptions { rtol, atol, h_max: max_step, max_steps: max_steps.min(usize::MAX as u64) as usize, ..Default::default() }
}

trait Refresh {
    fn refresh(&mut self, sim: &Sim);
}
impl Refresh for NoEvents {
    fn refresh(&mut self, _: &Sim) {}
}

#[allow(clippy::too_many_arguments)]
fn drive<S: Stepper, E: EventFunctions + Refresh, R: Recorder>(
    sim: &mut Sim,
    mut stepper: S,
    events: &mut E,
    x0: &[f64],
    t0: f64,
    duration: f64,
    channels: &[Channel],
    rows_per_step: usize,
    rec: &mut R,
    observer: &mut dyn Observer,
) -> RunOutcome {
    let sources: Vec<Source> = channels.iter().map(|c| c.source.clone()).collect();
    let mut row = vec![0.0; sources.len()];
    let mut pre = vec![0.0; sources.len()];
    let mut between = (rows_per_step > 1).then(|| Between::new(sim, x0.len(), sources.len(), rows_per_step));
    let mut restart = vec![0.0; x0.len()];
    let t_end = t0 + duration;
    sim.ws.inputs.reset();
    sim.ws.stick_mode.fill(0);
    sim.ws.controllers.restart(t0);
    rec.begin(channels);
    events.refresh(sim);
    // A stepper that stops exactly where told integrates to the next sample instant of the
    // controllers (or the end), so samples need no event location.
    // A sample within the controllers' tolerance of the end is taken at the end, not a
    // hair before it with a roundoff-sized interval left over.
    let horizon = |sim: &Sim, t: f64| {
        if S::EXACT_STOPS {
            sim.ws.controllers.next_instants().iter().fold(t_end, |a, &b| if b > t && b < t_end - SAMPLE_TOLERANCE { a.min(b) } else { a })
        } else {
            t_end
        }
    };
    stepper.start(sim, events, t0, x0, horizon(sim, t0));
    let mut status = RunStatus::Completed;
    let mut passes = 0usize;
    loop {
        let t = stepper.time();
        // A strut come to rest, or broken out, under the stick law: its friction jumps
        // here, so the recorders get the row before the switch too (the step's end row
        // Between read, where it did), and the one after it below. The switch reads the
        // friction the evaluation at the step's end found.
        let switching = sim.model.has_stick() && {
            stepper.evaluate_current(sim);
            sim.switch_friction(false)
        };
        if switching && passes > 0 {
            pre_jump_row(sim, &mut stepper, between.as_ref(), t, &sources, &mut row);
            rec.record(t, &row);
        }
        // An event due here: the row before it too, where it makes an input jump (a set
        // value, a table), unless the switch above has just recorded it.
        let mut jumped = false;
        if sim.events_due(t, stepper.state()) {
            let before = passes > 0 && !switching;
            if before {
                pre_jump_row(sim, &mut stepper, between.as_ref(), t, &sources, &mut pre);
            }
            let fired = sim.fire_events(t, stepper.state());
            if before && fired.jumped {
                rec.record(t, &pre);
            }
            jumped = fired.count > 0;
        }
        if switching {
            sim.switch_friction(true);
            jumped = true;
        }
        if !sim.ws.controllers.is_empty() {
            // Sampled controllers read the evaluation at their instant, then hold.
            stepper.evaluate_current(sim);
            let ws = &mut sim.ws;
            jumped |= ws.controllers.run_due(t, SAMPLE_TOLERANCE, stepper.state(), &ws.scratch, &mut ws.inputs) > 0;
        }
        let at_sample = S::EXACT_STOPS && stepper.at_end() && t < t_end;
        if jumped || at_sample {
            // An input jumped (restart so no step straddles the discontinuity), or the
            // stepper reached a sample instant: go on to the next one.
            restart.copy_from_slice(stepper.state());
            events.refresh(sim);
            stepper.resume(sim, events, t, &restart, horizon(sim, t));
        }
        stepper.evaluate_current(sim);
        let x = stepper.state();
        if let Some(reason) = sim.model.divergence(&sim.ws.scratch, x) {
            status = RunStatus::Diverged { time: t, reason };
            break;
        }
        // The row Between read at this step's end, unless an input has jumped since.
        match between.as_mut().and_then(|b| b.end_at.take().filter(|&te| te == t && !(jumped || at_sample)).map(|_| &b.end)) {
            Some(end) => row.copy_from_slice(end),
            None => {
                for (v, s) in row.iter_mut().zip(&sources) {
                    *v = sim.channel_value(s, x);
                }
            }
        }
        rec.record(t, &row);
        if (stepper.at_end() && (!S::EXACT_STOPS || t >= t_end)) || sim.stop_reached(t, x) {
            break;
        }
        passes += 1;
        if passes % OBSERVE_EVERY == 0 && !observer.progress(t, t_end) {
            status = RunStatus::Cancelled { time: t };
            break;
        }
        if let Err(e) = stepper.advance(sim, events) {
            status = RunStatus::Diverged { time: stepper.time(), reason: e.to_string() };
            break;
        }
        if let Some(b) = &mut between {
            b.rows(sim, &mut stepper, t, &sources, &mut row, rec);
        }
    }
    rec.finish();
    let evaluations = stepper.evaluations() + between.map_or(0, |b| b.evaluations);
    RunOutcome { status, final_time: stepper.time(), final_state: stepper.state().to_vec(), steps: stepper.steps(), evaluations }
}

/// The row at the present point before an input jumps there: the step's end row Between
/// read, where it did, or read from the evaluation at the point.
fn pre_jump_row<S: Stepper>(sim: &mut Sim, stepper: &mut S, between: Option<&Between>, t: f64, sources: &[Source], row: &mut [f64]) {
    match between.filter(|b| b.end_at == Some(t)) {
        Some(b) => row.copy_from_slice(&b.end),
        None => {
            stepper.evaluate_current(sim);
            for (v, s) in row.iter_mut().zip(sources) {
                *v = sim.channel_value(s, stepper.state());
            }
        }
    }
}

/// The rows between a step's ends (`rows_per_step` > 1): the state from the stepper's
/// continuous extension, the outputs from one derivative evaluation each, and the
/// system's scratch record put back as the step left it, so the integration goes on with
/// the same bits as without them. They are computed only where the recorder says they
/// could change what it reports ([`Recorder::needs_between`], asked with the step's end
/// row, which the step's last evaluation gives for nothing): where a peak could rise.
/// The next pass records that end row as read here, unless an input jumped at its time.
struct Between {
    /// Rows a step gives, its end's included.
    per_step: usize,
    x: Vec<f64>,
    d: Vec<f64>,
    /// The step's end row, and the time it was read at (taken by the next pass).
    end: Vec<f64>,
    end_at: Option<f64>,
    saved: Scratch,
    /// Derivative evaluations so far.
    evaluations: usize,
}

impl Between {
    fn new(sim: &Sim, n: usize, columns: usize, per_step: usize) -> Self {
        Self {
            per_step,
            x: vec![0.0; n],
            d: vec![0.0; n],
            end: vec![0.0; columns],
            end_at: None,
            saved: sim.ws.scratch.clone(),
            evaluations: 0,
        }
    }

    /// Rows evenly between the last row at `t_row` and the stepper's present time, where
    /// the step just taken covers them.
    fn rows<S: Stepper, R: Recorder>(
        &mut self,
        sim: &mut Sim,
        stepper: &mut S,
        t_row: f64,
        sources: &[Source],
        row: &mut [f64],
        rec: &mut R,
    ) {
        let t_new = stepper.time();
        let Some((a, b)) = stepper.dense_span() else { return };
        let slack = 1e-12 * t_new.abs().max(1.0);
        if !(t_new > t_row && a <= t_row + slack && t_new <= b + slack) {
            return;
        }
        // The end row, from the evaluation the next pass makes current anyway.
        stepper.evaluate_current(sim);
        let x = stepper.state();
        for (v, s) in self.end.iter_mut().zip(sources) {
            *v = sim.channel_value(s, x);
        }
        self.end_at = Some(t_new);
        if !rec.needs_between(t_row, row, t_new, &self.end) {
            return;
        }
        self.saved.copy_from(&sim.ws.scratch);
        for j in 1..self.per_step {
            let t = t_row + (t_new - t_row) * j as f64 / self.per_step as f64;
            stepper.dense_state(t, &mut self.x);
            sim.rhs(t, &self.x, &mut self.d);
            self.evaluations += 1;
            for (v, s) in row.iter_mut().zip(sources) {
                *v = sim.channel_value(s, &self.x);
            }
            rec.record(t, row);
        }
        sim.ws.scratch.copy_from(&self.saved);
    }
}

/// The event functions the adaptive integrator locates: the pending triggers of the event
/// schedule and the contact changes of the tree.
struct Located {
    model: Arc<Model>,
    x_start: f64,
    /// Pending triggers, in schedule order, then the stop condition. (The controllers'
    /// sample instants are the stepper's ends, not events.)
    triggers: Vec<Trigger>,
    /// Whether one of them reads the airframe's pitch.
    reads_pitch: bool,
    /// Contact functions: per leg, stroke and stroke − S, and its closure rate while its
    /// strut slides under the stick law (1 otherwise); per wheel, tyre deflection.
    contacts: usize,
    /// Per leg, its stick-law friction mode at the last restart (0 held, ±1 sliding).
    sliding: Vec<i8>,
    /// Per leg, what the touchdown and weight-on-wheels triggers read.
    deflection: Vec<f64>,
    stroke: Vec<f64>,
    /// Per leg, its shaker input's raise of the ground under it (m) as the schedule has it
    /// since the last restart, which the tyres' contact functions add as the derivative
    /// does; and whether any is other than a constant 0.
    ground: Vec<Signal>,
    raised: bool,
}

impl Located {
    fn new(sim: &Sim) -> Self {
        let contacts = sim.model.legs.iter().map(|l| 3 + l.wheels.len()).sum();
        let n = sim.model.legs.len();
        Self {
            model: sim.model.clone(),
            x_start: 0.0,
            triggers: Vec::new(),
            reads_pitch: false,
            contacts,
            sliding: vec![0; n],
            deflection: vec![0.0; n],
            stroke: vec![0.0; n],
            ground: vec![Signal::Constant(0.0); n],
            raised: false,
        }
    }

    /// Leg j's ground raise at time t (m).
    #[inline]
    fn raise(&self, j: usize, t: f64) -> f64 {
        if self.raised {
            self.ground[j].value(t)
        } else {
            0.0
        }
    }
}

impl Refresh for Located {
    fn refresh(&mut self, sim: &Sim) {
        self.x_start = sim.ws.x_start;
        // Refreshed at every restart — every controller sample — so into the same buffer.
        self.triggers.clear();
        self.triggers.extend(sim.ws.inputs.events.iter().filter(|e| e.fired_at.is_none()).map(|e| e.trigger));
        // The stop condition too, so the run ends at its instant.
        self.triggers.extend(sim.ws.stop);
        self.reads_pitch = self.triggers.iter().any(Trigger::reads_pitch);
        self.sliding.copy_from_slice(&sim.ws.stick_mode);
        // A constant raise is copied in place; another signal only where one is set (a
        // shaker's sine, no allocation; a programmed table, its copy).
        for (g, leg) in self.ground.iter_mut().zip(&sim.model.legs) {
            match (g, sim.ws.inputs.signal(leg.shaker[0])) {
                (Signal::Constant(a), Signal::Constant(b)) => *a = *b,
                (g, s) => g.clone_from(s),
            }
        }
        self.raised = self.ground.iter().any(|g| !matches!(g, Signal::Constant(v) if *v == 0.0));
    }
}

impl EventFunctions for Located {
    fn len(&self) -> usize {
        self.triggers.len() + self.contacts
    }
    fn direction(&self, index: usize) -> Direction {
        if index < self.triggers.len() {
            Direction::Rising
        } else {
            Direction::Either
        }
    }
    fn eval(&mut self, t: f64, x: &[f64], g: &mut [f64]) {
        let m = &*self.model;
        // The contact functions first; the legs' kinematics found for them are what the
        // touchdown and weight-on-wheels triggers read (deepest tyre, stroke per leg).
        let (g_triggers, g_contacts) = g.split_at_mut(self.triggers.len());
        let mut k = 0;
        let body = m.airframe.motion(&x[m.airframe_offset..]);
        for (j, leg) in m.legs.iter().enumerate() {
            let kin = m.leg_kinematics(leg, &body, x);
            g_contacts[k] = kin.stroke;
            g_contacts[k + 1] = kin.stroke - leg.oleo.stroke;
            // A sliding strut comes to rest where its closure rate changes sign.
            g_contacts[k + 2] = if self.sliding[j] != 0 { kin.stroke_rate } else { 1.0 };
            k += 3;
            let mut deepest = f64::NEG_INFINITY;
            let raised = self.raise(j, t);
            m.tyre_deflections(leg, &body, &kin, x, |d| {
                let d = d + raised;
                g_contacts[k] = d;
                deepest = deepest.max(d);
                k += 1;
            });
            self.deflection[j] = deepest;
            self.stroke[j] = kin.stroke;
        }
        if g_triggers.is_empty() {
            return;
        }
        let (distance, speed) = m.distance_and_speed(x, self.x_start);
        let s = m.trigger_state_from(t, x, distance, speed, self.reads_pitch, &self.deflection, &self.stroke);
        for (gi, tr) in g_triggers.iter_mut().zip(&self.triggers) {
            *gi = tr.value(&s);
        }
    }

    /// A contact function alone: its leg's kinematics (and a tyre's deflection), not every
    /// leg's and tyre's; a trigger with the rest (it reads them).
    fn eval_one(&mut self, index: usize, t: f64, x: &[f64], g: &mut [f64]) -> f64 {
        let Some(mut k) = index.checked_sub(self.triggers.len()) else {
            self.eval(t, x, g);
            return g[index];
        };
        let m = &*self.model;
        let body = m.airframe.motion(&x[m.airframe_offset..]);
        for (j, leg) in m.legs.iter().enumerate() {
            let n = 3 + leg.wheels.len();
            if k >= n {
                k -= n;
                continue;
            }
            let kin = m.leg_kinematics(leg, &body, x);
            return match k {
                0 => kin.stroke,
                1 => kin.stroke - leg.oleo.stroke,
                2 if self.sliding[j] != 0 => kin.stroke_rate,
                2 => 1.0,
                w => m.tyre_deflection(leg, &leg.wheels[w - 3], &body, &kin, x) + self.raise(j, t),
            };
        }
        unreachable!("contact function {index} of {}", self.len())
    }
}
