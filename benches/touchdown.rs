//! Whole-aircraft touchdown benchmark on the shipped example (single-aisle aircraft, 3-DOF
//! longitudinal, three legs with two wheels each, oleos, tyres and spin-up; 5 s from the
//! trimmed approach through derotation and nose-gear slap-down, Dormand–Prince at rtol
//! 1e-5).
//!
//! - `touchdown_case`: one whole case as a study runs it — assembly, approach trim,
//!   integration and online metrics, no time history kept. Its reciprocal is the cases per
//!   second per core.
//! - `touchdown_6dof_case`: the same aircraft as a 6-DOF rigid body (quaternion attitude,
//!   full inertia tensor, lateral freedom of every axle), rolled 3° at touchdown.
//! - `touchdown_rhs`: one derivative evaluation mid-landing, with every leg on the ground.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use gearsim::integrate::OdeSystem;
use gearsim::scenario::driver::Quiet;
use gearsim::scenario::{run_metrics, simulate, Scenario, ScenarioSpec};
use gearsim::system::Sim;

fn config_named(name: &str) -> gearsim::config::Config {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("studies/configs/{name}.toml"));
    gearsim::config::load(&p, &[]).expect("example loads")
}

fn config() -> gearsim::config::Config {
    config_named("single_aisle_touchdown_3p05")
}

fn bench(c: &mut Criterion) {
    let cfg = config();
    c.bench_function("touchdown_case", |b| {
        b.iter(|| {
            let model = gearsim::scenario::run::assemble(&cfg).unwrap();
            black_box(run_metrics(&cfg, &model, &[]).unwrap().1[0])
        })
    });

    // The same aircraft as a 6-DOF rigid body, rolled 3° at touchdown.
    let six = config_named("single_aisle_rolled_landing_3p05");
    c.bench_function("touchdown_6dof_case", |b| {
        b.iter(|| {
            let model = gearsim::scenario::run::assemble(&six).unwrap();
            black_box(run_metrics(&six, &model, &[]).unwrap().1[0])
        })
    });

    // The state 4.5 s in, after the nose gear is down.
    let model = gearsim::scenario::run::assemble(&cfg).unwrap();
    let mut sim = Sim::new(model.clone());
    let ScenarioSpec::Touchdown(s) = &cfg.scenario else { unreachable!("a touchdown configuration") };
    let (x0, _) = s.initial_state(&mut sim).unwrap();
    let out = simulate(&mut sim, &x0, 0.0, 4.5, &cfg.solver, &[], &mut gearsim::record::Discard, &mut Quiet);
    let x = out.final_state;
    let mut dx = vec![0.0; x.len()];
    c.bench_function("touchdown_rhs", |b| b.iter(|| sim.rhs(black_box(4.5), black_box(&x), &mut dx)));
}

criterion_group!(benches, bench);
criterion_main!(benches);
