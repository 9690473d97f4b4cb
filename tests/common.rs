//! Helpers shared by the integration tests.

use std::path::{Path, PathBuf};

use gearsim::config::{self, Config};
use gearsim::record::History;
use gearsim::scenario::driver::Quiet;
use gearsim::scenario::{run_case, CaseResult};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The shipped configurations (`studies/configs/*.toml`), in name order; anything else in
/// the folder — a `results/` a command run from there wrote, say — is not one.
pub fn shipped_configs() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("studies/configs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

pub fn example(name: &str) -> PathBuf {
    root().join("studies/configs").join(format!("{name}.toml"))
}

/// The override that runs a case with fixed-step RK4 at 0.4 ms, for tests that integrate
/// recorded samples by trapezoids and need them dense and evenly spaced.
pub const RK4: &str = "solver={method=\"rk4\", step=4e-4}";

pub fn load(name: &str, overrides: &[&str]) -> Config {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    config::load(&example(name), &o).unwrap_or_else(|e| panic!("{e}"))
}

/// A case run with its selected channels kept in memory.
pub struct Ran {
    pub result: CaseResult,
    pub history: History,
}

impl std::ops::Deref for Ran {
    type Target = CaseResult;
    fn deref(&self) -> &CaseResult {
        &self.result
    }
}

impl Ran {
    /// A metric by name (the drop test's are `<leg>_<metric>`).
    pub fn metric(&self, name: &str) -> f64 {
        self.result.metric(name).unwrap_or_else(|| panic!("no metric {name}"))
    }
}

pub fn run(cfg: &Config) -> Ran {
    let mut history = History::new(cfg.output.every);
    let result = run_case(cfg, Some(&mut history), &mut Quiet).unwrap_or_else(|e| panic!("{e}"));
    Ran { result, history }
}

pub fn column<'a>(r: &'a Ran, name: &str) -> &'a [f64] {
    r.history.column(name).unwrap_or_else(|| panic!("no channel {name}"))
}

/// A shipped configuration with TOML appended (events, say), written into a temporary
/// folder with its component paths made absolute, and loaded with the overrides.
pub fn load_with(name: &str, extra: &str, overrides: &[&str]) -> (tempfile::TempDir, Config) {
    let dir = tempfile::tempdir().unwrap();
    let src = std::fs::read_to_string(example(name)).unwrap();
    let text = src.replace("../components", &root().join("studies/components").display().to_string()) + extra;
    let p = dir.path().join(format!("{name}.toml"));
    std::fs::write(&p, text).unwrap();
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let cfg = config::load(&p, &o).unwrap_or_else(|e| panic!("{e}"));
    (dir, cfg)
}

/// A shipped configuration on another runway file (its `runway = ` line pointed at
/// `runway`), written into `dir` with its component paths made absolute, and loaded with
/// the overrides.
pub fn load_on_runway(name: &str, runway: &Path, dir: &Path, overrides: &[&str]) -> Result<Config, config::ConfigError> {
    let src = std::fs::read_to_string(example(name)).unwrap();
    let line = src.lines().find(|l| l.starts_with("runway = ")).unwrap_or_else(|| panic!("{name} names no runway"));
    let text = src
        .replace(line, &format!("runway = \"{}\"", runway.display()))
        .replace("../components", &root().join("studies/components").display().to_string());
    let p = dir.join(format!("{name}_on_{}", runway.file_name().unwrap().to_string_lossy()));
    std::fs::write(&p, text).unwrap();
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    config::load(&p, &o)
}

/// Copies studies/ into a temporary folder so a test can break one file.
pub fn scratch_studies() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_dir(&root().join("studies"), &dir.path().join("studies"));
    dir
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

/// Replaces `from` by `to` in a file, asserting it was there.
pub fn edit(path: &Path, from: &str, to: &str) {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(s.contains(from), "{} does not contain {from:?}", path.display());
    std::fs::write(path, s.replacen(from, to, 1)).unwrap();
}

pub fn gearsim() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_gearsim"))
}
