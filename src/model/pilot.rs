//! Pilot: a sampled directional-control law holding the runway centreline with the rudder
//! and, where allowed, the nose-wheel steering — the pilot of a VMCG case (CS 25.149(e):
//! after the critical engine fails on the ground, the aircraft must be held within 30 ft of
//! the centreline with the primary aerodynamic controls alone).
//!
//! At each sample (period T) it reads the airframe's heading ψ (the body x axis's
//! direction over the runway, positive nose right), its yaw rate r and its lateral
//! deviation y (positive right of the line it started on) and, from `active_from` on,
//! asks for the yaw correction
//!
//!   e = k_ψ·ψ + k_r·r + k_y·y / V_ref   (rad; V_ref = 50 m/s scales the deviation),
//!
//! setting rudder = clamp(−e·sign(C_nδr), ±δ_max) — the rudder's yaw moment then opposes
//! the error, whichever sign convention the aerodynamic data follow — and, with steering,
//! the nose wheel's command to clamp(−k_s·e, ±δ_s,max) (positive steering turns right).
//! With a trigger it leaves the controls alone until the engine-failure input has risen
//! and the pilot's recognition time has passed.

use crate::system::{Inputs, SampledController, Scratch};

use super::airframe::Airframe;

/// The law's settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DirectionalLaw {
    /// Rudder per radian of heading error (–).
    #[serde(default = "heading_gain")]
    pub heading_gain: f64,
    /// Rudder per rad/s of yaw rate (s).
    #[serde(default = "rate_gain")]
    pub rate_gain: f64,
    /// Rudder per (m of deviation / 50 m/s) (s).
    #[serde(default = "deviation_gain")]
    pub deviation_gain: f64,
    /// The rudder's travel (rad), ±.
    #[serde(default = "rudder_limit")]
    pub rudder_limit: f64,
    /// Whether the pilot also steers the nose wheel (CS 25.149(e) takes VMCG without it).
    #[serde(default)]
    pub nosewheel_steering: bool,
    /// Nose-wheel command per radian of the correction (–) and its travel (rad), ±.
    #[serde(default = "steering_gain")]
    pub steering_gain: f64,
    #[serde(default = "steering_limit")]
    pub steering_limit: f64,
    /// Sample period (s).
    #[serde(default = "period")]
    pub period: f64,
}

fn heading_gain() -> f64 {
    4.0
}
fn rate_gain() -> f64 {
    2.0
}
fn deviation_gain() -> f64 {
    2.0
}
fn rudder_limit() -> f64 {
    0.52
}
fn steering_gain() -> f64 {
    1.0
}
fn steering_limit() -> f64 {
    0.1
}
fn period() -> f64 {
    0.05
}

impl Default for DirectionalLaw {
    fn default() -> Self {
        Self {
            heading_gain: heading_gain(),
            rate_gain: rate_gain(),
            deviation_gain: deviation_gain(),
            rudder_limit: rudder_limit(),
            nosewheel_steering: false,
            steering_gain: steering_gain(),
            steering_limit: steering_limit(),
            period: period(),
        }
    }
}

impl DirectionalLaw {
    pub fn check(&self, prefix: &str, c: &mut super::Checks) {
        for (f, v) in [
            ("heading_gain", self.heading_gain),
            ("rate_gain", self.rate_gain),
            ("deviation_gain", self.deviation_gain),
            ("steering_gain", self.steering_gain),
        ] {
            c.non_negative(&format!("{prefix}.{f}"), v);
        }
        c.rule(
            self.rudder_limit > 0.0 && self.rudder_limit <= 0.8,
            &format!("{prefix}.rudder_limit"),
            self.rudder_limit,
            "must lie in (0, 0.8] rad",
        );
        c.rule(
            self.steering_limit > 0.0 && self.steering_limit <= 1.3,
            &format!("{prefix}.steering_limit"),
            self.steering_limit,
            "must lie in (0, 1.3] rad",
        );
        c.rule(self.period > 0.0 && self.period <= 0.5, &format!("{prefix}.period"), self.period, "must lie in (0, 0.5] s");
    }

    /// The rudder and nose-wheel commands for heading ψ (rad), yaw rate r (rad/s) and
    /// deviation y (m), with the rudder's yaw-moment sign s = sign(C_nδr).
    pub fn commands(&self, psi: f64, r: f64, y: f64, s: f64) -> (f64, f64) {
        let e = self.heading_gain * psi + self.rate_gain * r + self.deviation_gain * y / 50.0;
        ((-e * s).clamp(-self.rudder_limit, self.rudder_limit), (-self.steering_gain * e).clamp(-self.steering_limit, self.steering_limit))
    }
}

/// The controller of one case.
#[derive(Debug, Clone)]
pub struct DirectionalPilot {
    law: DirectionalLaw,
    airframe: Airframe,
    offset: usize,
    /// The line it holds (m).
    y0: f64,
    /// The input whose rise (above ½) it reacts to and its recognition time (s); none: it
    /// flies from the start. When it saw the rise.
    trigger: Option<(usize, f64)>,
    seen: Option<f64>,
    rudder_sign: f64,
    rudder: usize,
    steering: Option<usize>,
}

impl DirectionalPilot {
    /// The pilot of an airframe (its state at `offset`) holding the line y0 on the
    /// `rudder` input and, if allowed, the nose wheel's `steering` command input, from the
    /// start or — with `trigger` (input, delay) — `delay` seconds after that input rises
    /// (an engine failing); `rudder_sign` is sign(C_nδr).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        law: DirectionalLaw,
        airframe: Airframe,
        offset: usize,
        y0: f64,
        trigger: Option<(usize, f64)>,
        rudder_sign: f64,
        rudder: usize,
        steering: Option<usize>,
    ) -> Self {
        Self {
            law,
            airframe,
            offset,
            y0,
            trigger,
            seen: None,
            rudder_sign,
            rudder,
            steering: if law.nosewheel_steering { steering } else { None },
        }
    }
}

impl SampledController for DirectionalPilot {
    fn period(&self) -> f64 {
        self.law.period
    }

    fn update(&mut self, t: f64, x: &[f64], _scratch: &Scratch, inputs: &mut Inputs) {
        if let Some((i, delay)) = self.trigger {
            if self.seen.is_none() && inputs.value(i, t) > 0.5 {
                self.seen = Some(t);
            }
            match self.seen {
                Some(t0) if t >= t0 + delay - 1e-12 => {}
                _ => return,
            }
        }
        let body = self.airframe.motion(&x[self.offset..]);
        let fwd = body.attitude * nalgebra::Vector3::x();
        let psi = fwd.y.atan2(fwd.x);
        let (rudder, steer) = self.law.commands(psi, body.rate.z, body.position.y - self.y0, self.rudder_sign);
        inputs.hold(self.rudder, rudder);
        if let Some(s) = self.steering {
            inputs.hold(s, steer);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Nose right (ψ > 0) with a rudder whose positive deflection yaws nose left
    /// (C_nδr < 0) asks for positive rudder, and the nose wheel turns left; the commands
    /// clamp at their travel.
    #[test]
    fn law_opposes_the_error_and_clamps() {
        let law = DirectionalLaw { nosewheel_steering: true, ..Default::default() };
        let (r, s) = law.commands(0.05, 0.0, 0.0, -1.0);
        assert!((r - 0.2).abs() < 1e-15 && s < 0.0, "{r} {s}");
        let (r, s) = law.commands(-1.0, -1.0, -50.0, -1.0);
        assert_eq!((r, s), (-law.rudder_limit, law.steering_limit));
    }
}
