//! Steering and the swivel: the wheel group turning about the strut axis, held by the
//! torque links and the steering actuator, with a shimmy damper in parallel.
//!
//! The lumped torsional model of a nose (or steerable) gear below the collar, the class
//! used for shimmy (Somieski, *Aerosp. Sci. Technol.* 1997; Besselink, *Shimmy of aircraft
//! main landing gears*, TU Delft 2000): one yaw freedom ψ of the wheel group about the
//! strut axis relative to the leg, positive turning the wheel's heading to the right
//! (about the strut axis, which points down). Its equation is
//!
//! I_z·ψ̈ = T_tyre + T_links + T_damper + T_disturbance,
//!
//! - T_tyre = Σ(−e·F_y + M_z + M_κ): the side force F_y acting a mechanical trail e behind
//!   the swivel axis, the self-aligning torque M_z and the tread-width moment M_κ, from the
//!   tyre model ([`crate::model::tyre`]);
//! - T_links = −k(ψ)·f(ψ − ψ_a) − c_t·ψ̇: the torque links' torsional stiffness k_t in
//!   series with the actuator's hydraulic stiffness, k = k_t·k_h/(k_t + k_h), through the
//!   freeplay dead band f(Δ) = Δ − clamp(Δ, −b/2, b/2) of total width b, with structural
//!   damping c_t. The actuator's rotational stiffness is its oil-column stiffness k_a times
//!   the square of its kinematic ratio: r·cos ψ for push-pull actuators on an arm r (the
//!   ratio falls as the arm turns), the pinion radius r for a rack and pinion;
//! - T_damper = −(c₁·ψ̇ + c₂·|ψ̇|·ψ̇ + T_f·tanh(ψ̇/ω_ε)): the shimmy damper, linear,
//!   quadratic (orifice) and Coulomb (seal friction) parts, in parallel with the actuator;
//! - T_disturbance: the input `gear.<leg>.yaw_torque` (a kick).
//!
//! The actuator's angle ψ_a follows the steering command through its servo valve, first
//! order at the bandwidth ω_s with a rate limit: ψ̇_a = clamp(ω_s·(ψ_c − ψ_a), ±ψ̇_max),
//! where ψ_c = clamp(g(V)·u, ±ψ_max) is the command input `gear.<leg>.steering_command`
//! (rad) times the gain schedule g against ground speed V, within the steering limit.
//! Castoring (free-swivel) gears have no actuator: the links carry only the centring
//! spring k_c about ψ = 0.
//!
//! Lumping and its limits: the collar is massless (the torque links and the actuator are in
//! series with no inertia between), the damper acts on ψ̇, the wheels of the group share
//! the contact point (no yaw moment from the drag difference of twin wheels), the swivel
//! axis is taken vertical for the tyre kinematics (no raked-strut centring from the
//! vertical load), and the airframe's yaw acceleration is left out of the wheel group's
//! (its inertia is some 10⁻⁵ of the airframe's). The links' reaction turns the airframe.
//!
//! Energy: the stored ½·I_z·ψ̇² + ½·k·f² (exact for a constant ratio), the actuator's work
//! −k·f·ψ̇_a as external work, the dampers' power as dissipated.

use serde::{Deserialize, Serialize};

use super::{ChannelDecl, Checks, EnergyDecl, EnergyKind, StateDecl, Subsystem};
use crate::table::Table1;

/// Steering data file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteeringParams {
    /// Yaw moment of inertia of the parts turning about the strut axis (kg·m²): wheels,
    /// tyres, axle and the lower sliding tube.
    pub yaw_inertia: f64,
    /// Mechanical trail e (m): the contact centre's distance behind the swivel axis.
    #[serde(default)]
    pub trail: f64,
    /// Torsional stiffness of the torque links and lower leg between the wheel and the
    /// steering collar k_t (N·m/rad).
    pub torsional_stiffness: f64,
    /// Structural torsional damping c_t (N·m·s/rad).
    #[serde(default)]
    pub torsional_damping: f64,
    /// Total width of the torque links' freeplay b (rad): no torque within ±b/2.
    #[serde(default)]
    pub freeplay: f64,
    pub actuator: Actuator,
    #[serde(default)]
    pub shimmy_damper: ShimmyDamper,
    /// Steering gain against ground speed; by default 1 at every speed.
    #[serde(default)]
    pub gain_schedule: Option<GainSchedule>,
    /// Largest steering angle the command may ask for ψ_max (rad).
    #[serde(default = "default_angle_limit")]
    pub angle_limit: f64,
    #[serde(default)]
    pub source: String,
}

fn default_angle_limit() -> f64 {
    75f64.to_radians()
}

/// How the wheel group is steered.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Actuator {
    /// Free to swivel, with a centring spring k_c (N·m/rad) about straight ahead.
    Castoring {
        #[serde(default)]
        centring_stiffness: f64,
    },
    /// Push-pull actuators on a steering arm r (m): the moment arm r·cos ψ falls with
    /// angle.
    PushPull {
        /// Arm r (m).
        arm: f64,
        /// Hydraulic stiffness of the actuators at their rods k_a (N/m).
        hydraulic_stiffness: f64,
        /// Servo bandwidth ω_s (rad/s), first order from command to actuator angle.
        bandwidth: f64,
        /// Largest steering rate ψ̇_max (rad/s), the valve's flow limit.
        rate_limit: f64,
    },
    /// A rack on a pinion of radius r (m): a constant ratio.
    RackPinion {
        pinion_radius: f64,
        /// Hydraulic stiffness of the rack's actuator k_a (N/m).
        hydraulic_stiffness: f64,
        /// Servo bandwidth ω_s (rad/s).
        bandwidth: f64,
        /// Largest steering rate ψ̇_max (rad/s).
        rate_limit: f64,
    },
}

impl Actuator {
    /// The servo of a powered actuator: (k_a, ω_s, ψ̇_max); none for a castoring gear.
    fn servo(&self) -> Option<(f64, f64, f64)> {
        match *self {
            Actuator::Castoring { .. } => None,
            Actuator::PushPull { hydraulic_stiffness, bandwidth, rate_limit, .. }
            | Actuator::RackPinion { hydraulic_stiffness, bandwidth, rate_limit, .. } => Some((hydraulic_stiffness, bandwidth, rate_limit)),
        }
    }
}

/// The shimmy damper's torque law, parts summed (each 0 by default).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShimmyDamper {
    /// Linear coefficient c₁ (N·m·s/rad).
    #[serde(default)]
    pub linear: f64,
    /// Quadratic (orifice) coefficient c₂ (N·m·s²/rad²).
    #[serde(default)]
    pub quadratic: f64,
    /// Coulomb friction torque T_f (N·m).
    #[serde(default)]
    pub friction: f64,
}

/// Steering gain against ground speed (m/s), interpolated linearly and held beyond.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainSchedule {
    pub speed: Vec<f64>,
    pub gain: Vec<f64>,
}

/// Rate over which the Coulomb friction reverses (rad/s).
const FRICTION_REG_RATE: f64 = 0.01;

impl SteeringParams {
    pub fn check(&self, c: &mut Checks) {
        c.positive("yaw_inertia", self.yaw_inertia);
        c.in_range("trail", self.trail, -1.0, 1.0);
        c.positive("torsional_stiffness", self.torsional_stiffness);
        c.non_negative("torsional_damping", self.torsional_damping);
        c.in_range("freeplay", self.freeplay, 0.0, 0.2);
        c.rule(self.angle_limit > 0.0 && self.angle_limit <= 1.6, "angle_limit", self.angle_limit, "must lie in (0, 1.6] rad");
        match &self.actuator {
            Actuator::Castoring { centring_stiffness } => c.non_negative("actuator.centring_stiffness", *centring_stiffness),
            Actuator::PushPull { arm: r, hydraulic_stiffness, bandwidth, rate_limit }
            | Actuator::RackPinion { pinion_radius: r, hydraulic_stiffness, bandwidth, rate_limit } => {
                c.positive(if matches!(self.actuator, Actuator::PushPull { .. }) { "actuator.arm" } else { "actuator.pinion_radius" }, *r);
                c.positive("actuator.hydraulic_stiffness", *hydraulic_stiffness);
                c.positive("actuator.bandwidth", *bandwidth);
                c.positive("actuator.rate_limit", *rate_limit);
            }
        }
        let d = &self.shimmy_damper;
        c.non_negative("shimmy_damper.linear", d.linear);
        c.non_negative("shimmy_damper.quadratic", d.quadratic);
        c.non_negative("shimmy_damper.friction", d.friction);
        if let Some(g) = &self.gain_schedule {
            c.table("gain_schedule", "speed", &g.speed, "gain", &g.gain);
            for (i, v) in g.gain.iter().enumerate() {
                c.rule(v.is_finite() && *v >= 0.0, &format!("gain_schedule.gain[{i}]"), v, "must be a finite number ≥ 0");
            }
        }
    }
}

impl super::NumberFields for SteeringParams {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "yaw_inertia" => &mut self.yaw_inertia,
            "trail" => &mut self.trail,
            "torsional_stiffness" => &mut self.torsional_stiffness,
            "torsional_damping" => &mut self.torsional_damping,
            "freeplay" => &mut self.freeplay,
            "angle_limit" => &mut self.angle_limit,
            "shimmy_damper.linear" => &mut self.shimmy_damper.linear,
            "shimmy_damper.quadratic" => &mut self.shimmy_damper.quadratic,
            "shimmy_damper.friction" => &mut self.shimmy_damper.friction,
            _ => {
                let field = path.strip_prefix("actuator.")?;
                match (&mut self.actuator, field) {
                    (Actuator::Castoring { centring_stiffness }, "centring_stiffness") => centring_stiffness,
                    (Actuator::PushPull { arm, .. }, "arm") => arm,
                    (Actuator::RackPinion { pinion_radius, .. }, "pinion_radius") => pinion_radius,
                    (
                        Actuator::PushPull { hydraulic_stiffness, bandwidth, rate_limit, .. }
                        | Actuator::RackPinion { hydraulic_stiffness, bandwidth, rate_limit, .. },
                        f,
                    ) => match f {
                        "hydraulic_stiffness" => hydraulic_stiffness,
                        "bandwidth" => bandwidth,
                        "rate_limit" => rate_limit,
                        _ => return None,
                    },
                    _ => return None,
                }
            }
        })
    }
}

/// The built steering of one leg.
#[derive(Debug, Clone)]
pub struct SteeringModel {
    pub yaw_inertia: f64,
    pub trail: f64,
    links: f64,
    link_damping: f64,
    half_freeplay: f64,
    actuator: Actuator,
    damper: ShimmyDamper,
    gain: Option<Table1>,
    angle_limit: f64,
}

/// What one evaluation of the steering found.
#[derive(Debug, Clone, Copy, Default)]
pub struct SteeringEval {
    /// Swivel angle ψ (rad) and rate ψ̇ (rad/s).
    pub angle: f64,
    pub rate: f64,
    /// Actuator angle ψ_a (rad) and its rate, and the command it follows ψ_c (rad).
    pub actuator_angle: f64,
    pub actuator_rate: f64,
    pub command: f64,
    /// Torsion in the links on the wheel, −k·f(ψ − ψ_a) (N·m).
    pub torsion: f64,
    /// Structural and shimmy-damper torques on the wheel (N·m).
    pub link_damping: f64,
    pub damper: f64,
    /// The tyres' yaw torque about the swivel axis, Σ(−e·F_y + M_z + M_κ) (N·m).
    pub tyre_torque: f64,
    /// The disturbance torque applied (N·m).
    pub disturbance: f64,
}

impl Subsystem for SteeringModel {
    type Eval = SteeringEval;
    const STATES: &'static [StateDecl] = &[
        StateDecl { name: "angle", unit: "rad" },
        StateDecl { name: "rate", unit: "rad/s" },
        StateDecl { name: "actuator_angle", unit: "rad" },
    ];
    // The angle, rate and actuator angle are the states' own channels.
    const CHANNELS: &'static [ChannelDecl<SteeringEval>] = &[
        ChannelDecl { name: "steering.command", unit: "rad", get: |e| e.command },
        ChannelDecl { name: "steering.torsion", unit: "N·m", get: |e| e.torsion },
        ChannelDecl { name: "steering.damper_torque", unit: "N·m", get: |e| e.damper },
        ChannelDecl { name: "steering.tyre_torque", unit: "N·m", get: |e| e.tyre_torque },
    ];
    const ENERGY: &'static [EnergyDecl] = &[
        EnergyDecl {
            name: "steering_damping",
            what: "dissipated by the shimmy damper and the links' structural damping",
            kind: EnergyKind::Dissipated,
        },
        EnergyDecl { name: "steering_actuator", what: "work of the steering actuator", kind: EnergyKind::External },
        EnergyDecl { name: "yaw_disturbance", what: "work of the yaw disturbance torque on the swivel", kind: EnergyKind::External },
    ];
    #[inline]
    fn power(e: &SteeringEval, out: &mut [f64]) {
        out[0] = -(e.damper + e.link_damping) * e.rate;
        out[1] = e.torsion * e.actuator_rate;
        out[2] = e.disturbance * e.rate;
    }
}

/// The inputs of a steered leg: its steering command and a yaw disturbance torque.
pub fn input_names(leg: &str) -> [(String, &'static str); 2] {
    [(format!("gear.{leg}.steering_command"), "rad"), (format!("gear.{leg}.yaw_torque"), "N·m")]
}

impl SteeringModel {
    /// Call only on checked parameters.
    pub fn build(p: &SteeringParams) -> Self {
        Self {
            yaw_inertia: p.yaw_inertia,
            trail: p.trail,
            links: p.torsional_stiffness,
            link_damping: p.torsional_damping,
            half_freeplay: 0.5 * p.freeplay,
            actuator: p.actuator.clone(),
            damper: p.shimmy_damper,
            gain: p.gain_schedule.as_ref().map(|g| Table1::new(g.speed.clone(), g.gain.clone()).expect("checked")),
            angle_limit: p.angle_limit,
        }
    }

    /// The restoring stiffness of the links and actuator in series at swivel angle ψ
    /// (N·m/rad); a castoring gear's centring spring.
    #[inline]
    pub fn stiffness(&self, psi: f64) -> f64 {
        let (ratio, ka) = match self.actuator {
            Actuator::Castoring { centring_stiffness } => return centring_stiffness,
            Actuator::PushPull { arm, hydraulic_stiffness, .. } => (arm * psi.cos(), hydraulic_stiffness),
            Actuator::RackPinion { pinion_radius, hydraulic_stiffness, .. } => (pinion_radius, hydraulic_stiffness),
        };
        let kh = ka * ratio * ratio;
        self.links * kh / (self.links + kh)
    }

    /// The freeplay dead band f(Δ).
    #[inline]
    pub fn dead_band(&self, delta: f64) -> f64 {
        delta - delta.clamp(-self.half_freeplay, self.half_freeplay)
    }

    /// The shimmy damper's torque on the wheel at swivel rate ψ̇ (N·m).
    #[inline]
    pub fn damper_torque(&self, rate: f64) -> f64 {
        let d = &self.damper;
        let mut t = d.linear * rate + d.quadratic * rate.abs() * rate;
        if d.friction > 0.0 {
            t += d.friction * super::smooth_sign(rate, FRICTION_REG_RATE);
        }
        -t
    }

    /// Evaluates the swivel: state [ψ, ψ̇, ψ_a], steering command u (rad), ground speed V
    /// (m/s), the tyres' yaw torque and the disturbance torque (N·m); writes the slice's
    /// derivatives.
    #[inline]
    pub fn evaluate(&self, s: &[f64], command: f64, speed: f64, tyre_torque: f64, disturbance: f64, d: &mut [f64]) -> SteeringEval {
        let (psi, rate, psi_a) = (s[0], s[1], s[2]);
        let gain = self.gain.as_ref().map_or(1.0, |g| g.eval(speed.abs()));
        let cmd = (gain * command).clamp(-self.angle_limit, self.angle_limit);
        let (psi_a, actuator_rate) = match self.actuator.servo() {
            Some((_, bandwidth, rate_limit)) => (psi_a, (bandwidth * (cmd - psi_a)).clamp(-rate_limit, rate_limit)),
            // A castoring gear centres about straight ahead.
            None => (0.0, 0.0),
        };
        let k = self.stiffness(psi);
        let f = self.dead_band(psi - psi_a);
        let torsion = -k * f;
        let link_damping = -self.link_damping * rate;
        let damper = self.damper_torque(rate);
        d[0] = rate;
        d[1] = (tyre_torque + torsion + link_damping + damper + disturbance) / self.yaw_inertia;
        d[2] = actuator_rate;
        SteeringEval {
            angle: psi,
            rate,
            actuator_angle: psi_a,
            actuator_rate,
            command: cmd,
            torsion,
            link_damping,
            damper,
            tyre_torque,
            disturbance,
        }
    }

    /// Stored energy of the swivel at state [ψ, ψ̇, ψ_a] (J): yaw kinetic and links'
    /// elastic.
    pub fn energy(&self, s: &[f64]) -> f64 {
        let psi_a = if matches!(self.actuator, Actuator::Castoring { .. }) { 0.0 } else { s[2] };
        let f = self.dead_band(s[0] - psi_a);
        0.5 * self.yaw_inertia * s[1] * s[1] + 0.5 * self.stiffness(s[0]) * f * f
    }

    /// Whether the gear swivels freely (no actuator).
    pub fn castoring(&self) -> bool {
        matches!(self.actuator, Actuator::Castoring { .. })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn params() -> SteeringParams {
        SteeringParams {
            yaw_inertia: 2.0,
            trail: 0.1,
            torsional_stiffness: 4e5,
            torsional_damping: 0.0,
            freeplay: 0.0,
            actuator: Actuator::RackPinion { pinion_radius: 0.05, hydraulic_stiffness: 4e8, bandwidth: 30.0, rate_limit: 0.35 },
            shimmy_damper: ShimmyDamper { linear: 50.0, quadratic: 0.0, friction: 0.0 },
            gain_schedule: None,
            angle_limit: 1.2,
            source: String::new(),
        }
    }

    /// Series stiffness: links 4e5 with an actuator of 4e8·0.05² = 1e6 N·m/rad gives
    /// 4e5·1e6/1.4e6; push-pull's ratio r·cos ψ halves the actuator's share at 60° squared;
    /// the dead band passes nothing inside ±b/2 and the excess outside.
    #[test]
    fn series_stiffness_ratio_and_dead_band() {
        let mut p = params();
        let m = SteeringModel::build(&p);
        assert!((m.stiffness(0.3) - 4e5 * 1e6 / 1.4e6).abs() < 1e-6);
        p.actuator = Actuator::PushPull { arm: 0.05, hydraulic_stiffness: 4e8, bandwidth: 30.0, rate_limit: 0.35 };
        let m = SteeringModel::build(&p);
        let kh = 1e6 * 0.25;
        assert!((m.stiffness(60f64.to_radians()) - 4e5 * kh / (4e5 + kh)).abs() < 1e-6);
        p.freeplay = 0.02;
        let m = SteeringModel::build(&p);
        assert_eq!(m.dead_band(0.005), 0.0);
        assert!((m.dead_band(0.015) - 0.005).abs() < 1e-15 && (m.dead_band(-0.015) + 0.005).abs() < 1e-15);
    }

    /// The servo follows the command at its bandwidth until the rate limit; the gain
    /// schedule scales the command and the angle limit caps it; a castoring gear centres
    /// on its spring whatever the command.
    #[test]
    fn servo_gain_and_castoring() {
        let mut p = params();
        p.gain_schedule = Some(GainSchedule { speed: vec![0.0, 10.0, 40.0], gain: vec![1.0, 1.0, 0.1] });
        let m = SteeringModel::build(&p);
        let mut d = [0.0; 3];
        let e = m.evaluate(&[0.0, 0.0, 0.0], 0.005, 5.0, 0.0, 0.0, &mut d);
        assert!((d[2] - 30.0 * 0.005).abs() < 1e-15 && e.command == 0.005);
        let e = m.evaluate(&[0.0, 0.0, 0.0], 1.0, 25.0, 0.0, 0.0, &mut d);
        assert!((e.command - 0.55).abs() < 1e-12 && d[2] == 0.35);
        let e = m.evaluate(&[0.0, 0.0, 0.0], 5.0, 0.0, 0.0, 0.0, &mut d);
        assert_eq!(e.command, 1.2);
        p.actuator = Actuator::Castoring { centring_stiffness: 100.0 };
        let m = SteeringModel::build(&p);
        let e = m.evaluate(&[0.1, 0.0, 0.7], 1.0, 5.0, 0.0, 0.0, &mut d);
        assert!((e.torsion + 10.0).abs() < 1e-12 && d[2] == 0.0);
        assert!((d[1] + 10.0 / 2.0).abs() < 1e-12);
        assert!((m.energy(&[0.1, 1.0, 0.7]) - (0.5 * 2.0 + 0.5 * 100.0 * 0.01)).abs() < 1e-12);
    }

    /// The damper's three parts: −(c₁ψ̇ + c₂|ψ̇|ψ̇ + T_f·tanh(ψ̇/ω_ε)).
    #[test]
    fn damper_laws() {
        let mut p = params();
        p.shimmy_damper = ShimmyDamper { linear: 50.0, quadratic: 10.0, friction: 20.0 };
        let m = SteeringModel::build(&p);
        let r: f64 = -2.0;
        assert!((m.damper_torque(r) - (100.0 + 40.0 + 20.0 * (200.0f64).tanh())).abs() < 1e-9);
    }
}
