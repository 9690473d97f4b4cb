//! One test per bug found, each opening with what the bug was (rapier's and ripgrep's
//! habit). The expected values come from an independent solution of the same equations
//! (Dormand–Prince at tight tolerance) or from a closed form, as each test says.

use gearsim::scenario::{RunStatus, Solver};

use crate::common::{column, gearsim, load, run, RK4};

/// The tight-tolerance adaptive solution of a configuration, the reference of the
/// fixed-step runs below.
fn reference(name: &str, overrides: &[&str]) -> crate::common::Ran {
    let mut cfg = load(name, overrides);
    cfg.solver = Solver::Dopri5 { rtol: 1e-9, atol: 1e-9, max_step: 1e-4, max_steps: 10_000_000, rows_per_step: 1 };
    run(&cfg)
}

/// Bug: the tyre's slip law σ_e·κ̇ = V_sx − (V_r + v₀)·κ has the eigenvalue
/// (V_r + v₀)/σ_e, and past the friction peak σ_e falls to 5 % of σ. With a 0.15 m
/// relaxation length at 70 m/s that is 9 400 /s, past RK4's stability limit at the 0.4 ms
/// default step (h·λ < 2.78): the spin-up drop diverged at 0.21 s with a non-finite slip.
/// Fixed: the step-aware relaxation rate (model/tyre.rs). The spin-up load now matches the
/// tight-tolerance adaptive solution (416.7 kN) to 1 %.
#[test]
fn short_relaxation_length_slip_state_is_stable_at_the_default_step() {
    let o = [RK4, "tyre.longitudinal.relaxation_length=0.15"];
    let r = run(&load("main_gear_drop_3p05_spinup", &o));
    assert_eq!(r.outcome.status, RunStatus::Completed);
    let exact = reference("main_gear_drop_3p05_spinup", &o).metric("main_spin_up_load");
    let got = r.metric("main_spin_up_load");
    assert!((got - exact).abs() / exact < 0.01, "spin-up {got} vs {exact}");
}

/// Bug: a 0.4 m relaxation length at 150 m/s (h·λ = 3.0 in the sliding phase) stayed
/// finite but wrong: spin-up 241 kN where the converged solution gives 353 kN. Fixed by
/// the step-aware relaxation rate; now within 1 % of the tight-tolerance solution.
#[test]
fn fast_sliding_relaxation_gives_the_converged_spin_up_load() {
    let o = [RK4, "tyre.longitudinal.relaxation_length=0.4", "scenario.forward_speed=150"];
    let got = run(&load("main_gear_drop_3p05_spinup", &o)).metric("main_spin_up_load");
    let exact = reference("main_gear_drop_3p05_spinup", &o).metric("main_spin_up_load");
    assert!((got - exact).abs() / exact < 0.01, "spin-up {got} vs {exact}");
}

/// Bug: a relaxation too fast for the step to resolve passed the checks silently. Now a
/// configuration whose small-slip relaxation time σ/V spans fewer than two steps is
/// refused, naming the relaxation length, the speed and the step.
#[test]
fn a_relaxation_too_fast_for_the_step_is_refused() {
    let o = gearsim()
        .args(["check", crate::common::example("main_gear_drop_3p05_spinup").to_str().unwrap()])
        .args(["--set", RK4, "--set", "tyre.longitudinal.relaxation_length=0.05", "--set", "scenario.forward_speed=150"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("relaxation_length") && e.contains("150.0 m/s") && e.contains("solver.step = 0.4 ms") && e.contains("dopri5"),
        "{e}"
    );
}

/// Bug: the shipped strut compressed its gas isothermally (n = 1), which suits slow
/// taxiing but not a landing impact, where the compression is nearly adiabatic (the
/// package gearsim follows compresses the oleo gas adiabatically); n = 1 under-predicts
/// the peak. The shipped index is now 1.3, and with this data set it raises the vertical
/// 3.05 m/s peak by about 9 % over n = 1.
#[test]
fn shipped_oleo_uses_an_impact_gas_index() {
    let cfg = load("main_gear_drop_3p05_vertical", &[]);
    let gearsim::model::oleo::OleoParams::Physical(o) = &cfg.system.legs[0].oleo else { panic!("physical oleo") };
    assert!((1.1..=1.4).contains(&o.gas.polytropic_index), "n = {}", o.gas.polytropic_index);
    let hot = run(&cfg).metric("main_peak_vertical_load");
    let iso = run(&load("main_gear_drop_3p05_vertical", &["oleo.gas.polytropic_index=1.0"])).metric("main_peak_vertical_load");
    let rise = hot / iso - 1.0;
    assert!((0.06..0.12).contains(&rise), "n = 1.3 raises the peak by {:.1} %", rise * 100.0);
}

/// Bug: on a bump the stylus force was purely vertical, so the fixed runway did work on the
/// gear (∫F_z·h′·u dt was booked as external work to balance the energy). The force is now
/// normal to the surface, with the fore–aft part −F_z·h′: the external work is the lift's
/// alone, ∫−L·w dt from the recorded channels, and the slope load is what F_z·h′ gives.
#[test]
fn a_bump_pushes_back_and_the_fixed_runway_does_no_work() {
    let cfg = load(
        "main_gear_drop_3p05_spinup",
        &[
            RK4,
            "runway.bumps=[{start = 20.0, length = 5.0, height = 0.03}]",
            "output.every=1",
            "output.channels=[\"all\"]",
            "scenario.sink_rate=1.0",
        ],
    );
    let r = run(&cfg);
    assert_eq!(r.outcome.status, RunStatus::Completed);
    let t = column(&r, "time");
    let lift = column(&r, "aircraft.lift");
    let w = column(&r, "aircraft.w");
    let mut lift_work = 0.0;
    for i in 1..t.len() {
        lift_work += -0.5 * (lift[i] * w[i] + lift[i - 1] * w[i - 1]) * (t[i] - t[i - 1]);
    }
    let ledger = *column(&r, "energy.external_work").last().unwrap();
    assert!((ledger - lift_work).abs() < 1e-4 * lift_work.abs(), "ledger {ledger} J vs lift work {lift_work} J");
    assert!(r.energy_balance_error < 1e-5, "{}", r.energy_balance_error);
    // The rising flank pushes the gear aft: up to F_z·max h′ = F_z·π·a/ℓ.
    let slope = column(&r, "gear.main.slope_load");
    let fz = column(&r, "gear.main.vertical_load");
    let (i, peak) = slope.iter().enumerate().fold((0, 0.0f64), |b, (i, &v)| if v > b.1 { (i, v) } else { b });
    assert!(
        peak > 0.5 * fz[i] * std::f64::consts::PI * 0.03 / 5.0 && peak <= fz[i] * std::f64::consts::PI * 0.03 / 5.0 * 1.0001,
        "slope load {peak} N at F_z {} N",
        fz[i]
    );
}

/// Bug: the shipped strut's bearing geometry (0.35 m separation, 0.9 m to the axle) was not
/// that of the data set it cites (a = 875 mm between bearings, b = 605 mm lower bearing to
/// axle), and the bearing friction it sets drives the spin-up load: μ_b = 0.035, 0.07 and
/// 0.10 moved the 3.05 m/s spin-up peak by ±14 %. The geometry is now the data set's, and
/// the studies sample μ_b; here the spin-up load must rise with μ_b.
#[test]
fn bearing_geometry_is_the_data_sets_and_bearing_friction_matters() {
    let cfg = load("main_gear_drop_3p05_spinup", &[]);
    let gearsim::model::oleo::OleoParams::Physical(o) = &cfg.system.legs[0].oleo else { panic!("physical oleo") };
    assert_eq!((o.friction.bearing_separation, o.friction.axle_to_lower_bearing), (0.875, 0.605));
    let spin = |mu: f64| {
        run(&load("main_gear_drop_3p05_spinup", &[&format!("oleo.friction.bearing_coefficient={mu}")])).metric("main_spin_up_load")
    };
    let (lo, mid, hi) = (spin(0.035), spin(0.07), spin(0.10));
    assert!(lo < mid && mid < hi, "spin-up load against μ_b: {lo} {mid} {hi}");
    for s in ["drop_envelope", "drop_sobol"] {
        let text = std::fs::read_to_string(crate::common::root().join(format!("studies/{s}.toml"))).unwrap();
        assert!(text.contains("oleo.friction.bearing_coefficient"), "{s} samples the bearing friction");
    }
}

/// Bug: per-position tyres (`[gear.<leg>.tyre_at]`) were read from the shallow copy the
/// legs are read from, whose component tables are placeholders: every entry was refused
/// as "invalid type: integer `0`, expected struct TyreParams". Fixed: the tyre's table is
/// taken from the document. A drop with the second wheel's tyre burst
/// (`tyre/46x17R20_burst.toml`) now runs: the burst tyre, its flange 0.25 m above the
/// intact tyre's tread, never reaches the platform, so the intact tyre takes the whole
/// load and deflects more than half as much again as in the drop on two intact tyres; the
/// rim margin is each tyre's against its own rim (the burst tyre's untouched 0.06 m).
#[test]
fn a_burst_tyre_on_one_position_leaves_the_load_to_the_other() {
    let burst = crate::common::root().join("studies/components/tyre/46x17R20_burst.toml");
    let extra = format!("\n[gear.main.tyre_at]\n1 = \"{}\"\n", burst.display());
    let (_d, cfg) = crate::common::load_with("main_gear_drop_3p05_spinup", &extra, &["output.channels=[\"all\"]"]);
    let r = run(&cfg);
    assert_eq!(r.outcome.status, RunStatus::Completed);
    assert!(column(&r, "gear.main.wheel[1].tyre.vertical_force").iter().all(|&f| f == 0.0));
    let intact = run(&load("main_gear_drop_3p05_spinup", &[]));
    let (one, two) = (r.metric("main_max_tyre_deflection"), intact.metric("main_max_tyre_deflection"));
    assert!(one > 1.5 * two, "one tyre {one} m, two {two} m");
    assert!((r.metric("main_tyre_bottoming_margin") - 0.06).abs() < 1e-12, "{}", r.metric("main_tyre_bottoming_margin"));
}

/// Bug: the Schur decomposition behind the modes had no bound on its QR sweeps, and on the
/// nose-gear rig at 5 m/s without a damper (its two tyres' tread twists give a triple real
/// eigenvalue, in units far from the wheel speeds') it cycled for ever: the shimmy map
/// hung. Fixed: A is balanced (Parlett–Reinsch) and the sweeps are bounded. The modes now
/// come back, and their eigenvalues sum to A's trace (each complex pair counted twice) to
/// 1e-9 of the largest.
#[test]
fn modes_of_a_rig_with_repeated_tread_modes_converge() {
    let cfg =
        load("nose_gear_shimmy_rig", &["scenario.speed=5", "gear.nose.steering.shimmy_damper.linear=0", "scenario.vertical_load=80000"]);
    let lin = gearsim::scenario::linearise::linearise_case(&cfg, None, &[]).unwrap();
    assert_eq!(lin.modes.iter().map(|m| if m.imag > 0.0 { 2 } else { 1 }).sum::<usize>(), lin.states.len());
    let sum: f64 = lin.modes.iter().map(|m| if m.imag > 0.0 { 2.0 * m.real } else { m.real }).sum();
    let biggest = lin.modes.iter().map(|m| m.real.hypot(m.imag)).fold(0.0, f64::max);
    assert!((sum - lin.a.trace()).abs() < 1e-9 * biggest, "Σλ {sum} against tr A {}", lin.a.trace());
}

/// Bug: the contact functions the adaptive integrator locates measured a tyre's deflection
/// from the runway under it, not from the shaker platform raised on it as the derivative
/// does (`h + raised`), so a tyre leaving or meeting a moving platform was stopped on
/// where it was millimetres off the contact. Fixed: the located functions add each leg's
/// platform raise (scenario/driver.rs, `Located::raise`). The platform shaken hard enough
/// to throw the tyres off it (0.1 m at 5 Hz: 10 g against the 1 g that holds the mass
/// down, so the strut runs out to its stop and the tyres leave): the tyre's gap to the
/// platform, R₀ + z_axle + e (the deflection channel stops at 0 off the ground, so the
/// gap is rebuilt from the axle's height and the platform's raise e, R₀ from a row in
/// contact), passes through a row within 1 µm of zero at every change of sign (before the
/// fix it jumped from +0.9 to −2.0 mm between two rows).
#[test]
fn a_tyre_thrown_off_the_shaker_platform_is_stopped_on_as_it_leaves_and_lands() {
    let overrides =
        ["scenario.amplitude=0.1", "scenario.frequency=5", "scenario.duration=1.5", "output.every=1", "output.channels=[\"all\"]"];
    let mut cfg = load("main_gear_shaker_ground", &overrides);
    if let gearsim::scenario::ScenarioSpec::Shaker(s) = &mut cfg.scenario {
        s.to_frequency = None;
    }
    let r = run(&cfg);
    let t = column(&r, "time");
    let d = column(&r, "gear.main.wheel[0].tyre.deflection");
    let z = column(&r, "gear.main.axle.z");
    let e = column(&r, "input.gear.main.ground_elevation");
    let deepest = (0..d.len()).max_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap();
    let r0 = d[deepest] - z[deepest] - e[deepest];
    let gap: Vec<f64> = z.iter().zip(e).map(|(z, e)| r0 + z + e).collect();
    for k in 0..d.len() {
        if d[k] > 0.0 {
            assert!((gap[k] - d[k]).abs() < 1e-12, "t = {}: rebuilt {} against {}", t[k], gap[k], d[k]);
        }
    }
    let on = |g: f64| g.abs() < 1e-6;
    let mut changes = 0;
    for k in 1..gap.len() {
        let (a, b) = (gap[k - 1], gap[k]);
        assert!(
            on(a) || on(b) || a.signum() == b.signum(),
            "the tyre crossed the platform between rows: {a:.3e} m at t = {:.6} s, {b:.3e} m at {:.6} s",
            t[k - 1],
            t[k]
        );
        changes += usize::from(on(b) && !on(a));
    }
    assert!(changes >= 8, "the tyre left and met the platform {changes} times");
}

/// Bug: an event that sets an input (`set = …`, a table) makes the outputs jump at its
/// instant, but the time history had only the row after it, so a plot drew a slope from
/// the row before the step instead of the step, and a peak just before it was read at the
/// previous row. Fixed: the driver records the row before the jump too (as it did for the
/// stick law's switches), from the evaluation there. The drop's lift set from 1 to 0.5 W
/// at 50 ms: two rows at that instant, the lift factor 1 then 0.5 and the drop mass's
/// load factor jumping with it; a ramp starting there from the value in force jumps
/// nothing and records one row.
#[test]
fn an_input_set_by_an_event_records_the_row_before_its_jump() {
    let rows_at = |action: &str| {
        let extra = format!("\n[[events]]\ninput = \"lift_factor\"\nwhen = {{ time = 0.05 }}\n{action}\n");
        let (_dir, cfg) = crate::common::load_with("main_gear_drop_3p05_spinup", &extra, &["output.every=1", "output.channels=[\"all\"]"]);
        let r = run(&cfg);
        let (t, lift, n) = (column(&r, "time"), column(&r, "input.lift_factor"), column(&r, "aircraft.load_factor"));
        (0..t.len()).filter(|&i| (t[i] - 0.05).abs() < 1e-12).map(|i| (lift[i], n[i])).collect::<Vec<_>>()
    };
    let set = rows_at("set = 0.5");
    assert_eq!(set.len(), 2, "{set:?}");
    assert_eq!((set[0].0, set[1].0), (1.0, 0.5));
    assert!((set[0].1 - set[1].1).abs() > 0.1, "the load factor jumps with the lift: {set:?}");
    let ramp = rows_at("ramp_to = 0.5\nramp_time = 0.1");
    assert_eq!(ramp.len(), 1, "{ramp:?}");
}
