//! Smiley & Horne's correlations: a cross-ply aircraft tyre's properties from its basic
//! data — outside diameter d, section width w, inflation pressure p and rated pressure p_r —
//! after R. F. Smiley and W. B. Horne, *Mechanical properties of pneumatic tires with
//! special reference to modern aircraft tires*, NACA TN 4110 (1958), also NASA TR R-64
//! (1960). The equation numbers are TN 4110's.
//!
//! - Vertical force (Type VII): F = 2.4·(p + 0.08·p_r)·w·√(w·d)·(δ/w − 0.03), with the
//!   quadratic start described in the tyre module.
//! - Footprint length (eq. 5): 2a = 1.7·√(d·δ − δ²).
//! - Static lateral spring constant (eq. 33): k_y = 2·w·(p + 0.24·p_r)·(1 − 0.7·δ/w).
//! - Cornering power, the side force per radian of yaw at small yaw (eq. 82):
//!   N = 69·(p + 0.44·p_r)·w²·f(δ/d), f(r) = 1.2·r − 8.8·r² up to r = 0.0875 and
//!   0.0674 − 0.34·r beyond (the two meet there).
//!
//! The constants of eqs. 33 and 82 are the report's for Type III tyres; it gives no
//! others that this estimate applies, so for a Type VII or a radial tyre it is an estimate
//! of the class of the vertical law's, to be replaced by the manufacturer's measured data
//! for design work.
//!
//! The relaxation length, the pneumatic trail and the tread's torsional stiffness follow
//! from these by the stretched-string model that Smiley & Horne's relaxation theory rests
//! on (von Schlippe & Dietrich, 1941; Pacejka, *Tire and Vehicle Dynamics*, 2006, §5.3). A
//! string of lateral foundation stiffness c per length, relaxation length σ and contact
//! half-length a has
//!
//! - lateral stiffness k_y = 2c·(σ + a) and cornering stiffness N = 2c·(σ + a)², so
//!   σ = N/k_y − a;
//! - pneumatic trail t = a·(σ·(σ + a) + a²/3)/(σ + a)² (a/3, the brush model's, as σ → 0);
//! - torsional stiffness k_φ = 2c·a·(σ·(σ + a) + a²/3) = N·t.

use super::{TyreParams, VerticalModel};

/// Smiley & Horne (NASA TR R-64) Type VII vertical force (N) at deflection δ (m), with the
/// quadratic start below δ = 0.03·w described in the tyre module.
pub fn smiley_horne_force(p: &TyreParams, delta: f64) -> f64 {
    if delta <= 0.0 {
        return 0.0;
    }
    let w = p.section_width;
    let d = p.outside_diameter;
    let k = 2.4 * (p.inflation_pressure + 0.08 * p.rated_pressure) * w * (w * d).sqrt() / w;
    // Linear law F = k·(δ − δ₀), δ₀ = 0.03 w; a parabola k·δ²/(4δ₀) meets it at δ = 2δ₀
    // with the same value and slope.
    let d0 = 0.03 * w;
    if delta < 2.0 * d0 {
        k * delta * delta / (4.0 * d0)
    } else {
        k * (delta - d0)
    }
}

/// The lateral properties Smiley & Horne's correlations and the stretched string give a
/// tyre at one vertical load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LateralEstimate {
    /// The vertical load (N) and the deflection (m) that carries it.
    pub load: f64,
    pub deflection: f64,
    /// Half the footprint length a (m), eq. 5.
    pub half_length: f64,
    /// Static lateral spring constant k_y (N/m), eq. 33.
    pub lateral_stiffness: f64,
    /// Cornering power N (N/rad), eq. 82, and the cornering coefficient N/F_z (1/rad).
    pub cornering_power: f64,
    pub cornering_coefficient: f64,
    /// Relaxation length σ = N/k_y − a (m).
    pub relaxation_length: f64,
    /// Pneumatic trail t (m) and torsional stiffness k_φ = N·t (N·m/rad).
    pub pneumatic_trail: f64,
    pub torsional_stiffness: f64,
}

/// Eq. 82's deflection function f(δ/d).
fn cornering_shape(r: f64) -> f64 {
    if r <= 0.0875 {
        1.2 * r - 8.8 * r * r
    } else {
        0.0674 - 0.34 * r
    }
}

/// The stretched string's pneumatic trail (m) for relaxation length σ and half contact
/// length a.
pub fn string_trail(sigma: f64, a: f64) -> f64 {
    a * (sigma * (sigma + a) + a * a / 3.0) / ((sigma + a) * (sigma + a))
}

/// The elastic vertical force of the tyre's own law at deflection δ (N), a tabulated curve
/// scaled to the inflation pressure and extended along its last slope.
fn vertical_force(p: &TyreParams, delta: f64) -> f64 {
    match &p.vertical {
        VerticalModel::SmileyHorne => smiley_horne_force(p, delta),
        VerticalModel::Table { deflection, force } => {
            let n = deflection.len();
            let i = deflection.partition_point(|&x| x <= delta).clamp(1, n - 1);
            let (x0, x1, y0, y1) = (deflection[i - 1], deflection[i], force[i - 1], force[i]);
            p.pressure_scale() * (y0 + (y1 - y0) * (delta - x0) / (x1 - x0))
        }
    }
}

/// The deflection (m) at which the tyre's vertical law carries `load` (N), by bisection.
pub fn static_deflection(p: &TyreParams, load: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, p.section_height());
    while vertical_force(p, hi) < load && hi < 10.0 * p.outside_diameter {
        hi *= 2.0;
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if vertical_force(p, mid) < load {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Smiley & Horne's lateral estimate at vertical load `load` (N), or the reason it has
/// none: a tyre so deflected that eq. 33 or 82 leaves no stiffness, or whose cornering
/// power is too small for its lateral spring to leave a positive relaxation length.
pub fn lateral_estimate(p: &TyreParams, load: f64) -> Result<LateralEstimate, String> {
    let (w, d) = (p.section_width, p.outside_diameter);
    let (pi, pr) = (p.inflation_pressure, p.rated_pressure);
    let delta = static_deflection(p, load);
    let half_length = 0.85 * (d * delta - delta * delta).max(0.0).sqrt();
    let lateral_stiffness = 2.0 * w * (pi + 0.24 * pr) * (1.0 - 0.7 * delta / w);
    let cornering_power = 69.0 * (pi + 0.44 * pr) * w * w * cornering_shape(delta / d);
    if !(lateral_stiffness > 0.0 && cornering_power > 0.0) {
        return Err(format!(
            "at {load:.0} N the tyre deflects {delta:.4} m ({:.3} of its diameter), past the range of Smiley & Horne's lateral correlations (eq. 33 k_y = {lateral_stiffness:.4e} N/m, eq. 82 N = {cornering_power:.4e} N/rad)",
            delta / d
        ));
    }
    let relaxation_length = cornering_power / lateral_stiffness - half_length;
    if relaxation_length <= 0.0 {
        return Err(format!(
            "at {load:.0} N the estimate's cornering power {cornering_power:.4e} N/rad over its lateral stiffness {lateral_stiffness:.4e} N/m is shorter than the half footprint {half_length:.4} m, leaving no relaxation length; give lateral.relaxation_length"
        ));
    }
    let pneumatic_trail = string_trail(relaxation_length, half_length);
    Ok(LateralEstimate {
        load,
        deflection: delta,
        half_length,
        lateral_stiffness,
        cornering_power,
        cornering_coefficient: cornering_power / load,
        relaxation_length,
        pneumatic_trail,
        torsional_stiffness: cornering_power * pneumatic_trail,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::tyre::tests::main_tyre;
    use crate::model::tyre::{Lateral, LateralEstimateKind, TyreModel};
    use crate::model::{Checks, NumberFields};

    /// The stretched string's closed forms: the trail tends to the brush model's a/3 as the
    /// relaxation length vanishes (Pacejka 2006, §3.2: the parabolic brush patch's trail at
    /// small slip), and for σ = 0.3 m, a = 0.1 m it is 0.1·(0.12 + 0.01/3)/0.16 =
    /// 0.0770833 m by hand.
    #[test]
    fn string_trail_closed_forms() {
        assert!((string_trail(1e-12, 0.2) - 0.2 / 3.0).abs() < 1e-12);
        assert!((string_trail(0.3, 0.1) - 0.1 * (0.12 + 0.01 / 3.0) / 0.16).abs() < 1e-15);
        // Long relaxation: the trail tends to a (the string's tails balance about the centre
        // to first order, leaving the patch's lever).
        assert!((string_trail(1e6, 0.2) / 0.2 - 1.0).abs() < 1e-5);
    }

    /// Eq. 82's two branches meet at δ/d = 0.0875 (0.037625 and 0.037650: to 0.07 %, the
    /// report's constants being rounded), the check that the equation is read right.
    #[test]
    fn cornering_shape_is_continuous() {
        let (lo, hi) = (cornering_shape(0.0875 - 1e-12), cornering_shape(0.0875 + 1e-12));
        assert!((lo - hi).abs() < 1e-3 * lo, "{lo} {hi}");
    }

    /// The 46x17 main tyre at its rated load, 204.6 kN, on its manufacturer's vertical
    /// table (deflection 0.106 m at rated load): by hand from the correlations,
    /// a = 0.85·√(1.17·0.106 − 0.106²) = 0.28546 m;
    /// k_y = 2·0.432·(1.53 + 0.24·1.53)·10⁶·(1 − 0.7·0.106/0.432) = 1.35764e6 N/m;
    /// δ/d = 0.09060 > 0.0875, so N = 69·(1.53 + 0.44·1.53)·10⁶·0.432²·(0.0674 − 0.34·0.09060)
    /// = 1.03827e6 N/rad, a cornering coefficient of 5.07 /rad; σ = N/k_y − a = 0.4793 m,
    /// a trail of 0.192 m. The shipped class estimates (7 /rad, 0.55 m) are of the same
    /// size. The string's identities hold: N = k_y·(σ + a), k_φ = N·t.
    #[test]
    fn main_tyre_estimate_by_hand() {
        let p = main_tyre();
        let e = lateral_estimate(&p, 204.6e3).unwrap();
        assert!((e.deflection - 0.106).abs() < 1e-9, "{}", e.deflection);
        let a = 0.85 * (1.17f64 * 0.106 - 0.106 * 0.106).sqrt();
        let ky = 2.0 * 0.432 * 1.24 * 1.53e6 * (1.0 - 0.7 * 0.106 / 0.432);
        let n = 69.0 * 1.44 * 1.53e6 * 0.432f64.powi(2) * (0.0674 - 0.34 * 0.106 / 1.17);
        assert!((e.half_length - a).abs() < 1e-9 && (a - 0.28546).abs() < 1e-5, "{a}");
        assert!((e.lateral_stiffness / ky - 1.0).abs() < 1e-9 && (ky / 1.35764e6 - 1.0).abs() < 1e-5, "{ky}");
        assert!((e.cornering_power / n - 1.0).abs() < 1e-9 && (n / 1.03827e6 - 1.0).abs() < 1e-5, "{n}");
        assert!((e.cornering_coefficient - n / 204.6e3).abs() < 1e-9);
        assert!(
            (e.relaxation_length - (n / ky - a)).abs() < 1e-9 && (e.relaxation_length - 0.4793).abs() < 1e-4,
            "{}",
            e.relaxation_length
        );
        assert!((e.lateral_stiffness * (e.relaxation_length + e.half_length) / e.cornering_power - 1.0).abs() < 1e-12);
        assert!((e.torsional_stiffness - e.cornering_power * string_trail(e.relaxation_length, e.half_length)).abs() < 1e-6);
    }

    fn estimated() -> crate::model::tyre::TyreParams {
        let mut p = main_tyre();
        p.lateral = Some(Lateral {
            estimate: Some(LateralEstimateKind::SmileyHorne),
            estimate_load: None,
            cornering_coefficient: None,
            relaxation_length: None,
            peak_friction: None,
            pneumatic_trail: None,
            aligning_limit: 0.17,
            tread_damping: 0.0,
            contact_half_length: None,
            torsional_stiffness: Some(2e5),
            pivot_radius: None,
        });
        p
    }

    /// A tyre file asking for the estimate gets it in its built side-force law, with the
    /// fields it gives kept (here the torsional stiffness); a study that sets the
    /// inflation pressure re-estimates it (N rises with p + 0.44·p_r, k_y with
    /// p + 0.24·p_r), and one that sets an estimated field starts from the estimate.
    #[test]
    fn estimate_fills_the_law_and_follows_the_pressure() {
        let mut p = estimated();
        let mut c = Checks::default();
        p.check(&mut c);
        assert!(c.errors.is_empty(), "{:?}", c.errors);
        let e = lateral_estimate(&p, p.rated_load).unwrap();
        let law = TyreModel::build(&p).lateral.unwrap();
        assert_eq!(
            (law.cornering, law.sigma, law.trail, law.half_length),
            (e.cornering_coefficient, e.relaxation_length, e.pneumatic_trail, Some(e.half_length))
        );
        assert_eq!(law.torsion, Some(2e5));
        *p.number_mut("inflation_pressure").unwrap() = 1.2e6;
        let lower = TyreModel::build(&p).lateral.unwrap();
        assert!(lower.cornering < law.cornering, "{} {}", lower.cornering, law.cornering);
        let mut q = estimated();
        assert_eq!(*q.number_mut("lateral.relaxation_length").unwrap(), e.relaxation_length);
    }

    /// A tyre without lateral data or estimate is refused naming the field; an estimate at a
    /// load past the correlations' range is refused naming the estimate and saying why.
    #[test]
    fn missing_or_impossible_estimates_are_refused() {
        let mut p = estimated();
        p.lateral.as_mut().unwrap().estimate = None;
        let mut c = Checks::default();
        p.check(&mut c);
        assert!(c.errors.iter().any(|e| e.field == "lateral.cornering_coefficient"), "{:?}", c.errors);
        let mut p = estimated();
        p.lateral.as_mut().unwrap().estimate_load = Some(3.0e6);
        let mut c = Checks::default();
        p.check(&mut c);
        assert!(c.errors.iter().any(|e| e.field == "lateral.estimate" && e.rule.contains("past the range")), "{:?}", c.errors);
    }
}
