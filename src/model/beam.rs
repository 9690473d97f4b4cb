//! Beam-element leg structure: the generic leg of the landing-gear simulation package
//! British Aerospace Airbus developed, whose paper gearsim follows ("a simple finite
//! element model … to represent the leg structure"), built from geometry instead of a
//! lumped stiffness.
//!
//! The leg is a stack of Euler–Bernoulli beam elements along the strut: the upper leg (the
//! fixed tube, the outer cylinder) from the attachment down to the lower bearing, the
//! lower leg (the sliding tube) from the bearing to the axle, at a reference stroke. Each
//! node has five freedoms in the leg frame ([`super::leg`]): the fore–aft and side
//! translations u_p, u_l, their slopes along the strut θ_p = du_p/dz, θ_l = du_l/dz, and
//! the torsion φ about the strut. The sixth, axial, freedom is the oleo's. The bearing node
//! carries two torsions, the upper leg's and the lower leg's, joined by the torque link's
//! torsional spring. Pin-jointed stays are rods with axial stiffness only, from a node to a
//! point on the airframe (a folding drag or side stay locked straight is its two rods in
//! series); a built-in stay is a tube fixed at both ends, which resists the node's
//! rotation too. The top is built in (`top = "clamped"`) or hung on a trunnion: its pin across
//! the aircraft (`"trunnion_lateral"`, the leg free to swing fore and aft, held by a drag
//! stay) or fore and aft (`"trunnion_fore_aft"`, a sideways-retracting leg held by a side
//! stay).
//!
//! From the assembled stiffness and mass matrices:
//! - the axle's static flexibility (fore–aft, side, torsion of the lower leg), whose
//!   inverse is the stiffness the time model's axle springs take ([`super::leg::LegParams`]);
//! - the leg's modes with the unsprung mass at the axle (K·φ = ω²·M·φ, mass-normalised),
//!   each labelled by the share of its kinetic energy in fore–aft bending, side bending
//!   and torsion;
//! - their modal reduction to the first r modes, with the discarded modes' static
//!   distortion kept as a residual flexibility (that package's reduction: the higher modes
//!   "respond without any lags"), so the reduced leg's statics are exact whatever r.
//!
//! Element matrices: Przemieniecki, *Theory of Matrix Structural Analysis* (1968): the
//! cubic Hermite bending element's stiffness EI/h³·[12, 6h, …] and consistent mass
//! ρAh/420·[156, 22h, …], and the linear torsion element's GJ/h·[1, −1; −1, 1] and
//! ρJh/6·[2, 1; 1, 2]. Tube sections: I = π(D⁴ − d⁴)/64, J = 2I, A = π(D² − d²)/4.

use nalgebra::{DMatrix, DVector, Matrix2, Matrix3};
use serde::{Deserialize, Serialize};

use super::Checks;

/// A tube of the leg: its section and material. The material's defaults are 300M steel,
/// the usual landing-gear steel (MMPDS: E = 29.0 Msi, G = 11.0 Msi, 0.283 lb/in³).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tube {
    /// Outside diameter D (m).
    pub outer_diameter: f64,
    /// Wall thickness t (m); the bore is D − 2t.
    pub wall_thickness: f64,
    /// Young's modulus E (Pa).
    #[serde(default = "steel_e")]
    pub youngs_modulus: f64,
    /// Shear modulus G (Pa).
    #[serde(default = "steel_g")]
    pub shear_modulus: f64,
    /// Density ρ (kg/m³).
    #[serde(default = "steel_rho")]
    pub density: f64,
    /// Mass carried along the tube besides its wall (kg/m): oil, seals, the inner tube.
    #[serde(default)]
    pub added_mass: f64,
}

fn steel_e() -> f64 {
    199.9e9
}
fn steel_g() -> f64 {
    75.8e9
}
fn steel_rho() -> f64 {
    7833.0
}

impl Tube {
    /// Second moment of area I (m⁴).
    pub fn second_moment(&self) -> f64 {
        let (d_o, d_i) = (self.outer_diameter, self.outer_diameter - 2.0 * self.wall_thickness);
        std::f64::consts::PI * (d_o.powi(4) - d_i.powi(4)) / 64.0
    }
    /// Section area A (m²).
    pub fn area(&self) -> f64 {
        let (d_o, d_i) = (self.outer_diameter, self.outer_diameter - 2.0 * self.wall_thickness);
        std::f64::consts::PI * (d_o * d_o - d_i * d_i) / 4.0
    }
    /// Bending rigidity EI (N·m²).
    pub fn bending_rigidity(&self) -> f64 {
        self.youngs_modulus * self.second_moment()
    }
    /// Axial rigidity EA (N).
    pub fn axial_rigidity(&self) -> f64 {
        self.youngs_modulus * self.area()
    }
    /// Torsional rigidity GJ (N·m²/rad), J = 2I for a round tube.
    pub fn torsional_rigidity(&self) -> f64 {
        self.shear_modulus * 2.0 * self.second_moment()
    }
    /// Mass per length (kg/m), the wall's and the added.
    pub fn mass_per_length(&self) -> f64 {
        self.density * self.area() + self.added_mass
    }
    /// Polar mass moment of inertia per length (kg·m): the wall's ρ·J (the added mass is
    /// taken to sit on the axis).
    fn polar_inertia_per_length(&self) -> f64 {
        self.density * 2.0 * self.second_moment()
    }

    fn check(&self, c: &mut Checks, field: &str) {
        c.positive(&format!("{field}.outer_diameter"), self.outer_diameter);
        c.rule(
            self.wall_thickness > 0.0 && self.wall_thickness <= 0.5 * self.outer_diameter,
            &format!("{field}.wall_thickness"),
            self.wall_thickness,
            "must be greater than 0 and at most half the outer diameter (a solid bar)",
        );
        c.positive(&format!("{field}.youngs_modulus"), self.youngs_modulus);
        c.positive(&format!("{field}.shear_modulus"), self.shear_modulus);
        c.positive(&format!("{field}.density"), self.density);
        c.non_negative(&format!("{field}.added_mass"), self.added_mass);
    }
}

/// How the leg's top is held on the airframe.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Top {
    /// Built in: every freedom held.
    #[default]
    Clamped,
    /// On a trunnion pin running across the aircraft (a leg retracting fore or aft):
    /// translations, side slope and torsion held, the fore–aft slope free, so a drag stay
    /// must hold the leg fore and aft.
    TrunnionLateral,
    /// On a trunnion pin running fore and aft (a leg retracting sideways, as most main
    /// gears): the side slope free, so a side stay must hold the leg sideways.
    TrunnionForeAft,
}

/// A stay from the leg at `at` down the strut to a point on the airframe: pin-jointed, a
/// rod of axial stiffness only (`stiffness`), or built in at both ends, a tube
/// (`built_in`: its section and material, its length the distance between its ends),
/// which resists the node's rotation too.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stay {
    /// Where it meets the leg: distance down the strut from the attachment (m).
    pub at: f64,
    /// Its airframe end in the leg frame from the attachment (m): [fore, side, down the
    /// strut].
    pub to: [f64; 3],
    /// A pin-jointed stay's axial stiffness EA/L (N/m).
    #[serde(default)]
    pub stiffness: Option<f64>,
    /// A built-in stay's tube.
    #[serde(default)]
    pub built_in: Option<Tube>,
}

impl Stay {
    /// The stay's axis from its leg end to its airframe end, in the leg frame (m), and
    /// its length.
    fn axis(&self) -> (nalgebra::Vector3<f64>, f64) {
        let d = nalgebra::Vector3::new(self.to[0], self.to[1], self.to[2] - self.at);
        let len = d.norm();
        (d / len, len)
    }

    /// The stay's stiffness and mass at its leg end, the other end held, over the leg
    /// node's [u_p, θ_p, u_l, θ_l, φ]. A rod: EA/L·n·nᵀ on the translations across the
    /// strut (the axial freedom is the oleo's), massless. A built-in tube: the clamped–free
    /// beam element's end block in the leg frame over [u, ψ] (translation, rotation vector),
    /// K_uu = EA/L·nnᵀ + 12EI/L³·(1 − nnᵀ), K_uψ = −6EI/L²·[n]×, K_ψψ = GJ/L·nnᵀ +
    /// 4EI/L·(1 − nnᵀ), and the consistent mass alike (ρAL/3, 156, −22L·[n]×, 4L² over 420,
    /// ρJL/3), mapped to the node's freedoms by u = (u_p, u_l, 0), ψ = (−θ_l, θ_p, φ) (a
    /// rotation ψ_l about e_l moves a point z down the strut by ψ_l·z along e_p).
    fn end_block(&self) -> ([[f64; 5]; 5], [[f64; 5]; 5]) {
        let (kl, ml) = self.end_block_leg_frame();
        // Columns: the node's freedoms; rows: [u_p, u_l, u_s, ψ_p, ψ_l, ψ_s].
        let mut a = nalgebra::SMatrix::<f64, 6, 5>::zeros();
        a[(0, U_P)] = 1.0;
        a[(1, U_L)] = 1.0;
        a[(3, T_L)] = -1.0;
        a[(4, T_P)] = 1.0;
        a[(5, PHI)] = 1.0;
        let (k, m) = (a.transpose() * kl * a, a.transpose() * ml * a);
        (std::array::from_fn(|i| std::array::from_fn(|j| k[(i, j)])), std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])))
    }

    /// [`Self::end_block`] in the leg frame over [u, ψ], before the mapping.
    fn end_block_leg_frame(&self) -> (nalgebra::Matrix6<f64>, nalgebra::Matrix6<f64>) {
        use nalgebra::{Matrix3, Matrix6};
        let (n, len) = self.axis();
        let nn = n * n.transpose();
        let across = Matrix3::identity() - nn;
        let cross = n.cross_matrix();
        match (&self.built_in, self.stiffness) {
            (Some(t), _) => {
                let (ei, ea, gj) = (t.bending_rigidity(), t.axial_rigidity(), t.torsional_rigidity());
                let mut k = Matrix6::zeros();
                k.fixed_view_mut::<3, 3>(0, 0).copy_from(&(nn * (ea / len) + across * (12.0 * ei / len.powi(3))));
                k.fixed_view_mut::<3, 3>(0, 3).copy_from(&(cross * (-6.0 * ei / (len * len))));
                k.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cross * (-6.0 * ei / (len * len))).transpose());
                k.fixed_view_mut::<3, 3>(3, 3).copy_from(&(nn * (gj / len) + across * (4.0 * ei / len)));
                let c = t.mass_per_length() * len / 420.0;
                let mut m = Matrix6::zeros();
                m.fixed_view_mut::<3, 3>(0, 0).copy_from(&(nn * (t.mass_per_length() * len / 3.0) + across * (156.0 * c)));
                m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(cross * (-22.0 * len * c)));
                m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cross * (-22.0 * len * c)).transpose());
                m.fixed_view_mut::<3, 3>(3, 3)
                    .copy_from(&(nn * (t.polar_inertia_per_length() * len / 3.0) + across * (4.0 * len * len * c)));
                (k, m)
            }
            (None, k) => {
                let mut km = Matrix6::zeros();
                km.fixed_view_mut::<3, 3>(0, 0).copy_from(&(nn * k.unwrap_or(0.0)));
                (km, Matrix6::zeros())
            }
        }
    }
}

/// The beam-element leg's data: the `[beam]` table of a leg structure file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamLeg {
    /// The upper leg, the fixed tube (outer cylinder).
    pub upper: Tube,
    /// The lower leg, the sliding tube.
    pub lower: Tube,
    /// The lower bearing: distance down the strut from the attachment (m), where the upper
    /// leg ends and the lower leg's free length begins.
    pub bearing: f64,
    /// The stroke at which the leg's geometry is taken (m): the lower leg reaches from the
    /// bearing to the axle at L − s_ref. Default 0, fully extended (the longest free
    /// length, the most flexible leg).
    #[serde(default)]
    pub reference_stroke: f64,
    /// Elements along each of the two tubes (more where a stay meets the leg).
    #[serde(default = "elements")]
    pub elements: usize,
    #[serde(default)]
    pub top: Top,
    /// The torque link's torsional stiffness between the upper and the lower leg (N·m/rad).
    pub torque_link_stiffness: f64,
    #[serde(default)]
    pub stays: Vec<Stay>,
    /// The axle springs' damping as a fraction of critical on the axle's mass (the
    /// unsprung mass and the wheels): c = 2ζ·√(k·m) fore–aft and side, in place of the
    /// leg file's `fore_aft_damping` — the diagonal modal damping of the seed package's
    /// reduced leg, for the modes the springs stand for. A steel leg: 0.01–0.03.
    #[serde(default)]
    pub damping_ratio: Option<f64>,
}

fn elements() -> usize {
    4
}

/// Freedoms per node, in this order.
const U_P: usize = 0;
const T_P: usize = 1;
const U_L: usize = 2;
const T_L: usize = 3;
const PHI: usize = 4;

/// Which freedom a mode moves most: its kinetic energy's shares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeShare {
    pub fore_aft: f64,
    pub side: f64,
    pub torsion: f64,
}

impl ModeShare {
    /// "fore–aft bending", "side bending" or "torsion", whichever has the largest share.
    pub fn label(&self) -> &'static str {
        if self.fore_aft >= self.side && self.fore_aft >= self.torsion {
            "fore-aft bending"
        } else if self.side >= self.torsion {
            "side bending"
        } else {
            "torsion"
        }
    }
}

/// A mode of the leg.
#[derive(Debug, Clone)]
pub struct LegMode {
    /// Natural frequency (Hz).
    pub frequency: f64,
    /// Mass-normalised shape (φᵀ·M·φ = 1) over the free freedoms.
    pub shape: DVector<f64>,
    pub share: ModeShare,
}

/// The assembled leg: stiffness and mass over the free freedoms.
#[derive(Debug, Clone)]
pub struct BeamModel {
    pub stiffness: DMatrix<f64>,
    pub mass: DMatrix<f64>,
    /// The free freedoms' indices of the axle's fore–aft and side translations and the
    /// lower leg's torsion there.
    pub axle: [usize; 3],
    /// Each free freedom's kind (U_P … PHI).
    kinds: Vec<usize>,
    /// Node positions down the strut (m).
    pub nodes: Vec<f64>,
    /// Whether the top's pin leaves the leg free to swing with no stay across the swing.
    mechanism: bool,
}

/// Why a beam leg cannot be assembled or solved.
#[derive(Debug, Clone, PartialEq)]
pub enum BeamError {
    /// The stiffness is singular: the leg is a mechanism (a trunnion top with no drag stay).
    Mechanism,
}

impl std::fmt::Display for BeamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BeamError::Mechanism => {
                write!(f, "the leg is a mechanism: its stiffness is singular (a trunnion top needs a stay across its swing)")
            }
        }
    }
}

impl std::error::Error for BeamError {}

impl BeamLeg {
    /// Checks against the leg's length L at full extension (m).
    pub fn check(&self, c: &mut Checks, field: &str, length: f64) {
        self.upper.check(c, &format!("{field}.upper"));
        self.lower.check(c, &format!("{field}.lower"));
        c.rule(
            self.reference_stroke >= 0.0 && self.reference_stroke < length,
            &format!("{field}.reference_stroke"),
            self.reference_stroke,
            "must lie in [0, length)",
        );
        let bottom = length - self.reference_stroke;
        c.rule(
            self.bearing > 0.0 && self.bearing < bottom,
            &format!("{field}.bearing"),
            self.bearing,
            &format!("must lie between the attachment and the axle at the reference stroke: in (0, {bottom})"),
        );
        c.rule((1..=50).contains(&self.elements), &format!("{field}.elements"), self.elements, "must lie in [1, 50]");
        c.positive(&format!("{field}.torque_link_stiffness"), self.torque_link_stiffness);
        if let Some(z) = self.damping_ratio {
            c.in_range(&format!("{field}.damping_ratio"), z, 0.0, 1.0);
        }
        for (i, s) in self.stays.iter().enumerate() {
            let f = format!("{field}.stays[{i}]");
            c.rule(s.at > 0.0 && s.at <= bottom, &format!("{f}.at"), s.at, &format!("must lie on the leg: in (0, {bottom}]"));
            match (s.stiffness, &s.built_in) {
                (Some(k), None) => c.positive(&format!("{f}.stiffness"), k),
                (None, Some(t)) => t.check(c, &format!("{f}.built_in")),
                _ => c.rule(
                    false,
                    &f,
                    "",
                    "give a pin-jointed stay's axial `stiffness` (N/m) or a built-in stay's tube as `built_in`, one of the two",
                ),
            }
            let d = [s.to[0], s.to[1], s.to[2] - s.at];
            c.rule(
                d.iter().all(|v| v.is_finite()) && (d[0] * d[0] + d[1] * d[1]).sqrt() > 1e-3,
                &format!("{f}.to"),
                format!("{:?}", s.to),
                "must be finite and lie off the strut's axis (a stay along the strut carries only axial load, which is the oleo's)",
            );
        }
        let (free, _, stay) = self.swing();
        if self.is_mechanism() {
            c.rule(false, &format!("{field}.top"), format!("\"{free}\""), &format!("a trunnion leaves the leg free to swing {stay}"));
        }
    }

    /// The top's free swing: its name, the component of a stay's `to` that holds it, and
    /// what to give.
    fn swing(&self) -> (&'static str, usize, &'static str) {
        match self.top {
            Top::Clamped => ("", 0, ""),
            Top::TrunnionLateral => ("trunnion_lateral", 0, "fore and aft: give a drag stay (a stay with a fore component in `to`)"),
            Top::TrunnionForeAft => ("trunnion_fore_aft", 1, "sideways: give a side stay (a stay with a side component in `to`)"),
        }
    }

    /// Whether the top's trunnion leaves the leg free to swing with no stay across it.
    pub fn is_mechanism(&self) -> bool {
        let (free, component, _) = self.swing();
        !free.is_empty() && !self.stays.iter().any(|s| s.to[component] != 0.0)
    }

    /// Assembles the leg at its reference stroke, for a leg of length L (m).
    pub fn assemble(&self, length: f64) -> BeamModel {
        let bottom = length - self.reference_stroke;
        let mut nodes: Vec<f64> = (0..=self.elements).map(|i| self.bearing * i as f64 / self.elements as f64).collect();
        nodes.extend((1..=self.elements).map(|i| self.bearing + (bottom - self.bearing) * i as f64 / self.elements as f64));
        for s in &self.stays {
            if nodes.iter().all(|z| (z - s.at).abs() > 1e-9) {
                nodes.push(s.at);
            }
        }
        nodes.sort_by(f64::total_cmp);
        let bearing = nodes.iter().position(|z| (z - self.bearing).abs() < 1e-9).expect("a node at the bearing");
        // Full freedoms: five a node, and the lower leg's own torsion at the bearing last.
        let n_full = 5 * nodes.len() + 1;
        let phi_lower = n_full - 1;
        let dof = |node: usize, kind: usize, lower: bool| if kind == PHI && lower && node == bearing { phi_lower } else { 5 * node + kind };
        let mut k = DMatrix::zeros(n_full, n_full);
        let mut m = DMatrix::zeros(n_full, n_full);
        for e in 0..nodes.len() - 1 {
            let h = nodes[e + 1] - nodes[e];
            let lower = 0.5 * (nodes[e] + nodes[e + 1]) > self.bearing;
            let tube = if lower { &self.lower } else { &self.upper };
            let (ke, me) = bending_element(tube.bending_rigidity(), tube.mass_per_length(), h);
            for (u, t) in [(U_P, T_P), (U_L, T_L)] {
                let idx = [dof(e, u, lower), dof(e, t, lower), dof(e + 1, u, lower), dof(e + 1, t, lower)];
                scatter(&mut k, &mut m, &idx, &ke, &me);
            }
            let (gj, rj) = (tube.torsional_rigidity(), tube.polar_inertia_per_length());
            let kt = [[gj / h, -gj / h], [-gj / h, gj / h]];
            let mt = [[rj * h / 3.0, rj * h / 6.0], [rj * h / 6.0, rj * h / 3.0]];
            let idx = [dof(e, PHI, lower), dof(e + 1, PHI, lower)];
            for a in 0..2 {
                for b in 0..2 {
                    k[(idx[a], idx[b])] += kt[a][b];
                    m[(idx[a], idx[b])] += mt[a][b];
                }
            }
        }
        // The torque link between the two legs' torsions at the bearing.
        let (a, b) = (dof(bearing, PHI, false), phi_lower);
        let kl = self.torque_link_stiffness;
        k[(a, a)] += kl;
        k[(b, b)] += kl;
        k[(a, b)] -= kl;
        k[(b, a)] -= kl;
        // Stays: their end blocks on the node's freedoms (the upper leg's torsion there).
        for st in &self.stays {
            let node = nodes.iter().position(|z| (z - st.at).abs() < 1e-9).expect("a node at the stay");
            let idx: [usize; 5] = std::array::from_fn(|kind| dof(node, kind, false));
            let (ks, ms) = st.end_block();
            for a in 0..5 {
                for b in 0..5 {
                    k[(idx[a], idx[b])] += ks[a][b];
                    m[(idx[a], idx[b])] += ms[a][b];
                }
            }
        }
        // The top's held freedoms.
        let held: &[usize] = match self.top {
            Top::Clamped => &[U_P, T_P, U_L, T_L, PHI],
            Top::TrunnionLateral => &[U_P, U_L, T_L, PHI],
            Top::TrunnionForeAft => &[U_P, T_P, U_L, PHI],
        };
        let free: Vec<usize> = (0..n_full).filter(|i| !held.contains(i)).collect();
        let kinds: Vec<usize> = free.iter().map(|&i| if i == phi_lower { PHI } else { i % 5 }).collect();
        let position = |full: usize| free.iter().position(|&i| i == full).expect("a free freedom");
        let last = nodes.len() - 1;
        let axle = [position(dof(last, U_P, true)), position(dof(last, U_L, true)), position(dof(last, PHI, true))];
        BeamModel {
            stiffness: k.select_rows(&free).select_columns(&free),
            mass: m.select_rows(&free).select_columns(&free),
            axle,
            kinds,
            nodes,
            mechanism: self.is_mechanism(),
        }
    }
}

/// The cubic Hermite bending element's stiffness and consistent mass over [u₁, θ₁, u₂, θ₂].
fn bending_element(ei: f64, rho_a: f64, h: f64) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    let (h2, s) = (h * h, ei / (h * h * h));
    let k = [
        [12.0 * s, 6.0 * h * s, -12.0 * s, 6.0 * h * s],
        [6.0 * h * s, 4.0 * h2 * s, -6.0 * h * s, 2.0 * h2 * s],
        [-12.0 * s, -6.0 * h * s, 12.0 * s, -6.0 * h * s],
        [6.0 * h * s, 2.0 * h2 * s, -6.0 * h * s, 4.0 * h2 * s],
    ];
    let c = rho_a * h / 420.0;
    let m = [
        [156.0 * c, 22.0 * h * c, 54.0 * c, -13.0 * h * c],
        [22.0 * h * c, 4.0 * h2 * c, 13.0 * h * c, -3.0 * h2 * c],
        [54.0 * c, 13.0 * h * c, 156.0 * c, -22.0 * h * c],
        [-13.0 * h * c, -3.0 * h2 * c, -22.0 * h * c, 4.0 * h2 * c],
    ];
    (k, m)
}

fn scatter(k: &mut DMatrix<f64>, m: &mut DMatrix<f64>, idx: &[usize; 4], ke: &[[f64; 4]; 4], me: &[[f64; 4]; 4]) {
    for a in 0..4 {
        for b in 0..4 {
            k[(idx[a], idx[b])] += ke[a][b];
            m[(idx[a], idx[b])] += me[a][b];
        }
    }
}

impl BeamModel {
    /// The axle's static flexibility: its fore–aft and side deflections and the lower leg's
    /// twist there under a unit fore–aft force, side force and torque (m/N, rad/(N·m)).
    pub fn axle_flexibility(&self) -> Result<Matrix3<f64>, BeamError> {
        if self.mechanism {
            return Err(BeamError::Mechanism);
        }
        let lu = self.stiffness.clone().cholesky().ok_or(BeamError::Mechanism)?;
        let mut g = Matrix3::zeros();
        for (j, &b) in self.axle.iter().enumerate() {
            let mut e = DVector::zeros(self.stiffness.nrows());
            e[b] = 1.0;
            let x = lu.solve(&e);
            for (i, &a) in self.axle.iter().enumerate() {
                g[(i, j)] = x[a];
            }
        }
        Ok(g)
    }

    /// The axle's stiffness in fore–aft and side translation, the torsion left free
    /// (N/m): the inverse of the flexibility's translational block, as the time model's
    /// axle springs take it.
    pub fn axle_stiffness(&self) -> Result<Matrix2<f64>, BeamError> {
        let g = self.axle_flexibility()?;
        g.fixed_view::<2, 2>(0, 0).into_owned().try_inverse().ok_or(BeamError::Mechanism)
    }

    /// The leg's modes, lowest first, with a mass (kg) at the axle in fore–aft and side
    /// translation and a moment of inertia (kg·m²) about the strut there.
    pub fn modes(&self, axle_mass: f64, axle_inertia: f64) -> Result<Vec<LegMode>, BeamError> {
        if self.mechanism {
            return Err(BeamError::Mechanism);
        }
        let mut m = self.mass.clone();
        m[(self.axle[0], self.axle[0])] += axle_mass;
        m[(self.axle[1], self.axle[1])] += axle_mass;
        m[(self.axle[2], self.axle[2])] += axle_inertia;
        let l = m.clone().cholesky().ok_or(BeamError::Mechanism)?.l();
        let l_inv = l.clone().try_inverse().ok_or(BeamError::Mechanism)?;
        let a = &l_inv * &self.stiffness * l_inv.transpose();
        let a = (&a + a.transpose()) * 0.5;
        let eig = a.symmetric_eigen();
        let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
        if eig.eigenvalues[order[0]] <= 0.0 {
            return Err(BeamError::Mechanism);
        }
        let lt_inv = l_inv.transpose();
        let mut shapes: Vec<DVector<f64>> = order.iter().map(|&i| &lt_inv * eig.eigenvectors.column(i)).collect();
        let values: Vec<f64> = order.iter().map(|&i| eig.eigenvalues[i]).collect();
        // A round tube bends alike in both planes: a repeated frequency's shapes are any
        // basis of its pair, so turn each cluster to the basis that splits its kinetic
        // energy most between fore–aft and the rest (the eigenvectors, within the cluster,
        // of its fore–aft part of M).
        let fore: Vec<bool> = self.kinds.iter().map(|&k| k == U_P || k == T_P).collect();
        let mut start = 0;
        while start < shapes.len() {
            let mut end = start + 1;
            while end < shapes.len() && values[end] - values[start] <= 1e-8 * values[start] {
                end += 1;
            }
            if end - start > 1 {
                let n = end - start;
                let mf: Vec<DVector<f64>> = shapes[start..end]
                    .iter()
                    .map(|v| DVector::from_iterator(v.len(), (&m * v).iter().zip(&fore).map(|(x, &f)| if f { *x } else { 0.0 })))
                    .collect();
                let s = DMatrix::from_fn(n, n, |a, b| shapes[start + a].dot(&mf[b]));
                let rot = ((&s + s.transpose()) * 0.5).symmetric_eigen().eigenvectors;
                let turned: Vec<DVector<f64>> = (0..n)
                    .map(|c| (0..n).fold(DVector::zeros(shapes[start].len()), |acc, a| acc + &shapes[start + a] * rot[(a, c)]))
                    .collect();
                shapes.splice(start..end, turned);
            }
            start = end;
        }
        Ok(shapes
            .into_iter()
            .zip(values)
            .map(|(shape, value)| {
                let mphi = &m * &shape;
                let mut share = ModeShare { fore_aft: 0.0, side: 0.0, torsion: 0.0 };
                for (r, kind) in self.kinds.iter().enumerate() {
                    let e = shape[r] * mphi[r];
                    match *kind {
                        U_P | T_P => share.fore_aft += e,
                        U_L | T_L => share.side += e,
                        _ => share.torsion += e,
                    }
                }
                LegMode { frequency: value.sqrt() / std::f64::consts::TAU, shape, share }
            })
            .collect())
    }
}

impl BeamLeg {
    /// What `gearsim check` reports of a beam leg of length L: the axle's stiffness the
    /// time model takes, its torsional stiffness, and the first `n` modes with a mass (kg)
    /// and a moment of inertia about the strut (kg·m²) at the axle, each with its
    /// kind and its share of the axle's fore–aft static flexibility, then what the `n`
    /// together carry of each of the axle's flexibilities ([`reduce`]).
    pub fn describe(&self, length: f64, axle_mass: f64, axle_inertia: f64, n: usize) -> Result<Vec<String>, BeamError> {
        let model = self.assemble(length);
        let g = model.axle_flexibility()?;
        let k = model.axle_stiffness()?;
        let modes = model.modes(axle_mass, axle_inertia)?;
        let mut out = vec![format!(
            "axle stiffness: fore-aft {:.4} MN/m, side {:.4} MN/m, coupling {:.4} MN/m; torsion {:.4} MN·m/rad ({} elements, at {} m of stroke)",
            k[(0, 0)] * 1e-6,
            k[(1, 1)] * 1e-6,
            k[(0, 1)] * 1e-6 + 0.0,
            1e-6 / g[(2, 2)],
            model.nodes.len() - 1,
            self.reference_stroke,
        )];
        for (i, m) in modes.iter().take(n).enumerate() {
            let b = m.shape[model.axle[0]];
            let w2 = (std::f64::consts::TAU * m.frequency).powi(2);
            out.push(format!(
                "mode {}: {:8.2} Hz  {:<16} ({:.0} % fore-aft, {:.0} % side, {:.0} % torsion; {:.1} % of the axle's fore-aft flexibility)",
                i + 1,
                m.frequency,
                m.share.label(),
                100.0 * m.share.fore_aft,
                100.0 * m.share.side,
                100.0 * m.share.torsion,
                100.0 * b * b / w2 / g[(0, 0)],
            ));
        }
        let r = n.min(modes.len());
        let red = reduce(&model, &modes, r, &g);
        let rest = |i: usize| red.residual[(i, i)] / g[(i, i)];
        out.push(format!(
            "past the first {r} modes, the residual flexibility a reduction to them keeps: {:.2e} of the axle's fore-aft static flexibility, {:.2e} of its side, {:.2e} of its torsion",
            rest(0),
            rest(1),
            rest(2)
        ));
        Ok(out)
    }
}

/// The axle's flexibility reduced to the first r modes: the modes' part Σ φ_b·φ_bᵀ/ω² and
/// the rest, the discarded modes' static distortion, kept as a residual flexibility.
#[derive(Debug, Clone)]
pub struct Reduced {
    pub modal: Matrix3<f64>,
    pub residual: Matrix3<f64>,
}

/// Reduces the axle's flexibility `g` (from [`BeamModel::axle_flexibility`]) to the first
/// `r` of `modes`, read at the model's axle freedoms.
pub fn reduce(model: &BeamModel, modes: &[LegMode], r: usize, g: &Matrix3<f64>) -> Reduced {
    let mut modal = Matrix3::zeros();
    for mode in modes.iter().take(r) {
        let w2 = (std::f64::consts::TAU * mode.frequency).powi(2);
        let phi = nalgebra::Vector3::new(mode.shape[model.axle[0]], mode.shape[model.axle[1]], mode.shape[model.axle[2]]);
        modal += phi * phi.transpose() / w2;
    }
    Reduced { modal, residual: g - modal }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tube(d: f64, t: f64) -> Tube {
        Tube {
            outer_diameter: d,
            wall_thickness: t,
            youngs_modulus: steel_e(),
            shear_modulus: steel_g(),
            density: steel_rho(),
            added_mass: 0.0,
        }
    }

    /// One uniform tube from top to axle (the same section above and below the bearing),
    /// clamped, with a torque link of stiffness `k_tl`.
    fn cantilever(length: f64, elements: usize, k_tl: f64) -> BeamLeg {
        BeamLeg {
            upper: tube(0.2, 0.02),
            lower: tube(0.2, 0.02),
            bearing: 0.5 * length,
            reference_stroke: 0.0,
            elements,
            top: Top::Clamped,
            torque_link_stiffness: k_tl,
            stays: Vec::new(),
            damping_ratio: None,
        }
    }

    /// A uniform cantilever's statics against the closed forms: the tip deflection under
    /// a tip load PL³/(3EI), exact for Hermite elements (Przemieniecki), the same in both
    /// planes and uncoupled; the twist under a tip torque L/(GJ) plus the torque link's
    /// 1/k_tl in series.
    #[test]
    fn cantilever_statics_are_the_closed_forms() {
        let (l, k_tl) = (2.0, 3.0e6);
        let leg = cantilever(l, 3, k_tl);
        let t = &leg.upper;
        let ei = t.bending_rigidity();
        let gj = t.torsional_rigidity();
        let g = leg.assemble(l).axle_flexibility().unwrap();
        let tip = l.powi(3) / (3.0 * ei);
        assert!((g[(0, 0)] / tip - 1.0).abs() < 1e-10 && (g[(1, 1)] / tip - 1.0).abs() < 1e-10, "{g}");
        assert!(g[(0, 1)].abs() < 1e-12 * tip && g[(0, 2)].abs() < 1e-12 * tip);
        let twist = l / gj + 1.0 / k_tl;
        assert!((g[(2, 2)] / twist - 1.0).abs() < 1e-10, "{} against {twist}", g[(2, 2)]);
    }

    /// A uniform clamped–free beam's first three bending frequencies,
    /// ω = (βL)²·√(EI/(ρA·L⁴)) with βL = 1.8751, 4.6941, 7.8548 (Euler–Bernoulli; Blevins,
    /// *Formulas for Natural Frequency and Mode Shape*, table 8-1): within 0.05 % on 16
    /// elements, each appearing twice (fore–aft and side, the tube round), with the mode's
    /// energy wholly in its plane; and the first torsion mode of a bar clamped at one end,
    /// ω = (π/2)·√(GJ/(ρJ))/L, with a stiff torque link.
    #[test]
    fn cantilever_frequencies_are_the_closed_forms() {
        let l = 2.0;
        let leg = cantilever(l, 8, 1e11);
        let t = &leg.upper;
        let (ei, rho_a) = (t.bending_rigidity(), t.mass_per_length());
        let model = leg.assemble(l);
        let modes = model.modes(0.0, 0.0).unwrap();
        let bending: Vec<&LegMode> = modes.iter().filter(|m| m.share.torsion < 1e-9).collect();
        for (k, bl) in [1.8751_f64, 4.6941, 7.8548].iter().enumerate() {
            let f = bl * bl * (ei / (rho_a * l.powi(4))).sqrt() / std::f64::consts::TAU;
            for m in &bending[2 * k..2 * k + 2] {
                assert!((m.frequency / f - 1.0).abs() < 5e-4, "mode {k}: {} against {f} Hz", m.frequency);
                assert!(m.share.fore_aft.max(m.share.side) > 1.0 - 1e-9);
            }
        }
        let torsion = modes.iter().find(|m| m.share.torsion > 0.99).unwrap();
        let f = 0.25 * (t.shear_modulus / t.density).sqrt() / l;
        assert!((torsion.frequency / f - 1.0).abs() < 5e-3, "{} against {f} Hz", torsion.frequency);
        assert_eq!(torsion.share.label(), "torsion");
    }

    /// A cantilever carrying a tip mass M: its fundamental against Rayleigh's estimate with
    /// the static deflection shape, ω² = 3EI/(L³·(M + 33/140·m)) (Timoshenko, *Vibration
    /// Problems in Engineering*), within 0.5 % at M = 5·m, where the estimate is good to
    /// a fraction of that.
    #[test]
    fn tip_mass_fundamental_is_rayleighs() {
        let l = 2.0;
        let leg = cantilever(l, 8, 1e9);
        let t = &leg.upper;
        let (ei, m_beam) = (t.bending_rigidity(), t.mass_per_length() * l);
        let tip = 5.0 * m_beam;
        let modes = leg.assemble(l).modes(tip, 0.0).unwrap();
        let f = (3.0 * ei / (l.powi(3) * (tip + 33.0 / 140.0 * m_beam))).sqrt() / std::f64::consts::TAU;
        assert!((modes[0].frequency / f - 1.0).abs() < 5e-3, "{} against {f} Hz", modes[0].frequency);
    }

    /// A stay at a of a cantilever (a spring k across it, fore–aft): the tip's
    /// flexibility by superposition of the free cantilever's influence functions,
    /// δ_tip/P = L³/(3EI) − R·a²(3L − a)/(6EI)/P with the stay's reaction
    /// R = k·P·a²(3L − a)/(6EI) / (1 + k·a³/(3EI)); exact for the elements, the stay on a
    /// node. A stay at 45° in plan stiffens both planes and couples them; and a trunnion top
    /// with no fore–aft stay is refused as a mechanism.
    #[test]
    fn a_stay_stiffens_the_leg_as_superposition_has_it() {
        let (l, a, k) = (2.0, 0.7, 2.0e7);
        let mut leg = cantilever(l, 4, 1e9);
        leg.stays.push(Stay { at: a, to: [1.0, 0.0, a], stiffness: Some(k), built_in: None });
        let t = &leg.upper;
        let ei = t.bending_rigidity();
        let g = leg.assemble(l).axle_flexibility().unwrap();
        let cross = a * a * (3.0 * l - a) / (6.0 * ei);
        let r = k * cross / (1.0 + k * a.powi(3) / (3.0 * ei));
        let expect = l.powi(3) / (3.0 * ei) - r * cross;
        assert!((g[(0, 0)] / expect - 1.0).abs() < 1e-9, "{} against {expect}", g[(0, 0)]);
        assert!((g[(1, 1)] * 3.0 * ei / l.powi(3) - 1.0).abs() < 1e-9, "the side plane untouched");
        leg.stays[0].to = [1.0, 1.0, a];
        let g = leg.assemble(l).axle_flexibility().unwrap();
        assert!(g[(0, 1)] < 0.0 && g[(0, 0)] < l.powi(3) / (3.0 * ei) && g[(1, 1)] < l.powi(3) / (3.0 * ei));
        let mut free = cantilever(l, 4, 1e9);
        free.top = Top::TrunnionLateral;
        assert_eq!(free.assemble(l).axle_flexibility().unwrap_err(), BeamError::Mechanism);
        let mut c = Checks::default();
        free.check(&mut c, "beam", l);
        assert_eq!(c.errors.len(), 1, "{:?}", c.errors);
        assert_eq!(c.errors[0].field, "beam.top");
        free.stays.push(Stay { at: a, to: [1.0, 0.0, a], stiffness: Some(k), built_in: None });
        let g = free.assemble(l).axle_flexibility().unwrap();
        assert!(g[(0, 0)] > expect, "pinned is softer than built in");
        // Pinned at the top and propped at a, the leg's tip under a tip load: the rigid
        // rotation about the pin, P·L/(k·a) · L/a, plus the beam's bending over the prop
        // (an overhanging simply-supported beam: P·(L − a)²·L/(3EI)), for a stiff
        // prop the latter alone.
        free.stays[0].stiffness = Some(1e14);
        let g = free.assemble(l).axle_flexibility().unwrap();
        let overhang = (l - a).powi(2) * l / (3.0 * ei);
        assert!((g[(0, 0)] / overhang - 1.0).abs() < 1e-4, "{} against {overhang}", g[(0, 0)]);
        // The other trunnion is free sideways, so the same drag stay leaves it a mechanism.
        free.top = Top::TrunnionForeAft;
        assert_eq!(free.assemble(l).axle_flexibility().unwrap_err(), BeamError::Mechanism);
    }

    /// A built-in stay resists the node's rotation as well as its motion along the stay: a
    /// leg made rigid, pinned at the top (`trunnion_lateral`) and held at a by a tube
    /// built in at both ends and running fore (length L_s), turns about the pin against
    /// k_θ = EA·a²/L_s + 4EI_s/L_s (the stay's stretch and its end's bending; the stay's
    /// other terms meet the strut's axial freedom, which is the oleo's), so its tip moves
    /// L²/k_θ under a unit load; a pin-jointed stay of the same EA/L_s gives the first term
    /// alone. A stay given both ways, or neither, is refused by name.
    #[test]
    fn a_built_in_stay_adds_its_bending() {
        let (l, a, ls) = (2.0, 0.8, 1.5);
        let mut leg = cantilever(l, 4, 1e9);
        for t in [&mut leg.upper, &mut leg.lower] {
            t.youngs_modulus = 1e17;
        }
        leg.top = Top::TrunnionLateral;
        let stay = tube(0.08, 0.006);
        let (ea, ei) = (stay.axial_rigidity(), stay.bending_rigidity());
        leg.stays.push(Stay { at: a, to: [ls, 0.0, a], stiffness: None, built_in: Some(stay) });
        let g = leg.assemble(l).axle_flexibility().unwrap();
        let k_theta = ea * a * a / ls + 4.0 * ei / ls;
        assert!((g[(0, 0)] * k_theta / (l * l) - 1.0).abs() < 1e-4, "{} against {}", g[(0, 0)], l * l / k_theta);
        leg.stays[0].built_in = None;
        leg.stays[0].stiffness = Some(ea / ls);
        let g = leg.assemble(l).axle_flexibility().unwrap();
        assert!((g[(0, 0)] * (ea * a * a / ls) / (l * l) - 1.0).abs() < 1e-4);
        leg.stays[0].built_in = Some(tube(0.08, 0.006));
        let mut c = Checks::default();
        leg.check(&mut c, "beam", l);
        assert_eq!(c.errors.iter().map(|e| e.field.as_str()).collect::<Vec<_>>(), ["beam.stays[0]"]);
        // The stay's mass joins the leg's: the modes with it are lower than without.
        let with = leg_modes(&leg, l, true);
        let without = leg_modes(&leg, l, false);
        assert!(with < without, "{with} against {without} Hz");
    }

    /// A built-in stay's end block is a cantilever's end, the clamp at its airframe end:
    /// inverted, a force F across the stay at the free end moves it F·L³/(3EI) and turns
    /// it by −F·L²/(2EI) about n × F̂ (the slope of a cantilever clamped ahead of the load,
    /// Roark), a moment across it turns it M·L/(EI), and along the stay the stretch is
    /// L/(EA) and the twist L/(GJ) — for a stay oblique to every axis.
    #[test]
    fn a_built_in_stays_end_is_a_cantilevers() {
        let t = tube(0.08, 0.006);
        let st = Stay { at: 0.5, to: [0.9, -0.7, 1.1], stiffness: None, built_in: Some(t.clone()) };
        let (n, len) = st.axis();
        let (ei, ea, gj) = (t.bending_rigidity(), t.axial_rigidity(), t.torsional_rigidity());
        let g = st.end_block_leg_frame().0.try_inverse().unwrap();
        let f_hat = n.cross(&nalgebra::Vector3::z()).normalize();
        let load = |f: nalgebra::Vector3<f64>, m: nalgebra::Vector3<f64>| {
            let x = g * nalgebra::Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
            (x.fixed_rows::<3>(0).into_owned(), x.fixed_rows::<3>(3).into_owned())
        };
        let (u, psi) = load(f_hat, nalgebra::Vector3::zeros());
        let close = |a: nalgebra::Vector3<f64>, b: nalgebra::Vector3<f64>| (a - b).norm() < 1e-9 * b.norm();
        assert!(close(u, f_hat * (len.powi(3) / (3.0 * ei))), "{u} against {}", f_hat * (len.powi(3) / (3.0 * ei)));
        assert!(close(psi, n.cross(&f_hat) * (-len * len / (2.0 * ei))), "{psi}");
        let (_, psi) = load(nalgebra::Vector3::zeros(), f_hat);
        assert!(close(psi, f_hat * (len / ei)));
        let (u, _) = load(n, nalgebra::Vector3::zeros());
        assert!(close(u, n * (len / ea)));
        let (_, psi) = load(nalgebra::Vector3::zeros(), n);
        assert!(close(psi, n * (len / gj)));
    }

    /// The first frequency of `leg` with its built-in stay, or with the stay's mass taken
    /// away (its density near zero).
    fn leg_modes(leg: &BeamLeg, l: f64, mass: bool) -> f64 {
        let mut leg = leg.clone();
        leg.stays[0].stiffness = None;
        if !mass {
            leg.stays[0].built_in.as_mut().unwrap().density = 1e-9;
        }
        leg.assemble(l).modes(100.0, 0.0).unwrap()[0].frequency
    }

    /// The modal reduction: with every mode kept the modal flexibility is the static one
    /// (the modes span the freedoms); with r of them it falls short by the discarded modes'
    /// part, which the residual carries, so the reduced leg's statics are exact for any r;
    /// and the first fore–aft mode alone carries most of a cantilever's tip flexibility
    /// (97 % for a uniform beam: 1/(βL)⁴·12 summed against 1/3, Blevins).
    #[test]
    fn modal_reduction_keeps_the_statics() {
        let l = 2.0;
        let leg = cantilever(l, 6, 4e6);
        let model = leg.assemble(l);
        let g = model.axle_flexibility().unwrap();
        let modes = model.modes(0.0, 0.0).unwrap();
        let all = reduce(&model, &modes, modes.len(), &g);
        assert!((all.modal - g).norm() < 1e-9 * g.norm(), "{} against {g}", all.modal);
        for r in [0, 1, 2, 5] {
            let red = reduce(&model, &modes, r, &g);
            assert!(((red.modal + red.residual) - g).norm() < 1e-15 * g.norm());
        }
        let first = modes.iter().position(|m| m.share.fore_aft > 0.99).unwrap();
        let red = reduce(&model, &modes, first + 1, &g);
        let share = red.modal[(0, 0)] / g[(0, 0)];
        let expect = 4.0 / 1.8751_f64.powi(4) * 3.0;
        assert!((share - expect).abs() < 2e-3, "{share} against {expect}");
    }

    /// The checks name each field and its rule: a wall thicker than the radius, a bearing
    /// below the axle, a stay off the leg and one along the strut, a torque link of 0.
    #[test]
    fn checks_name_the_field() {
        let mut leg = cantilever(2.0, 4, 0.0);
        leg.upper.wall_thickness = 0.15;
        leg.bearing = 2.5;
        leg.stays.push(Stay { at: 2.5, to: [1.0, 0.0, 0.0], stiffness: Some(1e6), built_in: None });
        leg.stays.push(Stay { at: 1.0, to: [0.0, 0.0, 0.0], stiffness: Some(1e6), built_in: None });
        let mut c = Checks::default();
        leg.check(&mut c, "beam", 2.0);
        let fields: Vec<&str> = c.errors.iter().map(|e| e.field.as_str()).collect();
        assert_eq!(
            fields,
            ["beam.upper.wall_thickness", "beam.bearing", "beam.torque_link_stiffness", "beam.stays[0].at", "beam.stays[1].to"]
        );
    }
}
