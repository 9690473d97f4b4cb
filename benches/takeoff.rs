//! Ground-roll benchmarks against the budgets of the rough-runway and take-off cases:
//!
//! - `takeoff_wide_body_case`: the shipped wide-body take-off (two four-wheel bogie mains
//!   with pitch trimmers and a twin nose gear, 60 s from brake release through lift-off to
//!   the climb), a whole case as a study runs it: assembly, the ground trim, integration
//!   and online metrics, with the shipped Rosenbrock–W integrator. Budget: 50 ms on one
//!   core.
//! - `takeoff_wide_body_dopri5_case`: the same with Dormand–Prince at its default
//!   tolerance, which the wheel-hop modes hold to 3 ms steps (the ratio to the first is
//!   what the stiff integrator buys).
//! - `rough_runway_2km_case`: the shipped single-aisle rough runway (3-DOF: the profile is
//!   one track, so the symmetric aircraft's lateral freedoms carry nothing) over 2 km of
//!   the ISO 8608 class A random runway at 70 m/s (28.6 s). Budget: 60 ms.
//! - `rough_runway_2km_6dof_case`: the same on the 6-DOF aircraft file (the one for a
//!   profile whose tracks differ), the same figures within 0.05 %.
//! - `rough_runway_2km_wide_body_case`: the shipped 3-DOF wide-body on its four-wheel bogie
//!   mains (ten tyres) over the same 2 km at 70 m/s.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use gearsim::scenario::run_metrics;

fn config(name: &str, overrides: &[&str]) -> gearsim::config::Config {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("studies/configs/{name}.toml"));
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    gearsim::config::load(&p, &o).expect("example loads")
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("ground_roll");
    g.sample_size(10);
    // Ten samples of the rough runway (criterion's linear sampling: 55 iterations) take 4 s
    // at 70 ms a case and 7–15 s on a slower or busier machine (130–270 ms seen): room
    // for them, so criterion need not stretch its sampling.
    g.measurement_time(std::time::Duration::from_secs(20));
    let wide = config("wide_body_takeoff", &[]);
    g.bench_function("takeoff_wide_body_case", |b| {
        b.iter(|| {
            let model = gearsim::scenario::run::assemble(&wide).unwrap();
            black_box(run_metrics(&wide, &model, &[]).unwrap().1[0])
        })
    });
    let explicit = config("wide_body_takeoff", &["solver={method=\"dopri5\", rtol=1e-5}"]);
    g.bench_function("takeoff_wide_body_dopri5_case", |b| {
        b.iter(|| {
            let model = gearsim::scenario::run::assemble(&explicit).unwrap();
            black_box(run_metrics(&explicit, &model, &[]).unwrap().1[0])
        })
    });
    let rough = config("single_aisle_rough_runway", &["scenario.speed=70", "scenario.duration=28.571", "scenario.window=26"]);
    g.bench_function("rough_runway_2km_case", |b| {
        b.iter(|| {
            let model = gearsim::scenario::run::assemble(&rough).unwrap();
            black_box(run_metrics(&rough, &model, &[]).unwrap().1[0])
        })
    });
    let rough_6dof = config("single_aisle_rough_runway_6dof", &["scenario.speed=70", "scenario.duration=28.571", "scenario.window=26"]);
    g.bench_function("rough_runway_2km_6dof_case", |b| {
        b.iter(|| {
            let model = gearsim::scenario::run::assemble(&rough_6dof).unwrap();
            black_box(run_metrics(&rough_6dof, &model, &[]).unwrap().1[0])
        })
    });
    let wide_rough = config("wide_body_rough_runway", &["scenario.speed=70", "scenario.duration=28.571", "scenario.window=26"]);
    g.bench_function("rough_runway_2km_wide_body_case", |b| {
        b.iter(|| {
            let model = gearsim::scenario::run::assemble(&wide_rough).unwrap();
            black_box(run_metrics(&wide_rough, &model, &[]).unwrap().1[0])
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
