//! Pressure-bias-modulation anti-skid of the Mark II type (NASA TN D-8202, 1976; Tanner,
//! Stubbs & Smith, NASA TP-1877, 1981: the DC-9 system tested on the Langley track).
//!
//! - Skid detection by wheel deceleration (velocity rate): past `skid_deceleration` a
//!   skid begins.
//! - Pressure-bias modulation: at each skid the wheel's pressure ceiling drops to
//!   `ceiling_drop` × the brake pressure the skid began at, then creeps back up at
//!   `ceiling_rate` — so the mean pressure settles just under the skid level instead of
//!   cycling from zero (25.109(c)(2)'s "quasi-modulating" class).
//! - Transient release: while a skidding wheel is below `release_ratio` of the reference
//!   speed its brake is released in full, until it spins back up.
//! - Touchdown protection: a wheel's brake stays off until the wheel has spun up past
//!   `spin_up_speed` on the ground.
//! - Locked-wheel protection: a wheel slower than `locked_ratio` × the fastest of the
//!   wheels the law controls (the aircraft's braked wheels) is released, whatever its
//!   deceleration says (the paired-wheel comparison).

use serde::{Deserialize, Serialize};

use super::{AntiSkidInput, AntiSkidLaw, Deceleration, ReferenceSpeed};
use crate::model::Checks;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureBiasParams {
    /// Sample period (s).
    pub period: f64,
    /// Wheel deceleration that signals a skid (m/s²).
    pub skid_deceleration: f64,
    /// The ceiling after a skid, as a fraction of the pressure it began at (–).
    pub ceiling_drop: f64,
    /// How fast the ceiling climbs back (Pa/s).
    pub ceiling_rate: f64,
    /// A skidding wheel below this fraction of the reference speed is released (–).
    pub release_ratio: f64,
    /// The wheel speed a wheel must pass on the ground before its brake may act (m/s).
    pub spin_up_speed: f64,
    /// A wheel slower than this fraction of the fastest braked wheel is released (–).
    pub locked_ratio: f64,
    /// The most the reference speed estimate falls per second (m/s²).
    pub reference_deceleration: f64,
    /// Time constant of the deceleration estimate's filter (s).
    #[serde(default)]
    pub filter: f64,
    /// Below this reference speed the law lets the metered pressure through (m/s).
    pub min_speed: f64,
}

impl PressureBiasParams {
    pub fn check(&self, c: &mut Checks) {
        super::check_common(c, self.period, self.reference_deceleration, self.min_speed, Some(self.filter));
        c.positive("skid_deceleration", self.skid_deceleration);
        c.rule(self.ceiling_drop > 0.0 && self.ceiling_drop <= 1.0, "ceiling_drop", self.ceiling_drop, "must lie in (0, 1]");
        c.positive("ceiling_rate", self.ceiling_rate);
        c.rule(self.release_ratio >= 0.0 && self.release_ratio < 1.0, "release_ratio", self.release_ratio, "must lie in [0, 1)");
        c.non_negative("spin_up_speed", self.spin_up_speed);
        c.rule(self.locked_ratio >= 0.0 && self.locked_ratio < 1.0, "locked_ratio", self.locked_ratio, "must lie in [0, 1)");
    }
    pub fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "period" => &mut self.period,
            "skid_deceleration" => &mut self.skid_deceleration,
            "ceiling_drop" => &mut self.ceiling_drop,
            "ceiling_rate" => &mut self.ceiling_rate,
            "release_ratio" => &mut self.release_ratio,
            "spin_up_speed" => &mut self.spin_up_speed,
            "locked_ratio" => &mut self.locked_ratio,
            "reference_deceleration" => &mut self.reference_deceleration,
            "filter" => &mut self.filter,
            "min_speed" => &mut self.min_speed,
            _ => return None,
        })
    }
}

#[derive(Debug, Clone, Copy)]
struct WheelState {
    decel: Deceleration,
    ceiling: f64,
    skidding: bool,
    spun_up: bool,
}

pub struct PressureBias {
    p: PressureBiasParams,
    reference: ReferenceSpeed,
    wheels: Vec<WheelState>,
}

impl PressureBias {
    pub fn new(p: PressureBiasParams, wheels: usize) -> Self {
        let w = WheelState {
            decel: Deceleration { filter: p.filter, ..Default::default() },
            ceiling: f64::INFINITY,
            skidding: false,
            spun_up: false,
        };
        Self { reference: ReferenceSpeed { value: 0.0, max_deceleration: p.reference_deceleration }, wheels: vec![w; wheels], p }
    }
}

impl AntiSkidLaw for PressureBias {
    fn period(&self) -> f64 {
        self.p.period
    }
    fn update(&mut self, input: &AntiSkidInput, limits: &mut [f64]) {
        let p = &self.p;
        let vref = self.reference.update(input.wheels, input.dt);
        let fastest = input.wheels.iter().map(|w| w.speed()).fold(0.0, f64::max);
        for (k, w) in input.wheels.iter().enumerate() {
            let s = &mut self.wheels[k];
            let v = w.speed();
            let a = s.decel.update(v, input.dt);
            if w.vertical_load > 0.0 && v > p.spin_up_speed {
                s.spun_up = true;
            }
            if !s.spun_up {
                limits[k] = 0.0;
                continue;
            }
            if vref < p.min_speed {
                s.skidding = false;
                limits[k] = f64::INFINITY;
                continue;
            }
            if !s.skidding && a > p.skid_deceleration {
                s.skidding = true;
                s.ceiling = p.ceiling_drop * w.brake_pressure.min(s.ceiling);
            } else if s.skidding && a < 0.0 && v >= p.release_ratio * vref {
                s.skidding = false;
            }
            if !s.skidding {
                // Open until the first skid; it then only ever limits through the valve
                // command min(metered, ceiling), so climbing past the metered pressure is
                // harmless and the next skid resets it from the pressure in the brake.
                s.ceiling += p.ceiling_rate * input.dt;
            }
            let locked = fastest > p.min_speed && v < p.locked_ratio * fastest;
            let released = locked || (s.skidding && v < p.release_ratio * vref);
            limits[k] = if released { 0.0 } else { s.ceiling };
        }
    }
}
