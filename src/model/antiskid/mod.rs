//! Anti-skid and autobrake: sampled controllers that run at their own rate between
//! integration steps and hold their outputs until the next sample (zero-order hold).
//!
//! An anti-skid law sees, at each sample, every braked wheel of the aircraft — its speed ω, its
//! rolling radius, its vertical load and its brake pressure — and the metered pressure the
//! pilot or the autobrake asks for, and sets each wheel's pressure limit (the
//! `gear.<leg>.wheel[<i>].brake_limit` input: the valve is commanded with the lesser of
//! the metered pressure and the limit). Laws are [`AntiSkidLaw`]s:
//! - [`on_off::OnOff`]: release on a wheel-deceleration skid signal, reapply in full when
//!   the wheel has spun back up (the 25.109(c)(2) "on-off" class);
//! - [`pbm::PressureBias`]: the Mark II type — wheel-deceleration (velocity-rate) skid
//!   detection, a pressure-bias-modulation ceiling that drops below the skid pressure and
//!   creeps back up, touchdown protection and locked-wheel protection by comparing the
//!   leg's wheels (NASA TN D-8202, 1976; Tanner, Stubbs & Smith, NASA TP-1877, 1981);
//! - [`slip_ratio::SlipRatio`]: a PI controller on the slip ratio to a target slip, with
//!   the reference ground speed estimated from the wheels;
//! - your own: implement [`AntiSkidLaw`] in your crate and add it to a case with
//!   [`AntiSkidController`] (see `examples/custom_antiskid.rs`).
//!
//! The three built-in laws are data-driven: kind, gains and thresholds are read from an
//! anti-skid file (`antiskid = "…"` in a configuration), so no Rust is needed to tune them.
//! [`autobrake::Autobrake`] meters the pressure itself to hold a deceleration target.

pub mod autobrake;
pub mod on_off;
pub mod pbm;
pub mod slip_ratio;

use serde::{Deserialize, Serialize};

use super::Checks;
use crate::system::{Inputs, SampledController, Scratch};

/// One wheel as an anti-skid law sees it at a sample.
#[derive(Debug, Clone, Copy, Default)]
pub struct WheelSample {
    /// Wheel speed ω (rad/s).
    pub omega: f64,
    /// Rolling radius R_e (m): ω·R_e is the wheel's peripheral speed.
    pub rolling_radius: f64,
    /// Tyre vertical load (N): zero in the air.
    pub vertical_load: f64,
    /// Pressure at the brake (Pa).
    pub brake_pressure: f64,
}

impl WheelSample {
    /// The wheel's peripheral speed ω·R_e (m/s).
    pub fn speed(&self) -> f64 {
        self.omega * self.rolling_radius
    }
}

/// What a law sees at one sample.
#[derive(Debug, Clone, Copy)]
pub struct AntiSkidInput<'a> {
    /// Sample time and the time since the last sample (s; 0 at the first).
    pub t: f64,
    pub dt: f64,
    /// The metered pressure the brakes are asked for (Pa).
    pub metered_pressure: f64,
    /// The braked wheels it controls (all the aircraft's, leg by leg, for a configured law).
    pub wheels: &'a [WheelSample],
    /// The aircraft's true ground speed (m/s), for laws that assume an inertial reference;
    /// the built-in laws estimate theirs from the wheels instead.
    pub ground_speed: f64,
}

/// An anti-skid control law for a set of braked wheels.
pub trait AntiSkidLaw: Send {
    /// Sample period (s).
    fn period(&self) -> f64;
    /// One sample: writes each wheel's brake-pressure limit (Pa; `f64::INFINITY` leaves
    /// the metered pressure through).
    fn update(&mut self, input: &AntiSkidInput, limits: &mut [f64]);
}

/// A reference ground speed estimated from the wheels: the fastest wheel's peripheral
/// speed, allowed to fall no faster than a set deceleration (a skidding wheel drops away
/// from it; an aircraft stopping slower than that stays on it).
#[derive(Debug, Clone, Copy, Default)]
pub struct ReferenceSpeed {
    pub value: f64,
    /// Largest deceleration the estimate follows (m/s²).
    pub max_deceleration: f64,
}

impl ReferenceSpeed {
    pub fn update(&mut self, wheels: &[WheelSample], dt: f64) -> f64 {
        let fastest = wheels.iter().map(|w| w.speed()).fold(0.0, f64::max);
        self.value = fastest.max(self.value - self.max_deceleration * dt);
        self.value
    }
}

/// A wheel-deceleration estimate from sampled speeds: the backward difference of the
/// peripheral speed through a first-order filter of time constant τ (s).
#[derive(Debug, Clone, Copy, Default)]
pub struct Deceleration {
    last: Option<f64>,
    pub value: f64,
    pub filter: f64,
}

impl Deceleration {
    /// Updates with the wheel's peripheral speed; returns the deceleration (m/s², positive
    /// slowing down).
    pub fn update(&mut self, speed: f64, dt: f64) -> f64 {
        if let (Some(last), true) = (self.last, dt > 0.0) {
            let raw = (last - speed) / dt;
            let a = if self.filter > 0.0 { dt / (self.filter + dt) } else { 1.0 };
            self.value += a * (raw - self.value);
        }
        self.last = Some(speed);
        self.value
    }
}

/// Anti-skid data file: the law and its gains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum AntiSkidParams {
    OnOff(on_off::OnOffParams),
    PressureBias(pbm::PressureBiasParams),
    SlipRatio(slip_ratio::SlipRatioParams),
}

impl AntiSkidParams {
    pub fn kind(&self) -> &'static str {
        match self {
            Self::OnOff(_) => "on_off",
            Self::PressureBias(_) => "pressure_bias",
            Self::SlipRatio(_) => "slip_ratio",
        }
    }
    pub fn check(&self, c: &mut Checks) {
        match self {
            Self::OnOff(p) => p.check(c),
            Self::PressureBias(p) => p.check(c),
            Self::SlipRatio(p) => p.check(c),
        }
    }
    /// A fresh law for `wheels` wheels.
    pub fn law(&self, wheels: usize) -> Box<dyn AntiSkidLaw> {
        match self {
            Self::OnOff(p) => Box::new(on_off::OnOff::new(p.clone(), wheels)),
            Self::PressureBias(p) => Box::new(pbm::PressureBias::new(p.clone(), wheels)),
            Self::SlipRatio(p) => Box::new(slip_ratio::SlipRatio::new(p.clone(), wheels)),
        }
    }
}

impl super::NumberFields for AntiSkidParams {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        match self {
            Self::OnOff(p) => p.number_mut(path),
            Self::PressureBias(p) => p.number_mut(path),
            Self::SlipRatio(p) => p.number_mut(path),
        }
    }
}

/// Where one controlled wheel's figures are in the state and the evaluation record.
#[derive(Debug, Clone, Copy)]
pub struct WheelRef {
    pub leg: usize,
    pub wheel: usize,
    /// State index of ω.
    pub omega: usize,
    /// Input index of the wheel's `brake_limit`.
    pub limit_input: usize,
}

/// A law driving a set of braked wheels: the [`SampledController`] the driver runs.
pub struct AntiSkidController {
    law: Box<dyn AntiSkidLaw>,
    wheels: Vec<WheelRef>,
    samples: Vec<WheelSample>,
    limits: Vec<f64>,
    brake_input: usize,
    speed_index: usize,
    last_t: Option<f64>,
}

impl AntiSkidController {
    /// `brake_input` is the metered-pressure input, `speed_index` the state index of the
    /// aircraft's ground speed.
    pub fn new(law: Box<dyn AntiSkidLaw>, wheels: Vec<WheelRef>, brake_input: usize, speed_index: usize) -> Self {
        let n = wheels.len();
        Self {
            law,
            wheels,
            samples: vec![WheelSample::default(); n],
            limits: vec![f64::INFINITY; n],
            brake_input,
            speed_index,
            last_t: None,
        }
    }
}

impl AntiSkidController {
    /// `law` on the braked wheels of the model's leg number `leg`; none if the leg has no
    /// brakes.
    pub fn for_leg(model: &crate::system::Model, leg: usize, law: Box<dyn AntiSkidLaw>) -> Option<Self> {
        Self::for_legs(model, &[leg], law)
    }

    /// `law` on every braked wheel of the aircraft, all legs together (the wheels' order:
    /// leg by leg, wheel by wheel) — so a law's reference speed and its locked-wheel
    /// comparison see every wheel; none if nothing is braked.
    pub fn for_aircraft(model: &crate::system::Model, law: Box<dyn AntiSkidLaw>) -> Option<Self> {
        let legs: Vec<usize> = (0..model.legs.len()).collect();
        Self::for_legs(model, &legs, law)
    }

    /// The number of braked wheels on the given legs.
    pub fn braked_wheels(model: &crate::system::Model, legs: &[usize]) -> usize {
        legs.iter().map(|&l| model.legs[l].wheels.iter().filter(|w| w.brake.is_some()).count()).sum()
    }

    fn for_legs(model: &crate::system::Model, legs: &[usize], law: Box<dyn AntiSkidLaw>) -> Option<Self> {
        let brake = model.brake_input()?;
        let wheels: Vec<WheelRef> = legs
            .iter()
            .flat_map(|&leg| {
                model.legs[leg].wheels.iter().enumerate().filter_map(move |(wheel, n)| {
                    n.brake.as_ref().map(|b| WheelRef { leg, wheel, omega: n.omega, limit_input: b.limit_input })
                })
            })
            .collect();
        if wheels.is_empty() {
            return None;
        }
        Some(Self::new(law, wheels, brake, model.airframe_offset + crate::model::aircraft::state::U))
    }
}

impl SampledController for AntiSkidController {
    fn period(&self) -> f64 {
        self.law.period()
    }
    fn update(&mut self, t: f64, x: &[f64], scratch: &Scratch, inputs: &mut Inputs) {
        for (s, w) in self.samples.iter_mut().zip(&self.wheels) {
            let leg = &scratch.legs[w.leg];
            let tyre = &leg.tyres[w.wheel];
            *s = WheelSample {
                omega: x[w.omega],
                rolling_radius: tyre.rolling_radius,
                vertical_load: tyre.vertical,
                brake_pressure: leg.brakes[w.wheel].pressure,
            };
        }
        let dt = self.last_t.map_or(0.0, |l| t - l);
        self.last_t = Some(t);
        let input = AntiSkidInput {
            t,
            dt,
            metered_pressure: inputs.value(self.brake_input, t),
            wheels: &self.samples,
            ground_speed: x[self.speed_index],
        };
        self.law.update(&input, &mut self.limits);
        for (w, l) in self.wheels.iter().zip(&self.limits) {
            inputs.hold(w.limit_input, *l);
        }
    }
}

/// Checks a sample period (s): positive and at most 0.1 s.
pub(crate) fn check_period(c: &mut Checks, v: f64) {
    c.rule(v > 0.0 && v <= 0.1, "period", v, "must lie in (0, 0.1] s");
}

/// Checks what every built-in law has: its period, the reference speed's deceleration
/// bound, the speed below which it lets the metered pressure through, and (where it has
/// one) the deceleration estimate's filter.
pub(crate) fn check_common(c: &mut Checks, period: f64, reference_deceleration: f64, min_speed: f64, filter: Option<f64>) {
    check_period(c, period);
    c.positive("reference_deceleration", reference_deceleration);
    c.non_negative("min_speed", min_speed);
    if let Some(f) = filter {
        c.non_negative("filter", f);
    }
}
