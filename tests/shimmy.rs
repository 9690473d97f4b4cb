//! Shimmy: the trailing-wheel stability boundary in closed form, Somieski's nose-gear
//! model, and the time response against the linearisation.
//!
//! The closed form. One yaw freedom ψ (inertia I, spring k, total viscous damping C), the
//! contact a trail e behind the swivel, the side force C_F·F_z·y/σ and the aligning torque
//! t_p times it from a leading-point deflection y with relaxation length σ and half contact
//! length a:
//!
//!   I·ψ̈ + C·ψ̇ + k·ψ + K·y = 0,   ẏ + (V/σ)·y = V·ψ + (e − a)·ψ̇,   K = (e + t_p)·C_F·F_z/σ.
//!
//! Its characteristic polynomial is p(s) = I·s³ + (I·V/σ + C)·s² + (C·V/σ + k + K·(e − a))·s
//! + (k·V/σ + K·V). With every coefficient positive, Routh–Hurwitz asks a₂·a₁ > a₃·a₀:
//!
//!   I·C·V²/σ² + I·V·K·(e − a − σ)/σ + C·(C·V/σ + k + K·(e − a)) > 0.
//!
//! Undamped (C = 0) it holds exactly when e > σ + a, at any speed; otherwise the critical
//! damping is the positive root C* of (V/σ)·C² + (I·V²/σ² + k + K·(e − a))·C +
//! I·V·K·(e − a − σ)/σ = 0. The tread-width moment κ adds κ/V to C, so the damper's
//! critical coefficient is c* = C* − κ/V.

use gearsim::scenario::linearise::{linearise_case, LinearMode};
use nalgebra::Complex;

use crate::common::{load, run};

/// The Somieski benchmark's data (the shipped rig's components): I, k, e, a, σ, t_p, C_F,
/// F_z, κ.
struct Trailing {
    i: f64,
    k: f64,
    e: f64,
    a: f64,
    sigma: f64,
    tp: f64,
    cf: f64,
    fz: f64,
    kappa: f64,
}

const SOMIESKI: Trailing = Trailing { i: 1.0, k: 1e5, e: 0.1, a: 0.1, sigma: 0.3, tp: 0.1, cf: 20.0, fz: 9000.0, kappa: 270.0 };

impl Trailing {
    fn big_k(&self) -> f64 {
        (self.e + self.tp) * self.cf * self.fz / self.sigma
    }

    /// The damper's critical coefficient c* at speed V (N·m·s/rad).
    fn critical_damping(&self, v: f64) -> f64 {
        let (i, s, k, kk, ea) = (self.i, self.sigma, self.k, self.big_k(), self.e - self.a);
        let qa = v / s;
        let qb = i * v * v / (s * s) + k + kk * ea;
        let qc = i * v * kk * (ea - s) / s;
        (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa) - self.kappa / v
    }

    /// p(s) and p′(s) of the characteristic polynomial at damper coefficient c.
    fn poly(&self, v: f64, c: f64, s: Complex<f64>) -> (Complex<f64>, Complex<f64>) {
        let big_c = c + self.kappa / v;
        let (i, sg, k, kk, ea) = (self.i, self.sigma, self.k, self.big_k(), self.e - self.a);
        let a3 = i;
        let a2 = i * v / sg + big_c;
        let a1 = big_c * v / sg + k + kk * ea;
        let a0 = k * v / sg + kk * v;
        (((s * a3 + a2) * s + a1) * s + a0, (s * (3.0 * a3) + 2.0 * a2) * s + a1)
    }

    /// The exact root of p nearest `guess` (Newton).
    fn root_near(&self, v: f64, c: f64, guess: Complex<f64>) -> Complex<f64> {
        let mut s = guess;
        for _ in 0..50 {
            let (p, dp) = self.poly(v, c, s);
            let step = p / dp;
            s -= step;
            if step.norm() < 1e-15 * s.norm() {
                break;
            }
        }
        s
    }
}

/// The overrides that put the shipped Somieski rig at speed V with damper c, tread moment
/// κ and trail e.
fn overrides(v: f64, c: f64, kappa: f64, e: f64) -> Vec<String> {
    vec![
        format!("scenario.speed={v}"),
        format!("gear.nose.steering.shimmy_damper.linear={c}"),
        format!("gear.nose.tyre.lateral.tread_damping={kappa}"),
        format!("gear.nose.steering.trail={e}"),
    ]
}

/// The shimmy mode of the linearised rig: the oscillatory mode led by the swivel's states.
fn shimmy_mode(v: f64, c: f64, kappa: f64, e: f64) -> LinearMode {
    let o = overrides(v, c, kappa, e);
    let refs: Vec<&str> = o.iter().map(|s| s.as_str()).collect();
    let cfg = load("somieski_shimmy_rig", &refs);
    let lin = linearise_case(&cfg, None, &[]).unwrap();
    lin.modes
        .into_iter()
        .filter(|m| m.imag > 0.0 && m.participation.iter().any(|p| p.0.contains("steering") && p.1 >= 0.5))
        .min_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio))
        .expect("a swivel mode")
}

/// The damper coefficient at which the linearised shimmy mode's real part crosses zero,
/// by the secant method from a bracket around `guess`.
fn critical_from_linearisation(v: f64, kappa: f64, guess: f64) -> f64 {
    let re = |c: f64| shimmy_mode(v, c, kappa, SOMIESKI.e).real;
    let (mut c0, mut c1) = (0.9 * guess, 1.1 * guess);
    let (mut f0, mut f1) = (re(c0), re(c1));
    for _ in 0..30 {
        let c2 = c1 - f1 * (c1 - c0) / (f1 - f0);
        (c0, f0) = (c1, f1);
        c1 = c2;
        f1 = re(c1);
        if (c1 - c0).abs() < 1e-10 * c1.abs() {
            break;
        }
    }
    c1
}

/// The trailing wheel without tread moment, at 10, 30, 60 and 80 m/s: the linearised
/// rig's shimmy eigenvalue is a root of the closed-form characteristic polynomial to 1e-6
/// relative, and the damper coefficient that puts it on the imaginary axis is the
/// Routh–Hurwitz critical damping to 1e-6 relative.
#[test]
fn trailing_wheel_matches_its_routh_hurwitz_boundary() {
    let tw = Trailing { kappa: 0.0, ..SOMIESKI };
    for v in [10.0, 30.0, 60.0, 80.0] {
        let m = shimmy_mode(v, 50.0, 0.0, tw.e);
        let lam = Complex::new(m.real, m.imag);
        let exact = tw.root_near(v, 50.0, lam);
        assert!((lam - exact).norm() < 1e-6 * exact.norm(), "V = {v}: linearised {lam} vs root {exact}");
        let cf = tw.critical_damping(v);
        let lin = critical_from_linearisation(v, 0.0, cf);
        assert!(((lin - cf) / cf).abs() < 1e-6, "V = {v}: critical damping {lin} vs closed form {cf}");
    }
}

/// Undamped, the trailing wheel is stable exactly when the trail exceeds σ + a = 0.4 m,
/// at any speed: 2 cm either side of it the linearised shimmy mode's damping changes sign.
#[test]
fn undamped_boundary_is_trail_beyond_relaxation_plus_half_contact() {
    let boundary = SOMIESKI.sigma + SOMIESKI.a;
    for v in [15.0, 50.0] {
        let above = shimmy_mode(v, 0.0, 0.0, boundary + 0.02);
        let below = shimmy_mode(v, 0.0, 0.0, boundary - 0.02);
        assert!(
            above.damping_ratio > 0.0 && below.damping_ratio < 0.0,
            "V = {v}: ζ {} above, {} below",
            above.damping_ratio,
            below.damping_ratio
        );
    }
}

/// Somieski's nose gear (with its tread-width moment κ = 270 N·m²/rad) from 10 to 80
/// m/s: the damper's critical coefficient from the linearisation against the closed form,
/// to 1e-6 relative where it is positive; where the tread moment alone stabilises the
/// gear (c* < 0 below about 25 m/s), the undamped gear's shimmy mode is stable. The
/// figures are printed (`cargo test shimmy -- --nocapture`).
#[test]
fn somieski_critical_damping_against_speed() {
    for v in [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0] {
        let cf = SOMIESKI.critical_damping(v);
        if cf > 0.0 {
            let lin = critical_from_linearisation(v, SOMIESKI.kappa, cf);
            eprintln!("Somieski V = {v:4} m/s: critical damping {lin:.6} N·m·s/rad (closed form {cf:.6})");
            assert!(((lin - cf) / cf).abs() < 1e-6, "V = {v}: {lin} vs {cf}");
        } else {
            let m = shimmy_mode(v, 0.0, SOMIESKI.kappa, SOMIESKI.e);
            eprintln!("Somieski V = {v:4} m/s: stable undamped (closed form c* = {cf:.3}), ζ = {:.4}", m.damping_ratio);
            assert!(m.damping_ratio > 0.0, "V = {v}: ζ {}", m.damping_ratio);
        }
    }
}

/// The nonlinear time response of the kicked rig (0.1°, Somieski's gear at 60 m/s) decays
/// with the damper 5 % above its critical coefficient and grows 5 % below, as the
/// linearisation predicts; the coefficient where the fitted damping crosses zero —
/// interpolated between the two — is the critical one within 0.1 %, and at the shipped
/// 50 N·m·s/rad the fitted damping ratio is the linearised mode's within 1e-4.
#[test]
fn kicked_time_response_agrees_with_the_linearisation() {
    let v = 60.0;
    let crit = SOMIESKI.critical_damping(v);
    let fitted = |c: f64| {
        let mut o = overrides(v, c, SOMIESKI.kappa, SOMIESKI.e);
        o.push("scenario.kick_angle=0.1".into());
        let refs: Vec<&str> = o.iter().map(|s| s.as_str()).collect();
        run(&load("somieski_shimmy_rig", &refs)).metric("nose_shimmy_damping")
    };
    let (hi, lo) = (fitted(1.05 * crit), fitted(0.95 * crit));
    assert!(hi > 0.0 && lo < 0.0, "ζ {hi} at 1.05 c*, {lo} at 0.95 c*");
    let zero = 0.95 * crit + 0.1 * crit * (-lo) / (hi - lo);
    eprintln!("time response: ζ {hi:.5} at 1.05 c*, {lo:.5} at 0.95 c*; crosses at {zero:.4} against c* = {crit:.4}");
    assert!(((zero - crit) / crit).abs() < 1e-3, "time response crosses at {zero}, critical {crit}");
    let at50 = fitted(50.0);
    let lin = shimmy_mode(v, 50.0, SOMIESKI.kappa, SOMIESKI.e).damping_ratio;
    eprintln!("at c = 50: fitted ζ {at50:.6}, linearised {lin:.6}");
    assert!((at50 - lin).abs() < 1e-4, "fitted {at50} vs linearised {lin}");
}

/// On the rig, a steered leg with a side stiffness gains its lateral bending freedom:
/// stiff (1e9 N/m on the 110 kg unsprung mass) it adds the axle's lateral mode at
/// √(k_l/m_u) = 480.0 Hz within 1e-3 and leaves Somieski's shimmy eigenvalue as on the
/// rigid leg within 1e-4; soft (1e6 N/m) the lateral bending couples with the torsion and
/// takes damping from the shimmy mode.
#[test]
fn lateral_bending_of_the_leg_couples_with_the_swivel() {
    let lin = |extra: &[&str]| {
        let mut o = vec!["scenario.speed=60"];
        o.extend_from_slice(extra);
        linearise_case(&load("somieski_shimmy_rig", &o), None, &[]).unwrap()
    };
    let shimmy = |l: &gearsim::scenario::linearise::Linearisation| {
        l.modes
            .iter()
            .filter(|m| m.imag > 0.0 && m.natural_frequency > 45.0 && m.natural_frequency < 60.0)
            .map(|m| Complex::new(m.real, m.imag))
            .next()
            .expect("the shimmy mode")
    };
    let rigid = lin(&[]);
    let stiff = lin(&["gear.nose.structure.side_stiffness=1e9", "gear.nose.structure.side_damping=0"]);
    let mu = 80.0 + 30.0;
    let f = (1e9f64 / mu).sqrt() / (2.0 * std::f64::consts::PI);
    assert!(
        stiff.modes.iter().any(|m| (m.natural_frequency / f - 1.0).abs() < 1e-3 && m.participation[0].0.ends_with("axle.v")),
        "no lateral mode at {f} Hz"
    );
    let (a, b) = (shimmy(&rigid), shimmy(&stiff));
    assert!((a - b).norm() < 1e-4 * a.norm(), "rigid {a}, stiff {b}");
    let soft = lin(&["gear.nose.structure.side_stiffness=1e6", "gear.nose.structure.side_damping=100"]);
    let c = shimmy(&soft);
    let zeta = |l: Complex<f64>| -l.re / l.norm();
    assert!(zeta(c) < zeta(a), "soft leg ζ {} against rigid {}", zeta(c), zeta(a));
}

/// Steering at a standstill: the nose-gear rig at a crawl (0.1 mm/s, one wheel, no trail)
/// steered at the servo's rate limit. The tread twists on its patch by the Dahl law
/// dφ/dθ = 1 − k_φ·φ/M_p, so its moment follows the closed form
/// M = −M_p·(1 − exp(−k_φ·θ/M_p)) of the swivel angle θ, to 1 %, towards the pivot torque
/// M_p = μ·F_z·r_p (r_p two thirds of the deflected tyre's half chord) — the torque that
/// sizes a steering actuator. Rolling at 10 m/s the same steering rate twists the tread
/// a tenth as much: the patch relaxes as it rolls.
#[test]
fn standstill_steering_torque_is_the_tread_pivot_torque() {
    let extra = "\n[[events]]\ninput = \"gear.nose.steering_command\"\nwhen = { time = 0.1 }\nset = 1.0\n";
    let run_at = |v: &str| {
        let o = [
            "gear.nose.wheel_count=1",
            "gear.nose.steering.trail=0",
            "scenario.kick_torque=0",
            "scenario.duration=2",
            v,
            "output.every=1",
            "output.channels=[\"all\"]",
        ];
        let (_d, cfg) = crate::common::load_with("nose_gear_shimmy_rig", extra, &o);
        run(&cfg)
    };
    let crawl = run_at("scenario.speed=1e-4");
    let last = |r: &crate::common::Ran, n: &str| *crate::common::column(r, n).last().unwrap();
    let (theta, fz, delta) = (
        last(&crawl, "gear.nose.steering.angle"),
        last(&crawl, "gear.nose.wheel[0].tyre.vertical_force"),
        last(&crawl, "gear.nose.wheel[0].tyre.deflection"),
    );
    let r0 = 0.762 / 2.0;
    let mp = 0.8 * fz * 2.0 / 3.0 * (delta * (2.0 * r0 - delta)).sqrt();
    let k = 1.0e4;
    let expect = -mp * (1.0 - (-k * theta / mp).exp());
    let got = last(&crawl, "gear.nose.wheel[0].tyre.twist_moment");
    assert!(theta > 0.5, "steered {theta} rad");
    assert!((got / expect - 1.0).abs() < 1e-2, "twist moment {got} against {expect} (M_p {mp})");
    let rolling = run_at("scenario.speed=10");
    let m10 = last(&rolling, "gear.nose.wheel[0].tyre.twist_moment");
    assert!(m10.abs() < 0.1 * got.abs(), "rolling {m10} against standstill {got}");
}

/// The twin wheels' spacing acts: on the shipped nose rig at 60 m/s the wheels, 0.5 m
/// apart, spin at their own speeds as the swivel yaws, and their drags' difference damps
/// it — the linearised shimmy mode is better damped than with both wheels at the axle's
/// centre (0.22 against 0.16), and the leg's tyre yaw moment in a kick carries the drags'
/// couple Σ s_i·D_i (it is zero with no spacing and no trail, aligning or tread moment).
#[test]
fn twin_wheel_spacing_damps_the_swivel() {
    let zeta = |spacing: &str| {
        let cfg = load("nose_gear_shimmy_rig", &[spacing]);
        let lin = linearise_case(&cfg, None, &[]).unwrap();
        let spec = gearsim::study::spec::ModalMetricSpec { name: "z".into(), band: [5.0, 45.0], at: None, state: Some("steering".into()) };
        spec.value(&lin.modes)
    };
    let (twin, centred) = (zeta("gear.nose.structure.wheel_spacing=0.5"), zeta("gear.nose.structure.wheel_spacing=0"));
    assert!(twin > centred + 0.03, "spaced ζ {twin}, centred {centred}");
    // Only the drags' couple left in the yaw moment.
    let o = ["gear.nose.steering.trail=0", "tyre.lateral.pneumatic_trail=0", "output.every=1", "output.channels=[\"all\"]"];
    let r = run(&load("nose_gear_shimmy_rig", &o));
    let col = |n: &str| crate::common::column(&r, n);
    let (yaw, d0, d1, tw0, tw1) = (
        col("gear.nose.yaw_moment"),
        col("gear.nose.wheel[0].tyre.drag"),
        col("gear.nose.wheel[1].tyre.drag"),
        col("gear.nose.wheel[0].tyre.twist_moment"),
        col("gear.nose.wheel[1].tyre.twist_moment"),
    );
    let mut biggest: f64 = 0.0;
    for k in 0..yaw.len() {
        let couple = 0.25 * (d1[k] - d0[k]);
        assert!((yaw[k] - couple - tw0[k] - tw1[k]).abs() < 1e-6 * (1.0 + yaw[k].abs()), "at row {k}: {} against {couple}", yaw[k]);
        biggest = biggest.max(couple.abs());
    }
    assert!(biggest > 10.0, "the kick makes a drag couple ({biggest} N·m)");
}
