//! The beam-element leg (`model/beam.rs`) in the time model: a leg built from its geometry
//! runs as the lumped leg with the stiffness its elements find, its stays mirror with the
//! leg, and `gearsim check` reports its stiffness and modes.

use crate::common::{gearsim, load, root, run};

const BEAM_DROP: &str = "main_gear_drop_3p05_beam";

/// The shipped beam-leg drop is, to the bit, the lumped-leg drop whose fore–aft stiffness
/// is the one the beam's elements give at the axle: the beam enters the time model
/// through its static axle stiffness and nothing else — which the spin-up and spring-back
/// feel: against the shipped lumped leg (4 MN/m) the beam leg's 5.94 MN/m moves both
/// (320 against 365 kN and 222 against 283 kN: the leg's period against the spin-up's
/// time sets the dynamic overshoot).
#[test]
fn a_beam_leg_runs_as_the_lumped_leg_with_its_stiffness() {
    let beam_cfg = load(BEAM_DROP, &[]);
    let leg = &beam_cfg.system.legs[0];
    let mass = leg.axle_mass();
    let resolved = leg.structure.resolved(mass);
    let (k, c) = (resolved.fore_aft_stiffness, resolved.fore_aft_damping);
    assert!((5.5e6..6.5e6).contains(&k), "{k}");
    assert!((c / (2.0 * 0.02 * (k * mass).sqrt()) - 1.0).abs() < 1e-12, "{c}");
    let beam = run(&beam_cfg);
    let lumped = run(&load(
        "main_gear_drop_3p05_spinup",
        &[&format!("structure.fore_aft_stiffness={k:e}"), &format!("structure.fore_aft_damping={c:e}")],
    ));
    assert_eq!(beam.metrics, lumped.metrics, "the beam leg against the lumped leg at {k} N/m, {c} N·s/m");
    let shipped = run(&load("main_gear_drop_3p05_spinup", &[]));
    for m in ["main_spin_up_load", "main_spring_back_load"] {
        let (b, l) = (beam.metric(m), shipped.metric(m));
        assert!((b / l - 1.0).abs() > 0.05, "{m}: beam leg {b}, lumped {l}");
    }
}

/// A mirrored leg's stays end on the airframe mirrored: a side stay pulled forward as
/// well as inboard couples the axle's fore–aft and side stiffness, with the opposite sign
/// on the mirrored leg, and the two legs' own stiffnesses alike.
#[test]
fn a_mirrored_beam_legs_stays_are_mirrored() {
    let dir = tempfile::tempdir().unwrap();
    let leg = std::fs::read_to_string(root().join("studies/components/leg/single_aisle_main_beam.toml"))
        .unwrap()
        .replace("to = [0.0, 1.3, -0.2]", "to = [0.6, 1.3, -0.2]");
    let leg_path = dir.path().join("main_beam.toml");
    std::fs::write(&leg_path, leg).unwrap();
    let src = std::fs::read_to_string(root().join("studies/configs/single_aisle_rolled_landing_3p05.toml")).unwrap();
    let line = "structure = \"../components/leg/single_aisle_main.toml\"";
    assert!(src.contains(line));
    let text = src
        .replace(line, &format!("structure = \"{}\"", leg_path.display()))
        .replace("../components", &root().join("studies/components").display().to_string());
    let p = dir.path().join("rolled_beam.toml");
    std::fs::write(&p, text).unwrap();
    let cfg = gearsim::config::load(&p, &[]).unwrap_or_else(|e| panic!("{e}"));
    let by_name = |n: &str| {
        let leg = cfg.system.legs.iter().find(|l| l.name == n).unwrap();
        leg.structure.resolved(leg.axle_mass())
    };
    let (left, right) = (by_name("left_main"), by_name("right_main"));
    assert!(left.fore_side_stiffness.abs() > 0.05 * left.fore_aft_stiffness, "{}", left.fore_side_stiffness);
    assert_eq!(left.fore_side_stiffness, -right.fore_side_stiffness);
    assert_eq!((left.fore_aft_stiffness, left.side_stiffness), (right.fore_aft_stiffness, right.side_stiffness));
    // And the aircraft lands on them: the run completes with the energy ledger closed.
    let r = run(&cfg);
    assert_eq!(r.outcome.status, gearsim::scenario::RunStatus::Completed);
}

/// `gearsim check` on the beam-leg drop reports the axle's stiffness and the leg's first
/// modes with the axle's 530 kg (unsprung mass and two wheels): the first fore–aft
/// bending mode near the lumped estimate √(k/m)/2π, lowered a little by the leg's own
/// mass; and what a reduction to those modes leaves as residual flexibility.
#[test]
fn check_reports_the_beam_legs_stiffness_and_modes() {
    let out = gearsim().args(["check", &format!("studies/configs/{BEAM_DROP}.toml")]).current_dir(root()).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("gear.main.structure: beam leg, the axle carrying 530 kg"), "{text}");
    assert!(text.contains("axle stiffness: fore-aft 5.9"), "{text}");
    let mode1 = text.lines().find(|l| l.contains("mode 1:")).unwrap_or_else(|| panic!("{text}"));
    assert!(mode1.contains("fore-aft bending"), "{mode1}");
    let f: f64 = mode1.split_whitespace().nth(2).unwrap().parse().unwrap();
    let lumped = (5.9368e6_f64 / 530.0).sqrt() / std::f64::consts::TAU;
    assert!(f < lumped && f > 0.9 * lumped, "{f} against {lumped} Hz");
    assert!(text.contains("past the first 5 modes, the residual flexibility"), "{text}");
}

/// The beam leg's damping ratio is the damping of the axle's fore–aft mode: linearised
/// hanging in the air (0.5 m above the platform, the strut on its extension stop), the
/// drop rig's mode in which the axle (m, 530 kg) swings fore and aft against the drop
/// mass (M) on the leg's stiffness k has the natural frequency √(k·(1/m + 1/M))/2π and
/// the damping ratio ζ·√(1 + m/M) (the damper c = 2ζ√(k·m) on the two-mass system's
/// reduced mass), within 0.5 %, at ζ = 0.02 and 0.08.
#[test]
fn the_beam_legs_damping_ratio_is_its_fore_aft_modes() {
    for z in [0.02, 0.08] {
        let cfg = load(BEAM_DROP, &["scenario.initial_clearance=0.5", &format!("structure.beam.damping_ratio={z}")]);
        let leg = &cfg.system.legs[0];
        let (m, k) = (leg.axle_mass(), leg.structure.resolved(1.0).fore_aft_stiffness);
        let big = cfg.system.aircraft.mass();
        let lin = gearsim::scenario::linearise::linearise_case(&cfg, None, &[]).unwrap();
        let f = (k * (1.0 / m + 1.0 / big)).sqrt() / std::f64::consts::TAU;
        let mode = lin
            .modes
            .iter()
            .filter(|md| md.imag > 0.0)
            .min_by(|a, b| (a.natural_frequency - f).abs().total_cmp(&(b.natural_frequency - f).abs()))
            .unwrap();
        let zeta = z * (1.0 + m / big).sqrt();
        assert!((mode.natural_frequency / f - 1.0).abs() < 5e-3, "{} against {f} Hz", mode.natural_frequency);
        assert!((mode.damping_ratio / zeta - 1.0).abs() < 5e-3, "ζ {} against {zeta}", mode.damping_ratio);
    }
}
