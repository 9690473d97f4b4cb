//! Physics validation of the drop test: conservation laws, closed forms, convergence.

use gearsim::model::oleo::{static_stroke_closed_form, FrictionLaw, OleoParams};
use gearsim::model::G;
use gearsim::scenario::RunStatus;

use crate::common::{column, load, run, RK4};

/// Energy balance of a drop: kinetic and potential energy given up, plus the work of lift,
/// equals the energy stored in the gas, tyres and leg plus everything dissipated (orifice,
/// friction, tyre damping and slip, rolling resistance, leg damping). 25.723's energy
/// absorption is judged to 0.5 %; the ledger integrates the dissipations alongside the
/// states, so on Dormand–Prince the balance closes to integration accuracy — we require
/// 1e-5 of the energy to absorb. The vertical drops ship `method = "auto"`, whose
/// third-order stiff phase integrates the ledger less closely: there the shipped solver
/// must close it to 5e-4 (1.6e-4 seen).
#[test]
fn drop_energy_balance_closes() {
    for name in ["main_gear_drop_3p05_spinup", "main_gear_drop_3p66_vertical", "main_gear_drop_3p05_prespun"] {
        let r = run(&load(name, &["solver.method=\"dopri5\""]));
        assert_eq!(r.outcome.status, RunStatus::Completed);
        assert!(r.energy_balance_error < 1e-5, "{name}: energy balance error {}", r.energy_balance_error);
        let shipped = run(&load(name, &[]));
        assert_eq!(shipped.outcome.status, RunStatus::Completed);
        assert!(shipped.energy_balance_error < 5e-4, "{name} on its shipped solver: energy balance error {}", shipped.energy_balance_error);
    }
}

/// The ledger is not a tautology: the orifice energy it integrates equals ∫F_h·ṡ dt taken
/// from the recorded force and stroke-rate channels (trapezoids at the 0.4 ms step), and
/// the total absorbed matches ½·m·v² of the drop within what the gas still stores.
#[test]
fn orifice_energy_matches_recorded_power() {
    let r = run(&load("main_gear_drop_3p05_vertical", &[RK4, "output.every=1", "output.channels=[\"all\"]"]));
    let t = column(&r, "time");
    let f = column(&r, "gear.main.oleo.orifice_force");
    let v = column(&r, "gear.main.oleo.stroke_rate");
    let mut e = 0.0;
    for i in 1..t.len() {
        e += 0.5 * (f[i] * v[i] + f[i - 1] * v[i - 1]) * (t[i] - t[i - 1]);
    }
    let ledger = *column(&r, "energy.orifice").last().unwrap();
    assert!((e - ledger).abs() / ledger < 1e-4, "{e} vs ledger {ledger}");
    // Most of the 157 kJ drop energy (½·33.9 t·3.05²) goes through the orifice.
    let ke = 0.5 * 33_900.0 * 3.05f64.powi(2);
    assert!(ledger > 0.6 * ke && ledger < ke, "orifice took {ledger} J of {ke} J");
}

/// Angular impulse of spin-up: ∫D·R_l dt = I·Δω for each wheel, R_l the loaded radius
/// the drag acts at (rolling resistance set to
/// zero so the drag is the only moment). The issue asks 0.5 %; the trapezoid rule on the
/// 0.4 ms samples does far better, and we require 0.005 %.
#[test]
fn spin_up_angular_impulse_equals_change_of_spin() {
    let cfg =
        load("main_gear_drop_3p05_spinup", &[RK4, "tyre.longitudinal.rolling_resistance=0", "output.every=1", "output.channels=[\"all\"]"]);
    let inertia = cfg.system.legs[0].wheels[0].1.inertia;
    let r = run(&cfg);
    let t = column(&r, "time");
    for w in 0..2 {
        let d = column(&r, &format!("gear.main.wheel[{w}].tyre.drag"));
        let re = column(&r, &format!("gear.main.wheel[{w}].tyre.loaded_radius"));
        let om = column(&r, &format!("gear.main.wheel[{w}].omega"));
        let mut impulse = 0.0;
        for i in 1..t.len() {
            impulse += 0.5 * (d[i] * re[i] + d[i - 1] * re[i - 1]) * (t[i] - t[i - 1]);
        }
        let change = inertia * (om[om.len() - 1] - om[0]);
        assert!(change > 1000.0, "the wheel must spin up: I·Δω = {change}");
        assert!((impulse - change).abs() / change < 0.005 * 0.01, "wheel {w}: ∫D·R dt = {impulse}, I·Δω = {change}");
    }
}

/// With the lift removed and friction off, the gear settles where the gas spring carries
/// the sprung weight: the static stroke of the polytropic gas law,
/// s = (V₀/A)·(1 − (p₀/(p_atm + W/A))^(1/n)), within 0.5 mm. Quadratic orifice damping
/// lets the last millimetre ring down only as 1/t, so the settled value is the mean over
/// the last 10 s of a 30 s run (the residual swing there is a few millimetres; the mean is settled far better).
#[test]
fn settled_static_stroke_matches_gas_law() {
    let cfg = load(
        "main_gear_drop_3p05_vertical",
        &[
            RK4,
            "scenario.lift_factor=0",
            "scenario.sink_rate=0",
            "scenario.duration=30",
            "output.every=1",
            "oleo.friction.seal_coefficient=0",
            "oleo.friction.bearing_coefficient=0",
        ],
    );
    let r = run(&cfg);
    let t = column(&r, "time");
    let tail: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= 20.0).collect();
    let mean = |c: &[f64]| tail.iter().map(|&i| c[i]).sum::<f64>() / tail.len() as f64;
    let stroke = column(&r, "gear.main.oleo.stroke");
    let s = mean(stroke);
    let swing = tail.iter().map(|&i| (stroke[i] - s).abs()).fold(0.0, f64::max);
    let OleoParams::Physical(o) = &cfg.system.legs[0].oleo else { panic!("physical oleo") };
    let expect = static_stroke_closed_form(&o.gas, o.pneumatic_area, cfg.system.aircraft.mass() * G);
    assert!(swing < 1e-2, "not settled: swing {swing} m");
    assert!((s - expect).abs() < 5e-4, "settled stroke {s} vs gas law {expect}");
    // And the tyres carry the whole dropped weight, shared equally.
    let fz = mean(column(&r, "gear.main.vertical_load"));
    let w = r.model.drop_weight();
    assert!((fz - w).abs() / w < 1e-3, "{fz} vs {w}");
}

/// The RK4 step a drop needs: 0.4 ms, and 0.2 ms for the pre-spun drop, whose spin-down on
/// a still platform passes through the fast, sliding end of the tyre relaxation law.
fn rk4_step(name: &str) -> f64 {
    if name.contains("prespun") {
        2e-4
    } else {
        4e-4
    }
}

/// A braked stop's convergence: under an anti-skid law the wheels' skid cycles start at
/// thresholds, so individual load peaks move with the integration error, but the stop does
/// not — its distance and time, and the energy and peak temperature of every brake, agree
/// within 1 % between the two pairs of runs (`[a, b, c, d]`: a against b, c against d).
/// Whether the configuration is a braked stop (and so was checked here; a taxi on locked
/// brakes is not).
fn stop_converges(name: &str, cfg: &gearsim::config::Config, runs: [&crate::common::Ran; 4]) -> bool {
    if !cfg.system.legs.iter().any(|l| l.brake.is_some()) || runs[0].result.metric("stopping_distance").is_none() {
        return false;
    }
    let mut metrics = vec!["stopping_distance".to_string(), "stopping_time".to_string()];
    for l in cfg.system.legs.iter().filter(|l| l.brake.is_some()) {
        metrics.push(format!("{}_brake_energy", l.name));
        metrics.push(format!("{}_peak_brake_heat_sink_temperature", l.name));
    }
    for m in &metrics {
        for (a, b) in [(runs[0], runs[1]), (runs[2], runs[3])] {
            let (x, y) = (a.metric(m), b.metric(m));
            assert!((x - y).abs() <= 1e-2 * y.abs().max(1.0), "{name} {m}: {x} vs {y}");
        }
    }
    true
}

/// The shipped default — Dormand–Prince at rtol 1e-5 (the Rosenbrock–W method at rtol 1e-5,
/// atol 1e-4 on the take-off rolls, the roll-out and the braking rig; the switching method at rtol 1e-5
/// on the vertical drops; atol 1e-5 on the rolled 6-DOF landing and 5e-5 on the rough
/// runway, with three rows a step, where the default 1e-8 holds the step for nothing) — converged on every shipped
/// configuration: tenfold tighter tolerances (rtol and atol) move the peak vertical load by less than 0.01 % and the
/// other metrics by less than 0.1 %. And fixed-step RK4 converges too: halving its 0.4 ms
/// step (0.4 ms; 0.2 ms for the pre-spun drop) moves the peak by less than 0.1 % and the
/// other metrics by less than 0.5 %.
#[test]
fn metrics_converge_with_tolerance_and_step() {
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1.0);
    for p in crate::common::shipped_configs() {
        let name = p.file_stem().unwrap().to_string_lossy().into_owned();
        let cfg = load(&name, &[]);
        let rolls = matches!(
            cfg.scenario,
            gearsim::scenario::ScenarioSpec::Takeoff(_)
                | gearsim::scenario::ScenarioSpec::Braking(_)
                | gearsim::scenario::ScenarioSpec::Rollout(_)
        );
        let stiff = matches!(cfg.solver, gearsim::scenario::Solver::Rosenbrock { rtol, atol, .. } if rtol == 1e-5 && atol == 1e-4);
        let drop = matches!(cfg.scenario, gearsim::scenario::ScenarioSpec::DropTest(_));
        let switching = matches!(cfg.solver, gearsim::scenario::Solver::Auto { rtol, .. } if rtol == 1e-5);
        assert!(
            matches!(cfg.solver, gearsim::scenario::Solver::Dopri5 { rtol, .. } if rtol == 1e-5) || (rolls && stiff) || (drop && switching),
            "{name} ships the default solver (the Rosenbrock one on a long roll, the switching one on a drop)"
        );
        let shipped = run(&cfg);
        // Both tolerances tenfold tighter.
        let atol = match cfg.solver {
            gearsim::scenario::Solver::Dopri5 { atol, .. }
            | gearsim::scenario::Solver::Auto { atol, .. }
            | gearsim::scenario::Solver::Rosenbrock { atol, .. } => atol,
            gearsim::scenario::Solver::Rk4 { .. } => unreachable!("checked above"),
        };
        let tight = run(&load(&name, &["solver.rtol=1e-6", &format!("solver.atol={}", atol / 10.0)]));
        let h = rk4_step(&name);
        let coarse = run(&load(&name, &[&format!("solver={{method=\"rk4\", step={h}}}")]));
        let fine = run(&load(&name, &[&format!("solver={{method=\"rk4\", step={}}}", h / 2.0)]));
        if stop_converges(&name, &cfg, [&shipped, &tight, &coarse, &fine]) {
            continue;
        }
        // A kicked swivel's fitted damping ratio holds to 0.002 in both pairs.
        let rig = matches!(cfg.scenario, gearsim::scenario::ScenarioSpec::SteeringRig(_));
        for leg in cfg.system.legs.iter().filter(|l| rig && l.steering.is_some()) {
            let m = format!("{}_shimmy_damping", leg.name);
            for (a, b) in [(&shipped, &tight), (&coarse, &fine)] {
                assert!((a.metric(&m) - b.metric(&m)).abs() < 2e-3, "{name} {m}: {} vs {}", a.metric(&m), b.metric(&m));
            }
        }
        // A whole-aircraft run lasts seconds, and its nose leg meets the runway after the
        // derotation (or a taxi's or take-off's legs settle from their start, and a bogie
        // tilts back on its trimmer as the take-off lifts it): its peaks are held to 0.5 %,
        // the drops' to 0.01–0.1 %.
        let loose: f64 = if matches!(
            cfg.scenario,
            gearsim::scenario::ScenarioSpec::Touchdown(_)
                | gearsim::scenario::ScenarioSpec::Rollout(_)
                | gearsim::scenario::ScenarioSpec::Taxi(_)
                | gearsim::scenario::ScenarioSpec::Takeoff(_)
        ) {
            5e-3
        } else {
            0.0
        };
        // A steady turn's lateral acceleration holds to 0.1 %.
        if matches!(cfg.scenario, gearsim::scenario::ScenarioSpec::Taxi(_)) {
            for (a, b) in [(&shipped, &tight), (&coarse, &fine)] {
                let (x, y) = (a.metric("turn_lateral_acceleration"), b.metric("turn_lateral_acceleration"));
                assert!(rel(x, y) < 1e-3, "{name} turn_lateral_acceleration: {x} vs {y}");
            }
        }
        for leg in cfg.system.legs.iter().map(|l| l.name.as_str()) {
            let m = |what: &str| format!("{leg}_{what}");
            // A taxi starts on its gear at rest: no impact, so no spin-up, spring-back or
            // first-compression efficiency to converge.
            let mut others: Vec<String> = if matches!(cfg.scenario, gearsim::scenario::ScenarioSpec::Taxi(_)) {
                vec![m("max_stroke")]
            } else {
                vec![m("spin_up_load"), m("spring_back_load"), m("max_stroke"), m("strut_efficiency")]
            };
            // A drop's load factor peaks where the strut's friction reverses, a kink the
            // peak refinement must not lift (it did by 0.23 % on the vertical drop).
            if drop {
                others.push(m("peak_load_factor"));
            }
            let peak = m("peak_vertical_load");
            let (a, b) = (shipped.metric(&peak), tight.metric(&peak));
            assert!(rel(a, b) < loose.max(1e-4), "{name}: {peak} {a} vs {b}");
            for m in &others {
                let (a, b) = (shipped.metric(m), tight.metric(m));
                assert!(rel(a, b) < loose.max(1e-3) || (a - b).abs() < 1e-9, "{name} {m}: {a} vs {b}");
            }
            let (a, b) = (coarse.metric(&peak), fine.metric(&peak));
            assert!(rel(a, b) < loose.max(1e-3), "{name} RK4: {peak} {a} vs {b}");
            for m in &others {
                let (a, b) = (coarse.metric(m), fine.metric(m));
                assert!((a - b).abs() <= 5e-3 * b.abs() + 1e-6, "{name} RK4 {m}: {a} vs {b}");
            }
        }
    }
}

/// The take-off rolls and the landing roll-out ship the Rosenbrock–W method (rtol 1e-5,
/// atol 1e-4), because the unsprung masses' overdamped modes hold Dormand–Prince to 3 ms
/// steps through the whole roll. It must give what a tight Dormand–Prince run (rtol 1e-8,
/// atol 1e-10) gives — the wide-body's lift-off distance, speed and time, its least tail
/// clearance; the RTO's stopping distance and time and each brake's energy; the roll-out's
/// distance and time to its stop speed and the nose and main strokes; and every leg's peak
/// vertical load — within 0.5 % (0.2 % seen on the take-offs, 0.08 % on the roll-out), in
/// at most a third of the steps of Dormand–Prince at its default tolerance (the roll-out:
/// 2 783 against 9 932).
#[test]
fn rosenbrock_take_off_rolls_match_tight_dormand_prince() {
    for (name, mut metrics) in [
        ("wide_body_takeoff", vec!["liftoff_distance", "liftoff_speed", "liftoff_time", "min_tail_clearance"]),
        ("single_aisle_rto", vec!["stopping_distance", "stopping_time", "left_main_brake_energy", "right_main_brake_energy"]),
        ("single_aisle_rollout_3p05", vec!["aircraft_distance", "aircraft_final_time", "nose_max_stroke", "left_main_max_stroke"]),
    ] {
        let cfg = load(name, &[]);
        assert!(matches!(cfg.solver, gearsim::scenario::Solver::Rosenbrock { .. }), "{name}");
        let peaks: Vec<String> = cfg.system.legs.iter().map(|l| format!("{}_peak_vertical_load", l.name)).collect();
        metrics.extend(peaks.iter().map(String::as_str));
        let shipped = run(&cfg);
        let tight = run(&load(name, &["solver={method=\"dopri5\", rtol=1e-8, atol=1e-10}"]));
        let explicit = run(&load(name, &["solver={method=\"dopri5\", rtol=1e-5}"]));
        for m in &metrics {
            let (a, b) = (shipped.metric(m), tight.metric(m));
            assert!(a.is_finite() && (a - b).abs() <= 5e-3 * b.abs(), "{name} {m}: {a} vs {b}");
        }
        let (s, e) = (shipped.outcome.steps, explicit.outcome.steps);
        assert!(3 * s <= e, "{name}: {s} Rosenbrock steps against {e} of Dormand–Prince");
    }
}

/// Released from a clearance h with lift factor 0, the gear is in free fall until the
/// tyre touches: first contact at t = (−v + √(v² + 2gh))/g, to within one step.
#[test]
fn free_fall_to_first_contact() {
    let (h, v) = (0.3, 1.0);
    let cfg = load(
        "main_gear_drop_3p05_vertical",
        &["scenario.lift_factor=0", "scenario.sink_rate=1.0", "scenario.initial_clearance=0.3", "output.every=1"],
    );
    let r = run(&cfg);
    let t = column(&r, "time");
    let fz = column(&r, "gear.main.vertical_load");
    let first = t[fz.iter().position(|&f| f > 0.0).unwrap()];
    let expect = (-v + (v * v + 2.0 * G * h).sqrt()) / G;
    assert!((first - expect).abs() <= 2.0e-4 + 1e-12, "{first} vs {expect}");
}

/// Same inputs, same bits.
#[test]
fn runs_are_bitwise_reproducible() {
    let cfg = load("main_gear_drop_3p05_spinup", &[]);
    let a = run(&cfg);
    let b = run(&cfg);
    assert_eq!(
        a.outcome.final_state.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        b.outcome.final_state.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(a.metrics, b.metrics);
}

/// The trim hangs the gear at full extension: the extension stop holds the gas pre-load
/// plus the unsprung weight, k_stop·(−s) = F_gas(s) + m_u·g with the closed-form gas law.
#[test]
fn trim_hangs_the_gear_on_its_extension_stop() {
    let cfg = load("main_gear_drop_3p05_vertical", &["output.every=1"]);
    let r = run(&cfg);
    let s0 = column(&r, "gear.main.oleo.stroke")[0];
    let OleoParams::Physical(o) = &cfg.system.legs[0].oleo else { panic!() };
    let fgas = gearsim::model::oleo::gas_force_closed_form(&o.gas, o.pneumatic_area, s0);
    let mu = r.model.legs[0].axle.mass;
    let imbalance = -o.end_stops.extension_stiffness * s0 - fgas - mu * G;
    assert!(r.trim.converged && r.trim.residual < 1e-8);
    assert!(s0 < 0.0 && imbalance.abs() < 1.0, "stroke {s0}: force imbalance {imbalance} N");
}

/// A case that runs away is a recorded result, not a crash: a strut with almost no gas and
/// a huge orifice bottoms through its stops and the run reports divergence.
#[test]
fn runaway_case_is_reported_not_panicked() {
    let cfg = load(
        "main_gear_drop_3p05_vertical",
        &[
            "scenario.sink_rate=9.5",
            "oleo.end_stops.compression_stiffness=1e3",
            "oleo.orifice.net_area=[0.019,0.019,0.019,0.019]",
            "oleo.recoil_area=0.018",
        ],
    );
    let r = run(&cfg);
    assert!(matches!(r.outcome.status, RunStatus::Diverged { .. }), "{:?}", r.outcome.status);
}

/// Events from the configuration act on named inputs: a time trigger sets the lift factor
/// to zero at 0.1 s (the history holds the rows before and after the jump at that instant),
/// a distance trigger ramps the runway friction down once the mass has travelled 2.8 m
/// (0.04 s at 70 m/s), and both show in the input channels. With the
/// default adaptive integrator both are located in time: the distance event fires at its
/// instant to a microsecond, not at the next step.
#[test]
fn configured_events_drive_inputs() {
    let events = "\n[[events]]\ninput = \"lift_factor\"\nwhen = { time = 0.1 }\nset = 0.0\n\n[[events]]\ninput = \"friction_scale\"\nwhen = { distance = 2.8 }\nramp_to = 0.5\nramp_time = 0.01\n";
    let (_dir, cfg) = crate::common::load_with("main_gear_drop_3p05_spinup", events, &["output.every=1", "output.channels=[\"all\"]"]);
    let r = run(&cfg);
    let t = column(&r, "time");
    let lift = column(&r, "input.lift_factor");
    let fr = column(&r, "input.friction_scale");
    // At the instant itself, the row before the jump and the row after it.
    let at_event: Vec<f64> = (0..t.len()).filter(|&i| (t[i] - 0.1).abs() < 1e-12).map(|i| lift[i]).collect();
    assert_eq!(at_event, [1.0, 0.0]);
    for i in 0..t.len() {
        if (t[i] - 0.1).abs() >= 1e-12 {
            assert_eq!(lift[i], if t[i] > 0.1 { 0.0 } else { 1.0 }, "lift at t = {}", t[i]);
        }
    }
    let fired = t[fr.iter().position(|&f| f < 1.0).unwrap()];
    let at = |i: usize| column(&r, "aircraft.x")[i];
    let k = fr.iter().position(|&f| f < 1.0).unwrap();
    assert!((fired - 0.04).abs() < 1e-3, "friction event at {fired} s");
    // The event row is the located instant: the mass is at 2.8 m there.
    assert!((at(k - 1) - 2.8).abs() < 1e-6, "the row before the ramp is the event instant: x = {}", at(k - 1));
    assert!((fr[fr.len() - 1] - 0.5).abs() < 1e-12);
    // Off its lift the mass falls back onto the gear: the stroke ends far deeper than with lift.
    let s_end = *column(&r, "gear.main.oleo.stroke").last().unwrap();
    assert!(s_end > 0.3, "{s_end}");
}

/// Outside anchor: the energy method of landing-gear sizing (Currey, 1988) — with lift
/// equal to weight the kinetic energy ½mv² is absorbed as N·W·(η_s·S + η_t·δ_t), so
/// N = v²/(2g·(η_s·S + η_t·δ_t)) with the textbook efficiencies of a metered strut
/// (η_s = 0.8) and a tyre (η_t = 0.47), the run's stroke S and tyre deflection δ_t. The
/// simulated gear load factor (peak ground load over the dropped weight) agrees to 15 %.
#[test]
fn peak_load_factor_matches_the_energy_method() {
    for (name, v) in [("main_gear_drop_3p05_vertical", 3.05), ("main_gear_drop_3p66_vertical", 3.66)] {
        let r = run(&load(name, &[]));
        let (s, dt) = (r.metric("main_max_stroke"), r.metric("main_max_tyre_deflection"));
        let n_energy = v * v / (2.0 * G * (0.8 * s + 0.47 * dt));
        let n_sim = r.metric("main_peak_vertical_load") / r.model.drop_weight();
        assert!((n_sim / n_energy - 1.0).abs() < 0.15, "{name}: simulated N = {n_sim:.3}, energy method {n_energy:.3}");
    }
}

/// Outside anchor: Coulomb's bound — the tyre's ground drag never exceeds the available
/// friction, D ≤ λ·μ_p·F_z, at any sample of the spin-up drops, for each wheel.
#[test]
fn ground_drag_never_exceeds_the_friction_available() {
    for name in ["main_gear_drop_3p05_spinup", "main_gear_drop_3p66_spinup", "main_gear_drop_3p05_prespun"] {
        let cfg = load(name, &["output.every=1", "output.channels=[\"all\"]"]);
        let mu = cfg.system.legs[0].wheels[0].0.longitudinal.peak_friction * cfg.system.runway.friction_scale;
        let r = run(&cfg);
        for w in 0..2 {
            let d = column(&r, &format!("gear.main.wheel[{w}].tyre.drag"));
            let fz = column(&r, &format!("gear.main.wheel[{w}].tyre.vertical_force"));
            for (i, (d, fz)) in d.iter().zip(fz).enumerate() {
                assert!(d.abs() <= mu * fz * (1.0 + 1e-12) + 1e-9, "{name} wheel {w} sample {i}: drag {d} N over μ·F_z = {} N", mu * fz);
            }
        }
    }
}

/// Outside anchor: the leg's fore–aft mode. After spin-up the runway friction is removed
/// (an event), so the axle rings on its bending spring alone; the measured period of the
/// deflection (zero crossings over several cycles) gives the closed form
/// f = √(k/μ)/(2π)·√(1 − ζ²), μ the reduced mass of the unsprung and sprung masses and
/// ζ = c/(2√(kμ)), within 1 %.
#[test]
fn fore_aft_leg_frequency_matches_the_closed_form() {
    let ring = "\n[[events]]\ninput = \"friction_scale\"\nwhen = { time = 0.25 }\nset = 0.0\n";
    let (_dir, cfg) = crate::common::load_with(
        "main_gear_drop_3p05_spinup",
        ring,
        &[RK4, "output.every=1", "output.channels=[\"all\"]", "tyre.longitudinal.rolling_resistance=0"],
    );
    let r = run(&cfg);
    let t = column(&r, "time");
    let d = column(&r, "gear.main.axle.fore_aft_deflection");
    let tail: Vec<usize> = (0..t.len()).filter(|&i| t[i] > 0.3).collect();
    let mean = tail.iter().map(|&i| d[i]).sum::<f64>() / tail.len() as f64;
    let mut ups = Vec::new();
    for w in tail.windows(2) {
        let (a, b) = (d[w[0]] - mean, d[w[1]] - mean);
        if a < 0.0 && b >= 0.0 {
            ups.push(t[w[0]] + (t[w[1]] - t[w[0]]) * (-a) / (b - a));
        }
    }
    assert!(ups.len() >= 6, "the leg must ring: {} crossings", ups.len());
    let f_measured = (ups.len() - 1) as f64 / (ups[ups.len() - 1] - ups[0]);
    let leg = &cfg.system.legs[0];
    let m_u = leg.structure.unsprung_mass + leg.wheels.iter().map(|w| w.1.mass).sum::<f64>();
    let big = cfg.system.aircraft.mass();
    let mu = m_u * big / (m_u + big);
    let (k, c) = (leg.structure.fore_aft_stiffness, leg.structure.fore_aft_damping);
    let zeta = c / (2.0 * (k * mu).sqrt());
    let f = (k / mu).sqrt() / (2.0 * std::f64::consts::PI) * (1.0 - zeta * zeta).sqrt();
    assert!((f_measured / f - 1.0).abs() < 0.01, "measured {f_measured:.3} Hz, closed form {f:.3} Hz");
}

/// Every shipped configuration run with fixed-step RK4 (0.4 ms; 0.2 ms pre-spun) agrees with the adaptive
/// Dormand–Prince solution at tight tolerance: peak vertical load, spin-up and spring-back
/// loads and stroke of every leg within 0.2 % (1 % on a whole-aircraft touchdown, whose
/// events RK4 sees at step boundaries, and under the stick law, whose struts' stops it sees
/// there too).
#[test]
fn rk4_agrees_with_tight_dormand_prince_on_every_shipped_configuration() {
    for p in crate::common::shipped_configs() {
        let name = p.file_stem().unwrap().to_string_lossy().into_owned();
        let fixed = run(&load(&name, &[&format!("solver={{method=\"rk4\", step={}}}", rk4_step(&name))]));
        let mut cfg = load(&name, &[]);
        cfg.solver = gearsim::scenario::Solver::Dopri5 { rtol: 1e-9, atol: 1e-9, max_step: 2e-4, max_steps: 10_000_000, rows_per_step: 1 };
        let tight = run(&cfg);
        if stop_converges(&name, &cfg, [&fixed, &tight, &fixed, &tight]) {
            continue;
        }
        // A touchdown's events (weight on wheels) fire at RK4's first step past them and at
        // the located instant with Dormand–Prince: over 5 s, through derotation, the nose
        // leg's fore-aft loads move by up to 0.5 % with that alone.
        // So do a stick-law strut's stops (the rough runways'): the fore-aft loads, the
        // nose's spring-back of 1.3 kN, move by 0.6 % with that.
        let sticks = cfg.system.legs.iter().any(|l| matches!(&l.oleo, OleoParams::Physical(o) if o.friction.law == FrictionLaw::Stick));
        let located = matches!(cfg.scenario, gearsim::scenario::ScenarioSpec::Touchdown(_) | gearsim::scenario::ScenarioSpec::Rollout(_));
        let tol = if located || sticks { 1e-2 } else { 2e-3 };
        for leg in cfg.system.legs.iter().map(|l| l.name.as_str()) {
            for m in ["peak_vertical_load", "spin_up_load", "spring_back_load", "max_stroke"].map(|m| format!("{leg}_{m}")) {
                let (a, b) = (fixed.metric(&m), tight.metric(&m));
                assert!((a - b).abs() <= tol * b.abs().max(1.0), "{name} {m}: RK4 {a} vs Dormand–Prince {b}");
            }
        }
    }
}

/// Twin wheels — the same built tyre at the same deflection, speed, spin and slip — share
/// one tyre evaluation in the derivative (the second copies the first's contact). It is an
/// optimisation only: the spin-up drop and the braking rig, each built once with their two
/// wheels sharing a tyre and once with two separately built (equal) tyres, which evaluate
/// every contact, end in the same bits after the same evaluations, and the shared build
/// does share the tyre.
#[test]
fn twin_wheels_sharing_a_tyre_evaluation_give_the_same_bits() {
    use gearsim::model::{oleo::OleoModel, tyre::TyreModel};
    use gearsim::scenario::{driver::Quiet, simulate, Scenario};
    use gearsim::system::{Model, Sim};
    use std::sync::Arc;
    for name in ["main_gear_drop_3p05_spinup", "main_gear_braking_dry"] {
        let cfg = load(name, &[]);
        let shared = gearsim::scenario::run::assemble(&cfg).unwrap();
        let w = &shared.legs[0].wheels;
        assert!(w.len() == 2 && Arc::ptr_eq(&w[0].tyre, &w[1].tyre), "{name}: equal tyres share one built model");
        let separate = Arc::new(
            Model::build_with(
                &cfg.system,
                &cfg.events,
                &mut |t| Arc::new(TyreModel::build(t)),
                &mut |o| Arc::new(OleoModel::build(o)),
                &mut Model::catalogue,
            )
            .unwrap(),
        );
        assert!(!Arc::ptr_eq(&separate.legs[0].wheels[0].tyre, &separate.legs[0].wheels[1].tyre));
        let outcome = |model: &Arc<Model>| {
            let mut sim = Sim::new(model.clone());
            gearsim::with_scenario!(&cfg.scenario, s => {
                let (x0, _) = s.initial_state(&mut sim).unwrap();
                simulate(&mut sim, &x0, 0.0, s.duration(), &cfg.solver, &[], &mut gearsim::record::History::new(1), &mut Quiet)
            })
        };
        let (a, b) = (outcome(&shared), outcome(&separate));
        assert_eq!(a.evaluations, b.evaluations, "{name}");
        assert!(a.evaluations > 1000);
        assert_eq!(
            a.final_state.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            b.final_state.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            "{name}"
        );
    }
}

/// `rows_per_step = 3` adds two rows evenly between a Dormand–Prince step's ends, from
/// the continuous extension, where the metrics ask for them (where a peak could rise:
/// `Recorder::needs_between`), and leaves the integration untouched: over 2 s of the rough
/// runway the same steps and final state to the bit, the one-row run's rows among the
/// three-row run's to the bit, either none or two rows between two step ends and one
/// evaluation each, the rows between evenly spaced and on the solution — the aircraft's
/// distance within 0.1 mm of the line between the ends (it rolls at a held 40 m/s, so a
/// row from a stale or a wrong step would be off by tenths of a metre) — and rows between
/// in some steps but not in all. A step's end row, read once for the rows between and
/// recorded as read, is the one-row run's there too — the autothrottle's throttle among
/// it, which jumps at its 20 Hz samples, where the row is read again after the jump.
#[test]
fn rows_between_steps_leave_the_integration_untouched() {
    let o = [
        "scenario.duration=2",
        "scenario.window=1",
        "output.every=1",
        "output.channels=[\"aircraft.x\", \"gear.nose.vertical_load\", \"input.throttle\"]",
    ];
    let one = run(&load("single_aisle_rough_runway", &[&o[..], &["solver.rows_per_step=1"]].concat()));
    let three = run(&load("single_aisle_rough_runway", &[&o[..], &["solver.rows_per_step=3"]].concat()));
    let (a, b) = (&one.result.outcome, &three.result.outcome);
    assert_eq!(a.steps, b.steps);
    assert!(a.steps > 100);
    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.final_state), bits(&b.final_state));
    let (t1, t3) = (column(&one, "time"), column(&three, "time"));
    // Where each of the one-row run's rows sits among the three-row run's.
    let mut at = Vec::with_capacity(t1.len());
    let mut i = 0;
    for &t in t1 {
        while t3[i].to_bits() != t.to_bits() {
            i += 1;
        }
        // Two rows at one instant (a strut's friction switching there) are two rows in both.
        at.push(i);
        i += 1;
    }
    let (x1, x3) = (column(&one, "aircraft.x"), column(&three, "aircraft.x"));
    let (f1, f3) = (column(&one, "gear.nose.vertical_load"), column(&three, "gear.nose.vertical_load"));
    let (u1, u3) = (column(&one, "input.throttle"), column(&three, "input.throttle"));
    let mut with_rows = 0;
    for (k, w) in at.windows(2).enumerate() {
        let (i, n) = (w[0], w[1] - w[0]);
        assert!(n == 1 || n == 3, "{} rows from step end {k} to the next", n);
        assert_eq!(
            (x3[i].to_bits(), f3[i].to_bits(), u3[i].to_bits()),
            (x1[k].to_bits(), f1[k].to_bits(), u1[k].to_bits()),
            "row {k} at the step's end"
        );
        if n == 3 {
            with_rows += 1;
            let h = t3[i + 3] - t3[i];
            for j in 1..3 {
                assert!((t3[i + j] - (t3[i] + h * j as f64 / 3.0)).abs() < 1e-12, "row {} at {}", i + j, t3[i + j]);
                let line = x3[i] + (x3[i + 3] - x3[i]) * j as f64 / 3.0;
                assert!((x3[i + j] - line).abs() < 1e-4, "row {}: x {} against {line}", i + j, x3[i + j]);
            }
        }
    }
    assert_eq!(b.evaluations, a.evaluations + 2 * with_rows, "one evaluation a row between");
    assert!(with_rows > 0 && with_rows < t1.len() - 1, "rows between in {with_rows} of {} steps", t1.len() - 1);
    // The throttle moves at the samples (the row after a jump is read again).
    assert!(u1.windows(2).filter(|w| w[0] != w[1]).count() >= 20, "the autothrottle's samples");
}

/// A sampled controller runs at its own period and holds its output in between (zero-order
/// hold): a 10 ms controller toggling the lift factor changes the input only at multiples of
/// 10 ms — located exactly by the adaptive integrator, on the step grid with RK4 — and runs
/// 101 times in a 1 s drop.
#[test]
fn sampled_controllers_run_at_their_rate_and_hold() {
    use gearsim::scenario::{driver::Quiet, run::select_channels, simulate, Scenario, ScenarioSpec};
    use gearsim::system::{Inputs, SampledController, Scratch, Sim};
    struct Toggle {
        samples: usize,
        lift: usize,
    }
    impl SampledController for Toggle {
        fn period(&self) -> f64 {
            0.01
        }
        fn update(&mut self, _t: f64, _x: &[f64], _s: &Scratch, inputs: &mut Inputs) {
            self.samples += 1;
            inputs.hold(self.lift, if self.samples % 2 == 0 { 1.0 } else { 0.95 });
        }
    }
    for solver in ["", RK4] {
        let cfg =
            if solver.is_empty() { load("main_gear_drop_3p05_vertical", &[]) } else { load("main_gear_drop_3p05_vertical", &[solver]) };
        let model = gearsim::scenario::run::assemble(&cfg).unwrap();
        let mut sim = Sim::new(model.clone());
        let ScenarioSpec::DropTest(d) = &cfg.scenario else { unreachable!("a drop-test configuration") };
        let (x0, _) = d.initial_state(&mut sim).unwrap();
        let lift = model.lift_input();
        sim.ws.controllers.add(Box::new(Toggle { samples: 0, lift }), 0.0);
        let ch = select_channels(&model, &["input.lift_factor".to_string()], &cfg.path).unwrap();
        let mut h = gearsim::record::History::new(1);
        let out = simulate(&mut sim, &x0, 0.0, d.duration(), &cfg.solver, &ch, &mut h, &mut Quiet);
        assert_eq!(out.status, RunStatus::Completed);
        let (t, l) = (h.column("time").unwrap(), h.column("input.lift_factor").unwrap());
        let mut changes = 0;
        for i in 1..t.len() {
            if l[i] != l[i - 1] {
                changes += 1;
                let k = (t[i] / 0.01).round();
                assert!((t[i] - k * 0.01).abs() < 1e-8, "solver {solver:?}: the input changed at t = {} between samples", t[i]);
            }
        }
        assert_eq!(changes, 100, "solver {solver:?}");
    }
}

/// The linearisation of a rolling main gear at its static point reproduces the analytic
/// vertical modes: the sprung carriage M on the strut's gas spring k_s, the unsprung mass
/// m_u (piston, axle, brakes, wheels) on the tyres' stiffness k_t, with the strut's
/// friction and the tyres' damping taken out (the orifice's quadratic damping has no
/// slope at rest). The two frequencies are the roots of
/// M·m_u·ω⁴ − (M·(k_s + k_t) + m_u·k_s)·ω² + k_s·k_t = 0, with k_s and k_t the slopes of
/// the strut's and tyres' force laws at the trimmed stroke and deflection; they agree to
/// 1e-6. The wheel-hop frequency is within 1 % of its textbook estimate √((k_t + k_s)/m_u).
#[test]
fn linearised_bounce_modes_are_the_two_mass_closed_form() {
    use gearsim::scenario::{linearise::linearise_case, Scenario, ScenarioSpec};
    let o = [
        "gear.main.oleo.friction.seal_coefficient=0",
        "gear.main.oleo.friction.bearing_coefficient=0",
        "tyre.vertical_damping=0",
        "scenario.brake_pressure=0",
    ];
    let cfg = load("main_gear_braking_dry", &o);
    let lin = linearise_case(&cfg, None, &[]).unwrap();
    // The static point and the slopes of the force laws there.
    let model = gearsim::scenario::run::assemble(&cfg).unwrap();
    let mut sim = gearsim::system::Sim::new(model.clone());
    let ScenarioSpec::Braking(s) = &cfg.scenario else { unreachable!("a braking rig") };
    let (x0, _) = s.initial_state(&mut sim).unwrap();
    let leg = &model.legs[0];
    let body = model.airframe.motion(&x0[model.airframe_offset..]);
    let k = model.leg_kinematics(leg, &body, &x0);
    let h = 1e-6;
    let ks = (leg.oleo.forces(k.stroke + h, 0.0, 0.0).total - leg.oleo.forces(k.stroke - h, 0.0, 0.0).total) / (2.0 * h);
    let delta = leg.wheels[0].tyre.radius + k.axle.z;
    let kt: f64 = leg.wheels.iter().map(|w| (w.tyre.elastic_force(delta + h) - w.tyre.elastic_force(delta - h)) / (2.0 * h)).sum();
    let (big_m, mu) = (model.drop_weight() / G - leg.axle.mass, leg.axle.mass);
    let b = big_m * (ks + kt) + mu * ks;
    let disc = (b * b - 4.0 * big_m * mu * ks * kt).sqrt();
    let hz = |w2: f64| w2.sqrt() / (2.0 * std::f64::consts::PI);
    let (body_hz, hop_hz) = (hz((b - disc) / (2.0 * big_m * mu)), hz((b + disc) / (2.0 * big_m * mu)));
    let near = |f: f64| lin.modes.iter().map(|m| m.natural_frequency).min_by(|a, b| (a - f).abs().total_cmp(&(b - f).abs())).unwrap();
    eprintln!(
        "k_s {ks:.4e} N/m, k_t {kt:.4e} N/m: body {body_hz:.6} Hz (linearised {:.6}), hop {hop_hz:.6} Hz (linearised {:.6})",
        near(body_hz),
        near(hop_hz)
    );
    for f in [body_hz, hop_hz] {
        assert!((near(f) / f - 1.0).abs() < 1e-6, "closed form {f} Hz, linearised {} Hz", near(f));
    }
    assert!((hop_hz / hz((kt + ks) / mu) - 1.0).abs() < 1e-2, "hop {hop_hz} Hz against √((k_t + k_s)/m_u)");
}

/// `method = "auto"`, which the vertical drops ship: Dormand–Prince hands over to the
/// Rosenbrock–W method once the wheels have left the platform and the unsprung mass hangs
/// on its recoil orifice (an eigenvalue near −1 400 s⁻¹ that holds Dormand–Prince alone to
/// 2–3 ms steps). The hand-over comes after the impact, so the drop metrics are Dormand–
/// Prince's to 1e-9 (equal bits seen, the spring-back load to 1e-11: the stiff phase must
/// not start during the impact); the energy balance closes to 5e-4 of the energy to
/// absorb (1.6e-4 seen: the third-order stiff phase integrates the ledger less closely
/// than the fifth-order explicit one's 1e-5), and it takes at most 70 % of Dormand–
/// Prince's derivative evaluations (64 % seen: 1 737 against 2 735).
#[test]
fn auto_switching_agrees_with_dormand_prince_on_the_vertical_drops_in_fewer_evaluations() {
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1.0);
    for name in ["main_gear_drop_3p05_vertical", "main_gear_drop_3p66_vertical"] {
        let cfg = load(name, &[]);
        assert!(matches!(cfg.solver, gearsim::scenario::Solver::Auto { .. }), "{name} ships method = \"auto\"");
        let dp = run(&load(name, &["solver.method=\"dopri5\""]));
        let auto = run(&cfg);
        assert!(matches!(auto.result.outcome.status, RunStatus::Completed));
        let peak = "main_peak_vertical_load";
        assert!(rel(auto.metric(peak), dp.metric(peak)) < 1e-9, "{name} {peak}: {} vs {}", auto.metric(peak), dp.metric(peak));
        for m in ["main_max_stroke", "main_max_tyre_deflection", "main_strut_efficiency", "main_spring_back_load"] {
            assert!(rel(auto.metric(m), dp.metric(m)) < 1e-9, "{name} {m}: {} vs {}", auto.metric(m), dp.metric(m));
        }
        assert!(auto.result.energy_balance_error < 5e-4, "{name}: {}", auto.result.energy_balance_error);
        let (a, d) = (auto.result.outcome.evaluations, dp.result.outcome.evaluations);
        assert!(10 * a <= 7 * d, "{name}: {a} evaluations against {d}");
    }
}

/// The stick law holds a strut until the load on it has changed by the breakout force,
/// then lets it slide; the regularised law lets it creep from the start. The single-aisle
/// main gear stands on the shaker platform under its mass (no excitation), trimmed where
/// its gas force carries the load; the lift factor then ramps from 0 to 0.1 over 10 s,
/// unloading the strut quasi-statically. The oleo's friction with no drag is its seal
/// friction, μ_s = 0.02 of the gas force F_g, times the Stribeck factor
/// S(ṡ) = 1 + 0.3·exp(−(ṡ/0.02 m/s)²) (breakout factor 1.3 at rest). So the strut must be
/// held — its stroke within 1 µm of the trim's — until the friction it needs, gas force
/// less strut load, reaches 1.3·μ_s·F_g; the friction must never exceed F_c·S(ṡ) (0.1 %);
/// and past breakout the strut extends, sliding against μ_s·F_g·S(ṡ) within 0.5 %. Under
/// the regularised law (v_r = 0.01 m/s) the strut has crept by over 1 mm before the
/// friction reaches 0.95 of the breakout force.
#[test]
fn the_stick_law_holds_a_strut_to_its_breakout_force() {
    let events = "\n[[events]]\ninput = \"lift_factor\"\nwhen = { time = 0.5 }\nramp_to = 0.1\nramp_time = 10.0\n";
    let o = ["scenario.amplitude=1e-12", "scenario.duration=10", "output.every=1", "output.channels=[\"all\"]"];
    let ran = |law: &str| {
        let law = format!("strut_friction={{law=\"{law}\"}}");
        let (_d, cfg) = crate::common::load_with("main_gear_shaker_ground", events, &[o[0], o[1], o[2], o[3], &law]);
        run(&cfg)
    };
    let (stick, regularised) = (ran("stick"), ran("regularised"));
    // The friction's limit μ_s·F_g·S(ṡ), and its breakout value at rest.
    let limits = |r: &crate::common::Ran| -> (Vec<f64>, Vec<f64>) {
        let (g, v) = (column(r, "gear.main.oleo.gas_force"), column(r, "gear.main.oleo.stroke_rate"));
        let limit = g.iter().zip(v).map(|(g, v)| 0.02 * g * (1.0 + 0.3 * (-(v / 0.02).powi(2)).exp())).collect();
        (limit, g.iter().map(|g| 1.3 * 0.02 * g).collect())
    };
    let (s, f) = (column(&stick, "gear.main.oleo.stroke"), column(&stick, "gear.main.oleo.friction_force"));
    let (limit, breakout) = limits(&stick);
    let s0 = s[0];
    let out = f.iter().zip(&breakout).position(|(f, b)| f.abs() >= 0.999 * b).expect("the strut breaks out");
    for i in 0..s.len() {
        assert!(f[i].abs() <= 1.001 * limit[i], "row {i}: friction {} N past its limit {} N", f[i], limit[i]);
        if i < out {
            assert!(
                (s[i] - s0).abs() < 1e-6,
                "row {i}: stroke {} m moved from {s0} m, the friction at {} of breakout",
                s[i],
                f[i] / breakout[i]
            );
        }
    }
    let last = s.len() - 1;
    eprintln!("held for {out} rows; stroke {s0} → {} m; sliding friction {} N against {} N", s[last], f[last], limit[last]);
    assert!(out > 20 && s0 - s[last] > 1e-3, "{out} rows held; the stroke went from {s0} to {} m", s[last]);
    assert!((f[last] / -limit[last] - 1.0).abs() < 5e-3, "sliding against {} N, its limit {} N", f[last], limit[last]);
    let t_out = column(&stick, "time")[out];
    let (t, s) = (column(&regularised, "time"), column(&regularised, "gear.main.oleo.stroke"));
    let i = t.iter().position(|&t| t >= t_out).unwrap();
    assert!(s[0] - s[i] > 1e-3, "by {t_out} s the regularised law crept by only {} m", s[0] - s[i]);
}
