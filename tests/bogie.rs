//! The four-wheel bogie (`model/bogie.rs`) on the wide-body main gear: the static load
//! share by lever arms, the energy ledger with the pitch damper's and trimmer's work, the
//! aft-axle-first touchdown, and the whole wide-body aircraft on two bogies.

use gearsim::model::G;
use gearsim::scenario::run::assemble;

use crate::common::{column, load, run};

const TRIMMER: &str = "wide_body_bogie_drop_3p05";
const DAMPER: &str = "wide_body_bogie_damper_drop_3p05";

/// The front axle's share of the two axles' vertical load at the end of a run.
fn front_share(r: &crate::common::Ran) -> f64 {
    let (f, a) = (column(r, "gear.main.bogie.axle[0].vertical_load"), column(r, "gear.main.bogie.axle[1].vertical_load"));
    let k = f.len() - 1;
    f[k] / (f[k] + a[k])
}

/// A bogie settled at rest under its load (no lift, no sink, 4 s) with a plain pitch
/// damper — no spring moment on the beam — shares the load between its axles by the
/// lever arms about its pivot, the beam's moment balance: equally when the pivot is
/// centred, and a_aft/(a_fore + a_aft) on the front axle when it is offset (1.09 m ahead,
/// 0.89 m behind: 0.44949), each within 0.1 %; and the two axles carry the whole weight.
#[test]
fn bogie_at_rest_shares_the_load_by_its_lever_arms() {
    let at_rest = ["scenario.lift_factor=0", "scenario.sink_rate=0", "scenario.forward_speed=0", "scenario.duration=4"];
    let centred = run(&load(DAMPER, &at_rest));
    assert!((front_share(&centred) / 0.5 - 1.0).abs() < 1e-3, "centred: front axle share {}", front_share(&centred));
    let mut o: Vec<&str> = at_rest.to_vec();
    o.push("gear.main.bogie.axles=[1.09, -0.89]");
    let offset = run(&load(DAMPER, &o));
    let expect = 0.89 / 1.98;
    assert!((front_share(&offset) / expect - 1.0).abs() < 1e-3, "offset: front axle share {} against {expect}", front_share(&offset));
    let weight = offset.model.drop_weight();
    let (f, a) = (column(&offset, "gear.main.bogie.axle[0].vertical_load"), column(&offset, "gear.main.bogie.axle[1].vertical_load"));
    let k = f.len() - 1;
    assert!(((f[k] + a[k]) / weight - 1.0).abs() < 1e-3, "axles carry {} N of {} N", f[k] + a[k], weight);
}

/// The 3.05 m/s drop of the bogie gear closes its energy ledger — the pitch damper's or
/// trimmer's orifice work counted as dissipated, the trimmer's gas as stored — to 1e-6 of
/// the energy to absorb, with that dissipation positive; the bogie, front-up at 0.2 rad,
/// touches on its aft axle first and is level (within 0.05 rad) when the gear carries its
/// peak load; and the trimmer returns the beam to its extended attitude once the gear
/// leaves the platform.
#[test]
fn bogie_drop_touches_aft_axle_first_and_closes_its_ledger() {
    for name in [TRIMMER, DAMPER] {
        let cfg = load(name, &["output.every=1", "output.channels=[\"all\"]"]);
        let r = run(&cfg);
        assert!(r.energy_balance_error < 1e-6, "{name}: {:e}", r.energy_balance_error);
        let bogie = column(&r, "energy.bogie_damping");
        assert!(*bogie.last().unwrap() > 100.0, "{name}: bogie dissipated {} J", bogie.last().unwrap());
        let (f, a) = (column(&r, "gear.main.bogie.axle[0].vertical_load"), column(&r, "gear.main.bogie.axle[1].vertical_load"));
        let first = |v: &[f64]| v.iter().position(|&x| x > 1e3).unwrap();
        assert!(first(a) < first(f), "{name}: aft axle loaded at sample {} , front at {}", first(a), first(f));
        let t = column(&r, "time");
        let kp = t.iter().position(|&x| x >= r.metric("main_time_of_peak_vertical_load")).unwrap();
        let pitch = column(&r, "gear.main.bogie.pitch");
        assert!(pitch[kp].abs() < 0.05, "{name}: bogie pitch {} rad at the peak load", pitch[kp]);
        assert!(r.metric("main_peak_vertical_load") > 843e3 && r.metric("main_max_stroke") < 0.65, "{name}");
        if name == TRIMMER {
            assert!((pitch.last().unwrap() - 0.2).abs() < 0.03, "trimmer: pitch {} at the end", pitch.last().unwrap());
        }
    }
}

/// The wide-body twin on two four-wheel bogies takes off from a static ground start: the
/// start is trimmed with every bogie level under its loads (each axle pair within 5 % of
/// the other: the trimmer's moment is small against the ground's), the ledger closes, lift
/// off comes at a speed and distance of the class (80–95 m/s, 1.2–2.6 km), at lift-off
/// lift plus the thrust's vertical part exceeds the weight by the climb's m·a (within 1 %
/// of the weight: Newton's law for the free aircraft), and after it the
/// trimmers put the bogies back at their 0.2 rad touchdown attitude.
#[test]
fn wide_body_takes_off_on_its_bogies() {
    let cfg = load("wide_body_takeoff", &["output.every=1", "output.channels=[\"all\"]"]);
    let r = run(&cfg);
    assert!(r.trim.converged);
    assert!(r.energy_balance_error < 1e-5, "{:e}", r.energy_balance_error);
    for leg in ["left_main", "right_main"] {
        let f = column(&r, &format!("gear.{leg}.bogie.axle[0].vertical_load"))[0];
        let a = column(&r, &format!("gear.{leg}.bogie.axle[1].vertical_load"))[0];
        assert!((f / a - 1.0).abs() < 0.05, "{leg}: front {f} N, aft {a} N at the start");
        let p = column(&r, &format!("gear.{leg}.bogie.pitch"));
        assert!(
            p[0].abs() < 0.05 && (p.last().unwrap() - 0.2).abs() < 0.03,
            "{leg}: pitch {} at the start, {} at the end",
            p[0],
            p.last().unwrap()
        );
    }
    let (vlof, xlof) = (r.metric("liftoff_speed"), r.metric("liftoff_distance"));
    assert!((80.0..95.0).contains(&vlof) && (1200.0..2600.0).contains(&xlof), "lift-off at {vlof} m/s, {xlof} m");
    let t = column(&r, "time");
    let k = t.iter().position(|&x| x >= r.metric("liftoff_time")).unwrap();
    let model = assemble(&cfg).unwrap();
    let unsprung: f64 = model.legs.iter().map(|l| l.axle.mass).sum();
    let weight = (model.airframe.mass() + unsprung) * G;
    let col = |n: &str| column(&r, n)[k];
    let carried = col("aircraft.lift") + col("aircraft.thrust") * col("aircraft.pitch").to_radians().sin();
    // The aircraft is already climbing: the trimmers tilt the beams as the struts extend,
    // and the aft wheels leave last. Lift and thrust carry the weight and the climb's
    // acceleration (a = −ẇ, from the history).
    let w = column(&r, "aircraft.w");
    let climb = -(w[k + 1] - w[k - 1]) / (t[k + 1] - t[k - 1]);
    let mass = weight / G;
    assert!(
        carried > weight && ((carried - weight - mass * climb) / weight).abs() < 1e-2,
        "L + T·sin θ = {carried} N against the weight {weight} N and m·a = {} N",
        mass * climb
    );
}

/// The damper bogie braked on the forward-moving drop (sunk at 1 m/s with no lift so the
/// tyres stay loaded; 12 MPa on the four brakes from 0.3 s): without brake rods the beam
/// takes the brakes' reaction torque ΣT, and its moment balance about the pivot loads the
/// front axle more than the aft by ΣT/a (a = 0.99 m, each axle's arm) — within 2 % in
/// the mean over the braked second, the beam's dynamics apart (0.1 % seen); with brake
/// rods the strut takes it and the axles stay level to within 2 % of that (0.2 % seen). Both close the ledger.
#[test]
fn brake_torque_pitches_a_bogie_without_brake_rods() {
    let src = std::fs::read_to_string(crate::common::example(DAMPER)).unwrap();
    let components = crate::common::root().join("studies/components").display().to_string();
    let text = src
        .replace("../components", &components)
        .replace("wheel_count = 4", &format!("wheel_count = 4\nbrake = \"{components}/brake/single_aisle_carbon.toml\""))
        + "\n[[events]]\ninput = \"brake_command\"\nwhen = { time = 0.3 }\nramp_to = 12.0e6\nramp_time = 0.05\n";
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("braked.toml");
    std::fs::write(&p, text).unwrap();
    let mut ratios = Vec::new();
    for rods in [false, true] {
        let o: Vec<String> = [
            "scenario.lift_factor=0",
            "scenario.sink_rate=1.0",
            "scenario.duration=1.6",
            "output.every=1",
            "output.channels=[\"all\"]",
            &format!("gear.main.bogie.brake_rods={rods}"),
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let cfg = gearsim::config::load(&p, &o).unwrap_or_else(|e| panic!("{e}"));
        let r = run(&cfg);
        assert!(r.energy_balance_error < 1e-6, "rods {rods}: {:e}", r.energy_balance_error);
        let t = column(&r, "time");
        let (f, a) = (column(&r, "gear.main.bogie.axle[0].vertical_load"), column(&r, "gear.main.bogie.axle[1].vertical_load"));
        let torque: Vec<&[f64]> = (0..4).map(|i| column(&r, &format!("gear.main.wheel[{i}].brake.reaction_torque"))).collect();
        let (mut diff, mut total, mut n) = (0.0, 0.0, 0.0);
        for k in 0..t.len() {
            if t[k] > 0.6 && t[k] < 1.6 {
                diff += (f[k] - a[k]) * 0.9905;
                total += torque.iter().map(|c| c[k]).sum::<f64>();
                n += 1.0;
            }
        }
        assert!(total / n > 4.0e4, "rods {rods}: brakes hold {} N·m", total / n);
        ratios.push(diff / total);
    }
    assert!((ratios[0] - 1.0).abs() < 0.02, "without rods: (F_front − F_aft)·a / ΣT = {}", ratios[0]);
    assert!(ratios[1].abs() < 0.02, "with rods: (F_front − F_aft)·a / ΣT = {}", ratios[1]);
}

/// The damper bogie stood on the shaker platform: the rig's static trim frees the beam's
/// pitch (it has no spring: only the axles' loads set it) and finds it level with the two
/// axles loaded alike (0.1 %) and carrying the whole weight; shaken by 1 mm at 2 Hz it
/// closes its ledger with the platform's work.
#[test]
fn bogie_on_the_shaker_trims_level_and_closes_its_ledger() {
    let cfg = load(
        DAMPER,
        &["scenario={kind=\"shaker\", amplitude=1e-3, frequency=2.0, duration=3.0}", "output.every=1", "output.channels=[\"all\"]"],
    );
    let r = run(&cfg);
    assert!(r.trim.converged);
    let (f, a) = (column(&r, "gear.main.bogie.axle[0].vertical_load")[0], column(&r, "gear.main.bogie.axle[1].vertical_load")[0]);
    assert!((f / a - 1.0).abs() < 1e-3 && ((f + a) / r.model.drop_weight() - 1.0).abs() < 1e-3, "front {f} N, aft {a} N");
    assert!(column(&r, "gear.main.bogie.pitch")[0].abs() < 0.01);
    assert!(r.energy_balance_error < 1e-6, "{:e}", r.energy_balance_error);
    assert!(column(&r, "energy.shaker_work").iter().any(|w| w.abs() > 1.0));
}
