//! Aircraft as a single-leg mass: the share of the aircraft mass carried by one leg, with
//! horizontal and vertical freedoms, for drop, dynamometer and single-leg braking cases.
//!
//! Frame: earth axes, x forward, y right, z down; the mass does not rotate, so its body
//! axes are the earth axes, and it has no lateral freedom (the tree's lateral freedoms are
//! locked under it). States `[x, z, u, w]` (m, m, m/s, m/s); `w` is the sink rate (positive
//! down). Equations: m·u̇ = F_x (zero when the carriage is guided, `horizontal_free =
//! false`), m·ẇ = m·g + F_z − L(t), where F_x, F_z are the forces the legs apply to the
//! mass and L(t) = λ(t)·W_drop is the external vertical (lift) force, λ the programmable
//! lift factor (the input `lift_factor`) and W_drop the weight of the whole dropped
//! assembly (this mass plus the legs' unsprung masses), so λ = 1 is CS/FAR 25.473's "lift
//! equal to weight".
//!
//! Energy: lift does work −L·w on the system; a guide that holds u constant does −F_x·u.

use nalgebra::{Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use super::{ChannelDecl, Checks, EnergyDecl, EnergyKind, InputDecl, StateDecl, Subsystem};

/// Parameters of the single-leg mass.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SingleLegMass {
    /// Sprung mass above the oleo attached to the leg (kg): the share of aircraft mass on
    /// this leg, or the drop-rig carriage mass. Turning it up raises the energy to absorb.
    pub mass: f64,
    /// Whether the mass may move fore and aft (true for a free aircraft share; false for a
    /// guided drop-rig carriage, whose horizontal motion is then fixed).
    #[serde(default = "yes")]
    pub horizontal_free: bool,
    /// Free text: where the figures come from.
    #[serde(default)]
    pub source: String,
}

fn yes() -> bool {
    true
}

/// Offsets of the single-leg mass states.
pub mod state {
    pub const X: usize = 0;
    pub const Z: usize = 1;
    pub const U: usize = 2;
    pub const W: usize = 3;
    pub const LEN: usize = 4;
}

/// The motion of the airframe's body axes in earth axes, as the legs see it.
#[derive(Debug, Clone, Copy)]
pub struct BodyMotion {
    /// Origin of the body axes (m).
    pub position: Vector3<f64>,
    /// Velocity of the origin (m/s).
    pub velocity: Vector3<f64>,
    /// Body-to-earth rotation.
    pub attitude: Rotation3<f64>,
    /// Angular velocity in earth axes (rad/s).
    pub rate: Vector3<f64>,
    /// Whether the body rotates at all (false: attitude identity, rate zero), so the tree
    /// can skip the rotations of a translating airframe.
    pub rotates: bool,
}

impl BodyMotion {
    /// Position and velocity in earth axes of a point fixed in the body at `a` (body axes).
    #[inline]
    pub fn point(&self, a: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        if !self.rotates {
            return (self.position + a, self.velocity);
        }
        let r = self.attitude * a;
        (self.position + r, self.velocity + self.rate.cross(&r))
    }

    /// A body-fixed direction in earth axes.
    #[inline]
    pub fn direction(&self, e: &Vector3<f64>) -> Vector3<f64> {
        if self.rotates {
            self.attitude * e
        } else {
            *e
        }
    }
}

/// What one evaluation of the mass found.
#[derive(Debug, Clone, Copy, Default)]
pub struct AirframeEval {
    /// Lift force L (N), positive up.
    pub lift: f64,
    /// Lift factor λ in force (–).
    pub lift_factor: f64,
    /// Fore–aft acceleration (m/s²).
    pub accel_x: f64,
    /// Vertical acceleration (m/s², down positive).
    pub accel_z: f64,
    /// Power of the external forces (lift, guide, aerodynamics, thrust) on the system (W).
    pub external_power: f64,
    /// Pitch (rad), pitch rate (rad/s) and pitch acceleration (rad/s²) of a rotating airframe.
    pub pitch: f64,
    pub pitch_rate: f64,
    pub pitch_accel: f64,
    /// Angle of attack (rad) and airspeed (m/s).
    pub alpha: f64,
    pub airspeed: f64,
    /// Aerodynamic drag (N), total thrust (N), aerodynamic pitching moment about the CG (N·m).
    pub drag: f64,
    pub thrust: f64,
    pub aero_moment: f64,
    /// Height of the aerodynamic reference point (or the CG) above the runway (m).
    pub height: f64,
    /// The attitude quaternion (scalar first) of a 6-DOF airframe; its Euler angles are
    /// computed only when a channel asks for them.
    pub quaternion: [f64; 4],
    /// The airframe modes' part of the CG's vertical acceleration, Σ φ_cg·η̈ (m/s², down).
    pub flex_accel_z: f64,
    /// Roll and yaw rates (rad/s, body axes) and sideslip (rad) of a 6-DOF airframe.
    pub roll_rate: f64,
    pub yaw_rate: f64,
    pub sideslip: f64,
    /// The rolling moment the 5-DOF airframe's roll constraint carries (N·m).
    pub constraint_moment: f64,
}

/// The airframe's inputs at one evaluation.
#[derive(Debug, Clone, Copy, Default)]
pub struct AirframeInputs {
    pub lift_factor: f64,
    pub elevator: f64,
    pub throttle: f64,
    pub spoiler: f64,
    pub reverse: f64,
    pub aileron: f64,
    pub rudder: f64,
    /// The failed engine's number (1 for the first in the file), 0 for none.
    pub failed_engine: f64,
}

impl AirframeEval {
    /// Load factor at the mass (g): (lift + upward gear force)/weight of the mass, i.e.
    /// 1 − ẇ/g; 1 in level flight, peaks at landing impact.
    pub fn load_factor(&self) -> f64 {
        1.0 - (self.accel_z + self.flex_accel_z) / super::G
    }
}

impl super::NumberFields for SingleLegMass {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        match path {
            "mass" => Some(&mut self.mass),
            _ => None,
        }
    }
}

impl Subsystem for SingleLegMass {
    type Eval = AirframeEval;
    const STATES: &'static [StateDecl] = &[
        StateDecl { name: "x", unit: "m" },
        StateDecl { name: "z", unit: "m" },
        StateDecl { name: "u", unit: "m/s" },
        StateDecl { name: "w", unit: "m/s" },
    ];
    const INPUTS: &'static [InputDecl] = &[InputDecl { name: "lift_factor", unit: "-", default: 1.0 }];
    const CHANNELS: &'static [ChannelDecl<AirframeEval>] = &[
        ChannelDecl { name: "lift", unit: "N", get: |e| e.lift },
        ChannelDecl { name: "load_factor", unit: "g", get: |e| e.load_factor() },
    ];
    const ENERGY: &'static [EnergyDecl] = EXTERNAL_WORK;
    fn power(e: &AirframeEval, out: &mut [f64]) {
        out[0] = e.external_power;
    }
}

/// The energy-ledger entry every airframe declares: the work of the external forces on
/// the system (lift, guides, aerodynamics, thrust), fed from [`AirframeEval::external_power`].
pub const EXTERNAL_WORK: &[EnergyDecl] = &[EnergyDecl {
    name: "external_work",
    what: "work done on the system by lift, guides, aerodynamics and thrust",
    kind: EnergyKind::External,
}];

impl SingleLegMass {
    pub fn check(&self, c: &mut Checks) {
        c.positive("mass", self.mass);
    }

    /// The body motion at state `x` (its own slice): no rotation.
    #[inline]
    pub fn motion(&self, x: &[f64]) -> BodyMotion {
        BodyMotion {
            position: Vector3::new(x[state::X], 0.0, x[state::Z]),
            velocity: Vector3::new(x[state::U], 0.0, x[state::W]),
            attitude: Rotation3::identity(),
            rate: Vector3::zeros(),
            rotates: false,
        }
    }

    /// Derivatives of `[x, z, u, w]` given the force the legs apply (earth axes, N) and
    /// the lift force (N, positive up); fills the evaluation record.
    #[inline]
    pub fn derivatives(&self, x: &[f64], force: &Vector3<f64>, lift: f64, d: &mut [f64], e: &mut AirframeEval) {
        d[state::X] = x[state::U];
        d[state::Z] = x[state::W];
        d[state::U] = if self.horizontal_free { force.x / self.mass } else { 0.0 };
        d[state::W] = super::G + (force.z - lift) / self.mass;
        e.lift = lift;
        e.accel_x = d[state::U];
        e.accel_z = d[state::W];
        // The guide holds u constant against the gear's fore–aft force; its work counts.
        let guide = if self.horizontal_free { 0.0 } else { force.x * x[state::U] };
        e.external_power = -lift * x[state::W] - guide;
    }

    /// Kinetic and potential energy of the mass (J), potential datum z = 0.
    pub fn mechanical_energy(&self, x: &[f64]) -> f64 {
        let m = self.mass;
        0.5 * m * (x[state::U].powi(2) + x[state::W].powi(2)) - m * super::G * x[state::Z]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With lift equal to the mass's weight and no gear force the mass keeps its sink rate;
    /// with no lift it falls at g.
    #[test]
    fn free_fall_and_balanced_lift() {
        let m = SingleLegMass { mass: 1000.0, horizontal_free: true, source: String::new() };
        let mut d = [0.0; 4];
        let mut e = AirframeEval::default();
        m.derivatives(&[0.0, -1.0, 5.0, 3.0], &Vector3::zeros(), 1000.0 * super::super::G, &mut d, &mut e);
        assert_eq!(d, [5.0, 3.0, 0.0, 0.0]);
        assert!((e.load_factor() - 1.0).abs() < 1e-15);
        m.derivatives(&[0.0, -1.0, 5.0, 3.0], &Vector3::new(-2000.0, 0.0, 0.0), 0.0, &mut d, &mut e);
        assert_eq!(d[3], super::super::G);
        assert_eq!(d[2], -2.0);
    }
}
