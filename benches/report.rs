//! The HTML report of the shipped envelope study (600 cases, its critical cases' time
//! histories): `gearsim report` from the results folder to the written page — reading the
//! Parquet dataset, envelopes and histories, binning, sampling and drawing every chart.
//! The budget is 10 s for a 100 000-case study; the report's cost grows with the
//! case count only through reading and binning the columns (tests/report.rs prints the
//! 100 000-case time).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use gearsim::study::{post_process, runner, RunOptions, Study};

fn bench(c: &mut Criterion) {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/drop_envelope.toml");
    let s = Study::load(&p).expect("example study loads");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("envelope");
    runner::run(&s, &RunOptions::new(out.clone()), &gearsim::study::Unobserved).unwrap();
    post_process(&s, &out).unwrap();
    let mut g = c.benchmark_group("report");
    g.sample_size(10);
    g.bench_function("drop_envelope_600_cases", |b| {
        b.iter(|| black_box(gearsim::report::write(&out, Some(&dir.path().join("r.html"))).unwrap().bytes))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
