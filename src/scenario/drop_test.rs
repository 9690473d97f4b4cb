//! The single-leg drop test (CS/FAR 25.723 energy absorption, 25.473 limit landing loads).
//!
//! The leg carries the drop mass; the assembly is trimmed to a steady descent at the sink
//! rate with the gear hanging at full extension (the strut's gas pre-load held by the
//! extension stop), the wheel a given clearance above the platform, and then released.
//! Three variants fall out of two speeds:
//! - vertical drop: no forward speed, wheel still;
//! - spin-up drop: the mass moves forward at the landing speed onto a still platform with
//!   the wheel not rotating;
//! - pre-spun drop: the mass has no forward speed and the wheel is spun up to a peripheral
//!   speed, onto a still platform (the drop-rig way of producing spin-up loads).
//!
//! The lift factor λ (lift = λ·weight of the dropped assembly) is an input: a constant
//! (CS/FAR 25.473 allows λ = 1) or programmed against time.
//!
//! Metrics, per leg ([`crate::record::DropMetrics`]): peak vertical load and load factor,
//! spin-up and spring-back loads, stroke and tyre margins, absorbed energy and efficiency;
//! study columns are `<leg>_<metric>`.

use serde::{Deserialize, Serialize};

use super::trim::{trim, Target, TrimError, TrimProblem, TrimReport};
use super::{Figure, MetricSet, PanelSpec, Scenario, SeriesSpec};
use crate::model::aircraft::state as ac;
use crate::model::Checks;
use crate::record::{DropMetrics, DropSummary, Recorder};
use crate::system::{Channel, Model, Signal, Sim};
use crate::table::Table1;

/// Drop-test settings in a configuration file's `[scenario]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DropTest {
    /// Sink rate at release (m/s), positive down: 3.05 m/s is the CS/FAR 25.473 limit at
    /// design landing weight, 3.66 m/s the 25.723 reserve-energy drop.
    pub sink_rate: f64,
    /// Forward speed of the mass over the platform (m/s); with a still wheel, a spin-up drop.
    #[serde(default)]
    pub forward_speed: f64,
    /// Peripheral speed of the pre-spun wheel (m/s), ω·R₀ at release.
    #[serde(default)]
    pub wheel_speed: f64,
    /// Gap between the tyre and the platform at release (m); 0 is just touching.
    #[serde(default)]
    pub initial_clearance: f64,
    /// Lift factor λ: lift as a fraction of the dropped weight.
    #[serde(default = "one")]
    pub lift_factor: f64,
    /// Lift factor programmed against time (overrides `lift_factor`).
    #[serde(default)]
    pub lift_schedule: Option<LiftSchedule>,
    /// Simulated time (s).
    #[serde(default = "one")]
    pub duration: f64,
}

fn one() -> f64 {
    1.0
}

/// λ(t) as a table.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LiftSchedule {
    pub time: Vec<f64>,
    pub lift_factor: Vec<f64>,
}

impl DropTest {
    /// The lift-factor signal.
    pub fn lift_signal(&self) -> Signal {
        match &self.lift_schedule {
            Some(s) => Signal::Table { t0: 0.0, table: Table1::new(s.time.clone(), s.lift_factor.clone()).expect("checked") },
            None => Signal::Constant(self.lift_factor),
        }
    }
}

impl crate::model::NumberFields for DropTest {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "sink_rate" => &mut self.sink_rate,
            "forward_speed" => &mut self.forward_speed,
            "wheel_speed" => &mut self.wheel_speed,
            "initial_clearance" => &mut self.initial_clearance,
            "lift_factor" => &mut self.lift_factor,
            "duration" => &mut self.duration,
            _ => return None,
        })
    }
}

/// A fresh [`DropMetrics`] for every leg of the model.
fn leg_metrics(model: &Model) -> Vec<DropMetrics> {
    model.legs.iter().map(|l| DropMetrics::new(&l.name, l.oleo.stroke, l.wheels.iter().map(|w| w.tyre.bottoming()).collect())).collect()
}

/// The drop test's metric set: one [`DropMetrics`] per leg.
pub struct DropMetricSet {
    legs: Vec<DropMetrics>,
}

impl DropMetricSet {
    /// One [`DropMetrics`] per leg of the model.
    pub fn new(model: &Model) -> Self {
        Self { legs: leg_metrics(model) }
    }

    /// The legs' names.
    pub fn leg_names(&self) -> impl Iterator<Item = &str> {
        self.legs.iter().map(|l| l.leg())
    }

    /// Each leg's summary.
    pub fn summaries(&self) -> Vec<DropSummary> {
        self.legs.iter().map(|l| l.summary()).collect()
    }
}

impl Recorder for DropMetricSet {
    fn begin(&mut self, c: &[Channel]) {
        for l in &mut self.legs {
            l.begin(c);
        }
    }
    fn record(&mut self, t: f64, row: &[f64]) {
        for l in &mut self.legs {
            l.record(t, row);
        }
    }
    fn needs_between(&self, t0: f64, start: &[f64], t1: f64, end: &[f64]) -> bool {
        self.legs.iter().any(|l| l.needs_between(t0, start, t1, end))
    }
}

impl MetricSet for DropMetricSet {
    fn required_channels(&self) -> Vec<String> {
        let mut v = Vec::new();
        for l in &self.legs {
            for c in l.required_channels() {
                if !v.contains(&c) {
                    v.push(c);
                }
            }
        }
        v
    }
    fn catalogue(&self) -> Vec<(String, &'static str)> {
        let mut v = Vec::new();
        for l in &self.legs {
            for (suffix, unit, _) in DropSummary::default().fields() {
                v.push((format!("{}_{suffix}", l.leg()), unit));
            }
        }
        v
    }
    fn values(&self) -> Vec<f64> {
        self.legs.iter().flat_map(|l| l.summary().fields().map(|f| f.2)).collect()
    }
    fn summary_lines(&self) -> Vec<String> {
        let mut out = Vec::new();
        for s in self.summaries() {
            out.push(format!("gear.{}:", s.leg));
            out.push(format!(
                "  peak vertical load   {:10.1} kN at {:.3} s (load factor {:.2} g)",
                s.peak_vertical_load * 1e-3,
                s.time_of_peak_vertical_load,
                s.peak_load_factor
            ));
            out.push(format!("  spin-up (aft) load   {:10.1} kN at {:.3} s", s.spin_up_load * 1e-3, s.time_of_spin_up_load));
            out.push(format!("  spring-back (fwd)    {:10.1} kN at {:.3} s", s.spring_back_load * 1e-3, s.time_of_spring_back_load));
            out.push(format!("  max stroke           {:10.4} m  (margin to stop {:.4} m)", s.max_stroke, s.stroke_margin));
            out.push(format!("  max tyre deflection  {:10.4} m  (margin to rim {:.4} m)", s.max_tyre_deflection, s.tyre_bottoming_margin));
            out.push(format!(
                "  strut efficiency     {:10.1} %  ({:.1} kJ absorbed in compression)",
                s.strut_efficiency * 100.0,
                s.strut_energy * 1e-3
            ));
            out.push(format!("  gear efficiency      {:10.1} %", s.gear_efficiency * 100.0));
        }
        out
    }
    fn summary_json(&self) -> serde_json::Value {
        serde_json::json!({ "legs": self.summaries() })
    }
    fn travel(&self) -> f64 {
        self.summaries().iter().map(|s| s.max_stroke.max(0.0) + s.max_tyre_deflection).fold(0.0, f64::max)
    }
}

impl Scenario for DropTest {
    type Metrics = DropMetricSet;

    fn check(&self, legs: usize, c: &mut Checks) {
        c.in_range("sink_rate", self.sink_rate, 0.0, 10.0);
        c.in_range("forward_speed", self.forward_speed, 0.0, 150.0);
        c.in_range("wheel_speed", self.wheel_speed, 0.0, 150.0);
        c.in_range("initial_clearance", self.initial_clearance, 0.0, 5.0);
        c.in_range("lift_factor", self.lift_factor, 0.0, 2.0);
        c.rule(self.duration > 0.0 && self.duration <= 600.0, "duration", self.duration, "must lie in (0, 600] s");
        if let Some(s) = &self.lift_schedule {
            c.table("lift_schedule", "time", &s.time, "lift_factor", &s.lift_factor);
        }
        c.rule(legs == 1, "kind", format!("\"drop_test\" with {legs} legs"), "the drop test (a single-leg mass) takes exactly one leg");
    }

    fn duration(&self) -> f64 {
        self.duration
    }

    fn ground_speed(&self) -> f64 {
        self.forward_speed.max(self.wheel_speed)
    }

    fn initial_state(&self, sim: &mut Sim) -> Result<(Vec<f64>, TrimReport), TrimError> {
        let model = sim.model.clone();
        let lift = model.lift_input();
        sim.ws.inputs.set_initial(lift, self.lift_signal());
        sim.ws.inputs.reset();
        let mut x = model.rest_state();
        let a = model.airframe_offset;
        // Trim high above the platform, where no tyre touches; shift down afterwards.
        let z_high = -10.0;
        x[a + ac::Z] = z_high;
        x[a + ac::U] = self.forward_speed;
        x[a + ac::W] = self.sink_rate;
        let body = model.airframe.motion(&x[a..]);
        let mut free = Vec::new();
        let mut targets = Vec::new();
        for leg in &model.legs {
            let (ra, va) = body.point(&leg.attachment);
            let r = ra + body.direction(&leg.frame.strut) * leg.structure.length;
            let off = leg.axle_offset;
            leg.axle.set_motion(&mut x[off..], &r, &va);
            for w in &leg.wheels {
                x[w.omega] = self.wheel_speed / w.tyre.radius;
            }
            let n = leg.axle.states().len() / 2;
            for (k, d) in leg.axle.states()[..n].iter().enumerate() {
                free.push((off + k, format!("gear.{}.axle.{}", leg.name, d.name)));
            }
            // The axle accelerates with the airframe: the relative acceleration vanishes. The
            // mass moves fore–aft (u) and vertically (w) only; laterally it does not accelerate.
            for k in 0..n {
                let name = leg.axle.states()[n + k].name;
                let mut terms = vec![(off + n + k, 1.0)];
                match name {
                    "u" => terms.push((a + ac::U, -1.0)),
                    "w" => terms.push((a + ac::W, -1.0)),
                    _ => {}
                }
                targets.push(Target { name: format!("gear.{}.axle relative {name}̇", leg.name), terms });
            }
        }
        for (o, name, target) in super::trim::bogie_unknowns(&model, false) {
            free.push((o, name));
            targets.push(Target { name: target, terms: vec![(o + 1, 1.0)] });
        }
        let problem = TrimProblem { free, targets, typical: vec![], tolerance: 1e-8, max_iterations: 50 };
        let mut report = trim(sim, 0.0, &mut x, &problem)?;
        // Place the lowest tyre at the clearance above the platform (z = 0, down positive).
        let lowest = model.lowest_tyre(&x);
        let dz = -self.initial_clearance - lowest;
        x[a + ac::Z] += dz;
        for leg in &model.legs {
            x[leg.axle_offset + leg.axle.z_index()] += dz;
        }
        sim.ws.x_start = x[a + ac::X];
        for (name, v) in report.free_states.iter_mut() {
            if name.ends_with(".z") {
                *v += dz;
            }
        }
        Ok((x, report))
    }

    fn default_channels(&self, model: &Model) -> Vec<String> {
        let mut v: Vec<String> =
            ["aircraft.z", "aircraft.w", "aircraft.u", "aircraft.load_factor", "input.lift_factor"].iter().map(|s| s.to_string()).collect();
        for leg in &model.legs {
            let n = &leg.name;
            for q in [
                "vertical_load",
                "drag_load",
                "oleo.stroke",
                "oleo.stroke_rate",
                "oleo.force",
                "oleo.gas_force",
                "oleo.orifice_force",
                "oleo.friction_force",
                "oleo.gas_pressure",
                "axle.fore_aft_deflection",
                "axle.bending_force",
            ] {
                v.push(format!("gear.{n}.{q}"));
            }
            for w in 0..leg.wheels.len() {
                v.push(format!("gear.{n}.wheel[{w}].omega"));
                for q in ["tyre.deflection", "tyre.vertical_force", "tyre.drag", "tyre.slip"] {
                    v.push(format!("gear.{n}.wheel[{w}].{q}"));
                }
            }
        }
        v
    }

    fn metrics(&self, model: &Model) -> DropMetricSet {
        DropMetricSet::new(model)
    }

    fn figures(&self, model: &Model, metrics: &DropMetricSet) -> Vec<Figure> {
        let many = model.legs.len() > 1;
        let label = |leg: &str, what: &str| if many { format!("{leg} {what}").trim().to_string() } else { what.to_string() };
        let series = |leg: &str, what: &str, x: &str, y: &str, scale: f64| SeriesSpec {
            label: label(leg, what),
            x: x.to_string(),
            y: format!("gear.{leg}.{y}"),
            scale,
        };
        let mut panels = vec![
            PanelSpec { y_label: "vertical load (kN)".into(), series: vec![] },
            PanelSpec { y_label: "fore-aft load (kN)".into(), series: vec![] },
            PanelSpec { y_label: "stroke (m)".into(), series: vec![] },
            PanelSpec { y_label: "wheel speed (rad/s)".into(), series: vec![] },
            PanelSpec { y_label: "axle fore-aft (mm)".into(), series: vec![] },
        ];
        let mut ls = PanelSpec { y_label: "load (kN)".into(), series: vec![] };
        for leg in &model.legs {
            let n = leg.name.as_str();
            panels[0].series.push(series(n, "", "time", "vertical_load", 1e-3));
            panels[1].series.push(series(n, "ground drag", "time", "drag_load", 1e-3));
            panels[1].series.push(series(n, "leg (aft +)", "time", "axle.bending_force", -1e-3));
            panels[2].series.push(series(n, "", "time", "oleo.stroke", 1.0));
            panels[3].series.push(series(n, "", "time", "wheel[0].omega", 1.0));
            panels[4].series.push(series(n, "", "time", "axle.fore_aft_deflection", 1e3));
            let stroke = format!("gear.{n}.oleo.stroke");
            ls.series.push(series(n, "vertical ground load", &stroke, "vertical_load", 1e-3));
            ls.series.push(series(n, "strut force", &stroke, "oleo.force", 1e-3));
        }
        let names: Vec<&str> = model.legs.iter().map(|l| l.name.as_str()).collect();
        let title = match metrics.summaries().as_slice() {
            [s] => format!(
                "Load–stroke — absorbed {:.1} kJ, strut efficiency {:.1} %, gear efficiency {:.1} %",
                s.strut_energy * 1e-3,
                s.strut_efficiency * 100.0,
                s.gear_efficiency * 100.0
            ),
            _ => "Load–stroke".to_string(),
        };
        vec![
            Figure {
                stem: "time_history".into(),
                title: format!("Drop test — gear.{}", names.join(", gear.")),
                x_label: "time (s)".into(),
                size: (1000, 1200),
                panels,
                shade: None,
            },
            Figure {
                stem: "load_stroke".into(),
                title,
                x_label: "oleo closure (m)".into(),
                size: (1000, 700),
                panels: vec![ls],
                shade: None,
            },
        ]
    }
}
