//! Shaker: a prescribed motion of the ground under a leg and a prescribed vertical force on
//! its axle — the two excitations of an axle shaker rig, and the runway's elevation seen as
//! an input (what the linearisation differentiates for a runway's frequency response).
//!
//! Every leg declares three inputs, zero by default:
//! - `gear.<leg>.ground_elevation` e (m, up): the surface under every tyre of the leg is
//!   raised by e on top of the runway's profile (a shaker platform's displacement);
//! - `gear.<leg>.ground_velocity` (m/s, up): an added rate of that surface. The surface
//!   moves at ė + this, ė being the elevation signal's own rate (a sine's, a ramp's, a
//!   table's); the tyres' damping sees it. It is a separate input so that a linearisation
//!   gives the response to the surface's displacement and to its velocity apart: the
//!   frequency response to a displacement e^{iωt} is then B_e + iω·B_v;
//! - `gear.<leg>.axle_force` F (N, up): a vertical force on the axle (a force shaker, or an
//!   actuator between a rig's reaction mass and the axle).
//!
//! Energy: both are work from outside — the surface's, F_z·ė_total summed over the leg's
//! tyres, and the force's, F·(−ż_axle) (z down) — in the ledger entry `shaker_work`.

use super::{EnergyDecl, EnergyKind, Subsystem};

/// The leg's shaker inputs, as (name, unit).
pub fn input_names(leg: &str) -> [(String, &'static str); 3] {
    [(format!("gear.{leg}.ground_elevation"), "m"), (format!("gear.{leg}.ground_velocity"), "m/s"), (format!("gear.{leg}.axle_force"), "N")]
}

/// A leg's shaker at one evaluation.
#[derive(Debug, Clone, Copy, Default)]
pub struct ShakerEval {
    /// Ground elevation (m) and its total rate (m/s), both up.
    pub elevation: f64,
    pub velocity: f64,
    /// Vertical force on the axle (N, up).
    pub force: f64,
    /// Power into the system (W): the moving surface's and the force's.
    pub power: f64,
}

/// The shaker's declarations (its evaluation is the inputs' values: `system/` reads them).
#[derive(Debug, Clone, Copy)]
pub struct Shaker;

impl Subsystem for Shaker {
    type Eval = ShakerEval;
    const ENERGY: &'static [EnergyDecl] = &[EnergyDecl {
        name: "shaker_work",
        what: "work of a moving ground surface and of forces prescribed on the axles",
        kind: EnergyKind::External,
    }];
    #[inline]
    fn power(e: &ShakerEval, out: &mut [f64]) {
        out[0] = e.power;
    }
}

impl ShakerEval {
    /// The evaluation for elevation e, its rate, and a force F on an axle moving at ż
    /// (z down), with the leg's tyres' total vertical force F_z (N, up on the tyres).
    #[inline]
    pub fn new(elevation: f64, velocity: f64, force: f64, axle_z_rate: f64, tyre_force: f64) -> Self {
        Self { elevation, velocity, force, power: tyre_force * velocity - force * axle_z_rate }
    }
}
