//! Braking rigs: a leg on a carriage braked to rest (single-leg braking), and the
//! dynamometer — a wheel, brake and tyre on a flywheel road whose inertia stands for the
//! aircraft mass the wheel stops.
//!
//! Both are the single-leg mass ([`crate::model::aircraft`]) rolling on its leg. The
//! carriage's mass is the mass the brakes stop: for a dynamometer, the flywheel's
//! equivalent mass I_f/R_f² (its kinetic energy at road speed V is ½·(I_f/R_f²)·V²). The
//! tyre is pressed on the road by the carriage's weight, or by `vertical_load` — a
//! dynamometer's loading ram — through the lift factor: λ = 1 − F_z/W of the whole
//! carriage (a negative λ presses down).
//!
//! The case starts rolling freely at `speed`, trimmed statically on the leg (strut,
//! tyre, wheel speed and slip steady), and is braked by the `brake_command` input:
//! `brake_pressure` from `brake_at` seconds on, or as `[[events]]` program it. It ends at
//! `stop_speed` (located in time) or at `duration`. Metrics: the stop
//! ([`crate::record::StopMetrics`]: distance, time, mean deceleration) and every braked
//! leg's brake figures, with the drop metrics of each leg (peak drag load among them).

use serde::{Deserialize, Serialize};

use super::drop_test::DropMetricSet;
use super::trim::{trim, Target, TrimError, TrimProblem, TrimReport};
use super::with_legs::{OwnFigures, WithLegs};
use super::{Figure, PanelSpec, Scenario, SeriesSpec};
use crate::model::aircraft::state as ac;
use crate::model::Checks;
use crate::record::StopMetrics;
use crate::system::{Action, Event, Model, Signal, Sim, Trigger};

/// Braking-rig settings in a configuration's `[scenario]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Braking {
    /// Road (or carriage) speed at the start (m/s).
    pub speed: f64,
    /// The metered brake pressure applied (Pa), from `brake_at` on; 0 leaves the command to
    /// `[[events]]`.
    #[serde(default)]
    pub brake_pressure: f64,
    /// When the brake pressure is applied (s).
    #[serde(default)]
    pub brake_at: f64,
    /// The tyre's vertical load (N) for a dynamometer's loading ram; by default the
    /// carriage's weight.
    #[serde(default)]
    pub vertical_load: Option<f64>,
    /// The speed at which the stop ends (m/s); by default 0.01 m/s, at rest.
    #[serde(default = "stop_speed")]
    pub stop_speed: f64,
    /// Longest simulated time (s).
    #[serde(default = "duration")]
    pub duration: f64,
}

fn stop_speed() -> f64 {
    0.01
}
fn duration() -> f64 {
    120.0
}

impl crate::model::NumberFields for Braking {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "speed" => &mut self.speed,
            "brake_pressure" => &mut self.brake_pressure,
            "brake_at" => &mut self.brake_at,
            "vertical_load" => self.vertical_load.as_mut()?,
            "stop_speed" => &mut self.stop_speed,
            "duration" => &mut self.duration,
            _ => return None,
        })
    }
}

/// The braking rig's metrics: the stop and the brakes, with every leg's drop metrics.
pub type BrakingMetricSet = WithLegs<StopMetrics>;

impl OwnFigures for StopMetrics {
    fn required_channels(&self) -> Vec<String> {
        StopMetrics::required_channels(self)
    }
    fn fields(&self) -> Vec<(String, &'static str, f64)> {
        StopMetrics::fields(self)
    }
    fn summary_lines(&self, legs: &DropMetricSet) -> Vec<String> {
        let mut out = StopMetrics::summary_lines(self);
        for s in legs.summaries() {
            out.push(format!(
                "gear.{}: peak drag load {:.1} kN, peak vertical load {:.1} kN",
                s.leg,
                s.spin_up_load * 1e-3,
                s.peak_vertical_load * 1e-3
            ));
        }
        out
    }
    fn summary_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let brakes: Vec<_> = self.brakes.iter().map(|b| b.summary()).collect();
        let mut m = serde_json::Map::new();
        m.insert("stop".into(), serde_json::to_value(self.summary()).unwrap_or_default());
        m.insert("brakes".into(), serde_json::to_value(brakes).unwrap_or_default());
        m
    }
}

impl Scenario for Braking {
    type Metrics = BrakingMetricSet;

    fn check(&self, legs: usize, c: &mut Checks) {
        c.rule(self.speed > 0.0 && self.speed <= 150.0, "speed", self.speed, "must lie in (0, 150] m/s");
        c.in_range("brake_pressure", self.brake_pressure, 0.0, 100e6);
        c.in_range("brake_at", self.brake_at, 0.0, self.duration);
        if let Some(f) = self.vertical_load {
            c.positive("vertical_load", f);
        }
        c.rule(self.stop_speed > 0.0 && self.stop_speed < self.speed, "stop_speed", self.stop_speed, "must lie in (0, speed)");
        c.rule(self.duration > 0.0 && self.duration <= 600.0, "duration", self.duration, "must lie in (0, 600] s");
        c.rule(legs == 1, "kind", format!("\"braking\" with {legs} legs"), "the braking rig carries exactly one leg");
    }

    fn duration(&self) -> f64 {
        self.duration
    }

    fn ground_speed(&self) -> f64 {
        self.speed
    }

    fn initial_state(&self, sim: &mut Sim) -> Result<(Vec<f64>, TrimReport), TrimError> {
        let model = sim.model.clone();
        let a = model.airframe_offset;
        let brake = model.input_index("brake_command");
        if let Some(b) = brake {
            sim.ws.inputs.set_initial(b, Signal::Constant(0.0));
        }
        sim.ws.stop = Some(Trigger::SpeedBelow(self.stop_speed));
        let (x, report) = rolling_trim(sim, self.speed, self.vertical_load)?;
        if let Some(b) = brake {
            if self.brake_pressure > 0.0 && self.brake_at <= 0.0 {
                sim.ws.inputs.set_initial(b, Signal::Constant(self.brake_pressure));
                sim.ws.inputs.reset();
            } else if self.brake_pressure > 0.0 {
                // A step at brake_at: an event of the schedule, so the step is located in
                // time like any other (once, however often the case is trimmed).
                let ev =
                    Event { trigger: Trigger::Time(self.brake_at), input: b, action: Action::Set(self.brake_pressure), fired_at: None };
                let events = &mut sim.ws.inputs.events;
                if !events.iter().any(|e| {
                    e.input == b
                        && matches!(e.trigger, Trigger::Time(t) if t == self.brake_at)
                        && matches!(e.action, Action::Set(p) if p == self.brake_pressure)
                }) {
                    events.push(ev);
                }
            }
        }
        sim.ws.x_start = x[a + ac::X];
        Ok((x, report))
    }

    fn default_channels(&self, model: &Model) -> Vec<String> {
        let mut v: Vec<String> = ["aircraft.x", "aircraft.u", "input.brake_command"].map(String::from).to_vec();
        for leg in &model.legs {
            let n = &leg.name;
            for q in ["vertical_load", "drag_load", "oleo.stroke", "axle.bending_force"] {
                v.push(format!("gear.{n}.{q}"));
            }
            for (w, node) in leg.wheels.iter().enumerate() {
                for q in ["omega", "tyre.slip", "tyre.friction", "tyre.peak_friction", "tyre.rolling_radius", "tyre.vertical_force"] {
                    v.push(format!("gear.{n}.wheel[{w}].{q}"));
                }
                if node.brake.is_some() {
                    for q in [
                        "brake.pressure",
                        "brake.torque",
                        "brake.capacity",
                        "brake.friction",
                        "brake.surface_temperature",
                        "brake.heat_sink_temperature",
                    ] {
                        v.push(format!("gear.{n}.wheel[{w}].{q}"));
                    }
                    if let Some(b) = &node.brake {
                        if b.valve.is_some() {
                            v.push(format!("gear.{n}.wheel[{w}].brake.valve.pressure"));
                        }
                    }
                }
            }
        }
        v.retain(|c| model.channel_index(c).is_some());
        v
    }

    fn metrics(&self, model: &Model) -> BrakingMetricSet {
        WithLegs::new(StopMetrics::new(model), model)
    }

    fn figures(&self, model: &Model, _metrics: &BrakingMetricSet) -> Vec<Figure> {
        braking_figures(model, "Braking")
    }
}

/// A rig's carriage rolling freely at `speed` on its one leg, the tyre pressed by the
/// carriage's weight or by `vertical_load` (N) through the lift factor, trimmed statically
/// (strut, tyre, bogie, wheel speeds and slips steady; at speed 0 the wheels stand still);
/// the inputs as set, reset.
pub(crate) fn rolling_trim(sim: &mut Sim, speed: f64, vertical_load: Option<f64>) -> Result<(Vec<f64>, TrimReport), TrimError> {
    let model = sim.model.clone();
    let a = model.airframe_offset;
    // The carriage's weight presses the tyre, or the ram's load does (λ = 1 − F_z/W).
    let lambda = vertical_load.map_or(0.0, |f| 1.0 - f / model.drop_weight());
    sim.ws.inputs.set_initial(model.lift_input(), Signal::Constant(lambda));
    sim.ws.inputs.reset();
    let mut x = model.rest_state();
    x[a + ac::U] = speed;
    // Start from the strut a quarter closed on the tyre 2 cm deflected.
    let leg = &model.legs[0];
    let axle = |x: &[f64]| {
        let body = model.airframe.motion(&x[a..]);
        let (ra, va) = body.point(&leg.attachment);
        (ra + body.direction(&leg.frame.strut) * (leg.structure.length - 0.25 * leg.oleo.stroke), va)
    };
    let r0 = leg.wheels.iter().map(|w| w.tyre.radius).fold(0.0, f64::max);
    x[a + ac::Z] = 0.02 - r0 - axle(&x).0.z;
    let mut free = Vec::new();
    let mut targets = Vec::new();
    for leg in &model.legs {
        let (r, va) = axle(&x);
        let off = leg.axle_offset;
        leg.axle.set_motion(&mut x[off..], &r, &va);
        let n = leg.axle.states().len() / 2;
        for (k, d) in leg.axle.states()[..n].iter().enumerate() {
            free.push((off + k, format!("gear.{}.axle.{}", leg.name, d.name)));
            let name = leg.axle.states()[n + k].name;
            let mut terms = vec![(off + n + k, 1.0)];
            if name == "u" {
                terms.push((a + ac::U, -1.0));
            }
            targets.push(Target { name: format!("gear.{}.axle relative {name}̇", leg.name), terms });
        }
    }
    // At rest (a shaker rig) the wheels do not roll, and their slips have no dynamics.
    for (o, name, target, start) in super::trim::wheel_unknowns(&model, speed).into_iter().flatten() {
        x[o] = start;
        free.push((o, name));
        targets.push(Target { name: target, terms: vec![(o, 1.0)] });
    }
    for (o, name, target) in super::trim::bogie_unknowns(&model, true) {
        // From level: both axles on the ground.
        x[o] = 0.0;
        free.push((o, name));
        targets.push(Target { name: target, terms: vec![(o + 1, 1.0)] });
    }
    free.push((a + ac::Z, "aircraft.z".into()));
    targets.push(Target { name: "aircraft ẇ".into(), terms: vec![(a + ac::W, 1.0)] });
    let problem = TrimProblem { free, targets, typical: vec![], tolerance: 1e-7, max_iterations: 80 };
    let report = trim(sim, 0.0, &mut x, &problem)?;
    Ok((x, report))
}

/// The plots of a stop: wheel against ground speed, slip, brake pressure, torque and
/// friction, temperatures, distance — for every braked wheel.
pub fn braking_figures(model: &Model, title: &str) -> Vec<Figure> {
    let s = |label: String, y: String, scale: f64| SeriesSpec { label, x: "time".into(), y, scale };
    let mut speed = PanelSpec { y_label: "speed (m/s)".into(), series: vec![s("ground".into(), "aircraft.u".into(), 1.0)] };
    let mut slip = PanelSpec { y_label: "slip (-)".into(), series: vec![] };
    let mut pressure =
        PanelSpec { y_label: "brake pressure (MPa)".into(), series: vec![s("command".into(), "input.brake_command".into(), 1e-6)] };
    let mut torque = PanelSpec { y_label: "brake torque (kN·m)".into(), series: vec![] };
    let mut mu = PanelSpec { y_label: "friction (-)".into(), series: vec![] };
    let mut temp = PanelSpec { y_label: "temperature (°C)".into(), series: vec![] };
    let distance = PanelSpec { y_label: "distance (m)".into(), series: vec![s("distance".into(), "aircraft.x".into(), 1.0)] };
    for leg in &model.legs {
        for (w, node) in leg.wheels.iter().enumerate() {
            let Some(b) = &node.brake else { continue };
            let p = format!("gear.{}.wheel[{w}].", leg.name);
            let l = format!("{} {w}", leg.name);
            speed.series.push(s(format!("{l} ω·R_e"), format!("{p}tyre.peripheral_speed"), 1.0));
            slip.series.push(s(l.clone(), format!("{p}tyre.slip"), 1.0));
            if b.valve.is_some() {
                pressure.series.push(s(format!("{l} valve"), format!("{p}brake.valve.pressure"), 1e-6));
            }
            pressure.series.push(s(format!("{l} brake"), format!("{p}brake.pressure"), 1e-6));
            torque.series.push(s(l.clone(), format!("{p}brake.torque"), 1e-3));
            mu.series.push(s(format!("{l} tyre"), format!("{p}tyre.friction"), 1.0));
            mu.series.push(s(format!("{l} available"), format!("{p}tyre.peak_friction"), 1.0));
            mu.series.push(s(format!("{l} brake stack"), format!("{p}brake.friction"), 1.0));
            temp.series.push(s(format!("{l} surface"), format!("{p}brake.surface_temperature"), 1.0));
            temp.series.push(s(format!("{l} heat sink"), format!("{p}brake.heat_sink_temperature"), 1.0));
        }
    }
    // The runway's patches of another surface or friction, shaded while the aircraft is on
    // them.
    let rw = &model.runway;
    let ranges: Vec<(f64, f64)> = rw
        .friction_patches
        .iter()
        .filter(|p| p.surface.is_some_and(|s| s != rw.surface) || p.friction_scale != rw.friction_scale)
        .map(|p| (p.start, p.start + p.length))
        .collect();
    let shade = (!ranges.is_empty()).then(|| {
        let kinds: Vec<String> = rw
            .friction_patches
            .iter()
            .map(|p| match p.surface {
                Some(s) if s != rw.surface => format!("{s:?}").to_lowercase(),
                _ => format!("friction × {}", p.friction_scale),
            })
            .collect();
        super::ShadeSpec { channel: "aircraft.x".into(), ranges, label: format!("on the {} patch", kinds.join(", ")) }
    });
    vec![Figure {
        stem: "braking".into(),
        title: format!("{title} — wheel and ground speed, slip, pressure, torque, friction, temperature, distance"),
        x_label: "time (s)".into(),
        size: (1000, 1600),
        panels: vec![speed, slip, pressure, torque, mu, temp, distance],
        shade,
    }]
}
