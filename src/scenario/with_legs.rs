//! A rig or ground case's metric set: the scenario's own figures (the stop, the shimmy,
//! the turn) beside every leg's drop metrics, with the kinetic energy at the start as the
//! energy balance's scale (the forward motion is what these cases spend).

use super::drop_test::DropMetricSet;
use super::MetricSet;
use crate::record::Recorder;
use crate::system::{Channel, Model};

/// A scenario's own figures, reduced online beside the legs' drop metrics.
pub trait OwnFigures: Recorder {
    /// Channels it reads.
    fn required_channels(&self) -> Vec<String>;
    /// (metric name, unit, value), in column order.
    fn fields(&self) -> Vec<(String, &'static str, f64)>;
    /// Figures of its own that are read off the legs' drop metrics as well (a leg's peak
    /// load over its static load, say), after [`OwnFigures::fields`]; none by default.
    fn leg_fields(&self, _legs: &DropMetricSet) -> Vec<(String, &'static str, f64)> {
        Vec::new()
    }
    /// Its summary lines; `legs` lets it add a line per leg.
    fn summary_lines(&self, legs: &DropMetricSet) -> Vec<String>;
    /// Its part of `summary.json` (the legs' summaries are added as `legs`).
    fn summary_json(&self) -> serde_json::Map<String, serde_json::Value>;
    /// The energy balance's scale, if not the kinetic energy at the start.
    fn energy_scale(&self, _model: &Model, _x0: &[f64]) -> Option<f64> {
        None
    }
}

/// The scenario's figures `own` and every leg's drop metrics.
pub struct WithLegs<F> {
    pub own: F,
    pub legs: DropMetricSet,
}

impl<F: OwnFigures> WithLegs<F> {
    pub fn new(own: F, model: &Model) -> Self {
        Self { own, legs: DropMetricSet::new(model) }
    }
}

impl<F: OwnFigures> Recorder for WithLegs<F> {
    fn begin(&mut self, c: &[Channel]) {
        self.own.begin(c);
        self.legs.begin(c);
    }
    #[inline]
    fn record(&mut self, t: f64, row: &[f64]) {
        self.own.record(t, row);
        self.legs.record(t, row);
    }
    fn needs_between(&self, t0: f64, start: &[f64], t1: f64, end: &[f64]) -> bool {
        self.own.needs_between(t0, start, t1, end) || self.legs.needs_between(t0, start, t1, end)
    }
}

impl<F: OwnFigures> MetricSet for WithLegs<F> {
    /// The own figures' channels and the legs', each once: a channel read by several
    /// recorders (a leg's vertical load, say) is one column of the row, not one a reader.
    fn required_channels(&self) -> Vec<String> {
        let mut v: Vec<String> = Vec::new();
        for c in self.own.required_channels().into_iter().chain(self.legs.required_channels()) {
            if !v.contains(&c) {
                v.push(c);
            }
        }
        v
    }
    fn catalogue(&self) -> Vec<(String, &'static str)> {
        let mut v: Vec<(String, &'static str)> =
            self.own.fields().into_iter().chain(self.own.leg_fields(&self.legs)).map(|(n, u, _)| (n, u)).collect();
        v.extend(self.legs.catalogue());
        v
    }
    fn values(&self) -> Vec<f64> {
        let mut v: Vec<f64> = self.own.fields().into_iter().chain(self.own.leg_fields(&self.legs)).map(|f| f.2).collect();
        v.extend(self.legs.values());
        v
    }
    fn summary_lines(&self) -> Vec<String> {
        self.own.summary_lines(&self.legs)
    }
    fn summary_json(&self) -> serde_json::Value {
        let mut m = self.own.summary_json();
        m.insert("legs".into(), serde_json::to_value(self.legs.summaries()).unwrap_or_default());
        serde_json::Value::Object(m)
    }
    fn energy_scale(&self, model: &Model, x0: &[f64]) -> Option<f64> {
        self.own.energy_scale(model, x0).or_else(|| Some(model.kinetic_energy(x0)))
    }
}
