//! The whole aircraft (3-DOF longitudinal airframe on several legs): conservation laws, the
//! static reaction split, symmetry, reduction to the single-leg drop, the energy ledger and
//! the approach trim.

use gearsim::config::Config;
use gearsim::integrate::OdeSystem;
use gearsim::model::aircraft::state as ac;
use gearsim::model::longitudinal::state as lon;
use gearsim::model::G;
use gearsim::scenario::driver::Quiet;
use gearsim::scenario::{run::assemble, simulate, RunStatus, Scenario, ScenarioSpec, Solver};
use gearsim::system::{Model, Sim};

use crate::common::{column, load, load_on_runway, root, run};

const EXAMPLE: &str = "single_aisle_touchdown_3p05";

/// The example aircraft's mass, inertia and CG with no aerodynamics and no engines, lift
/// prescribed: a bare rigid body on the example's three legs.
const BARE: &str = "kind = \"longitudinal\"\nmass = 62757.0\npitch_inertia = 3.781e6\ncg = [-16.680, 0.0, 0.907]\nlift = \"prescribed\"\n";

/// A shipped configuration with its aircraft file replaced by `aircraft` (TOML text) and its
/// `[scenario]` and everything after it by `scenario`, written into a temporary folder.
fn variant(name: &str, aircraft: &str, scenario: &str) -> (tempfile::TempDir, Config) {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("aircraft.toml");
    std::fs::write(&a, aircraft).unwrap();
    let src = std::fs::read_to_string(root().join(format!("studies/configs/{name}.toml"))).unwrap();
    let head = &src[..src.find("[scenario]").unwrap()];
    let line = head.lines().find(|l| l.starts_with("aircraft = ")).unwrap();
    let text = head
        .replace(line, &format!("aircraft = \"{}\"", a.display()))
        .replace("../components", &root().join("studies/components").display().to_string())
        + scenario;
    let p = dir.path().join("case.toml");
    std::fs::write(&p, text).unwrap();
    let cfg = gearsim::config::load(&p, &[]).unwrap_or_else(|e| panic!("{e}"));
    (dir, cfg)
}

/// The example configuration on the bare aircraft, with the scenario replaced.
fn bare(scenario: &str) -> (tempfile::TempDir, Config) {
    variant(EXAMPLE, BARE, scenario)
}

/// Linear momentum (x, z) and the angular momentum about the system's centre of mass of
/// the airframe, the unsprung masses and the wheels' spin.
fn momenta(m: &Model, x: &[f64]) -> (f64, f64, f64) {
    let a = &x[m.airframe_offset..];
    let mut bodies = vec![(m.airframe.mass(), a[ac::X], a[ac::Z], a[ac::U], a[ac::W])];
    for leg in &m.legs {
        let (r, v) = leg.axle.motion(&x[leg.axle_offset..]);
        bodies.push((leg.axle.mass, r.x, r.z, v.x, v.z));
    }
    let mt: f64 = bodies.iter().map(|b| b.0).sum();
    let (px, pz) = bodies.iter().fold((0.0, 0.0), |(px, pz), b| (px + b.0 * b.3, pz + b.0 * b.4));
    let (cx, cz) = bodies.iter().fold((0.0, 0.0), |(cx, cz), b| (cx + b.0 * b.1 / mt, cz + b.0 * b.2 / mt));
    let (vx, vz) = (px / mt, pz / mt);
    // (r × m v)_y = m (r_z v_x − r_x v_z), relative to the centre of mass.
    let mut h = m.airframe.pitch_inertia() * a[lon::Q];
    for b in &bodies {
        h += b.0 * ((b.2 - cz) * (b.3 - vx) - (b.1 - cx) * (b.4 - vz));
    }
    for leg in &m.legs {
        for w in &leg.wheels {
            // ω is positive rolling forward, a rotation about −y.
            h -= w.wheel.inertia * x[w.omega];
        }
    }
    (px, pz, h)
}

/// Free flight with no aerodynamics, no thrust and no ground contact, the aircraft pitching
/// and its gear oscillating on the struts: linear momentum changes only by the weight
/// (P(t) − M·g·t constant; Runge–Kutta keeps linear invariants to rounding) and the angular
/// momentum about the system's centre of mass is constant (uniform gravity has no moment
/// about it), both to 1e-10 relative, at a tight tolerance.
#[test]
fn free_flight_conserves_momentum() {
    let (_d, mut cfg) = bare("[scenario]\nkind = \"touchdown\"\nsink_rate = 0.0\nforward_speed = 70.0\npitch = 3.0\ninitial_clearance = 5.0\nlift_factor = 0.0\nduration = 0.9\n");
    cfg.solver = Solver::Dopri5 { rtol: 1e-12, atol: 1e-12, max_step: 1e-2, max_steps: 10_000_000, rows_per_step: 1 };
    let model = assemble(&cfg).unwrap();
    let mut sim = Sim::new(model.clone());
    let ScenarioSpec::Touchdown(s) = &cfg.scenario else { unreachable!() };
    let (mut x0, _) = s.initial_state(&mut sim).unwrap();
    // Pitching, and each axle knocked off its stop so the struts work.
    x0[model.airframe_offset + lon::Q] = 0.2;
    for (k, leg) in model.legs.iter().enumerate() {
        x0[leg.axle_offset + leg.axle.z_index() + 2] -= 0.5 + 0.2 * k as f64;
    }
    let (px0, pz0, h0) = momenta(&model, &x0);
    let mut rec = gearsim::record::Discard;
    let out = simulate(&mut sim, &x0, 0.0, s.duration(), &cfg.solver, model.channels(), &mut rec, &mut Quiet);
    assert_eq!(out.status, RunStatus::Completed);
    let (px, pz, h) = momenta(&model, &out.final_state);
    let mt = model.drop_weight() / G;
    let p_scale = (px0 * px0 + pz0 * pz0).sqrt();
    assert!((px - px0).abs() < 1e-10 * p_scale, "x momentum {px0} → {px}");
    assert!((pz - mt * G * out.final_time - pz0).abs() < 1e-10 * p_scale, "z momentum {pz0} → {pz} after the weight's impulse");
    assert!((h - h0).abs() < 1e-10 * h0.abs(), "angular momentum {h0} → {h} ({:.2e} relative)", (h - h0).abs() / h0.abs());
    // The struts worked: their orifices dissipated energy.
    let orifice = model.ledger_offset + model.ledger.index("orifice").unwrap();
    assert!(out.final_state[orifice] > 100.0, "orifice work {} J", out.final_state[orifice]);
}

/// At rest on the ground with no lift, the nose and main reactions are the statically
/// determinate split by lever arms about the whole system's centre of mass — measured at
/// the contact points where the aircraft settled — within 0.1 %, and together carry the
/// whole weight.
#[test]
fn static_reactions_split_by_lever_arms() {
    let (_d, cfg) = bare("[scenario]\nkind = \"touchdown\"\nsink_rate = 0.0\nforward_speed = 0.0\npitch = 0.0\ninitial_clearance = 0.0\nlift_factor = 0.0\nduration = 15.0\n");
    let r = run(&cfg);
    let x = &r.outcome.final_state;
    let m = &r.model;
    let h = &r.history;
    let last = |c: &str| *h.column(c).unwrap_or_else(|| panic!("{c}")).last().unwrap();
    let (n, l, rr) = (last("gear.nose.vertical_load"), last("gear.left_main.vertical_load"), last("gear.right_main.vertical_load"));
    let w = m.drop_weight();
    assert!(((n + l + rr) / w - 1.0).abs() < 1e-3, "reactions {n} + {l} + {rr} against the weight {w}");
    // The centre of mass of the airframe and the unsprung masses, and the contact points
    // (under the axles on a flat runway).
    let mut mx = m.airframe.mass() * x[m.airframe_offset + ac::X];
    let mut mt = m.airframe.mass();
    let mut xs = Vec::new();
    for leg in &m.legs {
        let (r, _) = leg.axle.motion(&x[leg.axle_offset..]);
        mx += leg.axle.mass * r.x;
        mt += leg.axle.mass;
        xs.push((leg.name.clone(), r.x));
    }
    let xc = mx / mt;
    let x_of = |n: &str| xs.iter().find(|p| p.0 == n).unwrap().1;
    let (xn, xm) = (x_of("nose"), x_of("left_main"));
    assert_eq!(xm, x_of("right_main"));
    let expect_nose = w * (xc - xm) / (xn - xm);
    assert!((n / expect_nose - 1.0).abs() < 1e-3, "nose reaction {n:.1} N against the lever-arm split {expect_nose:.1} N");
    assert!((n / w - 0.065).abs() < 0.01, "the example's nose carries about 6.5 % of the weight: {:.4}", n / w);
}

/// A symmetric landing (mirrored legs, no lateral input) gives bit-identical left and right
/// main-gear loads, in every metric and every recorded sample.
#[test]
fn symmetric_landing_is_bit_identical() {
    let r = run(&load(EXAMPLE, &[]));
    for mtr in &r.metrics {
        if let Some(rest) = mtr.name.strip_prefix("left_main_") {
            let right = r.metric(&format!("right_main_{rest}"));
            assert_eq!(mtr.value.to_bits(), right.to_bits(), "{}: {} vs {right}", mtr.name, mtr.value);
        }
    }
    for q in ["vertical_load", "drag_load", "oleo.stroke"] {
        let (a, b) =
            (r.history.column(&format!("gear.left_main.{q}")).unwrap(), r.history.column(&format!("gear.right_main.{q}")).unwrap());
        assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()), "{q} differs between the mains");
    }
    assert!(r.metric("left_main_peak_vertical_load") > 0.0 && r.metric("nose_peak_vertical_load") > 0.0);
}

/// The 3-DOF airframe with only the main leg, under its CG, a pitch inertia so large it
/// cannot turn and lift prescribed equal to weight, is the single-leg drop: the spin-up drop
/// at 3.05 m/s and 70 m/s gives its peak vertical load, spin-up and spring-back loads and
/// maximum stroke within 0.1 % (both at rtol 1e-9, so the step control of two state
/// vectors of different length does not enter).
#[test]
fn reduces_to_the_single_leg_drop() {
    let drop = run(&load("main_gear_drop_3p05_spinup", &["solver.rtol=1e-9"]));
    let (_d, cfg) = variant(
        "main_gear_drop_3p05_spinup",
        "kind = \"longitudinal\"\nmass = 33370.0\npitch_inertia = 1e15\ncg = [0.0, 0.0, 0.0]\nlift = \"prescribed\"\n",
        "[scenario]\nkind = \"touchdown\"\nsink_rate = 3.05\nforward_speed = 70.0\npitch = 0.0\ninitial_clearance = 0.0\nlift_factor = 1.0\nduration = 1.0\n[solver]\nmethod = \"dopri5\"\nrtol = 1e-9\n",
    );
    let whole = run(&cfg);
    for m in ["main_peak_vertical_load", "main_spin_up_load", "main_spring_back_load", "main_max_stroke"] {
        let (a, b) = (whole.metric(m), drop.metric(m));
        assert!((a / b - 1.0).abs() < 1e-3, "{m}: 3-DOF {a} vs drop test {b}");
    }
}

/// The energy ledger closes on the example touchdown, with aerodynamics, thrust, spoilers
/// and an elevator programme counted as external work: residual below 1e-6 of the energy
/// the gear absorbs, and smaller at a tighter tolerance (it converges, it is not a modelling
/// gap).
#[test]
fn energy_ledger_closes_on_a_touchdown() {
    let r = run(&load(EXAMPLE, &[]));
    assert!(r.energy_balance_error < 1e-6, "{:e}", r.energy_balance_error);
    let tight = run(&load(EXAMPLE, &["solver.rtol=1e-8"]));
    assert!(
        tight.energy_balance_error < r.energy_balance_error,
        "{:e} at 1e-8 vs {:e}",
        tight.energy_balance_error,
        r.energy_balance_error
    );
}

/// The stick law's holding force is an internal force pair along the strut like the rest
/// of the strut force, and its work at the closure rate is what the ledger books as
/// friction: the ledger closes under it as under the regularised law, to within five
/// times the regularised law's residual and under 1e-6 of the energy the gear absorbs on
/// the 3-DOF touchdown (1.5e-7 seen) and over 8 s of the 6-DOF rough runway at 40 m/s
/// (3.7e-7, the struts held most of the time), 3e-6 on the 6-DOF rolled landing (2.1e-6,
/// the regularised law's 2.2e-6).
#[test]
fn energy_ledger_closes_under_the_stick_law() {
    for (name, tolerance) in [(EXAMPLE, 1e-6), ("single_aisle_rolled_landing_3p05", 3e-6), ("single_aisle_rough_runway", 1e-6)] {
        let short: &[&str] = if name.contains("rough") { &["scenario.duration=8", "scenario.window=6"] } else { &[] };
        let stick = run(&load(name, &[short, &["strut_friction={law=\"stick\"}"]].concat()));
        let regularised = run(&load(name, &[short, &["strut_friction={law=\"regularised\"}"]].concat()));
        let (e, r) = (stick.energy_balance_error, regularised.energy_balance_error);
        eprintln!("{name}: stick {e:e}, regularised {r:e}");
        assert!(e < tolerance && e < 5.0 * r, "{name}: {e:e} under the stick law, {r:e} under the regularised");
    }
}

/// The approach trim reproduces the given sink rate and speed (and, in the other form, the
/// pitch), with the aircraft's and every axle's accelerations zero.
#[test]
fn approach_trim_is_steady() {
    for pitch_form in [false, true] {
        let dir = tempfile::tempdir().unwrap();
        let mut text = std::fs::read_to_string(root().join(format!("studies/configs/{EXAMPLE}.toml")))
            .unwrap()
            .replace("../components", &root().join("studies/components").display().to_string());
        text = text.replace("initial_clearance = 0.0", "initial_clearance = 2.0");
        if pitch_form {
            text = text.replace("forward_speed = 70.0", "pitch = 6.0");
        }
        let p = dir.path().join("case.toml");
        std::fs::write(&p, text).unwrap();
        let cfg = gearsim::config::load(&p, &[]).unwrap();
        let model = assemble(&cfg).unwrap();
        let mut sim = Sim::new(model.clone());
        let ScenarioSpec::Touchdown(s) = &cfg.scenario else { unreachable!() };
        let (x0, report) = s.initial_state(&mut sim).unwrap();
        assert!(report.converged);
        let a = model.airframe_offset;
        assert_eq!(x0[a + ac::W], 3.05);
        if pitch_form {
            assert!((x0[a + lon::THETA].to_degrees() - 6.0).abs() < 1e-12);
        } else {
            assert_eq!(x0[a + ac::U], 70.0);
        }
        let mut d = vec![0.0; model.dim()];
        sim.rhs(0.0, &x0, &mut d);
        for (i, what) in [(ac::U, "u̇"), (ac::W, "ẇ"), (lon::Q, "q̇")] {
            assert!(d[a + i].abs() < 1e-6, "{what} = {}", d[a + i]);
        }
        for leg in &model.legs {
            let o = leg.axle_offset + 2;
            assert!(
                (d[o] - d[a + ac::U]).abs() < 1e-5 && (d[o + 1] - d[a + ac::W]).abs() < 1e-5,
                "gear.{} axle accelerates off the airframe: {} {}",
                leg.name,
                d[o],
                d[o + 1]
            );
        }
    }
}

/// Near the stall: the example's lift curve (JSBSim A320, flap 40°) peaks at C_L 2.40 at
/// 16.0°, a 1-g stall speed out of ground effect of √(2W/(ρ·S·C_L,max)) = 59.1 m/s. At
/// 62 m/s Newton from level climbed over the top of the curve and trimmed the approach at
/// α = 18.0° on its stalled side (pitch 15.2°, a slope against 63 m/s's 11.6°); now it is
/// trimmed on the rising side, steady, at an angle of attack below the peak and a pitch
/// between 63 m/s's and the peak's. At 55 m/s no trim exists: the error names the stall
/// speed and the field to change.
#[test]
fn an_approach_near_the_stall_is_trimmed_on_the_rising_side_of_the_lift_curve() {
    let at = |v: f64| load(EXAMPLE, &[&format!("scenario.forward_speed={v}")]);
    let trimmed = |v: f64| {
        let cfg = at(v);
        let model = assemble(&cfg).unwrap();
        let mut sim = Sim::new(model.clone());
        let ScenarioSpec::Touchdown(s) = &cfg.scenario else { unreachable!() };
        s.initial_state(&mut sim).map(|(x0, _)| {
            let mut d = vec![0.0; model.dim()];
            sim.rhs(0.0, &x0, &mut d);
            let a = model.airframe_offset;
            assert!(d[a + ac::W].abs() < 1e-6 && d[a + lon::Q].abs() < 1e-6, "{v} m/s: ẇ {} q̇ {}", d[a + ac::W], d[a + lon::Q]);
            (x0[a + lon::THETA].to_degrees(), sim.ws.scratch.airframe.alpha.to_degrees())
        })
    };
    let (pitch_63, _) = trimmed(63.0).unwrap();
    let (pitch_62, alpha_62) = trimmed(62.0).unwrap();
    assert!(alpha_62 < 16.04, "α {alpha_62}° at 62 m/s");
    assert!(pitch_62 > pitch_63 && pitch_62 < pitch_63 + 1.0, "pitch {pitch_62}° at 62 m/s against {pitch_63}° at 63");
    let e = trimmed(55.0).unwrap_err().to_string();
    assert!(e.contains("1-g stall speed out of ground effect, about 59.1 m/s") && e.contains("scenario.forward_speed"), "{e}");
}

/// The touchdown's least tail clearance, −z_cg + Δx·sin θ − Δz·cos θ for the shipped tail
/// point (placed where the A320's published tail-strike attitudes put it: 13.5° on the
/// extended mains): the example at 70 m/s pitches to 9.4° and clears by about a metre; at
/// 62 m/s, trimmed at 11.9°, it pitches up past 13.5° after the impact and strikes
/// (negative clearance). The metric is the least of the formula over every step, so no
/// recorded row is lower and the lowest row is within a centimetre of it. A leg that never
/// touched is summarised as such.
#[test]
fn a_touchdown_reports_its_least_tail_clearance() {
    for (speed, strikes) in [(70.0, false), (62.0, true)] {
        let r = run(&load(EXAMPLE, &[&format!("scenario.forward_speed={speed}")]));
        let least = r.metric("aircraft_min_tail_clearance");
        let (z, pitch) = (column(&r, "aircraft.z"), column(&r, "aircraft.pitch"));
        let rows =
            z.iter().zip(pitch).map(|(z, p)| -z - 15.9 * p.to_radians().sin() + 0.6 * p.to_radians().cos()).fold(f64::INFINITY, f64::min);
        assert!(rows >= least - 1e-12 && rows - least < 0.01, "{speed} m/s: {least} against the rows' {rows}");
        let max_pitch = r.metric("aircraft_max_pitch");
        // At 62 m/s the nose is held off all the way: the summary says so instead of
        // listing a spin-up for a wheel that never touched.
        let nose = r.summary_lines.iter().find(|l| l.starts_with("gear.nose")).unwrap();
        assert_eq!(nose.contains("no ground contact"), strikes, "{nose}");
        if strikes {
            assert!(least < -0.1 && max_pitch > 13.5, "{speed} m/s: clearance {least} m, max pitch {max_pitch}°");
        } else {
            assert!(least > 0.5 && max_pitch < 11.7, "{speed} m/s: clearance {least} m, max pitch {max_pitch}°");
        }
    }
}

/// `speed_over_stall` sets the approach speed to a multiple of the 1-g stall speed out of
/// ground effect at the case's weight, √(2W/(ρ·S·C_L,max)) with the example's lift-table
/// peak (2.40): 1.23 of it at the landing weight and at the take-off weight (the airframe
/// 62.8 and 72.3 t, the gear's 1.2 t added), the speed following √W, reported as
/// `aircraft_approach_speed`; the same run at a study's fast path (the mass patched into
/// the checked configuration) gives the same bits; below the stall it is refused.
#[test]
fn the_approach_speed_can_be_a_multiple_of_the_stall_speed() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join(format!("studies/configs/{EXAMPLE}.toml")))
        .unwrap()
        .replace("../components", &root().join("studies/components").display().to_string());
    let p = dir.path().join("case.toml");
    std::fs::write(&p, text.replace("forward_speed = 70.0", "speed_over_stall = 1.23")).unwrap();
    let base = gearsim::config::load(&p, &[]).unwrap();
    for mass in [62757.0, 72300.0] {
        let cfg = gearsim::config::load(&p, &[format!("aircraft.mass={mass}")]).unwrap();
        let r = run(&cfg);
        let w = (mass + 1200.0) * G;
        let vs = (2.0 * w / (1.225 * 122.35 * 2.40)).sqrt();
        assert!((r.result.model.drop_weight() - w).abs() < 1e-6 * w);
        assert!(
            (r.metric("aircraft_approach_speed") - 1.23 * vs).abs() < 1e-9,
            "{mass} kg: {} against {}",
            r.metric("aircraft_approach_speed"),
            1.23 * vs
        );
        let fast = base
            .patched(&[("mass".to_string(), "aircraft.mass".to_string(), toml::Value::Float(mass))])
            .expect("a number the fast path sets");
        assert_eq!(run(&fast).metric("left_main_peak_vertical_load").to_bits(), r.metric("left_main_peak_vertical_load").to_bits());
    }
    let e = gearsim::config::load(&p, &["scenario.speed_over_stall=0.9".to_string()]).unwrap_err().to_string();
    assert!(e.contains("scenario.speed_over_stall") && e.contains("must lie in (1, 3]"), "{e}");
    // An override of one of forward_speed and speed_over_stall takes the other out of the
    // file: the example (forward_speed = 70) overridden to 1.23 V_S is the file above, and
    // that file overridden back to 70 m/s is the example.
    let over = run(&load(EXAMPLE, &["scenario.speed_over_stall=1.23"]));
    assert_eq!(over.metric("left_main_peak_vertical_load").to_bits(), run(&base).metric("left_main_peak_vertical_load").to_bits());
    let back = run(&gearsim::config::load(&p, &["scenario.forward_speed=70.0".to_string()]).unwrap());
    assert_eq!(
        back.metric("left_main_peak_vertical_load").to_bits(),
        run(&load(EXAMPLE, &[])).metric("left_main_peak_vertical_load").to_bits()
    );
    // An aircraft without a lift table has no stall speed: refused at load (so by `gearsim
    // check`), naming the aircraft file, not at the trim.
    let aircraft = std::fs::read_to_string(root().join("studies/components/aircraft/single_aisle.toml")).unwrap();
    let (head, tail) = aircraft.split_once("[aero.cl_table]").unwrap();
    let linear = dir.path().join("linear_lift.toml");
    std::fs::write(&linear, format!("{head}{}", &tail[tail.find("\n[").unwrap()..])).unwrap();
    let q = dir.path().join("linear.toml");
    std::fs::write(
        &q,
        std::fs::read_to_string(&p)
            .unwrap()
            .replace(&root().join("studies/components/aircraft/single_aisle.toml").display().to_string(), &linear.display().to_string()),
    )
    .unwrap();
    let e = gearsim::config::load(&q, &[]).unwrap_err().to_string();
    assert!(e.contains("scenario.speed_over_stall") && e.contains("lift table") && e.contains("linear_lift.toml"), "{e}");
}

/// The sideslip approach (1.5 m/s side velocity at 70 m/s, no wind: about 1.2° of
/// sideslip): on the 6-DOF aircraft the trim finds rudder, aileron and a wing-low roll
/// (the right wing, into the relative wind)
/// with every acceleration of the aircraft zero (u̇, v̇, ẇ, ṗ, q̇, ṙ) — rolled so that the weight's side component balances the aerodynamic side force; on
/// the 5-DOF aircraft (roll locked) the rudder holds the heading (ṙ = 0) and the aileron is
/// not a variable. The rudder's sign is the one that opposes the weathercock yawing moment.
#[test]
fn sideslip_approach_trims_rudder_aileron_and_roll() {
    use gearsim::model::five_dof::state as fd;
    use gearsim::model::rigid_body::{state as rb, RigidBodyModel};
    let src = std::fs::read_to_string(root().join(format!("studies/configs/{EXAMPLE}.toml"))).unwrap();
    let scenario =
        src[src.find("[scenario]").unwrap()..].replace("initial_clearance = 0.0", "initial_clearance = 2.0\nside_velocity = 1.5");
    for kind in ["rigid_body", "five_dof"] {
        let (_dir, cfg) = variant(EXAMPLE, &lateral_aircraft(kind), &scenario);
        let model = assemble(&cfg).unwrap();
        let mut sim = Sim::new(model.clone());
        let ScenarioSpec::Touchdown(s) = &cfg.scenario else { unreachable!() };
        let (x0, report) = s.initial_state(&mut sim).unwrap();
        assert!(report.converged, "{kind}");
        let a = model.airframe_offset;
        let mut d = vec![0.0; model.dim()];
        sim.rhs(0.0, &x0, &mut d);
        let rudder = sim.ws.inputs.value(model.input_index("rudder").unwrap(), 0.0);
        let aileron = sim.ws.inputs.value(model.input_index("aileron").unwrap(), 0.0);
        // Positive sideslip yaws the nose right into the wind (yaw_beta > 0); the rudder must
        // push it back: yaw_rudder < 0, so the rudder is positive.
        assert!(rudder > 0.001, "{kind}: rudder {rudder}");
        let accelerations: Vec<(usize, &str)> = if kind == "rigid_body" {
            let (roll, _, _) = RigidBodyModel::euler_angles(&x0[a..]);
            // The side force of positive sideslip points left (side_beta < 0): the weight's
            // side component must point right, so the right wing is down (positive roll) —
            // the wing low into the relative wind.
            assert!(roll > 1e-3, "roll {roll}");
            assert!(aileron.abs() > 0.0);
            vec![(ac::U, "u̇"), (ac::W, "ẇ"), (rb::V, "v̇"), (rb::P, "ṗ"), (rb::Q, "q̇"), (rb::R, "ṙ")]
        } else {
            assert_eq!(aileron, 0.0);
            vec![(ac::U, "u̇"), (ac::W, "ẇ"), (fd::Q, "q̇"), (fd::PSI_RATE, "ψ̈")]
        };
        for (i, what) in accelerations {
            assert!(d[a + i].abs() < 1e-6, "{kind}: {what} = {}", d[a + i]);
        }
    }
}

/// A weight-on-wheels event fires at the located instant the left main strut closes past
/// its squat-switch stroke (0.05 m): the spoilers start to deploy there, to 1e-9 s, and a
/// touchdown event at the first tyre contact of the nose leg.
#[test]
fn touchdown_and_weight_on_wheels_triggers_fire_at_their_instants() {
    let extra = "\n[[events]]\ninput = \"reverse\"\nwhen = { touchdown = \"nose\" }\nset = 1.0\n";
    let (_d, cfg) = crate::common::load_with(EXAMPLE, extra, &["output.every=1", "output.channels=[\"all\"]"]);
    let r = run(&cfg);
    let (t, s, sp) = (
        r.history.column("time").unwrap(),
        r.history.column("gear.left_main.oleo.stroke").unwrap(),
        r.history.column("input.spoiler").unwrap(),
    );
    let k = sp.iter().position(|v| *v > 0.0).expect("the spoilers deploy");
    let t_on = t[k - 1];
    let i = s.iter().position(|v| *v >= gearsim::system::inputs::WOW_STROKE).unwrap();
    assert!((t[i] - t_on).abs() < 1e-9, "spoilers from {t_on} s, squat switch at {} s", t[i]);
    assert!((s[k - 1] - 0.05).abs() < 1e-6, "stroke {} at the event", s[k - 1]);
    let (rev, nose) = (r.history.column("input.reverse").unwrap(), r.history.column("gear.nose.wheel[0].tyre.deflection").unwrap());
    let j = rev.iter().position(|v| *v > 0.0).expect("the nose touches");
    assert!(nose[j].abs() < 1e-6 && nose[..j].iter().all(|d| *d <= 1e-9), "reverse at nose deflection {}", nose[j]);
}

/// The example's 6-DOF aircraft file with its `kind` replaced (`rigid_body` or `five_dof`).
fn lateral_aircraft(kind: &str) -> String {
    let text = std::fs::read_to_string(root().join("studies/components/aircraft/single_aisle_6dof.toml")).unwrap();
    text.replace("kind = \"rigid_body\"", &format!("kind = \"{kind}\""))
}

/// The example configuration on the 6-DOF data as `kind`, with its scenario (from
/// `[scenario]` on) given, or the example's own.
fn on_airframe(kind: &str, scenario: Option<&str>) -> (tempfile::TempDir, Config) {
    let src = std::fs::read_to_string(root().join(format!("studies/configs/{EXAMPLE}.toml"))).unwrap();
    let own = &src[src.find("[scenario]").unwrap()..];
    variant(EXAMPLE, &lateral_aircraft(kind), scenario.unwrap_or(own))
}

/// The 6-DOF airframe, and the 5-DOF one (roll locked), with no lateral input, no roll and
/// no sideslip are the 3-DOF one: on the example touchdown (aerodynamics, engines,
/// spoilers, derotation), stepped alike with RK4 at 1 ms, every metric agrees to 1e-9
/// relative.
#[test]
fn six_and_five_dof_with_no_lateral_input_equal_three_dof() {
    let rk4 = ["solver={method=\"rk4\", step=1e-3}"];
    let three = run(&load(EXAMPLE, &rk4));
    for kind in ["rigid_body", "five_dof"] {
        let (dir, _) = on_airframe(kind, None);
        let other = run(&gearsim::config::load(&dir.path().join("case.toml"), &rk4.map(String::from)).unwrap());
        assert_eq!(three.metrics.len(), other.metrics.len());
        let mut worst = (0.0f64, String::new());
        for (a, b) in three.metrics.iter().zip(&other.metrics) {
            assert_eq!(a.name, b.name);
            if a.name.contains("side_load") {
                // No side load on either (the lateral legs' is rounding, checked below).
                continue;
            }
            let rel = (a.value - b.value).abs() / a.value.abs().max(1.0);
            if rel > worst.0 {
                worst = (rel, a.name.clone());
            }
        }
        assert!(worst.0 < 1e-9, "{kind}: {} differs by {:.2e} relative", worst.1, worst.0);
        assert!(other.metric("nose_peak_vertical_load") > 0.0);
        assert!(other.metric("left_main_peak_side_load") < 1e-3, "{kind}: a symmetric landing has no side load");
    }
}

/// A drift landing on the 5-DOF aircraft (1.5 m/s side velocity at release, roll locked):
/// the energy ledger closes (the roll constraint does no work), the roll channel stays
/// exactly zero, the axles' side springs take side load, and the roll constraint carries
/// the rolling moment they make about the CG.
#[test]
fn five_dof_drift_landing_holds_roll_and_closes_energy() {
    let src = std::fs::read_to_string(root().join(format!("studies/configs/{EXAMPLE}.toml"))).unwrap();
    let own = &src[src.find("[scenario]").unwrap()..];
    let scenario = own
        .replace("initial_clearance = 0.0", "initial_clearance = 0.0\nside_velocity = 1.5")
        .replace("[output]", "[output]\nchannels = [\"aircraft.roll\", \"aircraft.roll_constraint_moment\", \"aircraft.heading\"]\n#");
    let (_dir, cfg) = variant(EXAMPLE, &lateral_aircraft("five_dof"), &scenario);
    let r = run(&cfg);
    assert!(r.energy_balance_error < 1e-5, "{:e}", r.energy_balance_error);
    let roll = r.history.column("aircraft.roll").unwrap();
    assert!(roll.iter().all(|v| v.abs() < 1e-12), "roll moved: {:e}", roll.iter().fold(0.0f64, |a, v| a.max(v.abs())));
    let lambda = r.history.column("aircraft.roll_constraint_moment").unwrap();
    let peak = lambda.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(peak > 1e4, "constraint moment {peak} N·m");
    assert!(r.metric("left_main_peak_side_load") > 1e4, "side load {} N", r.metric("left_main_peak_side_load"));
}

/// A release roll angle on an airframe that does not roll is refused, naming the field.
#[test]
fn roll_on_a_five_dof_aircraft_is_refused() {
    let src = std::fs::read_to_string(root().join(format!("studies/configs/{EXAMPLE}.toml"))).unwrap();
    let own = &src[src.find("[scenario]").unwrap()..].replace("initial_clearance = 0.0", "initial_clearance = 0.0\nroll = 2.0");
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("aircraft.toml");
    std::fs::write(&a, lateral_aircraft("five_dof")).unwrap();
    let head = &src[..src.find("[scenario]").unwrap()];
    let line = head.lines().find(|l| l.starts_with("aircraft = ")).unwrap();
    let p = dir.path().join("case.toml");
    std::fs::write(
        &p,
        head.replace(line, &format!("aircraft = \"{}\"", a.display()))
            .replace("../components", &root().join("studies/components").display().to_string())
            + own,
    )
    .unwrap();
    let e = gearsim::config::load(&p, &[]).unwrap_err().to_string();
    assert!(e.contains("scenario.roll") && e.contains("rigid_body"), "{e}");
}

/// A rolled landing (CS/FAR 25.483's one-gear condition approached by roll at touchdown):
/// with 3° of right roll the right main touches first and takes the larger load, the left
/// follows, and the energy ledger still closes.
#[test]
fn rolled_landing_loads_the_low_side_first() {
    let src = std::fs::read_to_string(root().join(format!("studies/configs/{EXAMPLE}.toml"))).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let text = src
        .replace("aircraft/single_aisle.toml", "aircraft/single_aisle_6dof.toml")
        .replace("initial_clearance = 0.0", "initial_clearance = 0.0\nroll = 3.0")
        .replace("../components", &root().join("studies/components").display().to_string());
    let p = dir.path().join("rolled.toml");
    std::fs::write(&p, text).unwrap();
    let r = run(&gearsim::config::load(&p, &[]).unwrap());
    let (tl, tr) = (r.metric("left_main_time_of_peak_vertical_load"), r.metric("right_main_time_of_peak_vertical_load"));
    let (fl, fr) = (r.metric("left_main_peak_vertical_load"), r.metric("right_main_peak_vertical_load"));
    assert!(fr > fl * 1.02 && tr < tl, "right {fr:.0} N at {tr} s, left {fl:.0} N at {tl} s");
    // Rolling under the impact swings the axles sideways on their legs' side springs.
    assert!(r.metric("right_main_peak_side_load") > 1e3, "side load {}", r.metric("right_main_peak_side_load"));
    assert!(r.energy_balance_error < 1e-5, "{:e}", r.energy_balance_error);
}

/// The flexible aircraft (wing and fuselage bending modes): the energy ledger closes with
/// the modes' stored energy and structural damping (below 1e-6 of the energy absorbed),
/// the modes ring after the impact, and the CG load factor, which adds the modes' part of
/// the CG's acceleration, peaks above the rigid aircraft's.
#[test]
fn flexible_touchdown_closes_its_energy_and_rings_the_modes() {
    let flex = run(&load("single_aisle_flexible_touchdown_3p05", &[]));
    let rigid = run(&load(EXAMPLE, &[]));
    assert!(flex.energy_balance_error < 1e-6, "{:e}", flex.energy_balance_error);
    let eta = flex.history.column("aircraft.mode.wing_bending.eta").unwrap();
    let swing = eta.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - eta.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(swing > 1e-3, "wing mode swing {swing}");
    assert!(flex.metric("aircraft_peak_load_factor") > rigid.metric("aircraft_peak_load_factor"));
}

/// At rest on the ground, each airframe mode sits at its static deflection under the gear
/// loads, η = Σ φ_leg·F_leg / (M·ω²) with F_leg the leg's force on the airframe along the
/// body z axis (its ground reaction less its unsprung weight, upward), within 0.1 %.
#[test]
fn flexible_aircraft_at_rest_deflects_its_modes_statically() {
    let modes = "\n[[modes]]\nname = \"wing\"\nfrequency = 2.8\ndamping = 0.05\ngeneralised_mass = 3000.0\nshape = { left_main = 0.15, right_main = 0.15, nose = -0.05 }\n\n[[modes]]\nname = \"fuselage\"\nfrequency = 3.9\ndamping = 0.05\ngeneralised_mass = 4000.0\nshape = { nose = 1.0, left_main = -0.2, right_main = -0.2 }\n";
    let aircraft = format!("{BARE}{modes}");
    let (_d, cfg) = variant(EXAMPLE, &aircraft, "[scenario]\nkind = \"touchdown\"\nsink_rate = 0.0\nforward_speed = 0.0\npitch = 0.0\ninitial_clearance = 0.0\nlift_factor = 0.0\nduration = 15.0\n");
    let r = run(&cfg);
    let last = |c: &str| *r.history.column(c).unwrap_or_else(|| panic!("{c}")).last().unwrap();
    let (n, l, rr) = (last("gear.nose.vertical_load"), last("gear.left_main.vertical_load"), last("gear.right_main.vertical_load"));
    let pitch = last("aircraft.pitch").to_radians();
    // The leg's force on the airframe along body z: its reaction less its unsprung weight,
    // up, projected on the body z axis (drag is zero at rest).
    let unsprung = |leg: &str| r.model.legs.iter().find(|l| l.name == leg).unwrap().axle.mass * G;
    let fz = |reaction: f64, leg: &str| -(reaction - unsprung(leg)) * pitch.cos();
    let two_pi = 2.0 * std::f64::consts::PI;
    for (name, f, m, phi) in [("wing", 2.8, 3000.0, [-0.05, 0.15, 0.15]), ("fuselage", 3.9, 4000.0, [1.0, -0.2, -0.2])] {
        let q = phi[0] * fz(n, "nose") + phi[1] * fz(l, "left_main") + phi[2] * fz(rr, "right_main");
        let expect = q / (m * (two_pi * f).powi(2));
        let eta = last(&format!("aircraft.mode.{name}.eta"));
        assert!((eta / expect - 1.0).abs() < 1e-3, "{name}: η {eta:e} against {expect:e}");
    }
}

/// A roll-out ends at its stop condition, located in time: the example (spoilers, reverse
/// thrust once the nose is down, no brakes) stops at 30 m/s to 1e-6, well before its 60 s,
/// having run the distance the speed history integrates to (within 0.1 %).
#[test]
fn rollout_stops_at_its_speed() {
    let r = run(&load("single_aisle_rollout_3p05", &["output.every=1"]));
    let (v, t_end) = (r.metric("aircraft_final_speed"), r.metric("aircraft_final_time"));
    assert!((v - 30.0).abs() < 1e-6, "final speed {v}");
    assert!(t_end < 60.0 && (r.outcome.final_time - t_end).abs() < 1e-12, "ended at {t_end} s");
    let (t, u) = (r.history.column("time").unwrap(), r.history.column("aircraft.u").unwrap());
    let integral: f64 = t.windows(2).zip(u.windows(2)).map(|(t, u)| 0.5 * (u[0] + u[1]) * (t[1] - t[0])).sum();
    let d = r.metric("aircraft_distance");
    assert!((d / integral - 1.0).abs() < 1e-3, "distance {d} against ∫u dt {integral}");
    // A roll-out without a stop condition is refused.
    let bad = gearsim::config::load(&crate::common::example("single_aisle_rollout_3p05"), &["scenario.stop={}".to_string()]);
    assert!(bad.is_err());
}

/// The ground start (`start = "ground"`) trims the aircraft statically on its gear: at
/// t = 0 the nose and main reactions are already the lever-arm split (0.1 %) and carry the
/// whole weight, and left alone for 2 s nothing moves (strokes within 1 µm).
#[test]
fn ground_start_is_static() {
    let (_d, cfg) = bare("[scenario]\nkind = \"touchdown\"\nstart = \"ground\"\nsink_rate = 0.0\nforward_speed = 0.0\nlift_factor = 0.0\nduration = 2.0\n[output]\nevery = 1\n");
    let r = run(&cfg);
    assert!(r.trim.converged);
    let h = &r.history;
    let col = |c: &str| h.column(c).unwrap_or_else(|| panic!("{c}"));
    let first = |c: &str| col(c)[0];
    let (n, l, rr) = (first("gear.nose.vertical_load"), first("gear.left_main.vertical_load"), first("gear.right_main.vertical_load"));
    let w = r.model.drop_weight();
    assert!(((n + l + rr) / w - 1.0).abs() < 1e-3, "{n} + {l} + {rr} against {w}");
    let x = &r.initial_state;
    let m = &r.model;
    let mut mx = m.airframe.mass() * x[m.airframe_offset + ac::X];
    let mut mt = m.airframe.mass();
    let mut xs = Vec::new();
    for leg in &m.legs {
        let (p, _) = leg.axle.motion(&x[leg.axle_offset..]);
        mx += leg.axle.mass * p.x;
        mt += leg.axle.mass;
        xs.push((leg.name.clone(), p.x));
    }
    let x_of = |n: &str| xs.iter().find(|p| p.0 == n).unwrap().1;
    let expect = w * (mx / mt - x_of("left_main")) / (x_of("nose") - x_of("left_main"));
    assert!((n / expect - 1.0).abs() < 1e-3, "nose {n:.1} N against {expect:.1} N");
    for leg in ["nose", "left_main", "right_main"] {
        let s = col(&format!("gear.{leg}.oleo.stroke"));
        let (lo, hi) = s.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
        assert!(hi - lo < 1e-6, "gear.{leg} stroke moved {:e} m", hi - lo);
        assert!(s[0] > 0.05, "gear.{leg} carries load on its strut");
    }
}

/// Engine failure as an input: on the 6-DOF and the 5-DOF aircraft rolling at full thrust, setting
/// `failed_engine = 1` (the left engine) at 1 s halves the thrust at that instant and, the
/// thrust now off the centre line, yaws the aircraft nose left (negative yaw rate).
#[test]
fn engine_failure_halves_thrust_and_yaws() {
    for kind in ["rigid_body", "five_dof"] {
        let scenario = "[scenario]\nkind = \"touchdown\"\nstart = \"ground\"\nsink_rate = 0.0\nforward_speed = 40.0\nthrottle = 1.0\nduration = 3.0\n\n[[events]]\ninput = \"failed_engine\"\nwhen = { time = 1.0 }\nset = 1.0\n\n[output]\nevery = 1\nchannels = [\"aircraft.thrust\", \"aircraft.yaw_rate\"]\n";
        let (_dir, cfg) = on_airframe(kind, Some(scenario));
        let r = run(&cfg);
        let (t, thrust, yaw) = (
            r.history.column("time").unwrap(),
            r.history.column("aircraft.thrust").unwrap(),
            r.history.column("aircraft.yaw_rate").unwrap(),
        );
        let before = thrust[t.iter().position(|v| *v >= 0.99).unwrap()];
        let k = t.iter().position(|v| *v >= 1.0).unwrap();
        let after = thrust[k + 1];
        assert!((after / before - 0.5).abs() < 0.02, "thrust {before} → {after}");
        assert!(yaw[..k].iter().all(|v| v.abs() < 1e-9), "no yaw before the failure");
        assert!(*yaw.last().unwrap() < -1e-3, "{kind}: yaw rate {} deg/s after the failure", yaw.last().unwrap());
    }
}

/// A drift landing with tyre side forces (the shipped tyres' `[lateral]` data: C = 7/rad):
/// the 6-DOF aircraft released with 1 m/s of side velocity lands on tyres that slip
/// sideways. At the left main's peak vertical tyre load its side force is the small-slip
/// law's −C·F_z·V_y/V (its lateral slip relaxed to V_y/V) within 10 %; the legs' side loads
/// reach tens of kN (a few hundred N without the lateral tyre law); and the energy ledger
/// closes with the lateral slip's dissipation.
#[test]
fn drift_landing_loads_the_legs_sideways() {
    let src = std::fs::read_to_string(root().join(format!("studies/configs/{EXAMPLE}.toml"))).unwrap();
    let scenario = src[src.find("[scenario]").unwrap()..].replace("initial_clearance = 0.0", "initial_clearance = 0.0\nside_velocity = 1.0").replace(
        "[output]",
        "[output]\nchannels = [\"gear.left_main.wheel[0].tyre.side_force\", \"gear.left_main.wheel[0].tyre.vertical_force\", \"gear.left_main.wheel[0].tyre.lateral_velocity\", \"aircraft.u\"]\n#",
    );
    let (_dir, cfg) = variant(EXAMPLE, &lateral_aircraft("rigid_body"), &scenario);
    let r = run(&cfg);
    assert!(r.energy_balance_error < 1e-6, "{:e}", r.energy_balance_error);
    let col = |n: &str| r.history.column(n).unwrap_or_else(|| panic!("{n}"));
    let (fy, fz, vy, u) = (
        col("gear.left_main.wheel[0].tyre.side_force"),
        col("gear.left_main.wheel[0].tyre.vertical_force"),
        col("gear.left_main.wheel[0].tyre.lateral_velocity"),
        col("aircraft.u"),
    );
    let k = (0..fz.len()).max_by(|&a, &b| fz[a].total_cmp(&fz[b])).unwrap();
    let expect = -7.0 * fz[k] * vy[k] / u[k];
    assert!((fy[k] / expect - 1.0).abs() < 0.1, "side force {} N against −C·F_z·V_y/V = {expect} N", fy[k]);
    for leg in ["left_main", "right_main"] {
        assert!(r.metric(&format!("{leg}_peak_side_load")) > 2e4, "{leg}: {}", r.metric(&format!("{leg}_peak_side_load")));
    }
}

/// Linearised in its trimmed approach, the flexible aircraft has its airframe modes among
/// its eigenvalues: the wing bending mode at its 2.8 Hz lowered by the unsprung masses it
/// carries at the main-gear attachments, ω = ω₀·√(M/(M + Σ m_u·φ²)) (the hanging axles
/// move with the attachment), within 1 %, at its 2 % structural damping (±0.005), with its
/// modal coordinate the largest part of its shape.
#[test]
fn linearised_flexible_aircraft_has_its_airframe_modes() {
    let cfg = load("single_aisle_flexible_touchdown_3p05", &[]);
    let model = assemble(&cfg).unwrap();
    let mut sim = Sim::new(model.clone());
    let ScenarioSpec::Touchdown(s) = &cfg.scenario else { unreachable!() };
    let (x0, _) = s.initial_state(&mut sim).unwrap();
    let lin = gearsim::scenario::linearise::linearise(&mut sim, 0.0, &x0, &[]);
    assert_eq!(lin.a.nrows(), model.ledger_offset);
    let mu: f64 = model.legs.iter().filter(|l| l.name.contains("main")).map(|l| l.axle.mass * 0.15f64.powi(2)).sum::<f64>()
        + model.legs.iter().find(|l| l.name == "nose").unwrap().axle.mass * 0.05f64.powi(2);
    let expect = 2.8 * (3000.0 / (3000.0 + mu)).sqrt();
    let wing = lin
        .modes
        .iter()
        .filter(|m| m.imag > 0.0)
        .min_by(|a, b| (a.natural_frequency - expect).abs().total_cmp(&(b.natural_frequency - expect).abs()))
        .unwrap();
    eprintln!("wing {:.4} Hz (expected {expect:.4}), ζ {:.4}, {:?}", wing.natural_frequency, wing.damping_ratio, &wing.participation[..2]);
    assert!((wing.natural_frequency / expect - 1.0).abs() < 1e-2, "wing mode at {:.4} Hz, expected {expect:.4} Hz", wing.natural_frequency);
    assert!((wing.damping_ratio - 0.02).abs() < 5e-3, "ζ = {}", wing.damping_ratio);
    assert!(wing.participation[0].0.contains("wing_bending"), "{:?}", wing.participation);
}

/// The shipped steady turn (CS/FAR 25.495): the 6-DOF aircraft taxiing at 15 m/s, its
/// nose wheel steered 20.5°, settles into a turn at the rule's 0.5 g lateral. Over its
/// closing window the tyres' side forces, resolved on the aircraft's lateral axis (the
/// nose's through its steering angle), sum to m·a_y within 1 % (Newton's law for the
/// steady turn: the centripetal force is the tyres'), so all the tyres together carry
/// a_y/g of their vertical load within 2 %; by leg the ratio follows each tyre's slip —
/// the inner main, rolling slower at the same lateral velocity, slips more and carries
/// more than a_y/g, the outer less (the rule's uniform 0.5 is a design simplification).
/// The autothrottle holds the speed within 1 %, and the energy ledger — the steering
/// actuator's work, the swivel's, the tyres' aligning moments on a turning airframe —
/// closes to 2e-5 of the kinetic energy.
#[test]
fn steady_turn_side_loads_are_the_lateral_acceleration() {
    let cfg = load("single_aisle_taxi_turn", &["output.every=1"]);
    let r = run(&cfg);
    let ay = r.metric("turn_lateral_acceleration");
    assert!((0.45..0.55).contains(&ay), "lateral acceleration {ay} g");
    assert!((r.metric("turn_speed") - 15.0).abs() < 0.15, "speed {}", r.metric("turn_speed"));
    let model = assemble(&cfg).unwrap();
    let mass = model.drop_weight() / G;
    // Time-averaged over the window, from the history.
    let t = crate::common::column(&r, "time");
    let t0 = t[t.len() - 1] - 3.0;
    let k0 = t.iter().position(|&x| x >= t0).unwrap();
    let mean = |name: &str| {
        let y = crate::common::column(&r, name);
        let (mut s, mut w) = (0.0, 0.0);
        for k in k0 + 1..t.len() {
            let dt = t[k] - t[k - 1];
            s += 0.5 * (y[k] + y[k - 1]) * dt;
            w += dt;
        }
        s / w
    };
    let steer = mean("gear.nose.steering.angle");
    let (mut lateral, mut vertical) = (0.0, 0.0);
    for leg in &model.legs {
        for w in 0..leg.wheels.len() {
            let p = format!("gear.{}.wheel[{w}].tyre.", leg.name);
            let (fy, fz) = (mean(&format!("{p}side_force")), mean(&format!("{p}vertical_force")));
            lateral += if leg.steering.is_some() { fy * steer.cos() } else { fy };
            vertical += fz;
        }
    }
    let centripetal = mass * ay * G;
    assert!((lateral / centripetal - 1.0).abs() < 1e-2, "Σ F_y {lateral} against m·a_y {centripetal}");
    assert!((lateral / vertical / ay - 1.0).abs() < 2e-2, "Σ F_y/Σ F_z {} against a_y/g {ay}", lateral / vertical);
    let (inner, outer) = (r.metric("right_main_side_load_ratio"), r.metric("left_main_side_load_ratio"));
    assert!(inner > ay && outer < ay, "inner main {inner}, outer {outer}, a_y/g {ay}");
    // The ledger — the steering actuator's work among its entries — closes.
    assert!(r.energy_balance_error < 2e-5, "{:e}", r.energy_balance_error);
}

/// The whole aircraft standing on its gear (3-DOF, rolling at a crawl; strut friction and
/// tyre damping out) linearises to the analytic heave and pitch modes of a rigid body on
/// springs: each leg a strut spring k_s in series with its tyres' k_t at the slopes of
/// their force laws at the trimmed point, acting at the leg's station x from the CG, so
/// det(K − ω²·diag(M, I_yy)) = 0 with K = Σ k_i·[[1, −x_i], [−x_i, x_i²]]. The heave
/// mode (0.892 Hz) agrees within 0.1 %. The pitch mode (0.35 Hz) within 6 %: pitching
/// about the CG, 3 m above the runway, moves the contacts fore and aft, which the rolling
/// wheels and their treads resist (the linearised mode is led by the wheel speeds); the
/// closed form leaves that out.
#[test]
fn aircraft_on_its_gear_has_the_rigid_body_heave_and_pitch_modes() {
    let o = [
        "scenario.start=\"ground\"",
        "scenario.sink_rate=0",
        "scenario.forward_speed=0.01",
        "oleo.friction.seal_coefficient=0",
        "oleo.friction.bearing_coefficient=0",
        "tyre.vertical_damping=0",
    ];
    let cfg = load(EXAMPLE, &o);
    let lin = gearsim::scenario::linearise::linearise_case(&cfg, None, &[]).unwrap();
    let model = assemble(&cfg).unwrap();
    let mut sim = Sim::new(model.clone());
    let ScenarioSpec::Touchdown(s) = &cfg.scenario else { unreachable!("a touchdown") };
    let (x0, _) = s.initial_state(&mut sim).unwrap();
    let body = model.airframe.motion(&x0[model.airframe_offset..]);
    let h = 1e-6;
    let (mut k00, mut k01, mut k11) = (0.0, 0.0, 0.0);
    for leg in &model.legs {
        let k = model.leg_kinematics(leg, &body, &x0);
        let ks = (leg.oleo.forces(k.stroke + h, 0.0, 0.0).total - leg.oleo.forces(k.stroke - h, 0.0, 0.0).total) / (2.0 * h);
        let delta = leg.wheels[0].tyre.radius + k.axle.z;
        let kt: f64 = leg.wheels.iter().map(|w| (w.tyre.elastic_force(delta + h) - w.tyre.elastic_force(delta - h)) / (2.0 * h)).sum();
        let ki = ks * kt / (ks + kt);
        let xi = k.axle.x - body.position.x;
        k00 += ki;
        k01 -= ki * xi;
        k11 += ki * xi * xi;
    }
    let (m, i) = (model.airframe.mass(), model.airframe.pitch_inertia());
    // det([[k00 − ω²m, k01], [k01, k11 − ω²I]]) = 0.
    let (a, b, c) = (m * i, -(k00 * i + k11 * m), k00 * k11 - k01 * k01);
    let disc = (b * b - 4.0 * a * c).sqrt();
    let hz = |w2: f64| w2.sqrt() / (2.0 * std::f64::consts::PI);
    let (low, high) = (hz((-b - disc) / (2.0 * a)), hz((-b + disc) / (2.0 * a)));
    let near = |f: f64| {
        lin.modes
            .iter()
            .filter(|m| m.imag > 0.0)
            .map(|m| m.natural_frequency)
            .min_by(|p, q| (p - f).abs().total_cmp(&(q - f).abs()))
            .unwrap()
    };
    eprintln!("heave/pitch closed form {low:.4} and {high:.4} Hz, linearised {:.4} and {:.4} Hz", near(low), near(high));
    assert!((near(high) / high - 1.0).abs() < 1e-3, "heave: closed form {high} Hz, linearised {} Hz", near(high));
    assert!((near(low) / low - 1.0).abs() < 6e-2, "pitch: closed form {low} Hz, linearised {} Hz", near(low));
}

/// Shimmy on the whole aircraft: the 6-DOF aircraft rolling straight at 60 m/s, its nose
/// swivel kicked with 2 kN·m for 10 ms, rings down like the nose gear on the shimmy rig —
/// given the rig the same nose load and the leg's lateral bending the aircraft's nose leg
/// has (its side spring, by default the fore–aft one: the swivel's torsion couples with
/// it near 21 Hz) — within 0.02 in damping ratio and 5 % in frequency; the airframe
/// carrying the leg is what differs.
#[test]
fn whole_aircraft_shimmy_matches_the_rig_with_the_same_leg() {
    let o = [
        "scenario.steering=0",
        "scenario.speed=60",
        "scenario.kick_torque=2000",
        "scenario.duration=4",
        "scenario.window=1",
        "output.every=1",
    ];
    let air = run(&load("single_aisle_taxi_turn", &o));
    let load_n = *crate::common::column(&air, "gear.nose.vertical_load").last().unwrap();
    let cfg = load("single_aisle_taxi_turn", &[]);
    let leg = &cfg.system.legs.iter().find(|l| l.name == "nose").unwrap().structure;
    let (k, c) = (leg.side_stiffness.unwrap_or(leg.fore_aft_stiffness), leg.side_damping.unwrap_or(leg.fore_aft_damping));
    let o = [
        format!("scenario.vertical_load={load_n}"),
        format!("gear.nose.structure.side_stiffness={k}"),
        format!("gear.nose.structure.side_damping={c}"),
    ];
    let refs: Vec<&str> = o.iter().map(|s| s.as_str()).collect();
    let rig = run(&load("nose_gear_shimmy_rig", &refs));
    let (za, zr) = (air.metric("nose_shimmy_damping"), rig.metric("nose_shimmy_damping"));
    let (fa, fr) = (air.metric("nose_shimmy_frequency"), rig.metric("nose_shimmy_frequency"));
    assert!(za > 0.0 && zr > 0.0 && (za - zr).abs() < 0.02, "aircraft ζ {za}, rig {zr}");
    assert!((fa / fr - 1.0).abs() < 0.05, "aircraft {fa} Hz, rig {fr} Hz");
}

/// The same turn on the 5-DOF aircraft (roll locked, the seed's ground-handling model):
/// no roll, so no load moves to the outer main — the mains' vertical loads stay equal
/// within 1 % while the 6-DOF aircraft's outer main carries more than its inner.
#[test]
fn five_dof_turn_keeps_the_mains_level() {
    let vertical = |kind: &str| {
        let r = run(&load("single_aisle_taxi_turn", &[&format!("aircraft.kind=\"{kind}\"")]));
        let side = |l: &str| r.metric(&format!("{l}_mean_side_load")) / r.metric(&format!("{l}_side_load_ratio"));
        (side("left_main"), side("right_main"))
    };
    let (l5, r5) = vertical("five_dof");
    assert!((l5 / r5 - 1.0).abs() < 1e-2, "5-DOF mains {l5} and {r5} N");
    let (l6, r6) = vertical("rigid_body");
    assert!(l6 > 1.2 * r6, "6-DOF outer main {l6} N, inner {r6} N");
}

/// CS/FAR 25.503 pivoting, the shipped case with the rule's friction coefficient 0.8
/// (every tyre's sliding friction raised to its peak, 0.8): the aircraft, its left main
/// gear's brakes locked by the `brake_lock` input and its nose wheel turned 70° left,
/// turns on the locked gear under a steady thrust. The locked wheels do not turn (their
/// brakes hold some 58 kN·m, twice their 10 MPa capacity: locked, not merely braked); the
/// aircraft yaws left through more than 20°. The gear's outer wheel slides round at the
/// full friction 0.8·F_z, the inner one, near the pivot centre, holds on its tread below
/// it, so the gear's torque lies between a half and the whole of the rule's couple
/// 0.8·V·s/2 (both wheels sliding; s = 0.93 m, V the gear's mean vertical load): 84 % of
/// it here, the thrust pushing the gear as it turns. The energy ledger closes.
#[test]
fn pivoting_on_a_locked_gear_stays_within_the_rule_couple() {
    let cfg = load("single_aisle_pivot", &["tyre.longitudinal.sliding_friction=0.8", "output.every=1", "output.channels=[\"all\"]"]);
    let r = run(&cfg);
    assert!(r.energy_balance_error < 1e-5, "{:e}", r.energy_balance_error);
    let last = |name: &str| *crate::common::column(&r, name).last().unwrap();
    for w in 0..2 {
        let omega = last(&format!("gear.left_main.wheel[{w}].omega"));
        assert!(omega.abs() < 1e-3, "wheel {w} turns at {omega} rad/s");
    }
    let heading = last("aircraft.heading").to_degrees();
    assert!(heading < -20.0, "heading {heading}°");
    let mu: Vec<f64> = (0..2).map(|w| last(&format!("gear.left_main.wheel[{w}].tyre.friction")).abs()).collect();
    let (outer, inner) = (mu[0].max(mu[1]), mu[0].min(mu[1]));
    assert!((outer - 0.8).abs() < 1e-2 && inner < outer, "friction outer {outer}, inner {inner}");
    let held = (0..2).map(|w| last(&format!("gear.left_main.wheel[{w}].brake.torque")).abs()).fold(0.0, f64::max);
    assert!(held > 1.5 * last("gear.left_main.wheel[0].brake.capacity"), "brake holds {held} N·m");
    let couple = 0.8 * r.metric("left_main_mean_vertical_load") * 0.93 / 2.0;
    let torque = r.metric("left_main_mean_yaw_moment");
    eprintln!("pivot torque {torque:.0} N·m against the rule's couple {couple:.0} N·m");
    assert!(torque > 0.5 * couple && torque < couple, "pivot torque {torque} N·m, rule couple {couple} N·m");
}

/// The aircraft parked on a runway sloping 2 % up ahead with a 1.5 % crown, every main
/// wheel's brake locked, nose wheels free: it starts trimmed on the profile (the ground
/// start sets its tyres on the runway under them) and stays parked. Along the runway the
/// stylus forces normal to the slope push it back by s·ΣF_z, and the locked tyres hold it:
/// their drag, averaged over the last 5 s (it rocks slowly on its gear), is −s·ΣF_z
/// within 2 % (statics on the incline). Across, the crown's forces on the mains, outwards
/// either side, cancel, so the aircraft does not drift sideways.
#[test]
fn parked_on_a_slope_the_locked_brakes_hold_the_slope_force() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("sloped.toml"), "friction_scale = 1.0\nslope = 0.02\ncrown = 0.015\n").unwrap();
    let src = std::fs::read_to_string(crate::common::example("single_aisle_pivot")).unwrap();
    let text = src
        .replace("../components/runway/dry_runway.toml", &dir.path().join("sloped.toml").display().to_string())
        .replace("../components", &root().join("studies/components").display().to_string());
    let locks: String = (0..2)
        .map(|w| format!("\n[[events]]\ninput = \"gear.right_main.wheel[{w}].brake_lock\"\nwhen = {{ time = 0.0 }}\nset = 1.0\n"))
        .collect();
    let p = dir.path().join("parked.toml");
    std::fs::write(&p, text + &locks).unwrap();
    let o: Vec<String> = [
        "scenario.speed=0.01",
        "scenario.steering=0",
        "scenario.throttle=0",
        "scenario.duration=20",
        "output.every=1",
        "output.channels=[\"all\"]",
    ]
    .map(String::from)
    .to_vec();
    let cfg = gearsim::config::load(&p, &o).unwrap_or_else(|e| panic!("{e}"));
    let r = run(&cfg);
    let t = crate::common::column(&r, "time");
    let k0 = t.iter().position(|&x| x >= t[t.len() - 1] - 5.0).unwrap();
    let mean = |names: &[String]| -> f64 {
        let cols: Vec<&[f64]> = names.iter().map(|n| crate::common::column(&r, n)).collect();
        let (mut s, mut w) = (0.0, 0.0);
        for k in k0 + 1..t.len() {
            let dt = t[k] - t[k - 1];
            let (a, b): (f64, f64) = (cols.iter().map(|c| c[k]).sum(), cols.iter().map(|c| c[k - 1]).sum());
            s += 0.5 * (a + b) * dt;
            w += dt;
        }
        s / w
    };
    let model = assemble(&cfg).unwrap();
    let tyres = |q: &str| -> Vec<String> {
        model.legs.iter().flat_map(|l| (0..l.wheels.len()).map(move |w| format!("gear.{}.wheel[{w}].tyre.{q}", l.name))).collect()
    };
    let (drag, fz) = (mean(&tyres("drag")), mean(&tyres("vertical_force")));
    assert!((drag / (-0.02 * fz) - 1.0).abs() < 2e-2, "Σ drag {drag} N against −s·ΣF_z {}", -0.02 * fz);
    let u = crate::common::column(&r, "aircraft.u");
    let y = crate::common::column(&r, "aircraft.y");
    assert!(u[k0..].iter().all(|v| v.abs() < 0.05), "creeps at {:?} m/s", u.last());
    assert!(y.last().unwrap().abs() < 1e-3, "drifts sideways {} m", y.last().unwrap());
}

/// What a ground start's legs carry between them: the whole aircraft's weight (the legs'
/// unsprung masses included) less the lift and the thrust's vertical share at the start
/// (a run recorded with `output.channels = ["all"]`).
fn carried_at_start(cfg: &Config, r: &crate::common::Ran) -> f64 {
    let model = assemble(cfg).unwrap();
    let unsprung: f64 = model.legs.iter().map(|l| l.axle.mass).sum();
    let weight = (model.airframe.mass() + unsprung) * G;
    let at_start = |n: &str| column(r, n)[0];
    weight - at_start("aircraft.lift") - at_start("aircraft.thrust") * at_start("aircraft.pitch").to_radians().sin()
}

/// The rough-runway load factors' common checks (runs recorded with `output.channels =
/// ["all"]`): the legs' static loads sum to what they carry at the start within 1e-6, the
/// smooth runway holds every leg's dynamic and least factors within `smooth` of 1, and
/// class A swings each by more than 2 % both ways.
fn check_rough_and_smooth_load_factors(cfg: &Config, rough: &crate::common::Ran, smooth: &crate::common::Ran, tolerance: f64) {
    let carried = carried_at_start(cfg, rough);
    let statics: f64 = ["nose", "left_main", "right_main"].iter().map(|l| rough.metric(&format!("{l}_static_vertical_load"))).sum();
    assert!((statics / carried - 1.0).abs() < 1e-6, "Σ static loads {statics} N against W − L − T·sin θ = {carried} N");
    for leg in ["nose", "left_main", "right_main"] {
        let f = |r: &crate::common::Ran, q: &str| r.metric(&format!("{leg}_{q}"));
        let (up, down) = (f(smooth, "dynamic_load_factor"), f(smooth, "min_load_factor"));
        assert!((up - 1.0).abs() < tolerance && (down - 1.0).abs() < tolerance, "{leg} on the smooth runway: {down} to {up}");
        let (up, down) = (f(rough, "dynamic_load_factor"), f(rough, "min_load_factor"));
        assert!(up > 1.02 && down < 0.98, "{leg} on class A: {down} to {up}");
    }
}

/// The shipped rough-runway case (CS/FAR 25.491), shortened to 8 s at 40 m/s: the same
/// seed gives the same bits; the class B profile (four times the PSD of class A, twice
/// its RMS height) shakes the CG and the cockpit harder than class A, and the smooth
/// runway not at all (RMS below 1e-3 g: the aircraft rolling level at a held speed);
/// rough ground raises the main gear's peak load over the smooth runway's.
#[test]
fn rough_runway_shakes_the_aircraft_by_its_roughness() {
    let o = ["scenario.duration=8", "scenario.window=6"];
    let rms = |r: &crate::common::Ran| (r.metric("cg_vertical_acceleration_rms"), r.metric("cockpit_vertical_acceleration_rms"));
    let a = run(&load("single_aisle_rough_runway", &o));
    let again = run(&load("single_aisle_rough_runway", &o));
    assert_eq!(a.metric("cockpit_vertical_acceleration_peak").to_bits(), again.metric("cockpit_vertical_acceleration_peak").to_bits());
    let runway = |f: &str| format!("runway={{ random = {{ psd_at_reference = {f}, seed = 2 }} }}");
    let b = run(&load("single_aisle_rough_runway", &[o[0], o[1], &runway("64e-6")]));
    let smooth = run(&load("single_aisle_rough_runway", &[o[0], o[1], "runway={ friction_scale = 1.0 }"]));
    let (ra, rb, rs) = (rms(&a), rms(&b), rms(&smooth));
    eprintln!("RMS (CG, cockpit): class A {ra:?}, class B {rb:?}, smooth {rs:?}");
    assert!(rb.0 > 1.3 * ra.0 && rb.1 > 1.3 * ra.1, "class B {rb:?}, class A {ra:?}");
    assert!(rs.0 < 1e-3 && rs.1 < 1e-3, "smooth {rs:?}");
    assert!(a.metric("left_main_peak_vertical_load") > 1.05 * smooth.metric("left_main_peak_vertical_load"));
}

/// The rough runways ship the strut friction's stick law ([strut_friction] law = "stick"):
/// over a rough runway the struts spend much of the roll stuck, and the oleo files'
/// regularised law (F_f = F_c·tanh(ṡ/v_r), v_r = 0.01 m/s) lets a strut that ideal
/// Coulomb friction would hold creep, which damps what a stuck strut passes on. Against
/// the ideal-stick limit — the regularised law at v_r = 1e-4 m/s under the Rosenbrock
/// method (rtol 1e-5, atol 1e-6: the law's slope there is a stiff mode near −10⁵ s⁻¹),
/// which 3e-4 m/s reproduces within 0.2 % (converged) — over 8 s at 40 m/s on class A,
/// every ride figure, load factor and stroke of the shipped cases is within 0.3 % (0.17 %
/// seen) on the single-aisle and on the wide-body, where the regularised law at 0.01 m/s
/// reads the single-aisle's CG RMS 2.3 % low and the cockpit's 1.2 %, the wide-body's 8 %
/// and 5 %, and its CG peak 10 %.
#[test]
fn rough_runway_ride_figures_are_those_of_ideal_stick() {
    let rosenbrock = "solver={method=\"rosenbrock\", rtol=1e-5, atol=1e-6}";
    let case = |name: &str, extra: &[&str]| {
        let o: Vec<&str> = ["scenario.duration=8", "scenario.window=6"].iter().chain(extra).copied().collect();
        run(&load(name, &o))
    };
    let limit = |name: &str, v: &str| case(name, &["strut_friction={law=\"regularised\"}", v, rosenbrock]);
    let ride = [
        "cg_vertical_acceleration_rms",
        "cg_vertical_acceleration_peak",
        "cockpit_vertical_acceleration_rms",
        "cockpit_vertical_acceleration_peak",
    ];
    let loads = [
        "left_main_dynamic_load_factor",
        "left_main_min_load_factor",
        "nose_dynamic_load_factor",
        "nose_min_load_factor",
        "left_main_max_stroke",
        "nose_max_stroke",
    ];
    let err = |r: &crate::common::Ran, to: &crate::common::Ran, m: &str| r.metric(m) / to.metric(m) - 1.0;
    // Per aircraft: whether to check the limit's convergence too, and how far low the
    // regularised law reads at least.
    let cases = [
        ("single_aisle_rough_runway", true, [("cg_vertical_acceleration_rms", 0.015), ("cockpit_vertical_acceleration_rms", 0.008)]),
        ("wide_body_rough_runway", false, [("cg_vertical_acceleration_rms", 0.06), ("cg_vertical_acceleration_peak", 0.06)]),
    ];
    for (name, converges, low) in cases {
        let reference = limit(name, "oleo.friction.regularisation_velocity=1e-4");
        let near = converges.then(|| limit(name, "oleo.friction.regularisation_velocity=3e-4"));
        let (shipped, regularised) = (case(name, &[]), case(name, &["strut_friction={law=\"regularised\"}"]));
        for m in ride.iter().chain(&loads) {
            let (e_stick, e_reg) = (err(&shipped, &reference, m), err(&regularised, &reference, m));
            eprintln!("{name} {m}: stick {:+.3} %, regularised 0.01 m/s {:+.3} %", 100.0 * e_stick, 100.0 * e_reg);
            if let Some(near) = &near {
                let e_near = err(near, &reference, m);
                assert!(e_near.abs() < 2e-3, "{name} {m}: 3e-4 m/s is {e_near:+.4} off 1e-4 m/s");
            }
            assert!(e_stick.abs() < 3e-3, "{name} {m}: the shipped stick law is {e_stick:+.4} off the limit");
        }
        for (m, low) in low {
            let e = err(&regularised, &reference, m);
            assert!(e < -low, "{name} {m}: the regularised law is {e:+.4} off the limit");
        }
    }
}

/// Each leg's dynamic load factors on the rough runway (its largest and least vertical
/// load over its static load at the start), 8 s at 40 m/s. The static loads carry the
/// aircraft: their sum is the weight less the lift and the thrust's vertical share at the
/// start, within 1e-6 (the trimmed ground start is at rest vertically: the ground's
/// vertical reactions and the air's forces are all there is). On the smooth runway the
/// aircraft rolls level, so both factors of every leg are 1 within 2e-3; on class A the
/// nose, the lighter leg on the longer lever, swings further than the mains, and the
/// largest factor is each leg's `peak_vertical_load` over its static load, bit for bit. A
/// straight run's turn radius is infinite.
#[test]
fn rough_runway_leg_load_factors_are_the_loads_over_their_static_share() {
    let o = ["scenario.duration=8", "scenario.window=6", "output.channels=[\"all\"]"];
    let cfg = load("single_aisle_rough_runway", &o);
    let rough = run(&cfg);
    let smooth = run(&load("single_aisle_rough_runway", &[o[0], o[1], "runway={ friction_scale = 1.0 }"]));
    check_rough_and_smooth_load_factors(&cfg, &rough, &smooth, 2e-3);
    for leg in ["nose", "left_main", "right_main"] {
        let f = |q: &str| rough.metric(&format!("{leg}_{q}"));
        let (up, peak) = (f("dynamic_load_factor"), f("peak_vertical_load") / f("static_vertical_load"));
        assert_eq!(up.to_bits(), peak.to_bits(), "{leg}: {up} against {peak}");
    }
    // Straight: the turn's radius is infinite, not the 10¹⁷ m of a roundoff turn rate.
    assert!(rough.metric("turn_radius").is_infinite() && smooth.metric("turn_radius").is_infinite());
    let swing = |l: &str| rough.metric(&format!("{l}_dynamic_load_factor")) - rough.metric(&format!("{l}_min_load_factor"));
    assert!(swing("nose") > swing("left_main"), "nose {} against main {}", swing("nose"), swing("left_main"));
}

/// The ground start trims with its legs at different heights. A left main attached
/// 0.15 m higher than its twin (its tyres 0.15 m clear of the runway when the others
/// touch) used to start in the air — every axle was pushed up its strut by the same 0.2 m,
/// so any leg more than 5 cm clear started hanging and the trim's Jacobian was singular;
/// now each axle starts with its tyres 5 cm deflected, and the start trims with every leg
/// loaded and the static loads carrying W − L − T·sin θ within 1e-6, the raised leg the
/// more extended strut. A leg 0.92 m clear, which no strut can reach, is named in the
/// error with its clearance, not left as a singular Jacobian.
#[test]
fn a_ground_start_trims_with_a_leg_set_higher_and_names_one_that_cannot_reach() {
    let o = ["scenario.duration=0.2", "scenario.window=0.1", "runway={ friction_scale = 1.0 }", "output.channels=[\"all\"]"];
    let raised = |z: f64| format!("gear.left_main.attachment=[-17.493, -3.668, {z}]");
    let z = 1.122 - 0.15;
    let cfg = load("single_aisle_rough_runway", &[&o[..], &[raised(z).as_str()]].concat());
    let r = run(&cfg);
    let carried = carried_at_start(&cfg, &r);
    let at_start = |n: &str| crate::common::column(&r, n)[0];
    let statics: Vec<f64> = ["nose", "left_main", "right_main"].iter().map(|l| r.metric(&format!("{l}_static_vertical_load"))).collect();
    assert!(statics.iter().all(|&f| f > 1e4), "every leg carries the aircraft: {statics:?}");
    let sum: f64 = statics.iter().sum();
    assert!((sum / carried - 1.0).abs() < 1e-6, "Σ static loads {sum} N against {carried} N");
    let (left, right) = (at_start("gear.left_main.oleo.stroke"), at_start("gear.right_main.oleo.stroke"));
    assert!(left < right - 0.05, "the raised leg's strut extends: stroke {left} m against {right} m");

    let bad = load("single_aisle_rough_runway", &[&o[..], &[raised(0.2).as_str()]].concat());
    let model = assemble(&bad).unwrap();
    let mut sim = Sim::new(model.clone());
    let err = match &bad.scenario {
        ScenarioSpec::Taxi(s) => s.initial_state(&mut sim).map(|_| ()).unwrap_err().to_string(),
        other => panic!("a taxi configuration, not {other:?}"),
    };
    assert!(err.contains("gear.left_main's tyres hang 0.92") && err.contains("gear.left_main.attachment"), "{err}");
}

/// A run ends at its duration whatever the duration: the taxi's autothrottle samples
/// every 50 ms, and its instants were a running sum of the period that fell a hair short
/// of the end (3.999999999999994 s for a 4 s run), leaving the integrator an interval of
/// 6e-15 s it refused as a step too small: five of the six rough-runway runs here ended
/// `diverged` before the fix (all but 2 s at 40 m/s). Now each completes at its end.
#[test]
fn runs_on_a_sampled_grid_end_at_their_duration() {
    for (speed, duration) in [(70.0, 3.0), (70.0, 4.0), (70.0, 5.0), (40.0, 2.0), (40.0, 4.0), (40.0, 5.0)] {
        let o = [format!("scenario.speed={speed}"), format!("scenario.duration={duration}"), "scenario.window=1".to_string()];
        let o: Vec<&str> = o.iter().map(String::as_str).collect();
        let r = run(&load("single_aisle_rough_runway", &o));
        assert_eq!(r.result.outcome.status, RunStatus::Completed, "{speed} m/s for {duration} s");
        assert_eq!(r.result.outcome.final_time, duration, "{speed} m/s for {duration} s");
    }
}

/// A measured profile is the profile it samples: a (1 − cos) bump 10 m long and 30 mm high
/// written as a CSV every 0.25 m (one track for every gear line) and read through a runway
/// file beside it gives the same peak leg loads and load factors as the analytic bump,
/// within 0.1 % (the cubic interpolation between samples; 1e-6 found), for the aircraft
/// rolling over it at 20 m/s, integrated at rtol 1e-7 and atol 1e-8 (at the shipped
/// tolerances the two runs' different steps alone move the cockpit's peak by 0.1 %).
#[test]
fn measured_profile_is_the_bump_it_samples() {
    let dir = tempfile::tempdir().unwrap();
    let (start, length, height) = (120.0, 10.0, 0.03);
    let mut csv = String::from("# a sampled (1 - cos) bump\ndistance,elevation\n");
    for k in 0..=1200 {
        let x = k as f64 * 0.25;
        csv.push_str(&format!("{x},{}\n", one_minus_cos(x, start, length, height)));
    }
    std::fs::write(dir.path().join("bump.csv"), csv).unwrap();
    std::fs::write(dir.path().join("measured.toml"), "friction_scale = 1.0\n[measured]\nfile = \"bump.csv\"\n").unwrap();
    std::fs::write(
        dir.path().join("analytic.toml"),
        format!("friction_scale = 1.0\n[[bumps]]\nstart = {start}\nlength = {length}\nheight = {height}\n"),
    )
    .unwrap();
    let ran = |runway: &str| {
        let o = ["scenario.speed=20", "scenario.duration=8", "scenario.window=7", "solver.rtol=1e-7", "solver.atol=1e-8"];
        run(&load_on_runway("single_aisle_rough_runway", &dir.path().join(runway), dir.path(), &o).unwrap_or_else(|e| panic!("{e}")))
    };
    let (m, a) = (ran("measured.toml"), ran("analytic.toml"));
    for name in
        ["nose_peak_vertical_load", "left_main_peak_vertical_load", "cg_vertical_acceleration_peak", "cockpit_vertical_acceleration_peak"]
    {
        let (x, y) = (m.metric(name), a.metric(name));
        assert!((x / y - 1.0).abs() < 1e-3, "{name}: measured {x}, analytic {y}");
    }
    assert!(a.metric("cockpit_vertical_acceleration_peak") > 0.02, "the bump is felt: {}", a.metric("cockpit_vertical_acceleration_peak"));
}

/// A measured profile whose tracks differ either side of the centreline rolls the
/// aircraft, which is what the 6-DOF rough-runway file is for: a (1 − cos) bump 10 m long
/// and 30 mm high under the left gear line's track only (CSV columns `bump` and `flat`
/// under the mains' lines, y = ∓3.668 m), crossed at 20 m/s by the shipped 6-DOF single-aisle
/// (rtol 1e-7, atol 1e-8), loads the left main harder than the right (its peak vertical
/// load over the right's peak: more than 3 %) and rolls the aircraft away from it, right
/// wing down (its roll angle past +0.1°, three times any swing back; 0.20° and −0.03°
/// found); the same bump under both tracks loads the mains alike (within 1e-6) with the
/// roll at rest (below 1e-6°). The 3-DOF file refuses the two-track profile
/// (`config_errors`).
#[test]
fn a_profile_that_differs_across_rolls_the_six_dof_aircraft() {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("distance,bump,flat\n");
    for k in 0..=1200 {
        let x = k as f64 * 0.25;
        csv.push_str(&format!("{x},{},0\n", one_minus_cos(x, 120.0, 10.0, 0.03)));
    }
    std::fs::write(dir.path().join("two_tracks.csv"), csv).unwrap();
    // The runway with the given columns under the left and the right gear line.
    let ran = |name: &str, left: &str, right: &str| {
        let runway = dir.path().join(name);
        let tracks = format!("[{{ column = \"{left}\", y = -3.668 }}, {{ column = \"{right}\", y = 3.668 }}]");
        std::fs::write(&runway, format!("friction_scale = 1.0\n[measured]\nfile = \"two_tracks.csv\"\ntracks = {tracks}\n")).unwrap();
        let o = [
            "scenario.speed=20",
            "scenario.duration=8",
            "scenario.window=7",
            "solver.rtol=1e-7",
            "solver.atol=1e-8",
            "output.channels=[\"aircraft.roll\"]",
        ];
        let r = run(&load_on_runway("single_aisle_rough_runway_6dof", &runway, dir.path(), &o).unwrap_or_else(|e| panic!("{e}")));
        let roll = column(&r, "aircraft.roll");
        let range = (roll.iter().fold(f64::INFINITY, |a, &b| a.min(b)), roll.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b)));
        (r.metric("left_main_peak_vertical_load"), r.metric("right_main_peak_vertical_load"), range)
    };
    let (l1, r1, (lo, hi)) = ran("one_side.toml", "bump", "flat");
    eprintln!("one-sided bump: mains {l1} and {r1} N, roll {lo}° to {hi}°");
    assert!(l1 > 1.03 * r1, "one-sided bump: left main {l1} N against right {r1} N");
    assert!(hi > 0.1 && hi > 3.0 * lo.abs(), "one-sided bump: roll {lo}° to {hi}°");
    let (l2, r2, (lo, hi)) = ran("both_sides.toml", "bump", "bump");
    assert!((l2 / r2 - 1.0).abs() < 1e-6, "bump under both: left main {l2} N against right {r2} N");
    assert!(lo.abs() < 1e-6 && hi.abs() < 1e-6, "bump under both: roll {lo}° to {hi}°");
}

/// The contact functions read the runway once per wheel centre (`Model::tyre_deflections`):
/// at the trimmed ground start of the wide-body on class A — its bogies' fore and aft axles
/// on different ground, its nose's twins on one axle — and of the single-aisle, every
/// wheel's deflection is its own `Model::tyre_deflection`, bit for bit, and a bogie's two
/// axles read different ground.
#[test]
fn tyre_deflections_read_the_runway_under_each_wheel_centre() {
    for name in ["wide_body_rough_runway", "single_aisle_rough_runway"] {
        let cfg = load(name, &["scenario.duration=1", "scenario.window=0.5"]);
        let model = assemble(&cfg).unwrap();
        let mut sim = Sim::new(model.clone());
        let ScenarioSpec::Taxi(s) = &cfg.scenario else { unreachable!() };
        let (mut x, _) = s.initial_state(&mut sim).unwrap();
        // 500 m down the runway, where the profile is rough under every axle.
        x[model.airframe_offset] += 500.0;
        for leg in &model.legs {
            x[leg.axle_offset] += 500.0;
        }
        let body = model.airframe.motion(&x[model.airframe_offset..]);
        for leg in &model.legs {
            let kin = model.leg_kinematics(leg, &body, &x);
            let mut each = Vec::new();
            model.tyre_deflections(leg, &body, &kin, &x, |d| each.push(d));
            let one: Vec<f64> = leg.wheels.iter().map(|w| model.tyre_deflection(leg, w, &body, &kin, &x)).collect();
            assert_eq!(
                each.iter().map(|d| d.to_bits()).collect::<Vec<_>>(),
                one.iter().map(|d| d.to_bits()).collect::<Vec<_>>(),
                "{name} {}",
                leg.name
            );
            if leg.bogie.is_some() {
                assert_ne!(each.first(), each.last(), "{name} {}: a bogie's axles on one patch of ground", leg.name);
            }
        }
    }
}

/// The height of a (1 − cos) bump `length` long and `height` high from `start`, at x.
fn one_minus_cos(x: f64, start: f64, length: f64, height: f64) -> f64 {
    let r = x - start;
    if r > 0.0 && r < length {
        0.5 * height * (1.0 - (std::f64::consts::TAU * r / length).cos())
    } else {
        0.0
    }
}

/// The shipped take-off: released at full thrust, rotated at V_R = 70 m/s, the aircraft
/// lifts off above V_R and where its lift carries it — at the instant the last tyre leaves
/// the runway the lift and the thrust's vertical part, (L + T·sin θ), are the whole
/// aircraft's weight (the airframe's and the unsprung masses) within 3 % (statics in the
/// vertical: the gear carries nothing and the rotation is slow; 2.7 % found, the load
/// factor 0.973 there). It clears its tail and reaches the screen height after lift-off;
/// a harder rotation (−0.35 rad of elevator against −0.25) lifts off sooner and slower
/// with less tail clearance (here a strike, −0.06 m). The energy ledger closes.
#[test]
fn takeoff_lifts_off_where_lift_carries_the_weight() {
    let cfg = load("single_aisle_takeoff", &["output.every=1", "output.channels=[\"all\"]"]);
    let r = run(&cfg);
    assert!(r.energy_balance_error < 1e-5, "{:e}", r.energy_balance_error);
    let (vlof, xlof) = (r.metric("liftoff_speed"), r.metric("liftoff_distance"));
    assert!(vlof > 70.0 && (1000.0..2200.0).contains(&xlof), "lift-off at {vlof} m/s, {xlof} m");
    assert!(
        r.metric("screen_distance") > xlof && r.metric("min_tail_clearance") > 0.0,
        "screen {}, tail {}",
        r.metric("screen_distance"),
        r.metric("min_tail_clearance")
    );
    let t = crate::common::column(&r, "time");
    let k = t.iter().position(|&x| x >= r.metric("liftoff_time")).unwrap();
    let model = assemble(&cfg).unwrap();
    let unsprung: f64 = model.legs.iter().map(|l| l.axle.mass).sum();
    let weight = (model.airframe.mass() + unsprung) * G;
    let col = |n: &str| crate::common::column(&r, n)[k];
    let carried = col("aircraft.lift") + col("aircraft.thrust") * col("aircraft.pitch").to_radians().sin();
    assert!((carried / weight - 1.0).abs() < 3e-2, "L + T·sin θ = {carried} N against the weight {weight} N");
    let hard = run(&load("single_aisle_takeoff", &["scenario.rotation_elevator=-0.35"]));
    let (xh, vh, th) = (hard.metric("liftoff_distance"), hard.metric("liftoff_speed"), hard.metric("min_tail_clearance"));
    assert!(xh < xlof && vh < vlof && th < r.metric("min_tail_clearance"), "harder rotation: {xh} m at {vh} m/s, tail {th} m");
    // Airborne, every leg's least load factor is zero.
    for leg in ["nose", "left_main", "right_main"] {
        assert_eq!(r.metric(&format!("{leg}_min_load_factor")), 0.0, "{leg}");
    }
}

/// The shipped rejected take-off: accelerated at full thrust to V₁ = 65 m/s, then an
/// engine failure, the other engine to idle, spoilers and 10 MPa on the main brakes, to a
/// stop. It stops (below 0.25 m/s) without
/// lifting off; the four brakes together absorb most, not all, of the kinetic energy at
/// V₁ — between 60 % and 100 % of ½·m·V₁² (aerodynamic and spoiler drag, rolling
/// resistance and the thrust's spool-down take the rest); both sides' brakes alike; the
/// ledger closes. The mean deceleration is the run's highest speed (V₁ and the spool-down)
/// less the final one over the time between, read off the time history to 1e-9 (not the
/// speed at the brake release, which gave 0.01 m/s²); the braked roll pitches the load
/// onto the nose gear, whose peak is more than twice its share at the release (4.0 times:
/// the take-off thrust's pitching moment lightens it there), and its dynamic load factor
/// is that peak over that share, bit for bit.
#[test]
fn rejected_takeoff_stops_on_its_brakes() {
    let cfg = load("single_aisle_rto", &["output.every=1"]);
    let r = run(&cfg);
    assert!(r.energy_balance_error < 1e-5, "{:e}", r.energy_balance_error);
    assert!(
        r.metric("final_speed") <= 0.25 && r.metric("liftoff_time").is_nan(),
        "final speed {}, lift-off {}",
        r.metric("final_speed"),
        r.metric("liftoff_time")
    );
    let model = assemble(&cfg).unwrap();
    let mass = model.airframe.mass() + model.legs.iter().map(|l| l.axle.mass).sum::<f64>();
    let kinetic = 0.5 * mass * 65.0 * 65.0;
    let (left, right) = (r.metric("left_main_brake_energy"), r.metric("right_main_brake_energy"));
    let absorbed = 2.0 * (left + right);
    assert!((0.6..1.0).contains(&(absorbed / kinetic)), "brakes {absorbed} J of {kinetic} J");
    assert!((left / right - 1.0).abs() < 1e-6, "left {left}, right {right}");
    assert!(r.metric("stopping_distance") > 1000.0, "{}", r.metric("stopping_distance"));
    let (t, u) = (crate::common::column(&r, "time"), crate::common::column(&r, "aircraft.u"));
    let k = (0..u.len()).fold(0, |k, i| if u[i] > u[k] { i } else { k });
    let (n, decel) = (u.len() - 1, r.metric("mean_deceleration"));
    let expect = (u[k] - u[n]) / (t[n] - t[k]);
    assert!(u[k] > 64.0 && (decel / expect - 1.0).abs() < 1e-9, "{decel} m/s² against {expect} from {} m/s at {} s", u[k], t[k]);
    assert!((2.0..0.5 * G).contains(&decel), "{decel} m/s²");
    let nose = r.metric("nose_dynamic_load_factor");
    assert!(nose > 2.0, "nose load factor {nose}");
    assert_eq!(nose.to_bits(), (r.metric("nose_peak_vertical_load") / r.metric("nose_static_vertical_load")).to_bits());
    let line = r.summary_lines.iter().find(|l| l.trim_start().starts_with("gear.nose: ")).expect("the nose gear's load line");
    assert!(line.contains(&format!("{nose:.3} times its static")), "{line}");
}

/// A runway whose measured profile names a CSV that is not there is refused when the
/// configuration is read, naming the runway file, the field and the missing file; a CSV
/// with a bad row is refused naming the CSV's row.
#[test]
fn measured_profile_file_errors_name_the_file_and_row() {
    let dir = tempfile::tempdir().unwrap();
    let try_runway = |runway: &str| {
        let p = dir.path().join("runway.toml");
        std::fs::write(&p, runway).unwrap();
        load_on_runway("single_aisle_rough_runway", &p, dir.path(), &[]).err().map(|e| e.to_string()).unwrap_or_default()
    };
    let e = try_runway("friction_scale = 1.0\n[measured]\nfile = \"nope.csv\"\n");
    assert!(e.contains("runway.toml") && e.contains("measured.file") && e.contains("nope.csv"), "{e}");
    std::fs::write(dir.path().join("bad.csv"), "distance,h\n0,0\n2,0.01\n1,0\n").unwrap();
    let e = try_runway("friction_scale = 1.0\n[measured]\nfile = \"bad.csv\"\n");
    assert!(e.contains("bad.csv row 4") && e.contains("must increase"), "{e}");
}

/// The rejected take-off with the pilot's recognition time: 1 s between V₁ and the
/// throttles, spoilers and brakes lengthens the accelerate–stop distance by more than
/// the distance rolled in that second, V₁·1 s = 65 m, and by less than 1.6 times it: the
/// aircraft still accelerates on its live engine and brakes from the higher speed (83 m
/// seen); reverse thrust on the live engine then shortens it again (by 84 m).
#[test]
fn rejected_takeoff_pays_for_the_pilot_delay_and_reverse_helps() {
    let base = run(&load("single_aisle_rto", &[]));
    let late = run(&load("single_aisle_rto", &["scenario.pilot_delay=1.0"]));
    let reversed = run(&load("single_aisle_rto", &["scenario.pilot_delay=1.0", "scenario.reverse=1.0"]));
    let (d0, d1, d2) = (base.metric("stopping_distance"), late.metric("stopping_distance"), reversed.metric("stopping_distance"));
    let extra = d1 - d0;
    assert!((65.0..1.6 * 65.0).contains(&extra), "the delay added {extra} m ({d0} → {d1})");
    assert!(d2 < d1 - 5.0, "reverse: {d2} m against {d1} m");
    assert!(reversed.energy_balance_error < 1e-5, "{:e}", reversed.energy_balance_error);
}

/// VMCG (CS 25.149(e)) on the 6-DOF single-aisle aircraft: the left engine failing at
/// V_EF with the pilot on the rudder after 1 s. The largest lateral deviation falls as
/// V_EF rises (the rudder's moment grows with V² while the engine's yaw does not) and is
/// within the rule's 30 ft at the shipped 55 m/s; with the rudder jammed (travel
/// 0.0001 rad) the aircraft leaves the runway; the nose-wheel steering, where allowed,
/// takes some of the deviation off; the ledger closes.
#[test]
fn vmcg_deviation_falls_with_speed_and_needs_the_rudder() {
    let dev = |o: &[&str]| {
        let r = run(&load("single_aisle_vmcg", o));
        assert!(r.energy_balance_error < 1e-5, "{o:?}: {:e}", r.energy_balance_error);
        r.metric("max_lateral_deviation")
    };
    let (d42, d55, d65) = (dev(&["scenario.engine_failure_speed=42"]), dev(&[]), dev(&["scenario.engine_failure_speed=65"]));
    assert!(d42 > d55 && d55 > d65 && d55 < gearsim::record::VMCG_DEVIATION_LIMIT, "{d42} m at 42 m/s, {d55} at 55, {d65} at 65");
    let jammed = dev(&["scenario.directional.rudder_limit=0.0001"]);
    assert!(jammed > 5.0 * gearsim::record::VMCG_DEVIATION_LIMIT, "rudder jammed: {jammed} m");
    let steered = dev(&["scenario.engine_failure_speed=42", "scenario.directional.nosewheel_steering=true"]);
    assert!(steered < d42, "steering: {steered} m against {d42} m");
}

/// Tip-up at the release of the single-aisle take-off (thrust at idle, so only the weight
/// loads the gear): moving the CG aft unloads the nose gear by the lever rule — its share
/// (x_cg − x_m)/(x_n − x_m) of the load, with x_n, x_m the nose and main axles' x, within
/// 1 % of the weight — and shrinks the tip-back angle atan((x_cg − x_m)/h_cg) toward zero;
/// with the CG behind the main gear there is no standing attitude, and the case is refused
/// by its trim rather than run.
#[test]
fn aft_cg_unloads_the_nose_until_the_aircraft_tips() {
    let mut last = (f64::INFINITY, f64::INFINITY);
    for dx in [0.0, -0.4, -0.7] {
        let cg = format!("aircraft.cg=[{}, 0.0, 0.907]", -16.680 + dx);
        let r = run(&load("single_aisle_takeoff", &[&cg, "scenario.throttle=0.0", "scenario.duration=1.0"]));
        let (share, angle) = (r.metric("release_nose_load_fraction"), r.metric("tip_back_angle"));
        let m = &r.model;
        let x = &r.initial_state;
        let ax = |name: &str| {
            let l = m.legs.iter().find(|l| l.name == name).unwrap();
            l.axle.motion(&x[l.axle_offset..]).0
        };
        let (n, mn) = (ax("nose"), ax("left_main"));
        let body = m.airframe.motion(&x[m.airframe_offset..]);
        let lever = (body.position.x - mn.x) / (n.x - mn.x);
        assert!((share - lever).abs() < 0.01, "CG {dx:+} m: nose share {share} against the lever rule {lever}");
        let tip = ((body.position.x - mn.x) / -body.position.z).atan().to_degrees();
        assert!((angle - tip).abs() < 1e-9 && angle > 0.0, "CG {dx:+} m: tip-back angle {angle}° against {tip}°");
        assert!(share < last.0 && angle < last.1, "CG {dx:+} m: {share}, {angle}° after {last:?}");
        last = (share, angle);
    }
    let cfg = load("single_aisle_takeoff", &["aircraft.cg=[-17.8, 0.0, 0.907]", "scenario.throttle=0.0", "scenario.duration=1.0"]);
    let e = gearsim::scenario::run_case(&cfg, None::<&mut gearsim::record::History>, &mut Quiet)
        .err()
        .expect("a CG behind the mains has no standing trim");
    assert!(e.to_string().contains("trim"), "{e}");
}

/// The shipped rolled landing's Dormand–Prince steps are held, for the four seconds the
/// nose is in the air, at the stability limit of the nose leg on its extension stop and of
/// the mains on their strut friction (|λ| ≈ 850 and 1 000 s⁻¹). The step is not grown
/// straight after a rejection (the rule of Hairer's `dopri5.f`), so the evaluations stay
/// within 20 % over the six an accepted step takes: 12 895 in 1 848 steps at the shipped
/// atol 1e-5 (15 031 in 2 136 at the default 1e-8); growing at once again after a
/// rejection took 15 871 in 2 138 at 1e-8 (24 % over, 504 rejections against 366).
#[test]
fn stability_limited_touchdown_steps_are_rarely_rejected() {
    let r = run(&load("single_aisle_rolled_landing_3p05", &[]));
    let (steps, evals) = (r.result.outcome.steps, r.result.outcome.evaluations);
    assert!(steps > 1500, "stability-limited: {steps} steps");
    assert!(evals * 5 < steps * 6 * 6, "{evals} evaluations in {steps} steps");
}

/// A ground start at speed rolls freely from its first instant: the ground trim sets every
/// wheel's spin and longitudinal slip steady. The shipped 6-DOF single-aisle aircraft at
/// 40 m/s on the dry runway (the taxi-turn configuration, not steered): at t = 0 each
/// tyre's drag is its rolling resistance c_rr·F_z within 0.1 % — the free wheel's spin
/// equilibrium, drag·R_l = c_rr·F_z·R_l (Pacejka's wheel equation with the rolling
/// moment) — and over the first 0.5 s it stays within 1 % of it. Started at V/R₀ with no
/// slip, as before the trim held the wheels, they spun up through a drag of 7.4 times the
/// rolling drag on the mains in the first 10 ms, which a rough-runway case then reported
/// as its peak drag load. The summary calls the unsteered run straight (no turn radius of
/// 10¹⁸ m) and lists every leg's peak loads.
#[test]
fn a_ground_start_rolls_freely_from_its_first_instant() {
    let cfg = load(
        "single_aisle_taxi_turn",
        &[
            "scenario.steering=0",
            "scenario.speed=40",
            "scenario.duration=0.5",
            "scenario.window=0.4",
            "output.every=1",
            "output.channels=[\"all\"]",
        ],
    );
    let r = run(&cfg);
    let t = column(&r, "time");
    assert_eq!(t[0], 0.0);
    for leg in &cfg.system.legs {
        for (w, (tyre, _)) in leg.wheels.iter().enumerate() {
            let p = format!("gear.{}.wheel[{w}].tyre.", leg.name);
            let (fx, fz) = (column(&r, &format!("{p}drag")), column(&r, &format!("{p}vertical_force")));
            let c_rr = tyre.longitudinal.rolling_resistance;
            assert!(c_rr > 0.0 && fz[0] > 1e4, "{p}: c_rr {c_rr}, F_z {}", fz[0]);
            let ratio0 = fx[0] / (c_rr * fz[0]);
            assert!((ratio0 - 1.0).abs() < 1e-3, "{p}: drag {} at t = 0 against c_rr·F_z {}", fx[0], c_rr * fz[0]);
            for k in 0..t.len() {
                let ratio = fx[k] / (c_rr * fz[k]);
                assert!((ratio - 1.0).abs() < 1e-2, "{p}: drag {} at t = {} against c_rr·F_z {}", fx[k], t[k], c_rr * fz[k]);
            }
        }
    }
    let lines = &r.summary_lines;
    assert!(lines.iter().any(|l| l.starts_with("straight run at ")), "{lines:?}");
    assert!(!lines.iter().any(|l| l.contains("radius")), "{lines:?}");
    for leg in &cfg.system.legs {
        assert!(lines.iter().any(|l| l.trim_start().starts_with(&format!("gear.{}: peak vertical load", leg.name))), "{lines:?}");
    }
}

/// A symmetric aircraft over a profile that is one track, the same under every gear line,
/// keeps its lateral freedoms at rest, so the 3-DOF airframe's straight roll (the taxi on
/// a `longitudinal` aircraft) gives the 6-DOF one's rough-runway figures: why the shipped
/// single-aisle rough runway is the 3-DOF case. The two shipped files,
/// `single_aisle_rough_runway` and `single_aisle_rough_runway_6dof` (the same gear, with
/// the 6-DOF aircraft file of the same JSBSim data — mass, CG, pitch inertia and
/// aerodynamics alike — and the steered nose), 4 s at 70 m/s on the class A profile, both
/// at rtol 1e-8 and atol 1e-10 (the integration error out of the comparison): every leg's
/// peak vertical and drag loads, load factors, stroke and tyre deflection and the CG's and
/// cockpit's RMS and peak accelerations agree within 0.05 % (the full 2 km: 0.02 %, the
/// largest the mains' tyre deflection, which the 6-DOF twin wheels' spacing along the axle
/// changes by microns). The 3-DOF side loads are zero, and the turn is straight.
#[test]
fn a_three_dof_straight_roll_gives_the_six_dof_rough_runway_figures() {
    let o = ["scenario.speed=70", "scenario.duration=4", "scenario.window=3", "solver.rtol=1e-8", "solver.atol=1e-10"];
    let six = run(&load("single_aisle_rough_runway_6dof", &o));
    let cfg = load("single_aisle_rough_runway", &o);
    assert_eq!(assemble(&cfg).unwrap().airframe.lateral_velocity_index(), None);
    assert!(assemble(&load("single_aisle_rough_runway_6dof", &o)).unwrap().airframe.lateral_velocity_index().is_some());
    let three = run(&cfg);
    let mut compared = 0;
    for leg in ["nose", "left_main", "right_main"] {
        for q in ["peak_vertical_load", "peak_drag_load", "dynamic_load_factor", "min_load_factor", "max_stroke", "max_tyre_deflection"] {
            let name = format!("{leg}_{q}");
            let (a, b) = (six.metric(&name), three.metric(&name));
            assert!((b / a - 1.0).abs() < 5e-4, "{name}: 3-DOF {b} against 6-DOF {a}");
            compared += 1;
        }
        assert_eq!(three.metric(&format!("{leg}_mean_side_load")), 0.0);
    }
    for q in [
        "cg_vertical_acceleration_rms",
        "cg_vertical_acceleration_peak",
        "cockpit_vertical_acceleration_rms",
        "cockpit_vertical_acceleration_peak",
    ] {
        let (a, b) = (six.metric(q), three.metric(q));
        assert!((b / a - 1.0).abs() < 5e-4, "{q}: 3-DOF {b} against 6-DOF {a}");
        compared += 1;
    }
    assert_eq!(compared, 22);
    assert!(three.metric("turn_radius").is_infinite() && three.metric("turn_lateral_acceleration") == 0.0);
}

/// The wide-body (3-DOF, four-wheel bogie mains with pitch trimmers) over the shipped
/// rough runway, 6 s at 40 m/s: the ground start's static leg loads carry the aircraft
/// (their sum is W − L − T·sin θ within 1e-6); on the smooth runway every leg's load
/// factors stay within 5e-3 of 1 (the nose's least is 0.997 as the roll settles from its
/// start) and the bogies hold their pitch within 0.01°, where class A swings every leg's
/// load by more than 2 % each way and the bogies' pitch by more than 0.3° (0.94°); and
/// both axles of a bogie carry load throughout.
#[test]
fn the_wide_body_rolls_its_bogies_over_the_rough_runway() {
    let o = ["scenario.duration=6", "scenario.window=5", "output.channels=[\"all\"]"];
    let cfg = load("wide_body_rough_runway", &o);
    let rough = run(&cfg);
    let smooth = run(&load("wide_body_rough_runway", &[o[0], o[1], o[2], "runway={ friction_scale = 1.0 }"]));
    check_rough_and_smooth_load_factors(&cfg, &rough, &smooth, 5e-3);
    let swing = |r: &crate::common::Ran| {
        let p = column(r, "gear.left_main.bogie.pitch");
        let k0 = p.len() / 6;
        p[k0..].iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b)) - p[k0..].iter().fold(f64::INFINITY, |a, &b| a.min(b))
    };
    let (s_rough, s_smooth) = (swing(&rough), swing(&smooth));
    assert!(
        s_smooth < 1e-2f64.to_radians() && s_rough > 0.3f64.to_radians(),
        "bogie pitch swing {s_smooth} rad smooth, {s_rough} rad rough"
    );
    for k in 0..2 {
        let a = column(&rough, &format!("gear.left_main.bogie.axle[{k}].vertical_load"));
        assert!(a.iter().all(|&f| f > 1e5), "axle {k} least load {} N", a.iter().fold(f64::INFINITY, |x, &y| x.min(y)));
    }
}

/// Listens to nothing but asks for every row between a step's ends (the default).
struct EveryRow;
impl gearsim::record::Recorder for EveryRow {
    fn begin(&mut self, _: &[gearsim::system::Channel]) {}
    fn record(&mut self, _: f64, _: &[f64]) {}
}

/// The rough runway's rows between a step's ends (`rows_per_step = 3`) are computed only
/// where a peak could rise there (`Recorder::needs_between`), and the peaks are those of
/// the rows at every step to the bit: the shipped single-aisle case, 6 s at 70 m/s on
/// class A, against the same run with a recorder that asks for every step's rows. Every
/// peak load, load factor, stroke, tyre deflection and ride peak is the same bits; the
/// ride RMS, which integrates the rows it gets, within 0.3 % (0.25 % seen: a segment after
/// a strut's friction has switched starts with straight lines between its first rows);
/// the integration itself is untouched (the same steps and final state), and the rows
/// between cost at most half their evaluations at every step (a fifth over the 2 km:
/// 15 900 fewer evaluations of 89 000).
#[test]
fn rows_between_are_taken_where_a_peak_could_rise_with_the_same_peaks() {
    let cfg = load("single_aisle_rough_runway", &["scenario.speed=70", "scenario.duration=6", "scenario.window=5"]);
    let ScenarioSpec::Taxi(s) = &cfg.scenario else { unreachable!() };
    let model = assemble(&cfg).unwrap();
    use gearsim::scenario::MetricSet;
    let go = |every: bool| {
        let mut sim = Sim::new(model.clone());
        let mut metrics = s.metrics(&model);
        let channels = gearsim::scenario::run::select_channels(&model, &metrics.required_channels(), &cfg.path).unwrap();
        let (x0, _) = s.initial_state(&mut sim).unwrap();
        let out = if every {
            simulate(&mut sim, &x0, 0.0, s.duration(), &cfg.solver, &channels, &mut (&mut metrics, EveryRow), &mut Quiet)
        } else {
            simulate(&mut sim, &x0, 0.0, s.duration(), &cfg.solver, &channels, &mut metrics, &mut Quiet)
        };
        assert_eq!(out.status, RunStatus::Completed);
        let names: Vec<String> = metrics.catalogue().into_iter().map(|(n, _)| n).collect();
        (out, names.into_iter().zip(metrics.values()).collect::<std::collections::HashMap<_, _>>())
    };
    let (all, m_all) = go(true);
    let (few, m_few) = go(false);
    assert_eq!(all.steps, few.steps);
    assert!(all.final_state.iter().zip(&few.final_state).all(|(a, b)| a.to_bits() == b.to_bits()));
    // Two rows between a step's ends, one evaluation each: at least 40 % of them saved.
    let saved = all.evaluations - few.evaluations;
    assert!(saved as f64 > 0.5 * (2 * all.steps) as f64, "{saved} fewer of {} evaluations, {} steps", all.evaluations, all.steps);
    let mut peaks = 0;
    for (name, a) in &m_all {
        let b = m_few[name];
        let peak = [
            "peak_vertical_load",
            "peak_drag_load",
            "load_factor",
            "max_stroke",
            "max_tyre_deflection",
            "peak_strut_force",
            "acceleration_peak",
            "spin_up_load",
            "spring_back_load",
        ]
        .iter()
        .any(|q| name.contains(q));
        if peak {
            assert_eq!(a.to_bits(), b.to_bits(), "{name}: {a} at every step's rows, {b} where a peak could rise");
            peaks += 1;
        } else if name.contains("acceleration_rms") {
            assert!((b / a - 1.0).abs() < 3e-3, "{name}: {a} against {b}");
        }
    }
    assert!(peaks >= 30, "{peaks} peaks compared");
}
