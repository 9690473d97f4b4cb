//! The whole aircraft as a 5-DOF rigid body with roll locked (`kind = "five_dof"`): the
//! seed package's low-speed ground-handling model (taxi, turns, steering), in which the
//! aircraft translates in three directions, pitches and yaws, and the rolling moments of
//! the gear and the aerodynamics are carried by the roll constraint.
//!
//! States: `[x, z, u, w, y, v, θ, ψ, θ̇, ψ̇]` — the CG's position and velocity in earth
//! axes as the 6-DOF body's ([`super::rigid_body`]; the first six in the same places),
//! pitch θ and heading ψ (roll φ ≡ 0) and their rates. The body rates are
//!
//! ω_b = J(θ)·(θ̇, ψ̇),  J = [[0, −sin θ], [1, 0], [0, cos θ]]
//!
//! (so the body pitch rate q is θ̇ exactly). The rotational equations are Euler's,
//! projected on the two free directions (Lagrange's equations for the constrained body):
//!
//! (Jᵀ I J)·(θ̈, ψ̈) = Jᵀ·(M − ω × I ω − I·J̇·(θ̇, ψ̇))
//!
//! with M the moment about the CG of the legs, the aerodynamics and the engines. The
//! constraint moment is along the horizontal roll axis, does no work (ω is always in J's
//! span), and is an output channel (`aircraft.roll_constraint_moment`): the rolling moment
//! the locked roll freedom absorbs. Valid away from θ = ±90°, where J loses rank.
//!
//! The loads are the 6-DOF body's, computed by the same code, so a symmetric case gives
//! the 3-DOF model's answer and a yawing one the 6-DOF model's with roll held.

use nalgebra::{UnitQuaternion, Vector3};

use super::aircraft::{AirframeEval, AirframeInputs, BodyMotion};
use super::rigid_body::{RigidBody, RigidBodyModel};
use super::{ChannelDecl, EnergyDecl, InputDecl, StateDecl, Subsystem};

/// Offsets of the states after the four all airframes share (y and v where the 6-DOF body
/// has them).
pub mod state {
    pub use crate::model::rigid_body::state::{V, Y};
    pub const THETA: usize = 6;
    pub const PSI: usize = 7;
    pub const Q: usize = 8;
    pub const PSI_RATE: usize = 9;
    pub const LEN: usize = 10;
}

/// The built 5-DOF airframe: the rigid body's mass, inertia and loads with roll held.
#[derive(Debug, Clone)]
pub struct FiveDofModel {
    pub body: RigidBodyModel,
}

impl RigidBody {
    /// The 5-DOF airframe of the same aircraft data.
    pub fn build_five_dof(&self) -> FiveDofModel {
        FiveDofModel { body: self.build() }
    }
}

impl Subsystem for FiveDofModel {
    type Eval = AirframeEval;
    const STATES: &'static [StateDecl] = &[
        StateDecl { name: "x", unit: "m" },
        StateDecl { name: "z", unit: "m" },
        StateDecl { name: "u", unit: "m/s" },
        StateDecl { name: "w", unit: "m/s" },
        StateDecl { name: "y", unit: "m" },
        StateDecl { name: "v", unit: "m/s" },
        StateDecl { name: "theta", unit: "rad" },
        StateDecl { name: "psi", unit: "rad" },
        StateDecl { name: "q", unit: "rad/s" },
        StateDecl { name: "psi_rate", unit: "rad/s" },
    ];
    const INPUTS: &'static [InputDecl] = RigidBodyModel::INPUTS;
    const CHANNELS: &'static [ChannelDecl<AirframeEval>] = RigidBodyModel::CHANNELS;
    const ENERGY: &'static [EnergyDecl] = super::aircraft::EXTERNAL_WORK;
    fn power(e: &AirframeEval, out: &mut [f64]) {
        out[0] = e.external_power;
    }
}

/// The channel only the 5-DOF airframe has, declared beside the rigid body's.
pub struct RollConstraint;

impl Subsystem for RollConstraint {
    type Eval = AirframeEval;
    const CHANNELS: &'static [ChannelDecl<AirframeEval>] =
        &[ChannelDecl { name: "roll_constraint_moment", unit: "N*m", get: |e| e.constraint_moment }];
}

/// Body rates (body axes) of pitch θ with pitch and heading rates θ̇, ψ̇.
#[inline]
fn body_rates(theta: f64, theta_rate: f64, psi_rate: f64) -> Vector3<f64> {
    let (s, c) = theta.sin_cos();
    Vector3::new(-psi_rate * s, theta_rate, psi_rate * c)
}

impl FiveDofModel {
    /// The pitch and yaw accelerations (θ̈, ψ̈) a body-axes moment `m_b` gives at pitch θ:
    /// Euler's equations projected on J's columns j₁ = (0, 1, 0) and j₂ = (−sθ, 0, cθ),
    /// linear in the moment (the derivatives' and a further gear load's).
    pub fn euler_response(&self, theta: f64, m_b: &Vector3<f64>) -> (f64, f64) {
        let (s, c) = theta.sin_cos();
        let i = &self.body.inertia;
        let (j1, j2) = (Vector3::y(), Vector3::new(-s, 0.0, c));
        let (ij1, ij2) = (i * j1, i * j2);
        let (g11, g12, g22) = (j1.dot(&ij1), j1.dot(&ij2), j2.dot(&ij2));
        let (b1, b2) = (j1.dot(m_b), j2.dot(m_b));
        let det = g11 * g22 - g12 * g12;
        ((g22 * b1 - g12 * b2) / det, (g11 * b2 - g12 * b1) / det)
    }

    /// The angular acceleration (body axes) a further body-axes moment `m_b` adds at pitch θ.
    pub fn angular_response(&self, theta: f64, m_b: &Vector3<f64>) -> Vector3<f64> {
        let (theta_acc, psi_acc) = self.euler_response(theta, m_b);
        let (s, c) = theta.sin_cos();
        Vector3::y() * theta_acc + Vector3::new(-s, 0.0, c) * psi_acc
    }

    /// The angular acceleration in body axes from the derivatives `d` at state `x`.
    pub fn angular_acceleration(&self, x: &[f64], d: &[f64]) -> Vector3<f64> {
        let (theta, theta_rate, psi_rate) = (x[state::THETA], x[state::Q], x[state::PSI_RATE]);
        let (s, c) = theta.sin_cos();
        let jdot_qdot = Vector3::new(-c * theta_rate * psi_rate, 0.0, -s * theta_rate * psi_rate);
        Vector3::y() * d[state::Q] + Vector3::new(-s, 0.0, c) * d[state::PSI_RATE] + jdot_qdot
    }

    #[inline]
    pub fn motion(&self, x: &[f64]) -> BodyMotion {
        let att = UnitQuaternion::from_euler_angles(0.0, x[state::THETA], x[state::PSI]).to_rotation_matrix();
        let w_b = body_rates(x[state::THETA], x[state::Q], x[state::PSI_RATE]);
        BodyMotion {
            position: Vector3::new(x[0], x[state::Y], x[1]),
            velocity: Vector3::new(x[2], x[state::V], x[3]),
            attitude: att,
            rate: att * w_b,
            rotates: true,
        }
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
        let b = &self.body;
        let r = &body.attitude;
        let v_e = body.velocity;
        let (theta, theta_rate, psi_rate) = (x[state::THETA], x[state::Q], x[state::PSI_RATE]);
        let w_b = body_rates(theta, theta_rate, psi_rate);
        // The attitude quaternion (scalar first) of φ = 0, for the attitude channels.
        let ((st2, ct2), (sp2, cp2)) = ((0.5 * theta).sin_cos(), (0.5 * x[state::PSI]).sin_cos());
        e.quaternion = [ct2 * cp2, -st2 * sp2, st2 * cp2, ct2 * sp2];
        let (f_ext, m_b) = b.external_loads(x[1], r, &(r.transpose() * v_e), &w_b, u, weight, e);
        let f = gear_force + f_ext;
        let m = r.transpose() * gear_moment + m_b;
        d[0] = v_e.x;
        d[1] = v_e.z;
        d[2] = f.x / b.mass;
        d[3] = super::G + f.z / b.mass;
        d[state::Y] = v_e.y;
        d[state::V] = f.y / b.mass;
        // Euler's equations projected on J's columns, with J̇·q̇ on the other side.
        let (s, c) = theta.sin_cos();
        let i = &b.inertia;
        let jdot_qdot = Vector3::new(-c * theta_rate * psi_rate, 0.0, -s * theta_rate * psi_rate);
        let (theta_acc, psi_acc) = self.euler_response(theta, &(m - w_b.cross(&(i * w_b)) - i * jdot_qdot));
        d[state::THETA] = theta_rate;
        d[state::PSI] = psi_rate;
        d[state::Q] = theta_acc;
        d[state::PSI_RATE] = psi_acc;
        // The constraint's moment: what Euler's equations need beyond M, along the roll axis
        // (cθ, 0, sθ) that J's columns leave out.
        let w_dot = self.angular_acceleration(x, d);
        let lambda = i * w_dot + w_b.cross(&(i * w_b)) - m;
        e.constraint_moment = lambda.dot(&Vector3::new(c, 0.0, s));
        e.accel_x = d[2];
        e.accel_z = d[3];
        e.pitch_accel = theta_acc;
        e.external_power = f_ext.dot(&v_e) + m_b.dot(&w_b);
    }

    /// Kinetic and potential energy (J), potential datum z = 0.
    pub fn mechanical_energy(&self, x: &[f64]) -> f64 {
        let w_b = body_rates(x[state::THETA], x[state::Q], x[state::PSI_RATE]);
        let v2 = x[2] * x[2] + x[3] * x[3] + x[state::V] * x[state::V];
        0.5 * self.body.mass * v2 + 0.5 * w_b.dot(&(self.body.inertia * w_b)) - self.body.mass * super::G * x[1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::longitudinal::LiftModel;
    use crate::model::rigid_body::Inertia;

    fn body(xz: f64) -> FiveDofModel {
        RigidBody {
            mass: 1000.0,
            inertia: Inertia { xx: 1.0e3, yy: 2.5e3, zz: 3.2e3, xy: 0.0, xz, yz: 0.0 },
            cg: [0.0; 3],
            lift: LiftModel::Prescribed,
            aero: None,
            engines: vec![],
            modes: vec![],
            source: String::new(),
        }
        .build_five_dof()
    }

    fn accelerations(b: &FiveDofModel, x: &[f64], moment_b: Vector3<f64>) -> (Vec<f64>, AirframeEval) {
        let m = b.motion(x);
        let mut d = vec![0.0; state::LEN];
        let mut e = AirframeEval::default();
        b.derivatives(x, &m, &Vector3::zeros(), &(m.attitude * moment_b), &AirframeInputs::default(), 0.0, &mut d, &mut e);
        (d, e)
    }

    /// Level, at rest: a yawing moment N gives ψ̈ = N/I_zz, a pitching moment M gives
    /// θ̈ = M/I_yy, and a rolling moment moves nothing — the constraint carries it all
    /// (closed forms of the projected Euler equations at θ = 0). With a product of inertia
    /// I_xz the yaw acceleration is still N/I_zz, and the constraint carries the roll
    /// moment −I_xz·ψ̈ that the product couples in.
    #[test]
    fn level_body_responds_to_pitch_and_yaw_and_the_constraint_holds_roll() {
        let x = vec![0.0; state::LEN];
        for xz in [0.0, 150.0] {
            let b = body(xz);
            let (d, e) = accelerations(&b, &x, Vector3::new(0.0, 0.0, 640.0));
            assert!((d[state::PSI_RATE] - 0.2).abs() < 1e-15 && d[state::Q].abs() < 1e-15);
            // Tensor entry (0, 2) is −I_xz; roll needs L = −I_xz·ψ̈ to stay at zero.
            assert!((e.constraint_moment - (-xz * 0.2)).abs() < 1e-12, "{}", e.constraint_moment);
            let (d, _) = accelerations(&b, &x, Vector3::new(0.0, 500.0, 0.0));
            assert!((d[state::Q] - 0.2).abs() < 1e-15 && d[state::PSI_RATE].abs() < 1e-15);
            let (d, e) = accelerations(&b, &x, Vector3::new(700.0, 0.0, 0.0));
            assert!(d[state::Q].abs() < 1e-15 && d[state::PSI_RATE].abs() < 1e-15);
            assert!((e.constraint_moment + 700.0).abs() < 1e-12);
        }
    }

    /// Free of moments, pitched and yawing, the body keeps its kinetic energy (the
    /// constraint does no work) and its angular momentum about the vertical (the constraint
    /// moment is horizontal), to 1e-10 over 10 s of Dormand–Prince at 1e-12; and the
    /// attitude quaternion the channels read matches θ and ψ.
    #[test]
    fn free_body_keeps_energy_and_vertical_angular_momentum() {
        use crate::integrate::{AdaptiveOptions, Dopri5, NoEvents, OdeSystem, StepOutcome};
        let b = body(150.0);
        struct Free(FiveDofModel);
        impl OdeSystem for Free {
            fn dim(&self) -> usize {
                state::LEN
            }
            fn rhs(&mut self, _t: f64, x: &[f64], d: &mut [f64]) {
                let m = self.0.motion(x);
                let mut e = AirframeEval::default();
                self.0.derivatives(x, &m, &Vector3::zeros(), &Vector3::zeros(), &AirframeInputs::default(), 0.0, d, &mut e);
            }
        }
        let mut x = vec![0.0; state::LEN];
        (x[state::THETA], x[state::Q], x[state::PSI_RATE]) = (0.3, 0.4, 0.7);
        let h_z = |x: &[f64]| {
            let m = b.motion(x);
            let w = body_rates(x[state::THETA], x[state::Q], x[state::PSI_RATE]);
            (m.attitude * (b.body.inertia * w)).z
        };
        let (e0, h0) = (b.mechanical_energy(&x), h_z(&x));
        let mut sys = Free(b.clone());
        let mut dp = Dopri5::new(state::LEN, AdaptiveOptions { rtol: 1e-12, atol: 1e-12, ..Default::default() });
        dp.init(&mut sys, &mut NoEvents, 0.0, &x, 10.0);
        while dp.step(&mut sys, &mut NoEvents).unwrap() != StepOutcome::Finished {}
        let x1 = dp.state().to_vec();
        assert!((b.mechanical_energy(&x1) - e0).abs() < 1e-10 * e0, "{e0} → {}", b.mechanical_energy(&x1));
        assert!((h_z(&x1) - h0).abs() < 1e-10 * h0.abs(), "{h0} → {}", h_z(&x1));
        let (_, e) = accelerations(&b, &x1, Vector3::zeros());
        let (roll, pitch, heading) = RigidBodyModel::euler_of(e.quaternion);
        let wrap = |a: f64| (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
        assert!(
            roll.abs() < 1e-12 && (pitch - x1[state::THETA]).abs() < 1e-12 && wrap(heading - x1[state::PSI]).abs() < 1e-12,
            "{roll} {pitch} {heading} vs {x1:?}"
        );
    }
}
