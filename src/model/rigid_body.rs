//! The whole aircraft as a full 6-DOF rigid body (`kind = "rigid_body"`): translation in
//! earth axes, attitude by a unit quaternion (free of the Euler angles' singularity), body
//! rates with the full inertia tensor, for asymmetric landings — roll at touchdown, drift,
//! sideslip.
//!
//! States: `[x, z, u, w, y, v, q0, q1, q2, q3, p, q, r]` — the CG's position and velocity
//! in earth axes (x forward, y right, z down; the first four in the same places as the
//! other airframes'), the body-to-earth quaternion (scalar first) and the body rates
//! (roll, pitch, yaw; body axes x forward, y right, z down). Equations:
//!
//! m·v̇ = ΣF + m·g,  q̇ = ½·q ⊗ (0, ω),  I·ω̇ = ΣM − ω × I·ω
//!
//! with the forces in earth axes and the moments about the CG in body axes: the legs' (each
//! taken at its axle, as in [`super::longitudinal`]), the aerodynamics (longitudinal as
//! there, plus side force, rolling and yawing moments from sideslip, roll and yaw rate,
//! aileron and rudder), the engines and prescribed lift. The quaternion is normalised where
//! it is read; its derivative keeps the norm to integration accuracy.
//!
//! Energy: external work F·v + M·ω of the aerodynamics, thrust and prescribed lift.

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use super::aero::{Aero, AeroParams, FlightState};
use super::aircraft::{AirframeEval, AirframeInputs, BodyMotion};
use super::engine::{Engine, EngineParams};
use super::longitudinal::LiftModel;
use super::{ChannelDecl, Checks, EnergyDecl, InputDecl, StateDecl, Subsystem};

/// The inertia tensor about the CG in body axes (kg·m²); products of inertia are the
/// integrals ∫xy dm etc., so the tensor's off-diagonal terms are their negatives.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inertia {
    pub xx: f64,
    pub yy: f64,
    pub zz: f64,
    #[serde(default)]
    pub xy: f64,
    #[serde(default)]
    pub xz: f64,
    #[serde(default)]
    pub yz: f64,
}

impl Inertia {
    pub fn tensor(&self) -> Matrix3<f64> {
        Matrix3::new(self.xx, -self.xy, -self.xz, -self.xy, self.yy, -self.yz, -self.xz, -self.yz, self.zz)
    }
}

/// The 6-DOF aircraft in the aircraft file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidBody {
    /// Mass of the aircraft less its legs' unsprung masses (kg).
    pub mass: f64,
    pub inertia: Inertia,
    /// CG position in the aircraft's axes (m; x forward, y right, z down).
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
    #[serde(default)]
    pub source: String,
}

impl super::NumberFields for RigidBody {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        match path {
            "mass" => Some(&mut self.mass),
            "inertia.xx" => Some(&mut self.inertia.xx),
            "inertia.yy" => Some(&mut self.inertia.yy),
            "inertia.zz" => Some(&mut self.inertia.zz),
            "inertia.xz" => Some(&mut self.inertia.xz),
            _ => super::airframe::whole_aircraft_number(&mut self.cg, self.aero.as_mut(), path),
        }
    }
}

/// Offsets of the states after the four all airframes share.
pub mod state {
    pub const Y: usize = 4;
    pub const V: usize = 5;
    pub const Q0: usize = 6;
    pub const P: usize = 10;
    pub const Q: usize = 11;
    pub const R: usize = 12;
    pub const LEN: usize = 13;
}

/// The built 6-DOF airframe.
#[derive(Debug, Clone)]
pub struct RigidBodyModel {
    pub mass: f64,
    pub inertia: Matrix3<f64>,
    inv_inertia: Matrix3<f64>,
    pub cg: Vector3<f64>,
    pub lift: LiftModel,
    aero: Option<Aero>,
    aero_arm: Vector3<f64>,
    engines: Vec<(Engine, Vector3<f64>, Vector3<f64>)>,
}

impl RigidBody {
    pub fn check(&self, c: &mut Checks) {
        c.positive("mass", self.mass);
        let i = &self.inertia;
        c.positive("inertia.xx", i.xx);
        c.positive("inertia.yy", i.yy);
        c.positive("inertia.zz", i.zz);
        for (n, v) in [("inertia.xy", i.xy), ("inertia.xz", i.xz), ("inertia.yz", i.yz)] {
            c.finite(n, v);
        }
        let t = i.tensor();
        let ok = t.symmetric_eigenvalues().iter().all(|e| *e > 0.0);
        c.rule(
            ok && i.xx + i.yy >= i.zz && i.yy + i.zz >= i.xx && i.zz + i.xx >= i.yy,
            "inertia",
            format!("{:?}", [i.xx, i.yy, i.zz, i.xy, i.xz, i.yz]),
            "must be a physical inertia tensor: positive definite, each moment at most the sum of the other two",
        );
        super::airframe::check_whole_aircraft(&self.cg, self.lift, self.aero.as_ref(), &self.engines, c);
        for (i, m) in self.modes.iter().enumerate() {
            m.check(c, &format!("modes[{i}]"));
        }
    }

    pub fn build(&self) -> RigidBodyModel {
        let super::airframe::WholeAircraftLoads { cg, aero, aero_arm, engines } =
            super::airframe::build_whole_aircraft(&self.cg, self.aero.as_ref(), &self.engines);
        let inertia = self.inertia.tensor();
        RigidBodyModel {
            mass: self.mass,
            inertia,
            inv_inertia: inertia.try_inverse().expect("checked positive definite"),
            cg,
            lift: self.lift,
            aero,
            aero_arm,
            engines,
        }
    }
}

impl Subsystem for RigidBodyModel {
    type Eval = AirframeEval;
    const STATES: &'static [StateDecl] = &[
        StateDecl { name: "x", unit: "m" },
        StateDecl { name: "z", unit: "m" },
        StateDecl { name: "u", unit: "m/s" },
        StateDecl { name: "w", unit: "m/s" },
        StateDecl { name: "y", unit: "m" },
        StateDecl { name: "v", unit: "m/s" },
        StateDecl { name: "q0", unit: "-" },
        StateDecl { name: "q1", unit: "-" },
        StateDecl { name: "q2", unit: "-" },
        StateDecl { name: "q3", unit: "-" },
        StateDecl { name: "p", unit: "rad/s" },
        StateDecl { name: "q", unit: "rad/s" },
        StateDecl { name: "r", unit: "rad/s" },
    ];
    const INPUTS: &'static [InputDecl] = &[
        InputDecl { name: "lift_factor", unit: "-", default: 1.0 },
        InputDecl { name: "elevator", unit: "rad", default: 0.0 },
        InputDecl { name: "throttle", unit: "-", default: 0.0 },
        InputDecl { name: "spoiler", unit: "-", default: 0.0 },
        InputDecl { name: "reverse", unit: "-", default: 0.0 },
        InputDecl { name: "failed_engine", unit: "-", default: 0.0 },
        InputDecl { name: "aileron", unit: "rad", default: 0.0 },
        InputDecl { name: "rudder", unit: "rad", default: 0.0 },
    ];
    const CHANNELS: &'static [ChannelDecl<AirframeEval>] = &[
        ChannelDecl { name: "lift", unit: "N", get: |e| e.lift },
        ChannelDecl { name: "load_factor", unit: "g", get: |e| e.load_factor() },
        ChannelDecl { name: "roll", unit: "deg", get: |e| RigidBodyModel::euler_of(e.quaternion).0.to_degrees() },
        ChannelDecl { name: "pitch", unit: "deg", get: |e| RigidBodyModel::euler_of(e.quaternion).1.to_degrees() },
        ChannelDecl { name: "heading", unit: "deg", get: |e| RigidBodyModel::euler_of(e.quaternion).2.to_degrees() },
        ChannelDecl { name: "roll_rate", unit: "deg/s", get: |e| e.roll_rate.to_degrees() },
        ChannelDecl { name: "pitch_rate", unit: "deg/s", get: |e| e.pitch_rate.to_degrees() },
        ChannelDecl { name: "yaw_rate", unit: "deg/s", get: |e| e.yaw_rate.to_degrees() },
        ChannelDecl { name: "pitch_acceleration", unit: "deg/s^2", get: |e| e.pitch_accel.to_degrees() },
        ChannelDecl { name: "alpha", unit: "deg", get: |e| e.alpha.to_degrees() },
        ChannelDecl { name: "sideslip", unit: "deg", get: |e| e.sideslip.to_degrees() },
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

/// The unit quaternion of a state slice.
#[inline]
fn attitude(x: &[f64]) -> UnitQuaternion<f64> {
    let q = state::Q0;
    UnitQuaternion::from_quaternion(Quaternion::new(x[q], x[q + 1], x[q + 2], x[q + 3]))
}

impl RigidBodyModel {
    /// The inverse of the inertia tensor (body axes).
    pub fn inverse_inertia(&self) -> &Matrix3<f64> {
        &self.inv_inertia
    }

    pub fn aero_params(&self) -> Option<&AeroParams> {
        self.aero.as_ref().map(|a| a.params())
    }
    pub fn engine_count(&self) -> usize {
        self.engines.len()
    }

    #[inline]
    pub fn motion(&self, x: &[f64]) -> BodyMotion {
        let att = attitude(x).to_rotation_matrix();
        let w_b = Vector3::new(x[state::P], x[state::Q], x[state::R]);
        BodyMotion {
            position: Vector3::new(x[0], x[state::Y], x[1]),
            velocity: Vector3::new(x[2], x[state::V], x[3]),
            attitude: att,
            rate: att * w_b,
            rotates: true,
        }
    }

    /// Writes an attitude given by roll φ, pitch θ and heading ψ (rad; the aerospace
    /// z-y-x sequence) into the state slice.
    pub fn set_attitude(x: &mut [f64], roll: f64, pitch: f64, heading: f64) {
        let q = UnitQuaternion::from_euler_angles(roll, pitch, heading);
        let c = q.quaternion().coords;
        // nalgebra stores (i, j, k, w).
        x[state::Q0..state::Q0 + 4].copy_from_slice(&[c[3], c[0], c[1], c[2]]);
    }

    /// Roll, pitch and heading of the state (rad).
    pub fn euler_angles(x: &[f64]) -> (f64, f64, f64) {
        attitude(x).euler_angles()
    }

    /// Roll, pitch and heading (rad) of a quaternion (scalar first).
    pub fn euler_of(q: [f64; 4]) -> (f64, f64, f64) {
        UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])).euler_angles()
    }

    /// The aerodynamic, engine and prescribed-lift loads on the body moving with body
    /// velocity `v_b`, rate `w_b` (body axes) and attitude `r`: the force in earth axes and
    /// the moment about the CG in body axes. Fills the eval's air data and loads.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn external_loads(
        &self,
        z: f64,
        r: &Rotation3<f64>,
        v_b: &Vector3<f64>,
        w_b: &Vector3<f64>,
        u: &AirframeInputs,
        weight: f64,
        e: &mut AirframeEval,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let speed = v_b.norm();
        (e.roll_rate, e.pitch_rate, e.yaw_rate) = (w_b.x, w_b.y, w_b.z);
        e.airspeed = speed;
        e.lift_factor = u.lift_factor;
        let alpha = if speed > 0.0 { v_b.z.atan2(v_b.x) } else { 0.0 };
        let sin_beta = if speed > 0.0 { (v_b.y / speed).clamp(-1.0, 1.0) } else { 0.0 };
        let beta = sin_beta.asin();
        (e.alpha, e.sideslip) = (alpha, beta);
        // External forces in body axes and moments about the CG in body axes.
        let mut f_b = Vector3::zeros();
        let mut m_b = Vector3::zeros();
        if let Some(a) = &self.aero {
            let arm_e = r * self.aero_arm;
            e.height = -(z + arm_e.z);
            let fs = FlightState { airspeed: speed, alpha, pitch_rate: w_b.y, height: e.height, elevator: u.elevator, spoiler: u.spoiler };
            let af = a.forces(&fs);
            let lat = a.lateral(speed, beta, w_b.x, w_b.z, u.aileron, u.rudder);
            let lift = if self.lift == LiftModel::Aerodynamic { af.lift } else { 0.0 };
            // The wind axes' directions from the velocity itself (cos α = u/√(u² + w²),
            // cos β = √(u² + w²)/V): the same angles, without four trigonometric calls.
            let uw = (v_b.x * v_b.x + v_b.z * v_b.z).sqrt();
            let (ca, sa) = if uw > 0.0 { (v_b.x / uw, v_b.z / uw) } else { (1.0, 0.0) };
            let cb = if speed > 0.0 { uw / speed } else { 1.0 };
            let sb = sin_beta;
            let (dr, y) = (af.drag, lat.side_force);
            let fa = Vector3::new(-dr * ca * cb - y * ca * sb + lift * sa, -dr * sb + y * cb, -dr * sa * cb - y * sa * sb - lift * ca);
            let m = Vector3::new(lat.roll_moment, af.moment, lat.yaw_moment) + self.aero_arm.cross(&fa);
            f_b += fa;
            m_b += m;
            e.lift = lift;
            e.drag = af.drag;
            e.aero_moment = m.y;
        } else {
            e.height = -z;
        }
        e.thrust = 0.0;
        for (k, (eng, arm, axis)) in self.engines.iter().enumerate() {
            let t = eng.thrust_unless_failed(k + 1, u.failed_engine, speed, u.throttle, u.reverse);
            let ft = axis * t;
            f_b += ft;
            m_b += arm.cross(&ft);
            e.thrust += t;
        }
        let mut f_ext = r * f_b;
        if self.lift == LiftModel::Prescribed {
            let l = u.lift_factor * weight;
            f_ext.z -= l;
            e.lift = l;
        }
        (f_ext, m_b)
    }

    /// Derivatives given the gear's force (earth axes) and moment about the CG (earth axes).
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    pub fn derivatives(
        &self,
        x: &[f64],
        body: &BodyMotion,
        gear_force: &Vector3<f64>,
        gear_moment: &Vector3<f64>,
        u: &AirframeInputs,
        weight: f64,
        d: &mut [f64],
        e: &mut AirframeEval,
    ) {
        let r = &body.attitude;
        let v_e = body.velocity;
        let w_b = Vector3::new(x[state::P], x[state::Q], x[state::R]);
        let q = state::Q0;
        e.quaternion = [x[q], x[q + 1], x[q + 2], x[q + 3]];
        let (f_ext, m_b) = self.external_loads(x[1], r, &(r.transpose() * v_e), &w_b, u, weight, e);
        let f = gear_force + f_ext;
        let m_total = r.transpose() * gear_moment + m_b;
        d[0] = v_e.x;
        d[1] = v_e.z;
        d[2] = f.x / self.mass;
        d[3] = super::G + f.z / self.mass;
        d[state::Y] = v_e.y;
        d[state::V] = f.y / self.mass;
        // q̇ = ½ q ⊗ (0, ω), on the stored (not renormalised) quaternion.
        let q = state::Q0;
        let (q0, q1, q2, q3) = (x[q], x[q + 1], x[q + 2], x[q + 3]);
        d[q] = -0.5 * (q1 * w_b.x + q2 * w_b.y + q3 * w_b.z);
        d[q + 1] = 0.5 * (q0 * w_b.x + q2 * w_b.z - q3 * w_b.y);
        d[q + 2] = 0.5 * (q0 * w_b.y + q3 * w_b.x - q1 * w_b.z);
        d[q + 3] = 0.5 * (q0 * w_b.z + q1 * w_b.y - q2 * w_b.x);
        let w_dot = self.inv_inertia * (m_total - w_b.cross(&(self.inertia * w_b)));
        d[state::P] = w_dot.x;
        d[state::Q] = w_dot.y;
        d[state::R] = w_dot.z;
        e.accel_x = d[2];
        e.accel_z = d[3];
        e.pitch_accel = w_dot.y;
        e.external_power = f_ext.dot(&v_e) + m_b.dot(&w_b);
    }

    /// Kinetic and potential energy of the rigid body (J), potential datum z = 0.
    pub fn mechanical_energy(&self, x: &[f64]) -> f64 {
        let w_b = Vector3::new(x[state::P], x[state::Q], x[state::R]);
        let v2 = x[2] * x[2] + x[3] * x[3] + x[state::V] * x[state::V];
        0.5 * self.mass * v2 + 0.5 * w_b.dot(&(self.inertia * w_b)) - self.mass * super::G * x[1]
    }

    /// Angular momentum of the rigid body about its CG, earth axes (kg·m²/s).
    pub fn angular_momentum(&self, x: &[f64]) -> Vector3<f64> {
        let w_b = Vector3::new(x[state::P], x[state::Q], x[state::R]);
        attitude(x) * (self.inertia * w_b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quaternion written from Euler angles reads back the same angles, and turns the
    /// body x axis nose-up for a positive pitch.
    #[test]
    fn attitude_round_trip() {
        let mut x = vec![0.0; state::LEN];
        RigidBodyModel::set_attitude(&mut x, 0.1, 0.2, -0.3);
        let (r, p, h) = RigidBodyModel::euler_angles(&x);
        assert!((r - 0.1).abs() < 1e-14 && (p - 0.2).abs() < 1e-14 && (h + 0.3).abs() < 1e-14);
        RigidBodyModel::set_attitude(&mut x, 0.0, 0.1, 0.0);
        let b = RigidBody {
            mass: 1.0,
            inertia: Inertia { xx: 1.0, yy: 1.0, zz: 1.0, xy: 0.0, xz: 0.0, yz: 0.0 },
            cg: [0.0; 3],
            lift: LiftModel::Prescribed,
            aero: None,
            engines: vec![],
            modes: vec![],
            source: String::new(),
        }
        .build();
        let m = b.motion(&x);
        let xb = m.direction(&Vector3::x());
        assert!((xb.z + 0.1f64.sin()).abs() < 1e-15);
    }

    /// A torque-free body with three different moments of inertia and a product of
    /// inertia, tumbling about all three axes near its unstable intermediate axis, keeps
    /// its angular momentum vector (earth axes) and its rotational kinetic energy to 1e-9
    /// over 20 s (Euler's equations with the quaternion, Dormand–Prince at 1e-12), and its
    /// quaternion keeps unit norm to 1e-9.
    #[test]
    fn torque_free_body_keeps_angular_momentum_and_energy() {
        use crate::integrate::{AdaptiveOptions, Dopri5, NoEvents, OdeSystem, StepOutcome};
        let body = RigidBody {
            mass: 1000.0,
            inertia: Inertia { xx: 1.0e3, yy: 2.5e3, zz: 3.2e3, xy: 0.0, xz: 150.0, yz: 0.0 },
            cg: [0.0; 3],
            lift: LiftModel::Prescribed,
            aero: None,
            engines: vec![],
            modes: vec![],
            source: String::new(),
        }
        .build();
        struct Free(RigidBodyModel);
        impl OdeSystem for Free {
            fn dim(&self) -> usize {
                state::LEN
            }
            fn rhs(&mut self, _t: f64, x: &[f64], d: &mut [f64]) {
                let m = self.0.motion(x);
                let u = AirframeInputs::default();
                let mut e = AirframeEval::default();
                self.0.derivatives(x, &m, &Vector3::zeros(), &Vector3::zeros(), &u, 0.0, d, &mut e);
            }
        }
        let mut x = vec![0.0; state::LEN];
        RigidBodyModel::set_attitude(&mut x, 0.3, -0.2, 1.0);
        x[state::P] = 0.05;
        x[state::Q] = 2.0;
        x[state::R] = -0.1;
        let energy = |x: &[f64]| {
            let w = Vector3::new(x[state::P], x[state::Q], x[state::R]);
            0.5 * w.dot(&(body.inertia * w))
        };
        let (h0, e0) = (body.angular_momentum(&x), energy(&x));
        let mut sys = Free(body.clone());
        let mut d = Dopri5::new(state::LEN, AdaptiveOptions { rtol: 1e-12, atol: 1e-12, ..Default::default() });
        d.init(&mut sys, &mut NoEvents, 0.0, &x, 20.0);
        let mut q_min = f64::INFINITY;
        while d.step(&mut sys, &mut NoEvents).unwrap() != StepOutcome::Finished {
            q_min = q_min.min(d.state()[state::Q]);
        }
        let x1 = d.state();
        let (h1, e1) = (body.angular_momentum(x1), energy(x1));
        assert!((h1 - h0).norm() < 1e-9 * h0.norm(), "H {h0:?} → {h1:?}");
        assert!((e1 - e0).abs() < 1e-9 * e0, "T {e0} → {e1}");
        let n: f64 = x1[state::Q0..state::Q0 + 4].iter().map(|v| v * v).sum();
        assert!((n.sqrt() - 1.0).abs() < 1e-9, "|q| = {}", n.sqrt());
        // It did tumble: the spin about the intermediate axis reversed.
        assert!(q_min < -1.0, "q never reversed: min {q_min}");
    }
}
