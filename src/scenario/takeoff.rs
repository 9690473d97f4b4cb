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
//! configured, act on it) — all `pilot_delay` seconds after V₁, with `reverse` thrust if
//! selected — and the run ends when the aircraft has stopped (below 0.25 m/s).
//!
//! VMCG (CS 25.149(e)): with `engine_failure_speed` (V_EF) engine `failed_engine` fails
//! and the take-off goes on; a `[scenario.directional]` pilot ([`crate::model::pilot`])
//! takes the rudder (and, if allowed, the nose-wheel steering) `pilot_delay` seconds
//! later to hold the line. Metrics add the largest lateral deviation after the failure and
//! its margin to the rule's 30 ft (9.14 m). A directional pilot without a failure holds
//! the line from the start. Metrics add the stop's ([`crate::record::StopMetrics`]): the
//! accelerate–stop distance and time from the release, and every brake's energy, torque
//! and temperatures.

use serde::{Deserialize, Serialize};

use super::drop_test::DropMetricSet;
use super::touchdown::Touchdown;
use super::trim::{TrimError, TrimReport};
use super::with_legs::{OwnFigures, WithLegs};
use super::{Figure, PanelSpec, Scenario, SeriesSpec};
use crate::model::pilot::{DirectionalLaw, DirectionalPilot};
use crate::model::Checks;
use crate::record::{LegLoadFactors, Recorder, StopMetrics, TakeOffMetrics, VmcgMetrics};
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
    /// The engine that fails at V₁ or at `engine_failure_speed` (1 for the aircraft file's
    /// first; 0: none).
    #[serde(default = "first")]
    pub failed_engine: u32,
    /// The pilot's recognition time (s): a rejection's thrust, spoilers, brakes and reverse
    /// come this long after V₁ (the engine fails at V₁ itself), and the directional
    /// control this long after an engine failure.
    #[serde(default)]
    pub pilot_delay: f64,
    /// Reverse thrust a rejection selects (0–1), with its thrust to idle.
    #[serde(default)]
    pub reverse: f64,
    /// V_EF (ground speed, m/s): engine `failed_engine` fails and the take-off goes on — a
    /// VMCG case on a 5- or 6-DOF aircraft, whose lateral deviation after the failure is
    /// judged against CS 25.149(e)'s 30 ft.
    #[serde(default)]
    pub engine_failure_speed: Option<f64>,
    /// The pilot's directional control ([`crate::model::pilot`]): the rudder and, if
    /// allowed, the nose wheel hold the line — from the start, or after an engine failure
    /// and the pilot delay.
    #[serde(default)]
    pub directional: Option<DirectionalLaw>,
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
            "pilot_delay" => &mut self.pilot_delay,
            "reverse" => &mut self.reverse,
            "engine_failure_speed" => self.engine_failure_speed.as_mut()?,
            "directional.heading_gain" => &mut self.directional.as_mut()?.heading_gain,
            "directional.rate_gain" => &mut self.directional.as_mut()?.rate_gain,
            "directional.deviation_gain" => &mut self.directional.as_mut()?.deviation_gain,
            "directional.rudder_limit" => &mut self.directional.as_mut()?.rudder_limit,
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
    /// The lateral deviation after an engine failure (VMCG).
    pub vmcg: Option<VmcgMetrics>,
    /// Every leg's largest and least vertical load over its static load at the release:
    /// braking a rejected take-off pitches the load onto the nose gear (CS/FAR 25.493's
    /// braked roll), and a leg that lifts off reaches zero.
    pub loads: LegLoadFactors,
    /// V_R (m/s), for the energy balance's scale.
    pub rotate_speed: f64,
}

impl Recorder for TakeOffFigures {
    fn begin(&mut self, c: &[Channel]) {
        self.takeoff.begin(c);
        self.loads.begin(c);
        if let Some(s) = &mut self.stop {
            s.begin(c);
        }
        if let Some(v) = &mut self.vmcg {
            v.begin(c);
        }
    }
    #[inline]
    fn record(&mut self, t: f64, row: &[f64]) {
        self.takeoff.record(t, row);
        self.loads.record(t, row);
        if let Some(s) = &mut self.stop {
            s.record(t, row);
        }
        if let Some(v) = &mut self.vmcg {
            v.record(t, row);
        }
    }
}

/// The take-off's metrics and every leg's drop metrics.
pub type TakeOffMetricSet = WithLegs<TakeOffFigures>;

impl OwnFigures for TakeOffFigures {
    fn required_channels(&self) -> Vec<String> {
        let mut v = self.takeoff.required_channels();
        v.extend(self.loads.required_channels());
        if let Some(s) = &self.stop {
            v.extend(s.required_channels());
        }
        if let Some(m) = &self.vmcg {
            v.extend(m.required_channels());
        }
        v
    }
    fn fields(&self) -> Vec<(String, &'static str, f64)> {
        let mut v = self.takeoff.fields();
        if let Some(s) = &self.stop {
            v.extend(s.fields());
        }
        if let Some(m) = &self.vmcg {
            v.extend(m.fields());
        }
        v
    }
    fn leg_fields(&self, legs: &DropMetricSet) -> Vec<(String, &'static str, f64)> {
        self.loads.fields(&legs.summaries())
    }
    fn summary_lines(&self, legs: &DropMetricSet) -> Vec<String> {
        if let Some(s) = &self.stop {
            let mut out = vec!["rejected take-off (accelerate–stop, from the release):".to_string()];
            out.extend(s.summary_lines());
            // The braked roll's loads: each leg's peak over its share at the release.
            out.push("peak vertical leg loads over the run:".into());
            for l in legs.summaries() {
                if let Some(f) = self.loads.of(&l).filter(|f| f.dynamic_load_factor.is_finite()) {
                    out.push(format!(
                        "  gear.{}: {:.1} kN at {:.2} s, {:.3} times its static {:.1} kN at the release",
                        l.leg,
                        l.peak_vertical_load * 1e-3,
                        l.time_of_peak_vertical_load,
                        f.dynamic_load_factor,
                        f.static_vertical_load * 1e-3
                    ));
                }
            }
            return out;
        }
        let f = self.takeoff.fields();
        let get = |n: &str| f.iter().find(|x| x.0 == n).map_or(f64::NAN, |x| x.2);
        let mut out = Vec::new();
        if get("liftoff_time").is_nan() {
            out.push("no lift-off within the run".to_string());
        } else {
            out.push(format!(
                "lift-off: {:.1} s, {:.0} m from the release at {:.1} m/s",
                get("liftoff_time"),
                get("liftoff_distance"),
                get("liftoff_speed")
            ));
            out.push(format!("screen:   {:.1} s, {:.0} m at {:.1} m/s", get("screen_time"), get("screen_distance"), get("screen_speed")));
        }
        if f.iter().any(|x| x.0 == "min_tail_clearance") {
            out.push(format!("least tail clearance {:.3} m", get("min_tail_clearance")));
        }
        if let Some(m) = self.vmcg.as_ref().filter(|m| !m.fields()[0].2.is_nan()) {
            let g = m.fields();
            let verdict = if g[2].2 >= 0.0 { "within" } else { "beyond" };
            out.push(format!(
                "engine failure: largest lateral deviation {:.2} m, {:.1} s after it — {verdict} CS 25.149(e)'s 9.14 m (margin {:.2} m)",
                g[0].2, g[1].2, g[2].2
            ));
        } else if self.vmcg.is_some() {
            out.push("engine failure: its speed was not reached within the run".to_string());
        }
        out
    }
    fn summary_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut m: serde_json::Map<String, serde_json::Value> =
            self.takeoff.fields().into_iter().map(|(n, _, v)| (n, serde_json::json!(v))).collect();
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
        c.rule(
            self.start_speed > 0.0 && self.start_speed < self.rotate_speed,
            "start_speed",
            self.start_speed,
            "must lie in (0, rotate_speed) m/s",
        );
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
        c.in_range("pilot_delay", self.pilot_delay, 0.0, 10.0);
        c.in_range("reverse", self.reverse, 0.0, 1.0);
        if let Some(v) = self.engine_failure_speed {
            c.rule(v > self.start_speed && v <= 150.0, "engine_failure_speed", v, "must lie in (start_speed, 150] m/s");
            c.rule(
                self.reject_speed.is_none(),
                "engine_failure_speed",
                v,
                "a take-off either goes on after an engine failure or is rejected at reject_speed: give one",
            );
            c.rule(
                self.failed_engine > 0,
                "failed_engine",
                self.failed_engine,
                "an engine failure needs the engine: 1 for the aircraft file's first",
            );
        }
        if let Some(d) = &self.directional {
            d.check("directional", c);
        }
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
            None => schedule(
                "elevator",
                Trigger::SpeedAbove(self.rotate_speed),
                Action::RampBy { by: self.rotation_elevator, duration: self.rotation_time },
            ),
            Some(v1) => {
                let at = Trigger::SpeedAbove(v1);
                // After the pilot's delay: each action as a table from V₁, held first.
                let (d, r) = (self.pilot_delay, self.reaction_time);
                let later = |from: f64, to: f64, ramp: f64| match d > 0.0 {
                    false if ramp > 0.0 => Action::Ramp { to, duration: ramp },
                    false => Action::Set(to),
                    true => Action::Table(
                        crate::table::Table1::new(vec![0.0, d, d + ramp.max(1e-3)], vec![from, from, to]).expect("increasing"),
                    ),
                };
                schedule("throttle", at, later(self.throttle, 0.0, r));
                schedule("spoiler", at, later(0.0, 1.0, r));
                schedule("brake_command", at, later(0.0, self.brake_pressure, 0.0));
                if self.reverse > 0.0 {
                    schedule("reverse", at, later(0.0, self.reverse, r));
                }
                if self.failed_engine > 0 {
                    schedule("failed_engine", at, Action::Set(self.failed_engine as f64));
                }
            }
        }
        if let (Some(vef), None) = (self.engine_failure_speed, self.reject_speed) {
            schedule("failed_engine", Trigger::SpeedAbove(vef), Action::Set(self.failed_engine as f64));
        }
        // The pilot holds the line it starts on, with the rudder (and the nose wheel).
        if let (Some(law), true, Some(rudder)) = (self.directional, model.airframe.lateral(), model.input_index("rudder")) {
            let a = model.airframe_offset;
            let y0 = model.airframe.motion(&x[a..]).position.y;
            let failed = model.input_index("failed_engine").filter(|_| self.engine_failure_speed.is_some()).map(|i| (i, self.pilot_delay));
            let steer = model.legs.iter().find(|l| l.steering.is_some()).map(|l| l.steering.as_ref().expect("found").command_input);
            let sign = model.airframe.aero_params().map_or(-1.0, |p| if p.yaw_rudder > 0.0 { 1.0 } else { -1.0 });
            sim.ws.controllers.add(Box::new(DirectionalPilot::new(law, model.airframe.clone(), a, y0, failed, sign, rudder, steer)), 0.0);
        }
        if self.reject_speed.is_some() {
            sim.ws.stop = Some(Trigger::SpeedBelow(STOPPED));
        }
        Ok((x, report))
    }

    fn default_channels(&self, model: &Model) -> Vec<String> {
        let mut v: Vec<String> = [
            "aircraft.x",
            "aircraft.z",
            "aircraft.u",
            "aircraft.pitch",
            "aircraft.lift",
            "input.elevator",
            "input.throttle",
            "aircraft.y",
            "aircraft.heading",
            "input.rudder",
            "input.failed_engine",
            "input.reverse",
        ]
        .map(String::from)
        .to_vec();
        for leg in &model.legs {
            v.push(format!("gear.{}.vertical_load", leg.name));
            v.push(format!("gear.{}.oleo.stroke", leg.name));
        }
        v.retain(|c| model.channel_index(c).is_some());
        v
    }

    fn metrics(&self, model: &Model) -> TakeOffMetricSet {
        let legs: Vec<String> = model.legs.iter().map(|l| l.name.clone()).collect();
        // The stop's deceleration counts from V₁ (the run's highest speed), its distance
        // and time from the release.
        let stop = self.reject_speed.map(|_| StopMetrics::new(model).decelerating_from_highest_speed());
        let vmcg = (self.engine_failure_speed.is_some() && model.airframe.lateral()).then(VmcgMetrics::default);
        WithLegs::new(
            TakeOffFigures {
                takeoff: TakeOffMetrics::new(&legs, self.screen_height, self.tail_arm),
                stop,
                vmcg,
                loads: LegLoadFactors::new(legs.iter().map(String::as_str)),
                rotate_speed: self.rotate_speed,
            },
            model,
        )
    }

    fn figures(&self, model: &Model, _metrics: &TakeOffMetricSet) -> Vec<Figure> {
        let s = |label: String, x: &str, y: String, scale: f64| SeriesSpec { label, x: x.into(), y, scale };
        let height =
            PanelSpec { y_label: "CG height change (m, up)".into(), series: vec![s("CG".into(), "aircraft.x", "aircraft.z".into(), -1.0)] };
        let speed = PanelSpec { y_label: "ground speed (m/s)".into(), series: vec![s("u".into(), "aircraft.x", "aircraft.u".into(), 1.0)] };
        let pitch =
            PanelSpec { y_label: "pitch (deg)".into(), series: vec![s("pitch".into(), "aircraft.x", "aircraft.pitch".into(), 1.0)] };
        let loads = PanelSpec {
            y_label: "vertical load (kN)".into(),
            series: model.legs.iter().map(|l| s(l.name.clone(), "aircraft.x", format!("gear.{}.vertical_load", l.name), 1e-3)).collect(),
        };
        let mut panels = vec![speed, pitch, height, loads];
        if model.airframe.lateral() {
            panels.push(PanelSpec {
                y_label: "lateral position (m, right)".into(),
                series: vec![s("CG".into(), "aircraft.x", "aircraft.y".into(), 1.0)],
            });
            panels.push(PanelSpec {
                y_label: "rudder (deg)".into(),
                series: vec![s("rudder".into(), "aircraft.x", "input.rudder".into(), 1f64.to_degrees())],
            });
        }
        let h = 300 * panels.len() as u32;
        vec![Figure {
            stem: "takeoff".into(),
            title: format!("Take-off, rotation at {} m/s", self.rotate_speed),
            x_label: "distance (m)".into(),
            size: (1000, h),
            panels,
            shade: None,
        }]
    }
}
