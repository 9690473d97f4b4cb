//! Taxi and turn: the whole aircraft rolling on the runway at a held ground speed, steered
//! by its nose wheel into a turn, run to a steady state (CS/FAR 25.495 turning: a steady
//! turn at 0.5 g lateral, the side load on each wheel 0.5 of its vertical load).
//!
//! On a 3-DOF aircraft (`longitudinal`) the case is a straight roll — a rough runway's,
//! whose profile is one track under every gear line, so a symmetric aircraft's lateral
//! freedoms carry nothing: steering and kicks are refused, and the turn's side loads and
//! lateral acceleration are zero.
//!
//! The aircraft (5- or 6-DOF, with a steered leg: `steering = "…"`) starts rolling at
//! `speed`, trimmed statically on its gear like a touchdown's ground start
//! ([`super::touchdown`], `start = "ground"`). From `steer_at` on, every steered leg's
//! command is `steering` (deg); its servo turns the wheel at its rate limit. An
//! autothrottle ([`crate::model::autothrottle`]) holds the ground speed unless
//! `hold_speed = false` (then the throttle stays at `throttle`). Other inputs — brakes
//! for a pivot (`gear.<leg>.wheel[<i>].brake_lock` set to 1 on the pivoting side: the
//! brakes hold whatever the torque, as CS/FAR 25.503 assumes), rudder — come from
//! `[[events]]`.
//!
//! Metrics ([`crate::record::TurnMetrics`]), over the last `window` seconds of the run: the
//! lateral acceleration, the radius and the speed of the turn, and for every leg the mean
//! side load and its ratio to the vertical load; with every leg's drop metrics (its peak
//! side load among them).

use serde::{Deserialize, Serialize};

use super::drop_test::DropMetricSet;
use super::steering_rig::{schedule_kick, ShimmySet};
use super::touchdown::Touchdown;
use super::trim::{TrimError, TrimReport};
use super::with_legs::{OwnFigures, WithLegs};
use super::{Figure, PanelSpec, Scenario, SeriesSpec};
use crate::model::aircraft::state as ac;
use crate::model::autothrottle::{Autothrottle, SpeedHold};
use crate::model::Checks;
use crate::record::{LegLoadFactors, Recorder, RideMetrics, TurnMetrics};
use crate::system::{Action, Channel, Event, Model, Sim, Trigger};

/// Taxi settings in a configuration's `[scenario]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Taxi {
    /// Ground speed at the start, and held (m/s).
    pub speed: f64,
    /// Nose-wheel steering command from `steer_at` on (deg, positive turning right).
    #[serde(default)]
    pub steering: f64,
    #[serde(default = "steer_at")]
    pub steer_at: f64,
    /// Whether the autothrottle holds the speed.
    #[serde(default = "yes")]
    pub hold_speed: bool,
    /// Throttle at the start (0–1), and the autothrottle's trim.
    #[serde(default)]
    pub throttle: f64,
    /// Simulated time (s).
    #[serde(default = "duration")]
    pub duration: f64,
    /// The closing stretch the turn's figures are averaged over (s).
    #[serde(default = "window")]
    pub window: f64,
    /// A yaw kick on every steered leg's swivel (N·m) from `kick_at` for `kick_duration`
    /// seconds: the whole aircraft's shimmy response, fitted as on the steering rig.
    #[serde(default)]
    pub kick_torque: f64,
    #[serde(default = "kick_at")]
    pub kick_at: f64,
    #[serde(default = "kick_duration")]
    pub kick_duration: f64,
    /// The cockpit's distance ahead of the CG (m), for its ride figures over rough ground.
    #[serde(default)]
    pub cockpit_arm: Option<f64>,
}

fn kick_at() -> f64 {
    2.0
}
fn kick_duration() -> f64 {
    0.01
}

fn steer_at() -> f64 {
    1.0
}
fn yes() -> bool {
    true
}
fn duration() -> f64 {
    20.0
}
fn window() -> f64 {
    3.0
}

impl crate::model::NumberFields for Taxi {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "speed" => &mut self.speed,
            "steering" => &mut self.steering,
            "steer_at" => &mut self.steer_at,
            "throttle" => &mut self.throttle,
            "duration" => &mut self.duration,
            "window" => &mut self.window,
            "kick_torque" => &mut self.kick_torque,
            "kick_at" => &mut self.kick_at,
            "kick_duration" => &mut self.kick_duration,
            "cockpit_arm" => self.cockpit_arm.as_mut()?,
            _ => return None,
        })
    }
}

impl Taxi {
    /// The ground start this case begins from.
    fn ground_start(&self) -> Touchdown {
        Touchdown::on_ground(self.speed, self.throttle, self.duration)
    }
}

/// The taxi's own figures: the turn, and each steered leg's shimmy response to a kick.
pub struct TaxiFigures {
    pub turn: TurnMetrics,
    /// The CG's and cockpit's vertical load factor over the same window (CS/FAR 25.491).
    pub ride: RideMetrics,
    /// Every leg's largest and least vertical load over its static load at the start.
    pub loads: LegLoadFactors,
    pub shimmy: ShimmySet,
    /// Whether the case is kicked (the shimmy lines of the summary are then shown).
    pub kicked: bool,
}

impl Recorder for TaxiFigures {
    fn begin(&mut self, c: &[Channel]) {
        self.turn.begin(c);
        self.ride.begin(c);
        self.loads.begin(c);
        self.shimmy.begin(c);
    }
    #[inline]
    fn record(&mut self, t: f64, row: &[f64]) {
        self.turn.record(t, row);
        self.ride.record(t, row);
        self.loads.record(t, row);
        self.shimmy.record(t, row);
    }
    /// Unkicked, the shimmy fit has no response of its own to resolve.
    fn needs_between(&self, t0: f64, start: &[f64], t1: f64, end: &[f64]) -> bool {
        self.turn.needs_between(t0, start, t1, end)
            || self.ride.needs_between(t0, start, t1, end)
            || self.loads.needs_between(t0, start, t1, end)
            || (self.kicked && self.shimmy.needs_between(t0, start, t1, end))
    }
}

/// The taxi's metrics: the turn, the kick's shimmy figures and every leg's drop metrics.
pub type TaxiMetricSet = WithLegs<TaxiFigures>;

impl OwnFigures for TaxiFigures {
    fn required_channels(&self) -> Vec<String> {
        let mut v = self.turn.required_channels();
        v.extend(self.ride.required_channels());
        v.extend(self.loads.required_channels());
        v.extend(OwnFigures::required_channels(&self.shimmy));
        v
    }
    fn fields(&self) -> Vec<(String, &'static str, f64)> {
        let mut v = self.turn.fields();
        v.extend(self.ride.fields());
        v.extend(OwnFigures::fields(&self.shimmy));
        v
    }
    fn leg_fields(&self, legs: &DropMetricSet) -> Vec<(String, &'static str, f64)> {
        self.loads.fields(&legs.summaries())
    }
    fn summary_lines(&self, legs: &DropMetricSet) -> Vec<String> {
        let s = self.turn.summary();
        // A straight run (a rough runway's) has no turn to report: its radius is infinite.
        let straight = !(s.radius.abs() < crate::record::STRAIGHT_RADIUS);
        let mut out = Vec::new();
        if straight {
            let lateral = unsigned_zero(s.lateral_acceleration, 4);
            out.push(format!("straight run at {:.2} m/s ({lateral:.4} g lateral over the closing window)", s.speed));
        } else {
            out.push(format!(
                "turn: {:.3} g lateral, radius {:.1} m at {:.2} m/s (over the closing window)",
                s.lateral_acceleration, s.radius, s.speed
            ));
            for l in &s.legs {
                out.push(format!(
                    "  gear.{}: side load {:.1} kN, {:.3} of its vertical load {:.1} kN; yaw moment {:.1} kN·m mean, {:.1} peak",
                    l.name,
                    l.mean_side_load * 1e-3,
                    l.side_load_ratio,
                    l.mean_vertical_load * 1e-3,
                    unsigned_zero(l.mean_yaw_moment * 1e-3, 1),
                    l.peak_yaw_moment * 1e-3
                ));
            }
        }
        out.push(self.ride.summary_line());
        // Every leg's peak loads over the run (CS/FAR 25.491's ground loads), and the
        // extremes of its vertical load as multiples of its static load at the start.
        out.push("peak leg loads over the run:".into());
        for l in legs.summaries() {
            out.push(format!(
                "  gear.{}: peak vertical load {:.1} kN at {:.2} s, peak drag load {:.1} kN at {:.2} s, max stroke {:.4} m",
                l.leg,
                l.peak_vertical_load * 1e-3,
                l.time_of_peak_vertical_load,
                l.peak_drag_load * 1e-3,
                l.time_of_peak_drag_load,
                l.max_stroke
            ));
            if let Some(f) = self.loads.of(&l) {
                out.push(format!(
                    "    vertical load {:.3} to {:.3} times its static {:.1} kN",
                    f.min_load_factor,
                    f.dynamic_load_factor,
                    f.static_vertical_load * 1e-3
                ));
            }
        }
        if self.kicked {
            out.extend(self.shimmy.summary_lines(legs));
        }
        out
    }
    fn summary_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut m = self.shimmy.summary_json();
        m.insert("turn".into(), serde_json::to_value(self.turn.summary()).unwrap_or_default());
        m
    }
}

/// `v` rounded to `decimals` places, a roundoff-sized negative as 0 (printed 0.0, not −0.0).
fn unsigned_zero(v: f64, decimals: i32) -> f64 {
    let scale = 10f64.powi(decimals);
    (v * scale).round() / scale + 0.0
}

impl Scenario for Taxi {
    type Metrics = TaxiMetricSet;

    fn check(&self, _legs: usize, c: &mut Checks) {
        c.rule(self.speed > 0.0 && self.speed <= 100.0, "speed", self.speed, "must lie in (0, 100] m/s");
        c.in_range("steering", self.steering, -90.0, 90.0);
        // The instants of a steering command and of a kick only matter where there is one
        // (a straight run over a rough runway, shorter than their defaults, needs neither).
        if self.steering != 0.0 {
            c.in_range("steer_at", self.steer_at, 0.0, self.duration);
        }
        c.in_range("throttle", self.throttle, 0.0, 1.0);
        c.rule(self.duration > 0.0 && self.duration <= 600.0, "duration", self.duration, "must lie in (0, 600] s");
        c.rule(self.window > 0.0 && self.window < self.duration, "window", self.window, "must lie in (0, duration)");
        c.finite("kick_torque", self.kick_torque);
        if self.kick_torque != 0.0 {
            c.in_range("kick_at", self.kick_at, 0.0, self.duration);
            c.rule(
                self.kick_duration > 0.0 && self.kick_duration <= self.duration,
                "kick_duration",
                self.kick_duration,
                "must lie in (0, duration]",
            );
        }
    }

    fn duration(&self) -> f64 {
        self.duration
    }

    fn ground_speed(&self) -> f64 {
        self.speed
    }

    fn initial_state(&self, sim: &mut Sim) -> Result<(Vec<f64>, TrimReport), TrimError> {
        let model = sim.model.clone();
        let (x, report) = self.ground_start().initial_state(sim)?;
        for st in model.legs.iter().filter_map(|l| l.steering.as_ref()) {
            let i = st.command_input;
            let events = &mut sim.ws.inputs.events;
            // Once, however often the case is started.
            if self.steering != 0.0 && !events.iter().any(|e| e.input == i) {
                events.push(Event {
                    trigger: Trigger::Time(self.steer_at),
                    input: i,
                    action: Action::Set(self.steering.to_radians()),
                    fired_at: None,
                });
            }
        }
        schedule_kick(sim, self.kick_torque, self.kick_at, self.kick_duration);
        if self.hold_speed {
            if let Some(throttle) = model.input_index("throttle") {
                let u = model.airframe_offset + ac::U;
                let v = model.airframe.lateral_velocity_index().map(|i| model.airframe_offset + i);
                sim.ws.controllers.add(Box::new(Autothrottle::new(SpeedHold::new(self.speed, self.throttle), u, v, throttle)), 0.0);
            }
        }
        Ok((x, report))
    }

    fn default_channels(&self, model: &Model) -> Vec<String> {
        let mut v: Vec<String> =
            ["aircraft.x", "aircraft.y", "aircraft.u", "aircraft.v", "aircraft.pitch", "input.throttle"].map(String::from).to_vec();
        for leg in &model.legs {
            let n = &leg.name;
            for q in
                ["vertical_load", "drag_load", "axle.side_force", "oleo.stroke", "steering.angle", "steering.command", "steering.torsion"]
            {
                v.push(format!("gear.{n}.{q}"));
            }
            for w in 0..leg.wheels.len() {
                for q in ["tyre.side_force", "tyre.vertical_force", "lateral_slip"] {
                    v.push(format!("gear.{n}.wheel[{w}].{q}"));
                }
            }
        }
        v.retain(|c| model.channel_index(c).is_some());
        v
    }

    fn metrics(&self, model: &Model) -> TaxiMetricSet {
        let legs: Vec<(String, usize)> = model.legs.iter().map(|l| (l.name.clone(), l.wheels.len())).collect();
        // Every steered leg's shimmy figures, fitted from the kick's end on (the columns are
        // there without a kick too, so a study may sweep it; unkicked, too few crests: NaN).
        let shimmy = ShimmySet::for_model(model, self.kick_at + self.kick_duration);
        WithLegs::new(
            TaxiFigures {
                turn: TurnMetrics::new(&legs, self.duration - self.window, model.airframe.lateral_velocity_index().is_some()),
                ride: RideMetrics::new(self.duration - self.window, self.cockpit_arm),
                loads: LegLoadFactors::new(legs.iter().map(|(n, _)| n.as_str())),
                shimmy,
                kicked: self.kick_torque != 0.0,
            },
            model,
        )
    }

    fn figures(&self, model: &Model, _metrics: &TaxiMetricSet) -> Vec<Figure> {
        let s = |label: String, x: &str, y: String, scale: f64| SeriesSpec { label, x: x.into(), y, scale };
        let mut vertical = PanelSpec { y_label: "vertical load (kN)".into(), series: vec![] };
        for leg in &model.legs {
            vertical.series.push(s(leg.name.clone(), "time", format!("gear.{}.vertical_load", leg.name), 1e-3));
        }
        // A 3-DOF airframe rolls straight on its centre line: no track, side loads or
        // steering to draw.
        if model.airframe.lateral_velocity_index().is_none() {
            let mut stroke = PanelSpec { y_label: "stroke (m)".into(), series: vec![] };
            for leg in &model.legs {
                stroke.series.push(s(leg.name.clone(), "time", format!("gear.{}.oleo.stroke", leg.name), 1.0));
            }
            let mut panels = vec![vertical, stroke];
            let mut pitch = PanelSpec { y_label: "bogie pitch (deg, nose up)".into(), series: vec![] };
            for leg in model.legs.iter().filter(|l| l.bogie.is_some()) {
                pitch.series.push(s(leg.name.clone(), "time", format!("gear.{}.bogie.pitch", leg.name), 1f64.to_degrees()));
            }
            if !pitch.series.is_empty() {
                panels.push(pitch);
            }
            return vec![Figure {
                stem: "loads".into(),
                title: format!("Straight roll at {} m/s (3-DOF) — leg loads and strokes", self.speed),
                x_label: "time (s)".into(),
                size: (1000, 400 * panels.len() as u32),
                panels,
                shade: None,
            }];
        }
        let track =
            PanelSpec { y_label: "y (m, right)".into(), series: vec![s("ground track".into(), "aircraft.x", "aircraft.y".into(), 1.0)] };
        let mut side = PanelSpec { y_label: "side load (kN)".into(), series: vec![] };
        let mut steer = PanelSpec { y_label: "steering (deg)".into(), series: vec![] };
        for leg in &model.legs {
            let n = &leg.name;
            for w in 0..leg.wheels.len() {
                side.series.push(s(format!("{n} {w}"), "time", format!("gear.{n}.wheel[{w}].tyre.side_force"), 1e-3));
            }
            if leg.steering.is_some() {
                steer.series.push(s(format!("{n} angle"), "time", format!("gear.{n}.steering.angle"), 1f64.to_degrees()));
                steer.series.push(s(format!("{n} command"), "time", format!("gear.{n}.steering.command"), 1f64.to_degrees()));
            }
        }
        vec![
            Figure {
                stem: "ground_track".into(),
                title: "Taxi — ground track".into(),
                x_label: "x along the runway (m)".into(),
                size: (900, 700),
                panels: vec![track],
                shade: None,
            },
            Figure {
                stem: "turn".into(),
                title: format!("Taxi at {} m/s, {}° nose-wheel steering — loads and steering", self.speed, self.steering),
                x_label: "time (s)".into(),
                size: (1000, 1000),
                panels: vec![steer, side, vertical],
                shade: None,
            },
        ]
    }
}
