//! The HTML report in a real browser: every shipped study's and optimisation's report is
//! loaded by headless Chromium, which must log no console message (errors, failed loads,
//! script exceptions) and whose rendered DOM must hold the expected sections and SVG
//! charts; each report passes `tidy -errors` (an HTML validator); a screenshot of the
//! envelope study's report is kept as test output; a 100 000-case study's report stays
//! under 5 MB.
//!
//! Chromium and tidy are installed by `.ci/run` (Debian packages `chromium` and `tidy`).
//! Missing either is a failure, not a pass: the tests would otherwise prove nothing.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common::{gearsim, root};

/// The Chromium binary, or a failure that says how to install it.
fn chromium() -> PathBuf {
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        if let Ok(o) = Command::new("sh").arg("-c").arg(format!("command -v {name}")).output() {
            let p = String::from_utf8_lossy(&o.stdout).trim().to_string();
            if o.status.success() && !p.is_empty() {
                return PathBuf::from(p);
            }
        }
    }
    panic!("headless Chromium is needed for the report tests: `apt-get install chromium` (.ci/run does it)");
}

/// What the browser made of a page.
struct Loaded {
    dom: String,
    console: Vec<String>,
}

/// Loads `page` in headless Chromium (no network: the report must need none) and returns
/// its DOM after the scripts ran and every console message; with `screenshot`, also
/// saves the first 1400 × 2600 pixels there.
fn load(page: &Path, screenshot: Option<&Path>) -> Loaded {
    let profile = tempfile::tempdir().unwrap();
    let mut cmd = Command::new(chromium());
    // As root in a container Chromium needs --no-sandbox; the background-networking flags
    // keep it from calling home on a closed network.
    cmd.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-extensions",
        "--enable-logging=stderr",
        "--v=0",
        "--window-size=1400,2600",
    ]);
    cmd.arg(format!("--user-data-dir={}", profile.path().display()));
    match screenshot {
        Some(s) => cmd.arg(format!("--screenshot={}", s.display())),
        None => cmd.arg("--dump-dom"),
    };
    let url = format!("file://{}", page.canonicalize().unwrap().display());
    let o = cmd.arg(&url).output().expect("run chromium");
    assert!(o.status.success(), "chromium failed on {url}: {}", String::from_utf8_lossy(&o.stderr));
    let console = String::from_utf8_lossy(&o.stderr).lines().filter(|l| l.contains(":CONSOLE")).map(String::from).collect();
    Loaded { dom: String::from_utf8_lossy(&o.stdout).into_owned(), console }
}

/// `tidy -errors` on the page: no HTML errors.
fn assert_valid_html(page: &Path) {
    let o = Command::new("tidy")
        .args(["-errors", "-quiet"])
        .arg(page)
        .output()
        .unwrap_or_else(|e| panic!("tidy (an HTML validator) is needed: `apt-get install tidy` (.ci/run does it): {e}"));
    assert!(o.status.success(), "{} is not valid HTML:\n{}", page.display(), String::from_utf8_lossy(&o.stderr));
}

/// Loads a report and checks the browser logged nothing, the script ran to its end, and
/// the sections `ids` are there with at least `min_svg` charts.
fn assert_opens(page: &Path, ids: &[&str], min_svg: usize) -> Loaded {
    let l = load(page, None);
    assert!(l.console.is_empty(), "{}: the browser console logged:\n{}", page.display(), l.console.join("\n"));
    assert!(l.dom.contains("data-report-ready=\"1\""), "{}: the report's script did not run to its end", page.display());
    for id in ids {
        assert!(l.dom.contains(&format!("<section id=\"{id}\"")), "{}: no section #{id}", page.display());
    }
    let svgs = l.dom.matches("<svg").count();
    assert!(svgs >= min_svg, "{}: {svgs} SVG charts, expected at least {min_svg}", page.display());
    // No network fetches: nothing in the page points outside it.
    for attr in ["src=\"http", "href=\"http", "url(http", "@import"] {
        assert!(!l.dom.contains(attr), "{}: the page fetches ({attr})", page.display());
    }
    l
}

fn run_ok(args: &[&str], extra: &[&Path]) {
    let o = gearsim().args(args).args(extra).output().unwrap();
    assert!(o.status.success(), "gearsim {args:?} {extra:?}: {}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
}

/// The shipped envelope study, run with `--report`: the report has every section, a
/// histogram and scatter plots per metric with the critical points marked, each critical
/// case linked to its time histories (the link targets exist), opens in Chromium with no
/// console message, passes tidy, and is screenshotted into the test output.
#[test]
fn envelope_study_report_opens_in_a_browser() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("envelope");
    run_ok(&["study", "run", "studies/drop_envelope.toml", "--quiet", "--report", "--out"], &[&out]);
    let page = out.join("report.html");
    let text = std::fs::read_to_string(&page).unwrap();
    assert!(text.len() < 5_000_000, "{} bytes", text.len());
    assert_valid_html(&page);
    let l = assert_opens(&page, &["study", "envelope", "grouped", "distributions", "failures", "cases"], 100);
    // Provenance and design.
    for s in ["git revision", "drop_envelope.toml", "monte_carlo", "truncated_normal", "600 of 600 cases"] {
        assert!(l.dom.contains(s), "no {s:?} in the report");
    }
    // Every critical-case link has its target, with the case's time-history charts.
    let links: Vec<&str> = l.dom.split("href=\"#case-").skip(1).map(|s| &s[..s.find('"').unwrap()]).collect();
    assert!(!links.is_empty());
    for id in &links {
        let at = l.dom.find(&format!("<details id=\"case-{id}\"")).unwrap_or_else(|| panic!("link to case {id} has no target"));
        let block = &l.dom[at..at + l.dom[at..].find("</details>").unwrap()];
        assert!(block.contains("<svg") && block.contains("vertical load (kN)"), "case {id} has no time-history chart");
    }
    // Critical points on the scatter plots, and a histogram per plotted metric.
    assert!(l.dom.matches("class=\"critical\"").count() >= 20);
    assert!(l.dom.contains("Distribution of main_peak_vertical_load"));
    // The screenshot, kept where the test output is.
    let shots = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("report");
    std::fs::create_dir_all(&shots).unwrap();
    let png = shots.join("drop_envelope_report.png");
    let _ = std::fs::remove_file(&png);
    let shot = load(&page, Some(&png));
    assert!(shot.console.is_empty(), "{:?}", shot.console);
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 20_000, "screenshot {} is {} bytes", png.display(), bytes.len());
    println!("screenshot of the envelope study's report: {}", png.display());
}

/// Every shipped study and optimisation problem, run and reported: each report opens in
/// Chromium with no console message and passes tidy. The Saltelli study's report has its
/// Sobol' bars; an optimisation's has its convergence and constraint margins; a single
/// run's has its figures.
#[test]
fn every_shipped_study_report_opens_in_a_browser() {
    let d = tempfile::tempdir().unwrap();
    let mut studies: Vec<PathBuf> = std::fs::read_dir(root().join("studies"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    studies.sort();
    let mut reported = 0;
    for s in &studies {
        let name = s.file_stem().unwrap().to_string_lossy().into_owned();
        let out = d.path().join(&name);
        let text = std::fs::read_to_string(s).unwrap();
        let optimisation = text.contains("[objective]");
        if optimisation {
            run_ok(&["optimize", "--quiet", "--report", "--out"], &[&out, s]);
        } else if name != "drop_envelope" {
            // (drop_envelope has its own test.)
            run_ok(&["study", "run", "--quiet", "--report", "--out"], &[&out, s]);
        } else {
            continue;
        }
        let page = out.join("report.html");
        assert_valid_html(&page);
        let bytes = std::fs::metadata(&page).unwrap().len();
        assert!(bytes < 5_000_000, "{name}: {bytes} bytes");
        if optimisation {
            let l = assert_opens(&page, &["problem", "convergence", "result"], 1);
            assert!(l.dom.contains("Convergence") && l.dom.contains("margin"), "{name}");
        } else {
            let l = assert_opens(&page, &["study", "envelope", "distributions", "failures"], 10);
            if text.contains("saltelli") {
                assert!(l.dom.contains("<section id=\"sensitivity\"") && l.dom.contains("Sobol' indices of"), "{name}: no Sobol' bars");
                assert!(l.dom.contains("class=\"whisker\""), "{name}: no confidence intervals");
            }
        }
        reported += 1;
    }
    assert!(reported >= 10, "{reported} reports");
    // A single run's folder.
    let out = d.path().join("run");
    run_ok(&["run", "studies/configs/main_gear_drop_3p05_spinup.toml", "--quiet", "--out"], &[&out]);
    run_ok(&["report"], &[&out]);
    assert_valid_html(&out.join("report.html"));
    let l = assert_opens(&out.join("report.html"), &["case", "summary", "figures"], 2);
    assert!(l.dom.contains("Load–stroke"));
}

/// A 100 000-case study (short drops, so it runs in about half a minute): its report bins
/// and samples, so it stays under 5 MB and its scatter plots draw a fixed number of points
/// whatever the case count; it still opens in the browser. (The time it takes is printed,
/// not asserted; benches/report.rs times the 600-case envelope study's report.)
#[test]
fn report_of_a_100k_case_study_stays_small() {
    let d = tempfile::tempdir().unwrap();
    let study = d.path().join("large.toml");
    let cfg = root().join("studies/configs/main_gear_drop_3p05_spinup.toml");
    std::fs::write(
        &study,
        format!(
            r#"name = "large"
description = "100 000 short drops: the report's scale test"
config = "{}"
seed = 5
batch_size = 10000
overrides = ["scenario.duration=0.0005"]
[[parameters]]
name = "sink_rate"
path = "scenario.sink_rate"
unit = "m/s"
distribution = {{ kind = "uniform", low = 1.5, high = 3.66 }}
[[parameters]]
name = "cd"
path = "oleo.discharge_coefficient"
distribution = {{ kind = "truncated_normal", mean = 0.69, sd = 0.035, low = 0.55, high = 0.85 }}
[[parameters]]
name = "tyre_pressure"
path = "tyre.inflation_pressure"
unit = "Pa"
distribution = {{ kind = "uniform", low = 1.4535e6, high = 1.6065e6 }}
[[design]]
kind = "monte_carlo"
parameters = ["sink_rate", "cd", "tyre_pressure"]
samples = 100000
"#,
            cfg.display()
        ),
    )
    .unwrap();
    let out = d.path().join("large");
    run_ok(&["study", "run", "--quiet", "--out"], &[&out, &study]);
    let t0 = std::time::Instant::now();
    run_ok(&["report"], &[&out]);
    let took = t0.elapsed().as_secs_f64();
    let page = out.join("report.html");
    let text = std::fs::read_to_string(&page).unwrap();
    println!("report of 100 000 cases: {} kB in {took:.2} s", text.len() / 1000);
    assert!(text.len() < 5_000_000, "{} bytes", text.len());
    assert!(
        text.contains("Histograms bin all 100000 completed cases; scatter plots show 400 of them"),
        "the scatter plots are not sampled"
    );
    assert!(text.contains("100000 of 100000 cases in the dataset"));
    assert_opens(&page, &["study", "envelope", "distributions"], 5);
}
