//! The assembled model: sub-systems placed in a typed tree — airframe → legs → wheel group
//! (axle) → wheels (tyre, wheel; the brake slot is the wheel equation's brake torque) —
//! with one state vector, evaluated in two passes.
//!
//! Each derivative evaluation runs kinematics down the tree — airframe body motion, leg
//! attachment point (body axes) and leg frame (rake and cant, [`crate::model::leg`]),
//! strut closure and bending deflection, axle, tyre contact on the runway — then forces
//! back up: tyre forces on the wheels and axle, strut and bending forces between axle and
//! airframe, the airframe's own equations. 3-D vectors and rotations are nalgebra's static
//! types; a planar airframe locks the lateral freedoms of the tree under it.
//!
//! The model and the case are apart. [`Model`] is immutable — built components (oleo and
//! tyre tables), the state layout, the channel catalogue, the energy ledger, the input
//! declarations and the event schedule — and is shared between cases by `Arc`. A
//! [`Workspace`] holds one case's mutable part: the scratch record of the last evaluation,
//! the input signals in force and which events have fired. [`Sim`] pairs the two and is
//! the [`OdeSystem`] the integrators step.
//!
//! An energy ledger rides along in the state vector ([`energy`]): the running integrals of
//! external work and of every declared dissipation. With [`Model::stored_energy`] it closes
//! the energy balance.

pub mod cache;
pub mod channels;
pub mod energy;
pub mod inputs;
pub mod layout;
pub mod sampled;
pub mod stick;

use std::sync::Arc;

use nalgebra::Vector3;

use crate::integrate::OdeSystem;
use crate::model::aircraft::{AirframeEval, AirframeInputs, BodyMotion, SingleLegMass};
use crate::model::airframe::{Airframe, AirframeParams};
use crate::model::antiskid::autobrake::{Autobrake, AutobrakeParams};
use crate::model::antiskid::{AntiSkidController, AntiSkidParams};
use crate::model::axle::{Axle, AxleEval};
use crate::model::bogie::{BogieEval, BogieParams, MAX_AXLES};
use crate::model::brake::{BrakeEval, BrakeModel, BrakeParams};
use crate::model::five_dof::{FiveDofModel, RollConstraint};
use crate::model::flexible::{Mode, ModeEval};
use crate::model::hydraulics::{HydraulicsParams, ValveModel};
use crate::model::leg::{leg_coordinates, LegFrame, LegParams, StructureEval};
use crate::model::longitudinal::LongitudinalModel;
use crate::model::oleo::{OleoModel, OleoParams, StrutForces};
use crate::model::rigid_body::RigidBodyModel;
use crate::model::runway::RunwayParams;
use crate::model::shaker::{Shaker, ShakerEval};
use crate::model::steering::{SteeringEval, SteeringModel, SteeringParams};
use crate::model::tyre::{TyreContact, TyreModel, TyreParams};
use crate::model::wheel::WheelParams;
use crate::model::{InputDecl, Subsystem};
pub use cache::{ComponentCache, ProfileMemo};
use channels::{at, declare};
pub use channels::{Channel, Source};
use energy::{feed, Ledger, Slots};
pub use inputs::{Action, Event, Inputs, Signal, Trigger, TriggerState};
pub use layout::StateLayout;
pub use sampled::{SampledController, Schedule};

/// Most airframe modes a flexible aircraft may have.
pub const MAX_MODES: usize = 12;

/// Validated sub-system data for one leg.
#[derive(Debug, Clone)]
pub struct LegSpec {
    pub name: String,
    /// Attachment point of the strut on the airframe, body axes (m).
    pub attachment: [f64; 3],
    pub structure: LegParams,
    pub oleo: OleoParams,
    pub wheels: Vec<(TyreParams, WheelParams)>,
    /// The brake on every wheel, if the leg is braked, and the line feeding them.
    pub brake: Option<BrakeParams>,
    pub hydraulics: Option<HydraulicsParams>,
    /// The swivel of the wheel group about the strut, with its steering, if it turns.
    pub steering: Option<SteeringParams>,
    /// The bogie the wheels ride on, if the wheel group is a bogie rather than one axle.
    pub bogie: Option<BogieParams>,
}

impl LegSpec {
    /// What the leg's axle carries (kg): its unsprung mass and its wheels.
    pub fn axle_mass(&self) -> f64 {
        self.structure.unsprung_mass + self.wheels.iter().map(|(_, w)| w.mass).sum::<f64>()
    }

    /// Whether the leg has the component a configuration names by `key` (the optional
    /// ones — a brake, its hydraulics — only where given).
    pub fn has(&self, key: &str) -> bool {
        match key {
            "brake" => self.brake.is_some(),
            "brake_hydraulics" => self.hydraulics.is_some(),
            "steering" => self.steering.is_some(),
            "bogie" => self.bogie.is_some(),
            _ => true,
        }
    }
}

/// Validated data of a whole system.
#[derive(Debug, Clone)]
pub struct SystemSpec {
    pub aircraft: AirframeParams,
    pub runway: RunwayParams,
    pub legs: Vec<LegSpec>,
    /// The anti-skid law every braked leg runs, and the autobrake.
    pub antiskid: Option<AntiSkidParams>,
    pub autobrake: Option<AutobrakeParams>,
}

/// The inputs the tree's sub-systems declare, in index order, as (name, unit, default):
/// each kind's shared inputs once (the airframe's, the runway's, the brakes' pressure
/// command), then the per-instance ones — every braked wheel's pressure limit
/// `gear.<leg>.wheel[<i>].brake_limit`, which an anti-skid law sets, and its lock
/// `gear.<leg>.wheel[<i>].brake_lock`; every leg's shaker inputs
/// ([`crate::model::shaker`]).
pub fn input_decls(airframe: &AirframeParams, legs: &[LegSpec]) -> Vec<(String, &'static str, f64)> {
    let mut v: Vec<(String, &'static str, f64)> = Vec::new();
    let braked = legs.iter().any(|l| l.brake.is_some());
    let shared: &[InputDecl] = if braked { BrakeModel::INPUTS } else { &[] };
    for d in airframe.inputs().iter().chain(RunwayParams::INPUTS).chain(shared) {
        if !v.iter().any(|x| x.0 == d.name) {
            v.push((d.name.to_string(), d.unit, d.default));
        }
    }
    for l in legs.iter().filter(|l| l.brake.is_some()) {
        for i in 0..l.wheels.len() {
            v.push((brake_limit_input(&l.name, i), "Pa", f64::INFINITY));
        }
        for i in 0..l.wheels.len() {
            v.push((brake_lock_input(&l.name, i), "-", 0.0));
        }
    }
    for l in legs.iter().filter(|l| l.brake.is_some() && l.hydraulics.as_ref().is_some_and(|h| h.pipe.is_some())) {
        for i in 0..l.wheels.len() {
            v.push((brake_line_input(&l.name, i), "Pa", 0.0));
        }
    }
    for l in legs.iter().filter(|l| l.steering.is_some()) {
        for (name, unit) in crate::model::steering::input_names(&l.name) {
            v.push((name, unit, 0.0));
        }
    }
    for l in legs {
        for (name, unit) in crate::model::shaker::input_names(&l.name) {
            v.push((name, unit, 0.0));
        }
    }
    v
}

/// The name of the input a braked wheel's pipe holds its brake pressure on.
pub fn brake_line_input(leg: &str, wheel: usize) -> String {
    format!("gear.{leg}.wheel[{wheel}].brake_line_pressure")
}

/// The name of the pressure-limit input of a braked wheel.
pub fn brake_limit_input(leg: &str, wheel: usize) -> String {
    format!("gear.{leg}.wheel[{wheel}].brake_limit")
}

/// The name of the lock input of a braked wheel: above ½ the brake holds the wheel
/// whatever the torque (CS/FAR 25.503's "brakes locked"), not only up to its capacity.
pub fn brake_lock_input(leg: &str, wheel: usize) -> String {
    format!("gear.{leg}.wheel[{wheel}].brake_lock")
}

/// One wheel position: tyre, wheel and, if braked, its brake.
#[derive(Debug, Clone)]
pub struct WheelNode {
    pub tyre: Arc<TyreModel>,
    pub wheel: WheelParams,
    /// State index of ω.
    pub omega: usize,
    /// State index of the tyre's transient slip.
    pub slip: usize,
    /// State index of its lateral slip, where the tyre has side-force data and the axle
    /// lateral freedom.
    pub lateral_slip: Option<usize>,
    pub brake: Option<BrakeNode>,
    /// Lateral offset from the axle's centre (m, positive right).
    pub offset: f64,
    /// State index of the tread's twist, where the tyre has a torsional stiffness.
    pub tread_twist: Option<usize>,
    /// The bogie axle it rides on (0 on a single axle).
    pub axle: usize,
    ledger: Slots,
}

/// A wheel's brake and the valve feeding it.
#[derive(Debug, Clone)]
pub struct BrakeNode {
    pub model: Arc<BrakeModel>,
    /// State offset of [θ_s, θ_h].
    pub thermal: usize,
    /// The servo valve and the state offset of its [p, ṗ]; none: the pressure is the
    /// command.
    pub valve: Option<(ValveModel, usize)>,
    /// Index of the wheel's `brake_limit` and `brake_lock` inputs.
    pub limit_input: usize,
    pub lock_input: usize,
    /// The stator mode and the state offset of its [θ_s, θ̇_s].
    pub stator: Option<(crate::model::brake::StatorParams, usize)>,
    /// The pipe's data and the index of the input it holds the brake pressure on.
    pub pipe: Option<(crate::model::hydraulics::pipe::PipeParams, crate::model::hydraulics::pipe::GalleryParams, usize)>,
    ledger: Slots,
}

/// A leg's swivel and steering.
#[derive(Debug, Clone)]
pub struct SteeringNode {
    pub model: SteeringModel,
    /// State offset of [ψ, ψ̇, ψ_a].
    pub offset: usize,
    /// Indices of the leg's steering-command and yaw-torque inputs.
    pub command_input: usize,
    pub torque_input: usize,
    ledger: Slots,
}

/// A leg's bogie beam.
#[derive(Debug, Clone)]
pub struct BogieNode {
    pub params: BogieParams,
    /// State offset of [β, β̇].
    pub offset: usize,
    ledger: Slots,
}

/// One airframe mode of a flexible aircraft.
#[derive(Debug, Clone)]
pub struct ModeNode {
    pub mode: Mode,
    /// State offset of (η, η̇).
    pub offset: usize,
    ledger: Slots,
}

/// One leg of the tree.
#[derive(Debug, Clone)]
pub struct LegNode {
    pub name: String,
    pub attachment: Vector3<f64>,
    pub structure: LegParams,
    pub frame: LegFrame,
    pub oleo: Arc<OleoModel>,
    /// The ideal-stick friction's time constant (s), where the strut has it.
    pub stick: Option<f64>,
    pub axle: Axle,
    /// State offset of the axle slice.
    pub axle_offset: usize,
    pub wheels: Vec<WheelNode>,
    /// Whether the strut has cant (its side axis leaves the body's x–z plane normal).
    pub canted: bool,
    /// The airframe modes that move this leg's attachment: (mode index, state offset of
    /// η, shape).
    pub mode_shape: Vec<(usize, usize, f64)>,
    /// The wheel group's swivel, where the leg turns.
    pub steering: Option<SteeringNode>,
    /// The bogie, where the wheel group is one.
    pub bogie: Option<BogieNode>,
    /// Indices of the leg's shaker inputs: ground elevation, ground velocity, axle force.
    pub shaker: [usize; 3],
    shaker_ledger: Slots,
    oleo_ledger: Slots,
    structure_ledger: Slots,
}

/// The immutable assembled model, shared between cases.
#[derive(Debug, Clone)]
pub struct Model {
    pub layout: StateLayout,
    /// The channel catalogue: shared by the cases of a study whose models have the same
    /// shape ([`CatalogueKey`]).
    channels: Arc<[Channel]>,
    pub airframe: Airframe,
    /// State offset of the airframe slice.
    pub airframe_offset: usize,
    airframe_ledger: Slots,
    pub runway: RunwayParams,
    pub legs: Vec<LegNode>,
    /// Airframe modes (empty for a rigid airframe).
    pub modes: Vec<ModeNode>,
    pub ledger: Ledger,
    /// State offset of the energy ledger.
    pub ledger_offset: usize,
    inputs: Inputs,
    lift_input: usize,
    friction_input: usize,
    /// The brakes' pressure command, where any leg is braked.
    brake_input: Option<usize>,
    /// Whether the runway is dry everywhere (friction is then a plain scale per leg).
    runway_dry: bool,
    /// The anti-skid law of every braked leg and the autobrake: each case builds its own
    /// controllers from them.
    pub antiskid: Option<AntiSkidParams>,
    pub autobrake: Option<AutobrakeParams>,
    /// The airframe's CG in the aircraft's axes (the origin of the body axes).
    cg: [f64; 3],
    /// The airframe's control inputs (elevator, throttle, spoiler, reverse), where declared.
    control_inputs: [Option<usize>; 7],
    /// Weight of the whole dropped assembly (N), the reference of the lift factor.
    drop_weight: f64,
    /// The fixed integration step the model will be stepped with (s), 0 for an adaptive
    /// integrator: the tyres' relaxation laws are made stable for it.
    pub fixed_step: f64,
}

/// One leg's kinematics at a state ([`Model::leg_kinematics`]).
#[derive(Debug, Clone, Copy)]
pub struct LegKinematics {
    /// Axle position and velocity, earth axes.
    pub axle: Vector3<f64>,
    pub axle_velocity: Vector3<f64>,
    /// Strut and fore axes, earth axes.
    pub strut: Vector3<f64>,
    pub fore: Vector3<f64>,
    pub stroke: f64,
    pub stroke_rate: f64,
    pub deflection: f64,
    pub deflection_rate: f64,
    /// Side axis (earth axes), side deflection and its rate (zero for a planar axle).
    pub side: Vector3<f64>,
    pub side_deflection: f64,
    pub side_rate: f64,
    /// The axle's velocity relative to the airframe as the body sees it (ṙ − ω × r, earth
    /// axes).
    pub relative_velocity: Vector3<f64>,
}

/// Scratch record of the last evaluation: each sub-system's evaluation record.
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    pub t: f64,
    pub airframe: AirframeEval,
    pub legs: Vec<LegEval>,
    pub modes: Vec<ModeEval>,
}

impl Scratch {
    /// Copies another record of the same model in place, without allocating (a derived
    /// `clone_from` would allocate each leg's wheel lists afresh).
    pub fn copy_from(&mut self, other: &Scratch) {
        self.t = other.t;
        self.airframe = other.airframe;
        self.modes.copy_from_slice(&other.modes);
        for (a, b) in self.legs.iter_mut().zip(&other.legs) {
            let LegEval { oleo, structure, axle, tyres, brakes, steering, bogie, shaker } = b;
            (a.oleo, a.structure, a.axle, a.steering, a.bogie, a.shaker) = (*oleo, *structure, *axle, *steering, *bogie, *shaker);
            a.tyres.copy_from_slice(tyres);
            a.brakes.copy_from_slice(brakes);
        }
    }
}

/// What one evaluation found for a leg.
#[derive(Debug, Clone, Default)]
pub struct LegEval {
    pub oleo: StrutForces,
    pub structure: StructureEval,
    pub axle: AxleEval,
    pub tyres: Vec<TyreContact>,
    /// Per wheel, its brake's evaluation (default where unbraked).
    pub brakes: Vec<BrakeEval>,
    pub steering: SteeringEval,
    pub bogie: BogieEval,
    pub shaker: ShakerEval,
}

/// The shape of a model that its channel catalogue depends on ([`Model::catalogue_key`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CatalogueKey {
    airframe: std::mem::Discriminant<Airframe>,
    layout: StateLayout,
    inputs: Vec<String>,
    units: Vec<&'static str>,
    bogie_axles: Vec<usize>,
}

/// Why a system cannot be assembled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AssemblyError {
    #[error("events[{index}]: unknown input `{name}` (this system's inputs: {known})")]
    UnknownInput { index: usize, name: String, known: String },
}

impl Model {
    /// Whether a leg's strut friction is under the stick law.
    pub fn has_stick(&self) -> bool {
        self.legs.iter().any(|l| l.stick.is_some())
    }

    /// Assembles validated data, with the events' inputs resolved by name.
    pub fn build(spec: &SystemSpec, events: &[(String, Trigger, Action)]) -> Result<Self, AssemblyError> {
        // Equal tyres (a leg's twin wheels) share one built model, as they do in a study:
        // the twin-wheel copy in the derivative evaluation needs it.
        let tyres = ComponentCache::default();
        Self::build_with(spec, events, &mut |t| tyres.tyre(t), &mut |o| Arc::new(OleoModel::build(o)), &mut Model::catalogue)
    }

    /// As [`Model::build`], taking built tyres and oleos from the given makers (a study's
    /// cache of built components, keyed by content), and the channel catalogue from
    /// `catalogue` given the model without it ([`Model::catalogue`] builds it; a study's
    /// cache shares it between models of one [`CatalogueKey`]).
    pub fn build_with(
        spec: &SystemSpec,
        events: &[(String, Trigger, Action)],
        tyre: &mut dyn FnMut(&TyreParams) -> Arc<TyreModel>,
        oleo: &mut dyn FnMut(&OleoParams) -> Arc<OleoModel>,
        catalogue: &mut dyn FnMut(&Model) -> Arc<[Channel]>,
    ) -> Result<Self, AssemblyError> {
        let mut layout = StateLayout::default();
        let mut ledger = Ledger::default();
        let airframe = spec.aircraft.build();
        let airframe_offset = layout.push_decls("aircraft", airframe.states());
        let airframe_ledger = match &airframe {
            Airframe::DropMass(_) => ledger.register::<SingleLegMass>(),
            Airframe::Longitudinal(_) => ledger.register::<LongitudinalModel>(),
            Airframe::RigidBody(_) => ledger.register::<RigidBodyModel>(),
            Airframe::FiveDof(_) => ledger.register::<FiveDofModel>(),
        };
        let cg = spec.aircraft.cg();
        let mut legs = Vec::new();
        let mut unsprung = 0.0;
        for l in &spec.legs {
            let base = format!("gear.{}", l.name);
            let mass = l.axle_mass();
            unsprung += mass;
            // Lateral freedom under a lateral airframe, or on a rig for a steered leg whose
            // structure gives a side stiffness (torsion coupled with lateral bending).
            let lateral = airframe.lateral() || (l.steering.is_some() && l.structure.has_side_stiffness());
            let axle = Axle { mass, planar: !lateral };
            let axle_offset = layout.push_decls(&format!("{base}.axle"), axle.states());
            // Resolved against the inputs below, once they exist.
            let steering = l.steering.as_ref().map(|p| SteeringNode {
                model: SteeringModel::build(p),
                offset: layout.push_decls(&format!("{base}.steering"), SteeringModel::STATES),
                command_input: usize::MAX,
                torque_input: usize::MAX,
                ledger: ledger.register::<SteeringModel>(),
            });
            let oleo_ledger = ledger.register::<OleoModel>();
            let bogie = l.bogie.as_ref().map(|p| BogieNode {
                params: p.clone(),
                offset: layout.push_decls(&format!("{base}.bogie"), BogieParams::STATES),
                ledger: ledger.register::<BogieParams>(),
            });
            // Wheels across each axle (a bogie's, front axle first).
            let per_axle = l.bogie.as_ref().and_then(|b| b.wheels_per_axle(l.wheels.len())).unwrap_or(l.wheels.len());
            let mut wheels = Vec::new();
            let brake_model = l.brake.as_ref().map(|b| Arc::new(BrakeModel::build(b)));
            for (i, (t, w)) in l.wheels.iter().enumerate() {
                let path = format!("{base}.wheel[{i}]");
                let omega = layout.push_decls(&path, WheelParams::STATES);
                let slip = layout.push_decls(&path, TyreModel::STATES);
                let brake = brake_model.as_ref().map(|b| {
                    let thermal = layout.push_decls(&format!("{path}.brake"), BrakeModel::STATES);
                    let valve = l
                        .hydraulics
                        .as_ref()
                        .map(|h| (ValveModel::build(&h.valve), layout.push_decls(&format!("{path}.brake.valve"), ValveModel::STATES)));
                    // Resolved against the inputs below, once they exist.
                    let pipe = l.hydraulics.as_ref().and_then(|h| Some((h.pipe.clone()?, h.gallery.clone()?, usize::MAX)));
                    let stator = l
                        .brake
                        .as_ref()
                        .and_then(|p| p.stator)
                        .map(|s| (s, layout.push_decls(&format!("{path}.brake"), crate::model::brake::Stator::STATES)));
                    BrakeNode {
                        model: b.clone(),
                        thermal,
                        valve,
                        limit_input: usize::MAX,
                        lock_input: usize::MAX,
                        stator,
                        pipe,
                        ledger: ledger.register::<BrakeModel>(),
                    }
                });
                let lateral_slip = (t.lateral.is_some() && (airframe.lateral() || l.steering.is_some()))
                    .then(|| layout.push_decls(&path, &[crate::model::StateDecl { name: "lateral_slip", unit: "-" }]));
                let tread_twist = (lateral_slip.is_some() && t.lateral.as_ref().is_some_and(|y| y.torsional_stiffness.is_some()))
                    .then(|| layout.push_decls(&path, &[crate::model::StateDecl { name: "tread_twist", unit: "rad" }]));
                wheels.push(WheelNode {
                    tyre: tyre(t),
                    wheel: w.clone(),
                    omega,
                    slip,
                    lateral_slip,
                    brake,
                    offset: l.structure.wheel_offset(i % per_axle, per_axle),
                    tread_twist,
                    axle: i / per_axle,
                    ledger: ledger.register::<TyreModel>(),
                });
            }
            let structure_ledger = ledger.register::<LegParams>();
            // Body axes have their origin at the CG.
            let a = l.attachment;
            let oleo_model = oleo(&l.oleo);
            legs.push(LegNode {
                name: l.name.clone(),
                attachment: Vector3::new(a[0] - cg[0], a[1] - cg[1], a[2] - cg[2]),
                structure: l.structure.resolved(mass),
                frame: l.structure.frame(),
                canted: l.structure.cant != 0.0,
                mode_shape: Vec::new(),
                steering,
                bogie,
                shaker: [usize::MAX; 3],
                shaker_ledger: ledger.register::<Shaker>(),
                stick: oleo_model.stick_time(),
                oleo: oleo_model,
                axle,
                axle_offset,
                wheels,
                oleo_ledger,
                structure_ledger,
            });
        }
        let mut modes = Vec::new();
        for m in spec.aircraft.modes() {
            let offset = layout.push_decls(&format!("aircraft.mode.{}", m.name), Mode::STATES);
            modes.push(ModeNode { mode: Mode::build(m), offset, ledger: ledger.register::<Mode>() });
        }
        for leg in &mut legs {
            leg.mode_shape = spec
                .aircraft
                .modes()
                .iter()
                .zip(&modes)
                .enumerate()
                .filter_map(|(k, (p, n))| p.shape.get(&leg.name).map(|&phi| (k, n.offset, phi)))
                .collect();
        }
        let names: Vec<crate::model::StateDecl> =
            ledger.entries().iter().map(|e| crate::model::StateDecl { name: e.name, unit: "J" }).collect();
        let ledger_offset = layout.push_decls("energy", &names);
        let mut inputs = Inputs::from_decls(&input_decls(&spec.aircraft, &spec.legs));
        for (k, (name, trigger, action)) in events.iter().enumerate() {
            let input = inputs.index(name).ok_or_else(|| AssemblyError::UnknownInput {
                index: k,
                name: name.clone(),
                known: inputs.names().join(", "),
            })?;
            inputs.events.push(Event { trigger: *trigger, input, action: action.clone(), fired_at: None });
        }
        for leg in &mut legs {
            leg.shaker = crate::model::shaker::input_names(&leg.name).map(|(n, _)| inputs.index(&n).expect("declared"));
            if let Some(st) = &mut leg.steering {
                let [(command, _), (torque, _)] = crate::model::steering::input_names(&leg.name);
                st.command_input = inputs.index(&command).expect("declared");
                st.torque_input = inputs.index(&torque).expect("declared");
            }
            for (i, w) in leg.wheels.iter_mut().enumerate() {
                if let Some(b) = &mut w.brake {
                    b.limit_input = inputs.index(&brake_limit_input(&leg.name, i)).expect("declared");
                    b.lock_input = inputs.index(&brake_lock_input(&leg.name, i)).expect("declared");
                    if let Some(p) = &mut b.pipe {
                        p.2 = inputs.index(&brake_line_input(&leg.name, i)).expect("declared");
                    }
                }
            }
        }
        let brake_input = inputs.index("brake_command");
        let lift_input = inputs.index("lift_factor").expect("declared");
        let friction_input = inputs.index("friction_scale").expect("declared");
        let control_inputs = ["elevator", "throttle", "spoiler", "reverse", "aileron", "rudder", "failed_engine"].map(|n| inputs.index(n));
        let mut m = Self {
            layout,
            channels: Arc::new([]),
            drop_weight: (spec.aircraft.mass() + unsprung) * crate::model::G,
            airframe,
            airframe_offset,
            airframe_ledger,
            runway: spec.runway.clone(),
            legs,
            modes,
            ledger,
            ledger_offset,
            inputs,
            lift_input,
            friction_input,
            brake_input,
            runway_dry: spec.runway.is_dry(),
            antiskid: spec.antiskid.clone(),
            autobrake: spec.autobrake.clone(),
            control_inputs,
            cg,
            fixed_step: 0.0,
        };
        m.channels = catalogue(&m);
        Ok(m)
    }

    /// What the channel catalogue of [`Model::catalogue`] is a function of: the state
    /// layout (the sub-systems and their names, which every leg's steering, bogie, wheels,
    /// brakes and the airframe's modes have slices in), the inputs, the kind of airframe
    /// and every bogie's axle count. Models of one key have the same catalogue, name for
    /// name and probe for probe.
    pub fn catalogue_key(&self) -> CatalogueKey {
        CatalogueKey {
            airframe: std::mem::discriminant(&self.airframe),
            layout: self.layout.clone(),
            inputs: self.inputs.names().to_vec(),
            units: (0..self.inputs.names().len()).map(|i| self.inputs.unit(i)).collect(),
            bogie_axles: self.bogie_axles().collect(),
        }
    }

    /// Whether this model's catalogue is that of the models of `key` (compared in place).
    pub fn has_catalogue_key(&self, key: &CatalogueKey) -> bool {
        key.airframe == std::mem::discriminant(&self.airframe)
            && key.layout == self.layout
            && key.inputs == self.inputs.names()
            && key.units.iter().enumerate().all(|(i, u)| *u == self.inputs.unit(i))
            && key.bogie_axles.iter().copied().eq(self.bogie_axles())
    }

    fn bogie_axles(&self) -> impl Iterator<Item = usize> + '_ {
        self.legs.iter().map(|l| l.bogie.as_ref().map_or(0, |b| b.params.axles.len()))
    }

    /// The channel catalogue, built: time, every state, every input, every sub-system's
    /// declared channels and the energy ledger.
    pub fn catalogue(&self) -> Arc<[Channel]> {
        let mut c = vec![Channel { name: "time".into(), unit: "s", source: Source::Time }];
        for i in 0..self.ledger_offset {
            let (name, unit) = self.layout.state_name(i);
            c.push(Channel { name, unit, source: Source::State(i) });
        }
        for (i, n) in self.inputs.names().iter().enumerate() {
            c.push(Channel { name: format!("input.{n}"), unit: self.inputs.unit(i), source: Source::Input(i) });
        }
        match self.airframe {
            Airframe::DropMass(_) => declare::<SingleLegMass, _>(&mut c, "aircraft.", at(|s: &Scratch| &s.airframe)),
            Airframe::Longitudinal(_) => declare::<LongitudinalModel, _>(&mut c, "aircraft.", at(|s: &Scratch| &s.airframe)),
            Airframe::RigidBody(_) => declare::<RigidBodyModel, _>(&mut c, "aircraft.", at(|s: &Scratch| &s.airframe)),
            Airframe::FiveDof(_) => {
                declare::<FiveDofModel, _>(&mut c, "aircraft.", at(|s: &Scratch| &s.airframe));
                declare::<RollConstraint, _>(&mut c, "aircraft.", at(|s: &Scratch| &s.airframe));
            }
        }
        for (l, leg) in self.legs.iter().enumerate() {
            let p = format!("gear.{}.", leg.name);
            declare::<OleoModel, _>(&mut c, &p, at(move |s: &Scratch| &s.legs[l].oleo));
            declare::<LegParams, _>(&mut c, &p, at(move |s: &Scratch| &s.legs[l].structure));
            declare::<Axle, _>(&mut c, &p, at(move |s: &Scratch| &s.legs[l].axle));
            if leg.steering.is_some() {
                declare::<SteeringModel, _>(&mut c, &p, at(move |s: &Scratch| &s.legs[l].steering));
            }
            if let Some(b) = &leg.bogie {
                declare::<BogieParams, _>(&mut c, &format!("{p}bogie."), at(move |s: &Scratch| &s.legs[l].bogie));
                for k in 0..b.params.axles.len() {
                    c.push(Channel {
                        name: format!("{p}bogie.axle[{k}].vertical_load"),
                        unit: "N",
                        source: Source::Probe(Arc::new(move |s: &Scratch| s.legs[l].bogie.axle_load[k])),
                    });
                }
            }
            for (w, node) in leg.wheels.iter().enumerate() {
                declare::<TyreModel, _>(&mut c, &format!("{p}wheel[{w}]."), at(move |s: &Scratch| &s.legs[l].tyres[w]));
                if node.brake.is_some() {
                    declare::<BrakeModel, _>(&mut c, &format!("{p}wheel[{w}]."), at(move |s: &Scratch| &s.legs[l].brakes[w]));
                }
            }
        }
        for (k, m) in self.modes.iter().enumerate() {
            declare::<Mode, _>(&mut c, &format!("aircraft.mode.{}.", m.mode.name), at(move |s: &Scratch| &s.modes[k]));
        }
        for i in self.ledger_offset..self.layout.len() {
            let (name, unit) = self.layout.state_name(i);
            c.push(Channel { name, unit, source: Source::State(i) });
        }
        c.into()
    }

    pub fn dim(&self) -> usize {
        self.layout.len()
    }

    /// A case's sampled controllers, fresh: an anti-skid law on every braked leg's wheels
    /// and the autobrake, as configured.
    pub fn controllers(&self) -> Schedule {
        let mut s = Schedule::default();
        let Some(brake) = self.brake_input else { return s };
        if let Some(a) = &self.antiskid {
            let legs: Vec<usize> = (0..self.legs.len()).collect();
            if let Some(c) = AntiSkidController::for_aircraft(self, a.law(AntiSkidController::braked_wheels(self, &legs))) {
                s.add(Box::new(c), 0.0);
            }
        }
        for w in self.legs.iter().flat_map(|l| &l.wheels) {
            if let Some(BrakeNode { pipe: Some((p, g, input)), valve: Some((_, valve)), .. }) = &w.brake {
                s.add(Box::new(crate::model::hydraulics::pipe::BrakeLine::new(p, g, *valve, *input)), 0.0);
            }
        }
        if let Some(a) = &self.autobrake {
            let wheels = self
                .legs
                .iter()
                .enumerate()
                .flat_map(|(k, l)| l.wheels.iter().enumerate().filter(|(_, n)| n.brake.is_some()).map(move |(w, n)| (k, w, n.omega)))
                .collect();
            s.add(Box::new(Autobrake::new(a.clone(), brake, self.airframe_offset + crate::model::aircraft::state::U, wheels)), 0.0);
        }
        s
    }

    /// The brakes' metered-pressure input (`brake_command`), where any leg is braked.
    pub fn brake_input(&self) -> Option<usize> {
        self.brake_input
    }

    /// A state vector of zeros, but for the states whose rest is not zero: each brake's
    /// temperatures at their initial value, each bogie at its rest attitude. Scenarios build their initial state on it.
    pub fn rest_state(&self) -> Vec<f64> {
        let mut x = vec![0.0; self.dim()];
        for b in self.legs.iter().filter_map(|l| l.bogie.as_ref()) {
            x[b.offset] = b.params.rest_pitch();
        }
        for w in self.legs.iter().flat_map(|l| &l.wheels) {
            if let Some(b) = &w.brake {
                x[b.thermal..b.thermal + 2].copy_from_slice(&b.model.initial_state());
            }
        }
        x
    }
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }
    pub fn channel_index(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c.name == name)
    }
    /// The inputs with their default signals and the event schedule, none fired.
    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }
    pub fn lift_input(&self) -> usize {
        self.lift_input
    }
    /// Weight of the dropped assembly, or of the whole aircraft (N): airframe and unsprung
    /// masses.
    pub fn drop_weight(&self) -> f64 {
        self.drop_weight
    }

    /// The CG in the aircraft's axes (m): attachment points in those axes less this are
    /// body-axes positions.
    pub fn airframe_cg(&self) -> [f64; 3] {
        self.cg
    }

    /// Index of a named input.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.index(name)
    }

    /// Stored and mechanical energy at state x (J): kinetic, potential (datum z = 0),
    /// gas spring, end stops, tyre elastic and leg bending; `ground` is each leg's shaker
    /// ground elevation at that instant (empty: none).
    pub fn stored_energy(&self, x: &[f64], ground: &[f64]) -> f64 {
        let ac = &x[self.airframe_offset..];
        let body = self.airframe.motion(ac);
        let mut e = self.airframe.mechanical_energy(ac);
        for (l, leg) in self.legs.iter().enumerate() {
            let k = self.leg_kinematics(leg, &body, x);
            let r_axle = k.axle;
            let raised = ground.get(l).copied().unwrap_or(0.0);
            e += leg.axle.mechanical_energy(&r_axle, &k.axle_velocity);
            e += leg.oleo.stored_energy(k.stroke);
            e += leg.structure.stored_energy(k.deflection, k.side_deflection);
            if let Some(st) = &leg.steering {
                e += st.model.energy(&x[st.offset..]);
            }
            if let Some(b) = &leg.bogie {
                let spin = x[b.offset + 1] + if body.rotates { body.rate.dot(&body.direction(&Vector3::y())) } else { 0.0 };
                e += 0.5 * b.params.pitch_inertia * spin * spin + b.params.stored_energy(x[b.offset]);
            }
            for w in &leg.wheels {
                let (r, _) = self.wheel_centre(leg, w, &body, &k, x);
                let (h, _, _) = self.runway.profile(r.x, r.y);
                e += w.wheel.kinetic_energy(x[w.omega]);
                e += w.tyre.elastic_energy(w.tyre.radius + r.z + h + raised);
                if let Some((s, o)) = w.brake.as_ref().and_then(|b| b.stator.as_ref()) {
                    e += s.energy(&x[*o..]);
                }
            }
        }
        for m in &self.modes {
            e += m.mode.energy(&x[m.offset..]);
        }
        e
    }

    /// Energy balance residual (J): stored(x) + dissipated − external work − stored(x0),
    /// with each leg's shaker ground elevation at the two instants (`ground0`, `ground`).
    /// Zero for exact integration.
    pub fn energy_residual(&self, x0: &[f64], ground0: &[f64], x: &[f64], ground: &[f64]) -> f64 {
        let o = self.ledger_offset;
        self.stored_energy(x, ground) + self.ledger.net_loss(&x0[o..], &x[o..]) - self.stored_energy(x0, ground0)
    }

    /// Each leg's shaker ground elevation (m) under `inputs` at time t.
    pub fn ground_elevations(&self, inputs: &Inputs, t: f64) -> Vec<f64> {
        self.legs.iter().map(|l| inputs.value(l.shaker[0], t)).collect()
    }

    /// Kinetic energy of the airframe, the unsprung masses, the bogie beams (their rotation
    /// relative to the airframe) and the wheels (J).
    pub fn kinetic_energy(&self, x: &[f64]) -> f64 {
        let mut e = self.airframe.kinetic_energy(&x[self.airframe_offset..]);
        for leg in &self.legs {
            let (_, v) = leg.axle.motion(&x[leg.axle_offset..]);
            e += 0.5 * leg.axle.mass * v.norm_squared();
            if let Some(b) = &leg.bogie {
                e += 0.5 * b.params.pitch_inertia * x[b.offset + 1].powi(2);
            }
            for w in &leg.wheels {
                e += w.wheel.kinetic_energy(x[w.omega]);
            }
        }
        e
    }

    /// Aircraft distance along the runway since `x_start` and ground speed, for event
    /// triggers: the forward speed, or with lateral freedom the horizontal speed (so a
    /// turning aircraft's speed is not its runway component).
    pub fn distance_and_speed(&self, x: &[f64], x_start: f64) -> (f64, f64) {
        use crate::model::aircraft::state as ac;
        let a = &x[self.airframe_offset..];
        let speed = match self.airframe.lateral_velocity_index() {
            Some(v) => a[ac::U].hypot(a[v]),
            None => a[ac::U],
        };
        (a[ac::X] - x_start, speed)
    }

    /// The kinematics down one leg at state x: the axle's motion in earth axes and the leg
    /// coordinates (attachment → leg frame → axle). The one place the tree computes them:
    /// the derivatives, the stored energy and the contact functions all read it.
    #[inline]
    pub fn leg_kinematics(&self, leg: &LegNode, body: &BodyMotion, x: &[f64]) -> LegKinematics {
        if body.rotates {
            self.leg_kinematics_of::<true>(leg, body, x)
        } else {
            self.leg_kinematics_of::<false>(leg, body, x)
        }
    }

    /// [`Self::leg_kinematics`] for an airframe that turns (`ROTATES`) or only translates,
    /// so the drop mass's derivative carries no rotation at all.
    #[inline(always)]
    fn leg_kinematics_of<const ROTATES: bool>(&self, leg: &LegNode, body: &BodyMotion, x: &[f64]) -> LegKinematics {
        let (ra, va) = if !ROTATES {
            (body.position + leg.attachment, body.velocity)
        } else if leg.mode_shape.is_empty() {
            body.point(&leg.attachment)
        } else {
            // The airframe modes move the attachment along the body z axis.
            let (mut dz, mut dv) = (0.0, 0.0);
            for &(_, o, phi) in &leg.mode_shape {
                dz += phi * x[o];
                dv += phi * x[o + 1];
            }
            let (ra, va) = body.point(&(leg.attachment + Vector3::new(0.0, 0.0, dz)));
            (ra, va + body.direction(&Vector3::new(0.0, 0.0, dv)))
        };
        let (axle, axle_velocity) = leg.axle.motion(&x[leg.axle_offset..]);
        let (strut, fore, side) = if ROTATES {
            (body.direction(&leg.frame.strut), body.direction(&leg.frame.fore), body.direction(&leg.frame.side))
        } else {
            (leg.frame.strut, leg.frame.fore, leg.frame.side)
        };
        let (mut rel, mut vrel) = (axle - ra, axle_velocity - va);
        if ROTATES {
            // The leg axes turn with the body: the rates of the leg coordinates are the
            // projections of the velocity seen in the body, ṙ − ω × r.
            vrel -= body.rate.cross(&rel);
        }
        let (side_deflection, side_rate) = if !leg.axle.planar {
            (rel.dot(&side), vrel.dot(&side))
        } else {
            if leg.canted {
                // The axle's lateral freedom is locked: it sits where the leg has no side
                // deflection (its y follows the strut's cant).
                rel.y = -(rel.x * side.x + rel.z * side.z) / side.y;
                vrel.y = -(vrel.x * side.x + vrel.z * side.z) / side.y;
            }
            (0.0, 0.0)
        };
        let (stroke, stroke_rate, deflection, deflection_rate) = leg_coordinates(leg.structure.length, &strut, &fore, &rel, &vrel);
        LegKinematics {
            axle,
            axle_velocity,
            strut,
            fore,
            stroke,
            stroke_rate,
            deflection,
            deflection_rate,
            side,
            side_deflection,
            side_rate,
            relative_velocity: vrel,
        }
    }

    /// The centre of wheel `w` of `leg` and its velocity (earth axes) at state x: the axle's,
    /// or on a bogie its axle's on the pitching beam ([`crate::model::bogie`]).
    #[inline]
    pub fn wheel_centre(
        &self,
        leg: &LegNode,
        w: &WheelNode,
        body: &BodyMotion,
        kin: &LegKinematics,
        x: &[f64],
    ) -> (Vector3<f64>, Vector3<f64>) {
        match &leg.bogie {
            None => (kin.axle, kin.axle_velocity),
            Some(b) => {
                let (r, dr) = b.params.axle_position(w.axle, x[b.offset]);
                let rel = body.direction(&Vector3::new(r[0], 0.0, r[1]));
                let dr = body.direction(&Vector3::new(dr[0], 0.0, dr[1]));
                (kin.axle + rel, kin.axle_velocity + body.rate.cross(&rel) + dr * x[b.offset + 1])
            }
        }
    }

    /// The deflection of wheel `w`'s tyre on the runway under it at state x (m; negative:
    /// the gap).
    #[inline]
    pub fn tyre_deflection(&self, leg: &LegNode, w: &WheelNode, body: &BodyMotion, kin: &LegKinematics, x: &[f64]) -> f64 {
        let (r, _) = self.wheel_centre(leg, w, body, kin, x);
        w.tyre.radius + r.z + self.runway.profile(r.x, r.y).0
    }

    /// [`Self::tyre_deflection`] of each of the leg's wheels in turn, the runway read once
    /// per wheel centre: a leg's wheels share their axle's (a bogie's, their axle's), so
    /// its twins read the same elevation — the same bits, in a half or a quarter of the
    /// look-ups.
    #[inline]
    pub fn tyre_deflections(&self, leg: &LegNode, body: &BodyMotion, kin: &LegKinematics, x: &[f64], mut each: impl FnMut(f64)) {
        let mut under: Option<([u64; 2], f64)> = None;
        for w in &leg.wheels {
            let (r, _) = self.wheel_centre(leg, w, body, kin, x);
            let at = [r.x.to_bits(), r.y.to_bits()];
            let h = match under {
                Some((seen, h)) if seen == at => h,
                _ => self.runway.profile(r.x, r.y).0,
            };
            under = Some((at, h));
            each(w.tyre.radius + r.z + h);
        }
    }

    /// The lowest tyre bottom of all legs (m, earth z, down positive) at state x, less the
    /// runway's elevation under it: ≥ 0 where a tyre touches.
    pub fn lowest_tyre(&self, x: &[f64]) -> f64 {
        let body = self.airframe.motion(&x[self.airframe_offset..]);
        let mut lowest = f64::NEG_INFINITY;
        for leg in &self.legs {
            let kin = self.leg_kinematics(leg, &body, x);
            self.tyre_deflections(leg, &body, &kin, x, |d| lowest = lowest.max(d));
        }
        lowest
    }

    /// What the given triggers read at (t, x): the legs' contacts and the pitch only if one
    /// of them needs them (`deflection` and `stroke` are the per-leg buffers they fill).
    pub fn trigger_state<'a, 't>(
        &self,
        t: f64,
        x: &[f64],
        x_start: f64,
        triggers: impl Iterator<Item = &'t Trigger>,
        deflection: &'a mut [f64],
        stroke: &'a mut [f64],
    ) -> TriggerState<'a> {
        let (distance, speed) = self.distance_and_speed(x, x_start);
        let (mut legs, mut pitch) = (false, false);
        for tr in triggers {
            legs |= tr.reads_legs();
            pitch |= tr.reads_pitch();
        }
        if legs {
            self.leg_contacts(x, deflection, stroke);
        }
        self.trigger_state_from(t, x, distance, speed, pitch, deflection, stroke)
    }

    /// As [`Model::trigger_state`], with the legs' contacts already in `deflection` and
    /// `stroke` (an event evaluation has their kinematics at hand) and the distance and
    /// speed found; `pitch`: whether a trigger reads it.
    #[allow(clippy::too_many_arguments)]
    pub fn trigger_state_from<'a>(
        &self,
        t: f64,
        x: &[f64],
        distance: f64,
        speed: f64,
        pitch: bool,
        deflection: &'a [f64],
        stroke: &'a [f64],
    ) -> TriggerState<'a> {
        let pitch = if pitch { self.airframe.pitch(&x[self.airframe_offset..]) } else { 0.0 };
        TriggerState { time: t, distance, speed, pitch, deflection, stroke }
    }

    /// Per leg, the largest tyre deflection (negative: the gap to the runway) and the
    /// stroke at state x: what the touchdown and weight-on-wheels triggers read.
    pub fn leg_contacts(&self, x: &[f64], deflection: &mut [f64], stroke: &mut [f64]) {
        let body = self.airframe.motion(&x[self.airframe_offset..]);
        for (k, leg) in self.legs.iter().enumerate() {
            let kin = self.leg_kinematics(leg, &body, x);
            let mut deepest = f64::NEG_INFINITY;
            self.tyre_deflections(leg, &body, &kin, x, |d| deepest = deepest.max(d));
            deflection[k] = deepest;
            stroke[k] = kin.stroke;
        }
    }

    /// A reason the case has run away, judged from the last evaluation: non-finite states,
    /// or a stroke far outside its strut.
    pub fn divergence(&self, scratch: &Scratch, x: &[f64]) -> Option<String> {
        // Branch-free over the states (it runs every step); the culprit looked up only then.
        if !x.iter().fold(true, |ok, v| ok & v.is_finite()) {
            let i = x.iter().position(|v| !v.is_finite()).unwrap_or(0);
            return Some(format!("state {} became non-finite", self.layout.state_name(i).0));
        }
        for (leg, e) in self.legs.iter().zip(&scratch.legs) {
            let limit = leg.oleo.stroke;
            if e.oleo.stroke > 1.5 * limit || e.oleo.stroke < -0.5 * limit {
                return Some(format!("gear.{} stroke {:.4} m is far outside the strut (stroke {limit} m)", leg.name, e.oleo.stroke));
            }
        }
        None
    }
}

/// Whether two argument lists are the same bits (branch-free: no call to `memcmp`).
#[inline(always)]
fn same_bits(a: &[f64; 6], b: &[f64; 6]) -> bool {
    a.iter().zip(b).fold(0, |d, (a, b)| d | (a.to_bits() ^ b.to_bits())) == 0
}

/// Where a wheel meets the runway: its centre's position and velocity (earth axes), the
/// profile and friction under it, its forward and lateral speeds and, on a bogie, its axle's
/// place on the beam (from the pivot) and that place's rate of change with the pitch.
#[derive(Debug, Clone, Copy, Default)]
struct ContactPoint {
    r: Vector3<f64>,
    v: Vector3<f64>,
    h: f64,
    dh: f64,
    dhy: f64,
    lambda: f64,
    v_fwd: f64,
    v_lat: f64,
    rel: Vector3<f64>,
    dr: Vector3<f64>,
}

/// One case's mutable part.
#[derive(Debug)]
pub struct Workspace {
    pub scratch: Scratch,
    /// Input signals in force and the event schedule with its fired flags.
    pub inputs: Inputs,
    /// Aircraft x at the start, the datum of distance triggers (runway features use the
    /// runway origin).
    pub x_start: f64,
    /// Sampled controllers and their next instants.
    pub controllers: Schedule,
    /// The condition that ends the run before its duration (a roll-out's speed), if any.
    pub stop: Option<Trigger>,
    /// Per leg, the tyre deflection and stroke the event triggers last read.
    pub trigger_deflection: Vec<f64>,
    pub trigger_stroke: Vec<f64>,
    /// Whether a trim is evaluating: ideal-stick friction then holds nothing (as the
    /// regularised law at rest), so the trim finds the frictionless equilibrium.
    pub trimming: bool,
    /// Per leg, its strut's numbers for the stick law's friction solve.
    pub stick: Vec<stick::StickLeg>,
    /// Per leg under the stick law, whether its strut is held (0) or sliding in compression
    /// (1) or extension (−1); changed between steps only ([`Sim::switch_friction`]).
    pub stick_mode: Vec<i8>,

    /// The legs' mutual mobilities through the airframe (row-major, legs × legs; 1/kg).
    pub stick_mobility: Vec<f64>,
}

impl Workspace {
    pub fn new(model: &Model) -> Self {
        let scratch = Scratch {
            legs: model
                .legs
                .iter()
                .map(|l| LegEval {
                    tyres: vec![TyreContact::default(); l.wheels.len()],
                    brakes: vec![BrakeEval::default(); l.wheels.len()],
                    ..Default::default()
                })
                .collect(),
            modes: vec![ModeEval::default(); model.modes.len()],
            ..Default::default()
        };
        let n = model.legs.len();
        Self {
            scratch,
            inputs: model.inputs.clone(),
            x_start: 0.0,
            controllers: model.controllers(),
            stop: None,
            trigger_deflection: vec![0.0; n],
            trigger_stroke: vec![0.0; n],
            trimming: false,
            stick: vec![stick::StickLeg::default(); n],
            stick_mode: vec![0; n],

            stick_mobility: vec![0.0; n * n],
        }
    }
}

/// A model and one case's workspace: what the integrators step.
#[derive(Debug)]
pub struct Sim {
    pub model: Arc<Model>,
    pub ws: Workspace,
}

impl Sim {
    pub fn new(model: Arc<Model>) -> Self {
        let ws = Workspace::new(&model);
        Self { model, ws }
    }

    pub fn scratch(&self) -> &Scratch {
        &self.ws.scratch
    }

    /// The value of a channel from the last evaluation at (t, x).
    #[inline]
    pub fn channel_value(&self, source: &Source, x: &[f64]) -> f64 {
        let s = &self.ws.scratch;
        match source {
            Source::Time => s.t,
            Source::State(i) => x[*i],
            Source::Input(i) => self.ws.inputs.value(*i, s.t),
            Source::Probe(p) => p(s),
        }
    }

    /// Fires the events due at (t, x): how many fired, and whether an input's value jumped.
    pub fn fire_events(&mut self, t: f64, x: &[f64]) -> inputs::Fired {
        let ws = &mut self.ws;
        let pending = ws.inputs.events.iter().filter(|e| e.fired_at.is_none()).map(|e| &e.trigger);
        let s = self.model.trigger_state(t, x, ws.x_start, pending, &mut ws.trigger_deflection, &mut ws.trigger_stroke);
        ws.inputs.fire(&s)
    }

    /// Whether an event is due at (t, x), without firing it.
    pub fn events_due(&mut self, t: f64, x: &[f64]) -> bool {
        let ws = &mut self.ws;
        if ws.inputs.events.iter().all(|e| e.fired_at.is_some()) {
            return false;
        }
        let pending = ws.inputs.events.iter().filter(|e| e.fired_at.is_none()).map(|e| &e.trigger);
        let s = self.model.trigger_state(t, x, ws.x_start, pending, &mut ws.trigger_deflection, &mut ws.trigger_stroke);
        ws.inputs.any_due(&s)
    }

    /// Under the stick law, a sliding strut whose closure rate has come to rest (the
    /// adaptive integrators locate that instant: its rate is one of their contact
    /// functions) is held — its clamp then decides whether the friction holds it or it
    /// slides back at once — and a held strut that has broken out slides
    /// ([`stick::next_mode`]). It reads the last evaluation — each strut's closure rate
    /// and friction there — which the caller makes be at the present point. Whether a
    /// mode changes (the integrator restarts there); `apply` false only asks.
    pub fn switch_friction(&mut self, apply: bool) -> bool {
        let m = &*self.model;
        if !m.has_stick() {
            return false;
        }
        let mut changed = false;
        let ws = &mut self.ws;
        for ((leg, mode), ev) in m.legs.iter().zip(ws.stick_mode.iter_mut()).zip(&ws.scratch.legs) {
            if leg.stick.is_some() {
                let next = stick::next_mode(*mode, ev.oleo.stroke_rate, ev.oleo.friction, ev.oleo.friction_limit);
                changed |= next != *mode;
                if apply {
                    *mode = next;
                }
            }
        }
        changed
    }

    /// Whether the case's stop condition holds at (t, x).
    pub fn stop_reached(&mut self, t: f64, x: &[f64]) -> bool {
        let Some(stop) = self.ws.stop else { return false };
        let ws = &mut self.ws;
        let s = self.model.trigger_state(t, x, ws.x_start, std::iter::once(&stop), &mut ws.trigger_deflection, &mut ws.trigger_stroke);
        stop.value(&s) >= 0.0
    }
}

impl OdeSystem for Sim {
    fn dim(&self) -> usize {
        self.model.layout.len()
    }

    /// The energy ledger, last in the state, feeds nothing back.
    fn feedback_dim(&self) -> usize {
        self.model.ledger_offset
    }

    fn set_trimming(&mut self, on: bool) {
        self.ws.trimming = on;
    }

    fn rhs(&mut self, t: f64, x: &[f64], d: &mut [f64]) {
        if self.model.airframe.rotates() {
            self.rhs_of::<true>(t, x, d)
        } else {
            self.rhs_of::<false>(t, x, d)
        }
    }
}

impl Sim {
    /// The derivatives, for an airframe that turns (`ROTATES`) or only translates.
    #[inline]
    fn rhs_of<const ROTATES: bool>(&mut self, t: f64, x: &[f64], d: &mut [f64]) {
        let m = &*self.model;
        let ws = &mut self.ws;
        let lift_factor = ws.inputs.value(m.lift_input, t);
        let mut u_air = AirframeInputs { lift_factor, ..Default::default() };
        if m.airframe.rotates() {
            // A whole aircraft's controls (the drop mass has none).
            let control = |k: usize| m.control_inputs[k].map_or(0.0, |i| ws.inputs.value(i, t));
            (u_air.elevator, u_air.throttle, u_air.spoiler, u_air.reverse, u_air.aileron, u_air.rudder) =
                (control(0), control(1), control(2), control(3), control(4), control(5));
            u_air.failed_engine = control(6);
        }
        let friction_input = ws.inputs.value(m.friction_input, t);
        let brake_command = m.brake_input.map_or(0.0, |i| ws.inputs.value(i, t));
        let ac = &x[m.airframe_offset..];
        let body = m.airframe.motion(ac);
        let flat = m.runway.is_flat();
        let lo = m.ledger_offset;
        d[lo..lo + m.ledger.len()].fill(0.0);
        let mut f_air = Vector3::zeros();
        let mut m_air = Vector3::zeros();
        let rotates = ROTATES;
        let body_z = body.direction(&Vector3::z());
        // The wheels spin about the body's y axis (forward rolling about −y): the airframe's
        // rate about it is carried by every axle, and a brake's reaction turns the airframe.
        let axle_axis = body.direction(&Vector3::y());
        let carried = if ROTATES { body.rate.dot(&axle_axis) } else { 0.0 };
        let mut brake_reaction = 0.0;
        let mut modal_force = [0.0; MAX_MODES];
        for (j, (leg, ev)) in m.legs.iter().zip(ws.scratch.legs.iter_mut()).enumerate() {
            // Kinematics down: airframe → attachment → leg frame → axle → tyre contact.
            let LegKinematics {
                axle: r_axle,
                axle_velocity: v_axle,
                strut: es,
                fore: ep,
                stroke,
                stroke_rate,
                deflection: defl,
                deflection_rate: defl_rate,
                side: el,
                side_deflection,
                side_rate,
                relative_velocity: vrel,
            } = m.leg_kinematics_of::<ROTATES>(leg, &body, x);
            // The shaker's raised ground and its rate under the whole leg, and its force.
            let [ie, iv, iff] = leg.shaker;
            let (raised, raise_rate, axle_force) =
                (ws.inputs.value(ie, t), ws.inputs.value(iv, t) + ws.inputs.rate(ie, t), ws.inputs.value(iff, t));
            let (h, dh, dhy) = if flat { (0.0, 0.0, 0.0) } else { m.runway.profile(r_axle.x, r_axle.y) };
            let h = h + raised;
            let dry = m.runway_dry;
            let lambda = if dry { friction_input * m.runway.friction(r_axle.x) } else { 0.0 };
            let (mut fz, mut drag, mut slope, mut slope_y, mut side) = (0.0, 0.0, 0.0, 0.0, 0.0);
            // The wheel's forward and lateral axes on the ground, where it has lateral
            // freedom: the leg's fore axis made horizontal, and z × it.
            let (mut e_f, mut e_l) = if leg.axle.planar {
                (Vector3::x(), Vector3::y())
            } else {
                let h = Vector3::new(ep.x, ep.y, 0.0);
                let f = h / h.norm();
                (f, Vector3::new(-f.y, f.x, 0.0))
            };
            // A swivelling wheel group turns its heading by ψ about the (vertical) swivel
            // axis, and its contact, a trail e behind the axis, yaws at r = ψ̇ + the
            // airframe's yaw rate.
            let mut yaw_rate = if ROTATES { body.rate.z } else { 0.0 };
            let mut trail = 0.0;
            if let Some(st) = &leg.steering {
                let (sp, cp) = x[st.offset].sin_cos();
                (e_f, e_l) = (e_f * cp + e_l * sp, e_l * cp - e_f * sp);
                yaw_rate += x[st.offset + 1];
                trail = st.model.trail;
            }
            let (v_fwd, v_lat) = if leg.axle.planar && leg.steering.is_none() {
                (v_axle.x, 0.0)
            } else {
                (v_axle.x * e_f.x + v_axle.y * e_f.y, v_axle.x * e_l.x + v_axle.y * e_l.y - trail * yaw_rate)
            };
            let at_axle = ContactPoint { r: r_axle, v: v_axle, h, dh, dhy, lambda, v_fwd, v_lat, ..Default::default() };
            // A bogie's axles, each where the beam's pitch puts it, on the runway under it.
            let on_beam = leg.bogie.as_ref().map(|b| {
                let mut on_beam = [ContactPoint::default(); MAX_AXLES];
                let (beta, rate) = (x[b.offset], x[b.offset + 1]);
                for (k, pt) in on_beam.iter_mut().enumerate().take(b.params.axles.len()) {
                    let (r, dr) = b.params.axle_position(k, beta);
                    let rel = body.direction(&Vector3::new(r[0], 0.0, r[1]));
                    let dr = body.direction(&Vector3::new(dr[0], 0.0, dr[1]));
                    let (r, v) = (r_axle + rel, v_axle + body.rate.cross(&rel) + dr * rate);
                    let (h, dh, dhy) = if flat { (0.0, 0.0, 0.0) } else { m.runway.profile(r.x, r.y) };
                    let h = h + raised;
                    let lambda = if dry { friction_input * m.runway.friction(r.x) } else { 0.0 };
                    let (v_fwd, v_lat) = if leg.axle.planar { (v.x, 0.0) } else { (v.dot(&e_f), v.dot(&e_l)) };
                    *pt = ContactPoint { r, v, h, dh, dhy, lambda, v_fwd, v_lat, rel, dr };
                }
                on_beam
            });
            // The ground's moment on the beam (generalised, about its pivot), its couple on
            // the strut, and each axle's load.
            let (mut beam_moment, mut couple, mut axle_load) = (0.0, Vector3::zeros(), [0.0; MAX_AXLES]);
            let mut tyre_torque = 0.0;
            // The previous wheel's tyre and the bits of its contact's arguments: twin wheels
            // on one axle (the same tyre, at the same deflection, speed, spin and slip, as
            // on any symmetric case) have the same contact, which is copied, not evaluated
            // again — the same bits either way.
            let mut twin_key: Option<(*const TyreModel, [f64; 6])> = None;
            for (i, w) in leg.wheels.iter().enumerate() {
                let pt = match &on_beam {
                    Some(beam) => &beam[w.axle],
                    None => &at_axle,
                };
                let (dh, dhy) = (pt.dh, pt.dhy);
                let delta = w.tyre.radius + pt.r.z + pt.h;
                let delta_rate = pt.v.z + dh * pt.v.x + dhy * pt.v.y + raise_rate;
                let omega = x[w.omega];
                // A wheel off the axle's centre rolls at its own speed while the group yaws.
                let v_fwd = pt.v_fwd - w.offset * yaw_rate;
                let v_lat = pt.v_lat;
                let lambda = if dry {
                    pt.lambda
                } else {
                    friction_input * m.runway.friction_for(pt.r.x, v_fwd, w.tyre.peak_friction(), &w.tyre.wet)
                };
                // Only a contact left as evaluated (no side force added) is a twin's, so a
                // wheel with a lateral slip state neither has nor is one.
                let key = w.lateral_slip.is_none().then(|| (Arc::as_ptr(&w.tyre), [delta, delta_rate, v_fwd, omega, x[w.slip], lambda]));
                let twin = matches!((twin_key, key), (Some((t, a)), Some((u, b))) if t == u && same_bits(&a, &b));
                // The contact is evaluated in its place in the scratch record.
                if twin {
                    ev.tyres[i] = ev.tyres[i - 1];
                } else {
                    ev.tyres[i] = w.tyre.contact(delta, delta_rate, v_fwd, omega, x[w.slip], lambda, m.fixed_step);
                }
                twin_key = key;
                let c = &mut ev.tyres[i];
                if let Some(ls) = w.lateral_slip {
                    w.tyre.side(c, v_fwd, v_lat, yaw_rate, x[ls], lambda, m.fixed_step);
                    d[ls] = c.lateral_slip_rate;
                    if let Some(tw) = w.tread_twist {
                        w.tyre.twist(c, v_fwd, x[tw], lambda);
                        d[tw] = c.twist_rate;
                    }
                    tyre_torque += -trail * c.side_force + c.aligning_moment + c.tread_moment + c.twist_moment;
                }
                let brake_torque = match &w.brake {
                    None => 0.0,
                    Some(b) => {
                        // Command → valve → brake: the metered pressure capped by the
                        // wheel's anti-skid limit.
                        let command = brake_command.min(ws.inputs.value(b.limit_input, t));
                        let p = match &b.valve {
                            Some((v, o)) => {
                                v.derivatives(command, &x[*o..], &mut d[*o..]);
                                match &b.pipe {
                                    // The pipe's sampled brake pressure, held.
                                    Some((_, _, i)) => ws.inputs.value(*i, t),
                                    None => ValveModel::pressure(&x[*o..]),
                                }
                            }
                            None => command.max(0.0),
                        };
                        let tyre_torque = c.drag * c.loaded_radius - c.rolling_moment;
                        let locked = ws.inputs.value(b.lock_input, t) > 0.5;
                        // On a bogie without brake rods the stators turn with the beam.
                        let beam = leg.bogie.as_ref().filter(|g| !g.params.brake_rods);
                        let carried = carried + beam.map_or(0.0, |g| x[g.offset + 1]);
                        // The brake acts on the wheel's speed relative to its axle (or to its
                        // stators, which twist on the torque tube).
                        let iw = w.wheel.inertia;
                        let e = match &b.stator {
                            None => b.model.evaluate(p, locked, omega + carried, tyre_torque, iw, &x[b.thermal..], &mut d[b.thermal..]),
                            Some((s, o)) => {
                                let tube = s.torque(&x[*o..]);
                                let rate = x[*o + 1];
                                let hold = (s.inertia * tyre_torque + iw * tube) / (iw + s.inertia);
                                let mut e = b.model.evaluate(
                                    p,
                                    locked,
                                    omega + carried - rate,
                                    hold,
                                    iw * s.inertia / (iw + s.inertia),
                                    &x[b.thermal..],
                                    &mut d[b.thermal..],
                                );
                                d[*o] = rate;
                                d[*o + 1] = (e.torque - tube) / s.inertia;
                                e.reaction = tube;
                                e.stator_damping_power = s.damping * rate * rate;
                                e
                            }
                        };
                        if beam.is_some() {
                            beam_moment -= e.reaction;
                        } else {
                            brake_reaction += e.reaction;
                        }
                        feed::<BrakeModel>(&b.ledger, &e, &mut d[lo..]);
                        ev.brakes[i] = e;
                        e.torque
                    }
                };
                d[w.omega] = w.wheel.spin_acceleration(c.drag, c.loaded_radius, c.rolling_moment, brake_torque);
                // The drag (aft) at the wheel's offset turns the group.
                tyre_torque += w.offset * c.drag;
                d[w.slip] = c.slip_rate;
                feed::<TyreModel>(&w.ledger, c, &mut d[lo..]);
                fz += c.vertical;
                drag += c.drag;
                side += c.side_force;
                // The stylus force is normal to the local surface: on a slope h′ it has the
                // horizontal part −F_z·h′ (the surface is fixed and does no work).
                slope += c.vertical * dh;
                slope_y += c.vertical * dhy;
                if leg.bogie.is_some() {
                    let f = -e_f * c.drag + e_l * c.side_force - Vector3::new(c.vertical * dh, c.vertical * dhy, c.vertical);
                    beam_moment += f.dot(&pt.dr);
                    couple += pt.rel.cross(&f);
                    axle_load[w.axle] += c.vertical;
                }
            }
            // The beam: the ground's and the brakes' moments, its restraint's and stops'
            // (which react on the strut, as does the ground's couple about the other axes).
            let mut bogie_reaction = Vector3::zeros();
            if let Some(b) = &leg.bogie {
                let mut e = b.params.evaluate(x[b.offset], x[b.offset + 1]);
                e.ground_moment = beam_moment;
                e.axle_load = axle_load;
                let restraint = e.restraint_moment + e.stop_moment;
                d[b.offset] = x[b.offset + 1];
                // Less the airframe's pitch acceleration, once the airframe has it (below).
                d[b.offset + 1] = (beam_moment + restraint) / b.params.pitch_inertia;
                feed::<BogieParams>(&b.ledger, &e, &mut d[lo..]);
                bogie_reaction = couple - axle_axis * (axle_axis.dot(&couple) + restraint);
                ev.bogie = e;
            }
            // Forces up: bending and strut between axle and airframe.
            let planar = leg.axle.planar;
            let st = if planar {
                leg.structure.bending(defl, defl_rate)
            } else {
                leg.structure.bending_3d(defl, defl_rate, side_deflection, side_rate)
            };
            let mut strut = leg.oleo.forces(stroke, stroke_rate, st.bending);
            // The stick law's sliding strut: Coulomb's force against its motion, its sign
            // the mode's (held until the stroke rate reaches zero: [`Sim::switch_friction`]).
            let sliding = if leg.stick.is_some() && !ws.trimming { ws.stick_mode[j] } else { 0 };
            if sliding != 0 {
                strut.friction = f64::from(sliding) * strut.friction_limit;
                strut.total += strut.friction;
            }
            let ground = if leg.axle.planar && leg.steering.is_none() {
                Vector3::new(-drag - slope, 0.0, -fz)
            } else {
                -e_f * drag + e_l * side + Vector3::new(-slope, -slope_y, -fz)
            };
            // The swivel: the tyres' yaw torque against the links, actuator and damper,
            // whose reaction turns the airframe about the strut. Without one the tyres'
            // yaw torque (aligning and tread moments) acts on the airframe directly.
            let mut steer_reaction = 0.0;
            let mut tyre_yaw = tyre_torque;
            if let Some(st) = &leg.steering {
                let o = st.offset;
                let command = ws.inputs.value(st.command_input, t);
                let kick = ws.inputs.value(st.torque_input, t);
                let e = st.model.evaluate(&x[o..], command, v_fwd, tyre_torque, kick, &mut d[o..]);
                steer_reaction = -(e.torsion + e.link_damping + e.damper);
                tyre_yaw = 0.0;
                feed::<SteeringModel>(&st.ledger, &e, &mut d[lo..]);
                ev.steering = e;
            }
            let mut f_axle = ground + es * strut.total - ep * st.bending - Vector3::new(0.0, 0.0, axle_force);
            let sh = ShakerEval::new(raised, raise_rate, axle_force, v_axle.z, fz);
            feed::<Shaker>(&leg.shaker_ledger, &sh, &mut d[lo..]);
            ev.shaker = sh;
            if !planar {
                f_axle -= el * st.side_force;
            }
            leg.axle.derivatives(&v_axle, &f_axle, &mut d[leg.axle_offset..]);
            let mut f_leg = -(es * strut.total) + ep * st.bending;
            if !planar {
                f_leg += el * st.side_force;
            }
            f_air += f_leg;
            if ROTATES && !leg.mode_shape.is_empty() {
                let fz = f_leg.dot(&body_z);
                for &(k, _, phi) in &leg.mode_shape {
                    modal_force[k] += phi * fz;
                }
            }
            if rotates {
                // The leg is a massless link to its unsprung mass: its force acts on the
                // airframe with the moment it has at the axle, and its brakes' torque
                // reacts on the airframe (the couple of the ground drag below the axle).
                m_air += (r_axle - body.position).cross(&f_leg) - axle_axis * brake_reaction
                    + es * steer_reaction
                    + Vector3::z() * tyre_yaw
                    + bogie_reaction;
                brake_reaction = 0.0;
            }
            let rates = &mut d[lo..];
            ws.stick[j].on = false;
            ws.stick[j].stroke_rate = stroke_rate;
            if let Some(tau) = leg.stick.filter(|_| !ws.trimming && sliding == 0) {
                // Held: its friction is solved with the airframe's, below.
                ws.stick[j] = stick::StickLeg::held(
                    es,
                    el,
                    r_axle - body.position,
                    vrel,
                    stroke_rate,
                    strut.friction_limit,
                    tau,
                    leg.axle.mass,
                    planar,
                );
            } else {
                feed::<OleoModel>(&leg.oleo_ledger, &strut, rates);
            }
            feed::<LegParams>(&leg.structure_ledger, &st, rates);
            ev.oleo = strut;
            ev.structure = st;
            ev.axle = AxleEval { vertical_load: fz, drag_load: drag, slope_load: slope, yaw_moment: tyre_torque };
        }
        // The record is written in place: each airframe kind sets the same fields at every
        // evaluation, and the rest keep their zeros.
        m.airframe.derivatives(ac, &body, &f_air, &m_air, &u_air, m.drop_weight, &mut d[m.airframe_offset..], &mut ws.scratch.airframe);
        if ws.stick.iter().any(|s| s.on) {
            // The stick law's friction ([`stick`]): solved against the accelerations just
            // found, and applied — to the airframe as a further gear load.
            stick::solve(m, &mut ws.stick, &mut ws.stick_mobility, ac, d, &body);
            let (df, dm) = stick::apply(m, &ws.stick, d, ROTATES);
            for ((s, leg), ev) in ws.stick.iter().zip(&m.legs).zip(ws.scratch.legs.iter_mut()) {
                if s.on {
                    ev.oleo.friction = s.force;
                    ev.oleo.total += s.force;
                    feed::<OleoModel>(&leg.oleo_ledger, &ev.oleo, &mut d[lo..]);
                }
            }
            m.airframe.add_gear_load(ac, &body, &df, &dm, &mut d[m.airframe_offset..], &mut ws.scratch.airframe);
        }
        let ae = &ws.scratch.airframe;
        match m.airframe {
            Airframe::DropMass(_) => feed::<SingleLegMass>(&m.airframe_ledger, ae, &mut d[lo..]),
            Airframe::Longitudinal(_) => feed::<LongitudinalModel>(&m.airframe_ledger, ae, &mut d[lo..]),
            Airframe::RigidBody(_) => feed::<RigidBodyModel>(&m.airframe_ledger, ae, &mut d[lo..]),
            Airframe::FiveDof(_) => feed::<FiveDofModel>(&m.airframe_ledger, ae, &mut d[lo..]),
        }
        ws.scratch.t = t;
        if ROTATES {
            // A bogie's pitch is relative to the strut, which turns with the airframe.
            if let Some(q) = m.airframe.pitch_rate_index() {
                let qdot = d[m.airframe_offset + q];
                for b in m.legs.iter().filter_map(|l| l.bogie.as_ref()) {
                    d[b.offset + 1] -= qdot;
                }
            }
        }
        if ROTATES && !m.modes.is_empty() {
            let mut flex = 0.0;
            for (k, n) in m.modes.iter().enumerate() {
                let e = &mut ws.scratch.modes[k];
                n.mode.derivatives(&x[n.offset..], modal_force[k], &mut d[n.offset..], e);
                feed::<Mode>(&n.ledger, e, &mut d[lo..]);
                flex += n.mode.cg_shape * e.accel;
            }
            ws.scratch.airframe.flex_accel_z = flex;
        }
    }
}
