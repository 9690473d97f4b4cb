//! The airframe at the root of the tree, chosen in the aircraft file by `kind`:
//! - `drop_mass` (the default): a single-leg mass ([`super::aircraft`]), for rig tests;
//! - `longitudinal`: the 3-DOF whole aircraft ([`super::longitudinal`]).
//!
//! Adding an airframe is one model file and one variant here.

use nalgebra::Vector3;

use super::aircraft::{AirframeEval, AirframeInputs, BodyMotion, SingleLegMass};
use super::longitudinal::{Longitudinal, LongitudinalModel};
use super::{Checks, InputDecl, StateDecl, Subsystem};

/// The aircraft file's data.
#[derive(Debug, Clone)]
pub enum AirframeParams {
    DropMass(SingleLegMass),
    Longitudinal(Longitudinal),
}

/// The kinds an aircraft file may name.
pub const KINDS: &[&str] = &["drop_mass", "longitudinal"];

impl AirframeParams {
    pub fn kind(&self) -> &'static str {
        match self {
            Self::DropMass(_) => "drop_mass",
            Self::Longitudinal(_) => "longitudinal",
        }
    }
    pub fn check(&self, c: &mut Checks) {
        match self {
            Self::DropMass(a) => a.check(c),
            Self::Longitudinal(a) => a.check(c),
        }
    }
    /// Mass of the airframe above the legs (kg).
    pub fn mass(&self) -> f64 {
        match self {
            Self::DropMass(a) => a.mass,
            Self::Longitudinal(a) => a.mass,
        }
    }
    /// CG in the aircraft's axes, the origin of the body axes (m).
    pub fn cg(&self) -> [f64; 3] {
        match self {
            Self::DropMass(_) => [0.0; 3],
            Self::Longitudinal(a) => a.cg,
        }
    }
    pub fn build(&self) -> Airframe {
        match self {
            Self::DropMass(a) => Airframe::DropMass(a.clone()),
            Self::Longitudinal(a) => Airframe::Longitudinal(a.build()),
        }
    }
    /// The inputs this kind declares.
    pub fn inputs(&self) -> &'static [InputDecl] {
        match self {
            Self::DropMass(_) => SingleLegMass::INPUTS,
            Self::Longitudinal(_) => LongitudinalModel::INPUTS,
        }
    }
}

impl super::NumberFields for AirframeParams {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        match self {
            Self::DropMass(a) => a.number_mut(path),
            Self::Longitudinal(a) => a.number_mut(path),
        }
    }
}

/// The built airframe.
#[derive(Debug, Clone)]
pub enum Airframe {
    DropMass(SingleLegMass),
    Longitudinal(LongitudinalModel),
}

impl Airframe {
    pub fn states(&self) -> &'static [StateDecl] {
        match self {
            Self::DropMass(_) => SingleLegMass::STATES,
            Self::Longitudinal(_) => LongitudinalModel::STATES,
        }
    }
    pub fn inputs(&self) -> &'static [InputDecl] {
        match self {
            Self::DropMass(_) => SingleLegMass::INPUTS,
            Self::Longitudinal(_) => LongitudinalModel::INPUTS,
        }
    }
    pub fn mass(&self) -> f64 {
        match self {
            Self::DropMass(a) => a.mass,
            Self::Longitudinal(a) => a.mass,
        }
    }
    /// Whether the airframe pitches.
    pub fn rotates(&self) -> bool {
        matches!(self, Self::Longitudinal(_))
    }
    pub fn pitch_inertia(&self) -> f64 {
        match self {
            Self::DropMass(_) => 0.0,
            Self::Longitudinal(a) => a.pitch_inertia,
        }
    }

    #[inline]
    pub fn motion(&self, x: &[f64]) -> BodyMotion {
        match self {
            Self::DropMass(a) => a.motion(x),
            Self::Longitudinal(a) => a.motion(x),
        }
    }

    /// The airframe's derivatives given the gear's force and pitching moment about the CG.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn derivatives(&self, x: &[f64], body: &BodyMotion, force: &Vector3<f64>, moment: &Vector3<f64>, u: &AirframeInputs, weight: f64, d: &mut [f64], e: &mut AirframeEval) {
        match self {
            Self::DropMass(a) => {
                e.lift_factor = u.lift_factor;
                a.derivatives(x, force, u.lift_factor * weight, d, e)
            }
            Self::Longitudinal(a) => a.derivatives(x, body, force, moment.y, u, weight, d, e),
        }
    }

    pub fn mechanical_energy(&self, x: &[f64]) -> f64 {
        match self {
            Self::DropMass(a) => a.mechanical_energy(x),
            Self::Longitudinal(a) => a.mechanical_energy(x),
        }
    }
}
