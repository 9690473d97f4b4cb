//! Engines: thrust against airspeed at a position along a thrust line.
//!
//! T = T_max(V)·(throttle − r·reverse), with T_max the maximum thrust table, r the reverse
//! fraction (reverse thrust at full reverse as a fraction of maximum forward thrust) and
//! throttle, reverse the inputs (0–1). A failed engine gives none: one marked `failed` in
//! the file, or the one the input `failed_engine` names (1 for the first engine of the
//! file; 0, the default, for none), so an event can fail it at V1. The thrust acts at the
//! engine's position along its thrust line, inclined `pitch` nose-up from the body x axis.

use serde::{Deserialize, Serialize};

use super::Checks;
use crate::table::Table1;

/// One engine in the aircraft file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineParams {
    pub name: String,
    /// Thrust point, in the same axes as the CG (m).
    pub position: [f64; 3],
    /// Thrust-line inclination, nose-up from the body x axis (deg).
    #[serde(default)]
    pub pitch: f64,
    /// Airspeed (m/s) of the maximum thrust table.
    pub speed: Vec<f64>,
    /// Maximum (take-off) thrust at each speed (N).
    pub max_thrust: Vec<f64>,
    /// Reverse thrust at full reverse, as a fraction of maximum thrust.
    #[serde(default)]
    pub reverse_fraction: f64,
    /// A failed engine gives no thrust.
    #[serde(default)]
    pub failed: bool,
}

impl EngineParams {
    pub fn check(&self, c: &mut Checks, prefix: &str) {
        for (k, v) in self.position.iter().enumerate() {
            c.finite(&format!("{prefix}.position[{k}]"), *v);
        }
        c.in_range(&format!("{prefix}.pitch"), self.pitch, -30.0, 30.0);
        c.in_range(&format!("{prefix}.reverse_fraction"), self.reverse_fraction, 0.0, 1.0);
        if let Some(t) = c.table(prefix, "speed", &self.speed, "max_thrust", &self.max_thrust) {
            c.rule(
                t.y().iter().all(|v| *v >= 0.0),
                &format!("{prefix}.max_thrust"),
                format!("{:?}", self.max_thrust),
                "must not be negative (N)",
            );
        }
    }
}

/// A built engine.
#[derive(Debug, Clone)]
pub struct Engine {
    pub name: String,
    pub position: [f64; 3],
    /// Thrust-line direction in body axes (x forward, z down).
    pub axis: [f64; 3],
    max_thrust: Table1,
    reverse_fraction: f64,
    failed: bool,
}

impl Engine {
    pub fn build(p: &EngineParams) -> Self {
        let a = p.pitch.to_radians();
        Self {
            name: p.name.clone(),
            position: p.position,
            axis: [a.cos(), 0.0, -a.sin()],
            max_thrust: Table1::new(p.speed.clone(), p.max_thrust.clone()).expect("checked table"),
            reverse_fraction: p.reverse_fraction,
            failed: p.failed,
        }
    }

    /// Thrust (N) at airspeed V for the throttle and reverse settings.
    #[inline]
    pub fn thrust(&self, airspeed: f64, throttle: f64, reverse: f64) -> f64 {
        if self.failed {
            return 0.0;
        }
        self.max_thrust.eval(airspeed) * (throttle - self.reverse_fraction * reverse)
    }

    /// As [`Self::thrust`], for engine number `number` (1-based) with the input
    /// `failed_engine` naming the failed one (0 for none).
    #[inline]
    pub fn thrust_unless_failed(&self, number: usize, failed_engine: f64, airspeed: f64, throttle: f64, reverse: f64) -> f64 {
        if failed_engine.round() as usize == number {
            return 0.0;
        }
        self.thrust(airspeed, throttle, reverse)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Thrust scales with throttle and turns negative in reverse; a failed engine gives none.
    #[test]
    fn throttle_reverse_and_failure() {
        let mut p = EngineParams {
            name: "e".into(),
            position: [0.0; 3],
            pitch: 2.0,
            speed: vec![0.0, 100.0],
            max_thrust: vec![120e3, 90e3],
            reverse_fraction: 0.4,
            failed: false,
        };
        let e = Engine::build(&p);
        assert!((e.thrust(50.0, 0.5, 0.0) - 52.5e3).abs() < 1e-9);
        assert!((e.thrust(0.0, 0.0, 1.0) + 48e3).abs() < 1e-9);
        assert!((e.axis[0] - 2f64.to_radians().cos()).abs() < 1e-15 && e.axis[2] < 0.0);
        p.failed = true;
        assert_eq!(Engine::build(&p).thrust(50.0, 1.0, 0.0), 0.0);
    }
}
