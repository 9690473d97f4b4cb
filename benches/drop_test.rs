//! Drop-test benchmarks on the shipped example (spin-up drop at 3.05 m/s, 1 s, RK4 at
//! 0.4 ms: 2500 steps).
//!
//! - `drop_case`: one whole case — assembly, trim, integration, online metrics — as a study
//!   runs it (no time history kept).
//! - `drop_case_with_history`: the same plus the in-memory history `gearsim run` plots from.
//! - `rhs`: one derivative evaluation of the same system through the sub-system tree, so
//!   the case time can be compared with steps × 4 × rhs (the loop's own overhead).
//! - `drop_integration_bare`: the RK4 loop alone, no metrics or rows.

use std::sync::Arc;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use gearsim::integrate::OdeSystem;
use gearsim::scenario::driver::Quiet;
use gearsim::scenario::{run_case, run_metrics, Scenario, ScenarioSpec};
use gearsim::system::{Model, Sim};

fn config() -> gearsim::config::Config {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/configs/main_gear_drop_3p05_spinup.toml");
    gearsim::config::load(&p, &[]).expect("example loads")
}

fn bench(c: &mut Criterion) {
    let cfg = config();
    c.bench_function("drop_case", |b| {
        b.iter(|| {
            let model = gearsim::scenario::run::assemble(&cfg).unwrap();
            black_box(run_metrics(&cfg, &model, &[]).unwrap().1[0])
        })
    });
    c.bench_function("drop_case_with_history", |b| {
        b.iter(|| black_box(run_case::<gearsim::record::Discard>(&cfg, None, &mut Quiet).unwrap().metrics[0].value))
    });

    // A state mid-impact, where every force is active.
    let model = Arc::new(Model::build(&cfg.system, &cfg.events).unwrap());
    let mut sim = Sim::new(model);
    let ScenarioSpec::DropTest(d) = &cfg.scenario else { unreachable!("a drop-test configuration") };
    let (x0, _) = d.initial_state(&mut sim).unwrap();
    let mut x = x0.clone();
    let mut rk = gearsim::integrate::Rk4::new(x.len());
    for i in 0..150 {
        rk.step(&mut sim, i as f64 * 4e-4, &mut x, 4e-4);
    }
    let mut dx = vec![0.0; x.len()];
    c.bench_function("rhs", |b| b.iter(|| sim.rhs(black_box(0.06), black_box(&x), &mut dx)));

    // The bare integration loop without metrics or output rows.
    c.bench_function("drop_integration_bare", |b| {
        b.iter(|| {
            let mut x = x0.clone();
            let mut rk = gearsim::integrate::Rk4::new(x.len());
            for i in 0..2500 {
                rk.step(&mut sim, i as f64 * 4e-4, &mut x, 4e-4);
            }
            black_box(x[0])
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
