//! Braking: the constant-torque stop against its closed form, the energy ledger with the
//! brakes' heat, lock-up without anti-skid, and the brake's stiction.

use gearsim::config::Config;

use crate::common::{column, root, run};

const RIG: &str = "main_gear_braking_dry";

/// The braking rig with text replacements in its configuration and overrides.
fn rig(replace: &[(&str, &str)], overrides: &[&str]) -> (tempfile::TempDir, Config) {
    let dir = tempfile::tempdir().unwrap();
    let mut text = std::fs::read_to_string(root().join(format!("studies/configs/{RIG}.toml"))).unwrap();
    for (from, to) in replace {
        assert!(text.contains(from), "{RIG} has no {from:?}");
        text = text.replace(from, to);
    }
    let text = text.replace("../components", &root().join("studies/components").display().to_string());
    let p = dir.path().join("case.toml");
    std::fs::write(&p, text).unwrap();
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let cfg = gearsim::config::load(&p, &o).unwrap_or_else(|e| panic!("{e}"));
    (dir, cfg)
}

const BRAKE_LINE: &str = "brake = \"../components/brake/single_aisle_carbon.toml\"";
const VALVE_LINE: &str = "brake_hydraulics = \"../components/hydraulics/single_aisle_brake_line.toml\"";

/// A stop at constant brake torque T on each of the two wheels (a torque table flat in
/// pressure, no valve, no rolling resistance, no strut friction, no aerodynamics) matches
/// its closed form: with the wheels rolling at steady slip κ the carriage's deceleration is
/// a = 2T / (M·R_l + 2I·(1 − κ)/R_e) — Newton on the carriage and the wheel equation
/// I·ω̇ = D·R_l − T with ω = V(1 − κ)/R_e — with M the whole horizontal mass, R_l and R_e
/// the loaded and rolling radii. From 60 to 5 m/s the distance (V₀² − V₁²)/(2a) and the
/// time (V₀ − V₁)/a agree within 1e-4 (measured: 2e-6; the residue is the slight change
/// of slip and radii as the speed falls).
#[test]
fn constant_torque_stop_matches_its_closed_form() {
    let t = 20.0e3;
    let brake = format!("brake = {{ torque_table = {{ pressure = [0.0, 1.0e8], torque = [{t}, {t}] }}, thermal = {{ heat_sink_mass = 65.0, specific_heat = 1420.0 }} }}");
    let (_d, cfg) = rig(
        &[(BRAKE_LINE, &brake), (VALVE_LINE, ""), ("speed = 70.0", "speed = 60.0"), ("brake_pressure = 10.0e6", "brake_pressure = 0.0"), ("stop_speed = 0.01", "stop_speed = 5.0")],
        &["tyre.longitudinal.rolling_resistance=0", "oleo.friction.bearing_coefficient=0", "oleo.friction.seal_coefficient=0", "output.channels=[\"gear.main.wheel[0].tyre.loaded_radius\", \"gear.main.wheel[0].tyre.rolling_radius\", \"gear.main.wheel[0].tyre.slip\", \"aircraft.u\"]", "output.every=1"],
    );
    let r = run(&cfg);
    let m = r.model.drop_weight() / gearsim::model::G;
    let i = cfg.system.legs[0].wheels[0].1.inertia;
    let u = column(&r, "aircraft.u");
    let k = u.iter().position(|v| *v < 30.0).unwrap();
    let (rl, re, kappa) = (
        column(&r, "gear.main.wheel[0].tyre.loaded_radius")[k],
        column(&r, "gear.main.wheel[0].tyre.rolling_radius")[k],
        column(&r, "gear.main.wheel[0].tyre.slip")[k],
    );
    let a = 2.0 * t / (m * rl + 2.0 * i * (1.0 - kappa) / re);
    let (v0, v1) = (60.0, 5.0);
    let (s, time) = ((v0 * v0 - v1 * v1) / (2.0 * a), (v0 - v1) / a);
    let (ds, dt) = (r.metric("stopping_distance") / s - 1.0, r.metric("stopping_time") / time - 1.0);
    eprintln!("closed form: distance {ds:+.3e}, time {dt:+.3e}");
    assert!(
        ds.abs() < 1e-4 && dt.abs() < 1e-4,
        "distance {} vs {s} ({ds:+.2e}), time {} vs {time} ({dt:+.2e})",
        r.metric("stopping_distance"),
        r.metric("stopping_time")
    );
    assert!((r.metric("main_peak_brake_torque") - t).abs() < 1e-9 * t);
}

/// The energy ledger closes on the shipped stop (valve, thermal model, temperature-
/// dependent friction): the kinetic energy lost equals brake heat plus tyre slip, rolling
/// resistance, strut and other losses, below 1e-8 of the kinetic energy at the start; the
/// brakes' `brake_heat` entry equals the heat their thermal states hold (no cooling) to
/// 1e-6; and each brake's recorded energy is half of it (two wheels alike). The ledger's
/// bookkeeping is checked on Dormand–Prince at rtol 1e-5 (7e-13 seen), whose fifth order
/// integrates it far past the bound; the shipped third-order Rosenbrock–W method closes it
/// to 2e-6 (8e-7 seen).
#[test]
fn stop_closes_its_energy_with_the_brake_heat() {
    let shipped = run(&rig(&[], &[]).1);
    assert!(shipped.energy_balance_error < 2e-6, "shipped solver: {:e}", shipped.energy_balance_error);
    let (_d, cfg) = rig(&[], &["solver={method=\"dopri5\", rtol=1e-5}"]);
    let r = run(&cfg);
    assert!(r.energy_balance_error < 1e-8, "{:e}", r.energy_balance_error);
    let model = &r.model;
    let x = &r.outcome.final_state;
    let ledger = model.ledger.index("brake_heat").unwrap();
    let heat_ledger = x[model.ledger_offset + ledger];
    let mut heat_states = 0.0;
    for w in &model.legs[0].wheels {
        let b = w.brake.as_ref().unwrap();
        heat_states += b.model.heat(&x[b.thermal..]);
    }
    assert!((heat_ledger / heat_states - 1.0).abs() < 1e-6, "ledger {heat_ledger} J, thermal states {heat_states} J");
    let per_brake = r.metric("main_brake_energy");
    assert!((2.0 * per_brake / heat_ledger - 1.0).abs() < 2e-3, "recorded {per_brake} J per brake of {heat_ledger} J");
    // The kinetic energy mostly went into the brakes.
    assert!(heat_ledger > 0.7 * model.kinetic_energy(&r.initial_state), "{heat_ledger}");
}

/// Lock-up: with no anti-skid, full supply pressure (54 kN·m a brake) on a wet runway
/// (friction scale 0.4) overpowers the tyres — the wheels lock within half a second of the
/// application, and stay locked (|ω| below 1e-3 rad/s, no creep) while the carriage slides
/// to rest on the tyres' sliding friction.
#[test]
fn too_much_pressure_locks_the_wheels_and_they_stay_locked() {
    let (_d, cfg) = rig(
        &[("brake_pressure = 10.0e6", "brake_pressure = 20.7e6")],
        &["runway.friction_scale=0.4", "output.every=1", "output.channels=[\"gear.main.wheel[0].omega\", \"aircraft.u\", \"time\"]"],
    );
    let r = run(&cfg);
    let (t, w, u) = (column(&r, "time"), column(&r, "gear.main.wheel[0].omega"), column(&r, "aircraft.u"));
    let locked = t.iter().zip(w).position(|(_, w)| w.abs() < 1e-3).expect("the wheel locks");
    assert!(t[locked] < 1.0, "locked at {} s", t[locked]);
    let slack = t.iter().zip(w).zip(u).skip(locked).map(|((_, w), _)| w.abs()).fold(0.0, f64::max);
    assert!(slack < 1e-3, "the locked wheel turned at up to {slack} rad/s");
    assert!(r.metric("main_min_wheel_speed_ratio") < 1e-3);
    assert_eq!(r.metric("main_skids"), 2.0, "one skid per wheel");
    // Sliding at μ_s = 0.4 × 0.6 the carriage decelerates at about 0.24 g.
    let decel = r.metric("mean_deceleration");
    eprintln!("locked at {} s, deceleration {decel}", t[locked]);
    assert!((decel / (0.24 * gearsim::model::G) - 1.0).abs() < 0.1, "{decel}");
}

/// The dynamometer configuration with its runway, anti-skid file (or none) and overrides.
fn dyno(runway: &str, antiskid: Option<&str>, extra: &str, overrides: &[&str]) -> (tempfile::TempDir, Config) {
    let dir = tempfile::tempdir().unwrap();
    let mut text = std::fs::read_to_string(root().join("studies/configs/dynamometer_wet_patch_pbm.toml")).unwrap();
    text = text.replace("runway/dynamometer_wet_patch.toml", &format!("runway/{runway}.toml"));
    let line = "antiskid = \"../components/antiskid/mark2_pbm.toml\"";
    assert!(text.contains(line));
    text = match antiskid {
        None => text.replace(line, ""),
        Some(a) if a.starts_with('{') => text.replace(line, &format!("antiskid = {a}")),
        Some(a) => text.replace(line, &format!("antiskid = \"../components/antiskid/{a}.toml\"")),
    };
    let text = text.replace("../components", &root().join("studies/components").display().to_string()) + extra;
    let p = dir.path().join("dyno.toml");
    std::fs::write(&p, text).unwrap();
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let cfg = gearsim::config::load(&p, &o).unwrap_or_else(|e| panic!("{e}"));
    (dir, cfg)
}

/// On a wet runway (25.109(c)(1)'s friction for the 222 psi tyre) at full metered
/// pressure from 73 m/s, the three anti-skid classes rank as CS/FAR 25.109(c)(2) credits
/// them: the friction used over the friction available is lowest for on-off, higher for
/// pressure-bias modulation, highest for slip-ratio control, which reaches the fully
/// modulating class's 0.8; the stopping distances rank the other way round, and with no
/// anti-skid at all the wheel locks and slides. (The dynamometer's brake line has its
/// pipe: servo valve, 20-reach method-of-characteristics pipe, gallery and brake volume.)
#[test]
fn antiskid_laws_rank_by_efficiency_on_a_wet_runway() {
    let slip_ground = "{ kind = \"slip_ratio\", period = 0.001, target_slip = 0.12, proportional_gain = 2.0e7, integral_gain = 4.0e8, reference_deceleration = 6.0, min_speed = 3.0, reference = \"ground\" }";
    let mut out = Vec::new();
    for law in ["on_off", "mark2_pbm", slip_ground] {
        let (_d, cfg) = dyno("wet_runway", Some(law), "", &[]);
        let r = run(&cfg);
        assert!(r.energy_balance_error < 1e-6, "{law}: {:e}", r.energy_balance_error);
        out.push((r.metric("wheel_antiskid_efficiency"), r.metric("stopping_distance"), r.metric("wheel_skids")));
    }
    eprintln!("efficiency, distance, skids: {out:?}");
    let [on_off, pbm, slip] = [out[0], out[1], out[2]];
    assert!(on_off.0 < pbm.0 && pbm.0 < slip.0 && slip.0 >= 0.8, "{out:?}");
    assert!(on_off.1 > pbm.1 && pbm.1 > slip.1, "{out:?}");
    assert!(on_off.2 > 10.0 && slip.2 == 0.0, "on-off cycles, slip-ratio never skids: {out:?}");
    let (_d, cfg) = dyno("wet_runway", None, "", &[]);
    let none = run(&cfg);
    assert!(none.metric("wheel_min_wheel_speed_ratio") < 1e-3, "no anti-skid: the wheel locks");
}

/// The dynamometer's dry-to-flooded transition (NASA TN D-8202; Tanner, Stubbs & Smith
/// 1981): with the Mark II law at full pressure, the wheel skids deeply on the flooded
/// patch at 300–400 m (its speed ratio below 0.5), the anti-skid lets it spin back up,
/// and past the patch it is rolling again (ratio above 0.9) within 1 s; the stop's mean
/// deceleration beats 25.735's 3.05 m/s² design landing stop.
#[test]
fn dry_to_flooded_transition_gives_a_deep_skid_and_recovery() {
    let (_d, cfg) = dyno(
        "dynamometer_wet_patch",
        Some("mark2_pbm"),
        "",
        &["output.every=1", "output.channels=[\"gear.wheel.wheel[0].tyre.peripheral_speed\", \"aircraft.u\", \"aircraft.x\"]"],
    );
    let r = run(&cfg);
    let (t, w, u, x) =
        (column(&r, "time"), column(&r, "gear.wheel.wheel[0].tyre.peripheral_speed"), column(&r, "aircraft.u"), column(&r, "aircraft.x"));
    let ratio = |k: usize| w[k] / u[k];
    let on_patch: Vec<usize> = (0..t.len()).filter(|&k| x[k] >= 300.0 && x[k] < 400.0).collect();
    let deepest = on_patch.iter().map(|&k| ratio(k)).fold(f64::INFINITY, f64::min);
    assert!(deepest < 0.5, "the flooded patch gives a deep skid: least ratio {deepest}");
    let off = (0..t.len()).find(|&k| x[k] >= 400.0).unwrap();
    let back = (off..t.len()).find(|&k| ratio(k) > 0.9).expect("the wheel recovers");
    assert!(t[back] - t[off] < 1.0, "recovered {} s after the patch", t[back] - t[off]);
    assert!(r.metric("mean_deceleration") > 3.05, "{}", r.metric("mean_deceleration"));
}

/// The autobrake holds its deceleration target: on the dry dynamometer with a 2.5 m/s²
/// setting, the flywheel's deceleration between 50 and 10 m/s averages the target within
/// 3 %, and the brake pressure it meters stays far below the supply.
#[test]
fn autobrake_holds_its_deceleration() {
    let (_d, cfg) = dyno(
        "dry_runway",
        Some("mark2_pbm"),
        "\n[autobrake]\ndeceleration = 2.5\nproportional_gain = 2.0e6\nintegral_gain = 8.0e6\nmax_pressure = 20.7e6\n",
        &["scenario.brake_pressure=0", "output.every=1", "output.channels=[\"aircraft.u\", \"input.brake_command\"]"],
    );
    let r = run(&cfg);
    let (t, u, p) = (column(&r, "time"), column(&r, "aircraft.u"), column(&r, "input.brake_command"));
    let a = (0..t.len()).find(|&k| u[k] < 50.0).unwrap();
    let b = (0..t.len()).find(|&k| u[k] < 10.0).unwrap();
    let decel = (u[a] - u[b]) / (t[b] - t[a]);
    assert!((decel / 2.5 - 1.0).abs() < 0.03, "held {decel} m/s²");
    let pmax = p[a..b].iter().fold(0.0f64, |m, v| m.max(*v));
    assert!(pmax < 15e6, "metered up to {pmax} Pa");
}

/// A law written outside the crate through the public trait takes over the wheels: one
/// that holds every brake released leaves the brake cold and the flywheel rolling down
/// on rolling resistance alone.
#[test]
fn a_user_law_replaces_the_configured_one() {
    use gearsim::model::antiskid::{AntiSkidController, AntiSkidInput, AntiSkidLaw};
    struct Release;
    impl AntiSkidLaw for Release {
        fn period(&self) -> f64 {
            0.01
        }
        fn update(&mut self, _input: &AntiSkidInput, limits: &mut [f64]) {
            limits.fill(0.0);
        }
    }
    let (_d, cfg) = dyno("dry_runway", Some("mark2_pbm"), "", &["scenario.duration=5"]);
    let r = gearsim::scenario::run_case_with::<gearsim::record::History>(&cfg, None, &mut gearsim::scenario::driver::Quiet, &mut |sim| {
        let model = sim.model.clone();
        sim.ws.controllers = gearsim::system::Schedule::default();
        sim.ws.controllers.add(Box::new(AntiSkidController::for_leg(&model, 0, Box::new(Release)).unwrap()), 0.0);
    })
    .unwrap();
    assert_eq!(r.metric("wheel_brake_energy"), Some(0.0));
    assert!(r.metric("mean_deceleration").unwrap() < 0.3, "{:?}", r.metric("mean_deceleration"));
}

/// The whole aircraft braked on its mains pitches nose-down by the brakes' reaction: with
/// no lift, no aerodynamics and no thrust, rolling at 30 m/s and braked at 8 MPa, the nose
/// reaction averaged over 2 s of steady deceleration is the quasi-static balance of
/// moments about the main contacts, F_n = (W·(x_c − x_m) + M·a·h) / (x_n − x_m) — W and M
/// the whole weight and mass, x_c and h the system CG's station and height, a the
/// deceleration — within 1 %. (Without the brake torque's reaction on the airframe, the
/// couple of the ground drag below the axles, the nose would carry 6 % less.)
#[test]
fn braking_transfers_load_to_the_nose_by_the_lever_arms() {
    let dir = tempfile::tempdir().unwrap();
    let bare = dir.path().join("bare.toml");
    std::fs::write(
        &bare,
        "kind = \"longitudinal\"\nmass = 62757.0\npitch_inertia = 3.781e6\ncg = [-16.680, 0.0, 0.907]\nlift = \"prescribed\"\n",
    )
    .unwrap();
    let src = std::fs::read_to_string(root().join("studies/configs/single_aisle_touchdown_3p05.toml")).unwrap();
    let head = &src[..src.find("[scenario]").unwrap()];
    let line = head.lines().find(|l| l.starts_with("aircraft = ")).unwrap();
    let head = head.replace(line, &format!("aircraft = \"{}\"", bare.display())).replace(
        "wheel = \"../components/wheel/single_aisle_main.toml\"\nwheel_count = 2\n",
        "wheel = \"../components/wheel/single_aisle_main.toml\"\nwheel_count = 2\nbrake = \"../components/brake/single_aisle_carbon.toml\"\n",
    );
    assert!(head.contains("single_aisle_carbon"));
    let text = head.replace("../components", &root().join("studies/components").display().to_string())
        + "[scenario]\nkind = \"touchdown\"\nstart = \"ground\"\nsink_rate = 0.0\nforward_speed = 30.0\nlift_factor = 0.0\nduration = 5.0\n\n[[events]]\ninput = \"brake_command\"\nwhen = { time = 0.5 }\nset = 8.0e6\n\n[output]\nevery = 1\nchannels = [\"gear.nose.vertical_load\", \"aircraft.u\", \"aircraft.z\", \"aircraft.x\", \"gear.nose.axle.x\", \"gear.nose.axle.z\", \"gear.left_main.axle.x\", \"gear.left_main.axle.z\", \"gear.right_main.axle.z\"]\n";
    let p = dir.path().join("braked.toml");
    std::fs::write(&p, text).unwrap();
    let cfg = gearsim::config::load(&p, &[]).unwrap_or_else(|e| panic!("{e}"));
    let r = run(&cfg);
    let m = &r.model;
    let (t, u) = (column(&r, "time"), column(&r, "aircraft.u"));
    let (a, b) = (t.iter().position(|v| *v >= 3.0).unwrap(), t.iter().position(|v| *v >= 5.0 - 1e-9).unwrap());
    let decel = (u[a] - u[b]) / (t[b] - t[a]);
    let nose = column(&r, "gear.nose.vertical_load");
    // The time average over the window (trapezoids: the samples are the adaptive steps).
    let mean = |c: &[f64]| (a..b).map(|k| 0.5 * (c[k] + c[k + 1]) * (t[k + 1] - t[k])).sum::<f64>() / (t[b] - t[a]);
    let f_n = mean(nose);
    // The system's centre of mass from the airframe and the unsprung masses, mid-window.
    let k = (a + b) / 2;
    let unsprung = |leg: &str| m.legs.iter().find(|l| l.name == leg).unwrap().axle.mass;
    let ma = m.airframe.mass();
    let bodies = [
        (ma, column(&r, "aircraft.x")[k], column(&r, "aircraft.z")[k]),
        (unsprung("nose"), column(&r, "gear.nose.axle.x")[k], column(&r, "gear.nose.axle.z")[k]),
        (2.0 * unsprung("left_main"), column(&r, "gear.left_main.axle.x")[k], column(&r, "gear.left_main.axle.z")[k]),
    ];
    let mt: f64 = bodies.iter().map(|b| b.0).sum();
    let xc = bodies.iter().map(|b| b.0 * b.1).sum::<f64>() / mt;
    let h = -bodies.iter().map(|b| b.0 * b.2).sum::<f64>() / mt;
    let (xn, xm) = (bodies[1].1, bodies[2].1);
    let w = m.drop_weight();
    let expect = (w * (xc - xm) + mt * decel * h) / (xn - xm);
    assert!(decel > 1.0, "it brakes: {decel} m/s²");
    assert!(
        (f_n / expect - 1.0).abs() < 1e-2,
        "nose {f_n:.0} N against the moment balance {expect:.0} N (a = {decel:.3} m/s², h = {h:.3} m)"
    );
}

/// Brakes hold the aircraft: standing on the runway at half throttle with the main brakes
/// at 15 MPa, it does not creep. It settles forward on its legs' fore-aft springs and its
/// tyres' treads (a few centimetres) and stays there: its mean position over the 9th
/// second and over the 10th differ by less than 1 mm, the braked wheels turn by less than
/// 1e-3 rad on their axles in all, though the thrust pushes throughout (the brake's stick law holds the
/// wheel; the tread is a spring at standstill).
#[test]
fn brakes_hold_the_aircraft_at_thrust_without_creep() {
    let dir = tempfile::tempdir().unwrap();
    let src = std::fs::read_to_string(root().join("studies/configs/single_aisle_touchdown_3p05.toml")).unwrap();
    let head = src[..src.find("[scenario]").unwrap()].replace(
        "wheel = \"../components/wheel/single_aisle_main.toml\"\nwheel_count = 2\n",
        "wheel = \"../components/wheel/single_aisle_main.toml\"\nwheel_count = 2\nbrake = \"../components/brake/single_aisle_carbon.toml\"\n",
    );
    let text = head.replace("../components", &root().join("studies/components").display().to_string())
        + "[scenario]\nkind = \"touchdown\"\nstart = \"ground\"\nsink_rate = 0.0\nthrottle = 0.5\nduration = 10.0\n\n[[events]]\ninput = \"brake_command\"\nwhen = { time = 0.0 }\nset = 15.0e6\n\n[output]\nevery = 1\nchannels = [\"aircraft.x\", \"aircraft.thrust\", \"aircraft.pitch\", \"gear.left_main.wheel[0].omega\"]\n";
    let p = dir.path().join("hold.toml");
    std::fs::write(&p, text).unwrap();
    let cfg = gearsim::config::load(&p, &[]).unwrap_or_else(|e| panic!("{e}"));
    let r = run(&cfg);
    let (t, x, w, thrust) =
        (column(&r, "time"), column(&r, "aircraft.x"), column(&r, "gear.left_main.wheel[0].omega"), column(&r, "aircraft.thrust"));
    assert!(thrust.iter().all(|f| *f > 1e4), "the engines push: {} N", thrust[0]);
    let mean = |a: f64, b: f64| {
        let (i, j) = (t.iter().position(|v| *v >= a).unwrap(), t.iter().rposition(|v| *v <= b).unwrap());
        (i..j).map(|k| 0.5 * (x[k] + x[k + 1]) * (t[k + 1] - t[k])).sum::<f64>() / (t[j] - t[i])
    };
    let (m9, m10) = (mean(8.0, 9.0), mean(9.0, 10.0));
    assert!((m10 - m9).abs() < 1e-3, "crept {} m in a second", m10 - m9);
    let settled = x.iter().map(|v| (v - x[0]).abs()).fold(0.0, f64::max);
    assert!(settled < 0.1, "settled {settled} m forward");
    // Relative to its axle: ω is about −y, the airframe's pitch about +y.
    let pitch = column(&r, "aircraft.pitch");
    let turned: f64 =
        (1..t.len()).map(|k| 0.5 * (w[k] + w[k - 1]) * (t[k] - t[k - 1])).sum::<f64>() + (pitch[pitch.len() - 1] - pitch[0]).to_radians();
    assert!(turned.abs() < 1e-3, "the wheel turned {turned} rad on its axle");
}

/// The brake's stator mode: with the stators on a torque tube (I_s = 2 kg·m²,
/// k_s = 2 MN·m/rad, undamped), a pressure step on a turning wheel drives the slipping
/// stack with a constant torque T_b, so the torque tube rings at ω_n = √(k_s/I_s)
/// (159.2 Hz) between 0 and 2·T_b — the step response of an undamped oscillator — while
/// the energy ledger closes with the tube's stored energy. Frequency within 1 %, first peak
/// within 0.5 % (measured: 0.02 % and 0.03 %).
#[test]
fn stator_mode_rings_at_its_natural_frequency() {
    let dir = tempfile::tempdir().unwrap();
    let brake = std::fs::read_to_string(root().join("studies/components/brake/single_aisle_carbon.toml")).unwrap()
        + "\n[stator]\ninertia = 2.0\nstiffness = 2.0e6\ndamping = 0.0\n";
    let bp = dir.path().join("brake.toml");
    std::fs::write(&bp, brake).unwrap();
    let overrides = [
        "scenario.brake_pressure=6e6",
        "scenario.brake_at=0.1",
        "scenario.duration=0.3",
        "solver.rtol=1e-8",
        "output.every=1",
        "output.channels=[\"gear.wheel.wheel[0].brake.reaction_torque\", \"gear.wheel.wheel[0].brake.torque\"]",
    ];
    let (_d, cfg) = dyno("dry_runway", None, "", &overrides);
    // The same case with the stator's brake and no brake line (the pressure steps).
    let text = std::fs::read_to_string(&cfg.path)
        .unwrap()
        .replace(&root().join("studies/components/brake/single_aisle_carbon.toml").display().to_string(), &bp.display().to_string());
    let text = text.lines().filter(|l| !l.starts_with("brake_hydraulics")).collect::<Vec<_>>().join("\n");
    let p = dir.path().join("stator.toml");
    std::fs::write(&p, text).unwrap();
    let cfg = gearsim::config::load(&p, &overrides.map(String::from)).unwrap_or_else(|e| panic!("{e}"));
    let r = run(&cfg);
    assert!(r.energy_balance_error < 1e-7, "{:e}", r.energy_balance_error);
    let (t, tube, tb) =
        (column(&r, "time"), column(&r, "gear.wheel.wheel[0].brake.reaction_torque"), column(&r, "gear.wheel.wheel[0].brake.torque"));
    let k0 = t.iter().position(|v| *v > 0.1 + 1e-6).unwrap();
    let t_b = tb[k0 + 5];
    // Upward crossings of the mean T_b: the ringing's period.
    let ups: Vec<f64> = (k0..t.len() - 1)
        .filter(|&k| tube[k] < t_b && tube[k + 1] >= t_b)
        .map(|k| t[k] + (t_b - tube[k]) / (tube[k + 1] - tube[k]) * (t[k + 1] - t[k]))
        .collect();
    assert!(ups.len() >= 10, "{} crossings", ups.len());
    let f = (ups.len() - 1) as f64 / (ups[ups.len() - 1] - ups[0]);
    let f_n = (2.0e6f64 / 2.0).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((f / f_n - 1.0).abs() < 1e-2, "rings at {f:.2} Hz, √(k/I)/2π = {f_n:.2} Hz");
    // The first swing, against the brake torque at its instant (the stack's friction
    // rises slowly as it warms).
    let first = (k0..t.len()).take_while(|&k| t[k] < t[k0] + 1.0 / f_n).max_by(|&a, &b| tube[a].total_cmp(&tube[b])).unwrap();
    let (peak, t_b) = (tube[first], tb[first]);
    eprintln!("stator: {f:.3} Hz vs {f_n:.3}, peak {peak:.0} vs 2T_b {:.0}, {} crossings", 2.0 * t_b, ups.len());
    assert!((peak / (2.0 * t_b) - 1.0).abs() < 5e-3, "peak {peak:.0} N·m against 2·T_b = {:.0}", 2.0 * t_b);
}

/// `gearsim run` on the dynamometer writes the braking plots (PNG and SVG) with the
/// flooded patch shaded: the SVG holds the shading's rectangles and its legend entry.
#[test]
fn dynamometer_plots_shade_the_wet_patch() {
    let d = tempfile::tempdir().unwrap();
    let cfg = crate::common::load("dynamometer_wet_patch_pbm", &[]);
    gearsim::output::run_to_folder(&cfg, d.path(), &mut gearsim::scenario::driver::Quiet).unwrap();
    assert!(d.path().join("braking.png").exists());
    let svg = std::fs::read_to_string(d.path().join("braking.svg")).unwrap();
    assert!(svg.to_uppercase().contains("#78AAE6"), "no shading in the SVG");
    assert!(svg.contains("on the flooded patch"), "no legend for the shading");
}
