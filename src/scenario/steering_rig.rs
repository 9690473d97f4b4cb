//! The steering (shimmy) rig: a steered leg on a road moving at speed V, kicked in yaw.
//!
//! Like the braking rig ([`super::braking`]), the rig is the single-leg mass on its one
//! leg, rolling freely at `speed` and trimmed statically, the tyre pressed by the
//! carriage's weight or by `vertical_load` (N). The leg must have a swivel
//! (`steering = "…"` in its `[gear.<leg>]` table). The case is disturbed by a kick:
//! an initial swivel angle `kick_angle` (deg), or a yaw torque `kick_torque` (N·m) on the
//! swivel from `kick_at` for `kick_duration` seconds (events of the schedule, located in
//! time). Steering commands come from `[[events]]` on `gear.<leg>.steering_command` (rad).
//!
//! Metrics ([`crate::record::ShimmyMetrics`]): the damping ratio and frequency fitted to
//! the swivel's crests after the kick (logarithmic decrement), the largest swivel angle,
//! side load and torsion, with the leg's drop metrics. The linearisation of the trimmed
//! rig (`gearsim linearise CONFIG --trim`) gives the same mode's damping from its
//! eigenvalues.

use serde::{Deserialize, Serialize};

use super::braking::rolling_trim;
use super::drop_test::DropMetricSet;
use super::trim::{TrimError, TrimReport};
use super::with_legs::{OwnFigures, WithLegs};
use super::{Figure, PanelSpec, Scenario, SeriesSpec};
use crate::model::aircraft::state as ac;
use crate::model::Checks;
use crate::record::{Recorder, ShimmyMetrics};
use crate::system::{Action, Channel, Event, Model, Sim, Trigger};

/// Steering-rig settings in a configuration's `[scenario]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteeringRig {
    /// Road speed (m/s).
    pub speed: f64,
    /// The tyre's vertical load (N); by default the carriage's weight.
    #[serde(default)]
    pub vertical_load: Option<f64>,
    /// Initial swivel angle (deg).
    #[serde(default)]
    pub kick_angle: f64,
    /// Yaw torque of the kick on the swivel (N·m), from `kick_at` for `kick_duration`.
    #[serde(default)]
    pub kick_torque: f64,
    #[serde(default = "kick_at")]
    pub kick_at: f64,
    #[serde(default = "kick_duration")]
    pub kick_duration: f64,
    /// Simulated time (s).
    #[serde(default = "duration")]
    pub duration: f64,
}

fn kick_at() -> f64 {
    0.05
}
fn kick_duration() -> f64 {
    0.01
}
fn duration() -> f64 {
    1.0
}

impl crate::model::NumberFields for SteeringRig {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "speed" => &mut self.speed,
            "vertical_load" => self.vertical_load.as_mut()?,
            "kick_angle" => &mut self.kick_angle,
            "kick_torque" => &mut self.kick_torque,
            "kick_at" => &mut self.kick_at,
            "kick_duration" => &mut self.kick_duration,
            "duration" => &mut self.duration,
            _ => return None,
        })
    }
}

impl SteeringRig {
    /// When the kick is over and the free response begins (s).
    pub fn kick_end(&self) -> f64 {
        if self.kick_torque != 0.0 {
            self.kick_at + self.kick_duration
        } else {
            0.0
        }
    }
}

/// Each steered leg's shimmy figures.
pub struct ShimmySet(pub Vec<ShimmyMetrics>);

impl ShimmySet {
    /// The figures of every steered leg of `model`, fitted from `fit_from` (s) on.
    pub fn for_model(model: &Model, fit_from: f64) -> Self {
        Self(model.legs.iter().filter(|l| l.steering.is_some()).map(|l| ShimmyMetrics::new(&l.name, l.wheels.len(), fit_from)).collect())
    }
}

/// Schedules a yaw kick of `torque` (N·m) on every steered swivel from `at` for
/// `duration` seconds (events of the schedule, so located in time), once however often
/// the case is started; nothing for a zero torque.
pub(crate) fn schedule_kick(sim: &mut Sim, torque: f64, at: f64, duration: f64) {
    if torque == 0.0 {
        return;
    }
    let model = sim.model.clone();
    let events = &mut sim.ws.inputs.events;
    for st in model.legs.iter().filter_map(|l| l.steering.as_ref()) {
        let i = st.torque_input;
        if !events.iter().any(|e| e.input == i) {
            events.push(Event { trigger: Trigger::Time(at), input: i, action: Action::Set(torque), fired_at: None });
            events.push(Event { trigger: Trigger::Time(at + duration), input: i, action: Action::Set(0.0), fired_at: None });
        }
    }
}

impl Recorder for ShimmySet {
    fn begin(&mut self, c: &[Channel]) {
        for s in &mut self.0 {
            s.begin(c);
        }
    }
    #[inline]
    fn record(&mut self, t: f64, row: &[f64]) {
        for s in &mut self.0 {
            s.record(t, row);
        }
    }
}

impl OwnFigures for ShimmySet {
    fn required_channels(&self) -> Vec<String> {
        self.0.iter().flat_map(|s| s.required_channels()).collect()
    }
    fn fields(&self) -> Vec<(String, &'static str, f64)> {
        self.0.iter().flat_map(|s| s.fields()).collect()
    }
    fn summary_lines(&self, _legs: &DropMetricSet) -> Vec<String> {
        let mut out = Vec::new();
        for m in &self.0 {
            let s = m.summary();
            let verdict = match s.damping_ratio {
                z if z.is_nan() => "too few crests to fit".to_string(),
                z if z > 0.0 => "decays".to_string(),
                _ => "GROWS: shimmy".to_string(),
            };
            out.push(format!(
                "gear.{}: shimmy damping {:.4} at {:.2} Hz over {} crests ({verdict})",
                m.leg(),
                s.damping_ratio,
                s.frequency,
                s.crests
            ));
            out.push(format!(
                "  peak swivel angle {:.3}°, peak side load {:.2} kN, peak torsion {:.2} kN·m",
                s.peak_swivel_angle,
                s.peak_side_load * 1e-3,
                s.peak_torsion * 1e-3
            ));
        }
        out
    }
    fn summary_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let shimmy: serde_json::Map<String, serde_json::Value> =
            self.0.iter().map(|s| (s.leg().to_string(), serde_json::to_value(s.summary()).unwrap_or_default())).collect();
        let mut m = serde_json::Map::new();
        m.insert("shimmy".into(), serde_json::Value::Object(shimmy));
        m
    }
}

/// The steering rig's metrics: each steered leg's shimmy figures, with the drop metrics.
pub type SteeringRigMetricSet = WithLegs<ShimmySet>;

impl Scenario for SteeringRig {
    type Metrics = SteeringRigMetricSet;

    fn check(&self, legs: usize, c: &mut Checks) {
        c.rule(self.speed > 0.0 && self.speed <= 150.0, "speed", self.speed, "must lie in (0, 150] m/s");
        if let Some(f) = self.vertical_load {
            c.positive("vertical_load", f);
        }
        c.in_range("kick_angle", self.kick_angle, -20.0, 20.0);
        c.finite("kick_torque", self.kick_torque);
        c.in_range("kick_at", self.kick_at, 0.0, self.duration);
        c.rule(
            self.kick_duration > 0.0 && self.kick_duration <= self.duration,
            "kick_duration",
            self.kick_duration,
            "must lie in (0, duration]",
        );
        c.rule(self.duration > 0.0 && self.duration <= 600.0, "duration", self.duration, "must lie in (0, 600] s");
        c.rule(legs == 1, "kind", format!("\"steering_rig\" with {legs} legs"), "the steering rig carries exactly one leg");
    }

    fn duration(&self) -> f64 {
        self.duration
    }

    fn ground_speed(&self) -> f64 {
        self.speed
    }

    fn initial_state(&self, sim: &mut Sim) -> Result<(Vec<f64>, TrimReport), TrimError> {
        let model = sim.model.clone();
        let (mut x, report) = rolling_trim(sim, self.speed, self.vertical_load)?;
        for st in model.legs.iter().filter_map(|l| l.steering.as_ref()) {
            x[st.offset] = self.kick_angle.to_radians();
        }
        schedule_kick(sim, self.kick_torque, self.kick_at, self.kick_duration);
        sim.ws.x_start = x[model.airframe_offset + ac::X];
        Ok((x, report))
    }

    fn default_channels(&self, model: &Model) -> Vec<String> {
        let mut v: Vec<String> = ["aircraft.x", "aircraft.u"].map(String::from).to_vec();
        for leg in &model.legs {
            let n = &leg.name;
            for q in [
                "vertical_load",
                "oleo.stroke",
                "steering.angle",
                "steering.rate",
                "steering.actuator_angle",
                "steering.command",
                "steering.torsion",
                "steering.damper_torque",
                "steering.tyre_torque",
            ] {
                v.push(format!("gear.{n}.{q}"));
            }
            v.push(format!("input.gear.{n}.yaw_torque"));
            for w in 0..leg.wheels.len() {
                for q in ["tyre.side_force", "tyre.aligning_moment", "tyre.vertical_force", "lateral_slip"] {
                    v.push(format!("gear.{n}.wheel[{w}].{q}"));
                }
            }
        }
        v.retain(|c| model.channel_index(c).is_some());
        v
    }

    fn undisturb(&self, model: &Model, x: &mut [f64]) {
        for st in model.legs.iter().filter_map(|l| l.steering.as_ref()) {
            x[st.offset] = 0.0;
        }
    }

    fn metrics(&self, model: &Model) -> SteeringRigMetricSet {
        WithLegs::new(ShimmySet::for_model(model, self.kick_end()), model)
    }

    fn figures(&self, model: &Model, _metrics: &SteeringRigMetricSet) -> Vec<Figure> {
        let s = |label: String, y: String, scale: f64| SeriesSpec { label, x: "time".into(), y, scale };
        let mut angle = PanelSpec { y_label: "swivel angle (deg)".into(), series: vec![] };
        let mut side = PanelSpec { y_label: "side force (kN)".into(), series: vec![] };
        let mut torque = PanelSpec { y_label: "torque on the swivel (kN·m)".into(), series: vec![] };
        let mut load = PanelSpec { y_label: "vertical load (kN)".into(), series: vec![] };
        let deg = 1f64.to_degrees();
        for leg in &model.legs {
            let n = &leg.name;
            let p = format!("gear.{n}.");
            angle.series.push(s(format!("{n} ψ"), format!("{p}steering.angle"), deg));
            if leg.steering.as_ref().is_some_and(|st| !st.model.castoring()) {
                angle.series.push(s(format!("{n} actuator"), format!("{p}steering.actuator_angle"), deg));
            }
            for w in 0..leg.wheels.len() {
                side.series.push(s(format!("{n} {w}"), format!("{p}wheel[{w}].tyre.side_force"), 1e-3));
            }
            torque.series.push(s(format!("{n} tyres"), format!("{p}steering.tyre_torque"), 1e-3));
            torque.series.push(s(format!("{n} links"), format!("{p}steering.torsion"), 1e-3));
            torque.series.push(s(format!("{n} damper"), format!("{p}steering.damper_torque"), 1e-3));
            load.series.push(s(n.clone(), format!("{p}vertical_load"), 1e-3));
        }
        vec![Figure {
            stem: "shimmy".into(),
            title: format!("Steering rig at {} m/s — swivel angle, side force, torques, vertical load", self.speed),
            x_label: "time (s)".into(),
            size: (1000, 1100),
            panels: vec![angle, side, torque, load],
            shade: None,
        }]
    }
}
