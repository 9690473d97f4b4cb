//! The whole aircraft as a rigid body in the plane of symmetry: 3-DOF longitudinal motion
//! (x, z and pitch), the seed's model for take-off, landing and braking. Symmetry locks out
//! the lateral freedoms; the legs may still sit off the centre line (a left and a right
//! main), each carrying its own load.
//!
//! Axes: earth axes x forward along the runway, z down; body axes x forward, z down, with
//! their origin at the CG and pitch θ nose-up. States `[x, z, u, w, θ, q]`: the CG's
//! position and velocity in earth axes (w is the sink rate, down positive), pitch and pitch
//! rate. Equations:
//!
//! m·u̇ = ΣF_x,  m·ẇ = m·g + ΣF_z,  I_yy·q̇ = ΣM_y
//!
//! with the sums over the gear (each leg's force at its axle: the legs are massless links
//! to their unsprung masses, so the moment of a leg's force about the CG is taken at the
//! axle, which keeps the energy and the angular momentum of the whole system exact), the
//! aerodynamics ([`super::aero`]) at their reference point, the engines ([`super::engine`])
//! at their thrust points, and, when lift is prescribed (`lift = "prescribed"`), the lift
//! λ·W at the CG with W the weight of the whole aircraft (CS/FAR 25.473 lets the landing
//! analysis take lift equal to weight).
//!
//! Gear attachment points, the aerodynamic reference point and the engine positions are
//! given in the aircraft's own axes (x forward, y right, z down, any datum); the CG in the
//! same axes fixes where they sit on the body.
//!
//! Energy: aerodynamic forces, thrust and prescribed lift do external work F·v + M·q.

use nalgebra::{Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use super::aero::{Aero, AeroParams, FlightState};
use super::aircraft::{AirframeEval, AirframeInputs, BodyMotion};
use super::engine::{Engine, EngineParams};
use super::{ChannelDecl, Checks, EnergyDecl, InputDecl, StateDecl, Subsystem};

/// Where the lift comes from.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LiftModel {
    /// From the aerodynamic data.
    #[default]
    Aerodynamic,
    /// λ·W at the CG, vertical, λ the input `lift_factor`; the aerodynamic data (if any)
    /// then give only drag and moment.
    Prescribed,
}

/// The 3-DOF aircraft in the aircraft file (`kind = "longitudinal"`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Longitudinal {
    /// Mass of the aircraft less its legs' unsprung masses (kg).
    pub mass: f64,
    /// Pitch moment of inertia about the CG (kg·m²).
    pub pitch_inertia: f64,
    /// CG position in the aircraft's axes (m; x forward, z down).
    pub cg: [f64; 3],
    #[serde(default)]
    pub lift: LiftModel,
    #[serde(default)]
    pub aero: Option<AeroParams>,
    #[serde(default)]
    pub engines: Vec<EngineParams>,
    /// Airframe modes ([`super::flexible`]); none for a rigid airframe.
    #[serde(default)]
    pub modes: Vec<super::flexible::ModeParams>,
    /// Free text: where the figures come from.
    #[serde(default)]
    pub source: String,
}

impl super::NumberFields for Longitudinal {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        match path {
            "mass" => Some(&mut self.mass),
            "pitch_inertia" => Some(&mut self.pitch_inertia),
            _ => super::airframe::whole_aircraft_number(&mut self.cg, self.aero.as_mut(), path),
        }
    }
}

/// Offsets of the states after the four the single-leg mass shares.
pub mod state {
    pub const THETA: usize = 4;
    pub const Q: usize = 5;
    pub const LEN: usize = 6;
}

/// The built 3-DOF airframe.
#[derive(Debug, Clone)]
pub struct LongitudinalModel {
    pub mass: f64,
    pub pitch_inertia: f64,
    pub cg: Vector3<f64>,
    pub lift: LiftModel,
    aero: Option<Aero>,
    /// Aerodynamic reference point relative to the CG, body axes.
    aero_arm: Vector3<f64>,
    engines: Vec<(Engine, Vector3<f64>, Vector3<f64>)>,
}

impl Longitudinal {
    pub fn check(&self, c: &mut Checks) {
        c.positive("mass", self.mass);
        c.positive("pitch_inertia", self.pitch_inertia);
        super::airframe::check_whole_aircraft(&self.cg, self.lift, self.aero.as_ref(), &self.engines, c);
        for (i, m) in self.modes.iter().enumerate() {
            m.check(c, &format!("modes[{i}]"));
        }
    }

    pub fn build(&self) -> LongitudinalModel {
        let super::airframe::WholeAircraftLoads { cg, aero, aero_arm, engines } =
            super::airframe::build_whole_aircraft(&self.cg, self.aero.as_ref(), &self.engines);
        LongitudinalModel { mass: self.mass, pitch_inertia: self.pitch_inertia, cg, lift: self.lift, aero, aero_arm, engines }
    }
}

impl Subsystem for LongitudinalModel {
    type Eval = AirframeEval;
    const STATES: &'static [StateDecl] = &[
        StateDecl { name: "x", unit: "m" },
        StateDecl { name: "z", unit: "m" },
        StateDecl { name: "u", unit: "m/s" },
        StateDecl { name: "w", unit: "m/s" },
        StateDecl { name: "theta", unit: "rad" },
        StateDecl { name: "q", unit: "rad/s" },
    ];
    const INPUTS: &'static [InputDecl] = &[
        InputDecl { name: "lift_factor", unit: "-", default: 1.0 },
        InputDecl { name: "elevator", unit: "rad", default: 0.0 },
        InputDecl { name: "throttle", unit: "-", default: 0.0 },
        InputDecl { name: "spoiler", unit: "-", default: 0.0 },
        InputDecl { name: "reverse", unit: "-", default: 0.0 },
        InputDecl { name: "failed_engine", unit: "-", default: 0.0 },
    ];
    const CHANNELS: &'static [ChannelDecl<AirframeEval>] = &[
        ChannelDecl { name: "lift", unit: "N", get: |e| e.lift },
        ChannelDecl { name: "load_factor", unit: "g", get: |e| e.load_factor() },
        ChannelDecl { name: "pitch", unit: "deg", get: |e| e.pitch.to_degrees() },
        ChannelDecl { name: "pitch_rate", unit: "deg/s", get: |e| e.pitch_rate.to_degrees() },
        ChannelDecl { name: "pitch_acceleration", unit: "deg/s^2", get: |e| e.pitch_accel.to_degrees() },
        ChannelDecl { name: "alpha", unit: "deg", get: |e| e.alpha.to_degrees() },
        ChannelDecl { name: "airspeed", unit: "m/s", get: |e| e.airspeed },
        ChannelDecl { name: "drag", unit: "N", get: |e| e.drag },
        ChannelDecl { name: "thrust", unit: "N", get: |e| e.thrust },
        ChannelDecl { name: "aero_moment", unit: "N*m", get: |e| e.aero_moment },
        ChannelDecl { name: "height", unit: "m", get: |e| e.height },
    ];
    const ENERGY: &'static [EnergyDecl] = super::aircraft::EXTERNAL_WORK;
    fn power(e: &AirframeEval, out: &mut [f64]) {
        out[0] = e.external_power;
    }
}

/// The body-to-earth rotation for pitch θ (nose up), about the y axis.
#[inline]
fn pitch_rotation(theta: f64) -> Rotation3<f64> {
    let (s, c) = theta.sin_cos();
    Rotation3::from_matrix_unchecked(nalgebra::Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c))
}

impl LongitudinalModel {
    /// The aerodynamic data, if any.
    pub fn aero_params(&self) -> Option<&AeroParams> {
        self.aero.as_ref().map(|a| a.params())
    }
    pub fn engine_count(&self) -> usize {
        self.engines.len()
    }

    /// The body motion at state `x` (its own slice).
    #[inline]
    pub fn motion(&self, x: &[f64]) -> BodyMotion {
        BodyMotion {
            position: Vector3::new(x[0], 0.0, x[1]),
            velocity: Vector3::new(x[2], 0.0, x[3]),
            attitude: pitch_rotation(x[state::THETA]),
            rate: Vector3::new(0.0, x[state::Q], 0.0),
            rotates: true,
        }
    }

    /// Derivatives of `[x, z, u, w, θ, q]` given the gear's force and pitching moment about
    /// the CG (earth axes), the inputs and the whole aircraft's weight (for prescribed lift).
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    pub fn derivatives(
        &self,
        x: &[f64],
        body: &BodyMotion,
        gear_force: &Vector3<f64>,
        gear_moment: f64,
        u: &AirframeInputs,
        weight: f64,
        d: &mut [f64],
        e: &mut AirframeEval,
    ) {
        let (vx, vz, q) = (x[2], x[3], x[state::Q]);
        let mut f = *gear_force;
        let mut m_ext = 0.0;
        let mut f_ext = Vector3::zeros();
        let v = (vx * vx + vz * vz).sqrt();
        e.airspeed = v;
        e.pitch = x[state::THETA];
        e.pitch_rate = q;
        e.lift_factor = u.lift_factor;
        let theta = x[state::THETA];
        // Flight-path angle (climb positive) and angle of attack.
        let gamma = if v > 0.0 { (-vz).atan2(vx) } else { 0.0 };
        e.alpha = theta - gamma;
        if let Some(a) = &self.aero {
            let arm = body.direction(&self.aero_arm);
            e.height = -(x[1] + arm.z);
            let fs = FlightState { airspeed: v, alpha: e.alpha, pitch_rate: q, height: e.height, elevator: u.elevator, spoiler: u.spoiler };
            let af = a.forces(&fs);
            let lift = if self.lift == LiftModel::Aerodynamic { af.lift } else { 0.0 };
            // Drag against the velocity, lift normal to it in the plane of symmetry, upward.
            let (ux, uz) = if v > 0.0 { (vx / v, vz / v) } else { (1.0, 0.0) };
            let fa = Vector3::new(-af.drag * ux + lift * uz, 0.0, -af.drag * uz - lift * ux);
            let m = af.moment + (arm.z * fa.x - arm.x * fa.z);
            f_ext += fa;
            m_ext += m;
            e.lift = lift;
            e.drag = af.drag;
            e.aero_moment = m;
        } else {
            e.height = -x[1];
        }
        e.thrust = 0.0;
        for (k, (eng, arm, axis)) in self.engines.iter().enumerate() {
            let t = eng.thrust_unless_failed(k + 1, u.failed_engine, v, u.throttle, u.reverse);
            let ft = body.direction(axis) * t;
            let r = body.direction(arm);
            f_ext += ft;
            m_ext += r.z * ft.x - r.x * ft.z;
            e.thrust += t;
        }
        if self.lift == LiftModel::Prescribed {
            let l = u.lift_factor * weight;
            f_ext.z -= l;
            e.lift = l;
        }
        f += f_ext;
        d[0] = vx;
        d[1] = vz;
        d[2] = f.x / self.mass;
        d[3] = super::G + f.z / self.mass;
        d[state::THETA] = q;
        d[state::Q] = (gear_moment + m_ext) / self.pitch_inertia;
        e.accel_x = d[2];
        e.accel_z = d[3];
        e.pitch_accel = d[state::Q];
        e.external_power = f_ext.x * vx + f_ext.z * vz + m_ext * q;
    }

    /// Kinetic and potential energy of the rigid body (J), potential datum z = 0.
    pub fn mechanical_energy(&self, x: &[f64]) -> f64 {
        0.5 * self.mass * (x[2] * x[2] + x[3] * x[3]) + 0.5 * self.pitch_inertia * x[state::Q].powi(2) - self.mass * super::G * x[1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(lift: LiftModel) -> LongitudinalModel {
        Longitudinal {
            mass: 60e3,
            pitch_inertia: 3e6,
            cg: [10.0, 0.0, 1.0],
            lift,
            aero: None,
            engines: vec![],
            modes: vec![],
            source: String::new(),
        }
        .build()
    }

    /// With no aerodynamics and no gear the body falls at g and keeps its pitch rate; with
    /// lift prescribed equal to its weight it keeps its sink rate.
    #[test]
    fn free_body_and_prescribed_lift() {
        let b = body(LiftModel::Prescribed);
        let x = [0.0, -5.0, 70.0, 3.0, 0.05, 0.02];
        let m = b.motion(&x);
        let mut d = [0.0; 6];
        let mut e = AirframeEval::default();
        let u = AirframeInputs { lift_factor: 0.0, ..Default::default() };
        b.derivatives(&x, &m, &Vector3::zeros(), 0.0, &u, 60e3 * super::super::G, &mut d, &mut e);
        assert_eq!(d, [70.0, 3.0, 0.0, super::super::G, 0.02, 0.0]);
        let u = AirframeInputs { lift_factor: 1.0, ..Default::default() };
        b.derivatives(&x, &m, &Vector3::zeros(), 0.0, &u, 60e3 * super::super::G, &mut d, &mut e);
        assert!(d[3].abs() < 1e-12);
        assert!((e.external_power + 60e3 * super::super::G * 3.0).abs() < 1e-6);
    }

    /// Pitch θ nose-up turns the body x axis upward (earth z down); the rotation is
    /// nalgebra's about y.
    #[test]
    fn nose_up_attitude() {
        let r = pitch_rotation(0.3);
        assert!((r.matrix() - Rotation3::from_axis_angle(&Vector3::y_axis(), 0.3).matrix()).amax() < 1e-15);
        let b = body(LiftModel::Prescribed);
        let m = b.motion(&[0.0, 0.0, 0.0, 0.0, 0.1, 0.0]);
        let xb = m.direction(&Vector3::x());
        assert!((xb.x - 0.1f64.cos()).abs() < 1e-15 && (xb.z + 0.1f64.sin()).abs() < 1e-15);
    }
}
