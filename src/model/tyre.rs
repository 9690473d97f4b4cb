//! Tyre: vertical load–deflection with damping and rim bottoming, stylus contact, rolling
//! radius, and the longitudinal force from slip through a relaxation-length model.
//!
//! Frame and signs: deflection δ ≥ 0 is the radial compression of the tyre at the contact
//! (unloaded radius minus the axle height above the ground under it — the "stylus" model,
//! which ignores the tyre's envelopment of short bumps). The vertical force F_z ≥ 0 pushes
//! the axle up; the tyre never pulls. The longitudinal force on the wheel at the contact is
//! the drag D, positive aft.
//!
//! Vertical: F_z = max(0, F_el(δ) + c·ramp(δ/d)·δ̇) while δ > 0 — the damping grows over
//! the first d of deflection (Hunt–Crossley's form), so the force is continuous at
//! touchdown instead of jumping by c·δ̇ — where F_el is either a user table
//! (manufacturer data) or the Smiley & Horne correlation for Type VII cross-ply tyres
//! (NASA TR R-64, 1960; also NACA TN 4110):
//!     F_el = C_z·(p + p₀)·w·√(w·d)·(δ/w − 0.03), C_z = 2.4, p₀ = 0.08·p_r,
//! p the inflation and p_r the rated pressure, w the section width, d the outside diameter;
//! below δ/w = 0.03 (their fit's offset) a quadratic start joins it with matching slope
//! and value so the force rises from zero at first contact. Past the bottoming deflection
//! the rim adds a stiff spring. R-64's constants are for cross-ply tyres: for radials use
//! the manufacturer's table.
//!
//! Step-aware relaxation: the relaxation law is first order with the rate
//! λ = (V_r + v_0)/σ_e, and past the friction peak σ_e falls to its floor, so λ can reach
//! thousands per second — faster than a fixed RK4 step resolves (RK4 is stable only for
//! h·λ < 2.78). With a fixed step h the model relaxes at λ_h = λ/(1 + (h·λ)⁴)^¼ instead:
//! λ itself while h·λ is small (the error is below 10⁻⁴ for h·λ < 0.1), and about 1/h when
//! the law is faster than a step, which is where the exact solution has already reached its
//! quasi-steady slip within the step. The slip is then stable for any step and converges to
//! the exact law as h → 0; with the adaptive integrator (h = 0) the law is exact. The
//! transient the step must still resolve — relaxation at small slip, σ/(V + v₀), which
//! sets the spin-up drag rise — is checked against the step when a configuration is loaded.
//!
//! Rolling radius: R_e = R₀ − δ/3 (the usual aircraft-tyre approximation, R-64 §"rolling
//! radius") is the kinematic radius of the slip ratio only. The contact forces act at the
//! loaded radius R_l = R₀ − δ below the axle, so the drag's moment about the axle is D·R_l
//! (Pacejka's wheel equation) and the power the slip dissipates is D·(V_x − ω·R_l).
//!
//! Longitudinal: a transient slip κ obeys the first-order relaxation law with Pacejka's
//! slip-dependent relaxation length (Pacejka, *Tire and Vehicle Dynamics*, 2006, §7.2):
//!     σ_e(κ)·dκ/dt = V_sx − (V_r + min(V_r, v_0))·κ,   σ_e = σ·max(1 − |κ|/κ_p, s_min)
//! while in contact, with V_sx = V_x − ω·R_e the slip velocity, V_r = max(|V_x|, |ω·R_e|)
//! the reference speed of the slip ratio (a spinning wheel on a still surface has slip −1,
//! not −∞), σ the relaxation length at small slip, v_0 a small floor speed (fading below
//! v_0, so that at standstill a held wheel's tread is a spring and does not creep) and
//! σ_e the relaxation length scaled by the local slope of μ(κ) over its slope at zero, so
//! a sliding contact responds at once instead of storing a tread deflection it cannot
//! have. Off the ground κ relaxes to zero. In steady rolling κ tends to the slip ratio
//! V_sx/V_r; at zero speed the law becomes a tread spring of stiffness μ'(0)·F_z/σ
//! instead of a 0/0 — well posed and non-stiff at touchdown, standstill and lock-up —
//! which holds a parked or braked aircraft against thrust without creep.
//! D = λ·μ(κ)·F_z, λ the runway friction scale, with μ(κ) rising as μ_p·(2r − r²), r = κ/κ_p,
//! to the peak μ_p at κ_p, then easing (smoothstep) to the sliding value μ_s at κ = 1,
//! odd in κ. Rolling resistance is a moment c_rr·F_z·R_l opposing wheel rotation.

use serde::{Deserialize, Serialize};

use super::{ChannelDecl, Checks, EnergyDecl, EnergyKind, StateDecl, Subsystem};
use crate::table::Table1;

pub mod smiley_horne;
pub use smiley_horne::smiley_horne_force;

/// Tyre data file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TyreParams {
    /// Size designation, e.g. "46x17R20 30PR" (free text).
    #[serde(default)]
    pub designation: String,
    /// Outside (unloaded) diameter d (m).
    pub outside_diameter: f64,
    /// Section width w (m).
    pub section_width: f64,
    /// Rim (bead seat) diameter (m).
    pub rim_diameter: f64,
    /// Inflation pressure p, gauge (Pa).
    pub inflation_pressure: f64,
    /// Rated inflation pressure p_r, gauge (Pa).
    pub rated_pressure: f64,
    /// Rated load (N), for checks and summaries.
    pub rated_load: f64,
    pub vertical: VerticalModel,
    /// Inflation pressure (gauge, Pa) at which a `table` curve was measured; the rated
    /// pressure if omitted. At another inflation pressure p the table's forces scale by
    /// (p + 0.08·p_r)/(p_table + 0.08·p_r), Smiley & Horne's pressure dependence, so a
    /// ±5 % pressure study moves a tabulated tyre too.
    #[serde(default)]
    pub table_pressure: Option<f64>,
    /// Vertical damping c (N·s/m).
    #[serde(default)]
    pub vertical_damping: f64,
    /// Deflection over which the vertical damping ramps up to c (m).
    #[serde(default = "default_damping_depth")]
    pub damping_depth: f64,
    /// Deflection at which the rim bottoms (m); 85 % of the section height if omitted.
    #[serde(default)]
    pub bottoming_deflection: Option<f64>,
    /// Rim contact stiffness added past bottoming (N/m).
    #[serde(default = "default_rim")]
    pub rim_stiffness: f64,
    pub longitudinal: Longitudinal,
    /// Side force from lateral slip, on an airframe with lateral freedom; none: no side
    /// force.
    #[serde(default)]
    pub lateral: Option<Lateral>,
    #[serde(default)]
    pub source: String,
}

/// Lateral (side-force) tyre data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lateral {
    /// `"smiley_horne"`: the fields left out — cornering coefficient, relaxation length,
    /// pneumatic trail, half contact length and torsional stiffness — are estimated from the
    /// tyre's basic data by Smiley & Horne's correlations ([`smiley_horne`]) at
    /// `estimate_load`, and re-estimated whenever a study changes those data. Fields given
    /// override the estimate. None: the cornering coefficient and relaxation length are
    /// required.
    #[serde(default)]
    pub estimate: Option<LateralEstimateKind>,
    /// Vertical load at which the estimate is made (N); the rated load if omitted.
    #[serde(default)]
    pub estimate_load: Option<f64>,
    /// Cornering coefficient C_α/F_z: side force per unit vertical load per radian of slip
    /// angle at small angles (1/rad).
    #[serde(default)]
    pub cornering_coefficient: Option<f64>,
    /// Lateral relaxation length σ_y (m): travel for the side force to build up.
    #[serde(default)]
    pub relaxation_length: Option<f64>,
    /// Peak side friction coefficient (–); by default the longitudinal peak.
    #[serde(default)]
    pub peak_friction: Option<f64>,
    /// Pneumatic trail t_p at small slip (m): the self-aligning torque is t_p times the
    /// linear side force, M_z = t_p·C·F_z·(α_g/π)·sin(π·α/α_g) within |α| ≤ α_g and 0
    /// beyond (Somieski's form, *Aerosp. Sci. Technol.* 1997). 0 (the default without an
    /// estimate): no aligning torque.
    #[serde(default)]
    pub pneumatic_trail: Option<f64>,
    /// Slip angle α_g at which the aligning torque has fallen back to zero (rad).
    #[serde(default = "default_aligning_limit")]
    pub aligning_limit: f64,
    /// Tread-width moment coefficient κ (N·m²/rad): a yaw damping moment −κ·r/V of the
    /// turning contact patch at yaw rate r and speed V (Somieski's κ with the sign made
    /// positive for damping). 0: none.
    #[serde(default)]
    pub tread_damping: f64,
    /// Half the contact length a (m): the relaxation is driven by the lateral velocity of
    /// the leading contact point, a ahead of the centre (the straight-tangent class).
    /// By default half the chord of the deflected tyre, √(δ·(2R₀ − δ)).
    #[serde(default)]
    pub contact_half_length: Option<f64>,
    /// Torsional (yaw) stiffness of the tread on its patch k_φ (N·m/rad): the patch twists
    /// against the wheel, relaxes over σ_y as it rolls, and slides at the pivot torque
    /// μ·F_z·r_p (a Dahl law). None: no tread twist state (the tread moment κ/V alone).
    #[serde(default)]
    pub torsional_stiffness: Option<f64>,
    /// Effective radius r_p of the patch's friction for pivoting (m); by default two thirds
    /// of the half contact length (a circular patch's mean lever).
    #[serde(default)]
    pub pivot_radius: Option<f64>,
}

/// How a tyre's missing lateral data are estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LateralEstimateKind {
    /// Smiley & Horne's correlations (NACA TN 4110) with the stretched string.
    SmileyHorne,
}

fn default_aligning_limit() -> f64 {
    10f64.to_radians()
}

fn default_rim() -> f64 {
    5.0e7
}

fn default_damping_depth() -> f64 {
    0.01
}

/// Vertical load–deflection law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum VerticalModel {
    /// A measured curve: deflection (m) against force (N), from (0, 0), force increasing.
    Table { deflection: Vec<f64>, force: Vec<f64> },
    /// Smiley & Horne's Type VII correlation from the basic tyre data.
    SmileyHorne,
}

/// Longitudinal (fore–aft) tyre data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Longitudinal {
    /// Relaxation length σ (m): travel for the drag force to build up after a slip change.
    pub relaxation_length: f64,
    /// Peak friction coefficient μ_p on a dry surface (–).
    pub peak_friction: f64,
    /// Slip ratio κ_p at the peak (–).
    pub slip_at_peak: f64,
    /// Fully sliding (locked-wheel) friction coefficient μ_s (–).
    pub sliding_friction: f64,
    /// Rolling resistance coefficient c_rr (–).
    #[serde(default = "default_crr")]
    pub rolling_resistance: f64,
}

fn default_crr() -> f64 {
    0.02
}

/// An optional field for a study to set: as given, else filled from `estimated`.
fn fill(slot: &mut Option<f64>, estimated: Option<f64>) -> Option<&mut f64> {
    if slot.is_none() {
        *slot = estimated;
    }
    slot.as_mut()
}

/// Smallest relaxation-length factor s_min, reached at and past the friction peak.
const SIGMA_FLOOR: f64 = 0.05;
/// Floor speed v_0 of the relaxation law (m/s): damps the tread spring at low speed.
pub const RELAX_FLOOR_SPEED: f64 = 0.5;

/// The relaxation law's speed V_r + v₀, with the floor fading below v₀ (V_r + min(V_r, v₀)):
/// at standstill the tread is then a spring, so a braked or parked wheel holds a steady
/// force without creeping (with the full floor it would be a spring and damper in series,
/// which creeps at v₀·κ under any sustained force).
#[inline]
fn relaxation_speed(v: f64) -> f64 {
    v + v.min(RELAX_FLOOR_SPEED)
}

/// The lateral relaxation law's speed: [`relaxation_speed`]'s floor, faded out between v₀
/// and 2·v₀ so that at rolling speeds the law — and the shimmy stability it sets — is the
/// exact first-order one.
#[inline]
fn lateral_relaxation_speed(v: f64) -> f64 {
    let fade = (2.0 - v / RELAX_FLOOR_SPEED).clamp(0.0, 1.0);
    v + v.min(RELAX_FLOOR_SPEED) * fade
}
/// Speed over which rolling resistance reverses with the wheel (m/s).
const ROLL_REG_SPEED: f64 = 0.1;

impl TyreParams {
    pub fn section_height(&self) -> f64 {
        0.5 * (self.outside_diameter - self.rim_diameter)
    }

    pub fn unloaded_radius(&self) -> f64 {
        0.5 * self.outside_diameter
    }

    /// Force scale of a tabulated curve at the inflation pressure (see `table_pressure`).
    pub fn pressure_scale(&self) -> f64 {
        let p0 = 0.08 * self.rated_pressure;
        (self.inflation_pressure + p0) / (self.table_pressure.unwrap_or(self.rated_pressure) + p0)
    }

    pub fn bottoming(&self) -> f64 {
        self.bottoming_deflection.unwrap_or(0.85 * self.section_height())
    }

    pub fn check(&self, c: &mut Checks) {
        c.positive("outside_diameter", self.outside_diameter);
        c.positive("section_width", self.section_width);
        c.positive("rim_diameter", self.rim_diameter);
        c.rule(self.rim_diameter < self.outside_diameter, "rim_diameter", self.rim_diameter, "must be smaller than the outside diameter");
        c.non_negative("inflation_pressure", self.inflation_pressure);
        c.positive("rated_pressure", self.rated_pressure);
        c.positive("rated_load", self.rated_load);
        c.non_negative("vertical_damping", self.vertical_damping);
        c.positive("damping_depth", self.damping_depth);
        c.positive("rim_stiffness", self.rim_stiffness);
        let b = self.bottoming();
        c.rule(
            b > 0.0 && b <= self.section_height(),
            "bottoming_deflection",
            b,
            "must be greater than 0 and at most the section height (outside − rim diameter)/2",
        );
        if let VerticalModel::Table { deflection, force } = &self.vertical {
            if let Some(t) = c.table("vertical", "deflection", deflection, "force", force) {
                c.rule(deflection[0] == 0.0 && force[0] == 0.0, "vertical.deflection[0]", deflection[0], "the curve must start at (0, 0)");
                c.rule(t.is_increasing(), "vertical.force", format!("{force:?}"), "force must increase with deflection");
            }
        } else {
            c.positive("inflation_pressure", self.inflation_pressure);
        }
        let l = &self.longitudinal;
        c.positive("longitudinal.relaxation_length", l.relaxation_length);
        c.in_range("longitudinal.peak_friction", l.peak_friction, 0.0, 2.0);
        c.in_range("longitudinal.slip_at_peak", l.slip_at_peak, 0.01, 0.9);
        c.in_range("longitudinal.sliding_friction", l.sliding_friction, 0.0, 2.0);
        c.rule(
            l.sliding_friction <= l.peak_friction,
            "longitudinal.sliding_friction",
            l.sliding_friction,
            "must not exceed the peak friction",
        );
        c.in_range("longitudinal.rolling_resistance", l.rolling_resistance, 0.0, 0.2);
        if let Some(y) = &self.lateral {
            if let Some(f) = y.estimate_load {
                c.positive("lateral.estimate_load", f);
            }
            match self.lateral_estimate() {
                Some(Err(why)) if y.cornering_coefficient.is_none() || y.relaxation_length.is_none() => {
                    c.rule(false, "lateral.estimate", "smiley_horne", &why)
                }
                None if y.cornering_coefficient.is_none() => {
                    c.rule(false, "lateral.cornering_coefficient", "missing", "is required unless lateral.estimate = \"smiley_horne\"")
                }
                None if y.relaxation_length.is_none() => {
                    c.rule(false, "lateral.relaxation_length", "missing", "is required unless lateral.estimate = \"smiley_horne\"")
                }
                _ => {}
            }
            if let Some(v) = y.cornering_coefficient {
                c.positive("lateral.cornering_coefficient", v);
            }
            if let Some(v) = y.relaxation_length {
                c.positive("lateral.relaxation_length", v);
            }
            if let Some(m) = y.peak_friction {
                c.rule(m > 0.0 && m <= 2.0, "lateral.peak_friction", m, "must lie in (0, 2]");
            }
            if let Some(t) = y.pneumatic_trail {
                c.in_range("lateral.pneumatic_trail", t, 0.0, 0.5);
            }
            c.rule(
                y.aligning_limit > 0.0 && y.aligning_limit <= 0.8,
                "lateral.aligning_limit",
                y.aligning_limit,
                "must lie in (0, 0.8] rad",
            );
            c.non_negative("lateral.tread_damping", y.tread_damping);
            if let Some(a) = y.contact_half_length {
                c.in_range("lateral.contact_half_length", a, 0.0, 1.0);
            }
            if let Some(k) = y.torsional_stiffness {
                c.positive("lateral.torsional_stiffness", k);
            }
            if let Some(r) = y.pivot_radius {
                c.in_range("lateral.pivot_radius", r, 0.0, 1.0);
            }
        }
    }
}

impl TyreParams {
    /// Smiley & Horne's lateral estimate at the estimate load, if the lateral data ask for
    /// one.
    pub fn lateral_estimate(&self) -> Option<Result<smiley_horne::LateralEstimate, String>> {
        let y = self.lateral.as_ref()?;
        y.estimate?;
        Some(smiley_horne::lateral_estimate(self, y.estimate_load.unwrap_or(self.rated_load)))
    }

    /// The side-force law with any estimate filled in. Call only on checked parameters.
    fn lateral_law(&self) -> Option<LateralLaw> {
        let y = self.lateral.as_ref()?;
        let e = self.lateral_estimate().map(|e| e.expect("checked"));
        let pick = |given: Option<f64>, estimated: fn(&smiley_horne::LateralEstimate) -> f64| given.or(e.as_ref().map(estimated));
        Some(LateralLaw {
            cornering: pick(y.cornering_coefficient, |e| e.cornering_coefficient).expect("checked"),
            sigma: pick(y.relaxation_length, |e| e.relaxation_length).expect("checked"),
            mu: y.peak_friction.unwrap_or(self.longitudinal.peak_friction),
            trail: pick(y.pneumatic_trail, |e| e.pneumatic_trail).unwrap_or(0.0),
            aligning_limit: y.aligning_limit,
            tread: y.tread_damping,
            half_length: pick(y.contact_half_length, |e| e.half_length),
            torsion: pick(y.torsional_stiffness, |e| e.torsional_stiffness),
            pivot_radius: y.pivot_radius,
        })
    }
}

impl super::NumberFields for TyreParams {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "outside_diameter" => &mut self.outside_diameter,
            "section_width" => &mut self.section_width,
            "rim_diameter" => &mut self.rim_diameter,
            "inflation_pressure" => &mut self.inflation_pressure,
            "rated_pressure" => &mut self.rated_pressure,
            "rated_load" => &mut self.rated_load,
            "vertical_damping" => &mut self.vertical_damping,
            "damping_depth" => &mut self.damping_depth,
            "rim_stiffness" => &mut self.rim_stiffness,
            "longitudinal.relaxation_length" => &mut self.longitudinal.relaxation_length,
            "longitudinal.peak_friction" => &mut self.longitudinal.peak_friction,
            "longitudinal.slip_at_peak" => &mut self.longitudinal.slip_at_peak,
            "longitudinal.sliding_friction" => &mut self.longitudinal.sliding_friction,
            "longitudinal.rolling_resistance" => &mut self.longitudinal.rolling_resistance,
            _ => {
                let field = path.strip_prefix("lateral.")?;
                // A study may set a field an estimate would fill: it then starts from the
                // estimate.
                let law = match self.lateral_estimate() {
                    Some(Ok(_)) => self.lateral_law(),
                    _ => None,
                };
                let y = self.lateral.as_mut()?;
                match field {
                    "estimate_load" => y.estimate_load.as_mut()?,
                    "cornering_coefficient" => fill(&mut y.cornering_coefficient, law.map(|l| l.cornering))?,
                    "relaxation_length" => fill(&mut y.relaxation_length, law.map(|l| l.sigma))?,
                    "pneumatic_trail" => fill(&mut y.pneumatic_trail, Some(law.map_or(0.0, |l| l.trail)))?,
                    "aligning_limit" => &mut y.aligning_limit,
                    "tread_damping" => &mut y.tread_damping,
                    "peak_friction" => y.peak_friction.as_mut()?,
                    "contact_half_length" => fill(&mut y.contact_half_length, law.and_then(|l| l.half_length))?,
                    "torsional_stiffness" => fill(&mut y.torsional_stiffness, law.and_then(|l| l.torsion))?,
                    "pivot_radius" => y.pivot_radius.as_mut()?,
                    _ => return None,
                }
            }
        })
    }
}

/// The factor λ_h/λ for step h and rate `rate`: 1 for an adaptive integrator (h = 0).
#[inline]
fn rate_factor(step: f64, rate: f64) -> f64 {
    if step > 0.0 {
        step_factor(step * rate)
    } else {
        1.0
    }
}

/// λ_h/λ = (1 + z⁴)^(−¼) for z = h·λ: 1 to below 10⁻¹³ for z < 10⁻³ (skipped there).
#[inline]
fn step_factor(z: f64) -> f64 {
    if z < 1e-3 {
        1.0
    } else {
        let z2 = z * z;
        1.0 / (1.0 + z2 * z2).sqrt().sqrt()
    }
}

/// Tyre forces and contact quantities at one instant.
#[derive(Debug, Clone, Copy, Default)]
pub struct TyreContact {
    /// Deflection δ (m), 0 off the ground.
    pub deflection: f64,
    /// Deflection rate (m/s).
    pub deflection_rate: f64,
    /// Vertical force F_z (N).
    pub vertical: f64,
    /// Elastic part F_el(δ) + rim (N), for the energy ledger.
    pub vertical_elastic: f64,
    /// Effective rolling radius R_e (m), the kinematic radius of the slip ratio.
    pub rolling_radius: f64,
    /// Loaded radius R_l = R₀ − δ (m): the contact's distance below the axle, the lever arm
    /// of the drag and rolling-resistance moments.
    pub loaded_radius: f64,
    /// Transient slip κ (–), a state.
    pub slip: f64,
    /// Friction coefficient in use λ·μ(κ) (–).
    pub friction: f64,
    /// The peak friction coefficient available on this surface λ·μ_p (–).
    pub peak_friction: f64,
    /// Drag D (N), positive aft on the wheel.
    pub drag: f64,
    /// Slip velocity V_x − ω·R_e (m/s).
    pub slip_velocity: f64,
    /// Rolling-resistance moment (N·m), opposing rotation.
    pub rolling_moment: f64,
    /// Wheel speed ω (rad/s) the contact was evaluated at.
    pub omega: f64,
    /// dκ/dt of the transient slip (1/s).
    pub slip_rate: f64,
    /// Side force on the axle along the wheel's lateral axis (N, positive right), the
    /// lateral slip state s (–, tends to V_y/V_r), its rate (1/s), and the contact's lateral
    /// velocity V_y (m/s).
    pub side_force: f64,
    pub lateral_slip: f64,
    pub lateral_slip_rate: f64,
    pub lateral_velocity: f64,
    /// Self-aligning torque M_z and tread-width moment M_κ about the vertical (N·m,
    /// positive turning the wheel's heading to the right), and the contact's yaw rate r
    /// (rad/s) they were evaluated at.
    pub aligning_moment: f64,
    pub tread_moment: f64,
    pub yaw_rate: f64,
    /// The twisted tread's moment −k_φ·φ (N·m) and the twist's rate (rad/s).
    pub twist_moment: f64,
    pub twist_rate: f64,
}

/// The assembled tyre with its load–deflection table.
#[derive(Debug, Clone)]
pub struct TyreModel {
    pub radius: f64,
    elastic: Table1,
    elastic_cum: Vec<f64>,
    bottoming: f64,
    rim_stiffness: f64,
    damping: f64,
    damping_depth: f64,
    sigma: f64,
    mu_peak: f64,
    slip_peak: f64,
    mu_slide: f64,
    c_rr: f64,
    /// The wet-runway friction curve of its inflation pressure.
    pub wet: super::runway::WetCurve,
    /// Side-force law.
    pub lateral: Option<LateralLaw>,
}

/// The built side-force law ([`Lateral`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LateralLaw {
    /// Cornering coefficient C (1/rad), relaxation length σ_y (m), peak friction μ_y.
    pub cornering: f64,
    pub sigma: f64,
    pub mu: f64,
    /// Pneumatic trail t_p (m), aligning limit α_g (rad), tread moment κ (N·m²/rad).
    pub trail: f64,
    pub aligning_limit: f64,
    pub tread: f64,
    /// Half contact length a (m), if given.
    pub half_length: Option<f64>,
    /// Tread torsional stiffness k_φ (N·m/rad) and pivot radius r_p (m), if given.
    pub torsion: Option<f64>,
    pub pivot_radius: Option<f64>,
}

impl TyreModel {
    /// Call only on checked parameters. A Smiley–Horne tyre is tabulated once here.
    pub fn build(p: &TyreParams) -> Self {
        let elastic = match &p.vertical {
            VerticalModel::Table { deflection, force } => {
                let scale = p.pressure_scale();
                Table1::new(deflection.clone(), force.iter().map(|f| f * scale).collect()).expect("checked")
            }
            VerticalModel::SmileyHorne => {
                let top = p.section_height();
                let n = 200;
                let x: Vec<f64> = (0..=n).map(|i| top * i as f64 / n as f64).collect();
                let y = x.iter().map(|&d| smiley_horne_force(p, d)).collect();
                Table1::new(x, y).expect("grid increases")
            }
        };
        let elastic_cum = elastic.cumulative_integral();
        let l = &p.longitudinal;
        Self {
            radius: p.unloaded_radius(),
            elastic,
            elastic_cum,
            bottoming: p.bottoming(),
            rim_stiffness: p.rim_stiffness,
            damping: p.vertical_damping,
            damping_depth: p.damping_depth,
            sigma: l.relaxation_length,
            mu_peak: l.peak_friction,
            slip_peak: l.slip_at_peak,
            mu_slide: l.sliding_friction,
            c_rr: l.rolling_resistance,
            wet: super::runway::WetCurve::for_pressure(p.inflation_pressure),
            lateral: p.lateral_law(),
        }
    }

    /// Elastic vertical force at deflection δ (N), tyre curve (extended linearly past its
    /// last point) plus rim contact past bottoming.
    #[inline]
    pub fn elastic_force(&self, delta: f64) -> f64 {
        if delta <= 0.0 {
            return 0.0;
        }
        let mut f = self.elastic.eval_extrapolate(delta);
        if delta > self.bottoming {
            f += self.rim_stiffness * (delta - self.bottoming);
        }
        f
    }

    /// Elastic energy stored at deflection δ (J), the exact integral of [`Self::elastic_force`].
    pub fn elastic_energy(&self, delta: f64) -> f64 {
        if delta <= 0.0 {
            return 0.0;
        }
        let xe = *self.elastic.x().last().unwrap();
        let mut e = if delta <= xe {
            self.elastic.integral_at(&self.elastic_cum, delta)
        } else {
            let fe = *self.elastic.y().last().unwrap();
            let k = self.elastic.slope_at(xe);
            let dd = delta - xe;
            self.elastic.integral_at(&self.elastic_cum, xe) + fe * dd + 0.5 * k * dd * dd
        };
        if delta > self.bottoming {
            e += 0.5 * self.rim_stiffness * (delta - self.bottoming).powi(2);
        }
        e
    }

    /// Deflection at which the rim bottoms (m).
    pub fn bottoming(&self) -> f64 {
        self.bottoming
    }

    /// Friction curve μ(κ) on a dry surface, odd in κ.
    #[inline]
    pub fn mu(&self, slip: f64) -> f64 {
        let k = slip.abs();
        let m = if k <= self.slip_peak {
            let r = k / self.slip_peak;
            self.mu_peak * r * (2.0 - r)
        } else if k < 1.0 {
            let r = (k - self.slip_peak) / (1.0 - self.slip_peak);
            self.mu_peak - (self.mu_peak - self.mu_slide) * r * r * (3.0 - 2.0 * r)
        } else {
            self.mu_slide
        };
        m.copysign(slip)
    }

    /// Peak friction coefficient on a dry surface μ_p (–).
    pub fn peak_friction(&self) -> f64 {
        self.mu_peak
    }

    /// Effective relaxation length σ_e(κ) (m).
    #[inline]
    pub fn relaxation_length(&self, slip: f64) -> f64 {
        self.sigma * (1.0 - slip.abs() / self.slip_peak).max(SIGMA_FLOOR)
    }

    /// The relaxation length at small slip σ (m).
    pub fn small_slip_relaxation_length(&self) -> f64 {
        self.sigma
    }

    /// Contact forces given deflection δ and its rate, the axle's forward ground speed
    /// `vx` relative to the surface, the wheel speed ω, the transient slip κ, the runway
    /// friction scale λ and the fixed integration step h (0 for an adaptive integrator; see
    /// the module doc on the step-aware relaxation).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn contact(&self, delta: f64, delta_rate: f64, vx: f64, omega: f64, slip: f64, friction_scale: f64, step: f64) -> TyreContact {
        let mut c = TyreContact { rolling_radius: self.radius, loaded_radius: self.radius, omega, ..Default::default() };
        c.slip = slip;
        let sigma = self.relaxation_length(slip);
        if delta > 0.0 {
            c.deflection = delta;
            c.deflection_rate = delta_rate;
            c.vertical_elastic = self.elastic_force(delta);
            c.vertical = (c.vertical_elastic + self.damping * super::contact_ramp(delta, self.damping_depth) * delta_rate).max(0.0);
            c.rolling_radius = self.radius - delta / 3.0;
            c.loaded_radius = self.radius - delta;
            c.slip_velocity = vx - omega * c.rolling_radius;
            let vr = relaxation_speed(vx.abs().max((omega * c.rolling_radius).abs()));
            c.friction = friction_scale * self.mu(c.slip);
            c.peak_friction = friction_scale * self.mu_peak;
            c.drag = c.friction * c.vertical;
            c.rolling_moment = self.c_rr * c.vertical * c.loaded_radius * super::smooth_sign(omega * c.rolling_radius, ROLL_REG_SPEED);
            c.slip_rate = (c.slip_velocity - vr * slip) / sigma * rate_factor(step, vr / sigma);
        } else {
            c.slip_velocity = vx - omega * self.radius;
            let vr = relaxation_speed(vx.abs().max((omega * self.radius).abs()));
            c.slip_rate = -vr * slip / sigma * rate_factor(step, vr / sigma);
        }
        c
    }
}

impl TyreModel {
    /// The side force and yaw moments of a contact already evaluated longitudinally, with
    /// the lateral slip state `s`, the contact centre's lateral velocity `vy` (m/s, along
    /// the wheel's lateral axis) and its yaw rate `r` (rad/s, about the downward vertical):
    ///
    /// - a first-order relaxation σ_y·ṡ = V_y + a·r − V_r·s driven by the lateral velocity
    ///   of the leading contact point, a ahead of the centre (the von Schlippe / Pacejka
    ///   straight-tangent class; s tends to V_y/V, minus the slip angle). V_r is the rolling
    ///   speed with a floor v₀ that damps the tread at a crawl and fades out by 2·v₀, so
    ///   above it the law is exact;
    /// - the side force F_y = −F_z·μ_y·tanh(C·s/μ_y): C·s·F_z at small slip, saturating
    ///   into sliding at μ_y·F_z;
    /// - the friction ellipse (D/(μ_x·F_z))² + (F_y/(μ_y·F_z))² ≤ 1 shared with the drag
    ///   (both, and the aligning torque, scaled back onto it when combined slip asks for
    ///   more);
    /// - the self-aligning torque M_z = t_p·C·F_z·(α_g/π)·sin(π·s/α_g) within |s| ≤ α_g, 0
    ///   beyond, turning the wheel towards its direction of travel;
    /// - the tread-width moment M_κ = −κ·r/max(V, 1 m/s).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn side(&self, c: &mut TyreContact, vx: f64, vy: f64, r: f64, s: f64, friction_scale: f64, step: f64) {
        let Some(law) = &self.lateral else { return };
        c.lateral_slip = s;
        c.lateral_velocity = vy;
        c.yaw_rate = r;
        let v = vx.abs().max((c.omega * c.rolling_radius).abs());
        let vr = lateral_relaxation_speed(v);
        // The leading point leads only while the tyre rolls: at a crawl the patch twists in
        // place instead (the term fades below v₀).
        let a = self.half_length(c) * (v / RELAX_FLOOR_SPEED).min(1.0);
        let sigma = law.sigma;
        c.lateral_slip_rate = (if c.vertical > 0.0 { vy + a * r } else { 0.0 } - vr * s) / sigma * rate_factor(step, vr / sigma);
        if c.vertical <= 0.0 {
            return;
        }
        let (mx, my) = (friction_scale * self.mu_peak * c.vertical, friction_scale * law.mu * c.vertical);
        if my <= 0.0 {
            return;
        }
        let fy = -my * super::tanh(law.cornering * s * c.vertical / my);
        let mut mz = if law.trail > 0.0 && s.abs() < law.aligning_limit {
            let g = law.aligning_limit;
            law.trail * law.cornering * c.vertical * (g / std::f64::consts::PI) * (std::f64::consts::PI * s / g).sin()
        } else {
            0.0
        };
        let n2 = (c.drag / mx).powi(2) + (fy / my).powi(2);
        if n2 > 1.0 {
            let n = n2.sqrt();
            c.drag /= n;
            c.friction /= n;
            c.side_force = fy / n;
            mz /= n;
        } else {
            c.side_force = fy;
        }
        c.aligning_moment = mz;
        c.tread_moment = if law.tread > 0.0 { -law.tread * r / v.max(1.0) } else { 0.0 };
    }

    /// Half the contact length (m): as given, or half the chord of the deflected tyre.
    #[inline]
    fn half_length(&self, c: &TyreContact) -> f64 {
        self.lateral
            .as_ref()
            .and_then(|l| l.half_length)
            .unwrap_or_else(|| (c.deflection * (2.0 * self.radius - c.deflection)).max(0.0).sqrt())
    }

    /// The tread's twist φ on its patch, for a tyre with torsional stiffness: the moment
    /// −k_φ·φ on the wheel, and the twist's rate by a Dahl law with rolling relaxation,
    /// φ̇ = r − |r|·k_φ·φ/M_p − (V_r/σ_y)·φ, where r is the wheel's yaw rate and
    /// M_p = μ·F_z·r_p the torque at which the patch slides round (so the moment never
    /// passes it: pivoting at standstill it tends to M_p, rolling at speed to k_φ·σ_y·r/V,
    /// a tread-width moment). Off the ground the twist relaxes in 10 ms.
    #[inline]
    pub fn twist(&self, c: &mut TyreContact, vx: f64, phi: f64, friction_scale: f64) {
        let Some(law) = &self.lateral else { return };
        let Some(k) = law.torsion else { return };
        let r = c.yaw_rate;
        if c.vertical <= 0.0 {
            c.twist_rate = -100.0 * phi;
            c.twist_moment = 0.0;
            return;
        }
        let rp = law.pivot_radius.unwrap_or_else(|| 2.0 / 3.0 * self.half_length(c));
        // A floor of 1 N·m keeps the law finite as the tyre touches down.
        let mp = (friction_scale * law.mu * c.vertical * rp).max(1.0);
        let vr = lateral_relaxation_speed(vx.abs().max((c.omega * c.rolling_radius).abs()));
        c.twist_moment = -k * phi;
        c.twist_rate = r - r.abs() * k * phi / mp - vr / law.sigma * phi;
    }
}

impl Subsystem for TyreModel {
    type Eval = TyreContact;
    /// The transient slip κ of the relaxation law.
    const STATES: &'static [StateDecl] = &[StateDecl { name: "slip", unit: "-" }];
    const CHANNELS: &'static [ChannelDecl<TyreContact>] = &[
        ChannelDecl { name: "tyre.deflection", unit: "m", get: |c| c.deflection },
        ChannelDecl { name: "tyre.vertical_force", unit: "N", get: |c| c.vertical },
        ChannelDecl { name: "tyre.drag", unit: "N", get: |c| c.drag },
        ChannelDecl { name: "tyre.slip", unit: "-", get: |c| c.slip },
        ChannelDecl { name: "tyre.friction", unit: "-", get: |c| c.friction },
        ChannelDecl { name: "tyre.peak_friction", unit: "-", get: |c| c.peak_friction },
        ChannelDecl { name: "tyre.peripheral_speed", unit: "m/s", get: |c| c.omega * c.rolling_radius },
        ChannelDecl { name: "tyre.side_force", unit: "N", get: |c| c.side_force },
        ChannelDecl { name: "tyre.lateral_velocity", unit: "m/s", get: |c| c.lateral_velocity },
        ChannelDecl { name: "tyre.aligning_moment", unit: "N·m", get: |c| c.aligning_moment },
        ChannelDecl { name: "tyre.twist_moment", unit: "N·m", get: |c| c.twist_moment },
        ChannelDecl { name: "tyre.slip_velocity", unit: "m/s", get: |c| c.slip_velocity },
        ChannelDecl { name: "tyre.rolling_radius", unit: "m", get: |c| c.rolling_radius },
        ChannelDecl { name: "tyre.loaded_radius", unit: "m", get: |c| c.loaded_radius },
    ];
    const ENERGY: &'static [EnergyDecl] = &[
        EnergyDecl { name: "tyre_vertical", what: "dissipated by tyre vertical damping", kind: EnergyKind::Dissipated },
        EnergyDecl { name: "tyre_slip", what: "dissipated by tyre longitudinal slip", kind: EnergyKind::Dissipated },
        EnergyDecl { name: "rolling_resistance", what: "dissipated by rolling resistance", kind: EnergyKind::Dissipated },
        EnergyDecl { name: "tyre_lateral_slip", what: "dissipated by tyre lateral slip", kind: EnergyKind::Dissipated },
    ];
    #[inline]
    fn power(c: &TyreContact, out: &mut [f64]) {
        out[0] = (c.vertical - c.vertical_elastic) * c.deflection_rate;
        // The axle loses D·V_x, the wheel gains D·R_l·ω.
        out[1] = c.drag * (c.slip_velocity + c.omega * (c.rolling_radius - c.loaded_radius));
        out[2] = c.rolling_moment * c.omega;
        // The axle loses −F_y·V_y to the side force, the wheel's yaw −(M_z + M_κ + M_φ)·r.
        out[3] = -c.side_force * c.lateral_velocity - (c.aligning_moment + c.tread_moment + c.twist_moment) * c.yaw_rate;
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A 46x17R20 30PR main tyre (manufacturers' published data: rated 204.6 kN at 1.53 MPa, 1.17 m outside
    /// diameter, rated deflection about 32 % of the section height).
    pub fn main_tyre() -> TyreParams {
        TyreParams {
            designation: "46x17R20".into(),
            outside_diameter: 1.17,
            section_width: 0.432,
            rim_diameter: 0.508,
            inflation_pressure: 1.53e6,
            rated_pressure: 1.53e6,
            rated_load: 204.6e3,
            vertical: VerticalModel::Table { deflection: vec![0.0, 0.05, 0.106, 0.2, 0.28], force: vec![0.0, 80e3, 204.6e3, 450e3, 614e3] },
            table_pressure: None,
            vertical_damping: 3000.0,
            damping_depth: 0.01,
            bottoming_deflection: None,
            rim_stiffness: 5e7,
            longitudinal: Longitudinal {
                relaxation_length: 0.6,
                peak_friction: 0.8,
                slip_at_peak: 0.15,
                sliding_friction: 0.55,
                rolling_resistance: 0.02,
            },
            lateral: None,
            source: String::new(),
        }
    }

    /// The side-force law: at small slip F_y = −C·s·F_z; its relaxation is first order in
    /// travel (after a step of lateral velocity the slip reaches 1 − e⁻¹ of V_y/V after
    /// travelling σ_y: the closed form of σ_y·ṡ = V_y − V·s at constant V); large slip
    /// saturates at μ_y·F_z; combined with drag both stay on the friction ellipse. The
    /// aligning torque is t_p times the linear side force at small slip, with the sign that
    /// turns the wheel towards its travel, and vanishes past α_g; the leading contact point
    /// a ahead of the centre adds a·r to the relaxation's input; the tread moment is −κ·r/V.
    #[test]
    fn side_force_relaxes_saturates_and_shares_the_ellipse() {
        let mut p = main_tyre();
        p.lateral = Some(Lateral {
            estimate: None,
            estimate_load: None,
            cornering_coefficient: Some(8.0),
            relaxation_length: Some(0.5),
            peak_friction: None,
            pneumatic_trail: Some(0.1),
            aligning_limit: 0.17,
            tread_damping: 200.0,
            contact_half_length: Some(0.2),
            torsional_stiffness: None,
            pivot_radius: None,
        });
        let m = TyreModel::build(&p);
        let (vx, vy) = (50.0, 0.25);
        let yawing = |s: f64, kappa: f64, r: f64| {
            let mut c = m.contact(0.1, 0.0, vx, vx * (1.0 - kappa) / (0.585 - 0.1 / 3.0), kappa, 1.0, 0.0);
            m.side(&mut c, vx, vy, r, s, 1.0, 0.0);
            c
        };
        let free = |s: f64, kappa: f64| yawing(s, kappa, 0.0);
        let c = free(1e-4, 0.0);
        assert!((c.side_force / (-8.0 * 1e-4 * c.vertical) - 1.0).abs() < 1e-6, "{}", c.side_force);
        assert!((c.aligning_moment / (-0.1 * c.side_force) - 1.0).abs() < 1e-6, "{}", c.aligning_moment);
        assert_eq!(free(0.18, 0.0).aligning_moment, 0.0);
        let turning = yawing(0.0, 0.0, 0.5);
        assert!((turning.lateral_slip_rate - (vy + 0.2 * 0.5) / 0.5).abs() < 1e-12);
        assert!((turning.tread_moment + 200.0 * 0.5 / vx).abs() < 1e-12);
        // Relaxation: integrate ṡ exactly enough (RK4, 1 µs steps) for σ_y/V.
        let mut s = 0.0;
        let h = 1e-6;
        let t_end = 0.5 / vx;
        let rate = |s: f64| free(s, 0.0).lateral_slip_rate;
        for _ in 0..(t_end / h).round() as usize {
            let (k1, k2) = (rate(s), rate(s + 0.5 * h * rate(s)));
            let k3 = rate(s + 0.5 * h * k2);
            let k4 = rate(s + h * k3);
            s += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            let _ = k1;
        }
        let vr = vx;
        let expect = vy / vr * (1.0 - (-vr / vx).exp());
        assert!((s / expect - 1.0).abs() < 1e-6, "{s} vs {expect}");
        let big = free(0.5, 0.0);
        assert!((big.side_force.abs() / (0.8 * big.vertical) - 1.0).abs() < 1e-3, "saturates: {}", big.side_force / big.vertical);
        let both = free(0.2, 0.15);
        let n = ((both.drag / (0.8 * both.vertical)).powi(2) + (both.side_force / (0.8 * both.vertical)).powi(2)).sqrt();
        assert!((n - 1.0).abs() < 1e-12, "on the ellipse: {n}");
        assert!(m.lateral.is_some() && TyreModel::build(&main_tyre()).lateral.is_none());
    }

    /// μ(κ): zero at zero slip, the peak at κ_p with zero slope, the sliding value at full
    /// slip, odd, and continuous across the peak.
    #[test]
    fn friction_curve_has_its_shape() {
        let m = TyreModel::build(&main_tyre());
        assert_eq!(m.mu(0.0), 0.0);
        assert!((m.mu(0.15) - 0.8).abs() < 1e-12);
        assert!((m.mu(1.0) - 0.55).abs() < 1e-12);
        assert!((m.mu(-0.5) + m.mu(0.5)).abs() < 1e-15);
        assert!((m.mu(0.15 - 1e-9) - m.mu(0.15 + 1e-9)).abs() < 1e-8);
        assert!(m.mu(0.14) < 0.8 && m.mu(0.3) < 0.8);
    }

    /// Smiley & Horne's linear law k·(δ − 0.03w) with k = 2.4(p + 0.08p_r)√(wd), checked
    /// at the rated deflection of the 46x17 (cross-ply constants on a radial: the estimate
    /// lands within 35 % of the 204.6 kN rated load, as R-64 warns it may for radials).
    #[test]
    fn smiley_horne_closed_form() {
        let mut p = main_tyre();
        p.vertical = VerticalModel::SmileyHorne;
        let w: f64 = 0.432;
        let d: f64 = 1.17;
        let delta = 0.32 * p.section_height();
        let k = 2.4 * (1.53e6 + 0.08 * 1.53e6) * (w * d).sqrt();
        let closed = k * (delta - 0.03 * w);
        assert!((smiley_horne_force(&p, delta) - closed).abs() < 1e-6 * closed);
        assert!((closed - 204.6e3).abs() / 204.6e3 < 0.35, "{closed}");
        let m = TyreModel::build(&p);
        assert!((m.elastic_force(delta) - closed).abs() / closed < 1e-3);
        // Continuous and smooth where the parabola meets the line.
        let j = 0.06 * w;
        assert!((smiley_horne_force(&p, j - 1e-9) - smiley_horne_force(&p, j + 1e-9)).abs() < 1e-2);
    }

    /// A tabulated tyre inflated 5 % below its table pressure carries (0.95 p + 0.08 p)/(1.08 p)
    /// of the tabulated force at each deflection.
    #[test]
    fn table_scales_with_inflation_pressure() {
        let mut p = main_tyre();
        let m0 = TyreModel::build(&p);
        p.inflation_pressure *= 0.95;
        let m1 = TyreModel::build(&p);
        let expect = (0.95 + 0.08) / 1.08;
        assert!((m1.elastic_force(0.106) / m0.elastic_force(0.106) - expect).abs() < 1e-12);
    }

    /// The tyre never pulls; rim bottoming stiffens it; stored energy is the integral of
    /// the elastic force.
    #[test]
    fn vertical_force_is_unilateral_and_bottoms() {
        let m = TyreModel::build(&main_tyre());
        let c = m.contact(0.01, -50.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        assert_eq!(c.vertical, 0.0);
        assert_eq!(m.contact(-0.01, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0).vertical, 0.0);
        let b = main_tyre().bottoming();
        assert!(m.elastic_force(b + 0.01) - m.elastic_force(b) > 5e7 * 0.01 * 0.99);
        let (a, h) = (0.15, 1e-6);
        let num = (m.elastic_energy(a + h) - m.elastic_energy(a - h)) / (2.0 * h);
        assert!((num - m.elastic_force(a)).abs() / m.elastic_force(a) < 1e-6);
        let num = (m.elastic_energy(b + 0.02 + h) - m.elastic_energy(b + 0.02 - h)) / (2.0 * h);
        assert!((num - m.elastic_force(b + 0.02)).abs() / m.elastic_force(b + 0.02) < 1e-6);
    }

    /// In steady rolling the relaxation law's fixed point is the slip ratio
    /// κ = V_sx/(V_r + v_0); a spinning wheel on a still surface tends to κ = −1; at
    /// standstill the law is a spring, not 0/0, with the floor faded (V_r + min(V_r, v₀));
    /// past the peak the relaxation length falls to its floor.
    #[test]
    fn relaxation_law_fixed_point_and_standstill() {
        let m = TyreModel::build(&main_tyre());
        let re = 0.585 - 0.1 / 3.0;
        let (vx, omega) = (70.0, 0.9 * 70.0 / re);
        let vs = vx - omega * re;
        let k = vs / (vx + RELAX_FLOOR_SPEED);
        let c = m.contact(0.1, 0.0, vx, omega, k, 1.0, 0.0);
        assert!(c.slip_rate.abs() < 1e-9, "{}", c.slip_rate);
        assert!((c.slip - 0.1 * 70.0 / 70.5).abs() < 1e-12);
        let spin = 70.0 / re;
        let k_spin = -70.0 / (70.0 + RELAX_FLOOR_SPEED);
        assert!(m.contact(0.1, 0.0, 0.0, spin, k_spin, 1.0, 0.0).slip_rate.abs() < 1e-9);
        // At standstill the tread is a spring: a deflected tread holds its drag (no
        // relaxation, so a braked wheel does not creep), and a creep speed loads it at
        // V_sx/σ_e.
        let c0 = m.contact(0.1, 0.0, 0.0, 0.0, 0.01, 1.0, 0.0);
        assert_eq!(c0.slip_rate, 0.0);
        assert!(c0.drag > 0.0);
        let creep = m.contact(0.1, 0.0, 1e-3, 0.0, 0.01, 1.0, 0.0);
        assert!((creep.slip_rate - (1e-3 - 2e-3 * 0.01) / m.relaxation_length(0.01)).abs() < 1e-15);
        assert!((m.relaxation_length(0.0) - 0.6).abs() < 1e-15);
        assert!((m.relaxation_length(0.5) - 0.6 * SIGMA_FLOOR).abs() < 1e-15);
    }

    /// Regression: tyre touchdown made the vertical force jump by c·δ̇. With the damping
    /// ramp it rises from zero, and past the ramp depth it is F_el + c·δ̇.
    #[test]
    fn touchdown_force_is_continuous() {
        let m = TyreModel::build(&main_tyre());
        assert!(m.contact(1e-9, 3.0, 0.0, 0.0, 0.0, 1.0, 0.0).vertical < 1.0);
        let c = m.contact(0.05, 3.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        assert!((c.vertical - (m.elastic_force(0.05) + 3000.0 * 3.0)).abs() < 1e-6);
    }

    /// The step-aware rate: the exact rate for h·λ ≪ 1, and h·λ_h < 1 for any step, so
    /// explicit RK4 (stable to h·λ = 2.78) is stable whatever the relaxation length.
    #[test]
    fn step_aware_relaxation_rate_is_bounded() {
        assert_eq!(step_factor(0.0), 1.0);
        assert!((step_factor(0.1) - 1.0).abs() < 3e-5);
        for z in [0.5, 1.0, 3.0, 30.0, 3e3] {
            assert!(z * step_factor(z) < 1.0 + 1e-12, "z = {z}");
        }
        let m = TyreModel::build(&main_tyre());
        // Sliding at 150 m/s: λ = 150.5/(0.05·0.6) = 5017 /s; with h = 0.4 ms, h·λ_h < 1.
        let c = m.contact(0.1, 0.0, 150.0, 0.0, 0.9, 1.0, 4e-4);
        let exact = m.contact(0.1, 0.0, 150.0, 0.0, 0.9, 1.0, 0.0);
        let lam = 150.5 / m.relaxation_length(0.9);
        assert!((exact.slip_rate / (150.0 / 150.5 - 0.9) - lam).abs() / lam < 1e-9);
        assert!(4e-4 * c.slip_rate / (150.0 / 150.5 - 0.9) < 1.0);
    }
}
