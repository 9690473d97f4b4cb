//! Slip-ratio anti-skid: each wheel's brake pressure is set by a PI controller on its
//! slip ratio s = 1 − ω·R_e/V_ref towards a target near the friction peak, with the
//! reference ground speed V_ref estimated from the wheels ([`super::ReferenceSpeed`]). It
//! modulates continuously (25.109(c)(2)'s "fully modulating" class, credited with 0.8).
//! With `reference = "ground"` the law reads the true ground speed instead (an inertial
//! reference, or a dynamometer's measured road speed): a wheel estimate cannot tell a lone
//! braked wheel's slow slide into lock-up from a stop.
//!
//! p = clamp(p_i − K_p·(s − s*), 0, p_metered),  ṗ_i = −K_i·(s − s*), p_i within
//! [0, p_metered] (no wind-up).

use serde::{Deserialize, Serialize};

use super::{AntiSkidInput, AntiSkidLaw, ReferenceSpeed};
use crate::model::Checks;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlipRatioParams {
    /// Sample period (s).
    pub period: f64,
    /// Target slip ratio s* (–).
    pub target_slip: f64,
    /// Proportional gain K_p (Pa per unit slip).
    pub proportional_gain: f64,
    /// Integral gain K_i (Pa/s per unit slip).
    pub integral_gain: f64,
    /// The most the reference speed estimate falls per second (m/s²).
    pub reference_deceleration: f64,
    /// Where the reference speed comes from: `"wheels"` (estimated) or `"ground"`.
    #[serde(default)]
    pub reference: Reference,
    /// Below this reference speed the law lets the metered pressure through (m/s).
    pub min_speed: f64,
}

impl SlipRatioParams {
    pub fn check(&self, c: &mut Checks) {
        super::check_common(c, self.period, self.reference_deceleration, self.min_speed, None);
        c.rule(self.target_slip > 0.0 && self.target_slip < 1.0, "target_slip", self.target_slip, "must lie in (0, 1)");
        c.non_negative("proportional_gain", self.proportional_gain);
        c.non_negative("integral_gain", self.integral_gain);
        c.rule(
            self.proportional_gain > 0.0 || self.integral_gain > 0.0,
            "proportional_gain",
            self.proportional_gain,
            "give a proportional or an integral gain",
        );
    }
    pub fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "period" => &mut self.period,
            "target_slip" => &mut self.target_slip,
            "proportional_gain" => &mut self.proportional_gain,
            "integral_gain" => &mut self.integral_gain,
            "reference_deceleration" => &mut self.reference_deceleration,
            "min_speed" => &mut self.min_speed,
            _ => return None,
        })
    }
}

/// The slip-ratio law's reference speed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reference {
    #[default]
    Wheels,
    Ground,
}

pub struct SlipRatio {
    p: SlipRatioParams,
    reference: ReferenceSpeed,
    integral: Vec<Option<f64>>,
}

impl SlipRatio {
    pub fn new(p: SlipRatioParams, wheels: usize) -> Self {
        Self { reference: ReferenceSpeed { value: 0.0, max_deceleration: p.reference_deceleration }, integral: vec![None; wheels], p }
    }
}

impl AntiSkidLaw for SlipRatio {
    fn period(&self) -> f64 {
        self.p.period
    }
    fn update(&mut self, input: &AntiSkidInput, limits: &mut [f64]) {
        let p = &self.p;
        let estimate = self.reference.update(input.wheels, input.dt);
        let vref = if p.reference == Reference::Ground { input.ground_speed.abs() } else { estimate };
        let top = input.metered_pressure.max(0.0);
        for (k, w) in input.wheels.iter().enumerate() {
            if vref < p.min_speed || w.vertical_load <= 0.0 {
                limits[k] = f64::INFINITY;
                continue;
            }
            let slip = 1.0 - w.speed() / vref;
            let e = slip - p.target_slip;
            let i = self.integral[k].get_or_insert(w.brake_pressure.min(top));
            *i = (*i - p.integral_gain * e * input.dt).clamp(0.0, top);
            limits[k] = (*i - p.proportional_gain * e).clamp(0.0, top);
        }
    }
}
