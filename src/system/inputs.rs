//! Named inputs and the event schedule that drives them.
//!
//! An input is a scalar the models read at every evaluation (the lift factor of the drop
//! test; later brake pressure, spoiler and thrust settings). Its value is a signal of time:
//! a constant, a ramp between two values, or a table programmed against time. Events fire
//! once, between integration steps, when their trigger is met — a time reached, a distance
//! travelled, a forward speed passed — and replace the input's signal from that instant.
//! With the fixed-step integrator a trigger is seen at the first step boundary at or past
//! it, so it fires at most one step late.

use crate::table::Table1;

/// A scalar signal of time.
#[derive(Debug, Clone)]
pub enum Signal {
    Constant(f64),
    /// Linear from `v0` at `t0` to `v1` at `t1`, then held.
    Ramp {
        t0: f64,
        v0: f64,
        t1: f64,
        v1: f64,
    },
    /// A table against time since `t0`.
    Table {
        t0: f64,
        table: Table1,
    },
    /// A sine about `mean` from `t0`: amplitude a, frequency f₀ (Hz), swept linearly to f₁
    /// over `sweep` seconds (f₀ throughout when f₁ = f₀), then held at f₁. The phase is
    /// φ(τ) = 2π(f₀τ + (f₁ − f₀)τ²/(2T)) for τ ≤ T, continued at f₁ after.
    Sine {
        t0: f64,
        mean: f64,
        amplitude: f64,
        f0: f64,
        f1: f64,
        sweep: f64,
    },
}

impl Signal {
    /// The value at t. A constant — the derivative's common case, read for every input at
    /// every evaluation — inline; the others out of line, so their arms do not swell the
    /// derivative's loop.
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        match self {
            Signal::Constant(v) => *v,
            _ => self.varying_value(t),
        }
    }

    #[inline(never)]
    fn varying_value(&self, t: f64) -> f64 {
        match self {
            Signal::Constant(v) => *v,
            Signal::Ramp { t0, v0, t1, v1 } => {
                if t <= *t0 {
                    *v0
                } else if t >= *t1 {
                    *v1
                } else {
                    v0 + (v1 - v0) * (t - t0) / (t1 - t0)
                }
            }
            Signal::Table { t0, table } => table.eval(t - t0),
            Signal::Sine { t0, mean, amplitude, .. } => {
                if t <= *t0 {
                    *mean
                } else {
                    mean + amplitude * self.phase(t).0.sin()
                }
            }
        }
    }

    /// The signal's rate of change at t (1/s of its unit): what a moving surface's
    /// velocity follows.
    #[inline]
    pub fn rate(&self, t: f64) -> f64 {
        match self {
            Signal::Constant(_) => 0.0,
            _ => self.varying_rate(t),
        }
    }

    #[inline(never)]
    fn varying_rate(&self, t: f64) -> f64 {
        match self {
            Signal::Constant(_) => 0.0,
            Signal::Ramp { t0, v0, t1, v1 } => {
                if t <= *t0 || t >= *t1 {
                    0.0
                } else {
                    (v1 - v0) / (t1 - t0)
                }
            }
            Signal::Table { t0, table } => {
                // Held at its ends beyond the table.
                let (x, tau) = (table.x(), t - t0);
                if tau <= x[0] || tau >= x[x.len() - 1] {
                    0.0
                } else {
                    table.slope_at(tau)
                }
            }
            Signal::Sine { t0, amplitude, .. } => {
                if t <= *t0 {
                    0.0
                } else {
                    let (phi, omega) = self.phase(t);
                    amplitude * omega * phi.cos()
                }
            }
        }
    }

    /// A sine's phase φ and its rate ω = 2π·f(τ) at t (zero for other signals).
    #[inline]
    fn phase(&self, t: f64) -> (f64, f64) {
        let Signal::Sine { t0, f0, f1, sweep, .. } = *self else { return (0.0, 0.0) };
        let tau = t - t0;
        let tau_s = tau.min(sweep);
        let k = if sweep > 0.0 { (f1 - f0) / sweep } else { 0.0 };
        let phi = std::f64::consts::TAU * (f0 * tau_s + 0.5 * k * tau_s * tau_s + f1 * (tau - tau_s));
        let f = if tau < sweep { f0 + k * tau } else { f1 };
        (phi, std::f64::consts::TAU * f)
    }
}

/// What starts an event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Trigger {
    /// Simulation time reached (s).
    Time(f64),
    /// Distance travelled by the aircraft since the start (m).
    Distance(f64),
    /// Forward ground speed fallen to or below (m/s).
    SpeedBelow(f64),
    /// Forward ground speed risen to or above (m/s).
    SpeedAbove(f64),
    /// First tyre contact of the leg with this index.
    Touchdown(usize),
    /// The leg's strut closes past the squat-switch stroke [`WOW_STROKE`].
    WeightOnWheels(usize),
    /// The airframe's pitch falls to this (rad).
    PitchBelow(f64),
}

/// Strut closure at which a leg's weight-on-wheels (squat) switch closes (m).
pub const WOW_STROKE: f64 = 0.05;

/// What the triggers read at one instant: time, distance and speed of the aircraft, and
/// per leg the largest tyre deflection and the stroke.
#[derive(Debug, Clone, Copy)]
pub struct TriggerState<'a> {
    pub time: f64,
    pub distance: f64,
    pub speed: f64,
    /// Pitch of the airframe (rad).
    pub pitch: f64,
    pub deflection: &'a [f64],
    pub stroke: &'a [f64],
}

impl Trigger {
    /// Whether the trigger reads the legs (tyre deflections, strokes).
    pub fn reads_legs(&self) -> bool {
        matches!(self, Trigger::Touchdown(_) | Trigger::WeightOnWheels(_))
    }
    /// Whether the trigger reads the pitch.
    pub fn reads_pitch(&self) -> bool {
        matches!(self, Trigger::PitchBelow(_))
    }

    /// The trigger's function: it fires where this rises through zero.
    #[inline]
    pub fn value(&self, s: &TriggerState) -> f64 {
        match *self {
            Trigger::Time(te) => s.time - te,
            Trigger::Distance(d) => s.distance - d,
            Trigger::SpeedBelow(v) => v - s.speed,
            Trigger::SpeedAbove(v) => s.speed - v,
            Trigger::Touchdown(l) => s.deflection[l],
            Trigger::WeightOnWheels(l) => s.stroke[l] - WOW_STROKE,
            Trigger::PitchBelow(p) => p - s.pitch,
        }
    }
}

/// What an event does to its input.
#[derive(Debug, Clone)]
pub enum Action {
    /// Set the value at once.
    Set(f64),
    /// Ramp from the present value to `to` over `duration` seconds.
    Ramp { to: f64, duration: f64 },
    /// A ramp by a change from the value in force when the event fires.
    RampBy { by: f64, duration: f64 },
    /// Play a table against time since the event.
    Table(Table1),
    /// Oscillate about the value in force: amplitude, frequency (Hz), swept linearly to
    /// `to_frequency` over `sweep_time` (s).
    Sine { amplitude: f64, frequency: f64, to_frequency: f64, sweep_time: f64 },
}

/// A scheduled event.
#[derive(Debug, Clone)]
pub struct Event {
    pub trigger: Trigger,
    pub input: usize,
    pub action: Action,
    pub fired_at: Option<f64>,
}

/// The inputs of a system and their events.
#[derive(Debug, Clone)]
pub struct Inputs {
    names: Vec<String>,
    units: Vec<&'static str>,
    signals: Vec<Signal>,
    initial: Vec<Signal>,
    pub events: Vec<Event>,
}

impl Inputs {
    /// The inputs sub-systems declared, each at its default.
    pub fn from_decls(decls: &[(String, &'static str, f64)]) -> Self {
        let spec: Vec<(&str, &'static str, f64)> = decls.iter().map(|d| (d.0.as_str(), d.1, d.2)).collect();
        Self::new(&spec)
    }

    pub fn new(spec: &[(&str, &'static str, f64)]) -> Self {
        Self {
            names: spec.iter().map(|s| s.0.to_string()).collect(),
            units: spec.iter().map(|s| s.1).collect(),
            signals: spec.iter().map(|s| Signal::Constant(s.2)).collect(),
            initial: spec.iter().map(|s| Signal::Constant(s.2)).collect(),
            events: Vec::new(),
        }
    }

    pub fn names(&self) -> &[String] {
        &self.names
    }
    pub fn unit(&self, i: usize) -> &'static str {
        self.units[i]
    }
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| *n == name)
    }

    /// Sets the signal an input starts with.
    pub fn set_initial(&mut self, i: usize, s: Signal) {
        self.initial[i] = s.clone();
        self.signals[i] = s;
    }

    /// The signal input i follows now.
    pub fn signal(&self, i: usize) -> &Signal {
        &self.signals[i]
    }

    /// Replaces the signal input i follows (a linearisation's perturbation, undone).
    pub fn set_signal(&mut self, i: usize, s: Signal) {
        self.signals[i] = s;
    }

    /// Holds input i at `value` from now on (a sampled controller's zero-order hold).
    pub fn hold(&mut self, i: usize, value: f64) {
        self.signals[i] = Signal::Constant(value);
    }

    /// Back to the initial signals with no event fired (for trim and re-runs).
    pub fn reset(&mut self) {
        self.signals.clone_from(&self.initial);
        for e in &mut self.events {
            e.fired_at = None;
        }
    }

    #[inline]
    pub fn value(&self, i: usize, t: f64) -> f64 {
        self.signals[i].value(t)
    }

    /// The rate of change of input i at time t.
    #[inline]
    pub fn rate(&self, i: usize, t: f64) -> f64 {
        self.signals[i].rate(t)
    }

    /// Whether a pending event's trigger is met (what [`Self::fire`] would fire).
    pub fn any_due(&self, s: &TriggerState) -> bool {
        self.events.iter().any(|e| e.fired_at.is_none() && e.is_met(s))
    }

    /// Fires every pending event whose trigger is met at time t with the given distance and
    /// forward speed: how many fired, and whether an input's value jumped at t (a set value
    /// or a table's first, not a ramp or a sine starting from the value in force).
    pub fn fire(&mut self, s: &TriggerState) -> Fired {
        let t = s.time;
        let mut fired = Fired { count: 0, jumped: false };
        for k in 0..self.events.len() {
            let e = &self.events[k];
            if e.fired_at.is_some() || !e.is_met(s) {
                continue;
            }
            let i = e.input;
            let now = self.signals[i].value(t);
            self.signals[i] = match &e.action {
                Action::Set(v) => Signal::Constant(*v),
                Action::Ramp { to, duration } => Signal::Ramp { t0: t, v0: now, t1: t + duration.max(1e-12), v1: *to },
                Action::RampBy { by, duration } => Signal::Ramp { t0: t, v0: now, t1: t + duration.max(1e-12), v1: now + by },
                Action::Table(table) => Signal::Table { t0: t, table: table.clone() },
                Action::Sine { amplitude, frequency, to_frequency, sweep_time } => {
                    Signal::Sine { t0: t, mean: now, amplitude: *amplitude, f0: *frequency, f1: *to_frequency, sweep: *sweep_time }
                }
            };
            fired.jumped |= self.signals[i].value(t) != now;
            self.events[k].fired_at = Some(t);
            fired.count += 1;
        }
        fired
    }
}

/// What firing the due events did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fired {
    pub count: usize,
    /// Whether an input's value jumped at the instant.
    pub jumped: bool,
}

impl Event {
    /// Whether the trigger is met at `s`.
    fn is_met(&self, s: &TriggerState) -> bool {
        match self.trigger {
            Trigger::Time(te) => s.time >= te - 1e-12,
            // A located contact sits on its root: touching is deflection ≥ 0 there.
            Trigger::Touchdown(_) => self.trigger.value(s) >= -1e-12,
            other => other.value(s) >= 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Time, distance and speed triggers fire once each, and ramps start from the value
    /// in force when they fire.
    #[test]
    fn events_fire_once_in_order() {
        let st = |time, distance, speed| TriggerState { time, distance, speed, pitch: 0.0, deflection: &[], stroke: &[] };
        let mut inp = Inputs::new(&[("lift_factor", "-", 1.0), ("brake", "Pa", 0.0)]);
        inp.events.push(Event { trigger: Trigger::Time(0.5), input: 0, action: Action::Ramp { to: 0.0, duration: 1.0 }, fired_at: None });
        inp.events.push(Event { trigger: Trigger::Distance(300.0), input: 1, action: Action::Set(5e6), fired_at: None });
        inp.events.push(Event { trigger: Trigger::SpeedBelow(10.0), input: 1, action: Action::Set(0.0), fired_at: None });
        assert_eq!(inp.fire(&st(0.4, 0.0, 70.0)).count, 0);
        assert_eq!(inp.fire(&st(0.5, 0.0, 70.0)).count, 1);
        assert!((inp.value(0, 1.0) - 0.5).abs() < 1e-12);
        assert_eq!(inp.fire(&st(0.6, 0.0, 70.0)).count, 0);
        assert_eq!(inp.fire(&st(5.0, 301.0, 50.0)).count, 1);
        assert_eq!(inp.value(1, 5.0), 5e6);
        assert_eq!(inp.fire(&st(9.0, 900.0, 9.0)).count, 1);
        assert_eq!(inp.value(1, 9.0), 0.0);
        inp.reset();
        assert_eq!(inp.value(0, 2.0), 1.0);
        // A ramp starts from the value in force; a set value jumps; `any_due` asks only.
        assert!(inp.any_due(&st(0.5, 0.0, 70.0)) && !inp.any_due(&st(0.4, 0.0, 70.0)));
        assert_eq!(inp.fire(&st(0.5, 0.0, 70.0)), Fired { count: 1, jumped: false });
        assert_eq!(inp.fire(&st(5.0, 301.0, 50.0)), Fired { count: 1, jumped: true });
        inp.reset();
        assert!(inp.events.iter().all(|e| e.fired_at.is_none()));
    }
    /// A sine and a linear sweep: each signal's rate is the central difference of its
    /// value (the sweep's included, through its end and into the held frequency), a sine
    /// repeats after a period, and a sweep from 1 to 3 Hz over 2 s has turned through
    /// 2π·(1·2 + 2·2/2) = 2π·4 at its end; a ramp's and a table's rates are their slopes
    /// inside and zero beyond.
    #[test]
    fn signals_rates_are_their_derivatives() {
        let sine = Signal::Sine { t0: 1.0, mean: 0.5, amplitude: 0.01, f0: 2.0, f1: 2.0, sweep: 0.0 };
        let sweep = Signal::Sine { t0: 1.0, mean: 0.0, amplitude: 1.0, f0: 1.0, f1: 3.0, sweep: 2.0 };
        let ramp = Signal::Ramp { t0: 1.0, v0: 0.0, t1: 3.0, v1: 4.0 };
        let table = Signal::Table { t0: 1.0, table: Table1::new(vec![0.0, 1.0, 2.0], vec![0.0, 1.0, 3.0]).unwrap() };
        let h = 1e-6;
        for s in [&sine, &sweep, &ramp, &table] {
            for t in [1.3, 1.77, 2.5, 2.999, 3.2, 3.7, 4.5] {
                let fd = (s.value(t + h) - s.value(t - h)) / (2.0 * h);
                assert!((s.rate(t) - fd).abs() < 1e-5 * s.rate(t).abs().max(1.0), "{s:?} at {t}: {} vs {fd}", s.rate(t));
            }
        }
        assert!((sine.value(1.3) - sine.value(1.8)).abs() < 1e-12 && sine.value(0.5) == 0.5);
        assert!(sweep.value(3.0).abs() < 1e-9 && (sweep.rate(3.0) - std::f64::consts::TAU * 3.0).abs() < 1e-9);
        assert_eq!((ramp.rate(0.5), ramp.rate(2.0), ramp.rate(3.5)), (0.0, 2.0, 0.0));
        assert_eq!((table.rate(1.5), table.rate(2.5), table.rate(3.5)), (1.0, 2.0, 0.0));
    }
}
