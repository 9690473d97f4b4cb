//! Study-engine benchmarks on the shipped envelope study, cut to its first 200 cases
//! (all weight/sink pairs and speeds, a few Monte Carlo samples):
//! - `bare`: the same cases run one after another with no engine (configuration patch,
//!   assembly, trim, integration, metrics) — the reference for the engine's overhead;
//! - `engine_1_thread`, `engine_2_threads`: `study run` as users run it (rayon, rows,
//!   Parquet parts, manifest), without the envelope post-processing.
//! - `case_config_only`: the configuration patch and check alone, the part of a case that
//!   is not simulation.
//!
//! Cases per second = 200 / time; parallel efficiency = t1 / (2·t2).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use gearsim::record::Reduce;
use gearsim::study::{runner, RunOptions, Shard, Study};

const CASES: u64 = 200;

fn study() -> Study {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/drop_envelope.toml");
    Study::load(&p).expect("example study loads")
}

fn bench(c: &mut Criterion) {
    let s = study();
    let n = s.cases();
    let shard = Shard { index: 0, count: (n / CASES) as usize };
    let reducers: Vec<(String, Reduce)> = s.file.metrics.iter().map(|m| (m.channel.clone(), m.reduce)).collect();
    let mut g = c.benchmark_group("study_200_cases");
    g.sample_size(10);
    g.bench_function("bare", |b| {
        b.iter(|| {
            for case in shard.range(n) {
                let cfg = s.case_config(case).unwrap();
                let model = gearsim::scenario::run::assemble(&cfg).unwrap();
                black_box(gearsim::scenario::run_metrics(&cfg, &model, &reducers).unwrap().1[0]);
            }
        })
    });
    // The per-case cost outside the simulation: patch the configuration and check it.
    g.bench_function("case_config_only", |b| {
        b.iter(|| {
            for case in shard.range(n) {
                black_box(s.case_config(case).unwrap());
            }
        })
    });
    for threads in [1, 2] {
        g.bench_function(format!("engine_{threads}_thread{}", if threads > 1 { "s" } else { "" }), |b| {
            b.iter(|| {
                let dir = tempfile::tempdir().unwrap();
                let opts = RunOptions { threads: Some(threads), shard, ..RunOptions::new(dir.path().to_path_buf()) };
                black_box(runner::run(&s, &opts, &gearsim::study::Unobserved).unwrap().ran)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
