//! The strut friction's stick law through the tree ([`crate::model::oleo::FrictionLaw::Stick`]):
//! ideal Coulomb friction with stiction, each strut either sliding or held.
//!
//! - **Sliding** (mode ±1, the sign of its closure rate ṡ): the friction is Coulomb's,
//!   F_c·S(ṡ) against the motion, in the leg's own pass. Its stop is an event: the
//!   adaptive integrators locate the zero of ṡ (one of their contact functions) and the
//!   strut is held there ([`next_mode`], [`crate::system::Sim::switch_friction`]).
//! - **Held** (mode 0): the friction is whatever keeps the strut at rest, up to F_c·S(ṡ).
//!   That force is what cancels the closure acceleration the rest of the system gives the
//!   strut — the tyre, gas, orifice and stops on the unsprung mass, and the airframe's own
//!   acceleration at the attachment, to which every other leg contributes — so it is
//!   solved for after the first pass of an evaluation, with the held legs' friction left
//!   out ([`solve`]):
//!   1. each held leg's closure acceleration without its friction, s̈⁰ = −e_s·a_rel, from
//!      the axle's acceleration and the airframe's at the axle point, a_rel = a_axle −
//!      a_cg − ω̇ × R − ω × (ω × R) − 2 ω × v_rel (R the axle from the CG, v_rel its
//!      velocity as the body sees it);
//!   2. the held legs' mobility matrix K, s̈ = s̈⁰ − K·F for friction forces F (positive in
//!      compression): 1/m on the diagonal for the unsprung mass m, and through the
//!      airframe e_s,i · (the acceleration at axle i per unit force along e_s,j at axle j)
//!      ([`crate::model::airframe::Airframe::mobility`]);
//!   3. the forces that give s̈ = −ṡ/τ — at rest, and what rate the integration leaves
//!      brought back to it over τ (`stick_time`, 3 ms: its mode, −1/τ, well inside the
//!      explicit steps' stability) — each clamped to its leg's
//!      ±F_c·S(ṡ), by projected Gauss–Seidel: K is diagonally dominant (the airframe's
//!      part is under 1 % of 1/m), so three sweeps leave a residual far below the
//!      integration's tolerance;
//!   4. the forces applied ([`apply`]): to each unsprung mass, and as one more gear force
//!      and moment on the airframe, whose derivatives are taken again.
//!
//!   A held strut whose clamp is reached starts to slide (breakout) continuously; once
//!   its closure rate passes [`BREAKOUT_RATE`] along its friction, at its limit, it is a
//!   sliding strut again (or past [`SLIDING_RATE`] whatever its friction).
//!
//! The friction jumps where a sliding strut stops (from Coulomb's force to the holding
//! force): the integrator restarts there, and the recorders get the rows on both sides.
//! Without a leg under the stick law all this costs one flag test a leg.

use nalgebra::Vector3;

use super::Model;
use crate::model::aircraft::BodyMotion;

/// The closure rate (m/s) within which a sliding strut counts as come to rest (its zero is
/// located to the event tolerance, far within this); past which a held strut whose friction
/// is at its limit along its motion has broken out and slides; and past which a held strut
/// slides whatever its friction (a rate well above what the integration's tolerance leaves
/// on a held strut, whose closure rate is a difference of velocities of metres a second).
pub const REST_RATE: f64 = 1e-6;
pub const BREAKOUT_RATE: f64 = 1e-4;
pub const SLIDING_RATE: f64 = 1e-2;

/// A leg's friction mode (0 held, ±1 sliding in compression or extension) after a step
/// ending at closure rate `rate` with friction `force` (N, positive in compression) against
/// its limit `limit`.
pub fn next_mode(mode: i8, rate: f64, force: f64, limit: f64) -> i8 {
    let sliding = if rate > 0.0 { 1 } else { -1 };
    if mode != 0 {
        if f64::from(mode) * rate <= REST_RATE {
            0
        } else {
            mode
        }
    } else if rate.abs() > SLIDING_RATE || (rate.abs() > BREAKOUT_RATE && force * rate > 0.0 && force.abs() >= limit * (1.0 - 1e-9)) {
        sliding
    } else {
        0
    }
}

/// A strut under the stick law in one evaluation: what the first pass found, and the
/// friction force solved for it.
#[derive(Debug, Clone, Copy, Default)]
pub struct StickLeg {
    /// Whether the leg is held this evaluation (its oleo has the stick law, and no trim is
    /// evaluating).
    pub on: bool,
    /// Strut axis (earth axes, from the axle towards the attachment): the friction's line.
    pub strut: Vector3<f64>,
    /// The direction the closure is read along: the strut axis, or for a canted leg whose
    /// axle has no lateral freedom, that axis with the lateral lock's share folded in.
    pub projection: Vector3<f64>,
    /// The unsprung mass's part of the diagonal mobility (1/kg).
    pub axle_mobility: f64,
    /// The axle from the CG (earth axes, m).
    pub lever: Vector3<f64>,
    /// The axle's velocity relative to the airframe as the body sees it (earth axes).
    pub relative_velocity: Vector3<f64>,
    pub stroke_rate: f64,
    /// Largest friction magnitude at this closure rate (N).
    pub limit: f64,
    /// The stick law's time τ (s).
    pub time: f64,
    /// Closure acceleration without the friction (m/s²).
    pub free_acceleration: f64,
    /// The airframe's CG and angular accelerations per unit friction force here
    /// ([`crate::model::airframe::Airframe::unit_response`]), and R × p (m).
    pub response: Vector3<f64>,
    pub spin: Vector3<f64>,
    pub arm: Vector3<f64>,
    /// The friction force solved (N, positive in compression).
    pub force: f64,
}

impl StickLeg {
    /// A held leg: the strut axis `strut` and side axis `side` (earth axes), the axle
    /// `lever` from the CG, its relative velocity, the closure rate, the friction's limit
    /// at that rate, the stick time, the unsprung `mass`; `planar` for an axle without
    /// lateral freedom.
    #[allow(clippy::too_many_arguments)]
    pub fn held(
        strut: Vector3<f64>,
        side: Vector3<f64>,
        lever: Vector3<f64>,
        relative_velocity: Vector3<f64>,
        stroke_rate: f64,
        limit: f64,
        time: f64,
        mass: f64,
        planar: bool,
    ) -> Self {
        // An axle held in the body's x–z plane moves only there; on a canted leg the
        // lateral lock sets the axle's y from its x and z (side · r = 0), so a closure read
        // along e_s is read along e_s − e_s,y·side/side_y on the x–z motion.
        let (projection, along) = if planar && side.y.abs() < 1.0 - 1e-12 {
            let p = Vector3::new(strut.x - strut.y * side.x / side.y, 0.0, strut.z - strut.y * side.z / side.y);
            (p, Vector3::new(strut.x, 0.0, strut.z))
        } else if planar {
            (strut, Vector3::new(strut.x, 0.0, strut.z))
        } else {
            (strut, strut)
        };
        Self {
            on: true,
            strut,
            projection,
            axle_mobility: projection.dot(&along) / mass,
            lever,
            relative_velocity,
            stroke_rate,
            limit,
            time,
            ..Default::default()
        }
    }
}

/// Solves the held legs' friction forces from the first pass's derivatives `d` (the
/// airframe's at `airframe` within it, state `x_air`); `mobility` is legs × legs scratch.
pub fn solve(model: &Model, legs: &mut [StickLeg], mobility: &mut [f64], x_air: &[f64], d: &[f64], body: &BodyMotion) {
    let (a_cg, w_dot) = model.airframe.accelerations(x_air, &d[model.airframe_offset..], body);
    let w = body.rate;
    let n = legs.len();
    for (s, leg) in legs.iter_mut().zip(&model.legs) {
        if s.on {
            let a_axle = leg.axle.acceleration(&d[leg.axle_offset..]);
            let r = s.lever;
            let a_rel = a_axle - a_cg - w_dot.cross(&r) - w.cross(&w.cross(&r)) - 2.0 * w.cross(&s.relative_velocity);
            s.free_acceleration = -a_rel.dot(&s.projection);
            s.force = 0.0;
            // The airframe's response to a unit friction force here (its reaction, along
            // the strut at the axle), and this leg's closure's lever on its rotation.
            (s.response, s.spin) = model.airframe.unit_response(x_air, body, &r, &s.strut);
            s.arm = r.cross(&s.projection);
        }
    }
    // K_ik = 1/m δ_ik + p_i · (a_k + ω̇_k × r_i) = … + p_i·a_k + (r_i × p_i)·ω̇_k.
    for i in 0..n {
        for k in 0..n {
            let (a, b) = (&legs[i], &legs[k]);
            mobility[i * n + k] = if a.on && b.on {
                a.projection.dot(&b.response) + a.arm.dot(&b.spin) + if i == k { a.axle_mobility } else { 0.0 }
            } else {
                0.0
            };
        }
    }
    for _ in 0..3 {
        for i in 0..n {
            if !legs[i].on {
                continue;
            }
            let mut target = legs[i].free_acceleration + legs[i].stroke_rate / legs[i].time;
            for k in (0..n).filter(|&k| k != i) {
                target -= mobility[i * n + k] * legs[k].force;
            }
            // max/min, not clamp: a diverging state's NaN passes through to the divergence
            // check instead of panicking here.
            let l = legs[i].limit;
            legs[i].force = (target / mobility[i * n + i]).max(-l).min(l);
        }
    }
}

/// Adds the held legs' friction to their unsprung masses' accelerations in `d`, and
/// returns its force and moment about the CG on the airframe (earth axes).
pub fn apply(model: &Model, legs: &[StickLeg], d: &mut [f64], rotates: bool) -> (Vector3<f64>, Vector3<f64>) {
    let (mut force, mut moment) = (Vector3::zeros(), Vector3::zeros());
    for (s, leg) in legs.iter().zip(&model.legs) {
        if s.on {
            let f = s.strut * s.force;
            leg.axle.add_force(&f, &mut d[leg.axle_offset..]);
            force -= f;
            if rotates {
                moment -= s.lever.cross(&f);
            }
        }
    }
    (force, moment)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The modes' switches: a sliding strut is held once its rate reaches rest (either
    /// side, within REST_RATE) and not before; a held strut slides on breakout — its
    /// friction at the limit along its motion, past BREAKOUT_RATE — or past SLIDING_RATE
    /// whatever its friction, and stays held for the integration's leftover rate.
    #[test]
    fn friction_modes_switch_at_rest_and_breakout() {
        let (l, f) = (1000.0, 1000.0);
        assert_eq!(next_mode(1, 0.01, f, l), 1);
        assert_eq!(next_mode(1, 5e-7, f, l), 0);
        assert_eq!(next_mode(1, -1e-3, f, l), 0);
        assert_eq!(next_mode(-1, -0.01, -f, l), -1);
        assert_eq!(next_mode(-1, 1e-7, -f, l), 0);
        assert_eq!(next_mode(0, 1e-3, f, l), 1, "broken out in compression");
        assert_eq!(next_mode(0, -1e-3, -f, l), -1, "broken out in extension");
        assert_eq!(next_mode(0, 1e-3, 0.9 * f, l), 0, "friction under its limit holds");
        assert_eq!(next_mode(0, 1e-3, -f, l), 0, "friction against the rate: held");
        assert_eq!(next_mode(0, 5e-5, f, l), 0, "leftover rate");
        assert_eq!(next_mode(0, -0.02, 0.0, l), -1, "past the sliding rate");
    }
}
