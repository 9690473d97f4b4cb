//! On-off anti-skid: a wheel whose deceleration passes a threshold has its brake released
//! in full, and the full metered pressure comes back once the wheel has spun up again to
//! a fraction of the reference speed. Simple and robust, and the least efficient class
//! (25.109(c)(2) credits it with 0.3): the pressure cycles between nothing and too much.

use serde::{Deserialize, Serialize};

use super::{AntiSkidInput, AntiSkidLaw, Deceleration, ReferenceSpeed};
use crate::model::Checks;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OnOffParams {
    /// Sample period (s).
    pub period: f64,
    /// Wheel deceleration that signals a skid (m/s² at the tyre's periphery).
    pub skid_deceleration: f64,
    /// The fraction of the reference speed the wheel must regain before the brake is
    /// reapplied (–).
    pub reapply_ratio: f64,
    /// The most the reference speed estimate falls per second (m/s²).
    pub reference_deceleration: f64,
    /// Time constant of the deceleration estimate's filter (s).
    #[serde(default)]
    pub filter: f64,
    /// Below this reference speed the law lets the metered pressure through (m/s).
    pub min_speed: f64,
}

impl OnOffParams {
    pub fn check(&self, c: &mut Checks) {
        super::check_common(c, self.period, self.reference_deceleration, self.min_speed, Some(self.filter));
        c.positive("skid_deceleration", self.skid_deceleration);
        c.rule(self.reapply_ratio > 0.0 && self.reapply_ratio < 1.0, "reapply_ratio", self.reapply_ratio, "must lie in (0, 1)");
    }
    pub fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "period" => &mut self.period,
            "skid_deceleration" => &mut self.skid_deceleration,
            "reapply_ratio" => &mut self.reapply_ratio,
            "reference_deceleration" => &mut self.reference_deceleration,
            "filter" => &mut self.filter,
            "min_speed" => &mut self.min_speed,
            _ => return None,
        })
    }
}

pub struct OnOff {
    p: OnOffParams,
    reference: ReferenceSpeed,
    decel: Vec<Deceleration>,
    released: Vec<bool>,
}

impl OnOff {
    pub fn new(p: OnOffParams, wheels: usize) -> Self {
        let d = Deceleration { filter: p.filter, ..Default::default() };
        Self {
            reference: ReferenceSpeed { value: 0.0, max_deceleration: p.reference_deceleration },
            decel: vec![d; wheels],
            released: vec![false; wheels],
            p,
        }
    }
}

impl AntiSkidLaw for OnOff {
    fn period(&self) -> f64 {
        self.p.period
    }
    fn update(&mut self, input: &AntiSkidInput, limits: &mut [f64]) {
        let vref = self.reference.update(input.wheels, input.dt);
        for (k, w) in input.wheels.iter().enumerate() {
            let a = self.decel[k].update(w.speed(), input.dt);
            if vref < self.p.min_speed {
                self.released[k] = false;
            } else if !self.released[k] && a > self.p.skid_deceleration {
                self.released[k] = true;
            } else if self.released[k] && w.speed() >= self.p.reapply_ratio * vref {
                self.released[k] = false;
            }
            limits[k] = if self.released[k] { 0.0 } else { f64::INFINITY };
        }
    }
}
