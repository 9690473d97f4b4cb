//! Oleo-pneumatic shock strut: physical single-stage model and tabular model.
//!
//! Frame and signs: stroke `s` along the strut axis, positive in compression, 0 at full
//! extension; closure rate ṡ positive while compressing. The strut force `F` is the axial
//! force the strut exerts, positive when it pushes the axle away from the airframe
//! (resisting compression).
//!
//! Physical model (Milwitzky & Cook, NACA Report 1154; Currey, *Aircraft Landing Gear
//! Design*, 1988):
//!
//! - Orifice (hydraulic) force, compression: F_h = ρ·A_h³ / (2·(C_d·A_n(s))²) · ṡ·|ṡ|, with
//!   A_h the hydraulic (pumping) area and A_n(s) the net orifice area left by the metering
//!   pin at stroke s. Recoil (ṡ < 0) flows through the recoil (snubber) orifice:
//!   F_h = ρ·A_rh³ / (2·(C_dr·A_r)²) · ṡ·|ṡ|.
//! - Gas spring, polytropic on absolute pressure: p = p₀·(V₀ / (V₀ − A_a·s))ⁿ, force
//!   F_g = (p − p_atm)·A_a, p₀ the pre-charge (absolute) at full extension, V₀ the gas
//!   volume there, A_a the pneumatic area.
//! - Friction: seal friction μ_s·|F_g| plus bearing friction μ_b·(|N_u| + |N_l|), where the
//!   bearing normal loads react the transverse (drag) force Q at the axle:
//!   N_u = Q·l/d, N_l = Q·(l + d)/d, with l = l₀ − s the axle-to-lower-bearing distance and
//!   d = d₀ + s the bearing separation. The Coulomb level rises to a breakout (stiction)
//!   value near zero speed (a Stribeck peak) and is regularised through zero:
//!   F_f = F_c·(1 + (k_b − 1)·exp(−(ṡ/v_s)²))·tanh(ṡ/v_r). The strut thus creeps below v_r
//!   and breaks out once the net force exceeds k_b·F_c.
//!
//!   That is the regularised law (`friction.law = "regularised"`, the default), and v_r is
//!   a modelling choice as much as a numerical one. A drop strokes at metres a second and
//!   does not notice it: at the default 0.01 m/s every drop figure is within 0.5 % of
//!   v_r = 1e-4 m/s. A strut rolling over a rough runway moves at centimetres a second and
//!   is stuck much of the time, and its creep at up to v_r damps what a stuck strut passes
//!   on: at 0.01 m/s the single-aisle's ride RMS reads 1–3 % low against ideal stick.
//!   Smaller v_r costs steps: the law's slope F_c/v_r on the unsprung mass is the stiffest
//!   mode an explicit step sees.
//!
//!   The stick law (`friction.law = "stick"`) is ideal Coulomb friction with stiction: a
//!   sliding strut feels F_c·S(ṡ)·sign(ṡ), S(ṡ) = 1 + (k_b − 1)·exp(−(ṡ/v_s)²) the Stribeck
//!   factor above, until its closure rate reaches zero (located in time by the adaptive
//!   integrators); a strut at rest is held by whatever force keeps it there, up to the
//!   breakout force F_c·S(0) = k_b·F_c. That force is not the strut's alone to know — it
//!   cancels the closure acceleration the rest of the system gives, through the unsprung
//!   mass and the airframe — so the system solves it each evaluation
//!   ([`crate::system::stick`]), holding what closure rate the integration leaves to rest
//!   over τ (`stick_time`, 3 ms). There is no creep and no regularisation velocity: over a
//!   rough runway it gives the ideal-stick figures (those of the regularised law as
//!   v_r → 0, under an implicit integrator) within 0.3 %, in about the evaluations of the
//!   regularised law at 0.01 m/s.
//! - End stops: unilateral springs with damping beyond s < 0 and s > S; the damping grows
//!   with penetration p over a ramp depth d (F = k·p + c·ramp(p/d)·ṗ, Hunt–Crossley's
//!   form), so the force is continuous when a stop is reached instead of jumping by c·ṡ.
//!
//! The pre-processor ([`OleoModel::build`]) turns the data into tables on a fine uniform
//! stroke grid (orifice coefficient, gas force and its exact running integral, the stored
//! gas energy) so the step loop never raises to a power or divides by an area.

use serde::{Deserialize, Serialize};

use super::{smooth_sign, ChannelDecl, Checks, EnergyDecl, EnergyKind, Subsystem, P_ATM};
use crate::table::{Table1, Table2};

/// Oleo data file: `kind = "physical"` or `kind = "tabular"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum OleoParams {
    Physical(PhysicalOleo),
    Tabular(TabularOleo),
}

/// Physical single-stage oleo-pneumatic strut data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicalOleo {
    /// Total stroke S from full extension to the compression stop (m).
    pub stroke: f64,
    /// Pneumatic area A_a compressing the gas (m²); π/4·d² of the piston.
    pub pneumatic_area: f64,
    /// Hydraulic (pumping) area A_h forcing oil through the orifice (m²).
    pub hydraulic_area: f64,
    /// Oil density ρ (kg/m³). Turning it up raises the orifice force in proportion.
    #[serde(default = "default_oil_density")]
    pub oil_density: f64,
    /// Metering-pin orifice: net area against stroke.
    pub orifice: OrificeTable,
    /// Discharge coefficient C_d of the main orifice (–). The orifice force scales with
    /// 1/C_d²: the dominant uncertainty of drop results.
    pub discharge_coefficient: f64,
    /// Recoil (snubber) orifice area A_r (m²).
    pub recoil_area: f64,
    /// Discharge coefficient C_dr of the recoil orifice (–).
    pub recoil_discharge_coefficient: f64,
    /// Pumping area in recoil A_rh (m²); the hydraulic area when omitted.
    #[serde(default)]
    pub recoil_hydraulic_area: Option<f64>,
    pub gas: GasSpring,
    #[serde(default)]
    pub friction: StrutFriction,
    #[serde(default)]
    pub end_stops: EndStops,
    #[serde(default)]
    pub source: String,
}

fn default_oil_density() -> f64 {
    860.0
}

/// Net orifice area A_n against stroke (the metering pin), piecewise linear.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrificeTable {
    /// Stroke stations (m), strictly increasing.
    pub stroke: Vec<f64>,
    /// Net orifice area at each station (m²), each > 0 and < the hydraulic area.
    pub net_area: Vec<f64>,
}

/// Polytropic gas spring.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GasSpring {
    /// Absolute pre-charge pressure p₀ at full extension (Pa).
    pub precharge_pressure: f64,
    /// Gas volume V₀ at full extension (m³). Must exceed the swept volume A_a·S.
    pub volume: f64,
    /// Polytropic index n: 1 isothermal, about 1.3 for fast compression.
    #[serde(default = "one")]
    pub polytropic_index: f64,
    /// Ambient pressure acting outside the strut (Pa).
    #[serde(default = "p_atm")]
    pub atmospheric_pressure: f64,
}

fn one() -> f64 {
    1.0
}
fn p_atm() -> f64 {
    P_ATM
}

/// Seal and bearing friction with stiction breakout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StrutFriction {
    /// Seal friction as a fraction μ_s of the gas force (–).
    #[serde(default)]
    pub seal_coefficient: f64,
    /// Bearing friction coefficient μ_b on the bearing normal loads (–).
    #[serde(default)]
    pub bearing_coefficient: f64,
    /// Bearing separation d₀ at full extension (m).
    #[serde(default = "default_bearing_sep")]
    pub bearing_separation: f64,
    /// Axle to lower bearing l₀ at full extension (m).
    #[serde(default = "default_axle_offset")]
    pub axle_to_lower_bearing: f64,
    /// Breakout factor k_b ≥ 1: static over sliding friction.
    #[serde(default = "default_breakout")]
    pub breakout_factor: f64,
    /// Stribeck velocity v_s over which breakout decays to sliding (m/s).
    #[serde(default = "default_stribeck")]
    pub stribeck_velocity: f64,
    /// How the friction holds a strut at rest: `"regularised"` (the default) or `"stick"`
    /// (see the module notes). A configuration's `[strut_friction]` sets it for every leg.
    #[serde(default)]
    pub law: FrictionLaw,
    /// Regularisation velocity v_r of the friction sign under the regularised law (m/s).
    /// Smaller is closer to ideal Coulomb friction but makes the equations stiffer: 0.01
    /// suits drops and touchdowns; a rough runway's ride figures want the stick law.
    #[serde(default = "default_vreg")]
    pub regularisation_velocity: f64,
    /// Under the stick law, the time τ over which a held strut's leftover closure rate
    /// (what the integration's tolerance leaves) is brought back to rest (s), 3 ms by
    /// default.
    #[serde(default = "default_stick_time")]
    pub stick_time: f64,
}

/// How strut friction holds a strut at rest.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionLaw {
    /// F_c·tanh(ṡ/v_r): a strut creeps below v_r.
    #[default]
    Regularised,
    /// Ideal stick: the force that holds the strut, up to the breakout force.
    Stick,
}

fn default_stick_time() -> f64 {
    3e-3
}

fn default_bearing_sep() -> f64 {
    0.3
}
fn default_axle_offset() -> f64 {
    0.8
}
fn default_breakout() -> f64 {
    1.0
}
fn default_stribeck() -> f64 {
    0.02
}
fn default_vreg() -> f64 {
    0.01
}

impl Default for StrutFriction {
    fn default() -> Self {
        Self {
            seal_coefficient: 0.0,
            bearing_coefficient: 0.0,
            bearing_separation: default_bearing_sep(),
            axle_to_lower_bearing: default_axle_offset(),
            breakout_factor: default_breakout(),
            stribeck_velocity: default_stribeck(),
            law: FrictionLaw::Regularised,
            regularisation_velocity: default_vreg(),
            stick_time: default_stick_time(),
        }
    }
}

/// Extension and compression end stops.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndStops {
    /// Stiffness of the extension stop (N/m), engaged for s < 0.
    #[serde(default = "default_stop_k")]
    pub extension_stiffness: f64,
    /// Damping of the extension stop (N·s/m).
    #[serde(default = "default_stop_c")]
    pub extension_damping: f64,
    /// Stiffness of the compression stop (N/m), engaged for s > S.
    #[serde(default = "default_stop_k")]
    pub compression_stiffness: f64,
    /// Damping of the compression stop (N·s/m).
    #[serde(default = "default_stop_c")]
    pub compression_damping: f64,
    /// Penetration over which the stops' damping ramps up to its full value (m). Turning
    /// it down sharpens the force rise at contact (and stiffens the equations).
    #[serde(default = "default_stop_depth")]
    pub damping_depth: f64,
}

fn default_stop_depth() -> f64 {
    0.005
}

fn default_stop_k() -> f64 {
    2.0e8
}
fn default_stop_c() -> f64 {
    2.0e5
}

impl Default for EndStops {
    fn default() -> Self {
        Self {
            extension_stiffness: default_stop_k(),
            extension_damping: default_stop_c(),
            compression_stiffness: default_stop_k(),
            compression_damping: default_stop_c(),
            damping_depth: default_stop_depth(),
        }
    }
}

/// Tabular strut: spring force against stroke and damping force against closure rate and
/// stroke, as measured on a rig or given by a supplier.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TabularOleo {
    /// Total stroke S (m).
    pub stroke: f64,
    pub spring: SpringTable,
    pub damping: DampingTable,
    #[serde(default)]
    pub end_stops: EndStops,
    #[serde(default)]
    pub source: String,
}

/// Static spring force against stroke; must increase with stroke.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringTable {
    /// Stroke stations (m).
    pub stroke: Vec<f64>,
    /// Spring force (N).
    pub force: Vec<f64>,
}

/// Damping force on a grid of closure rate × stroke; `force[i][j]` at `closure_rate[i]`,
/// `stroke[j]`. Closure rate is negative in recoil.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingTable {
    /// Closure rates (m/s), strictly increasing.
    pub closure_rate: Vec<f64>,
    /// Stroke stations (m), strictly increasing.
    pub stroke: Vec<f64>,
    /// Damping force (N), one row per closure rate; same sign as the closure rate.
    pub force: Vec<Vec<f64>>,
}

impl OleoParams {
    pub fn stroke(&self) -> f64 {
        match self {
            OleoParams::Physical(p) => p.stroke,
            OleoParams::Tabular(t) => t.stroke,
        }
    }

    pub fn check(&self, c: &mut Checks) {
        match self {
            OleoParams::Physical(p) => p.check(c),
            OleoParams::Tabular(t) => t.check(c),
        }
    }

    /// The spring (gas) force at full stroke (N), from the data (checked parameters).
    pub fn full_stroke_spring_force(&self) -> f64 {
        match self {
            OleoParams::Physical(p) => gas_force_closed_form(&p.gas, p.pneumatic_area, p.stroke),
            OleoParams::Tabular(t) => {
                Table1::new(t.spring.stroke.clone(), t.spring.force.clone()).map(|s| s.eval_extrapolate(t.stroke)).unwrap_or(f64::NAN)
            }
        }
    }
}

impl PhysicalOleo {
    pub fn check(&self, c: &mut Checks) {
        c.positive("stroke", self.stroke);
        c.positive("pneumatic_area", self.pneumatic_area);
        c.positive("hydraulic_area", self.hydraulic_area);
        c.positive("oil_density", self.oil_density);
        c.in_range("discharge_coefficient", self.discharge_coefficient, 1e-3, 1.0);
        c.in_range("recoil_discharge_coefficient", self.recoil_discharge_coefficient, 1e-3, 1.0);
        c.positive("recoil_area", self.recoil_area);
        let rh = self.recoil_hydraulic_area.unwrap_or(self.hydraulic_area);
        c.positive("recoil_hydraulic_area", rh);
        c.rule(self.recoil_area < rh, "recoil_area", self.recoil_area, "must be smaller than the recoil hydraulic area");
        if let Some(_t) = c.table("orifice", "stroke", &self.orifice.stroke, "net_area", &self.orifice.net_area) {
            // Field names are formatted only for a value that breaks its rule.
            for (i, &a) in self.orifice.net_area.iter().enumerate() {
                if !(a > 0.0) {
                    c.rule(false, &format!("orifice.net_area[{i}]"), a, "must be greater than 0");
                }
                if !(a < self.hydraulic_area) {
                    c.rule(
                        false,
                        &format!("orifice.net_area[{i}]"),
                        a,
                        &format!("orifice area must be smaller than the hydraulic area ({} m²)", self.hydraulic_area),
                    );
                }
            }
        }
        let g = &self.gas;
        c.positive("gas.precharge_pressure", g.precharge_pressure);
        c.positive("gas.volume", g.volume);
        c.in_range("gas.polytropic_index", g.polytropic_index, 1.0, 1.67);
        c.non_negative("gas.atmospheric_pressure", g.atmospheric_pressure);
        c.rule(
            g.precharge_pressure > g.atmospheric_pressure,
            "gas.precharge_pressure",
            g.precharge_pressure,
            "absolute pre-charge must exceed the atmospheric pressure",
        );
        let swept = self.pneumatic_area * self.stroke;
        c.rule(
            swept < g.volume,
            "gas.volume",
            g.volume,
            &format!("must exceed the swept gas volume pneumatic_area × stroke = {swept:.6} m³"),
        );
        check_friction(&self.friction, c);
        check_stops(&self.end_stops, c);
    }
}

fn check_friction(f: &StrutFriction, c: &mut Checks) {
    c.in_range("friction.seal_coefficient", f.seal_coefficient, 0.0, 1.0);
    c.in_range("friction.bearing_coefficient", f.bearing_coefficient, 0.0, 1.0);
    c.positive("friction.bearing_separation", f.bearing_separation);
    c.positive("friction.axle_to_lower_bearing", f.axle_to_lower_bearing);
    c.in_range("friction.breakout_factor", f.breakout_factor, 1.0, 10.0);
    c.positive("friction.stribeck_velocity", f.stribeck_velocity);
    c.positive("friction.regularisation_velocity", f.regularisation_velocity);
    c.in_range("friction.stick_time", f.stick_time, 1e-6, 0.1);
}

fn check_stops(s: &EndStops, c: &mut Checks) {
    c.positive("end_stops.extension_stiffness", s.extension_stiffness);
    c.non_negative("end_stops.extension_damping", s.extension_damping);
    c.positive("end_stops.compression_stiffness", s.compression_stiffness);
    c.non_negative("end_stops.compression_damping", s.compression_damping);
    c.positive("end_stops.damping_depth", s.damping_depth);
}

impl TabularOleo {
    pub fn check(&self, c: &mut Checks) {
        c.positive("stroke", self.stroke);
        if let Some(t) = c.table("spring", "stroke", &self.spring.stroke, "force", &self.spring.force) {
            c.rule(t.is_increasing(), "spring.force", format!("{:?}", self.spring.force), "spring force must increase with stroke");
        }
        let d = &self.damping;
        if let Err(e) = Table2::new(d.closure_rate.clone(), d.stroke.clone(), d.force.clone()) {
            c.errors.push(super::ParamError::new("damping", "table", format!("damping table {e}")));
        } else {
            for (i, row) in d.force.iter().enumerate() {
                for (j, &f) in row.iter().enumerate() {
                    let v = d.closure_rate[i];
                    c.rule(
                        f * v >= 0.0,
                        &format!("damping.force[{i}][{j}]"),
                        f,
                        "damping force must have the sign of the closure rate (it must dissipate)",
                    );
                }
            }
        }
        check_stops(&self.end_stops, c);
    }
}

/// Number of stations of the pre-processed stroke tables.
const GRID: usize = 1024;

/// What the strut exerts at one instant, for forces and outputs.
#[derive(Debug, Clone, Copy, Default)]
pub struct StrutForces {
    /// Stroke s (m), positive in compression.
    pub stroke: f64,
    /// Closure rate ṡ (m/s), positive while compressing.
    pub stroke_rate: f64,
    /// Total axial force F (N), positive in compression.
    pub total: f64,
    /// Gas (or tabular spring) force (N).
    pub spring: f64,
    /// Orifice (or tabular damping) force (N).
    pub damping: f64,
    /// Seal and bearing friction (N).
    pub friction: f64,
    /// End-stop force (N), negative at the extension stop.
    pub stop: f64,
    /// Elastic part of the end-stop force (N), for the energy ledger.
    pub stop_elastic: f64,
    /// Absolute gas pressure (Pa); 0 for the tabular model.
    pub gas_pressure: f64,
    /// Under the stick law, the largest friction force the seals and bearings give at
    /// this closure rate (N): the breakout force at rest; the friction itself is solved
    /// with the airframe ([`crate::system::stick`]) and is 0 here.
    pub friction_limit: f64,
}

/// The assembled oleo: data turned into step-loop tables.
#[derive(Debug, Clone)]
pub struct OleoModel {
    pub stroke: f64,
    kind: Kind,
    stops: EndStops,
    spring: std::sync::Arc<SpringCurve>,
}

/// The spring (gas) force on the stroke grid and its running integral: the costliest part
/// of the pre-processing, shared between struts whose gas, pneumatic area and stroke agree
/// (a study sampling the orifice rebuilds only the orifice table).
#[derive(Debug, Clone, PartialEq)]
pub struct SpringCurve {
    table: Table1,
    cum: Vec<f64>,
}

/// What a physical strut's spring curve depends on: gas, pneumatic area, stroke.
pub type SpringKey = (GasSpring, f64, f64);

/// What a physical strut's orifice table depends on: the metering pin, oil density,
/// hydraulic area and stroke (not the discharge coefficient, a factor outside it).
pub type OrificeKey = (OrificeTable, f64, f64, f64);

/// Pre-processed curves a new strut may take from an earlier one with the same keys.
#[derive(Debug, Clone, Default)]
pub struct SharedCurves {
    pub spring: Option<std::sync::Arc<SpringCurve>>,
    pub orifice: Option<std::sync::Arc<Table1>>,
}

#[derive(Debug, Clone)]
enum Kind {
    Physical {
        /// ρ·A_h³/(2·A_n(s)²) on the stroke grid, shared by struts that differ only in C_d;
        /// the orifice coefficient is this over C_d².
        k_compression: std::sync::Arc<Table1>,
        /// 1/C_d².
        inv_cd2: f64,
        k_recoil: f64,
        pneumatic_area: f64,
        atmospheric: f64,
        friction: StrutFriction,
    },
    Tabular {
        damping: Table2,
    },
}

impl OleoModel {
    /// The pre-processor: tables on a uniform stroke grid from −5 % to 105 % of the stroke.
    /// Call only on checked parameters.
    pub fn build(p: &OleoParams) -> Self {
        Self::build_sharing(p, SharedCurves::default())
    }

    /// What the orifice table of these parameters depends on (physical struts).
    pub fn orifice_key(p: &OleoParams) -> Option<OrificeKey> {
        match p {
            OleoParams::Physical(o) => Some((o.orifice.clone(), o.oil_density, o.hydraulic_area, o.stroke)),
            OleoParams::Tabular(_) => None,
        }
    }

    /// The built orifice table, to share with struts of the same [`OleoModel::orifice_key`].
    pub fn orifice_curve(&self) -> Option<std::sync::Arc<Table1>> {
        match &self.kind {
            Kind::Physical { k_compression, .. } => Some(k_compression.clone()),
            Kind::Tabular { .. } => None,
        }
    }

    /// What the spring curve of these parameters depends on (physical struts).
    pub fn spring_key(p: &OleoParams) -> Option<SpringKey> {
        match p {
            OleoParams::Physical(o) => Some((o.gas.clone(), o.pneumatic_area, o.stroke)),
            OleoParams::Tabular(_) => None,
        }
    }

    /// The built spring curve, to share with struts of the same [`OleoModel::spring_key`].
    pub fn spring_curve(&self) -> std::sync::Arc<SpringCurve> {
        self.spring.clone()
    }

    /// As [`OleoModel::build`], reusing curves built for struts with the same spring and
    /// orifice keys.
    pub fn build_sharing(p: &OleoParams, shared: SharedCurves) -> Self {
        let SharedCurves { spring, orifice: k_shared } = shared;
        match p {
            OleoParams::Physical(o) => {
                let (lo, hi) = (-0.05 * o.stroke, 1.05 * o.stroke);
                let grid: Vec<f64> = (0..GRID).map(|i| lo + (hi - lo) * i as f64 / (GRID - 1) as f64).collect();
                let k_compression = k_shared.unwrap_or_else(|| {
                    let orifice = Table1::new(o.orifice.stroke.clone(), o.orifice.net_area.clone()).expect("checked orifice table");
                    let kc: Vec<f64> = grid
                        .iter()
                        .map(|&s| {
                            let an = orifice.eval(s);
                            o.oil_density * o.hydraulic_area.powi(3) / (2.0 * an * an)
                        })
                        .collect();
                    std::sync::Arc::new(Table1::new(grid.clone(), kc).expect("grid increases"))
                });
                let rh = o.recoil_hydraulic_area.unwrap_or(o.hydraulic_area);
                let k_recoil = o.oil_density * rh.powi(3) / (2.0 * (o.recoil_discharge_coefficient * o.recoil_area).powi(2));
                // The gas force beyond the compression stop is held at its stop value's trend
                // by clamping the volume ratio; the stop takes over there.
                let spring = spring.unwrap_or_else(|| {
                    let fg: Vec<f64> =
                        grid.iter().map(|&s| gas_force_closed_form(&o.gas, o.pneumatic_area, s.min(o.stroke * 1.05))).collect();
                    let table = Table1::new(grid.clone(), fg).expect("grid increases");
                    let cum = table.cumulative_integral();
                    std::sync::Arc::new(SpringCurve { table, cum })
                });
                OleoModel {
                    stroke: o.stroke,
                    kind: Kind::Physical {
                        k_compression,
                        inv_cd2: 1.0 / (o.discharge_coefficient * o.discharge_coefficient),
                        k_recoil,
                        pneumatic_area: o.pneumatic_area,
                        atmospheric: o.gas.atmospheric_pressure,
                        friction: o.friction.clone(),
                    },
                    stops: o.end_stops.clone(),
                    spring,
                }
            }
            OleoParams::Tabular(t) => {
                let table = Table1::new(t.spring.stroke.clone(), t.spring.force.clone()).expect("checked spring table");
                let cum = table.cumulative_integral();
                let spring = std::sync::Arc::new(SpringCurve { table, cum });
                let d = &t.damping;
                OleoModel {
                    stroke: t.stroke,
                    kind: Kind::Tabular {
                        damping: Table2::new(d.closure_rate.clone(), d.stroke.clone(), d.force.clone()).expect("checked"),
                    },
                    stops: t.end_stops.clone(),
                    spring,
                }
            }
        }
    }

    /// The stick law's time τ (s), where the strut has friction under it.
    pub fn stick_time(&self) -> Option<f64> {
        match &self.kind {
            Kind::Physical { friction: f, .. }
                if f.law == FrictionLaw::Stick && (f.seal_coefficient > 0.0 || f.bearing_coefficient > 0.0) =>
            {
                Some(f.stick_time)
            }
            _ => None,
        }
    }

    /// Spring (gas) force at stroke s (N), from the pre-processed table.
    #[inline]
    pub fn spring_force(&self, s: f64) -> f64 {
        self.spring.table.eval_extrapolate(s)
    }

    /// Energy stored in the spring from full extension to stroke s (J): the exact integral
    /// of the tabulated force, so the energy ledger balances to integration accuracy.
    pub fn spring_energy(&self, s: f64) -> f64 {
        let sp = &self.spring.table;
        let x0 = sp.x()[0];
        let base = sp.integral_at(&self.spring.cum, 0.0);
        if s < x0 {
            // Below the table the force is extrapolated linearly: integrate that exactly.
            let f0 = sp.y()[0];
            let k = sp.slope_at(x0);
            let ds = s - x0;
            return f0 * ds + 0.5 * k * ds * ds - base;
        }
        let xe = *sp.x().last().unwrap();
        if s > xe {
            let fe = *sp.y().last().unwrap();
            let k = sp.slope_at(xe);
            let ds = s - xe;
            return sp.integral_at(&self.spring.cum, xe) + fe * ds + 0.5 * k * ds * ds - base;
        }
        sp.integral_at(&self.spring.cum, s) - base
    }

    /// The stroke at which the extension stop holds the strut's pre-load with the leg
    /// hanging free (m, negative: into the stop).
    pub fn hanging_stroke(&self) -> f64 {
        -self.spring_force(0.0).max(0.0) / self.stops.extension_stiffness
    }

    /// Elastic energy in the end stops at stroke s (J).
    pub fn stop_energy(&self, s: f64) -> f64 {
        if s < 0.0 {
            0.5 * self.stops.extension_stiffness * s * s
        } else if s > self.stroke {
            0.5 * self.stops.compression_stiffness * (s - self.stroke).powi(2)
        } else {
            0.0
        }
    }

    /// Strut forces at stroke s and closure rate ṡ, with transverse axle load `q` (N) for
    /// the bearing friction.
    #[inline(always)]
    pub fn forces(&self, s: f64, sdot: f64, q: f64) -> StrutForces {
        let spring = self.spring_force(s);
        let mut friction_limit = 0.0;
        let (damping, friction, gas_pressure) = match &self.kind {
            Kind::Physical { k_compression, inv_cd2, k_recoil, pneumatic_area, atmospheric, friction } => {
                let k = if sdot >= 0.0 { k_compression.eval(s) * inv_cd2 } else { *k_recoil };
                let fh = k * sdot * sdot.abs();
                let mut ff = 0.0;
                let f = friction;
                if f.seal_coefficient > 0.0 || f.bearing_coefficient > 0.0 {
                    let l = (f.axle_to_lower_bearing - s).max(0.0);
                    let d = (f.bearing_separation + s).max(1e-3);
                    let bearing = q.abs() * (l / d + (l + d) / d);
                    let coulomb = f.seal_coefficient * spring.abs() + f.bearing_coefficient * bearing;
                    let r = sdot / f.stribeck_velocity;
                    // exp(−r²) is below 1e-11 past |r| = 5: skip it on fast strokes.
                    let stribeck =
                        if f.breakout_factor > 1.0 && r.abs() < 5.0 { 1.0 + (f.breakout_factor - 1.0) * (-r * r).exp() } else { 1.0 };
                    if f.law == FrictionLaw::Stick {
                        friction_limit = coulomb * stribeck;
                    } else {
                        ff = coulomb * stribeck * smooth_sign(sdot, f.regularisation_velocity);
                    }
                }
                (fh, ff, spring / pneumatic_area + atmospheric)
            }
            Kind::Tabular { damping } => (damping.eval(sdot, s), 0.0, 0.0),
        };
        let st = &self.stops;
        let (stop, stop_elastic) = if s < 0.0 {
            let el = st.extension_stiffness * s;
            let c = st.extension_damping * super::contact_ramp(-s, st.damping_depth);
            ((el + c * sdot).min(0.0), el)
        } else if s > self.stroke {
            let p = s - self.stroke;
            let el = st.compression_stiffness * p;
            let c = st.compression_damping * super::contact_ramp(p, st.damping_depth);
            ((el + c * sdot).max(0.0), el)
        } else {
            (0.0, 0.0)
        };
        StrutForces {
            stroke: s,
            stroke_rate: sdot,
            total: spring + damping + friction + stop,
            spring,
            damping,
            friction,
            stop,
            stop_elastic,
            gas_pressure,
            friction_limit,
        }
    }

    /// Energy stored in the gas spring and the end stops at stroke s (J).
    pub fn stored_energy(&self, s: f64) -> f64 {
        self.spring_energy(s) + self.stop_energy(s)
    }

    /// The stroke at which the spring alone carries `load` (N), by bisection on the
    /// monotonic spring table; `None` if the load is beyond the stroke.
    pub fn static_stroke(&self, load: f64) -> Option<f64> {
        if load <= self.spring_force(0.0) {
            return Some(0.0);
        }
        if load > self.spring_force(self.stroke) {
            return None;
        }
        let (mut a, mut b) = (0.0, self.stroke);
        for _ in 0..100 {
            let m = 0.5 * (a + b);
            if self.spring_force(m) < load {
                a = m;
            } else {
                b = m;
            }
        }
        Some(0.5 * (a + b))
    }
}

impl Subsystem for OleoModel {
    type Eval = StrutForces;
    const CHANNELS: &'static [ChannelDecl<StrutForces>] = &[
        ChannelDecl { name: "oleo.stroke", unit: "m", get: |e| e.stroke },
        ChannelDecl { name: "oleo.stroke_rate", unit: "m/s", get: |e| e.stroke_rate },
        ChannelDecl { name: "oleo.force", unit: "N", get: |e| e.total },
        ChannelDecl { name: "oleo.gas_force", unit: "N", get: |e| e.spring },
        ChannelDecl { name: "oleo.orifice_force", unit: "N", get: |e| e.damping },
        ChannelDecl { name: "oleo.friction_force", unit: "N", get: |e| e.friction },
        ChannelDecl { name: "oleo.stop_force", unit: "N", get: |e| e.stop },
        ChannelDecl { name: "oleo.gas_pressure", unit: "Pa", get: |e| e.gas_pressure },
    ];
    const ENERGY: &'static [EnergyDecl] = &[
        EnergyDecl { name: "orifice", what: "dissipated by the oleo orifices", kind: EnergyKind::Dissipated },
        EnergyDecl { name: "strut_friction", what: "dissipated by seal and bearing friction", kind: EnergyKind::Dissipated },
        EnergyDecl { name: "stop_damping", what: "dissipated by end-stop damping", kind: EnergyKind::Dissipated },
    ];
    #[inline]
    fn power(e: &StrutForces, out: &mut [f64]) {
        out[0] = e.damping * e.stroke_rate;
        out[1] = e.friction * e.stroke_rate;
        out[2] = (e.stop - e.stop_elastic) * e.stroke_rate;
    }
}

impl super::NumberFields for OleoParams {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        let OleoParams::Physical(o) = self else { return None };
        Some(match path {
            "stroke" => &mut o.stroke,
            "pneumatic_area" => &mut o.pneumatic_area,
            "hydraulic_area" => &mut o.hydraulic_area,
            "oil_density" => &mut o.oil_density,
            "discharge_coefficient" => &mut o.discharge_coefficient,
            "recoil_area" => &mut o.recoil_area,
            "recoil_discharge_coefficient" => &mut o.recoil_discharge_coefficient,
            "gas.precharge_pressure" => &mut o.gas.precharge_pressure,
            "gas.volume" => &mut o.gas.volume,
            "gas.polytropic_index" => &mut o.gas.polytropic_index,
            "gas.atmospheric_pressure" => &mut o.gas.atmospheric_pressure,
            "friction.seal_coefficient" => &mut o.friction.seal_coefficient,
            "friction.bearing_coefficient" => &mut o.friction.bearing_coefficient,
            "friction.bearing_separation" => &mut o.friction.bearing_separation,
            "friction.axle_to_lower_bearing" => &mut o.friction.axle_to_lower_bearing,
            "friction.breakout_factor" => &mut o.friction.breakout_factor,
            "friction.stribeck_velocity" => &mut o.friction.stribeck_velocity,
            "friction.regularisation_velocity" => &mut o.friction.regularisation_velocity,
            "friction.stick_time" => &mut o.friction.stick_time,
            "end_stops.extension_stiffness" => &mut o.end_stops.extension_stiffness,
            "end_stops.extension_damping" => &mut o.end_stops.extension_damping,
            "end_stops.compression_stiffness" => &mut o.end_stops.compression_stiffness,
            "end_stops.compression_damping" => &mut o.end_stops.compression_damping,
            "end_stops.damping_depth" => &mut o.end_stops.damping_depth,
            _ => return None,
        })
    }
}

/// Closed-form polytropic gas force (N) at stroke s: (p₀·(V₀/(V₀ − A·s))ⁿ − p_atm)·A.
pub fn gas_force_closed_form(g: &GasSpring, area: f64, s: f64) -> f64 {
    let v = (g.volume - area * s).max(1e-3 * g.volume);
    (g.precharge_pressure * (g.volume / v).powf(g.polytropic_index) - g.atmospheric_pressure) * area
}

/// Closed-form static stroke for a load on the gas spring alone:
/// s = (V₀/A)·(1 − (p₀/(p_atm + F/A))^(1/n)).
pub fn static_stroke_closed_form(g: &GasSpring, area: f64, load: f64) -> f64 {
    let p = g.atmospheric_pressure + load / area;
    g.volume / area * (1.0 - (g.precharge_pressure / p).powf(1.0 / g.polytropic_index))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The single-aisle main-gear strut of a published open-source taxiing-vibration model's
    /// data set: p₀ 4.4 MPa, piston 190 mm, V₀ 17.9 L, A_h 19 400 mm², orifice 470 → 320 mm²,
    /// C_d 0.69.
    pub fn reference_oleo() -> PhysicalOleo {
        PhysicalOleo {
            stroke: 0.5,
            pneumatic_area: std::f64::consts::PI / 4.0 * 0.19 * 0.19,
            hydraulic_area: 19_400e-6,
            oil_density: 860.0,
            orifice: OrificeTable { stroke: vec![0.0, 0.22, 0.24, 0.5], net_area: vec![470e-6, 470e-6, 320e-6, 320e-6] },
            discharge_coefficient: 0.69,
            recoil_area: 150e-6,
            recoil_discharge_coefficient: 0.6,
            recoil_hydraulic_area: None,
            gas: GasSpring { precharge_pressure: 4.4e6, volume: 17.9e-3, polytropic_index: 1.0, atmospheric_pressure: P_ATM },
            friction: StrutFriction::default(),
            end_stops: EndStops::default(),
            source: String::new(),
        }
    }

    /// The data set's units check: at 3 m/s closure the orifice force of this strut is
    /// about 250 kN. Closed form: 860·0.0194³/(2·(0.69·470e-6)²)·9 = 268.7 kN.
    #[test]
    fn orifice_force_matches_closed_form_and_reference() {
        let o = reference_oleo();
        let m = OleoModel::build(&OleoParams::Physical(o.clone()));
        let f = m.forces(0.1, 3.0, 0.0).damping;
        let closed = 860.0 * 0.0194f64.powi(3) / (2.0 * (0.69 * 470e-6f64).powi(2)) * 9.0;
        assert!((f - closed).abs() / closed < 1e-9, "{f} vs {closed}");
        assert!((f - 250e3).abs() / 250e3 < 0.1, "{f}");
        // Recoil uses its own orifice and has the sign of the closure rate.
        let fr = m.forces(0.1, -1.0, 0.0).damping;
        let closed_r = 860.0 * 0.0194f64.powi(3) / (2.0 * (0.6 * 150e-6f64).powi(2));
        assert!((fr + closed_r).abs() / closed_r < 1e-9);
    }

    /// The tabulated gas force and its stored energy agree with the closed forms
    /// (polytropic law, and ∫F ds = p₀V₀ ln(V₀/V) − p_atm·A·s for n = 1).
    #[test]
    fn gas_spring_table_matches_closed_form() {
        for n in [1.0, 1.3] {
            let mut o = reference_oleo();
            o.gas.polytropic_index = n;
            let m = OleoModel::build(&OleoParams::Physical(o.clone()));
            for k in 0..=50 {
                let s = 0.45 * k as f64 / 50.0;
                let exact = gas_force_closed_form(&o.gas, o.pneumatic_area, s);
                assert!((m.spring_force(s) - exact).abs() / exact < 2e-5, "n={n} s={s}");
            }
        }
        let o = reference_oleo();
        let m = OleoModel::build(&OleoParams::Physical(o.clone()));
        let s = 0.4;
        let v = o.gas.volume - o.pneumatic_area * s;
        let exact = o.gas.precharge_pressure * o.gas.volume * (o.gas.volume / v).ln() - P_ATM * o.pneumatic_area * s;
        assert!((m.spring_energy(s) - exact).abs() / exact < 1e-5, "{} vs {exact}", m.spring_energy(s));
    }

    /// Static stroke from the pre-processed table equals the gas-law closed form.
    #[test]
    fn static_stroke_matches_gas_law() {
        let o = reference_oleo();
        let m = OleoModel::build(&OleoParams::Physical(o.clone()));
        let load = 300e3;
        let s = m.static_stroke(load).unwrap();
        let exact = static_stroke_closed_form(&o.gas, o.pneumatic_area, load);
        assert!((s - exact).abs() < 1e-5, "{s} vs {exact}");
    }

    /// Friction opposes motion, is proportional to the gas force through μ_s, rises with
    /// the transverse load through the bearings, and shows the breakout peak near zero.
    #[test]
    fn friction_opposes_motion_and_breaks_out() {
        let mut o = reference_oleo();
        o.friction.seal_coefficient = 0.05;
        o.friction.bearing_coefficient = 0.1;
        o.friction.breakout_factor = 1.5;
        let m = OleoModel::build(&OleoParams::Physical(o));
        let s = 0.2;
        let fg = m.spring_force(s);
        let fast = m.forces(s, 1.0, 0.0).friction;
        assert!((fast - 0.05 * fg).abs() / (0.05 * fg) < 1e-6);
        assert!(m.forces(s, -1.0, 0.0).friction < 0.0);
        let with_drag = m.forces(s, 1.0, 50e3).friction;
        let l = 0.8 - s;
        let d = 0.3 + s;
        let bearing = 50e3 * (l / d + (l + d) / d);
        assert!((with_drag - fast - 0.1 * bearing).abs() < 1e-3 * with_drag);
        let near_zero = m.forces(s, 0.03, 0.0).friction;
        assert!(near_zero > fast, "breakout peak: {near_zero} vs {fast}");
    }

    /// Regression: entering an end stop made the force jump by c·ṡ (400 kN at 2 m/s), a
    /// step the optimiser's stroke-margin gradients tripped on. With the damping ramp the
    /// stop force just past contact is only the spring's, and reaches k·p + c·ṗ past the
    /// ramp depth.
    #[test]
    fn end_stop_force_is_continuous_at_contact() {
        let m = OleoModel::build(&OleoParams::Physical(reference_oleo()));
        let e = 1e-9;
        assert!(m.forces(0.5 + e, 2.0, 0.0).stop.abs() < 1.0, "{}", m.forces(0.5 + e, 2.0, 0.0).stop);
        assert!(m.forces(-e, -2.0, 0.0).stop.abs() < 1.0);
        let deep = m.forces(0.5 + 0.01, 2.0, 0.0).stop;
        assert!((deep - (2e8 * 0.01 + 2e5 * 2.0)).abs() < 1e-6 * deep);
    }

    #[test]
    fn checks_reject_non_physical_data() {
        let mut o = reference_oleo();
        o.orifice.net_area[1] = 0.03; // larger than the hydraulic area
        o.gas.volume = 0.01; // less than the swept 0.0142 m³
        let mut c = Checks::default();
        o.check(&mut c);
        let fields: Vec<_> = c.errors.iter().map(|e| e.field.as_str()).collect();
        assert!(fields.contains(&"orifice.net_area[1]"), "{fields:?}");
        assert!(fields.contains(&"gas.volume"), "{fields:?}");
    }

    /// The tabular strut reproduces its tables and its spring energy integral.
    #[test]
    fn tabular_strut_reads_its_tables() {
        let t = TabularOleo {
            stroke: 0.4,
            spring: SpringTable { stroke: vec![0.0, 0.4], force: vec![100e3, 500e3] },
            damping: DampingTable {
                closure_rate: vec![-2.0, 0.0, 2.0],
                stroke: vec![0.0, 0.4],
                force: vec![vec![-400e3, -400e3], vec![0.0, 0.0], vec![200e3, 300e3]],
            },
            end_stops: EndStops::default(),
            source: String::new(),
        };
        let mut c = Checks::default();
        t.check(&mut c);
        assert!(c.errors.is_empty(), "{:?}", c.errors);
        let m = OleoModel::build(&OleoParams::Tabular(t));
        let f = m.forces(0.2, 1.0, 0.0);
        assert!((f.spring - 300e3).abs() < 1e-6);
        assert!((f.damping - 125e3).abs() < 1e-6);
        assert!((m.spring_energy(0.4) - 0.5 * (100e3 + 500e3) * 0.4).abs() < 1e-6);
    }
}
