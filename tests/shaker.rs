//! The simulation against its linearisation: the axle shaker rig's (`scenario/shaker.rs`)
//! steady response to a small sine is the state-space frequency response and its sweep
//! peaks where that response does; the whole aircraft's response to a sinusoidal runway
//! is the frequency response to every leg's runway at once; and a 1-cosine bump crossed
//! at a range of speeds gives its largest response where the linear model does.

use gearsim::scenario::linearise::linearise_case;
use nalgebra::Complex;

use crate::common::{load, run};

const RIG: &str = "main_gear_shaker_ground";

/// A small sine of the platform (10 µm, so the strut's regularised friction and its
/// orifice stay in their linear range) at 1, 2.3 and 6 Hz — below, at and above the
/// heave resonance: the fitted amplitude and phase of the leg's vertical load and of the
/// mass's load factor match the linearised model's frequency response,
/// C·(iωI − A)⁻¹·(B_e + iω·B_v) + D_e + iω·D_v, within 0.5 % and 0.5° (the issue asked
/// 2 %; 0.04 % and 0.02° seen). The same for a force on the axle (100 N) at 2.3 Hz.
#[test]
fn small_sine_response_is_the_linearised_frequency_response() {
    let outputs = ["gear.main.vertical_load".to_string(), "aircraft.load_factor".to_string()];
    for (drive, amplitude, freqs) in [("ground", 1e-5, vec![1.0, 2.3, 6.0]), ("axle_force", 100.0, vec![2.3])] {
        let base =
            [format!("scenario.excitation=\"{drive}\""), format!("scenario.amplitude={amplitude}"), "scenario.to_frequency=nan".into()];
        let cfg = load(RIG, &base.iter().map(|s| s.as_str()).filter(|s| !s.ends_with("nan")).collect::<Vec<_>>());
        let lin = linearise_case(&cfg, None, &outputs).unwrap();
        let e = lin.input("gear.main.ground_elevation").unwrap();
        let v = lin.input("gear.main.ground_velocity").unwrap();
        let f = lin.input("gear.main.axle_force").unwrap();
        for freq in freqs {
            let w = std::f64::consts::TAU * freq;
            let u = if drive == "ground" {
                vec![(e, Complex::new(1.0, 0.0)), (v, Complex::new(0.0, w))]
            } else {
                vec![(f, Complex::new(1.0, 0.0))]
            };
            let h = lin.frequency_response(w, &u).unwrap();
            let o: Vec<String> = base
                .iter()
                .filter(|s| !s.ends_with("nan"))
                .cloned()
                .chain([format!("scenario.frequency={freq}"), "scenario.duration=12".into(), "solver.rtol=1e-9".into()])
                .collect();
            let cfg = load(RIG, &o.iter().map(|s| s.as_str()).collect::<Vec<_>>());
            let cfg = {
                let mut c = cfg;
                if let gearsim::scenario::ScenarioSpec::Shaker(s) = &mut c.scenario {
                    s.to_frequency = None;
                }
                c
            };
            let r = run(&cfg);
            for (k, stem) in ["main_vertical_load", "load_factor"].iter().enumerate() {
                let (amp, phase) = (r.metric(&format!("{stem}_amplitude")) / amplitude, r.metric(&format!("{stem}_phase")));
                let (amp_l, phase_l) = (h[k].norm(), h[k].arg().to_degrees());
                let dphase = ((phase - phase_l + 540.0) % 360.0) - 180.0;
                assert!(
                    (amp / amp_l - 1.0).abs() < 0.005 && dphase.abs() < 0.5,
                    "{drive} at {freq} Hz, {stem}: simulated {amp:.6e} at {phase:.2}°, linearised {amp_l:.6e} at {phase_l:.2}°"
                );
            }
        }
    }
}

/// A linear sweep of the platform (10 µm, 0.5 → 5 Hz over 60 s, slow against the heave
/// mode's settling) gives its largest vertical load where the linearised model's
/// frequency response |H(f)| of that load peaks — within 3 % (a sweep's peak lags the
/// resonance by the rate it passes through it).
#[test]
fn sweep_peaks_at_the_linearised_resonance() {
    let cfg = load(RIG, &["scenario.amplitude=1e-5", "scenario.to_frequency=5.0", "scenario.duration=60", "solver.rtol=1e-9"]);
    let lin = linearise_case(&cfg, None, &["gear.main.vertical_load".to_string()]).unwrap();
    let (e, v) = (lin.input("gear.main.ground_elevation").unwrap(), lin.input("gear.main.ground_velocity").unwrap());
    let (mut best, mut f_best) = (0.0, 0.0);
    for i in 0..=4500 {
        let f = 0.5 + i as f64 * 1e-3;
        let w = std::f64::consts::TAU * f;
        let h = lin.frequency_response(w, &[(e, Complex::new(1.0, 0.0)), (v, Complex::new(0.0, w))]).unwrap()[0].norm();
        if h > best {
            (best, f_best) = (h, f);
        }
    }
    let r = run(&cfg);
    let f_sweep = r.metric("main_vertical_load_sweep_peak_frequency");
    assert!((f_sweep / f_best - 1.0).abs() < 0.03, "sweep peaks at {f_sweep} Hz, the linearisation at {f_best} Hz");
    // And at about the linear peak's height: |H|·a within 10 %.
    let peak = r.metric("main_vertical_load_sweep_peak");
    assert!((peak / (best * 1e-5) - 1.0).abs() < 0.1, "sweep peak {peak} N against |H|·a = {} N", best * 1e-5);
}

/// The whole aircraft (6-DOF, the rough-runway example) rolling at a held 40 m/s over a
/// small sinusoidal runway (10 µm, wavelength 30 m: 1.33 Hz; fitted over 30–40 s): each
/// leg's steady vertical load is the linearised frequency response to the runway under
/// every leg at once — the legs' shaker inputs weighted by the phase e^{iφ_l} of the wave
/// where each leg stands, φ_l = 2π(x_l − x_s)/λ, and by iω for their velocities — within
/// 2 % and 2° (0.2 % and 0.5° seen). The linearisation is about the roll the run settles
/// to (the same aircraft on a flat runway, 20 s on): about the trimmed start instead,
/// before the autothrottle has set its thrust and the struts' friction has held them, the
/// nose's response is 17 % off. (The linear model has the surface's height under the
/// tyres, not its slope: the stylus force's fore–aft part, F_z·h′, is left out of it.)
#[test]
fn sinusoidal_runway_response_is_the_linearised_frequency_response() {
    let (a, lambda, start, speed) = (1e-5, 30.0, 60.0, 40.0);
    let dir = tempfile::tempdir().unwrap();
    let runway = dir.path().join("sine.toml");
    std::fs::write(
        &runway,
        format!("friction_scale = 1.0\n[[sinusoids]]\nstart = {start}\nwavelength = {lambda}\namplitude = {a}\ncycles = 200\n"),
    )
    .unwrap();
    let speed_set = format!("scenario.speed={speed}");
    let o = [speed_set.as_str(), "scenario.duration=40", "scenario.window=2", "solver.rtol=1e-9", "output.every=1"];
    let cfg = crate::common::load_on_runway("single_aisle_rough_runway", &runway, dir.path(), &o).unwrap_or_else(|e| panic!("{e}"));
    let legs = ["nose", "left_main", "right_main"];
    let outputs: Vec<String> = legs.iter().map(|l| format!("gear.{l}.vertical_load")).collect();
    // About the steady roll the run settles to (the autothrottle's thrust, the struts where
    // their friction holds them): the same aircraft on the flat runway, 20 s on.
    let flat = dir.path().join("flat.toml");
    std::fs::write(&flat, "friction_scale = 1.0\n").unwrap();
    let flat_cfg = crate::common::load_on_runway("single_aisle_rough_runway", &flat, dir.path(), &o).unwrap_or_else(|e| panic!("{e}"));
    let lin = linearise_case(&flat_cfg, Some(20.0), &outputs).unwrap();
    let r = run(&cfg);
    let m = &r.model;
    let w = std::f64::consts::TAU * speed / lambda;
    let mut u = Vec::new();
    for leg in &m.legs {
        let (p, _) = leg.axle.motion(&r.initial_state[leg.axle_offset..]);
        let phase = Complex::from_polar(1.0, std::f64::consts::TAU * (p.x - start) / lambda);
        u.push((lin.input(&format!("gear.{}.ground_elevation", leg.name)).unwrap(), phase));
        u.push((lin.input(&format!("gear.{}.ground_velocity", leg.name)).unwrap(), phase * Complex::new(0.0, w)));
    }
    let h = lin.frequency_response(w, &u).unwrap();
    let t = crate::common::column(&r, "time");
    for (k, leg) in legs.iter().enumerate() {
        let y = crate::common::column(&r, &format!("gear.{leg}.vertical_load"));
        let (amp, phase) = fit_sine(t, y, w, 30.0);
        let (amp_l, phase_l) = (h[k].norm() * a, h[k].arg().to_degrees());
        let dphase = ((phase - phase_l + 540.0) % 360.0) - 180.0;
        assert!(
            (amp / amp_l - 1.0).abs() < 0.02 && dphase.abs() < 2.0,
            "{leg}: simulated {amp:.4} N at {phase:.2}°, linearised {amp_l:.4} N at {phase_l:.2}°"
        );
    }
}

/// The amplitude and phase (deg, against sin ωt) of y ≈ c₀ + a·cos ωt + b·sin ωt fitted
/// by least squares from time `from` on.
fn fit_sine(t: &[f64], y: &[f64], w: f64, from: f64) -> (f64, f64) {
    let mut m = nalgebra::Matrix3::<f64>::zeros();
    let mut r = nalgebra::Vector3::<f64>::zeros();
    for (&ti, &yi) in t.iter().zip(y).filter(|(ti, _)| **ti >= from) {
        let phi = nalgebra::Vector3::new(1.0, (w * ti).cos(), (w * ti).sin());
        m += phi * phi.transpose();
        r += phi * yi;
    }
    let c = m.lu().solve(&r).unwrap();
    (c[1].hypot(c[2]), c[1].atan2(c[2]).to_degrees())
}

/// A small 1-cosine bump (0.1 mm high, λ = 20 m long) crossed by the whole aircraft at
/// speeds from 10 to 50 m/s — around V = λ·f for its heave and pitch on the gear, about
/// 1.5 Hz — once its roll has settled (20 s on): the CG's largest heave excursion against
/// speed, from the simulation (the bump run less the same run on a flat runway), is the
/// linearised model's time response to the bump under each leg in turn (RK4 on the
/// state-space model about that roll), within 5 % at every speed (0.1 % seen), and both
/// put the largest response at the same speed of the grid (30 m/s = λ·1.5 Hz; the
/// quasi-static 0.1 mm at 10 m/s, 20 % more at 30 m/s, less again at 50 m/s).
#[test]
fn bump_response_peaks_where_the_linearisation_puts_it() {
    let (a, lambda) = (1e-4, 20.0);
    let dir = tempfile::tempdir().unwrap();
    let case = |name: &str, runway: &str, speed: f64, duration: f64| {
        let rw = dir.path().join(format!("{name}_runway.toml"));
        std::fs::write(&rw, runway).unwrap();
        let (v, d) = (format!("scenario.speed={speed}"), format!("scenario.duration={duration}"));
        let o = [v.as_str(), d.as_str(), "scenario.window=1", "solver.rtol=1e-8", "output.every=1", "output.channels=[\"aircraft.z\"]"];
        crate::common::load_on_runway("single_aisle_rough_runway", &rw, dir.path(), &o).unwrap_or_else(|e| panic!("{e}"))
    };
    let out = "aircraft.z".to_string();
    let (mut sim_peaks, mut lin_peaks) = (Vec::new(), Vec::new());
    let speeds = [10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 50.0];
    for &v in &speeds {
        let start = 20.0 * v + 40.0;
        let duration = (start + lambda + 20.0) / v + 3.0;
        let flat = case("flat", "friction_scale = 1.0\n", v, duration);
        let bump =
            case("bump", &format!("friction_scale = 1.0\n[[bumps]]\nstart = {start}\nlength = {lambda}\nheight = {a}\n"), v, duration);
        let (rf, rb) = (run(&flat), run(&bump));
        let (tf, yf) = (crate::common::column(&rf, "time"), crate::common::column(&rf, &out));
        let (tb, yb) = (crate::common::column(&rb, "time"), crate::common::column(&rb, &out));
        // The flat run read at the bump run's instants (both dense: every step kept).
        let at = |t: f64| {
            let k = tf.partition_point(|&x| x < t).clamp(1, tf.len() - 1);
            let s = (t - tf[k - 1]) / (tf[k] - tf[k - 1]);
            yf[k - 1] + s * (yf[k] - yf[k - 1])
        };
        sim_peaks.push(tb.iter().zip(yb).map(|(&t, &y)| (y - at(t)).abs()).fold(0.0, f64::max));
        // The linear model: each leg meets the bump as its x does.
        let lin = linearise_case(&flat, Some(20.0), std::slice::from_ref(&out)).unwrap();
        let m = &rf.model;
        let legs: Vec<(usize, usize, f64)> = m
            .legs
            .iter()
            .map(|l| {
                (
                    lin.input(&format!("gear.{}.ground_elevation", l.name)).unwrap(),
                    lin.input(&format!("gear.{}.ground_velocity", l.name)).unwrap(),
                    l.axle.motion(&rf.initial_state[l.axle_offset..]).0.x,
                )
            })
            .collect();
        let lead = legs.iter().map(|l| l.2).fold(f64::NEG_INFINITY, f64::max);
        let k = std::f64::consts::TAU / lambda;
        let dt = 1e-3;
        let steps = (((lambda + 20.0) / v + 3.0) / dt) as usize;
        let rows = lin.time_response(dt, steps, &mut |t, u| {
            u.fill(0.0);
            for &(e, vel, x0) in &legs {
                // Distance onto the bump: the lead leg 1 m short of it at t = 0.
                let r = x0 - lead - 1.0 + v * t;
                if r > 0.0 && r < lambda {
                    u[e] = 0.5 * a * (1.0 - (k * r).cos());
                    u[vel] = 0.5 * a * k * v * (k * r).sin();
                }
            }
        });
        lin_peaks.push(rows.iter().map(|y| y[0].abs()).fold(0.0, f64::max));
    }
    for (i, v) in speeds.iter().enumerate() {
        assert!(
            (sim_peaks[i] / lin_peaks[i] - 1.0).abs() < 0.05,
            "at {v} m/s: simulated {} N, linearised {} N",
            sim_peaks[i],
            lin_peaks[i]
        );
    }
    let argmax = |p: &[f64]| p.iter().enumerate().fold((0, 0.0), |b, (i, &x)| if x > b.1 { (i, x) } else { b }).0;
    assert_eq!(argmax(&sim_peaks), argmax(&lin_peaks), "simulated {sim_peaks:?}, linearised {lin_peaks:?} at {speeds:?} m/s");
}
