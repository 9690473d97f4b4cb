//! Drop-test benchmarks on the shipped example (spin-up drop at 3.05 m/s, 1 s, RK4 at
//! 0.4 ms: 2500 steps).
//!
//! - `drop_case`: one whole case — assembly, trim, integration, online metrics — as a study
//!   runs it (no time history kept).
//! - `drop_case_with_history`: the same plus the in-memory history `gearsim run` plots from.
//! - `rhs`: one derivative evaluation of the same system, so the case time can be compared
//!   with steps × 4 × rhs (the integration loop's own overhead).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use gearsim::integrate::OdeSystem;
use gearsim::job::{simulate_case, simulate_metrics};
use gearsim::record::Discard;
use gearsim::system::System;

fn config() -> gearsim::config::Config {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/configs/main_gear_drop_3p05_spinup.toml");
    gearsim::config::load(&p, &[]).expect("example loads")
}

fn bench(c: &mut Criterion) {
    let cfg = config();
    c.bench_function("drop_case", |b| b.iter(|| black_box(simulate_metrics(&cfg).unwrap().1.peak_vertical_load)));
    c.bench_function("drop_case_with_history", |b| b.iter(|| black_box(simulate_case::<Discard>(&cfg, None).unwrap().summary[0].peak_vertical_load)));

    // A state mid-impact, where every force is active.
    let r = simulate_case::<Discard>(&cfg, None).unwrap();
    let mut sys = System::assemble(&cfg.system);
    let gearsim::config::Scenario::DropTest(d) = &cfg.scenario;
    let (x0, _) = d.initial_state(&mut sys).unwrap();
    let mut x = x0.clone();
    let mut rk = gearsim::integrate::Rk4::new(x.len());
    for i in 0..150 {
        rk.step(&mut sys, i as f64 * 4e-4, &mut x, 4e-4);
    }
    let mut dx = vec![0.0; x.len()];
    c.bench_function("rhs", |b| b.iter(|| sys.rhs(black_box(0.06), black_box(&x), &mut dx)));
    let _ = r;

    // The bare integration loop without metrics or output rows.
    c.bench_function("drop_integration_bare", |b| {
        b.iter(|| {
            let mut x = x0.clone();
            let mut rk = gearsim::integrate::Rk4::new(x.len());
            for i in 0..2500 {
                rk.step(&mut sys, i as f64 * 4e-4, &mut x, 4e-4);
            }
            black_box(x[0])
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
