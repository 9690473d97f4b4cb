//! Leg structure: geometry of the strut in 3-D and the fore–aft compliance of the axle.
//!
//! Frame: the leg frame is the body frame (x forward, y right, z down) rotated by the cant
//! φ about x and then the rake θ about y. Its strut axis
//! e_s = (cos φ·sin θ, sin φ, cos φ·cos θ) points from the attachment on the airframe
//! down the strut towards the axle; its fore axis e_p = (cos θ, 0, −sin θ) points forward
//! for θ = 0; its side axis e_l = e_s × e_p completes the right-handed triad. Rake θ > 0
//! puts the axle forward of the attachment, cant φ > 0 puts it to the right (+y); a
//! right-hand leg mirrored from a left one has its cant negated. The axle sits at
//! r = (L − s)·e_s + δ·e_p from the attachment, with L the attachment-to-axle length at
//! full extension, s the stroke and δ the fore–aft (bending) deflection, positive forward.
//!
//! The fore–aft compliance stands for the first fore–aft bending mode: a spring k and
//! damper c on δ, so the spin-up drag winds the leg back and the spring-back follows. Under
//! an airframe with lateral freedom the axle also deflects sideways, δ_l along e_l, on a
//! side spring and damper (by default the fore–aft ones); on a rig (a single-leg mass,
//! guided sideways) so does a steered leg whose structure gives `side_stiffness`: the
//! swivel's torsion then couples with the leg's lateral bending, the classic pair of
//! shimmy freedoms. The unsprung mass — axle, piston, brakes, wheels — moves with the
//! axle.
//!
//! The springs are given as stiffnesses (`fore_aft_stiffness`, `side_stiffness`), or
//! found from the leg's geometry: a `[beam]` table ([`super::beam`]) builds the leg as beam
//! finite elements — the fixed and sliding tubes, the torque link, the stays — and the
//! axle's springs take its static stiffness there, fore–aft, side and their coupling (a
//! stay oblique in plan couples them). The beam's modes are reported by `gearsim check`;
//! in the time model the leg's own mass is not yet carried (its first modes with the
//! unsprung mass are what the springs stand for).

use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use super::beam::BeamLeg;
use super::{ChannelDecl, Checks, EnergyDecl, EnergyKind, Subsystem};

/// Leg structure data file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LegParams {
    /// Attachment-to-axle length along the strut at full extension L (m).
    pub length: f64,
    /// Rake θ of the strut from the vertical (rad), positive with the axle forward.
    #[serde(default)]
    pub rake: f64,
    /// Cant φ of the strut from the vertical in the y–z plane (rad), positive with the
    /// axle to the right (+y). A leg given by `mirror_of` has the cant negated.
    #[serde(default)]
    pub cant: f64,
    /// Unsprung mass below the oleo excluding wheels and tyres (kg): piston, axle, brakes.
    pub unsprung_mass: f64,
    /// Fore–aft stiffness of the axle relative to the airframe k (N/m); not given with a
    /// `[beam]`, which finds it.
    #[serde(default)]
    pub fore_aft_stiffness: f64,
    /// Fore–aft damping c (N·s/m); a few percent of critical is typical of a steel leg.
    /// Not given with a `[beam]` that gives its `damping_ratio` (NaN here until then).
    #[serde(default = "not_given")]
    pub fore_aft_damping: f64,
    /// Side stiffness of the axle (N/m), used when the airframe has lateral freedom;
    /// the fore–aft stiffness when not given.
    #[serde(default)]
    pub side_stiffness: Option<f64>,
    /// Side damping (N·s/m); the fore–aft damping when not given.
    #[serde(default)]
    pub side_damping: Option<f64>,
    /// Distance between the centres of adjacent wheels on the axle (m). The wheels sit
    /// symmetrically about the strut; when the wheel group yaws, each rolls at its own
    /// speed, and their drags' differences turn it (twin-wheel yaw damping, a pivoting
    /// gear's scrub couple). 0: every wheel at the axle's centre.
    #[serde(default)]
    pub wheel_spacing: f64,
    /// The leg as beam finite elements, in place of the two stiffnesses.
    #[serde(default)]
    pub beam: Option<BeamLeg>,
    /// The fore–aft/side coupling of the axle's stiffness (N/m), from a beam (0 otherwise).
    #[serde(skip)]
    pub fore_side_stiffness: f64,
    #[serde(default)]
    pub source: String,
}

fn not_given() -> f64 {
    f64::NAN
}

/// The leg's axes in body axes.
#[derive(Debug, Clone, Copy)]
pub struct LegFrame {
    /// Leg-to-body rotation; its columns are e_p, e_l, e_s.
    pub rotation: Rotation3<f64>,
    /// Strut axis e_s, from the attachment towards the axle.
    pub strut: Vector3<f64>,
    /// Fore axis e_p, the direction of positive bending deflection.
    pub fore: Vector3<f64>,
    /// Side axis e_l = e_s × e_p.
    pub side: Vector3<f64>,
}

impl LegFrame {
    /// The frame of a strut raked by θ and canted by φ (rad).
    pub fn new(rake: f64, cant: f64) -> Self {
        let (st, ct) = rake.sin_cos();
        let (sp, cp) = cant.sin_cos();
        let strut = Vector3::new(cp * st, sp, cp * ct);
        let fore = Vector3::new(ct, 0.0, -st);
        let side = strut.cross(&fore);
        let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[fore, side, strut]));
        Self { rotation, strut, fore, side }
    }
}

/// What one evaluation of the structure found.
#[derive(Debug, Clone, Copy, Default)]
pub struct StructureEval {
    /// Fore–aft deflection δ (m), positive forward.
    pub deflection: f64,
    /// Deflection rate (m/s).
    pub deflection_rate: f64,
    /// Bending force k·δ + c·δ̇ (N), positive when the axle is deflected forward.
    pub bending: f64,
    /// Damping part c·δ̇ (N), for the energy ledger.
    pub damping: f64,
    /// Side deflection δ_l along e_l (m) and its rate (m/s).
    pub side_deflection: f64,
    pub side_rate: f64,
    /// Side force k_l·δ_l + c_l·δ̇_l (N) and its damping part.
    pub side_force: f64,
    pub side_damping: f64,
}

impl Subsystem for LegParams {
    type Eval = StructureEval;
    const CHANNELS: &'static [ChannelDecl<StructureEval>] = &[
        ChannelDecl { name: "axle.fore_aft_deflection", unit: "m", get: |e| e.deflection },
        ChannelDecl { name: "axle.bending_force", unit: "N", get: |e| e.bending },
        ChannelDecl { name: "axle.side_deflection", unit: "m", get: |e| e.side_deflection },
        ChannelDecl { name: "axle.side_force", unit: "N", get: |e| e.side_force },
    ];
    const ENERGY: &'static [EnergyDecl] =
        &[EnergyDecl { name: "leg_damping", what: "dissipated by leg fore-aft and side damping", kind: EnergyKind::Dissipated }];
    #[inline]
    fn power(e: &StructureEval, out: &mut [f64]) {
        out[0] = e.damping * e.deflection_rate + e.side_damping * e.side_rate;
    }
}

impl LegParams {
    pub fn check(&self, c: &mut Checks) {
        c.positive("length", self.length);
        c.in_range("rake", self.rake, -0.6, 0.6);
        c.in_range("cant", self.cant, -0.6, 0.6);
        c.positive("unsprung_mass", self.unsprung_mass);
        match &self.beam {
            None => c.rule(
                self.fore_aft_stiffness > 0.0 && self.fore_aft_stiffness.is_finite(),
                "fore_aft_stiffness",
                self.fore_aft_stiffness,
                "must be a finite number greater than 0 (or give the leg's geometry as [beam])",
            ),
            Some(b) => {
                c.rule(
                    self.fore_aft_stiffness == 0.0,
                    "fore_aft_stiffness",
                    self.fore_aft_stiffness,
                    "a [beam] leg finds its stiffness: give one or the other",
                );
                c.rule(
                    self.side_stiffness.is_none(),
                    "side_stiffness",
                    self.side_stiffness.unwrap_or(0.0),
                    "a [beam] leg finds its stiffness: give one or the other",
                );
                let before = c.errors.len();
                b.check(c, "beam", self.length);
                if c.errors.len() == before {
                    if let Err(e) = b.assemble(self.length).axle_stiffness() {
                        c.rule(false, "beam", "the stays and top given", &e.to_string());
                    }
                }
            }
        }
        if let Some(k) = self.side_stiffness {
            c.positive("side_stiffness", k);
        }
        match self.beam.as_ref().and_then(|b| b.damping_ratio) {
            Some(_) => {
                let given = !self.fore_aft_damping.is_nan() || self.side_damping.is_some();
                let value = if self.fore_aft_damping.is_nan() { self.side_damping.unwrap_or(0.0) } else { self.fore_aft_damping };
                c.rule(!given, "fore_aft_damping", value, "beam.damping_ratio gives the leg's damping: give one or the other");
            }
            None => {
                c.rule(
                    self.fore_aft_damping >= 0.0 && self.fore_aft_damping.is_finite(),
                    "fore_aft_damping",
                    self.fore_aft_damping,
                    "must be a finite number ≥ 0 (N·s/m; or, on a [beam] leg, give beam.damping_ratio)",
                );
                if let Some(d) = self.side_damping {
                    c.non_negative("side_damping", d);
                }
            }
        }
        c.in_range("wheel_spacing", self.wheel_spacing, 0.0, 3.0);
    }

    /// The lateral offset of wheel `i` of `n` from the axle's centre (m, positive right).
    pub fn wheel_offset(&self, i: usize, n: usize) -> f64 {
        (i as f64 - 0.5 * (n as f64 - 1.0)) * self.wheel_spacing
    }

    /// Whether the axle has a side spring: given, or from a beam.
    pub fn has_side_stiffness(&self) -> bool {
        self.side_stiffness.is_some() || self.beam.is_some()
    }

    /// The parameters the time model takes: a beam leg's axle stiffness found from its
    /// elements (fore–aft, side and their coupling), and its damping from its damping
    /// ratio on the axle's mass `axle_mass` (kg: the unsprung mass and the wheels), the
    /// rest as given. Checked parameters only.
    pub fn resolved(&self, axle_mass: f64) -> LegParams {
        let mut p = self.clone();
        if let Some(b) = &self.beam {
            let k = b.assemble(self.length).axle_stiffness().expect("a checked beam leg is not a mechanism");
            p.fore_aft_stiffness = k[(0, 0)];
            p.side_stiffness = Some(k[(1, 1)]);
            p.fore_side_stiffness = 0.5 * (k[(0, 1)] + k[(1, 0)]);
            if let Some(z) = b.damping_ratio {
                p.fore_aft_damping = 2.0 * z * (k[(0, 0)] * axle_mass).sqrt();
                p.side_damping = Some(2.0 * z * (k[(1, 1)] * axle_mass).sqrt());
            }
        }
        p
    }

    pub fn frame(&self) -> LegFrame {
        LegFrame::new(self.rake, self.cant)
    }

    /// Natural frequency (Hz) of the fore–aft mode on a given unsprung mass (kg).
    pub fn fore_aft_frequency(&self, mass: f64) -> f64 {
        (self.fore_aft_stiffness / mass).sqrt() / (2.0 * std::f64::consts::PI)
    }

    /// The bending force and its parts at deflection δ and rate δ̇ (no side deflection:
    /// the leg under a planar airframe).
    #[inline]
    pub fn bending(&self, deflection: f64, deflection_rate: f64) -> StructureEval {
        let damping = self.fore_aft_damping * deflection_rate;
        StructureEval {
            deflection,
            deflection_rate,
            bending: self.fore_aft_stiffness * deflection + damping,
            damping,
            ..Default::default()
        }
    }

    /// As [`Self::bending`], with the side force at side deflection δ_l and rate δ̇_l.
    #[inline]
    pub fn bending_3d(&self, deflection: f64, deflection_rate: f64, side: f64, side_rate: f64) -> StructureEval {
        let mut e = self.bending(deflection, deflection_rate);
        let side_damping = self.side_damping.unwrap_or(self.fore_aft_damping) * side_rate;
        e.side_deflection = side;
        e.side_rate = side_rate;
        e.bending += self.fore_side_stiffness * side;
        e.side_force = self.side_stiffness.unwrap_or(self.fore_aft_stiffness) * side + self.fore_side_stiffness * deflection + side_damping;
        e.side_damping = side_damping;
        e
    }

    /// Elastic energy stored in the bending springs at deflections δ and δ_l (J).
    pub fn stored_energy(&self, deflection: f64, side: f64) -> f64 {
        0.5 * self.fore_aft_stiffness * deflection * deflection
            + self.fore_side_stiffness * deflection * side
            + 0.5 * self.side_stiffness.unwrap_or(self.fore_aft_stiffness) * side * side
    }
}

impl super::NumberFields for LegParams {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "length" => &mut self.length,
            "rake" => &mut self.rake,
            "cant" => &mut self.cant,
            "unsprung_mass" => &mut self.unsprung_mass,
            "fore_aft_stiffness" => &mut self.fore_aft_stiffness,
            "fore_aft_damping" => &mut self.fore_aft_damping,
            "wheel_spacing" => &mut self.wheel_spacing,
            _ => return None,
        })
    }
}

/// Leg coordinates of an axle at `r` with velocity `v` relative to the attachment, for a
/// leg of length L whose strut and fore axes are `strut` and `fore` (in the axes of r and
/// v): (stroke, stroke rate, deflection, deflection rate).
#[inline]
pub fn leg_coordinates(length: f64, strut: &Vector3<f64>, fore: &Vector3<f64>, r: &Vector3<f64>, v: &Vector3<f64>) -> (f64, f64, f64, f64) {
    (length - r.dot(strut), -v.dot(strut), r.dot(fore), v.dot(fore))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Placing the axle at (L − s)·e_s + δ·e_p and projecting back returns s and δ, for a
    /// raked and canted leg too; the frame is orthonormal and right-handed, and mirroring
    /// the cant mirrors the strut axis in y.
    #[test]
    fn coordinates_round_trip() {
        let p = LegParams {
            length: 2.0,
            rake: 0.1,
            cant: 0.05,
            unsprung_mass: 300.0,
            fore_aft_stiffness: 1e7,
            fore_aft_damping: 1e4,
            side_stiffness: None,
            side_damping: None,
            wheel_spacing: 0.9,
            beam: None,
            fore_side_stiffness: 0.0,
            source: String::new(),
        };
        let f = p.frame();
        let (s, d) = (0.3, 0.01);
        let r = f.strut * (2.0 - s) + f.fore * d;
        let (s2, _, d2, _) = leg_coordinates(2.0, &f.strut, &f.fore, &r, &Vector3::zeros());
        assert!((s2 - s).abs() < 1e-14 && (d2 - d).abs() < 1e-14);
        assert!(f.strut.dot(&f.fore).abs() < 1e-15 && (f.side.norm() - 1.0).abs() < 1e-15);
        assert!((f.rotation.matrix().determinant() - 1.0).abs() < 1e-14);
        assert!((f.rotation * Vector3::z() - f.strut).norm() < 1e-15);
        let m = LegFrame::new(0.1, -0.05);
        assert!((m.strut.y + f.strut.y).abs() < 1e-15 && (m.strut.x - f.strut.x).abs() < 1e-15);
        assert!((p.fore_aft_frequency(300.0) - (1e7f64 / 300.0).sqrt() / (2.0 * std::f64::consts::PI)).abs() < 1e-12);
        assert_eq!([p.wheel_offset(0, 2), p.wheel_offset(1, 2), p.wheel_offset(0, 1)], [-0.45, 0.45, 0.0]);
    }
}

#[cfg(test)]
mod check_tests {
    /// A lumped leg's damping is checked when given and asked for when not, the rule
    /// naming the beam's damping ratio as the other way (`config_errors` holds the beam
    /// leg given both).
    #[test]
    fn a_legs_damping_is_given_once() {
        let leg = |extra: &str| -> super::LegParams {
            toml::from_str(&format!("length = 2.0\nunsprung_mass = 250.0\nfore_aft_stiffness = 4e6\n{extra}")).unwrap()
        };
        let fields = |p: &super::LegParams| {
            let mut c = crate::model::Checks::default();
            p.check(&mut c);
            c.errors.into_iter().map(|e| (e.field, e.rule)).collect::<Vec<_>>()
        };
        assert!(fields(&leg("fore_aft_damping = 2000.0")).is_empty());
        for extra in ["", "fore_aft_damping = -1.0"] {
            let e = fields(&leg(extra));
            assert_eq!(e.len(), 1, "{e:?}");
            assert_eq!(e[0].0, "fore_aft_damping");
            assert!(e[0].1.contains("damping_ratio"), "{}", e[0].1);
        }
    }
}
