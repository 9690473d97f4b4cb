//! Each leg's dynamic load factors over a ground run (CS/FAR 25.491's taxi, take-off and
//! landing roll over rough ground): its largest and its least vertical ground load over
//! the run, each as a multiple of its static vertical load.
//!
//! The static load is the leg's vertical load in the run's first row: the trimmed state it
//! starts from, the aircraft at rest on its gear at the run's speed, with the lift, thrust
//! and pitching moment there (a ground start, `start = "ground"`). That is the steady load
//! the runway's roughness makes the gear's loads fluctuate about, so the factor is the
//! dynamic magnification of the loads analyses report beside the peak loads; the peak of
//! the CG's vertical acceleration is the ride figure ([`super::RideMetrics`]) and not a
//! leg's. The largest factor is the leg's `peak_vertical_load` ([`DropSummary`]) over its
//! static load; the least is refined between rows as that peak is ([`Peak`]).

use super::peak::Peak;
use super::{DropSummary, Recorder};
use crate::system::Channel;

#[derive(Debug, Clone)]
struct Leg {
    name: String,
    /// Row index of the leg's vertical load.
    idx: usize,
    /// The first row's vertical load (N), once read.
    static_load: Option<f64>,
    /// The least load's negative.
    least: Peak,
}

/// The recorder: one entry per leg.
#[derive(Debug, Clone)]
pub struct LegLoadFactors {
    legs: Vec<Leg>,
}

/// One leg's figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegLoadFactor {
    /// The leg's vertical load at the start (N).
    pub static_vertical_load: f64,
    /// Its largest vertical load over the run over the static one.
    pub dynamic_load_factor: f64,
    /// Its least vertical load over the run over the static one (0: a wheel lifted off).
    pub min_load_factor: f64,
}

impl LegLoadFactors {
    /// For the legs named.
    pub fn new<'a>(legs: impl IntoIterator<Item = &'a str>) -> Self {
        Self {
            legs: legs
                .into_iter()
                .map(|n| Leg { name: n.to_string(), idx: usize::MAX, static_load: None, least: Peak::default() })
                .collect(),
        }
    }

    pub fn required_channels(&self) -> Vec<String> {
        self.legs.iter().map(|l| format!("gear.{}.vertical_load", l.name)).collect()
    }

    /// The figures of the leg whose drop metrics are `leg`; NaN where it bore no load at
    /// the start.
    pub fn of(&self, leg: &DropSummary) -> Option<LegLoadFactor> {
        let l = self.legs.iter().find(|l| l.name == leg.leg)?;
        let s = l.static_load.unwrap_or(f64::NAN);
        // A leg off the ground at the start has no static load to scale by.
        let over = |f: f64| if s > 0.0 { f / s } else { f64::NAN };
        Some(LegLoadFactor {
            static_vertical_load: s,
            dynamic_load_factor: over(leg.peak_vertical_load),
            min_load_factor: over(-l.least.value),
        })
    }

    /// (metric name, unit, value): three for each of `legs` (the legs' drop metrics).
    pub fn fields(&self, legs: &[DropSummary]) -> Vec<(String, &'static str, f64)> {
        let mut v = Vec::with_capacity(3 * legs.len());
        for l in legs {
            let Some(f) = self.of(l) else { continue };
            v.push((format!("{}_static_vertical_load", l.leg), "N", f.static_vertical_load));
            v.push((format!("{}_dynamic_load_factor", l.leg), "-", f.dynamic_load_factor));
            v.push((format!("{}_min_load_factor", l.leg), "-", f.min_load_factor));
        }
        v
    }
}

impl Recorder for LegLoadFactors {
    fn begin(&mut self, c: &[Channel]) {
        for l in &mut self.legs {
            let n = format!("gear.{}.vertical_load", l.name);
            l.idx = c.iter().position(|ch| ch.name == n).unwrap_or_else(|| panic!("LegLoadFactors needs channel {n} in the row"));
        }
    }

    #[inline]
    fn record(&mut self, t: f64, row: &[f64]) {
        for l in &mut self.legs {
            let f = row[l.idx];
            l.static_load.get_or_insert(f);
            l.least.push(t, -f);
        }
    }
    /// Where a leg's least load could fall (its largest is its drop metrics' peak).
    fn needs_between(&self, _t0: f64, _start: &[f64], t1: f64, end: &[f64]) -> bool {
        self.legs.iter().any(|l| l.least.may_rise(t1, -end[l.idx], f64::NEG_INFINITY))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::{Channel, Source};

    fn channels() -> Vec<Channel> {
        ["time", "gear.nose.vertical_load", "gear.main.vertical_load"]
            .iter()
            .enumerate()
            .map(|(i, n)| Channel { name: n.to_string(), unit: "N", source: if i == 0 { Source::Time } else { Source::State(i) } })
            .collect()
    }

    fn leg(name: &str, peak: f64) -> DropSummary {
        DropSummary { leg: name.to_string(), peak_vertical_load: peak, ..Default::default() }
    }

    /// A load oscillating about its starting value, F = F₀(1 + a·sin ωt) sampled at 200
    /// rows a period: the static load is the first row's, the least factor 1 − a (refined
    /// between rows to 1e-6), the largest the leg's peak over the static load.
    #[test]
    fn factors_are_the_extremes_over_the_starting_load() {
        let mut r = LegLoadFactors::new(["nose", "main"]);
        r.begin(&channels());
        let (f_nose, f_main, a, w) = (50e3, 250e3, 0.2, 2.0 * std::f64::consts::PI * 3.0);
        for k in 0..=2000 {
            let t = k as f64 / 600.0;
            let s = (w * t).sin();
            r.record(t, &[t, f_nose * (1.0 + a * s), f_main * (1.0 - 0.5 * a * s)]);
        }
        let legs = [leg("nose", 1.2 * f_nose), leg("main", 1.1 * f_main)];
        let nose = r.of(&legs[0]).unwrap();
        let main = r.of(&legs[1]).unwrap();
        assert_eq!(nose.static_vertical_load, f_nose);
        assert!((nose.dynamic_load_factor - 1.2).abs() < 1e-12, "{nose:?}");
        assert!((nose.min_load_factor - 0.8).abs() < 1e-6, "{nose:?}");
        assert!((main.min_load_factor - 0.9).abs() < 1e-6, "{main:?}");
        let f = r.fields(&legs);
        assert_eq!(f.len(), 6);
        assert_eq!(f[1].0, "nose_dynamic_load_factor");
        assert!(r.of(&leg("tail", 1.0)).is_none());
    }

    /// A leg bearing nothing at the start has no factor (NaN), not an infinite one.
    #[test]
    fn a_leg_unloaded_at_the_start_has_no_factor() {
        let mut r = LegLoadFactors::new(["nose"]);
        r.begin(&channels()[..2]);
        r.record(0.0, &[0.0, 0.0]);
        r.record(0.1, &[0.1, 10e3]);
        let f = r.of(&leg("nose", 10e3)).unwrap();
        assert!(f.dynamic_load_factor.is_nan() && f.min_load_factor.is_nan());
    }
}
