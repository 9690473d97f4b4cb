//! Runway (or drop platform) surface: profile elevation and friction along the distance.
//!
//! Frame: elevation h(x) is up from the datum at distance x along the runway, measured from
//! the runway's origin (earth x = 0; scenarios start the aircraft there). Bumps,
//! sinusoids and friction patches all use this one datum. The tyre contact is a stylus at
//! the axle's x (see `tyre`); its force is normal to the local surface, so a slope h′
//! gives it a fore–aft part −F_z·h′ (see `axle`). Profile features add:
//! a (1 − cos) bump of height a over length ℓ starting at x₀ gives
//! h = a/2·(1 − cos(2π(x − x₀)/ℓ)); a sinusoid of amplitude a and wavelength ℓ over
//! [x₀, x₀ + n·ℓ] gives h = a·sin(2π(x − x₀)/ℓ). Friction patches scale the tyre friction
//! by λ over [x₀, x₀ + ℓ] (a wet or icy stretch); elsewhere λ = `friction_scale`.
//!
//! Across and along: a longitudinal `slope` s adds s·x (positive rising ahead); a `crown`
//! c (the cross slope either side of the centreline, falling outwards) subtracts
//! c·(√(y² + b²) − b), rounded over b = 0.5 m about the centreline so its slope is
//! continuous; a `measured` profile (CSV, one track per gear line) and a `random` one
//! (from a roughness PSD and a seed) are tabulated once ([`profile`]) and added. The
//! profile is read at the axle's (x, y); its slopes along and across give the stylus
//! force's fore–aft and lateral parts.
//!
//! Envelopment: the stylus (the default) reads the profile at one point. With
//! `footprint_length` ℓ_f the tyre reads the profile's mean over [x − ℓ_f/2, x + ℓ_f/2]
//! (five-point Gauss–Legendre), and its slope (h(x + ℓ_f/2) − h(x − ℓ_f/2))/ℓ_f, exact:
//! a short bump is enveloped by the footprint instead of being felt as a spike.
//!
//! Surface condition (`surface`, for the whole runway or a patch) sets each tyre's peak
//! friction μ_p against ground speed; the tyre's friction curve is scaled to it:
//! - `dry`: the tyre's own μ_p (times `friction_scale`);
//! - `wet`: 14 CFR / CS 25.109(c)(1)'s maximum tyre-to-ground wet-runway braking
//!   coefficient, a cubic in x = V/100 (V the ground speed in knots) for the tyre's
//!   inflation pressure, interpolated linearly between the rule's 50, 100, 200 and 300 psi
//!   curves and held beyond them;
//! - `wet_grooved`: 25.109(d)(1), 70 % of the dry coefficient (grooved or porous friction
//!   course);
//! - `flooded`: standing water — the wet coefficient falling as 1 − (V/V_p)² to a floor
//!   `hydroplaning_friction` at the dynamic hydroplaning speed V_p = 9·√p knots (p in psi;
//!   Horne & Dreher, NASA TN D-2056, 1963) and held there above it. The shape between wet
//!   and hydroplaning is this model's choice, not a rule's.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::{Checks, InputDecl, Subsystem};

pub mod profile;
use profile::{BuiltProfile, MeasuredProfile, RandomProfile};

/// Runway data file.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunwayParams {
    /// Friction scale λ applied to every tyre's μ(κ) outside patches (–); 1 = dry.
    #[serde(default = "one")]
    pub friction_scale: f64,
    #[serde(default)]
    pub bumps: Vec<Bump>,
    #[serde(default)]
    pub sinusoids: Vec<Sinusoid>,
    #[serde(default)]
    pub friction_patches: Vec<FrictionPatch>,
    /// The surface condition outside patches.
    #[serde(default)]
    pub surface: Surface,
    /// The peak friction coefficient left at and above the hydroplaning speed on a flooded
    /// surface (–).
    #[serde(default = "hydroplaning_friction")]
    pub hydroplaning_friction: f64,
    /// Longitudinal slope (rise over run, positive uphill ahead) and crown (cross slope,
    /// falling away from the centreline either side) (–).
    #[serde(default)]
    pub slope: f64,
    #[serde(default)]
    pub crown: f64,
    /// A measured profile from CSV, one track per gear line.
    #[serde(default)]
    pub measured: Option<MeasuredProfile>,
    /// A random profile from a roughness PSD.
    #[serde(default)]
    pub random: Option<RandomProfile>,
    /// Footprint length ℓ_f the tyres average the profile over (m); none: a stylus.
    #[serde(default)]
    pub footprint_length: Option<f64>,
    #[serde(default)]
    pub source: String,
    /// The tabulated measured and random profiles, built when the configuration is read.
    #[serde(skip)]
    pub tables: Vec<Arc<BuiltProfile>>,
}

/// Five-point Gauss–Legendre nodes and weights on [−1, 1].
const GAUSS5: [(f64, f64); 5] = [
    (-0.906_179_845_938_664, 0.236_926_885_056_189),
    (-0.538_469_310_105_683, 0.478_628_670_499_366),
    (0.0, 0.568_888_888_888_889),
    (0.538_469_310_105_683, 0.478_628_670_499_366),
    (0.906_179_845_938_664, 0.236_926_885_056_189),
];

/// Half-width over which the crown is rounded (m).
const CROWN_ROUNDING: f64 = 0.5;

fn hydroplaning_friction() -> f64 {
    0.05
}

/// A surface condition.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Surface {
    #[default]
    Dry,
    Wet,
    WetGrooved,
    Flooded,
}

/// 25.109(c)(1): (tyre pressure psi, [a₃, a₂, a₁, a₀]) of μ = a₃x³ + a₂x² + a₁x + a₀.
const WET_CURVES: [(f64, [f64; 4]); 4] = [
    (50.0, [-0.0350, 0.306, -0.851, 0.883]),
    (100.0, [-0.0437, 0.320, -0.805, 0.804]),
    (200.0, [-0.0331, 0.252, -0.658, 0.692]),
    (300.0, [-0.0401, 0.263, -0.611, 0.614]),
];

/// Metres per second in a knot.
const KNOT: f64 = 1852.0 / 3600.0;
/// Pascals in a psi.
pub const PSI: f64 = 6894.757;

/// 25.109(c)(1)'s maximum wet-runway braking coefficient at ground speed V (m/s) for a
/// tyre at inflation pressure p (Pa).
pub fn wet_runway_friction(speed: f64, pressure: f64) -> f64 {
    WetCurve::for_pressure(pressure).friction(speed)
}

/// The wet-runway curve of one tyre pressure, built once: the rule's cubics interpolated
/// linearly in pressure are a cubic with interpolated coefficients; with the tyre's
/// hydroplaning speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WetCurve {
    coefficients: [f64; 4],
    /// Dynamic hydroplaning speed (m/s).
    pub hydroplaning_speed: f64,
}

impl WetCurve {
    pub fn for_pressure(pressure: f64) -> Self {
        let psi = (pressure / PSI).clamp(50.0, 300.0);
        let k = WET_CURVES.iter().position(|(p, _)| *p >= psi).unwrap_or(3).max(1);
        let ((p0, c0), (p1, c1)) = (WET_CURVES[k - 1], WET_CURVES[k]);
        let r = (psi - p0) / (p1 - p0);
        Self { coefficients: std::array::from_fn(|i| c0[i] * (1.0 - r) + c1[i] * r), hydroplaning_speed: hydroplaning_speed(pressure) }
    }

    /// The maximum braking coefficient at ground speed V (m/s).
    #[inline]
    pub fn friction(&self, speed: f64) -> f64 {
        let x = speed.abs() * (1.0 / (KNOT * 100.0));
        let c = &self.coefficients;
        ((c[0] * x + c[1]) * x + c[2]) * x + c[3]
    }
}

/// Dynamic hydroplaning speed (m/s) of a tyre at inflation pressure p (Pa): 9·√p knots.
pub fn hydroplaning_speed(pressure: f64) -> f64 {
    9.0 * (pressure / PSI).max(0.0).sqrt() * KNOT
}

fn one() -> f64 {
    1.0
}

/// A (1 − cos) bump (negative height: a dip).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bump {
    /// Distance to its start (m).
    pub start: f64,
    /// Length (m).
    pub length: f64,
    /// Height (m).
    pub height: f64,
}

/// A sinusoidal stretch.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sinusoid {
    pub start: f64,
    /// Wavelength (m).
    pub wavelength: f64,
    /// Amplitude (m).
    pub amplitude: f64,
    /// Number of whole waves.
    pub cycles: u32,
}

/// A stretch of different friction.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionPatch {
    pub start: f64,
    pub length: f64,
    /// Friction scale λ on it.
    #[serde(default = "one")]
    pub friction_scale: f64,
    /// Its surface condition, if not the runway's.
    #[serde(default)]
    pub surface: Option<Surface>,
}

impl RunwayParams {
    pub fn check(&self, c: &mut Checks) {
        c.in_range("friction_scale", self.friction_scale, 0.0, 2.0);
        for (i, b) in self.bumps.iter().enumerate() {
            c.finite(&format!("bumps[{i}].start"), b.start);
            c.positive(&format!("bumps[{i}].length"), b.length);
            c.finite(&format!("bumps[{i}].height"), b.height);
        }
        for (i, s) in self.sinusoids.iter().enumerate() {
            c.finite(&format!("sinusoids[{i}].start"), s.start);
            c.positive(&format!("sinusoids[{i}].wavelength"), s.wavelength);
            c.finite(&format!("sinusoids[{i}].amplitude"), s.amplitude);
        }
        for (i, p) in self.friction_patches.iter().enumerate() {
            c.finite(&format!("friction_patches[{i}].start"), p.start);
            c.positive(&format!("friction_patches[{i}].length"), p.length);
            c.in_range(&format!("friction_patches[{i}].friction_scale"), p.friction_scale, 0.0, 2.0);
        }
        c.in_range("hydroplaning_friction", self.hydroplaning_friction, 0.0, 1.0);
        c.in_range("slope", self.slope, -0.2, 0.2);
        c.in_range("crown", self.crown, -0.2, 0.2);
        if let Some(r) = &self.random {
            r.check(c, "random");
        }
        if let Some(l) = self.footprint_length {
            c.in_range("footprint_length", l, 0.0, 2.0);
        }
    }

    /// Tabulates the measured profile from its CSV's text (`csv`: the file's path and text,
    /// which the configuration has read) and the random one. Errors are (field, value,
    /// rule).
    pub fn prepare(&mut self, csv: Option<(&std::path::Path, &str)>) -> Result<(), (String, String, String)> {
        self.prepare_with(csv, profile::random_built)
    }

    /// [`Self::prepare`], the random profile built by `random` (a memo's, to share it).
    pub fn prepare_with(
        &mut self,
        csv: Option<(&std::path::Path, &str)>,
        random: impl FnOnce(&RandomProfile) -> Arc<BuiltProfile>,
    ) -> Result<(), (String, String, String)> {
        self.tables.clear();
        if let Some(m) = &self.measured {
            let Some((path, text)) = csv else { return Err(("measured.file".into(), format!("\"{}\"", m.file), "cannot be read".into())) };
            self.tables.push(Arc::new(m.parse(text, path)?));
        }
        if let Some(r) = &self.random {
            self.tables.push(random(r));
        }
        Ok(())
    }

    /// Whether every stretch is dry (the tyres' own friction, scaled).
    pub fn is_dry(&self) -> bool {
        self.surface == Surface::Dry && self.friction_patches.iter().all(|p| p.surface.is_none_or(|s| s == Surface::Dry))
    }

    /// The scale on a tyre's friction curve at distance x and ground speed V (m/s), for a
    /// tyre of dry peak friction `mu_peak` with the wet curve of its inflation pressure.
    #[inline]
    pub fn friction_for(&self, x: f64, speed: f64, mu_peak: f64, wet: &WetCurve) -> f64 {
        let (scale, surface) = match self.friction_patches.iter().find(|p| x >= p.start && x < p.start + p.length) {
            Some(p) => (p.friction_scale, p.surface.unwrap_or(self.surface)),
            None => (self.friction_scale, self.surface),
        };
        scale
            * match surface {
                Surface::Dry => 1.0,
                Surface::WetGrooved => 0.7,
                Surface::Wet => wet.friction(speed) / mu_peak,
                Surface::Flooded => {
                    let r = speed.abs() / wet.hydroplaning_speed;
                    let mu = wet.friction(speed);
                    (mu * (1.0 - r * r)).max(self.hydroplaning_friction.min(mu)) / mu_peak
                }
            }
    }

    pub fn is_flat(&self) -> bool {
        self.bumps.is_empty() && self.sinusoids.is_empty() && self.slope == 0.0 && self.crown == 0.0 && self.tables.is_empty()
    }

    /// Elevation h (m) and its slopes along and across, ∂h/∂x and ∂h/∂y, at (x, y) as a
    /// tyre reads it: at the point (stylus) or averaged over its footprint.
    #[inline]
    pub fn profile(&self, x: f64, y: f64) -> (f64, f64, f64) {
        match self.footprint_length {
            Some(l) if l > 0.0 => {
                // Five-point Gauss–Legendre over [x − ℓ/2, x + ℓ/2]; the mean slope exactly.
                let (mut h, mut hy) = (0.0, 0.0);
                for (u, w) in GAUSS5 {
                    let p = self.point(x + 0.5 * l * u, y);
                    h += 0.5 * w * p.0;
                    hy += 0.5 * w * p.2;
                }
                let dx = (self.point(x + 0.5 * l, y).0 - self.point(x - 0.5 * l, y).0) / l;
                (h, dx, hy)
            }
            _ => self.point(x, y),
        }
    }

    /// Elevation and slopes at the point (x, y).
    #[inline]
    fn point(&self, x: f64, y: f64) -> (f64, f64, f64) {
        let mut h = self.slope * x;
        let mut dh = self.slope;
        let mut dy = 0.0;
        if self.crown != 0.0 {
            let r = (y * y + CROWN_ROUNDING * CROWN_ROUNDING).sqrt();
            h -= self.crown * (r - CROWN_ROUNDING);
            dy -= self.crown * y / r;
        }
        for t in &self.tables {
            let (th, tx, ty) = t.eval(x, y);
            h += th;
            dh += tx;
            dy += ty;
        }
        let tau = std::f64::consts::TAU;
        for b in &self.bumps {
            let r = x - b.start;
            if r > 0.0 && r < b.length {
                let k = tau / b.length;
                h += 0.5 * b.height * (1.0 - (k * r).cos());
                dh += 0.5 * b.height * k * (k * r).sin();
            }
        }
        for s in &self.sinusoids {
            let r = x - s.start;
            if r > 0.0 && r < s.wavelength * s.cycles as f64 {
                let k = tau / s.wavelength;
                h += s.amplitude * (k * r).sin();
                dh += s.amplitude * k * (k * r).cos();
            }
        }
        (h, dh, dy)
    }

    /// Friction scale λ at distance x.
    #[inline]
    pub fn friction(&self, x: f64) -> f64 {
        for p in &self.friction_patches {
            if x >= p.start && x < p.start + p.length {
                return p.friction_scale;
            }
        }
        self.friction_scale
    }
}

impl super::NumberFields for RunwayParams {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        match path {
            "friction_scale" => Some(&mut self.friction_scale),
            _ => None,
        }
    }
}

impl Subsystem for RunwayParams {
    type Eval = ();
    /// Friction scale multiplying the runway's own λ everywhere (a wet-runway event).
    const INPUTS: &'static [InputDecl] = &[InputDecl { name: "friction_scale", unit: "-", default: 1.0 }];
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A (1 − cos) bump peaks at its middle with its height and has zero slope there; the
    /// slope is the derivative of the elevation; patches set the friction.
    #[test]
    fn bump_and_patch() {
        let r = RunwayParams {
            bumps: vec![Bump { start: 10.0, length: 4.0, height: 0.05 }],
            friction_patches: vec![FrictionPatch { start: 300.0, length: 100.0, friction_scale: 0.4, surface: None }],
            ..Default::default()
        };
        let r = RunwayParams { friction_scale: 1.0, ..r };
        let (h, dh, _) = r.profile(12.0, 0.0);
        assert!((h - 0.05).abs() < 1e-15 && dh.abs() < 1e-12);
        let e = 1e-6;
        let num = (r.profile(11.0 + e, 0.0).0 - r.profile(11.0 - e, 0.0).0) / (2.0 * e);
        assert!((num - r.profile(11.0, 0.0).1).abs() < 1e-8);
        assert_eq!(r.friction(350.0), 0.4);
        assert_eq!(r.friction(200.0), 1.0);
    }

    /// Slope and crown: h = s·x − c·(√(y² + b²) − b), the cross slope −c·y/√(y² + b²) (−c
    /// far out on the right, +c on the left, 0 on the centreline). The footprint average of a
    /// 1-cosine bump of length ℓ over a footprint ℓ_f = ℓ is the bump convolved with the
    /// window: at the bump's middle, with ℓ_f = ℓ, the mean of a/2·(1 − cos) over one whole
    /// wave, a/2, against the stylus's a — and its slope the exact difference quotient.
    #[test]
    fn slope_crown_and_footprint() {
        let r = RunwayParams { friction_scale: 1.0, slope: 0.01, crown: 0.015, ..Default::default() };
        let (h, dx, dy) = r.profile(100.0, 20.0);
        let b = CROWN_ROUNDING;
        assert!((h - (1.0 - 0.015 * ((400.0f64 + b * b).sqrt() - b))).abs() < 1e-12 && dx == 0.01);
        assert!((dy + 0.015 * 20.0 / (400.0f64 + b * b).sqrt()).abs() < 1e-15);
        assert_eq!(r.profile(0.0, 0.0), (0.0, 0.01, 0.0));
        assert!(r.profile(0.0, -20.0).2 > 0.0);
        let bump = |f: Option<f64>| RunwayParams {
            friction_scale: 1.0,
            bumps: vec![Bump { start: 10.0, length: 0.4, height: 0.02 }],
            footprint_length: f,
            ..Default::default()
        };
        assert!((bump(None).profile(10.2, 0.0).0 - 0.02).abs() < 1e-15);
        // Gauss's five points integrate 1 − cos(2π u) over a whole wave to 1e-4.
        let env = bump(Some(0.4)).profile(10.2, 0.0).0;
        assert!((env / 0.01 - 1.0).abs() < 1e-3, "{env}");
        let s = bump(Some(0.3)).profile(10.05, 0.0).1;
        assert!((s - (bump(None).profile(10.2, 0.0).0 - 0.0) / 0.3).abs() < 1e-12, "{s}");
    }

    /// 25.109(c)(1) at the rule's tabulated pressures: at 200 psi 0.692 at rest, 0.253 at
    /// 100 kt and 0.190 at 130 kt (the cubic's values); at 150 psi the mean of the 100 and
    /// 200 psi curves; above 300 psi the 300 psi curve.
    #[test]
    fn wet_runway_curves() {
        let kt = KNOT;
        let p200 = 200.0 * PSI;
        assert!((wet_runway_friction(0.0, p200) - 0.692).abs() < 1e-12);
        assert!((wet_runway_friction(100.0 * kt, p200) - 0.2529).abs() < 1e-12);
        assert!((wet_runway_friction(130.0 * kt, p200) - 0.189_76).abs() < 1e-5);
        let mid = 0.5 * (wet_runway_friction(80.0 * kt, 100.0 * PSI) + wet_runway_friction(80.0 * kt, p200));
        assert!((wet_runway_friction(80.0 * kt, 150.0 * PSI) - mid).abs() < 1e-12);
        assert_eq!(wet_runway_friction(80.0 * kt, 400.0 * PSI), wet_runway_friction(80.0 * kt, 300.0 * PSI));
        // Hydroplaning at 200 psi: 9·√200 = 127.3 kt.
        assert!((hydroplaning_speed(p200) / kt - 127.279).abs() < 1e-3);
    }

    /// Surfaces scale the tyre's curve to their peak: wet to the rule's coefficient, grooved
    /// to 70 %, flooded to the floor above the hydroplaning speed and to the wet value at
    /// rest; patches override the runway's surface.
    #[test]
    fn surfaces_scale_the_tyre_peak() {
        let p = 222.0 * PSI;
        let r = RunwayParams {
            surface: Surface::Wet,
            hydroplaning_friction: 0.05,
            friction_scale: 1.0,
            friction_patches: vec![FrictionPatch { start: 300.0, length: 100.0, friction_scale: 1.0, surface: Some(Surface::Flooded) }],
            ..Default::default()
        };
        let w = WetCurve::for_pressure(p);
        assert!((r.friction_for(0.0, 50.0, 0.8, &w) * 0.8 - wet_runway_friction(50.0, p)).abs() < 1e-12);
        let vp = hydroplaning_speed(p);
        assert!((r.friction_for(350.0, vp * 1.1, 0.8, &w) * 0.8 - 0.05).abs() < 1e-12);
        assert!((r.friction_for(350.0, 0.0, 0.8, &w) * 0.8 - wet_runway_friction(0.0, p)).abs() < 1e-12);
        let g = RunwayParams { surface: Surface::WetGrooved, friction_scale: 1.0, ..Default::default() };
        assert_eq!(g.friction_for(10.0, 50.0, 0.8, &w), 0.7);
        assert!(!r.is_dry() && RunwayParams { friction_scale: 1.0, ..Default::default() }.is_dry());
    }
}
