//! A results folder: one case run and written — the time history (Parquet, streamed as
//! the case runs), the summary (JSON), the figures (PNG and SVG) the scenario asks for, and
//! the manifest.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::manifest::{write_atomic, Manifest};
use super::parquet::TimeHistoryWriter;
use super::plot::{self, Panel};
use super::OutputError;
use crate::config::Config;
use crate::scenario::driver::Observer;
use crate::scenario::{run_case, CaseResult, RunError, RunStatus};

/// Why a results folder could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ResultsError {
    #[error(transparent)]
    Run(#[from] RunError),
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// The summary file: status and the scenario's summary.
#[derive(Serialize)]
struct SummaryFile<'a> {
    name: &'a str,
    status: &'a RunStatus,
    #[serde(flatten)]
    summary: &'a serde_json::Value,
    metrics: serde_json::Map<String, serde_json::Value>,
}

/// Files a run wrote.
pub struct Written {
    pub dir: PathBuf,
    pub files: Vec<PathBuf>,
    pub result: CaseResult,
}

/// Runs the configured case and writes `dir/`: `time_history.parquet`, `summary.json`,
/// `manifest.json`, and the scenario's figures as `.png` and `.svg`.
pub fn run_to_folder(cfg: &Config, dir: &Path, observer: &mut dyn Observer) -> Result<Written, ResultsError> {
    std::fs::create_dir_all(dir).map_err(|e| OutputError::write(dir, e))?;
    let started = super::manifest::utc_now();
    let th_path = dir.join("time_history.parquet");
    let mut writer = TimeHistoryWriter::new(&th_path, cfg.output.every);
    let mut files = vec![th_path.clone()];
    let result = run_case(cfg, Some(&mut writer), observer)?;
    writer.close()?;
    let metrics = result.metrics.iter().map(|m| (m.name.clone(), serde_json::json!(m.value))).collect();
    let summary = SummaryFile { name: &cfg.name, status: &result.outcome.status, summary: &result.summary, metrics };
    let sp = dir.join("summary.json");
    write_atomic(&sp, serde_json::to_string_pretty(&summary).expect("serialisable").as_bytes())?;
    files.push(sp);
    if cfg.output.plots {
        files.extend(write_figures(&result, dir)?);
    }
    let mp = dir.join("manifest.json");
    files.push(mp.clone());
    let manifest = Manifest {
        gearsim_version: crate::version(),
        configuration: cfg.path.display().to_string(),
        name: &cfg.name,
        description: &cfg.description,
        overrides: &cfg.overrides,
        started_utc: started,
        wall_time_s: result.wall_time_s,
        inputs: cfg.files.iter().map(|(p, t)| super::manifest::InputFile { path: p.display().to_string(), text: t.clone() }).collect(),
        resolved: &cfg.resolved,
        trim: &result.trim,
        solver: &cfg.solver,
        status: &result.outcome.status,
        steps: result.outcome.steps,
        derivative_evaluations: result.outcome.evaluations,
        energy_balance_error: result.energy_balance_error,
        outputs: files.iter().map(|p| p.file_name().unwrap_or_default().to_string_lossy().into_owned()).collect(),
        figures: &result.figures,
    };
    manifest.write(&mp)?;
    Ok(Written { dir: dir.to_path_buf(), files, result })
}

/// Renders the scenario's figures from the case's in-memory history.
pub fn write_figures(r: &CaseResult, dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    let h = &r.history;
    let col = |n: &str| h.column(n).map(|c| c.to_vec()).unwrap_or_default();
    let mut written = Vec::new();
    for f in &r.figures {
        let xs: Vec<Vec<Vec<f64>>> = f.panels.iter().map(|p| p.series.iter().map(|s| col(&s.x)).collect()).collect();
        let panels: Vec<Panel> = f
            .panels
            .iter()
            .zip(&xs)
            .map(|(p, xp)| Panel {
                y_label: p.y_label.clone(),
                series: p
                    .series
                    .iter()
                    .zip(xp)
                    .map(|(s, x)| (s.label.clone(), x.as_slice(), col(&s.y).into_iter().map(|v| v * s.scale).collect()))
                    .collect(),
            })
            .collect();
        let stem = dir.join(&f.stem);
        let shade = f.shade.as_ref().map_or_else(plot::Shade::default, |s| {
            // The x-axis stretches (time) while the channel is in a range.
            let (xs, c) = (col("time"), col(&s.channel));
            let inside = |v: f64| s.ranges.iter().any(|&(a, b)| v >= a && v < b);
            let mut intervals = Vec::new();
            let mut start = None;
            for (k, (&t, &v)) in xs.iter().zip(&c).enumerate() {
                match (start, inside(v)) {
                    (None, true) => start = Some(t),
                    (Some(t0), false) => {
                        intervals.push((t0, xs[k.saturating_sub(1)].max(t0)));
                        start = None;
                    }
                    _ => {}
                }
            }
            if let (Some(t0), Some(&t1)) = (start, xs.last()) {
                intervals.push((t0, t1));
            }
            plot::Shade { intervals, label: s.label.clone() }
        });
        plot::shaded_panels(&stem, &f.title, &f.x_label, &panels, f.size, &shade)?;
        written.push(stem.with_extension("png"));
        written.push(stem.with_extension("svg"));
    }
    if r.model.airframe.rotates() {
        let stem = dir.join("side_view");
        let (title, shapes) = side_view(r);
        plot::side_view(&stem, &title, &shapes, (1200, 520))?;
        written.push(stem.with_extension("png"));
        written.push(stem.with_extension("svg"));
    }
    Ok(written)
}

/// The whole aircraft at release, seen from the side: its body axis through the CG at the
/// trimmed pitch, each leg's strut from its attachment to its axle and its tyre (a bogie's
/// beam from its pivot to each of its axles, a tyre on each), the aerodynamic reference
/// point and the runway.
fn side_view(r: &CaseResult) -> (String, Vec<plot::Shape>) {
    use plot::Shape;
    let m = &r.model;
    let x = &r.initial_state;
    let a = &x[m.airframe_offset..];
    let body = m.airframe.motion(a);
    let up = |v: &nalgebra::Vector3<f64>| (v.x, -v.z);
    let mut shapes = Vec::new();
    let mut reach = 5.0f64;
    let mut lowest = f64::INFINITY;
    for (k, leg) in m.legs.iter().enumerate() {
        let (ra, _) = body.point(&leg.attachment);
        let (axle, _) = leg.axle.motion(&x[leg.axle_offset..]);
        shapes.push(Shape::Line { label: format!(" {}", leg.name), points: vec![up(&axle), up(&ra)], colour: k, dashed: false });
        let radius = leg.wheels.iter().map(|w| w.tyre.radius).fold(0.0, f64::max);
        // The wheels' centres: the axle, or each of a bogie's axles where its pitch puts it.
        let centres: Vec<nalgebra::Vector3<f64>> = match &leg.bogie {
            None => vec![axle],
            Some(b) => (0..b.params.axles.len())
                .map(|i| {
                    let (r, _) = b.params.axle_position(i, x[b.offset]);
                    axle + body.direction(&nalgebra::Vector3::new(r[0], 0.0, r[1]))
                })
                .collect(),
        };
        if leg.bogie.is_some() {
            for c in &centres {
                shapes.push(Shape::Line { label: String::new(), points: vec![up(&axle), up(c)], colour: k, dashed: false });
            }
        }
        for c in &centres {
            shapes.push(Shape::Circle { centre: up(c), radius, colour: k });
            lowest = lowest.min(-c.z - radius);
        }
        reach = reach.max((ra.x - body.position.x).abs() + 5.0);
    }
    let axis = body.direction(&nalgebra::Vector3::x());
    let (p0, p1) = (body.position - axis * reach, body.position + axis * reach);
    shapes.push(Shape::Line { label: " body x axis".into(), points: vec![up(&p0), up(&p1)], colour: usize::MAX, dashed: true });
    shapes.push(Shape::Marker { label: " CG".into(), at: up(&body.position), colour: usize::MAX });
    if let Some(p) = m.airframe.aero_params() {
        let cg = m.airframe_cg();
        let arm = nalgebra::Vector3::new(p.reference_point[0] - cg[0], p.reference_point[1] - cg[1], p.reference_point[2] - cg[2]);
        let (rp, _) = body.point(&arm);
        shapes.push(Shape::Marker { label: " aero ref".into(), at: up(&rp), colour: 3 });
    }
    let (gx0, gx1) = (body.position.x - reach, body.position.x + reach);
    shapes.push(Shape::Line { label: String::new(), points: vec![(gx0, 0.0), (gx1, 0.0)], colour: usize::MAX, dashed: false });
    let pitch = m.airframe.pitch(a).to_degrees();
    // On the ground the undeflected tyre circles reach below the runway by the deflection.
    let clearance = if lowest < 0.0 {
        format!("tyres deflected up to {:.0} mm", -lowest * 1e3)
    } else {
        format!("lowest tyre {:.0} mm above the runway", lowest * 1e3)
    };
    let title = format!("Side view at release — pitch {pitch:.2}°, sink {:.2} m/s, {clearance}", a[crate::model::aircraft::state::W]);
    (title, shapes)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The wide-body's side view at its ground start draws a tyre at each wheel centre —
    /// the nose's axle and both axles of each bogie, five tyres — with each bogie's beam
    /// from its pivot to its axles; every tyre circle reaches below the runway by its
    /// deflection, and the title gives the largest (the circles' lowest point).
    #[test]
    fn a_bogie_is_drawn_with_a_tyre_on_each_axle() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/configs/wide_body_rough_runway.toml");
        let o = ["scenario.duration=0.05".to_string(), "scenario.window=0.02".to_string()];
        let cfg = crate::config::load(&path, &o).unwrap();
        let r = run_case(&cfg, None::<crate::record::Discard>, &mut crate::scenario::driver::Quiet).unwrap();
        let (title, shapes) = side_view(&r);
        let circles: Vec<(f64, f64, f64)> = shapes
            .iter()
            .filter_map(|s| if let plot::Shape::Circle { centre, radius, .. } = s { Some((centre.0, centre.1, *radius)) } else { None })
            .collect();
        assert_eq!(circles.len(), 5, "{circles:?}");
        let beams = shapes.iter().filter(|s| matches!(s, plot::Shape::Line { label, .. } if label.is_empty())).count();
        assert_eq!(beams, 4 + 1, "two beam arms a bogie and the runway");
        // Behind the nose's tyre (the foremost), the mains' four: the left and right bogies
        // coincide from the side, each with a tyre fore and one aft of its pivot, the
        // bogie's wheelbase apart (the beam all but level at the start).
        let b = &r.model.legs.iter().find_map(|l| l.bogie.as_ref()).unwrap().params;
        let wheelbase = (b.axles[0] - b.axles[1]).abs();
        let mut xs: Vec<f64> = circles.iter().map(|c| c.0).collect();
        xs.sort_by(f64::total_cmp);
        assert!((xs[0] - xs[1]).abs() < 1e-9 && (xs[2] - xs[3]).abs() < 1e-9, "{xs:?}");
        assert!(((xs[2] - xs[0]) / wheelbase - 1.0).abs() < 1e-3, "{} m apart, the wheelbase {wheelbase} m", xs[2] - xs[0]);
        assert!(circles.iter().all(|c| c.1 - c.2 < 0.0), "every tyre deflected: {circles:?}");
        let lowest = circles.iter().map(|c| c.1 - c.2).fold(f64::INFINITY, f64::min);
        assert!(title.contains(&format!("tyres deflected up to {:.0} mm", -lowest * 1e3)), "{title}");
    }
}
