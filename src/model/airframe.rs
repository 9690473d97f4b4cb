//! The airframe at the root of the tree, chosen in the aircraft file by `kind`:
//! - `drop_mass` (the default): a single-leg mass ([`super::aircraft`]), for rig tests;
//! - `longitudinal`: the 3-DOF whole aircraft ([`super::longitudinal`]);
//! - `rigid_body`: the 6-DOF whole aircraft ([`super::rigid_body`]).
//!
//! Adding an airframe is one model file and one variant here.

use nalgebra::Vector3;

use super::aero::{Aero, AeroParams};
use super::engine::{Engine, EngineParams};
use super::longitudinal::LiftModel;

use super::aircraft::{AirframeEval, AirframeInputs, BodyMotion, SingleLegMass};
use super::five_dof::{state as fd, FiveDofModel};
use super::longitudinal::{state as lon, Longitudinal, LongitudinalModel};
use super::rigid_body::{state as rb, RigidBody, RigidBodyModel};
use super::{Checks, InputDecl, StateDecl, Subsystem};

/// The aircraft file's data.
#[derive(Debug, Clone)]
pub enum AirframeParams {
    DropMass(SingleLegMass),
    Longitudinal(Longitudinal),
    RigidBody(RigidBody),
    /// The 6-DOF data with roll locked.
    FiveDof(RigidBody),
}

/// The kinds an aircraft file may name.
pub const KINDS: &[&str] = &["drop_mass", "longitudinal", "five_dof", "rigid_body"];

impl AirframeParams {
    pub fn kind(&self) -> &'static str {
        match self {
            Self::DropMass(_) => "drop_mass",
            Self::Longitudinal(_) => "longitudinal",
            Self::RigidBody(_) => "rigid_body",
            Self::FiveDof(_) => "five_dof",
        }
    }
    pub fn check(&self, c: &mut Checks) {
        match self {
            Self::DropMass(a) => a.check(c),
            Self::Longitudinal(a) => a.check(c),
            Self::RigidBody(a) => a.check(c),
            Self::FiveDof(a) => a.check(c),
        }
    }
    /// Mass of the airframe above the legs (kg).
    pub fn mass(&self) -> f64 {
        match self {
            Self::DropMass(a) => a.mass,
            Self::Longitudinal(a) => a.mass,
            Self::RigidBody(a) => a.mass,
            Self::FiveDof(a) => a.mass,
        }
    }
    /// CG in the aircraft's axes, the origin of the body axes (m).
    pub fn cg(&self) -> [f64; 3] {
        match self {
            Self::DropMass(_) => [0.0; 3],
            Self::Longitudinal(a) => a.cg,
            Self::RigidBody(a) => a.cg,
            Self::FiveDof(a) => a.cg,
        }
    }
    pub fn build(&self) -> Airframe {
        match self {
            Self::DropMass(a) => Airframe::DropMass(a.clone()),
            Self::Longitudinal(a) => Airframe::Longitudinal(a.build()),
            Self::RigidBody(a) => Airframe::RigidBody(a.build()),
            Self::FiveDof(a) => Airframe::FiveDof(a.build_five_dof()),
        }
    }
    /// The inputs this kind declares.
    pub fn inputs(&self) -> &'static [InputDecl] {
        match self {
            Self::DropMass(_) => SingleLegMass::INPUTS,
            Self::Longitudinal(_) => LongitudinalModel::INPUTS,
            Self::RigidBody(_) => RigidBodyModel::INPUTS,
            Self::FiveDof(_) => FiveDofModel::INPUTS,
        }
    }
    /// The aerodynamic data of a whole aircraft, if its file gives them.
    pub fn aero(&self) -> Option<&super::aero::AeroParams> {
        match self {
            Self::DropMass(_) => None,
            Self::Longitudinal(a) => a.aero.as_ref(),
            Self::RigidBody(a) | Self::FiveDof(a) => a.aero.as_ref(),
        }
    }
    /// The airframe's modes (a flexible whole aircraft).
    pub fn modes(&self) -> &[super::flexible::ModeParams] {
        match self {
            Self::DropMass(_) => &[],
            Self::Longitudinal(a) => &a.modes,
            Self::RigidBody(a) => &a.modes,
            Self::FiveDof(a) => &a.modes,
        }
    }
}

impl super::NumberFields for AirframeParams {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        match self {
            Self::DropMass(a) => a.number_mut(path),
            Self::Longitudinal(a) => a.number_mut(path),
            Self::RigidBody(a) => a.number_mut(path),
            Self::FiveDof(a) => a.number_mut(path),
        }
    }
}

/// The built airframe.
#[derive(Debug, Clone)]
pub enum Airframe {
    DropMass(SingleLegMass),
    Longitudinal(LongitudinalModel),
    RigidBody(RigidBodyModel),
    FiveDof(FiveDofModel),
}

impl Airframe {
    pub fn states(&self) -> &'static [StateDecl] {
        match self {
            Self::DropMass(_) => SingleLegMass::STATES,
            Self::Longitudinal(_) => LongitudinalModel::STATES,
            Self::RigidBody(_) => RigidBodyModel::STATES,
            Self::FiveDof(_) => FiveDofModel::STATES,
        }
    }
    pub fn inputs(&self) -> &'static [InputDecl] {
        match self {
            Self::DropMass(_) => SingleLegMass::INPUTS,
            Self::Longitudinal(_) => LongitudinalModel::INPUTS,
            Self::RigidBody(_) => RigidBodyModel::INPUTS,
            Self::FiveDof(_) => FiveDofModel::INPUTS,
        }
    }
    pub fn mass(&self) -> f64 {
        match self {
            Self::DropMass(a) => a.mass,
            Self::Longitudinal(a) => a.mass,
            Self::RigidBody(a) => a.mass,
            Self::FiveDof(a) => a.body.mass,
        }
    }
    /// Whether the airframe pitches (or turns at all).
    pub fn rotates(&self) -> bool {
        !matches!(self, Self::DropMass(_))
    }
    /// Whether the tree under the airframe has lateral freedom.
    pub fn lateral(&self) -> bool {
        matches!(self, Self::RigidBody(_) | Self::FiveDof(_))
    }
    /// Pitch moment of inertia about the CG (kg·m²).
    pub fn pitch_inertia(&self) -> f64 {
        match self {
            Self::DropMass(_) => 0.0,
            Self::Longitudinal(a) => a.pitch_inertia,
            Self::RigidBody(a) => a.inertia[(1, 1)],
            Self::FiveDof(a) => a.body.inertia[(1, 1)],
        }
    }
    /// Pitch attitude (rad) of the airframe's state slice.
    pub fn pitch(&self, x: &[f64]) -> f64 {
        match self {
            Self::DropMass(_) => 0.0,
            Self::Longitudinal(_) => x[lon::THETA],
            Self::RigidBody(_) => RigidBodyModel::euler_angles(x).1,
            Self::FiveDof(_) => x[fd::THETA],
        }
    }
    /// Sets the pitch attitude (rad), keeping roll and heading.
    pub fn set_pitch(&self, x: &mut [f64], pitch: f64) {
        match self {
            Self::DropMass(_) => {}
            Self::Longitudinal(_) => x[lon::THETA] = pitch,
            Self::FiveDof(_) => x[fd::THETA] = pitch,
            Self::RigidBody(_) => {
                let (r, _, h) = RigidBodyModel::euler_angles(x);
                RigidBodyModel::set_attitude(x, r, pitch, h);
            }
        }
    }
    /// Index of the body pitch rate in the slice (its derivative is the pitch acceleration).
    pub fn pitch_rate_index(&self) -> Option<usize> {
        match self {
            Self::DropMass(_) => None,
            Self::Longitudinal(_) => Some(lon::Q),
            Self::RigidBody(_) => Some(rb::Q),
            Self::FiveDof(_) => Some(fd::Q),
        }
    }
    /// Index of the body roll rate, on an airframe free to roll.
    pub fn roll_rate_index(&self) -> Option<usize> {
        match self {
            Self::RigidBody(_) => Some(rb::P),
            _ => None,
        }
    }
    /// Index of the state whose derivative is the yaw acceleration, on an airframe free to
    /// yaw: the body yaw rate, or the 5-DOF heading rate.
    pub fn yaw_rate_index(&self) -> Option<usize> {
        match self {
            Self::RigidBody(_) => Some(rb::R),
            Self::FiveDof(_) => Some(fd::PSI_RATE),
            _ => None,
        }
    }
    /// Sets the roll attitude (rad) of an airframe free to roll, keeping pitch and heading.
    pub fn set_roll(&self, x: &mut [f64], roll: f64) {
        if let Self::RigidBody(_) = self {
            let (_, p, h) = RigidBodyModel::euler_angles(x);
            RigidBodyModel::set_attitude(x, roll, p, h);
        }
    }
    /// Index of the lateral velocity in the slice, where there is one.
    pub fn lateral_velocity_index(&self) -> Option<usize> {
        match self {
            Self::RigidBody(_) => Some(rb::V),
            Self::FiveDof(_) => Some(fd::V),
            _ => None,
        }
    }
    /// The aerodynamic data and the engine count of a whole aircraft.
    pub fn aero_params(&self) -> Option<&super::aero::AeroParams> {
        match self {
            Self::DropMass(_) => None,
            Self::Longitudinal(a) => a.aero_params(),
            Self::RigidBody(a) => a.aero_params(),
            Self::FiveDof(a) => a.body.aero_params(),
        }
    }
    pub fn engine_count(&self) -> usize {
        match self {
            Self::DropMass(_) => 0,
            Self::Longitudinal(a) => a.engine_count(),
            Self::RigidBody(a) => a.engine_count(),
            Self::FiveDof(a) => a.body.engine_count(),
        }
    }
    pub fn lift_model(&self) -> Option<super::longitudinal::LiftModel> {
        match self {
            Self::DropMass(_) => None,
            Self::Longitudinal(a) => Some(a.lift),
            Self::RigidBody(a) => Some(a.lift),
            Self::FiveDof(a) => Some(a.body.lift),
        }
    }

    #[inline(always)]
    pub fn motion(&self, x: &[f64]) -> BodyMotion {
        match self {
            Self::DropMass(a) => a.motion(x),
            Self::Longitudinal(a) => a.motion(x),
            Self::RigidBody(a) => a.motion(x),
            Self::FiveDof(a) => a.motion(x),
        }
    }

    /// The airframe's derivatives given the gear's force and moment about the CG (earth
    /// axes).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn derivatives(
        &self,
        x: &[f64],
        body: &BodyMotion,
        force: &Vector3<f64>,
        moment: &Vector3<f64>,
        u: &AirframeInputs,
        weight: f64,
        d: &mut [f64],
        e: &mut AirframeEval,
    ) {
        match self {
            Self::DropMass(a) => {
                e.lift_factor = u.lift_factor;
                a.derivatives(x, force, u.lift_factor * weight, d, e)
            }
            Self::Longitudinal(a) => a.derivatives(x, body, force, moment.y, u, weight, d, e),
            Self::RigidBody(a) => a.derivatives(x, body, force, moment, u, weight, d, e),
            Self::FiveDof(a) => a.derivatives(x, body, force, moment, u, weight, d, e),
        }
    }

    /// The acceleration of the CG and the angular acceleration (earth axes) in the
    /// derivatives `d` at state `x`.
    pub fn accelerations(&self, x: &[f64], d: &[f64], body: &BodyMotion) -> (Vector3<f64>, Vector3<f64>) {
        match self {
            Self::DropMass(_) => (Vector3::new(d[2], 0.0, d[3]), Vector3::zeros()),
            Self::Longitudinal(_) => (Vector3::new(d[2], 0.0, d[3]), Vector3::new(0.0, d[lon::Q], 0.0)),
            Self::RigidBody(_) => (Vector3::new(d[2], d[rb::V], d[3]), body.attitude * Vector3::new(d[rb::P], d[rb::Q], d[rb::R])),
            Self::FiveDof(a) => (Vector3::new(d[2], d[fd::V], d[3]), body.attitude * a.angular_acceleration(x, d)),
        }
    }

    /// The airframe's response to a unit gear force along `e` at lever `r` from the CG
    /// (earth axes) at state `x`: the CG's acceleration (1/kg) and the angular
    /// acceleration (earth axes, 1/(kg·m)) it adds — the airframe's part of the mobility
    /// between gear attachments. Its equations are linear in the gear's load.
    pub fn unit_response(&self, x: &[f64], body: &BodyMotion, r: &Vector3<f64>, e: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        match self {
            Self::DropMass(a) => (Vector3::new(if a.horizontal_free { e.x } else { 0.0 }, 0.0, e.z) / a.mass, Vector3::zeros()),
            Self::Longitudinal(a) => (Vector3::new(e.x, 0.0, e.z) / a.mass, Vector3::new(0.0, r.cross(e).y / a.pitch_inertia, 0.0)),
            Self::RigidBody(a) => (e / a.mass, body.attitude * (a.inverse_inertia() * (body.attitude.transpose() * r.cross(e)))),
            Self::FiveDof(a) => {
                (e / a.body.mass, body.attitude * a.angular_response(x[fd::THETA], &(body.attitude.transpose() * r.cross(e))))
            }
        }
    }

    /// Adds a further gear force and moment about the CG (earth axes) to the derivatives
    /// `d` at state `x` and to the record `e`, as [`Self::derivatives`] would have with
    /// them in its gear load: the equations are linear in it, and the air's and engines'
    /// loads do not depend on it.
    pub fn add_gear_load(
        &self,
        x: &[f64],
        body: &BodyMotion,
        force: &Vector3<f64>,
        moment: &Vector3<f64>,
        d: &mut [f64],
        e: &mut AirframeEval,
    ) {
        match self {
            Self::DropMass(a) => {
                if a.horizontal_free {
                    d[2] += force.x / a.mass;
                } else {
                    // The guide holds u against the gear's fore–aft force; its work counts.
                    e.external_power -= force.x * x[2];
                }
                d[3] += force.z / a.mass;
            }
            Self::Longitudinal(a) => {
                d[2] += force.x / a.mass;
                d[3] += force.z / a.mass;
                d[lon::Q] += moment.y / a.pitch_inertia;
            }
            Self::RigidBody(a) => {
                d[2] += force.x / a.mass;
                d[3] += force.z / a.mass;
                d[rb::V] += force.y / a.mass;
                let w_dot = a.inverse_inertia() * (body.attitude.transpose() * moment);
                d[rb::P] += w_dot.x;
                d[rb::Q] += w_dot.y;
                d[rb::R] += w_dot.z;
            }
            Self::FiveDof(a) => {
                d[2] += force.x / a.body.mass;
                d[3] += force.z / a.body.mass;
                d[fd::V] += force.y / a.body.mass;
                let m_b = body.attitude.transpose() * moment;
                let (theta_acc, psi_acc) = a.euler_response(x[fd::THETA], &m_b);
                d[fd::Q] += theta_acc;
                d[fd::PSI_RATE] += psi_acc;
                // The constraint's moment about the roll axis: I·Δω̇ − ΔM along it.
                let w_dot = a.angular_response(x[fd::THETA], &m_b);
                let (s, c) = x[fd::THETA].sin_cos();
                e.constraint_moment += (a.body.inertia * w_dot - m_b).dot(&Vector3::new(c, 0.0, s));
            }
        }
        e.accel_x = d[2];
        e.accel_z = d[3];
        if let Some(q) = self.pitch_rate_index() {
            e.pitch_accel = d[q];
        }
    }

    pub fn mechanical_energy(&self, x: &[f64]) -> f64 {
        match self {
            Self::DropMass(a) => a.mechanical_energy(x),
            Self::Longitudinal(a) => a.mechanical_energy(x),
            Self::RigidBody(a) => a.mechanical_energy(x),
            Self::FiveDof(a) => a.mechanical_energy(x),
        }
    }

    /// Kinetic energy of the airframe (J).
    pub fn kinetic_energy(&self, x: &[f64]) -> f64 {
        self.mechanical_energy(x) + self.mass() * super::G * x[1]
    }
}

/// The numbers every whole-aircraft airframe has besides its freedoms, by path: the CG
/// (`cg.0` …) and the aerodynamic data (`aero.…`).
pub fn whole_aircraft_number<'a>(cg: &'a mut [f64; 3], aero: Option<&'a mut AeroParams>, path: &str) -> Option<&'a mut f64> {
    use super::NumberFields;
    match path {
        "cg.0" => Some(&mut cg[0]),
        "cg.1" => Some(&mut cg[1]),
        "cg.2" => Some(&mut cg[2]),
        _ => aero?.number_mut(path.strip_prefix("aero.")?),
    }
}

/// Checks what every whole-aircraft airframe has besides its freedoms: the CG, the lift
/// model, the aerodynamics and the engines.
pub fn check_whole_aircraft(cg: &[f64; 3], lift: LiftModel, aero: Option<&AeroParams>, engines: &[EngineParams], c: &mut Checks) {
    for (k, v) in cg.iter().enumerate() {
        c.finite(&format!("cg[{k}]"), *v);
    }
    if let Some(a) = aero {
        a.check(c);
    }
    c.rule(
        lift == LiftModel::Prescribed || aero.is_some(),
        "lift",
        "\"aerodynamic\"",
        "needs an [aero] table; or set lift = \"prescribed\"",
    );
    for (i, e) in engines.iter().enumerate() {
        e.check(c, &format!("engines[{i}]"));
    }
}

/// The built aerodynamics and engines of a whole aircraft, placed relative to its CG.
pub struct WholeAircraftLoads {
    pub cg: Vector3<f64>,
    pub aero: Option<Aero>,
    /// Aerodynamic reference point relative to the CG, body axes.
    pub aero_arm: Vector3<f64>,
    /// Each engine with its thrust point relative to the CG and its thrust axis, body axes.
    pub engines: Vec<(Engine, Vector3<f64>, Vector3<f64>)>,
}

pub fn build_whole_aircraft(cg: &[f64; 3], aero: Option<&AeroParams>, engines: &[EngineParams]) -> WholeAircraftLoads {
    let cg = Vector3::from(*cg);
    let aero = aero.map(Aero::build);
    let aero_arm = aero.as_ref().map_or(Vector3::zeros(), |a| Vector3::from(a.reference_point()) - cg);
    let engines = engines
        .iter()
        .map(|p| {
            let e = Engine::build(p);
            let (arm, axis) = (Vector3::from(e.position) - cg, Vector3::from(e.axis));
            (e, arm, axis)
        })
        .collect();
    WholeAircraftLoads { cg, aero, aero_arm, engines }
}
