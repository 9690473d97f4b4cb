//! The axle shaker rig: a leg standing on a platform under its mass, shaken vertically —
//! the platform under its tyres moved (`excitation = "ground"`, amplitude in m) or a force
//! applied to its axle (`excitation = "axle_force"`, amplitude in N) — at one frequency, or
//! swept linearly from `frequency` to `to_frequency`: the frequency response of a gear,
//! as a rig measures it.
//!
//! The rig is the single-leg mass at rest on its leg, trimmed statically, the tyre pressed
//! by the mass's weight or by `vertical_load` (N, a loading ram) through the lift factor.
//! After `settle` seconds at rest the excitation starts on the leg's shaker input
//! ([`crate::model::shaker`]) as an event of the schedule; a sine runs to the end, a sweep
//! over the rest of the run.
//!
//! Metrics ([`crate::record::HarmonicFit`]): for a sine, the steady amplitude and phase
//! against the excitation — fitted over the last `fit_cycles` cycles — of the leg's
//! vertical load, its stroke and the mass's load factor; for a sweep, each one's largest
//! excursion and the frequency it came at. The leg's drop metrics come too.
//! `gearsim linearise CONFIG` about the trimmed rig gives the same response from the
//! state-space model ([`super::linearise::frequency_response`]), which a test holds the
//! simulated one to at small amplitude.

use serde::{Deserialize, Serialize};

use super::braking::rolling_trim;
use super::drop_test::DropMetricSet;
use super::trim::{TrimError, TrimReport};
use super::with_legs::{OwnFigures, WithLegs};
use super::{Figure, PanelSpec, Scenario, SeriesSpec};
use crate::model::Checks;
use crate::record::{Excitation, HarmonicFit, Recorder};
use crate::system::{Action, Channel, Event, Model, Sim, Trigger};

/// What the shaker drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Drive {
    /// The platform under the tyres (amplitude in m).
    #[default]
    Ground,
    /// A vertical force on the axle (amplitude in N).
    AxleForce,
}

/// Shaker-rig settings in a configuration's `[scenario]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShakerRig {
    #[serde(default)]
    pub excitation: Drive,
    /// Amplitude of the platform's motion (m) or of the force (N).
    pub amplitude: f64,
    /// Frequency (Hz), or the sweep's start.
    pub frequency: f64,
    /// The sweep's end frequency (Hz): swept linearly over the run after `settle`.
    #[serde(default)]
    pub to_frequency: Option<f64>,
    /// The tyre's vertical load (N); by default the mass's weight.
    #[serde(default)]
    pub vertical_load: Option<f64>,
    /// Time at rest before the excitation starts (s).
    #[serde(default = "settle")]
    pub settle: f64,
    /// Cycles at the end of a sine over which the response is fitted.
    #[serde(default = "fit_cycles")]
    pub fit_cycles: f64,
    /// Simulated time (s).
    pub duration: f64,
}

fn settle() -> f64 {
    0.2
}
fn fit_cycles() -> f64 {
    5.0
}

impl crate::model::NumberFields for ShakerRig {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "amplitude" => &mut self.amplitude,
            "frequency" => &mut self.frequency,
            "to_frequency" => self.to_frequency.as_mut()?,
            "vertical_load" => self.vertical_load.as_mut()?,
            "settle" => &mut self.settle,
            "fit_cycles" => &mut self.fit_cycles,
            "duration" => &mut self.duration,
            _ => return None,
        })
    }
}

impl ShakerRig {
    /// The excitation as its recorder sees it.
    pub fn excitation(&self) -> Excitation {
        let sweep = if self.to_frequency.is_some() { self.duration - self.settle } else { 0.0 };
        let fit_from = (self.duration - self.fit_cycles / self.frequency).max(self.settle);
        Excitation { start: self.settle, f0: self.frequency, f1: self.to_frequency.unwrap_or(self.frequency), sweep, fit_from }
    }

    /// The input the shaker drives, for the rig's one leg.
    fn input(&self, model: &Model) -> usize {
        model.legs[0].shaker[if self.excitation == Drive::Ground { 0 } else { 2 }]
    }
}

/// The responses the rig reports: per leg its vertical load and stroke, and the mass's
/// load factor, with their metric stems and units.
fn responses(model: &Model) -> Vec<(String, String, &'static str)> {
    let mut v = Vec::new();
    for leg in &model.legs {
        v.push((format!("gear.{}.vertical_load", leg.name), format!("{}_vertical_load", leg.name), "N"));
        v.push((format!("gear.{}.oleo.stroke", leg.name), format!("{}_stroke", leg.name), "m"));
    }
    v.push(("aircraft.load_factor".into(), "load_factor".into(), "g"));
    v
}

/// The rig's own figures: the frequency response of its responses.
pub struct ShakerMetrics {
    fit: HarmonicFit,
    stems: Vec<(String, &'static str)>,
}

impl Recorder for ShakerMetrics {
    fn begin(&mut self, c: &[Channel]) {
        self.fit.begin(c);
    }
    #[inline]
    fn record(&mut self, t: f64, row: &[f64]) {
        self.fit.record(t, row);
    }
}

impl OwnFigures for ShakerMetrics {
    fn required_channels(&self) -> Vec<String> {
        self.fit.channels().to_vec()
    }
    fn fields(&self) -> Vec<(String, &'static str, f64)> {
        let mut v = Vec::new();
        for (k, (stem, unit)) in self.stems.iter().enumerate() {
            let r = self.fit.response(k);
            v.push((format!("{stem}_amplitude"), *unit, r.amplitude));
            v.push((format!("{stem}_phase"), "deg", r.phase));
            v.push((format!("{stem}_sweep_peak"), *unit, r.peak));
            v.push((format!("{stem}_sweep_peak_frequency"), "Hz", r.peak_frequency));
        }
        v
    }
    fn summary_lines(&self, _legs: &DropMetricSet) -> Vec<String> {
        self.stems
            .iter()
            .enumerate()
            .map(|(k, (stem, unit))| {
                let r = self.fit.response(k);
                if self.fit.is_sweep() {
                    format!("{stem}: largest excursion {:.5e} {unit} at {:.3} Hz", r.peak, r.peak_frequency)
                } else {
                    format!("{stem}: amplitude {:.5e} {unit}, phase {:.2}°", r.amplitude, r.phase)
                }
            })
            .collect()
    }
    fn summary_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut m = serde_json::Map::new();
        for (name, _, value) in self.fields() {
            m.insert(name, serde_json::json!(value));
        }
        m
    }
    /// The weight's work over the gear's static closure (stroke and tyre deflection): a
    /// rig at rest has no kinetic energy to judge the balance by.
    fn energy_scale(&self, model: &Model, x0: &[f64]) -> Option<f64> {
        let n = model.legs.len();
        let (mut deflection, mut stroke) = (vec![0.0; n], vec![0.0; n]);
        model.leg_contacts(x0, &mut deflection, &mut stroke);
        Some(model.drop_weight() * deflection.iter().zip(&stroke).map(|(d, s)| d.max(0.0) + s.max(0.0)).sum::<f64>())
    }
}

/// The shaker rig's metrics: its frequency response and the leg's drop metrics.
pub type ShakerMetricSet = WithLegs<ShakerMetrics>;

impl Scenario for ShakerRig {
    type Metrics = ShakerMetricSet;

    fn check(&self, legs: usize, c: &mut Checks) {
        c.rule(
            self.amplitude.is_finite() && self.amplitude != 0.0,
            "amplitude",
            self.amplitude,
            "must be a finite number other than 0 (m for the ground, N for a force)",
        );
        c.rule(self.frequency > 0.0 && self.frequency <= 500.0, "frequency", self.frequency, "must lie in (0, 500] Hz");
        if let Some(f) = self.to_frequency {
            c.rule(f > 0.0 && f <= 500.0 && f != self.frequency, "to_frequency", f, "must lie in (0, 500] Hz and differ from `frequency`");
        }
        if let Some(f) = self.vertical_load {
            c.positive("vertical_load", f);
        }
        c.rule(self.duration > 0.0 && self.duration <= 600.0, "duration", self.duration, "must lie in (0, 600] s");
        c.rule(self.settle >= 0.0 && self.settle < self.duration, "settle", self.settle, "must lie in [0, duration)");
        c.rule(self.fit_cycles >= 1.0, "fit_cycles", self.fit_cycles, "must be at least 1");
        if self.to_frequency.is_none() && self.fit_cycles.is_finite() && self.frequency > 0.0 {
            c.rule(
                self.settle + self.fit_cycles / self.frequency <= self.duration,
                "duration",
                self.duration,
                "must leave `fit_cycles` whole cycles of the sine after `settle`",
            );
        }
        c.rule(legs == 1, "kind", format!("\"shaker\" with {legs} legs"), "the shaker rig carries exactly one leg");
    }

    fn duration(&self) -> f64 {
        self.duration
    }

    fn ground_speed(&self) -> f64 {
        0.0
    }

    fn initial_state(&self, sim: &mut Sim) -> Result<(Vec<f64>, TrimReport), TrimError> {
        let (x, report) = rolling_trim(sim, 0.0, self.vertical_load)?;
        let model = sim.model.clone();
        let input = self.input(&model);
        let ex = self.excitation();
        let action = Action::Sine { amplitude: self.amplitude, frequency: ex.f0, to_frequency: ex.f1, sweep_time: ex.sweep };
        // An event of the schedule (once, however often the case is trimmed).
        let events = &mut sim.ws.inputs.events;
        if !events.iter().any(|e| e.input == input && matches!(e.action, Action::Sine { .. })) {
            events.push(Event { trigger: Trigger::Time(self.settle), input, action, fired_at: None });
        }
        sim.ws.x_start = x[model.airframe_offset + crate::model::aircraft::state::X];
        Ok((x, report))
    }

    fn default_channels(&self, model: &Model) -> Vec<String> {
        let leg = &model.legs[0];
        let mut v =
            vec![format!("input.{}", model.inputs().names()[self.input(model)]), "aircraft.z".into(), "aircraft.load_factor".into()];
        for q in ["vertical_load", "oleo.stroke", "oleo.force", "oleo.friction_force"] {
            v.push(format!("gear.{}.{q}", leg.name));
        }
        for w in 0..leg.wheels.len() {
            v.push(format!("gear.{}.wheel[{w}].tyre.deflection", leg.name));
        }
        v
    }

    fn metrics(&self, model: &Model) -> ShakerMetricSet {
        let r = responses(model);
        let fit = HarmonicFit::new(self.excitation(), r.iter().map(|x| x.0.clone()).collect());
        let stems = r.into_iter().map(|x| (x.1, x.2)).collect();
        WithLegs::new(ShakerMetrics { fit, stems }, model)
    }

    fn figures(&self, model: &Model, _metrics: &ShakerMetricSet) -> Vec<Figure> {
        let s = |label: String, y: String, scale: f64| SeriesSpec { label, x: "time".into(), y, scale };
        let leg = &model.legs[0].name;
        let input = model.inputs().names()[self.input(model)].clone();
        let (unit, scale) = if self.excitation == Drive::Ground { ("mm", 1e3) } else { ("kN", 1e-3) };
        let panels = vec![
            PanelSpec { y_label: format!("excitation ({unit})"), series: vec![s(input.clone(), format!("input.{input}"), scale)] },
            PanelSpec { y_label: "vertical load (kN)".into(), series: vec![s(leg.clone(), format!("gear.{leg}.vertical_load"), 1e-3)] },
            PanelSpec { y_label: "stroke (mm)".into(), series: vec![s(leg.clone(), format!("gear.{leg}.oleo.stroke"), 1e3)] },
            PanelSpec { y_label: "load factor (g)".into(), series: vec![s("mass".into(), "aircraft.load_factor".into(), 1.0)] },
        ];
        let what = match self.to_frequency {
            Some(f1) => format!("swept {}–{f1} Hz", self.frequency),
            None => format!("at {} Hz", self.frequency),
        };
        vec![Figure {
            stem: "shaker".into(),
            title: format!("Shaker rig {what} — excitation, vertical load, stroke, load factor"),
            x_label: "time (s)".into(),
            size: (1000, 1100),
            panels,
            shade: None,
        }]
    }
}
