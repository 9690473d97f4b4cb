//! Shimmy benchmarks on the shipped nose-gear rig (single-aisle nose leg with its steering,
//! twin tyres with side force: 17 states).
//!
//! - `linearise_nose_gear`: A, B, C, D by central differences and the modes (Schur
//!   decomposition, shapes by inverse iteration) at the trimmed rig.
//! - `linearise_case_nose_gear`: the same from the configuration: assembly, trim and
//!   linearisation, as a study's modal metric costs per case.
//! - `shimmy_map_2000`: a 2000-point map — 40 speeds × 50 damper coefficients — each point
//!   a patched configuration linearised, on every core (rayon).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use gearsim::scenario::linearise::{linearise, linearise_case};
use gearsim::scenario::{Scenario, ScenarioSpec};
use gearsim::system::Sim;
use rayon::prelude::*;

fn config() -> gearsim::config::Config {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/configs/nose_gear_shimmy_rig.toml");
    gearsim::config::load(&p, &[]).expect("example loads")
}

fn bench(c: &mut Criterion) {
    let cfg = config();
    let model = gearsim::scenario::run::assemble(&cfg).unwrap();
    let mut sim = Sim::new(model.clone());
    let ScenarioSpec::SteeringRig(s) = &cfg.scenario else { unreachable!("a steering-rig configuration") };
    let (mut x0, _) = s.initial_state(&mut sim).unwrap();
    s.undisturb(&model, &mut x0);
    c.bench_function("linearise_nose_gear", |b| b.iter(|| black_box(linearise(&mut sim, 0.0, black_box(&x0), &[]).modes.len())));
    c.bench_function("linearise_case_nose_gear", |b| b.iter(|| black_box(linearise_case(&cfg, None, &[]).unwrap().modes.len())));

    let points: Vec<(f64, f64)> = (0..40).flat_map(|i| (0..50).map(move |j| (10.0 + 2.0 * i as f64, 20.0 * j as f64))).collect();
    let num = |x: f64| toml::Value::Float(x);
    let mut g = c.benchmark_group("map");
    g.sample_size(10);
    g.bench_function("shimmy_map_2000", |b| {
        b.iter(|| {
            let least: f64 = points
                .par_iter()
                .map(|&(v, damper)| {
                    let o = vec![
                        ("speed".to_string(), "scenario.speed".to_string(), num(v)),
                        ("damper".to_string(), "gear.nose.steering.shimmy_damper.linear".to_string(), num(damper)),
                    ];
                    let case = cfg.patched(&o).expect("fast path");
                    let lin = linearise_case(&case, None, &[]).unwrap();
                    lin.modes.iter().filter(|m| m.imag > 0.0).map(|m| m.damping_ratio).fold(f64::INFINITY, f64::min)
                })
                .reduce(|| f64::INFINITY, f64::min);
            black_box(least)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
