//! Take-off ground roll: the whole aircraft released from (almost) rest at take-off
//! thrust, rotated at V_R by an elevator ramp, to lift-off and the climb to the screen
//! height.
//!
//! The aircraft (3-, 5- or 6-DOF) starts on its gear at `start_speed`, trimmed statically
//! like a touchdown's ground start ([`super::touchdown`], `start = "ground"`), with the
//! throttle at `throttle`. When the ground speed reaches `rotate_speed` the elevator ramps
//! by `rotation_elevator` (rad; negative is nose up) over `rotation_time`. Other inputs —
//! flaps, an engine failure — come from `[[events]]`.
//!
//! Metrics ([`crate::record::TakeOffMetrics`]): lift-off time, distance and speed; the
//! screen (the CG risen `screen_height`, 10.7 m = 35 ft by default) time, distance and
//! speed; with `tail_arm`, the least tail clearance on the way; and every leg's drop
//! metrics (its peak loads on the roll among them).
//!
//! Rejected take-off: with `reject_speed` (V₁) the aircraft does not rotate. At V₁ engine
//! `failed_engine` (1 for the aircraft file's first; 0: none) fails, the others' thrust
//! goes to idle over `reaction_time`, the ground spoilers deploy over the same time
//! and the brakes are commanded `brake_pressure` (the anti-skid and the brake line, where
//! configured, act on it), and the run ends when the aircraft has stopped (below
//! 0.25 m/s). Metrics add the stop's ([`crate::record::StopMetrics`]): the
//! accelerate–stop distance and time from the release, and every brake's energy, torque
//! and temperatures.

use serde::{Deserialize, Serialize};

use super::drop_test::DropMetricSet;
use super::touchdown::Touchdown;
use super::trim::{TrimError, TrimReport};
use super::with_legs::{OwnFigures, WithLegs};
use super::{Figure, PanelSpec, Scenario, SeriesSpec};
use crate::model::Checks;
use crate::record::{Recorder, StopMetrics, TakeOffMetrics};
use crate::system::{Action, Channel, Event, Model, Sim, Trigger};

/// Take-off settings in a configuration's `[scenario]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TakeOff {
    /// Throttle from the start (0–1).
    #[serde(default = "full")]
    pub throttle: f64,
    /// Ground speed at the release (m/s): a crawl, as the trim starts on rolling tyres.
    #[serde(default = "start_speed")]
    pub start_speed: f64,
    /// V_R, the rotation speed (ground speed, m/s).
    pub rotate_speed: f64,
    /// The elevator's change for the rotation (rad; negative: nose up) and its ramp time (s).
    #[serde(default = "rotation_elevator")]
    pub rotation_elevator: f64,
    #[serde(default = "rotation_time")]
    pub rotation_time: f64,
    /// The CG's rise that ends the take-off distance (m).
    #[serde(default = "screen_height")]
    pub screen_height: f64,
    /// The tail-strike point from the CG in body axes, [Δx, Δz] (m; x forward, z down).
    #[serde(default)]
    pub tail_arm: Option<[f64; 2]>,
    /// Simulated time (s).
    #[serde(default = "duration")]
    pub duration: f64,
    /// V₁ (ground speed, m/s) of a rejected take-off; none: the take-off goes on.
    #[serde(default)]
    pub reject_speed: Option<f64>,
    /// The rejection's thrust-to-idle and spoiler time (s) and its brake pressure (Pa).
    #[serde(default = "reaction_time")]
    pub reaction_time: f64,
    #[serde(default = "brake_pressure")]
    pub brake_pressure: f64,
    /// The engine that fails at V₁ (1 for the aircraft file's first; 0: none).
    #[serde(default = "first")]
    pub failed_engine: u32,
}

fn first() -> u32 {
    1
}

fn reaction_time() -> f64 {
    1.0
}
fn brake_pressure() -> f64 {
    10.0e6
}

/// The ground speed below which a rejected take-off has stopped (m/s).
const STOPPED: f64 = 0.25;

fn full() -> f64 {
    1.0
}
fn start_speed() -> f64 {
    0.5
}
fn rotation_elevator() -> f64 {
    -0.25
}
fn rotation_time() -> f64 {
    2.0
}
fn screen_height() -> f64 {
    10.7
}
fn duration() -> f64 {
    60.0
}

impl crate::model::NumberFields for TakeOff {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "throttle" => &mut self.throttle,
            "start_speed" => &mut self.start_speed,
            "rotate_speed" => &mut self.rotate_speed,
            "rotation_elevator" => &mut self.rotation_elevator,
            "rotation_time" => &mut self.rotation_time,
            "screen_height" => &mut self.screen_height,
            "duration" => &mut self.duration,
            "reject_speed" => self.reject_speed.as_mut()?,
            "reaction_time" => &mut self.reaction_time,
            "brake_pressure" => &mut self.brake_pressure,
            _ => return None,
        })
    }
}

impl TakeOff {
    fn ground_start(&self) -> Touchdown {
        Touchdown::on_ground(self.start_speed, self.throttle, self.duration)
    }
}

/// The take-off's own figures.
pub struct TakeOffFigures {
    pub takeoff: TakeOffMetrics,
    /// The stop of a rejected take-off.
    pub stop: Option<StopMetrics>,
    /// V_R (m/s), for the energy balance's scale.
    pub rotate_speed: f64,
}

impl Recorder for TakeOffFigures {
    fn begin(&mut self, c: &[Channel]) {
        self.takeoff.begin(c);
        if let Some(s) = &mut self.stop {
            s.begin(c);
        }
    }
    #[inline]
    fn record(&mut self, t: f64, row: &[f64]) {
        self.takeoff.record(t, row);
        if let Some(s) = &mut self.stop {
            s.record(t, row);
        }
    }
}

/// The take-off's metrics and every leg's drop metrics.
pub type TakeOffMetricSet = WithLegs<TakeOffFigures>;

impl OwnFigures for TakeOffFigures {
    fn required_channels(&self) -> Vec<String> {
        let mut v = self.takeoff.required_channels();
        if let Some(s) = &self.stop {
            v.extend(s.required_channels().into_iter().filter(|c| c != "time"));
        }
        v
    }
    fn fields(&self) -> Vec<(String, &'static str, f64)> {
        let mut v = self.takeoff.fields();
        if let Some(s) = &self.stop {
            v.extend(s.fields());
        }
        v
    }
    fn summary_lines(&self, _legs: &DropMetricSet) -> Vec<String> {
        if let Some(s) = &self.stop {
            let mut out = vec!["rejected take-off (accelerate–stop, from the release):".to_string()];
            out.extend(s.summary_lines());
            return out;
        }
        let f = self.takeoff.fields();
        let get = |n: &str| f.iter().find(|x| x.0 == n).map_or(f64::NAN, |x| x.2);
        let mut out = vec![
            format!("lift-off: {:.1} s, {:.0} m from the release at {:.1} m/s", get("liftoff_time"), get("liftoff_distance"), get("liftoff_speed")),
            format!("screen:   {:.1} s, {:.0} m at {:.1} m/s", get("screen_time"), get("screen_distance"), get("screen_speed")),
        ];
        if f.iter().any(|x| x.0 == "min_tail_clearance") {
            out.push(format!("least tail clearance {:.3} m", get("min_tail_clearance")));
        }
        out
    }
    fn summary_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut m: serde_json::Map<String, serde_json::Value> = self.takeoff.fields().into_iter().map(|(n, _, v)| (n, serde_json::json!(v))).collect();
        if let Some(s) = &self.stop {
            m.insert("stop".into(), serde_json::to_value(s.summary()).unwrap_or_default());
            m.insert("brakes".into(), serde_json::to_value(s.brakes.iter().map(|b| b.summary()).collect::<Vec<_>>()).unwrap_or_default());
        }
        m
    }
    fn energy_scale(&self, model: &Model, _x0: &[f64]) -> Option<f64> {
        // The kinetic energy at lift-off's order: the rotation speed's.
        Some(0.5 * model.airframe.mass() * self.rotate_speed * self.rotate_speed)
    }
}

impl Scenario for TakeOff {
    type Metrics = TakeOffMetricSet;

    fn check(&self, _legs: usize, c: &mut Checks) {
        c.in_range("throttle", self.throttle, 0.0, 1.0);
        c.rule(self.start_speed > 0.0 && self.start_speed < self.rotate_speed, "start_speed", self.start_speed, "must lie in (0, rotate_speed) m/s");
        c.rule(self.rotate_speed > 0.0 && self.rotate_speed <= 150.0, "rotate_speed", self.rotate_speed, "must lie in (0, 150] m/s");
        c.in_range("rotation_elevator", self.rotation_elevator, -0.6, 0.6);
        c.positive("rotation_time", self.rotation_time);
        c.positive("screen_height", self.screen_height);
        c.rule(self.duration > 0.0 && self.duration <= 600.0, "duration", self.duration, "must lie in (0, 600] s");
        if let Some(v1) = self.reject_speed {
            c.rule(v1 > self.start_speed && v1 <= 150.0, "reject_speed", v1, "must lie in (start_speed, 150] m/s");
        }
        c.positive("reaction_time", self.reaction_time);
        c.non_negative("brake_pressure", self.brake_pressure);
        if let Some([x, z]) = self.tail_arm {
            c.finite("tail_arm[0]", x);
            c.finite("tail_arm[1]", z);
        }
    }

    fn duration(&self) -> f64 {
        self.duration
    }

    fn ground_speed(&self) -> f64 {
        self.rotate_speed
    }

    fn initial_state(&self, sim: &mut Sim) -> Result<(Vec<f64>, TrimReport), TrimError> {
        let model = sim.model.clone();
        let (x, report) = self.ground_start().initial_state(sim)?;
        // Once, however often the case is started.
        let mut schedule = |name: &str, trigger: Trigger, action: Action| {
            if let Some(i) = model.input_index(name) {
                let events = &mut sim.ws.inputs.events;
                if !events.iter().any(|e| e.input == i && e.trigger == trigger) {
                    events.push(Event { trigger, input: i, action, fired_at: None });
                }
            }
        };
        match self.reject_speed {
            None => schedule("elevator", Trigger::SpeedAbove(self.rotate_speed), Action::RampBy { by: self.rotation_elevator, duration: self.rotation_time }),
            Some(v1) => {
                let at = Trigger::SpeedAbove(v1);
                schedule("throttle", at, Action::Ramp { to: 0.0, duration: self.reaction_time });
                schedule("spoiler", at, Action::Ramp { to: 1.0, duration: self.reaction_time });
                schedule("brake_command", at, Action::Set(self.brake_pressure));
                if self.failed_engine > 0 {
                    schedule("failed_engine", at, Action::Set(self.failed_engine as f64));
                }
            }
        }
        if self.reject_speed.is_some() {
            sim.ws.stop = Some(Trigger::SpeedBelow(STOPPED));
        }
        Ok((x, report))
    }

    fn default_channels(&self, model: &Model) -> Vec<String> {
        let mut v: Vec<String> = ["aircraft.x", "aircraft.z", "aircraft.u", "aircraft.pitch", "aircraft.lift", "input.elevator", "input.throttle"].map(String::from).to_vec();
        for leg in &model.legs {
            v.push(format!("gear.{}.vertical_load", leg.name));
            v.push(format!("gear.{}.oleo.stroke", leg.name));
        }
        v.retain(|c| model.channel_index(c).is_some());
        v
    }

    fn metrics(&self, model: &Model) -> TakeOffMetricSet {
        let legs: Vec<String> = model.legs.iter().map(|l| l.name.clone()).collect();
        let stop = self.reject_speed.map(|_| StopMetrics::new(model));
        WithLegs::new(TakeOffFigures { takeoff: TakeOffMetrics::new(&legs, self.screen_height, self.tail_arm), stop, rotate_speed: self.rotate_speed }, model)
    }

    fn figures(&self, model: &Model, _metrics: &TakeOffMetricSet) -> Vec<Figure> {
        let s = |label: String, x: &str, y: String, scale: f64| SeriesSpec { label, x: x.into(), y, scale };
        let height = PanelSpec { y_label: "CG height change (m, up)".into(), series: vec![s("CG".into(), "aircraft.x", "aircraft.z".into(), -1.0)] };
        let speed = PanelSpec { y_label: "ground speed (m/s)".into(), series: vec![s("u".into(), "aircraft.x", "aircraft.u".into(), 1.0)] };
        let pitch = PanelSpec { y_label: "pitch (deg)".into(), series: vec![s("pitch".into(), "aircraft.x", "aircraft.pitch".into(), 1.0)] };
        let loads = PanelSpec { y_label: "vertical load (kN)".into(), series: model.legs.iter().map(|l| s(l.name.clone(), "aircraft.x", format!("gear.{}.vertical_load", l.name), 1e-3)).collect() };
        vec![Figure { stem: "takeoff".into(), title: format!("Take-off, rotation at {} m/s", self.rotate_speed), x_label: "distance (m)".into(), size: (1000, 1100), panels: vec![speed, pitch, height, loads], shade: None }]
    }
}
