//! Bad input: every class of configuration error gives a message naming the file, the
//! field, the value and the rule, exit code 2, and writes nothing.

use crate::common::{edit, example, gearsim, load_on_runway, root, scratch_studies};

/// Runs `gearsim run` on the (broken) spin-up example in a scratch copy; returns stderr
/// after checking the exit code and that no results folder was created.
fn run_broken(dir: &tempfile::TempDir, extra: &[&str]) -> String {
    let out = dir.path().join("results/should_not_exist");
    let cfg = dir.path().join("studies/configs/main_gear_drop_3p05_spinup.toml");
    let o = gearsim().arg("run").arg(&cfg).arg("--out").arg(&out).args(extra).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "exit code, stderr: {err}");
    assert!(!out.exists(), "a failing configuration must write nothing");
    let chk = gearsim().arg("check").arg(&cfg).args(extra).output().unwrap();
    assert_eq!(chk.status.code(), Some(2), "check must fail too");
    err
}

fn comp(dir: &tempfile::TempDir, rel: &str) -> std::path::PathBuf {
    dir.path().join("studies/components").join(rel)
}

#[test]
fn unknown_field_names_file_and_field() {
    let d = scratch_studies();
    edit(&comp(&d, "oleo/single_aisle_main.toml"), "discharge_coefficient = 0.69", "discharge_coeficient = 0.69");
    let e = run_broken(&d, &[]);
    assert!(e.contains("single_aisle_main.toml") && e.contains("discharge_coeficient") && e.contains("unknown field"), "{e}");
}

#[test]
fn missing_file_names_the_reference() {
    let d = scratch_studies();
    edit(&d.path().join("studies/configs/main_gear_drop_3p05_spinup.toml"), "tyre/46x17R20.toml", "tyre/46x17R21.toml");
    let e = run_broken(&d, &[]);
    assert!(e.contains("gear.main.tyre") && e.contains("46x17R21.toml") && e.contains("cannot be read"), "{e}");
}

#[test]
fn non_positive_mass_is_refused() {
    let d = scratch_studies();
    edit(&comp(&d, "aircraft/single_aisle_main_drop.toml"), "mass = 33370.0", "mass = -5.0");
    let e = run_broken(&d, &[]);
    assert!(e.contains("single_aisle_main_drop.toml") && e.contains("`mass` = -5") && e.contains("greater than 0"), "{e}");
}

#[test]
fn orifice_not_smaller_than_hydraulic_area_is_refused() {
    let d = scratch_studies();
    edit(&comp(&d, "oleo/single_aisle_main.toml"), "net_area = [4.7e-4, 4.7e-4,", "net_area = [4.7e-4, 0.02,");
    let e = run_broken(&d, &[]);
    assert!(e.contains("orifice.net_area[1]") && e.contains("0.02") && e.contains("smaller than the hydraulic area"), "{e}");
}

#[test]
fn swept_volume_beyond_gas_volume_is_refused() {
    let d = scratch_studies();
    edit(&comp(&d, "oleo/single_aisle_main.toml"), "volume = 0.0179", "volume = 0.012");
    let e = run_broken(&d, &[]);
    assert!(e.contains("gas.volume") && e.contains("0.012") && e.contains("swept gas volume"), "{e}");
}

#[test]
fn non_monotonic_tables_are_refused() {
    let d = scratch_studies();
    edit(&comp(&d, "tyre/46x17R20.toml"), "340e3, 480e3", "340e3, 300e3");
    edit(&comp(&d, "oleo/single_aisle_main.toml"), "stroke   = [0.0,    0.22,   0.24,", "stroke   = [0.0,    0.24,   0.22,");
    let e = run_broken(&d, &[]);
    assert!(e.contains("46x17R20.toml") && e.contains("vertical.force") && e.contains("increase with deflection"), "{e}");
    assert!(e.contains("orifice.stroke[2]") && e.contains("increase strictly"), "{e}");
    assert!(e.contains("2 problems") || e.contains("problems:"), "all problems are reported at once: {e}");
}

#[test]
fn syntax_error_gives_the_line() {
    let d = scratch_studies();
    edit(&comp(&d, "wheel/single_aisle_main.toml"), "inertia = 25.0", "inertia = = 25.0");
    let e = run_broken(&d, &[]);
    assert!(e.contains("wheel/single_aisle_main.toml") && e.contains("not valid TOML") && e.contains("line 2"), "{e}");
}

#[test]
fn bad_overrides_name_the_path() {
    let d = scratch_studies();
    let e = run_broken(&d, &["--set", "gear.main.olео.stroke=0.4"]);
    assert!(e.contains("--set gear.main.olео.stroke=0.4") && e.contains("no `olео` here"), "{e}");
    let e = run_broken(&d, &["--set", "oleo.discharge_coefficient=\"high\""]);
    assert!(e.contains("discharge_coefficient") && e.contains("string"), "{e}");
    let e = run_broken(&d, &["--set", "scenario.sink_rate=-3"]);
    assert!(e.contains("scenario.sink_rate") && e.contains("-3"), "{e}");
    let e = run_broken(&d, &["--set", "nonsense"]);
    assert!(e.contains("PATH=VALUE"), "{e}");
}

#[test]
fn overrides_change_the_run() {
    let d = scratch_studies();
    let cfg = d.path().join("studies/configs/main_gear_drop_3p05_spinup.toml");
    let o = gearsim().arg("check").arg(&cfg).args(["--set", "oleo.discharge_coefficient=0.72"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let c = gearsim::config::load(&cfg, &["oleo.discharge_coefficient=0.72".into()]).unwrap();
    let gearsim::model::oleo::OleoParams::Physical(p) = &c.system.legs[0].oleo else { panic!() };
    assert_eq!(p.discharge_coefficient, 0.72);
}

#[test]
fn bad_events_are_refused() {
    let d = scratch_studies();
    let cfg = d.path().join("studies/configs/main_gear_drop_3p05_spinup.toml");
    let mut s = std::fs::read_to_string(&cfg).unwrap();
    s.push_str("\n[[events]]\ninput = \"brake\"\nwhen = { time = 0.1 }\nset = 1.0\n\n[[events]]\ninput = \"lift_factor\"\nwhen = { time = 0.1, distance = 3.0 }\nset = 0.0\n");
    std::fs::write(&cfg, s).unwrap();
    let e = run_broken(&d, &[]);
    assert!(e.contains("events[0].input") && e.contains("\"brake\""), "{e}");
    assert!(e.contains("events[1].when") && e.contains("exactly one"), "{e}");
}

/// Bad input found as a new user would: a huge wheel count is refused at once (the range
/// check comes before anything is allocated from it), and a step that would take hours is
/// refused naming the field and the bound.
#[test]
fn out_of_range_counts_are_refused_before_any_allocation() {
    let t = std::time::Instant::now();
    let o = gearsim()
        .args(["check", example("main_gear_drop_3p05_spinup").to_str().unwrap(), "--set", "gear.main.wheel_count=100000000"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("wheel_count") && e.contains("100000000") && e.contains("1..=8"), "{e}");
    assert!(t.elapsed().as_secs_f64() < 30.0, "refused without allocating");
    let o = gearsim()
        .args(["check", example("main_gear_drop_3p05_spinup").to_str().unwrap(), "--set", "solver={method=\"rk4\", step=1e-12}"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("solver.step") && e.contains("1e-12") && e.contains("solver.max_steps"), "{e}");
}

/// `rows_per_step` outside 1..=8 is refused, naming the field, the value and the range.
#[test]
fn rows_per_step_out_of_range_is_refused() {
    for bad in ["0", "9"] {
        let o = gearsim()
            .args(["check", example("single_aisle_rough_runway").to_str().unwrap(), "--set", &format!("solver.rows_per_step={bad}")])
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(e.contains("solver.rows_per_step") && e.contains(bad) && e.contains("1..=8"), "{e}");
    }
}

/// `[strut_friction]` is checked like a component: an unknown law names the field and
/// the laws there are, a stick time outside [1e-6, 0.1] s names its field and value, and
/// the stick law on a flexible airframe (whose modes move the attachments, which the
/// holding force's solve does not read) is refused for each leg, naming its law's field.
#[test]
fn strut_friction_errors_name_the_field_value_and_rule() {
    let check = |config: &str, set: &str| {
        let o = gearsim().args(["check", example(config).to_str().unwrap(), "--set", set]).output().unwrap();
        let e = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(2), "{set}: {e}");
        e
    };
    let e = check("single_aisle_rough_runway", "strut_friction={law=\"sticky\"}");
    assert!(e.contains("strut_friction.law") && e.contains("sticky") && e.contains("regularised") && e.contains("stick"), "{e}");
    let e = check("single_aisle_rough_runway", "strut_friction={law=\"stick\", stick_time=0.5}");
    assert!(e.contains("strut_friction.stick_time") && e.contains("0.5") && e.contains("[1e-6, 0.1]"), "{e}");
    let e = check("single_aisle_flexible_touchdown_3p05", "strut_friction={law=\"stick\"}");
    for leg in ["nose", "left_main", "right_main"] {
        assert!(e.contains(&format!("gear.{leg}.oleo.friction.law")) && e.contains("flexible airframe"), "{leg}: {e}");
    }
}

/// A single run that diverges still writes its results but exits with code 5, so a script
/// can tell it from success.
#[test]
fn a_diverged_run_has_its_own_exit_code() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("runaway");
    let o = gearsim()
        .args(["run", example("main_gear_drop_3p05_vertical").to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args([
            "--set",
            "scenario.sink_rate=9.5",
            "--set",
            "oleo.end_stops.compression_stiffness=1e3",
            "--set",
            "oleo.orifice.net_area=[0.019,0.019,0.019,0.019]",
            "--set",
            "oleo.recoil_area=0.018",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(5), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("DIVERGED"));
    assert!(out.join("summary.json").is_file());
}

/// `gearsim channels … | head -1`: a closed pipe ends the program quietly with success
/// instead of a panic (exit code 101). The reading end is closed before the program has
/// loaded its configuration, so its first line already meets the closed pipe (a listing
/// of a hundred lines would otherwise fit in the pipe's buffer and prove nothing).
#[test]
fn a_closed_pipe_is_not_a_panic() {
    let mut child = gearsim()
        .args(["channels", example("main_gear_drop_3p05_spinup").to_str().unwrap()])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && !e.contains("panicked"), "{:?} {e}", o.status);
}

/// `mirror_of` makes a leg a full copy of another with its attachment mirrored in y and its
/// strut's cant negated (port and starboard share data files); a mirror of a missing leg
/// is refused naming the field.
#[test]
fn mirror_of_copies_and_mirrors_a_leg() {
    let dir = scratch_studies();
    let cfg = dir.path().join("studies/configs/two_legs.toml");
    let text = r#"
name = "two_legs"
aircraft = "../components/aircraft/single_aisle_main_drop.toml"

[gear.left]
attachment = [0.5, -3.8, 1.0]
oleo = "../components/oleo/single_aisle_main.toml"
tyre = "../components/tyre/46x17R20.toml"
wheel = "../components/wheel/single_aisle_main.toml"
wheel_count = 2

[gear.left.structure]
length = 2.2
cant = 0.05
unsprung_mass = 250.0
fore_aft_stiffness = 4.0e6
fore_aft_damping = 2000.0

[gear.right]
mirror_of = "left"

[scenario]
kind = "drop_test"
sink_rate = 3.05
"#;
    std::fs::write(&cfg, text).unwrap();
    let r = gearsim::config::resolve(&cfg).unwrap_or_else(|e| panic!("{e}"));
    let right = &r.doc["gear"]["right"];
    assert_eq!(right["attachment"].as_array().unwrap()[1].as_float(), Some(3.8));
    assert_eq!(right["structure"]["cant"].as_float(), Some(-0.05));
    assert_eq!(right["oleo"], r.doc["gear"]["left"]["oleo"]);
    // Two legs are more than the single-leg drop test takes: refused, naming the rule.
    let e = gearsim::config::load(&cfg, &[]).unwrap_err().to_string();
    assert!(e.contains("exactly one leg"), "{e}");
    std::fs::write(&cfg, text.replace("mirror_of = \"left\"", "mirror_of = \"nose\"")).unwrap();
    let e = gearsim::config::resolve(&cfg).unwrap_err().to_string();
    assert!(e.contains("gear.right.mirror_of") && e.contains("\"nose\""), "{e}");
}

/// Runs `gearsim check` on a (broken) braking configuration of a scratch copy; returns
/// stderr after checking the exit code.
fn check_broken(dir: &tempfile::TempDir, config: &str) -> String {
    let cfg = dir.path().join(format!("studies/configs/{config}.toml"));
    let o = gearsim().arg("check").arg(&cfg).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "exit code, stderr: {err}");
    err
}

/// Braking data is checked like the rest: a brake's friction out of range, a pipe grid
/// that does not fit its sample, a brake line without a brake, an anti-skid law with no
/// brakes to drive — each names its file, field, value and rule.
#[test]
fn braking_errors_name_file_field_value_and_rule() {
    let d = scratch_studies();
    edit(&comp(&d, "brake/single_aisle_carbon.toml"), "friction = 0.30 ", "friction = -0.3 ");
    let e = check_broken(&d, "main_gear_braking_dry");
    assert!(e.contains("single_aisle_carbon.toml") && e.contains("friction") && e.contains("-0.3") && e.contains("must"), "{e}");

    let d = scratch_studies();
    edit(&comp(&d, "hydraulics/single_aisle_brake_line_pipe.toml"), "reaches = 20", "reaches = 3");
    let e = check_broken(&d, "dynamometer_wet_patch_pbm");
    assert!(
        e.contains("single_aisle_brake_line_pipe.toml") && e.contains("pipe.reaches") && e.contains("3") && e.contains("wave speed"),
        "{e}"
    );

    let d = scratch_studies();
    edit(&d.path().join("studies/configs/main_gear_braking_dry.toml"), "brake = \"../components/brake/single_aisle_carbon.toml\"\n", "");
    let e = check_broken(&d, "main_gear_braking_dry");
    assert!(e.contains("gear.main.brake_hydraulics") && e.contains("give the leg a brake"), "{e}");

    let d = scratch_studies();
    edit(&d.path().join("studies/configs/main_gear_braking_dry.toml"), "brake = \"../components/brake/single_aisle_carbon.toml\"\nbrake_hydraulics = \"../components/hydraulics/single_aisle_brake_line.toml\"\n", "");
    edit(
        &d.path().join("studies/configs/main_gear_braking_dry.toml"),
        "runway = \"../components/runway/dry_runway.toml\"",
        "runway = \"../components/runway/dry_runway.toml\"\nantiskid = \"../components/antiskid/on_off.toml\"",
    );
    let e = check_broken(&d, "main_gear_braking_dry");
    assert!(e.contains("antiskid") && e.contains("give at least one leg a brake"), "{e}");
}

/// A braking rig with a brake pressure and no brake is refused, naming the field.
#[test]
fn brake_pressure_without_a_brake_is_refused() {
    let d = scratch_studies();
    edit(&d.path().join("studies/configs/main_gear_braking_dry.toml"), "brake = \"../components/brake/single_aisle_carbon.toml\"\nbrake_hydraulics = \"../components/hydraulics/single_aisle_brake_line.toml\"\n", "");
    let e = check_broken(&d, "main_gear_braking_dry");
    assert!(e.contains("scenario.brake_pressure") && e.contains("brakes nothing"), "{e}");
}

/// A `--set` or study parameter on one leg of a mirrored pair gets a note naming the other
/// leg's path (a mirror copies its source when the file is read, so the change would
/// otherwise make the aircraft asymmetric without a word); setting both, or the shipped
/// rough-runway study's tyre pressure with its `also`, gives none, and the run goes on.
#[test]
fn one_leg_of_a_mirrored_pair_is_noted() {
    let cfg = example("single_aisle_rolled_landing_3p05");
    let r = gearsim::config::resolve(&cfg).unwrap();
    let notes = r.mirror_notes(&["gear.left_main.oleo.discharge_coefficient"]);
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(
        notes[0].contains("gear.right_main.oleo.discharge_coefficient") && notes[0].contains("`right_main` mirrors `left_main`"),
        "{}",
        notes[0]
    );
    // From the mirror's side, the source is named.
    let notes = r.mirror_notes(&["gear.right_main.tyre.inflation_pressure"]);
    assert!(notes.len() == 1 && notes[0].contains("gear.left_main.tyre.inflation_pressure"), "{notes:?}");
    assert!(r.mirror_notes(&["gear.left_main.oleo.discharge_coefficient", "gear.right_main.oleo.discharge_coefficient"]).is_empty());
    assert!(r.mirror_notes(&["gear.nose.oleo.discharge_coefficient", "oleo.discharge_coefficient", "aircraft.mass"]).is_empty());

    let o = gearsim().args(["check"]).arg(&cfg).args(["--set", "gear.left_main.oleo.discharge_coefficient=0.7"]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("note: --set `gear.left_main.oleo.discharge_coefficient` sets leg `left_main` only")
            && err.contains("gear.right_main.oleo.discharge_coefficient"),
        "{err}"
    );

    // A study: the shipped one sets both mains; a copy without `also` is noted.
    let dir = scratch_studies();
    let study = dir.path().join("studies/rough_runway.toml");
    let o = gearsim().args(["study", "check"]).arg(&study).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && !err.contains("note:"), "{err}");
    edit(&study, "also = [\"gear.right_main.tyre.inflation_pressure\"]", "");
    let o = gearsim().args(["study", "check"]).arg(&study).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("parameter `main_tyre_pressure`: `gear.left_main.tyre.inflation_pressure` sets leg `left_main` only")
            && err.contains("gear.right_main.tyre.inflation_pressure"),
        "{err}"
    );
}

/// A taxi's steering and kick instants are checked only where there is a steering command
/// or a kick: a 1 s straight run over the rough runway (no steering, no kick) is accepted,
/// where it was refused over `kick_at = 2` and `steer_at = 1`, defaults the file never
/// gave; a kick set past the end of the run is still refused by name.
#[test]
fn a_taxi_checks_only_the_instants_it_uses() {
    let o = |extra: &[&str]| -> Vec<String> {
        ["scenario.duration=1", "scenario.window=0.5"].iter().chain(extra).map(|s| s.to_string()).collect()
    };
    gearsim::config::load(&example("single_aisle_rough_runway_6dof"), &o(&[])).unwrap_or_else(|e| panic!("{e}"));
    let e = gearsim::config::load(&example("single_aisle_rough_runway_6dof"), &o(&["scenario.kick_torque=500"])).unwrap_err().to_string();
    assert!(e.contains("scenario.kick_at") && e.contains("must lie in [0, 1]") && !e.contains("steer_at"), "{e}");
}

/// A 3-DOF aircraft has no roll freedom, so a measured profile that differs either side
/// of the centreline is refused on it, naming the runway file, `measured.tracks` with the
/// tracks, and the way out; the same profile with each track mirrored (one column at
/// ±y) is accepted, and so is the asymmetric one on the 6-DOF file.
#[test]
fn a_three_dof_aircraft_refuses_a_profile_that_differs_across() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("tracks.csv"), "distance,left,right\n0,0,0\n100,0.01,0\n200,0,0\n").unwrap();
    let runway = |name: &str, right: &str| {
        let p = dir.path().join(name);
        let text = format!(
            "friction_scale = 1.0\n[measured]\nfile = \"tracks.csv\"\ntracks = [{{ column = \"left\", y = -3.668 }}, {{ column = \"{right}\", y = 3.668 }}]\n"
        );
        std::fs::write(&p, text).unwrap();
        p
    };
    let (asymmetric, mirrored) = (runway("asymmetric.toml", "right"), runway("mirrored.toml", "left"));
    let load = |config: &str, runway: &std::path::Path| load_on_runway(config, runway, dir.path(), &[]);
    let e = load("single_aisle_rough_runway", &asymmetric).unwrap_err().to_string();
    assert!(
        e.contains(&asymmetric.display().to_string())
            && e.contains("measured.tracks")
            && e.contains("left at y = -3.668 m, right at y = 3.668 m")
            && e.contains("no roll freedom")
            && e.contains("kind = \"five_dof\" or \"rigid_body\""),
        "{e}"
    );
    load("single_aisle_rough_runway", &mirrored).unwrap_or_else(|e| panic!("{e}"));
    load("single_aisle_rough_runway_6dof", &asymmetric).unwrap_or_else(|e| panic!("{e}"));
}

/// The wide-body's 3-DOF airframe runs a taxi as a straight roll (its rough runway); a
/// steering command or a yaw kick on it is refused by name, since only a 5- or 6-DOF
/// airframe can turn, and so is a steering component on one of its legs (whose swivel
/// nothing would turn).
#[test]
fn a_three_dof_taxi_refuses_a_turn_and_a_kick() {
    let load = |o: &[&str]| {
        let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
        gearsim::config::load(&example("wide_body_rough_runway"), &o)
    };
    load(&[]).unwrap_or_else(|e| panic!("{e}"));
    for field in ["steering", "kick_torque"] {
        let e = load(&[&format!("scenario.{field}=5")]).unwrap_err().to_string();
        assert!(
            e.contains(&format!("scenario.{field}")) && e.contains("= 5") && e.contains("kind = \"five_dof\" or \"rigid_body\""),
            "{e}"
        );
    }
    // The single-aisle's 6-DOF rough runway, its steered nose kept, on its 3-DOF aircraft file.
    let dir = tempfile::tempdir().unwrap();
    let src = std::fs::read_to_string(example("single_aisle_rough_runway_6dof")).unwrap();
    let components = root().join("studies/components").display().to_string();
    let p = dir.path().join("three_dof_steered.toml");
    std::fs::write(&p, src.replace("single_aisle_6dof.toml", "single_aisle.toml").replace("../components", &components)).unwrap();
    let e = gearsim::config::load(&p, &[]).unwrap_err().to_string();
    assert!(e.contains("gear.nose.steering") && e.contains("no lateral freedom") && e.contains("kind = \"five_dof\""), "{e}");
}

/// A beam-element leg file is checked like any other: each problem names the leg file,
/// the field under `beam` and the rule — a stiffness given beside the beam that finds it,
/// a wall thicker than the tube's radius, a trunnion with no stay across its swing, a
/// damping given beside the beam's damping ratio — and nothing is run or written.
#[test]
fn a_beam_leg_names_its_fields() {
    let d = scratch_studies();
    let leg = comp(&d, "leg/single_aisle_main_beam.toml");
    edit(
        &d.path().join("studies/configs/main_gear_drop_3p05_spinup.toml"),
        "leg/single_aisle_main.toml",
        "leg/single_aisle_main_beam.toml",
    );
    edit(&leg, "wheel_spacing = 0.93", "wheel_spacing = 0.93\nfore_aft_stiffness = 4.0e6\nfore_aft_damping = 2000.0");
    edit(&leg, "wall_thickness = 0.016", "wall_thickness = 0.12");
    edit(&leg, "to = [0.0, 1.3, -0.2]", "to = [0.6, 0.0, -0.2]");
    let e = run_broken(&d, &[]);
    for (field, rule) in [
        ("`fore_aft_stiffness` = 4000000", "give one or the other"),
        ("`beam.lower.wall_thickness` = 0.12", "at most half the outer diameter"),
        ("`beam.top` = \"trunnion_fore_aft\"", "give a side stay"),
        ("`fore_aft_damping` = 2000", "beam.damping_ratio gives the leg's damping"),
    ] {
        assert!(e.contains("single_aisle_main_beam.toml") && e.contains(field) && e.contains(rule), "{field}: {e}");
    }
}
