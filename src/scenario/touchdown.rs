//! Whole-aircraft touchdown (CS/FAR 25.473 landing-load conditions, 25.479 level landing,
//! 25.481 tail-down landing): the aircraft is trimmed in a steady approach at the sink rate,
//! its gear hanging at full extension and the lowest tyre a given clearance above the
//! runway, and released through impact, spin-up, derotation and nose-gear slap-down.
//!
//! The trim, in the air at the release height (so ground effect counts), takes one of
//! two forms with aerodynamic lift:
//! - sink rate and pitch attitude given: it finds the speed, elevator and throttle;
//! - sink rate and speed given: it finds the pitch, elevator and throttle;
//!
//! both to zero forward, vertical and pitch acceleration (throttle only when the aircraft
//! has engines; elevator only when the data give it a moment). With both speed and pitch
//! given the heave is not trimmed: lift is what the aerodynamics give at that attitude.
//! With prescribed lift (`lift = "prescribed"`, λ·W at the CG), speed and pitch are given.
//! Wheels do not spin at release. Controls then hold their trimmed values unless events
//! program them (elevator for derotation, spoilers, reverse thrust).
//!
//! Metrics, per leg (the drop-test set of [`crate::record::DropMetrics`], columns
//! `<leg>_<metric>`: the nose leg's peak vertical load is the slap-down load) and for the
//! aircraft (`aircraft_<metric>`): peak CG load factor, largest nose-down pitch rate,
//! attitude at first contact and largest pitch.

use serde::{Deserialize, Serialize};

use super::drop_test::DropMetricSet;
use super::trim::{trim, Target, TrimError, TrimProblem, TrimReport};
use super::{Figure, MetricSet, PanelSpec, Scenario, SeriesSpec};
use crate::model::aircraft::state as ac;
use crate::model::airframe::Airframe;
use crate::model::longitudinal::LiftModel;
use crate::model::rigid_body::RigidBodyModel;
use crate::model::Checks;
use crate::record::{DropSummary, Peak, Recorder, StopMetrics};
use crate::system::{Channel, Model, Signal, Sim, Trigger};

/// Touchdown settings in a configuration file's `[scenario]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Touchdown {
    /// Sink rate at release (m/s), positive down: 3.05 m/s at design landing weight, 1.83 m/s
    /// at design take-off weight (CS/FAR 25.473).
    pub sink_rate: f64,
    /// Forward speed (m/s); no wind, so it is also the airspeed.
    #[serde(default)]
    pub forward_speed: Option<f64>,
    /// The forward speed as a multiple of the aircraft's 1-g stall speed out of ground
    /// effect at the case's weight, √(2W/(ρ·S·C_L,max)) from its lift table, in place of
    /// `forward_speed` (an approach start): a study sweeping the weight keeps each case at
    /// the same margin over the stall (1.23 for a reference approach speed).
    #[serde(default)]
    pub speed_over_stall: Option<f64>,
    /// Pitch attitude at release (deg, nose up).
    #[serde(default)]
    pub pitch: Option<f64>,
    /// Gap between the lowest tyre and the runway at release (m); 0 releases it 1 mm clear,
    /// so that no tyre force enters the trim.
    #[serde(default)]
    pub initial_clearance: f64,
    /// Lift factor λ for prescribed lift (lift = λ·W).
    #[serde(default = "one")]
    pub lift_factor: f64,
    /// Spoiler deployment at release (0–1).
    #[serde(default)]
    pub spoiler: f64,
    /// Roll attitude at release (deg, right wing down), for a rolled (one-gear) landing;
    /// a 6-DOF airframe only. Not given, it is 0 — or, with a side velocity, the trimmed
    /// roll of the steady sideslip (wing low into the sideslip: the weight's side
    /// component balances the side force).
    #[serde(default)]
    pub roll: Option<f64>,
    /// Lateral velocity over the runway at release (m/s, to the right), for a drift
    /// landing in a sideslip (no wind, so it is also the sideslip velocity); a 5- or 6-DOF
    /// airframe. The approach trim finds the rudder (and on the 6-DOF aircraft the aileron)
    /// that holds it steady.
    #[serde(default)]
    pub side_velocity: f64,
    /// Simulated time (s): the run ends there, or earlier at the stop condition.
    #[serde(default = "five")]
    pub duration: f64,
    /// A condition that ends the run before its duration: `{ speed_below = 5.0 }` (m/s) or
    /// `{ pitch_below = 0.5 }` (deg), located in time.
    #[serde(default)]
    pub stop: Option<Stop>,
    /// Where the run starts: `"approach"` (the default; trimmed in the air at the sink rate)
    /// or `"ground"` (at rest on the runway, or rolling at `forward_speed`, with the gear
    /// loaded statically: the trim finds the height, the pitch and every strut's closure,
    /// with thrust at the given `throttle`).
    #[serde(default)]
    pub start: Start,
    /// Throttle (0–1) held at a ground start.
    #[serde(default)]
    pub throttle: f64,
    /// The tail-strike point from the CG in body axes, [Δx, Δz] (m; x forward, z down):
    /// with it the run reports the least tail clearance above the runway (negative: a tail
    /// strike, CS/FAR 25.481's tail-down landing).
    #[serde(default)]
    pub tail_arm: Option<[f64; 2]>,
}

/// Where a touchdown or roll-out starts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Start {
    #[default]
    Approach,
    Ground,
}

/// The stop condition of a touchdown or roll-out: exactly one field.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stop {
    #[serde(default)]
    pub speed_below: Option<f64>,
    #[serde(default)]
    pub pitch_below: Option<f64>,
}

impl Stop {
    pub fn trigger(&self) -> Option<Trigger> {
        match (self.speed_below, self.pitch_below) {
            (Some(v), None) => Some(Trigger::SpeedBelow(v)),
            (None, Some(p)) => Some(Trigger::PitchBelow(p.to_radians())),
            _ => None,
        }
    }
}

fn one() -> f64 {
    1.0
}
fn five() -> f64 {
    5.0
}

/// The least clearance the aircraft is trimmed and released at (m): a tyre just touching
/// would put the kink of its force law inside the trim's Newton steps.
const TRIM_CLEARANCE: f64 = 1e-3;

/// The speed the trim starts from when it solves for the speed (m/s).
const SPEED_GUESS: f64 = 70.0;

impl crate::model::NumberFields for Touchdown {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "sink_rate" => &mut self.sink_rate,
            "forward_speed" => self.forward_speed.as_mut()?,
            "speed_over_stall" => self.speed_over_stall.as_mut()?,
            "pitch" => self.pitch.as_mut()?,
            "initial_clearance" => &mut self.initial_clearance,
            "lift_factor" => &mut self.lift_factor,
            "spoiler" => &mut self.spoiler,
            "throttle" => &mut self.throttle,
            "roll" => self.roll.as_mut()?,
            "side_velocity" => &mut self.side_velocity,
            "duration" => &mut self.duration,
            _ => return None,
        })
    }
}

/// The aircraft's own metrics of a touchdown.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct AirframeSummary {
    /// Forward speed at release (m/s): given, trimmed, or the multiple of the stall speed.
    pub approach_speed: f64,
    pub peak_load_factor: f64,
    pub time_of_peak_load_factor: f64,
    /// Largest nose-down pitch rate (deg/s, positive nose down).
    pub max_nose_down_pitch_rate: f64,
    pub time_of_max_nose_down_pitch_rate: f64,
    /// Pitch at the first tyre contact (deg).
    pub touchdown_pitch: f64,
    pub time_of_touchdown: f64,
    pub max_pitch: f64,
    /// Distance run along the runway from release (m), speed and time at the end of the run.
    pub distance: f64,
    pub final_speed: f64,
    pub final_time: f64,
    /// The least tail clearance (m) and when (s), with a `tail_arm`; NaN without.
    pub min_tail_clearance: f64,
    pub time_of_min_tail_clearance: f64,
}

impl AirframeSummary {
    /// The figures every touchdown reports (the tail clearance, with a tail point, is
    /// [`TouchdownMetricSet`]'s to add).
    pub fn fields(&self) -> [(&'static str, &'static str, f64); 11] {
        [
            ("approach_speed", "m/s", self.approach_speed),
            ("peak_load_factor", "g", self.peak_load_factor),
            ("time_of_peak_load_factor", "s", self.time_of_peak_load_factor),
            ("max_nose_down_pitch_rate", "deg/s", self.max_nose_down_pitch_rate),
            ("time_of_max_nose_down_pitch_rate", "s", self.time_of_max_nose_down_pitch_rate),
            ("touchdown_pitch", "deg", self.touchdown_pitch),
            ("time_of_touchdown", "s", self.time_of_touchdown),
            ("max_pitch", "deg", self.max_pitch),
            ("distance", "m", self.distance),
            ("final_speed", "m/s", self.final_speed),
            ("final_time", "s", self.final_time),
        ]
    }
}

/// The touchdown's metric set: the drop test's per-leg set and the aircraft's own.
pub struct TouchdownMetricSet {
    legs: DropMetricSet,
    /// Channel indices: load factor, pitch, pitch rate, x, u, then each leg's vertical load.
    idx: Vec<usize>,
    air: AirframeSummary,
    /// Peaks of the load factor and of the nose-down pitch rate, refined between samples.
    peaks: [Peak; 2],
    touched: bool,
    started: bool,
    x0: f64,
    /// The stop and the brakes, when any leg is braked.
    stop: Option<StopMetrics>,
    /// The tail-strike point from the CG in body axes, [Δx, Δz] (m).
    tail_arm: Option<[f64; 2]>,
}

/// Metrics of the tail clearance, with a tail point.
const TAIL_FIELDS: [(&str, &str); 2] = [("aircraft_min_tail_clearance", "m"), ("aircraft_time_of_min_tail_clearance", "s")];

impl TouchdownMetricSet {
    pub fn summaries(&self) -> Vec<DropSummary> {
        self.legs.summaries()
    }
    pub fn airframe(&self) -> &AirframeSummary {
        &self.air
    }
    fn airframe_channels(&self) -> Vec<String> {
        let mut v: Vec<String> =
            ["aircraft.load_factor", "aircraft.pitch", "aircraft.pitch_rate", "aircraft.x", "aircraft.u", "aircraft.z"]
                .iter()
                .map(|s| s.to_string())
                .collect();
        v.extend(self.legs.leg_names().map(|l| format!("gear.{l}.vertical_load")));
        v
    }
}

impl Recorder for TouchdownMetricSet {
    fn begin(&mut self, c: &[Channel]) {
        self.legs.begin(c);
        if let Some(s) = &mut self.stop {
            s.begin(c);
        }
        self.idx = self
            .airframe_channels()
            .iter()
            .map(|n| c.iter().position(|ch| &ch.name == n).expect("touchdown metrics need their channels in the row"))
            .collect();
        self.air = AirframeSummary {
            max_pitch: f64::NEG_INFINITY,
            min_tail_clearance: f64::NAN,
            time_of_min_tail_clearance: f64::NAN,
            ..Default::default()
        };
        self.peaks = [Peak::new(0.0); 2];
        self.started = false;
        self.touched = false;
    }
    fn record(&mut self, t: f64, row: &[f64]) {
        self.legs.record(t, row);
        if let Some(s) = &mut self.stop {
            s.record(t, row);
        }
        let (nz, pitch, rate, x, u) = (row[self.idx[0]], row[self.idx[1]], row[self.idx[2]], row[self.idx[3]], row[self.idx[4]]);
        if !self.started {
            self.x0 = x;
            self.air.approach_speed = u;
            self.started = true;
        }
        (self.air.distance, self.air.final_speed, self.air.final_time) = (x - self.x0, u, t);
        self.peaks[0].push(t, nz);
        self.peaks[1].push(t, -rate);
        let a = &mut self.air;
        (a.peak_load_factor, a.time_of_peak_load_factor) = (self.peaks[0].value, self.peaks[0].time);
        (a.max_nose_down_pitch_rate, a.time_of_max_nose_down_pitch_rate) = (self.peaks[1].value, self.peaks[1].time);
        a.max_pitch = a.max_pitch.max(pitch);
        if let Some(arm) = self.tail_arm {
            let c = crate::record::tail_clearance(row[self.idx[5]], pitch.to_radians(), arm);
            if !(c >= a.min_tail_clearance) {
                (a.min_tail_clearance, a.time_of_min_tail_clearance) = (c, t);
            }
        }
        if !self.touched && self.idx[6..].iter().any(|&i| row[i] > 0.0) {
            self.touched = true;
            a.touchdown_pitch = pitch;
            a.time_of_touchdown = t;
        }
    }
}

impl MetricSet for TouchdownMetricSet {
    fn required_channels(&self) -> Vec<String> {
        let mut v = self.legs.required_channels();
        let stop = self.stop.as_ref().map(|s| s.required_channels()).unwrap_or_default();
        for c in self.airframe_channels().into_iter().chain(stop) {
            if !v.contains(&c) {
                v.push(c);
            }
        }
        v
    }
    fn catalogue(&self) -> Vec<(String, &'static str)> {
        let mut v = self.legs.catalogue();
        v.extend(AirframeSummary::default().fields().map(|(suffix, unit, _)| (format!("aircraft_{suffix}"), unit)));
        if self.tail_arm.is_some() {
            v.extend(TAIL_FIELDS.map(|(n, u)| (n.to_string(), u)));
        }
        if let Some(s) = &self.stop {
            v.extend(s.fields().into_iter().map(|(n, u, _)| (n, u)));
        }
        v
    }
    fn values(&self) -> Vec<f64> {
        let mut v = self.legs.values();
        v.extend(self.air.fields().map(|f| f.2));
        if self.tail_arm.is_some() {
            v.extend([self.air.min_tail_clearance, self.air.time_of_min_tail_clearance]);
        }
        if let Some(s) = &self.stop {
            v.extend(s.fields().into_iter().map(|f| f.2));
        }
        v
    }
    fn summary_lines(&self) -> Vec<String> {
        let a = &self.air;
        let mut out = vec![
            format!("aircraft: touchdown at {:.3} s, pitch {:.2}°; max pitch {:.2}°", a.time_of_touchdown, a.touchdown_pitch, a.max_pitch),
            format!("  peak CG load factor   {:8.3} g at {:.3} s", a.peak_load_factor, a.time_of_peak_load_factor),
            format!("  max nose-down rate    {:8.2} °/s at {:.3} s", a.max_nose_down_pitch_rate, a.time_of_max_nose_down_pitch_rate),
            format!("  ran {:.1} m in {:.2} s, to {:.2} m/s", a.distance, a.final_time, a.final_speed),
        ];
        if self.tail_arm.is_some() {
            let strike = if a.min_tail_clearance < 0.0 { " — TAIL STRIKE" } else { "" };
            out.push(format!("  least tail clearance  {:8.3} m at {:.3} s{strike}", a.min_tail_clearance, a.time_of_min_tail_clearance));
        }
        for s in self.summaries() {
            if s.peak_vertical_load <= 0.0 {
                // A leg that never touched (the nose held off): its fore-aft leg loads are
                // its unsprung mass's inertia, not a spin-up.
                out.push(format!(
                    "gear.{}: no ground contact (fore-aft leg load {:.1} kN aft, {:.1} kN forward: the unsprung mass's inertia)",
                    s.leg,
                    s.spin_up_load * 1e-3,
                    s.spring_back_load * 1e-3
                ));
                continue;
            }
            out.push(format!("gear.{}:", s.leg));
            out.push(format!("  peak vertical load   {:10.1} kN at {:.3} s", s.peak_vertical_load * 1e-3, s.time_of_peak_vertical_load));
            out.push(format!("  spin-up (aft) load   {:10.1} kN at {:.3} s", s.spin_up_load * 1e-3, s.time_of_spin_up_load));
            if s.peak_side_load > 1.0 {
                out.push(format!("  peak side load       {:10.1} kN at {:.3} s", s.peak_side_load * 1e-3, s.time_of_peak_side_load));
            }
            out.push(format!("  spring-back (fwd)    {:10.1} kN at {:.3} s", s.spring_back_load * 1e-3, s.time_of_spring_back_load));
            out.push(format!("  max stroke           {:10.4} m  (margin to stop {:.4} m)", s.max_stroke, s.stroke_margin));
            out.push(format!("  max tyre deflection  {:10.4} m  (margin to rim {:.4} m)", s.max_tyre_deflection, s.tyre_bottoming_margin));
            out.push(format!(
                "  energy absorbed      {:10.1} kJ in first compression (strut efficiency {:.1} %)",
                s.strut_energy * 1e-3,
                s.strut_efficiency * 100.0
            ));
        }
        if let Some(s) = &self.stop {
            out.extend(s.summary_lines());
        }
        out
    }
    fn summary_json(&self) -> serde_json::Value {
        match &self.stop {
            Some(s) => {
                serde_json::json!({ "aircraft": self.air, "legs": self.summaries(), "stop": s.summary(), "brakes": s.brakes.iter().map(|b| b.summary()).collect::<Vec<_>>() })
            }
            None => serde_json::json!({ "aircraft": self.air, "legs": self.summaries() }),
        }
    }
    fn travel(&self) -> f64 {
        self.legs.travel()
    }
    /// The energy the gear has to absorb: the vertical kinetic energy at release plus the
    /// weight's work over the gear's travel (the forward kinetic energy, a hundred times
    /// larger, mostly stays with the aircraft and would hide errors).
    fn energy_scale(&self, model: &Model, x0: &[f64]) -> Option<f64> {
        if self.stop.is_some() {
            // Braked to a stop: the forward kinetic energy is what the brakes absorb.
            return Some(model.kinetic_energy(x0));
        }
        let w = x0[model.airframe_offset + ac::W];
        let m = model.drop_weight() / crate::model::G;
        Some(0.5 * m * w * w + model.drop_weight() * self.travel())
    }
}

/// The trims' unknowns for the gear: each axle's offset from its hanging point in body
/// axes (x and z, and y with lateral freedom), with their names and those of the targets
/// (each axle's acceleration relative to its body point).
fn axle_unknowns(model: &Model) -> (&'static [&'static str], Vec<String>, Vec<String>) {
    let dims: &'static [&'static str] = if model.airframe.lateral() { &["x", "y", "z"] } else { &["x", "z"] };
    let mut names = Vec::new();
    let mut targets = Vec::new();
    for leg in &model.legs {
        for d in dims {
            names.push(format!("gear.{}.axle.{d} (body)", leg.name));
            targets.push(format!("gear.{} axle relative acceleration {d}", leg.name));
        }
    }
    (dims, names, targets)
}

/// Adds the bogies' pitches to a trim's unknowns — every bogie's on the ground, in the air
/// only those a pitch trimmer holds — and returns their state offsets.
fn bogie_unknowns(model: &Model, on_ground: bool, names: &mut Vec<String>, targets: &mut Vec<String>) -> Vec<usize> {
    let mut v = Vec::new();
    for (offset, name, target) in super::trim::bogie_unknowns(model, on_ground) {
        names.push(name);
        targets.push(target);
        v.push(offset);
    }
    v
}

impl Touchdown {
    /// Writes the release attitude: the pitch, and on a 6-DOF aircraft the roll.
    fn set_attitude(&self, air: &Airframe, x: &mut [f64], pitch: f64) {
        match air {
            Airframe::RigidBody(_) => RigidBodyModel::set_attitude(x, self.roll.unwrap_or(0.0).to_radians(), pitch, 0.0),
            _ => air.set_pitch(x, pitch),
        }
    }

    /// The ground start: at rest (or rolling at the forward speed) on the runway, trimmed for
    /// zero vertical and pitch acceleration of the aircraft and zero acceleration of every
    /// axle relative to its leg, with the wheels rolling.
    fn ground_state(&self, sim: &mut Sim) -> Result<(Vec<f64>, TrimReport), TrimError> {
        let model = sim.model.clone();
        let air = &model.airframe;
        let a = model.airframe_offset;
        let mut x = model.rest_state();
        let speed = self.forward_speed.unwrap_or(0.0);
        x[a + ac::U] = speed;
        let pitch = self.pitch.unwrap_or(0.0).to_radians();
        self.set_attitude(air, &mut x[a..], pitch);
        let (dims, mut names, mut targets) = axle_unknowns(&model);
        names.extend(["aircraft.z".to_string(), "aircraft.pitch (rad)".to_string()]);
        targets.extend(["aircraft ẇ".to_string(), "aircraft q̇".to_string()]);
        for n in &model.modes {
            names.push(format!("aircraft.mode.{}.eta", n.mode.name));
            targets.push(format!("aircraft.mode.{} η̈", n.mode.name));
        }
        // Start with every tyre at one height above the runway under it — the pitch that
        // sets the foremost and the aftmost tyre bottoms on the profile, unless the pitch is
        // given — the lowest just touching, then lowered by a typical static closure, each
        // axle pushed up its strut to meet the runway (below).
        let elevation = |p: &nalgebra::Vector3<f64>| model.runway.profile(p.x, p.y).0;
        // The axle of a leg hanging on its extension stop, in the aircraft's axes.
        let hanging_axle =
            |leg: &crate::system::LegNode| leg.attachment + leg.frame.strut * (leg.structure.length - leg.oleo.hanging_stroke());
        let bottom = |leg: &crate::system::LegNode| {
            let r = leg.wheels.iter().map(|w| w.tyre.radius).fold(0.0, f64::max);
            hanging_axle(leg) + nalgebra::Vector3::new(0.0, 0.0, r)
        };
        // The foremost and the aftmost leg, the lower of two abreast (a pair of mains one
        // of which sits higher levels the aircraft on the other, and the higher one is the
        // odd one out).
        let pick = |ahead: f64| {
            move |m: Option<nalgebra::Vector3<f64>>, p: nalgebra::Vector3<f64>| {
                Some(m.map_or(p, |m| {
                    let d = ahead * (p.x - m.x);
                    if d > 1e-3 || (d.abs() <= 1e-3 && p.z > m.z) {
                        p
                    } else {
                        m
                    }
                }))
            }
        };
        let fore = model.legs.iter().map(bottom).fold(None, pick(1.0));
        let aft = model.legs.iter().map(bottom).fold(None, pick(-1.0));
        let pitch = match (self.pitch, fore, aft) {
            (None, Some(f), Some(b)) if f.x - b.x > 1e-3 => ((f.z - b.z + elevation(&f) - elevation(&b)) / (f.x - b.x)).atan(),
            _ => pitch,
        };
        self.set_attitude(air, &mut x[a..], pitch);
        let body = air.motion(&x[a..]);
        // Each leg's lowest tyre bottom below the runway under it (m, down positive), the
        // leg hanging on its extension stop.
        let reach: Vec<f64> = model
            .legs
            .iter()
            .map(|leg| {
                let (r, _) = body.point(&hanging_axle(leg));
                leg.wheels.iter().map(|wh| r.z + wh.tyre.radius + elevation(&r)).fold(f64::NEG_INFINITY, f64::max)
            })
            .collect();
        let lowest = reach.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let closure = 0.25;
        let mut v = Vec::new();
        // Each axle pushed up its strut so that its tyres start 5 cm deflected whatever the
        // leg's clearance (a leg a few centimetres higher than the rest — a bump under it,
        // a crowned runway, a shorter leg — would otherwise start in the air, where the trim
        // has no derivative to go by); one that cannot reach starts hanging.
        for (leg, &r) in model.legs.iter().zip(&reach) {
            let up = -leg.frame.strut * (closure - 0.05 - (lowest - r)).max(0.0);
            v.extend(if dims.len() == 3 { vec![up.x, up.y, up.z] } else { vec![up.x, up.z] });
        }
        v.extend([-lowest + closure, pitch]);
        v.extend(model.modes.iter().map(|_| 0.0));
        // On the ground every bogie settles where its axles' loads balance about its pivot.
        let bogies = bogie_unknowns(&model, true, &mut names, &mut targets);
        v.extend(bogies.iter().map(|_| 0.0));
        // Rolling, every wheel turns freely. (Started at V/R₀ with no slip, the wheels would
        // spin up in the first tens of milliseconds, through a drag spike several times the
        // rolling drag.)
        let mut wheels = Vec::new();
        for [spin, slip] in super::trim::wheel_unknowns(&model, speed) {
            wheels.push((spin.0, slip.0));
            for (_, name, target, start) in [spin, slip] {
                names.push(name);
                targets.push(target);
                v.push(start);
            }
        }
        let problem = TrimProblem {
            free: names.iter().cloned().enumerate().collect(),
            targets: targets.into_iter().enumerate().map(|(k, name)| Target { name, terms: vec![(k, 1.0)] }).collect(),
            typical: vec![1.0; names.len()],
            tolerance: 1e-6,
            max_iterations: 100,
        };
        let mut t = ApproachTrim {
            sim: &mut *sim,
            base: x,
            d: vec![0.0; model.dim()],
            dims: dims.len(),
            roll_trim: false,
            airframe_var: Some(Var::Ground),
            inputs: vec![],
            bogies,
            wheels,
        };
        let report = trim(&mut t, 0.0, &mut v, &problem).map_err(|cause| {
            // A leg whose tyres hang clear of the runway while the others carry the
            // aircraft gives the trim nothing to hold it by: name it, not the Jacobian.
            match model.legs.iter().zip(&reach).map(|(leg, &r)| (leg, lowest - r)).max_by(|p, q| p.1.total_cmp(&q.1)) {
                Some((leg, clearance)) if clearance > closure => {
                    TrimError::LegOffGround { leg: leg.name.clone(), clearance, pitch_deg: pitch.to_degrees(), cause: Box::new(cause) }
                }
                _ => cause,
            }
        })?;
        let x = t.state(&v);
        sim.ws.x_start = x[a + ac::X];
        Ok((x, report))
    }
}

impl Touchdown {
    /// A start on the ground at `speed` with the throttle at `throttle`, trimmed statically
    /// on the gear: what the taxi and the take-off begin from.
    pub fn on_ground(speed: f64, throttle: f64, duration: f64) -> Self {
        Touchdown {
            sink_rate: 0.0,
            forward_speed: Some(speed),
            speed_over_stall: None,
            pitch: None,
            initial_clearance: 0.0,
            lift_factor: 1.0,
            spoiler: 0.0,
            roll: None,
            side_velocity: 0.0,
            duration,
            stop: None,
            start: Start::Ground,
            throttle,
            tail_arm: None,
        }
    }
}

/// The lift curve's top of an aircraft with aerodynamic lift and a lift table: (α at the
/// peak (rad), C_L,max, the 1-g stall speed out of ground effect at the model's weight).
fn stall_data(model: &Model) -> Option<(f64, f64, f64)> {
    let p = model.airframe.aero_params().filter(|_| model.airframe.lift_model() == Some(LiftModel::Aerodynamic))?;
    let (peak, cl_max) = p.lift_curve_peak()?;
    Some((peak, cl_max, p.stall_speed(model.drop_weight())?))
}

impl Touchdown {
    /// A failed approach trim, with the stall speed where the approach is within 15 % of it.
    fn near_stall(&self, model: &Model, forward_speed: Option<f64>, cause: TrimError) -> TrimError {
        let Some((peak, cl_max, stall_speed)) = stall_data(model) else { return cause };
        let speed = forward_speed.unwrap_or(SPEED_GUESS);
        if speed > 1.15 * stall_speed {
            return cause;
        }
        TrimError::NearStall { speed, stall_speed, cl_max, peak_deg: peak.to_degrees(), cause: Box::new(cause) }
    }

    /// Refuses an approach trimmed at an angle of attack past the top of the lift curve.
    fn refuse_stalled(&self, sim: &mut Sim, x: &[f64]) -> Result<(), TrimError> {
        let Some((peak, cl_max, stall_speed)) = stall_data(&sim.model) else { return Ok(()) };
        let mut d = vec![0.0; x.len()];
        crate::integrate::OdeSystem::rhs(sim, 0.0, x, &mut d);
        let e = &sim.ws.scratch.airframe;
        if e.alpha <= peak + 1e-9 {
            return Ok(());
        }
        Err(TrimError::Stalled { speed: e.airspeed, alpha_deg: e.alpha.to_degrees(), peak_deg: peak.to_degrees(), cl_max, stall_speed })
    }
}

impl Scenario for Touchdown {
    type Metrics = TouchdownMetricSet;

    fn check(&self, legs: usize, c: &mut Checks) {
        c.in_range("sink_rate", self.sink_rate, 0.0, 10.0);
        if let Some([x, z]) = self.tail_arm {
            c.finite("tail_arm[0]", x);
            c.finite("tail_arm[1]", z);
        }
        if let Some(v) = self.forward_speed {
            c.in_range("forward_speed", v, 0.0, 150.0);
        }
        if let Some(p) = self.pitch {
            c.in_range("pitch", p, -10.0, 25.0);
        }
        c.rule(
            self.start == Start::Ground || self.forward_speed.is_some() || self.speed_over_stall.is_some() || self.pitch.is_some(),
            "forward_speed",
            "none (nor pitch)",
            "give the forward speed (or speed_over_stall), the pitch attitude, or both",
        );
        if let Some(k) = self.speed_over_stall {
            c.rule(k > 1.0 && k <= 3.0, "speed_over_stall", k, "must lie in (1, 3]: the approach speed over the 1-g stall speed");
            c.rule(self.forward_speed.is_none(), "speed_over_stall", k, "give forward_speed or speed_over_stall, not both");
            c.rule(self.start == Start::Approach, "speed_over_stall", k, "sets an approach speed: not for a start on the ground");
        }
        c.in_range("throttle", self.throttle, 0.0, 1.0);
        c.rule(self.start == Start::Approach || self.sink_rate == 0.0, "sink_rate", self.sink_rate, "must be 0 for a start on the ground");
        c.in_range("initial_clearance", self.initial_clearance, 0.0, 5.0);
        c.in_range("lift_factor", self.lift_factor, 0.0, 2.0);
        c.in_range("spoiler", self.spoiler, 0.0, 1.0);
        if let Some(r) = self.roll {
            c.in_range("roll", r, -15.0, 15.0);
        }
        c.in_range("side_velocity", self.side_velocity, -10.0, 10.0);
        c.rule(self.duration > 0.0 && self.duration <= 600.0, "duration", self.duration, "must lie in (0, 600] s");
        c.rule(legs >= 1, "kind", "\"touchdown\" with no legs", "needs at least one leg");
        if let Some(s) = &self.stop {
            let given: Vec<String> = [("speed_below", s.speed_below), ("pitch_below", s.pitch_below)]
                .iter()
                .filter_map(|(n, v)| v.map(|v| format!("{n} = {v}")))
                .collect();
            c.rule(
                s.trigger().is_some(),
                "stop",
                format!("{{ {} }}", given.join(", ")),
                "give exactly one of speed_below (m/s), pitch_below (deg)",
            );
        }
    }

    fn duration(&self) -> f64 {
        self.duration
    }

    fn ground_speed(&self) -> f64 {
        self.forward_speed.unwrap_or(SPEED_GUESS)
    }

    fn initial_state(&self, sim: &mut Sim) -> Result<(Vec<f64>, TrimReport), TrimError> {
        let model = sim.model.clone();
        let air = &model.airframe;
        let input = |n: &str| model.input_index(n).expect("declared by the whole-aircraft airframes");
        let (lift_i, elev_i, thr_i, spoil_i) = (input("lift_factor"), input("elevator"), input("throttle"), input("spoiler"));
        sim.ws.inputs.set_initial(lift_i, Signal::Constant(self.lift_factor));
        sim.ws.inputs.set_initial(spoil_i, Signal::Constant(self.spoiler));
        sim.ws.inputs.reset();
        sim.ws.stop = self.stop.as_ref().and_then(Stop::trigger);
        if self.start == Start::Ground {
            sim.ws.inputs.set_initial(thr_i, Signal::Constant(self.throttle));
            sim.ws.inputs.reset();
            return self.ground_state(sim);
        }
        let forward_speed = match self.speed_over_stall {
            None => self.forward_speed,
            Some(k) => {
                Some(k * model.airframe.aero_params().and_then(|p| p.stall_speed(model.drop_weight())).ok_or(TrimError::NoStallSpeed)?)
            }
        };
        let a = model.airframe_offset;
        let mut x = model.rest_state();
        x[a + ac::Z] = -50.0;
        x[a + ac::U] = forward_speed.unwrap_or(SPEED_GUESS);
        x[a + ac::W] = self.sink_rate;
        // With the speed given and the pitch trimmed, the pitch whose angle of attack, on the
        // rising side of the lift curve, carries the weight out of ground effect.
        let lift_guess = || {
            let (p, v) = (air.aero_params()?, forward_speed?);
            let cl = model.drop_weight() / (0.5 * p.air_density * v * v * p.reference_area);
            Some(p.alpha_for_lift(cl).unwrap_or(p.lift_curve_peak()?.0) - (self.sink_rate / v).atan())
        };
        let pitch = self.pitch.unwrap_or(0.0).to_radians();
        self.set_attitude(air, &mut x[a..], pitch);
        if let Some(v) = air.lateral_velocity_index() {
            x[a + v] = self.side_velocity;
        }
        // The trim's unknowns: each axle's offset from its hanging point (body axes; x and z,
        // and y with lateral freedom), the speed or the pitch, the throttle and the elevator.
        let mut names: Vec<String> = Vec::new();
        let mut trim_targets: Vec<String> = Vec::new();
        let (dims, axle_names, axle_targets) = axle_unknowns(&model);
        names.extend(axle_names);
        trim_targets.extend(axle_targets);
        let aerodynamic = air.lift_model() == Some(LiftModel::Aerodynamic);
        let airframe_var = match (aerodynamic, forward_speed, self.pitch) {
            (true, Some(_), None) => Some(Var::Pitch),
            (true, None, Some(_)) => Some(Var::Speed),
            _ => None,
        };
        if let Some(var) = airframe_var {
            names.push(if var == Var::Pitch { "aircraft.pitch (rad)" } else { "aircraft.u" }.to_string());
            trim_targets.push("aircraft ẇ".into());
        }
        let roll_trim = self.roll.is_none() && self.side_velocity != 0.0 && air.roll_rate_index().is_some();
        if roll_trim {
            names.push("aircraft.roll (rad)".into());
            trim_targets.push("aircraft v̇".into());
        }
        let mut inputs = Vec::new();
        if air.engine_count() > 0 {
            inputs.push((thr_i, Zeroes::Forward));
            names.push("input.throttle".into());
            trim_targets.push("aircraft u̇".into());
        }
        if air.aero_params().is_some_and(|p| p.cm_elevator != 0.0) {
            inputs.push((elev_i, Zeroes::Pitch));
            names.push("input.elevator".into());
            trim_targets.push("aircraft q̇".into());
        }
        // Laterally: the rudder holds the heading and the aileron the roll (the 5-DOF
        // aircraft's roll is held by its constraint); with a side velocity and no roll
        // given, the 6-DOF aircraft's roll is trimmed for zero side acceleration.
        if let (Some(p), true) = (air.aero_params(), air.lateral()) {
            if air.roll_rate_index().is_some() && p.roll_aileron != 0.0 {
                inputs.push((input("aileron"), Zeroes::Roll));
                names.push("input.aileron".into());
                trim_targets.push("aircraft ṗ".into());
            }
            if p.yaw_rudder != 0.0 {
                inputs.push((input("rudder"), Zeroes::Yaw));
                names.push("input.rudder".into());
                trim_targets.push("aircraft ṙ".into());
            }
        }
        // A flexible airframe is trimmed with its modes at rest under the hanging gear.
        for n in &model.modes {
            names.push(format!("aircraft.mode.{}.eta", n.mode.name));
            trim_targets.push(format!("aircraft.mode.{} η̈", n.mode.name));
        }
        // A pitch trimmer holds its bogie against its stop; a damper's bogie has no spring
        // and hangs where it is put.
        let bogies = bogie_unknowns(&model, false, &mut names, &mut trim_targets);
        let nv = dims.len() * model.legs.len();
        let mut v: Vec<f64> = vec![0.0; nv];
        match airframe_var {
            Some(Var::Pitch) => v.push(pitch),
            Some(Var::Speed) => v.push(x[a + ac::U]),
            Some(Var::Ground) | None => {}
        }
        if roll_trim {
            v.push(0.0);
        }
        v.extend(inputs.iter().map(|&(_, z)| if z == Zeroes::Forward { 0.3 } else { 0.0 }));
        v.extend(model.modes.iter().map(|_| 0.0));
        v.extend(bogies.iter().map(|&o| x[o]));
        let problem = TrimProblem {
            free: names.iter().cloned().enumerate().collect(),
            targets: trim_targets.into_iter().enumerate().map(|(k, name)| Target { name, terms: vec![(k, 1.0)] }).collect(),
            typical: vec![1.0; names.len()],
            tolerance: 1e-7,
            max_iterations: 60,
        };
        fn trim_system<'s>(
            sim: &'s mut Sim,
            base: Vec<f64>,
            dims: usize,
            airframe_var: Option<Var>,
            roll_trim: bool,
            inputs: &[(usize, Zeroes)],
            bogies: &[usize],
        ) -> ApproachTrim<'s> {
            let n = base.len();
            ApproachTrim {
                sim,
                base,
                d: vec![0.0; n],
                dims,
                airframe_var,
                roll_trim,
                inputs: inputs.to_vec(),
                bogies: bogies.to_vec(),
                wheels: vec![],
            }
        }
        // Trim high, lower the aircraft to the release height, and trim again there (ground
        // effect) until the lowering has nothing left to move.
        let mut attempt = |mut x: Vec<f64>, mut v: Vec<f64>| -> Result<(Vec<f64>, Vec<f64>, TrimReport), TrimError> {
            let mut report = TrimReport { converged: true, iterations: 0, residual: 0.0, free_states: vec![] };
            for pass in 0..8 {
                let mut t = trim_system(&mut *sim, x.clone(), dims.len(), airframe_var, roll_trim, &inputs, &bogies);
                report = trim(&mut t, 0.0, &mut v, &problem)?;
                x = t.state(&v);
                let lowest = model.lowest_tyre(&x);
                let dz = -self.initial_clearance.max(TRIM_CLEARANCE) - lowest;
                x[a + ac::Z] += dz;
                if pass > 0 && dz.abs() < 1e-9 {
                    break;
                }
            }
            x = trim_system(&mut *sim, x, dims.len(), airframe_var, roll_trim, &inputs, &bogies).state(&v);
            self.refuse_stalled(sim, &x)?;
            Ok((x, v, report))
        };
        let (x, v, report) = match attempt(x.clone(), v.clone()) {
            Ok(r) => r,
            // Near the stall speed out of ground effect the high trim fails, or Newton from
            // level climbs over the top of the lift curve and settles on its stalled side:
            // trimmed again from the pitch that carries the weight on the rising side, low
            // over the runway (3 m of clearance), where ground effect adds its lift.
            Err(first) => match (airframe_var, lift_guess()) {
                (Some(Var::Pitch), Some(guess)) => {
                    let mut v = v;
                    v[nv] = guess;
                    let mut x = x;
                    self.set_attitude(air, &mut x[a..], guess);
                    let lowest = model.lowest_tyre(&x);
                    x[a + ac::Z] += -(self.initial_clearance.max(TRIM_CLEARANCE) + 3.0) - lowest;
                    attempt(x, v).map_err(|e| self.near_stall(&model, forward_speed, e))?
                }
                _ => return Err(self.near_stall(&model, forward_speed, first)),
            },
        };
        let k0 = nv + airframe_var.map_or(0, Var::count) + roll_trim as usize;
        for (k, &(i, _)) in inputs.iter().enumerate() {
            sim.ws.inputs.set_initial(i, Signal::Constant(v[k0 + k]));
        }
        sim.ws.inputs.reset();
        sim.ws.x_start = x[a + ac::X];
        Ok((x, report))
    }

    fn default_channels(&self, model: &Model) -> Vec<String> {
        let mut v: Vec<String> = [
            "aircraft.x",
            "aircraft.z",
            "aircraft.u",
            "aircraft.w",
            "aircraft.pitch",
            "aircraft.pitch_rate",
            "aircraft.load_factor",
            "aircraft.alpha",
            "aircraft.lift",
            "aircraft.drag",
            "aircraft.thrust",
            "aircraft.height",
            "input.elevator",
            "input.throttle",
            "input.spoiler",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        for m in &model.modes {
            v.push(format!("aircraft.mode.{}.eta", m.mode.name));
        }
        for leg in &model.legs {
            let n = &leg.name;
            for q in ["vertical_load", "drag_load", "oleo.stroke", "oleo.stroke_rate", "oleo.force", "axle.bending_force"] {
                v.push(format!("gear.{n}.{q}"));
            }
            for w in 0..leg.wheels.len() {
                v.push(format!("gear.{n}.wheel[{w}].omega"));
                v.push(format!("gear.{n}.wheel[{w}].tyre.deflection"));
            }
        }
        v
    }

    fn metrics(&self, model: &Model) -> TouchdownMetricSet {
        let legs = DropMetricSet::new(model);
        let braked = model.legs.iter().any(|l| l.wheels.iter().any(|w| w.brake.is_some()));
        TouchdownMetricSet {
            legs,
            idx: Vec::new(),
            air: AirframeSummary::default(),
            peaks: [Peak::new(0.0); 2],
            touched: false,
            started: false,
            x0: 0.0,
            stop: braked.then(|| StopMetrics::new(model)),
            tail_arm: self.tail_arm,
        }
    }

    fn figures(&self, model: &Model, _metrics: &TouchdownMetricSet) -> Vec<Figure> {
        let s = |label: &str, y: &str, scale: f64| SeriesSpec { label: label.to_string(), x: "time".into(), y: y.to_string(), scale };
        let mut panels = vec![
            PanelSpec { y_label: "vertical load (kN)".into(), series: vec![] },
            PanelSpec { y_label: "ground drag (kN)".into(), series: vec![] },
            PanelSpec { y_label: "stroke (m)".into(), series: vec![] },
        ];
        for leg in &model.legs {
            let n = leg.name.as_str();
            panels[0].series.push(s(n, &format!("gear.{n}.vertical_load"), 1e-3));
            panels[1].series.push(s(n, &format!("gear.{n}.drag_load"), 1e-3));
            panels[2].series.push(s(n, &format!("gear.{n}.oleo.stroke"), 1.0));
        }
        let aircraft = vec![
            PanelSpec { y_label: "pitch (deg)".into(), series: vec![s("pitch", "aircraft.pitch", 1.0)] },
            PanelSpec { y_label: "pitch rate (deg/s)".into(), series: vec![s("pitch rate", "aircraft.pitch_rate", 1.0)] },
            PanelSpec { y_label: "CG load factor (g)".into(), series: vec![s("n_z", "aircraft.load_factor", 1.0)] },
        ];
        let mut figures = vec![
            Figure {
                stem: "time_history".into(),
                title: "Touchdown — gear loads and strokes".into(),
                x_label: "time (s)".into(),
                size: (1000, 900),
                panels,
                shade: None,
            },
            Figure {
                stem: "aircraft".into(),
                title: "Touchdown — aircraft pitch and load factor".into(),
                x_label: "time (s)".into(),
                size: (1000, 800),
                panels: aircraft,
                shade: None,
            },
        ];
        if model.brake_input().is_some() {
            figures.extend(super::braking::braking_figures(model, "Roll-out"));
        }
        figures
    }
}

/// What the approach trim solves for besides the gear and the controls.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Var {
    Pitch,
    Speed,
    /// On the ground: height and pitch, for zero vertical and pitch acceleration.
    Ground,
}

/// The approach trim's system: its variables are each axle's offset from its hanging point
/// in body axes (so the gear turns with the aircraft while the trim changes the pitch), the
/// speed or pitch, and the inputs; its "derivatives" are the trim residuals themselves —
/// each axle's acceleration relative to the body point it hangs from, and the aircraft's
/// accelerations the trim drives to zero.
struct ApproachTrim<'a> {
    sim: &'a mut Sim,
    base: Vec<f64>,
    d: Vec<f64>,
    /// Offsets per axle: 2 (x, z) or 3 (x, y, z).
    dims: usize,
    airframe_var: Option<Var>,
    /// Whether the roll attitude is a variable (after the airframe's), for zero side
    /// acceleration.
    roll_trim: bool,
    /// Each trimmed input with the acceleration it zeroes.
    inputs: Vec<(usize, Zeroes)>,
    /// The state offsets of the bogies whose pitch is trimmed, for zero pitch
    /// acceleration of the beam.
    bogies: Vec<usize>,
    /// The spin and slip states of the wheels trimmed to roll freely (last, two
    /// variables each), for zero spin acceleration and slip rate.
    wheels: Vec<(usize, usize)>,
}

/// The acceleration a trimmed control zeroes: the throttle the forward one, the elevator
/// the pitch one, the aileron the roll one and the rudder the yaw one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Zeroes {
    Forward,
    Pitch,
    Roll,
    Yaw,
}

impl Var {
    /// How many trim variables it is.
    fn count(self) -> usize {
        if self == Var::Ground {
            2
        } else {
            1
        }
    }
}

impl ApproachTrim<'_> {
    /// The case's state for trim variables `v`.
    fn state(&mut self, v: &[f64]) -> Vec<f64> {
        let model = self.sim.model.clone();
        let a = model.airframe_offset;
        let mut x = self.base.clone();
        let nv = self.dims * model.legs.len();
        match self.airframe_var {
            Some(Var::Pitch) => model.airframe.set_pitch(&mut x[a..], v[nv]),
            Some(Var::Speed) => x[a + ac::U] = v[nv],
            Some(Var::Ground) => {
                x[a + ac::Z] = v[nv];
                model.airframe.set_pitch(&mut x[a..], v[nv + 1]);
            }
            None => {}
        }
        let mut k0 = nv + self.airframe_var.map_or(0, Var::count);
        if self.roll_trim {
            model.airframe.set_roll(&mut x[a..], v[k0]);
            k0 += 1;
        }
        for (k, &(i, _)) in self.inputs.iter().enumerate() {
            self.sim.ws.inputs.hold(i, v[k0 + k]);
        }
        let k1 = k0 + self.inputs.len();
        for (k, n) in model.modes.iter().enumerate() {
            x[n.offset] = v[k1 + k];
            x[n.offset + 1] = 0.0;
        }
        let k2 = k1 + model.modes.len();
        for (k, &o) in self.bogies.iter().enumerate() {
            x[o] = v[k2 + k];
            x[o + 1] = 0.0;
        }
        let k3 = k2 + self.bogies.len();
        for (k, &(omega, slip)) in self.wheels.iter().enumerate() {
            x[omega] = v[k3 + 2 * k];
            x[slip] = v[k3 + 2 * k + 1];
        }
        let body = model.airframe.motion(&x[a..]);
        for (l, leg) in model.legs.iter().enumerate() {
            let hang = leg.attachment + leg.frame.strut * (leg.structure.length - leg.oleo.hanging_stroke());
            let o = &v[self.dims * l..self.dims * (l + 1)];
            let off = if self.dims == 3 { nalgebra::Vector3::new(o[0], o[1], o[2]) } else { nalgebra::Vector3::new(o[0], 0.0, o[1]) };
            let (r, vel) = body.point(&(hang + off));
            leg.axle.set_motion(&mut x[leg.axle_offset..], &r, &vel);
        }
        x
    }
}

impl crate::integrate::OdeSystem for ApproachTrim<'_> {
    fn dim(&self) -> usize {
        0
    }
    fn set_trimming(&mut self, on: bool) {
        self.sim.set_trimming(on);
    }
    fn rhs(&mut self, t: f64, v: &[f64], out: &mut [f64]) {
        let x = self.state(v);
        let model = self.sim.model.clone();
        let a = model.airframe_offset;
        let mut d = std::mem::take(&mut self.d);
        self.sim.rhs(t, &x, &mut d);
        let body = model.airframe.motion(&x[a..]);
        let qdot = model.airframe.pitch_rate_index().map_or(0.0, |i| d[a + i]);
        let vdot = model.airframe.lateral_velocity_index().map_or(0.0, |i| d[a + i]);
        let mut k = 0;
        for leg in &model.legs {
            let off = leg.axle_offset;
            let (r, _) = leg.axle.motion(&x[off..]);
            let arm = r - body.position;
            let states = leg.axle.states();
            let n = states.len() / 2;
            for j in 0..n {
                let acc = d[off + n + j];
                out[k] = match states[j].name {
                    "x" => acc - d[a + ac::U] - qdot * arm.z,
                    "y" => acc - vdot,
                    _ => acc - d[a + ac::W] + qdot * arm.x,
                };
                k += 1;
            }
        }
        match self.airframe_var {
            Some(Var::Ground) => {
                out[k] = d[a + ac::W];
                out[k + 1] = qdot;
                k += 2;
            }
            Some(_) => {
                out[k] = d[a + ac::W];
                k += 1;
            }
            None => {}
        }
        if self.roll_trim {
            out[k] = vdot;
            k += 1;
        }
        let rate = |i: Option<usize>| i.map_or(0.0, |i| d[a + i]);
        for &(_, z) in &self.inputs {
            out[k] = match z {
                Zeroes::Forward => d[a + ac::U],
                Zeroes::Pitch => qdot,
                Zeroes::Roll => rate(model.airframe.roll_rate_index()),
                Zeroes::Yaw => rate(model.airframe.yaw_rate_index()),
            };
            k += 1;
        }
        for n in &model.modes {
            out[k] = d[n.offset + 1];
            k += 1;
        }
        for &o in &self.bogies {
            out[k] = d[o + 1];
            k += 1;
        }
        for &(omega, slip) in &self.wheels {
            out[k] = d[omega];
            out[k + 1] = d[slip];
            k += 2;
        }
        self.d = d;
    }
}
