//! The optimiser: the SQP driver on problems with known optima, the shipped oleo-tuning
//! example re-checked through the study engine, and bad problem files.

use gearsim::optimise::sqp::{self, minimise, Options, Point, Problem, Sense};
use rayon::prelude::*;

use crate::common;

/// A test problem from closures: objective components and constraints.
struct Fns<F: Fn(&[f64]) -> Point + Sync> {
    senses: Vec<Sense>,
    f: F,
}

impl<F: Fn(&[f64]) -> Point + Sync> Problem for Fns<F> {
    fn senses(&self) -> Vec<Sense> {
        self.senses.clone()
    }
    fn evaluate(&self, xs: &[Vec<f64>]) -> Vec<Result<Point, sqp::EvaluationError>> {
        xs.par_iter().map(|x| Ok((self.f)(x))).collect()
    }
}

fn solve<F: Fn(&[f64]) -> Point + Sync>(p: &Fns<F>, o: &Options) -> sqp::Outcome {
    minimise(p, o, &mut |_| {}).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Rosenbrock's function in the unit disc, min (1−x)² + 100(y−x²)² s.t. x² + y² ≤ 1 (the
/// constrained example of MATLAB's fmincon documentation, optimum ≈ (0.7864, 0.6177),
/// f ≈ 0.0457). The constraint is active, so the exact optimum is the minimum over the
/// circle x = cos θ, y = sin θ, found here independently by golden-section search on θ to
/// machine precision; the optimiser must reach it to 1e-6 relative in x and f.
#[test]
fn constrained_rosenbrock_reaches_the_optimum_on_the_circle() {
    let rosen = |x: f64, y: f64| (1.0 - x).powi(2) + 100.0 * (y - x * x).powi(2);
    let g = |t: f64| rosen(t.cos(), t.sin());
    let (mut a, mut b) = (0.3f64, 1.0f64);
    let r = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..200 {
        let (c, d) = (b - r * (b - a), a + r * (b - a));
        if g(c) < g(d) {
            b = d;
        } else {
            a = c;
        }
    }
    let t = 0.5 * (a + b);
    let (xr, yr, fr) = (t.cos(), t.sin(), g(t));
    assert!((xr - 0.7864).abs() < 1e-4 && (yr - 0.6177).abs() < 1e-4 && (fr - 0.0457).abs() < 1e-4);
    let p = Fns { senses: vec![Sense::Le], f: |x: &[f64]| Point { f: vec![rosen(x[0], x[1])], c: vec![x[0] * x[0] + x[1] * x[1] - 1.0] } };
    let o = Options::new(vec![0.0, 0.0], vec![-2.0, -2.0], vec![2.0, 2.0]);
    let out = solve(&p, &o);
    assert!(out.feasible, "{:?}", out.termination);
    assert!(rel(out.point.f[0], fr) < 1e-6, "f = {} vs {fr} ({:?}, {} iterations)", out.point.f[0], out.termination, out.history.len());
    assert!(rel(out.x[0], xr) < 1e-6 && rel(out.x[1], yr) < 1e-6, "x = {:?} vs ({xr}, {yr})", out.x);
}

/// Minimax with an analytic solution: the point minimising the largest squared distance to
/// the vertices of the equilateral triangle (0, 0), (2, 0), (1, √3) is its circumcentre
/// (1, 1/√3), where the value is the squared circumradius 4/3.
#[test]
fn minimax_reaches_the_circumcentre() {
    let v = [(0.0, 0.0), (2.0, 0.0), (1.0, 3f64.sqrt())];
    let p = Fns {
        senses: vec![],
        f: move |x: &[f64]| Point { f: v.iter().map(|(a, b)| (x[0] - a).powi(2) + (x[1] - b).powi(2)).collect(), c: vec![] },
    };
    let o = Options::new(vec![3.0, 2.5], vec![-5.0, -5.0], vec![5.0, 5.0]);
    let out = solve(&p, &o);
    let fmax = out.point.f.iter().copied().fold(f64::MIN, f64::max);
    assert!(rel(fmax, 4.0 / 3.0) < 1e-6, "{fmax} ({:?})", out.termination);
    assert!(rel(out.x[0], 1.0) < 1e-6 && rel(out.x[1], 1.0 / 3f64.sqrt()) < 1e-6, "{:?}", out.x);
}

/// Charalambous & Conn's CB2 minimax problem (SIAM J. Numer. Anal. 15, 1978; Lukšan &
/// Vlček's test set, problem 2.1): max(x₁² + x₂⁴, (2−x₁)² + (2−x₂)², 2e^{x₂−x₁}) from
/// (2, 2); published optimum 1.9522245 at (1.139037, 0.899553).
#[test]
fn minimax_cb2_reaches_the_published_optimum() {
    let p = Fns {
        senses: vec![],
        f: |x: &[f64]| Point {
            f: vec![x[0].powi(2) + x[1].powi(4), (2.0 - x[0]).powi(2) + (2.0 - x[1]).powi(2), 2.0 * (x[1] - x[0]).exp()],
            c: vec![],
        },
    };
    let o = Options::new(vec![2.0, 2.0], vec![-5.0, -5.0], vec![5.0, 5.0]);
    let out = solve(&p, &o);
    let fmax = out.point.f.iter().copied().fold(f64::MIN, f64::max);
    assert!(rel(fmax, 1.9522245) < 1e-6, "{fmax}");
    assert!(rel(out.x[0], 1.139037) < 1e-5 && rel(out.x[1], 0.899553) < 1e-5, "{:?}", out.x);
}

fn hs071() -> Fns<impl Fn(&[f64]) -> Point + Sync> {
    Fns {
        senses: vec![Sense::Le, Sense::Eq],
        f: |x: &[f64]| Point {
            f: vec![x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]],
            c: vec![25.0 - x[0] * x[1] * x[2] * x[3], x.iter().map(|v| v * v).sum::<f64>() - 40.0],
        },
    }
}

fn hs071_options() -> Options {
    Options::new(vec![1.0, 5.0, 5.0, 1.0], vec![1.0; 4], vec![5.0; 4])
}

/// Hock & Schittkowski problem 71 (Test Examples for Nonlinear Programming Codes, 1981;
/// the Ipopt tutorial problem): min x₁x₄(x₁+x₂+x₃) + x₃ s.t. x₁x₂x₃x₄ ≥ 25,
/// Σxᵢ² = 40, 1 ≤ x ≤ 5, from the infeasible start (1, 5, 5, 1) (Σxᵢ² = 52).
/// Published optimum f* = 17.0140173 at (1, 4.7429994, 3.8211503, 1.3794082).
#[test]
fn hs071_reaches_the_published_optimum_from_an_infeasible_start() {
    let out = solve(&hs071(), &hs071_options());
    assert!(out.feasible);
    assert!(rel(out.point.f[0], 17.0140173) < 1e-6, "f = {}", out.point.f[0]);
    for (x, r) in out.x.iter().zip([1.0, 4.7429994, 3.8211503, 1.3794082]) {
        assert!(rel(*x, r) < 1e-6, "{:?}", out.x);
    }
}

/// Hock & Schittkowski problem 35 (Beale's): min 9 − 8x₁ − 6x₂ − 4x₃ + 2x₁² + 2x₂² + x₃² +
/// 2x₁x₂ + 2x₁x₃ s.t. x₁ + x₂ + 2x₃ ≤ 3, x ≥ 0, from (0.5, 0.5, 0.5); published
/// optimum f* = 1/9 at (4/3, 7/9, 4/9).
#[test]
fn hs035_reaches_the_published_optimum() {
    let p = Fns {
        senses: vec![Sense::Le],
        f: |x: &[f64]| Point {
            f: vec![
                9.0 - 8.0 * x[0] - 6.0 * x[1] - 4.0 * x[2]
                    + 2.0 * x[0] * x[0]
                    + 2.0 * x[1] * x[1]
                    + x[2] * x[2]
                    + 2.0 * x[0] * x[1]
                    + 2.0 * x[0] * x[2],
            ],
            c: vec![x[0] + x[1] + 2.0 * x[2] - 3.0],
        },
    };
    let out = solve(&p, &Options::new(vec![0.5; 3], vec![0.0; 3], vec![10.0; 3]));
    assert!(rel(out.point.f[0], 1.0 / 9.0) < 1e-6, "f = {}", out.point.f[0]);
    for (x, r) in out.x.iter().zip([4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0]) {
        assert!(rel(*x, r) < 1e-6, "{:?}", out.x);
    }
}

/// Linear inequalities are kept exactly: min (x₁ − 1)² + (x₂ − 3)² with x₂ ≤ x₁ (the
/// monotonic-profile constraint's form) has its optimum at the projection (2, 2).
#[test]
fn linear_constraints_hold_exactly() {
    let p = Fns { senses: vec![], f: |x: &[f64]| Point { f: vec![(x[0] - 1.0).powi(2) + (x[1] - 3.0).powi(2)], c: vec![] } };
    let mut o = Options::new(vec![0.0, 0.0], vec![-10.0; 2], vec![10.0; 2]);
    o.linear = vec![(vec![-1.0, 1.0], 0.0)];
    let out = solve(&p, &o);
    for it in &out.history {
        assert!(it.x[1] - it.x[0] <= 1e-9, "iterate {:?} leaves x₂ ≤ x₁", it.x);
    }
    assert!(rel(out.x[0], 2.0) < 1e-6 && rel(out.x[1], 2.0) < 1e-6, "{:?}", out.x);
}

/// The same iterates, bit for bit, with 1 or 2 threads (finite differences in parallel).
#[test]
fn same_result_with_one_or_two_threads() {
    let run = |n: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
        pool.install(|| solve(&hs071(), &hs071_options()))
    };
    let (a, b) = (run(1), run(2));
    // Debug text compares NaN ratios too, and prints every f64 exactly.
    assert_eq!(format!("{:?}", a.history), format!("{:?}", b.history));
    assert_eq!(a.x, b.x);
}

/// The shipped example: the optimiser lowers the worst peak load factor of the baseline,
/// every constraint holds at the optimum as re-run through the study engine from the
/// written component file, and that re-run reproduces the optimiser's own values exactly.
#[test]
fn oleo_tuning_example_lowers_the_peak_load_and_holds_its_constraints() {
    let dir = tempfile::tempdir().unwrap();
    let problem = gearsim::optimise::DesignProblem::load(&common::root().join("studies/oleo_tune.toml")).unwrap_or_else(|e| panic!("{e}"));
    let opts = gearsim::optimise::OptimiseOptions { out: dir.path().to_path_buf(), threads: None, progress: None };
    let r = gearsim::optimise::run(&problem, &opts).unwrap_or_else(|e| panic!("{e}"));
    assert!(r.optimum_objective < 0.99 * r.baseline_objective, "baseline {} → optimum {}", r.baseline_objective, r.optimum_objective);
    assert!(r.feasible);
    for c in &r.comparisons {
        assert_eq!(c.recheck, c.optimum, "{} on {}: the study engine's re-run differs", c.metric, c.case);
        if let Some(h) = c.holds {
            assert!(h, "{} on {} = {} violates {:?}", c.metric, c.case, c.recheck, c.bound);
        }
    }
    for f in [
        "history.parquet",
        "oleo_optimised.toml",
        "oleo_baseline.toml",
        "recheck.toml",
        "before_after.png",
        "before_after.svg",
        "manifest.json",
    ] {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
    // The optimised component is a usable component file: a configuration naming it runs.
    let text = std::fs::read_to_string(common::example("main_gear_drop_3p05_vertical")).unwrap();
    let tuned = dir.path().join("tuned.toml");
    let comp = dir.path().join("oleo_optimised.toml");
    let patched = text
        .replace("../components/", &format!("{}/studies/components/", common::root().display()))
        .replace(&format!("{}/studies/components/oleo/single_aisle_main.toml", common::root().display()), &comp.display().to_string());
    assert!(patched.contains(&comp.display().to_string()), "the configuration must name the optimised oleo");
    std::fs::write(&tuned, patched).unwrap();
    // It reproduces the optimum's design-landing peak exactly (the shipped configuration is
    // the 3.05 m/s drop; the load case sets the mass).
    let cfg = gearsim::config::load(&tuned, &["aircraft.mass=33370.0".to_string()]).unwrap_or_else(|e| panic!("{e}"));
    let res = common::run(&cfg);
    let dlw = r.comparisons.iter().find(|c| c.case == "dlw_305" && c.metric == "main_peak_load_factor").unwrap();
    assert_eq!(res.metric("main_peak_load_factor"), dlw.optimum);
}

fn write_problem(edit: impl Fn(String) -> String) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = common::scratch_studies();
    let path = dir.path().join("studies/oleo_tune.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, edit(text)).unwrap();
    (dir, path)
}

fn problems_of(path: &std::path::Path) -> String {
    match gearsim::optimise::DesignProblem::load(path) {
        Ok(_) => panic!("{} should fail its check", path.display()),
        Err(e) => e.problems().join("\n"),
    }
}

/// Bad problem files name the field: an unknown path, crossed bounds, no load cases, an
/// unknown metric.
#[test]
fn bad_problem_files_name_the_field() {
    let (_d, p) = write_problem(|t| t.replace("path = \"oleo.recoil_area\"", "path = \"oleo.recoil_aera\""));
    let m = problems_of(&p);
    assert!(m.contains("variables[1].path") && m.contains("recoil_aera"), "{m}");

    let (_d, p) = write_problem(|t| t.replace("lower = 2.0e-5\nupper = 4.0e-4", "lower = 4.0e-4\nupper = 2.0e-5"));
    let m = problems_of(&p);
    assert!(m.contains("variables[1].lower") && m.contains("below upper"), "{m}");

    let (_d, p) = write_problem(|t| {
        let start = t.find("[[load_cases]]").unwrap();
        let end = t.find("[objective]").unwrap();
        format!("{}{}", &t[..start], &t[end..])
            .replace("cases = [\"dlw_305\", \"dtow_183\"]", "")
            .replace("cases = [\"reserve_366\"]", "")
            .replace("cases = [\"dlw_305\"]", "")
    });
    let m = problems_of(&p);
    assert!(m.contains("load_cases") && m.contains("at least one load case"), "{m}");

    let (_d, p) = write_problem(|t| t.replace("metric = \"main_peak_load_factor\"", "metric = \"main_peak_lod_factor\""));
    let m = problems_of(&p);
    assert!(m.contains("objective.metric") && m.contains("main_peak_lod_factor"), "{m}");
}

/// The command exits 2 on a bad problem file and writes nothing.
#[test]
fn optimize_command_refuses_a_bad_file_and_writes_nothing() {
    let (d, p) = write_problem(|t| t.replace("upper = 9.0e-4", "upper = 0.5e-4"));
    let out = d.path().join("out");
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_gearsim"))
        .args(["optimize", p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2), "{}", String::from_utf8_lossy(&st.stderr));
    assert!(String::from_utf8_lossy(&st.stderr).contains("variables[0].lower"));
    assert!(!out.exists());
}

/// A load-case grid expands full-factorially (paths alphabetical, the last fastest), an
/// objective may name the grid for all its cases, and the example's iterates are the same
/// bit for bit with 1 or 2 threads.
#[test]
fn load_case_grid_and_thread_count_independence() {
    let (d, p) = write_problem(|t| {
        let start = t.find("[[load_cases]]").unwrap();
        let end = t.find("[objective]").unwrap();
        let grid = "[[load_case_grids]]\nname = \"g\"\nset = { \"aircraft.mass\" = [33370.0, 38470.0], \"scenario.sink_rate\" = [1.83, 3.05] }\n\n";
        format!("{}{grid}{}", &t[..start], &t[end..])
            .replace("cases = [\"dlw_305\", \"dtow_183\"]", "cases = [\"g\"]")
            .replace("cases = [\"reserve_366\"]", "cases = [\"g_1\"]")
            .replace("cases = [\"dlw_305\"]", "cases = [\"g_3\"]")
            .replace("max_iterations = 25", "max_iterations = 3")
    });
    let problem = gearsim::optimise::DesignProblem::load(&p).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = problem.cases.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["g_0", "g_1", "g_2", "g_3"]);
    assert_eq!(problem.objective_cases, [0, 1, 2, 3]);
    // g_1 = (33370 kg, 3.05 m/s): mass is the first path alphabetically, so it varies slowest.
    let o = &problem.cases[1].overrides;
    assert_eq!((o[0].1.as_str(), o[0].2.as_float()), ("aircraft.mass", Some(33370.0)));
    assert_eq!((o[1].1.as_str(), o[1].2.as_float()), ("scenario.sink_rate", Some(3.05)));
    let run = |threads: usize| {
        let opts = gearsim::optimise::OptimiseOptions { out: d.path().join(format!("t{threads}")), threads: Some(threads), progress: None };
        gearsim::optimise::run(&problem, &opts).unwrap_or_else(|e| panic!("{e}"))
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(format!("{:?}", a.variables), format!("{:?}", b.variables));
    assert_eq!(format!("{:?}", a.comparisons), format!("{:?}", b.comparisons));
    assert_eq!(a.simulations, b.simulations);
}

/// A weighted-sum objective is one component Σ wₖ·metricₖ / scale, and an `le` constraint
/// is (metric − bound)/|bound|: checked on the example's simulated metrics.
#[test]
fn weighted_sum_objective_and_le_constraints_are_formed_from_the_metrics() {
    let (_d, p) = write_problem(|t| {
        t.replace("combine = \"max\"", "combine = \"weighted_sum\"\nweights = [0.25, 0.75]\nscale = 2.0")
            .replace("metric = \"main_stroke_margin\"\nge = 0.01", "metric = \"main_max_stroke\"\nle = 0.49")
    });
    let problem = gearsim::optimise::DesignProblem::load(&p).unwrap_or_else(|e| panic!("{e}"));
    let m = problem.simulate(std::slice::from_ref(&problem.x0)).pop().unwrap().unwrap();
    let idx = |name: &str| problem.metrics.iter().position(|c| c.0 == name).unwrap();
    let (lf, stroke, w) = (idx("main_peak_load_factor"), idx("main_max_stroke"), idx("min_vertical_velocity"));
    let pt = problem.point(&m);
    assert_eq!(pt.f.len(), 1);
    assert!((pt.f[0] - (0.25 * m[0][lf] + 0.75 * m[1][lf]) / 2.0).abs() < 1e-15);
    assert!((pt.c[0] - (m[2][stroke] - 0.49) / 0.49).abs() < 1e-15);
    assert!((pt.c[1] - (-1.5 - m[0][w]) / 1.5).abs() < 1e-15);
    assert!(pt.c.iter().all(|&c| c < 0.0), "the baseline satisfies both: {:?}", pt.c);
}

/// An infeasible start is relaxed, not refused: asking the reserve drop for 95 mm off the
/// stop (the baseline has 70.5 mm, the unconstrained optimum 84 mm) ends feasible with the constraint active, and the worst
/// peak load factor still below the baseline's.
#[test]
fn infeasible_start_on_the_example_ends_feasible() {
    // The constraint is held to 1e-5 of its bound: the drop metrics at the shipped
    // tolerance carry about 1e-6 of step-sequence noise, and the default 1e-6 sits on it
    // (the trust region can collapse 1.0e-6 short of the bound).
    let (d, p) = write_problem(|t| t.replace("ge = 0.01", "ge = 0.095").replace("[settings]", "[settings]\nctol = 1e-5"));
    let problem = gearsim::optimise::DesignProblem::load(&p).unwrap_or_else(|e| panic!("{e}"));
    let opts = gearsim::optimise::OptimiseOptions { out: d.path().join("out"), threads: None, progress: None };
    let r = gearsim::optimise::run(&problem, &opts).unwrap_or_else(|e| panic!("{e}"));
    let margin = r.comparisons.iter().find(|c| c.metric == "main_stroke_margin").unwrap();
    assert!(margin.baseline < 0.095, "the start must be infeasible: {}", margin.baseline);
    assert_eq!(margin.holds, Some(true), "{margin:?}");
    assert!(margin.recheck < 0.0955, "the constraint should be active at the optimum: {}", margin.recheck);
    assert!(r.feasible && r.optimum_objective < r.baseline_objective);
}

/// The shipped shimmy-damper sizing: minimising the peak damper torque of the kick
/// response under ζ ≥ 0.02 of the linearised swivel mode at 10–40 m/s lands on the
/// smallest damper that meets it — the coefficient at which the active speed's mode has
/// exactly ζ = 0.02, found independently by bisection on linearisations, within 0.5 % —
/// every constraint holds in the study engine's re-run from the written steering file,
/// which reproduces the optimiser's values exactly.
#[test]
fn shimmy_damper_sizing_finds_the_least_damper_that_holds_the_damping() {
    let dir = tempfile::tempdir().unwrap();
    let problem =
        gearsim::optimise::DesignProblem::load(&common::root().join("studies/shimmy_damper_tune.toml")).unwrap_or_else(|e| panic!("{e}"));
    let opts = gearsim::optimise::OptimiseOptions { out: dir.path().to_path_buf(), threads: None, progress: None };
    let r = gearsim::optimise::run(&problem, &opts).unwrap_or_else(|e| panic!("{e}"));
    assert!(r.feasible && r.optimum_objective < r.baseline_objective);
    for c in &r.comparisons {
        assert_eq!(c.recheck, c.optimum, "{} on {}: the study engine's re-run differs", c.metric, c.case);
        if let Some(h) = c.holds {
            assert!(h, "{} on {} = {} violates {:?}", c.metric, c.case, c.recheck, c.bound);
        }
    }
    assert!(dir.path().join("nose_steering_optimised.toml").is_file());
    // The active constraint, and the damper that meets it exactly there.
    let active = r.comparisons.iter().filter(|c| c.metric == "swivel_damping").min_by(|a, b| a.optimum.total_cmp(&b.optimum)).unwrap();
    let speed = [10.0, 15.0, 20.0, 25.0, 30.0, 40.0][active.case.trim_start_matches("speed_").parse::<usize>().unwrap()];
    let zeta = |c: f64| {
        let o = [
            "gear.nose.steering.trail=0.16".to_string(),
            "scenario.vertical_load=80000.0".to_string(),
            format!("scenario.speed={speed}"),
            format!("gear.nose.steering.shimmy_damper.linear={c}"),
        ];
        let cfg = gearsim::config::load(&common::example("nose_gear_shimmy_rig"), &o).unwrap();
        let lin = gearsim::scenario::linearise::linearise_case(&cfg, None, &[]).unwrap();
        let spec = gearsim::study::spec::ModalMetricSpec { name: "z".into(), band: [5.0, 45.0], at: None, state: Some("steering".into()) };
        spec.value(&lin.modes)
    };
    let (mut lo, mut hi) = (0.0, 600.0);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if zeta(mid) < 0.02 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let damper = r.variables.iter().find(|v| v.0 == "damper").map(|v| v.2).unwrap();
    assert!((damper / hi - 1.0).abs() < 5e-3, "optimum {damper} against the bisected {hi} at {speed} m/s");
}

/// A design variable's `also` paths take its value in every evaluation (the other main leg
/// of the mirrored pair), are checked like its path (a path holding another shape is
/// refused naming `variables[0].also[0]`), and the optimiser's notes flag a variable that
/// tunes one leg of a mirrored pair without its twin.
#[test]
fn design_variable_also_sets_the_mirrored_leg() {
    let dir = common::scratch_studies();
    let path = dir.path().join("studies/mirror_tune.toml");
    let text = r#"
name = "mirror_tune"
config = "configs/single_aisle_rolled_landing_3p05.toml"

[[variables]]
name = "cd"
path = "gear.left_main.oleo.discharge_coefficient"
also = ["gear.right_main.oleo.discharge_coefficient"]
lower = 0.5
upper = 0.9

[[load_cases]]
name = "dlw"
set = ["scenario.sink_rate=3.05"]

[objective]
metric = "left_main_peak_vertical_load"
"#;
    std::fs::write(&path, text).unwrap();
    let p = gearsim::optimise::DesignProblem::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(p.mirror_notes().is_empty(), "{:?}", p.mirror_notes());
    let over = p.overrides(&[0.61], 0);
    let cfg = p.base.build(&over).unwrap_or_else(|e| panic!("{e}"));
    for leg in ["left_main", "right_main"] {
        assert_eq!(cfg.resolved["gear"][leg]["oleo"]["discharge_coefficient"].as_float(), Some(0.61), "{leg}");
    }
    assert_ne!(cfg.resolved["gear"]["nose"]["oleo"]["discharge_coefficient"].as_float(), Some(0.61));

    std::fs::write(&path, text.replace("also = [\"gear.right_main.oleo.discharge_coefficient\"]\n", "")).unwrap();
    let p = gearsim::optimise::DesignProblem::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let notes = p.mirror_notes();
    assert!(
        notes.len() == 1 && notes[0].starts_with("variable `cd`:") && notes[0].contains("gear.right_main.oleo.discharge_coefficient"),
        "{notes:?}"
    );

    std::fs::write(
        &path,
        text.replace("also = [\"gear.right_main.oleo.discharge_coefficient\"]", "also = [\"gear.right_main.oleo.orifice.net_area\"]"),
    )
    .unwrap();
    let m = problems_of(&path);
    assert!(m.contains("variables[0].also[0]") && m.contains("not 1 number"), "{m}");
}
