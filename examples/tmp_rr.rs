fn main() {
    let p = std::path::PathBuf::from("studies/configs/single_aisle_rough_runway.toml");
    let o: Vec<String> = ["scenario.speed=70", "scenario.duration=28.571", "scenario.window=26"].iter().map(|s| s.to_string()).collect();
    let cfg = gearsim::config::load(&p, &o).unwrap();
    let n: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(1);
    for _ in 0..n {
        let model = gearsim::scenario::run::assemble(&cfg).unwrap();
        let r = gearsim::scenario::run_metrics(&cfg, &model, &[]).unwrap();
        println!("{:?}", &r.1[..4]);
    }
}
