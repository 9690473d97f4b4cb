//! Linearisation: the state-space matrices of the model about a point, by central
//! differences, and its modes.
//!
//! ẋ = A·δx + B·δu, y = C·δx + D·δu about (t, x, u), each column from
//! (f(x + h·e_i) − f(x − h·e_i))/(2h) with a perturbation scaled to its variable,
//! h_i = 10⁻⁶·max(|x_i|, 1) (states in SI units; inputs likewise). The energy ledger's
//! states are integrals of the others, not dynamics, and are left out. The modes are A's
//! eigenvalues λ = σ ± iω_d (Schur decomposition): the undamped natural frequency |λ|/2π,
//! the damped frequency ω_d/2π and the damping ratio ζ = −σ/|λ|; each mode's shape is
//! its right eigenvector (by one step of inverse iteration on A − λI, complex LU), and a
//! state's participation is that component's magnitude over the largest.

use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

use crate::integrate::OdeSystem;
use crate::system::{Channel, Sim};

/// One mode of the linearised model.
#[derive(Debug, Clone, Serialize)]
pub struct LinearMode {
    /// The eigenvalue's real and imaginary parts (1/s).
    pub real: f64,
    pub imag: f64,
    /// Undamped natural frequency |λ|/2π and damped frequency |Im λ|/2π (Hz).
    pub natural_frequency: f64,
    pub damped_frequency: f64,
    /// Damping ratio −Re λ/|λ| (–; negative: unstable; NaN for a zero eigenvalue — a
    /// neutral freedom such as position along the runway or a wheel's angle).
    pub damping_ratio: f64,
    /// The states taking part most, by their share of the mode shape (largest 1), at most
    /// eight and above 1 %.
    pub participation: Vec<(String, f64)>,
}

/// The linearised model at one point.
#[derive(Debug, Clone, Serialize)]
pub struct Linearisation {
    pub time: f64,
    pub states: Vec<String>,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    /// Row-major matrices: A is states × states, B states × inputs, C outputs × states,
    /// D outputs × inputs.
    #[serde(serialize_with = "rows")]
    pub a: DMatrix<f64>,
    #[serde(serialize_with = "rows")]
    pub b: DMatrix<f64>,
    #[serde(serialize_with = "rows")]
    pub c: DMatrix<f64>,
    #[serde(serialize_with = "rows")]
    pub d: DMatrix<f64>,
    /// Oscillatory modes once (the upper of each conjugate pair) and real modes, by
    /// natural frequency.
    pub modes: Vec<LinearMode>,
}

fn rows<S: serde::Serializer>(m: &DMatrix<f64>, s: S) -> Result<S::Ok, S::Error> {
    let v: Vec<Vec<f64>> = (0..m.nrows()).map(|i| m.row(i).iter().copied().collect()).collect();
    v.serialize(s)
}

/// The relative perturbation of a central difference.
const REL: f64 = 1e-6;
/// Eigenvalues smaller than this (1/s) are the zero of a neutral freedom, up to the
/// differences' rounding.
const ZERO_EIGENVALUE: f64 = 1e-6;

/// Linearises the case `sim` at (t, x) with the inputs it follows now, for the output
/// channels `outputs` (their values after each evaluation).
pub fn linearise(sim: &mut Sim, t: f64, x: &[f64], outputs: &[Channel]) -> Linearisation {
    let model = sim.model.clone();
    let n_dyn = model.ledger_offset;
    let n = model.dim();
    let states: Vec<String> = (0..n_dyn).map(|i| model.layout.state_name(i).0).collect();
    let input_names: Vec<String> = model.inputs().names().to_vec();
    let nu = input_names.len();
    let ny = outputs.len();
    let mut d = vec![0.0; n];
    let eval = |sim: &mut Sim, x: &[f64], d: &mut Vec<f64>| -> Vec<f64> {
        sim.rhs(t, x, d);
        outputs.iter().map(|c| sim.channel_value(&c.source, x)).collect()
    };
    let (mut a, mut b) = (DMatrix::zeros(n_dyn, n_dyn), DMatrix::zeros(n_dyn, nu));
    let (mut c, mut dd) = (DMatrix::zeros(ny, n_dyn), DMatrix::zeros(ny, nu));
    let mut xp = x.to_vec();
    for j in 0..n_dyn {
        let h = REL * x[j].abs().max(1.0);
        xp[j] = x[j] + h;
        let yp = eval(sim, &xp, &mut d);
        let fp = d[..n_dyn].to_vec();
        xp[j] = x[j] - h;
        let ym = eval(sim, &xp, &mut d);
        xp[j] = x[j];
        for i in 0..n_dyn {
            a[(i, j)] = (fp[i] - d[i]) / (2.0 * h);
        }
        for k in 0..ny {
            c[(k, j)] = (yp[k] - ym[k]) / (2.0 * h);
        }
    }
    for j in 0..nu {
        let saved = sim.ws.inputs.signal(j).clone();
        let u = saved.value(t);
        if !u.is_finite() {
            // An input standing at no limit (an anti-skid's open ceiling) has no slope.
            continue;
        }
        let h = REL * u.abs().max(1.0);
        sim.ws.inputs.hold(j, u + h);
        let yp = eval(sim, x, &mut d);
        let fp = d[..n_dyn].to_vec();
        sim.ws.inputs.hold(j, u - h);
        let ym = eval(sim, x, &mut d);
        sim.ws.inputs.set_signal(j, saved);
        for i in 0..n_dyn {
            b[(i, j)] = (fp[i] - d[i]) / (2.0 * h);
        }
        for k in 0..ny {
            dd[(k, j)] = (yp[k] - ym[k]) / (2.0 * h);
        }
    }
    // Leave the case evaluated at the point itself.
    sim.rhs(t, x, &mut d);
    let modes = modes_of(&a, &states);
    Linearisation { time: t, states, inputs: input_names, outputs: outputs.iter().map(|c| c.name.clone()).collect(), a, b, c, d: dd, modes }
}

impl Linearisation {
    /// The frequency response at ω (rad/s) of every output to the inputs combined with
    /// complex weights `u` ((input index, weight)): y = (C·(iωI − A)⁻¹·B + D)·u. A
    /// displacement e^{iωt} of a shaker's ground is the weights 1 on its elevation input and
    /// iω on its velocity input ([`crate::model::shaker`]). None where iωI − A is singular.
    pub fn frequency_response(&self, omega: f64, u: &[(usize, Complex<f64>)]) -> Option<Vec<Complex<f64>>> {
        let n = self.a.nrows();
        let mut m = DMatrix::<Complex<f64>>::from_fn(n, n, |i, j| Complex::new(-self.a[(i, j)], 0.0));
        for i in 0..n {
            m[(i, i)] += Complex::new(0.0, omega);
        }
        let mut bu = DVector::<Complex<f64>>::zeros(n);
        for &(j, w) in u {
            for i in 0..n {
                bu[i] += w * self.b[(i, j)];
            }
        }
        let x = m.lu().solve(&bu)?;
        Some(
            (0..self.c.nrows())
                .map(|k| {
                    let mut y = Complex::new(0.0, 0.0);
                    for i in 0..n {
                        y += x[i] * self.c[(k, i)];
                    }
                    for &(j, w) in u {
                        y += w * self.d[(k, j)];
                    }
                    y
                })
                .collect(),
        )
    }

    /// The linear model's time response from rest (δx = 0) to input deviations `u(t, δu)`
    /// (it fills δu, one per input), by classical RK4 at step `dt` for `steps` steps: the
    /// outputs' deviations y = C·δx + D·δu at each step's end, a row per step.
    pub fn time_response(&self, dt: f64, steps: usize, u: &mut dyn FnMut(f64, &mut [f64])) -> Vec<Vec<f64>> {
        let (n, nu) = (self.a.nrows(), self.b.ncols());
        let mut x = DVector::<f64>::zeros(n);
        let mut du = vec![0.0; nu];
        let mut f = |t: f64, x: &DVector<f64>, du: &mut Vec<f64>| -> DVector<f64> {
            u(t, du);
            &self.a * x + &self.b * DVector::from_column_slice(du)
        };
        let mut rows = Vec::with_capacity(steps);
        for k in 0..steps {
            let t = k as f64 * dt;
            let k1 = f(t, &x, &mut du);
            let k2 = f(t + 0.5 * dt, &(&x + &k1 * (0.5 * dt)), &mut du);
            let k3 = f(t + 0.5 * dt, &(&x + &k2 * (0.5 * dt)), &mut du);
            let k4 = f(t + dt, &(&x + &k3 * dt), &mut du);
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
            // The inputs at the step's end, for the direct term.
            f(t + dt, &x, &mut du);
            let y = &self.c * &x + &self.d * DVector::from_column_slice(&du);
            rows.push(y.iter().copied().collect());
        }
        rows
    }

    /// Index of a named input.
    pub fn input(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|n| n == name)
    }
}

/// Most QR sweeps per state the Schur decomposition may take.
const SCHUR_SWEEPS: usize = 200;

/// A's eigenvalues: the Schur decomposition of A balanced (Parlett–Reinsch: a diagonal
/// similarity that evens the rows' and columns' norms, so states in units far apart — a
/// tread twist in rad against a wheel speed in rad/s — do not stall the QR sweeps), with
/// a bound on its sweeps (unbounded, some matrices cycle for ever); none if it does not
/// converge even at a looser tolerance.
fn eigenvalues(a: &DMatrix<f64>) -> Option<DVector<Complex<f64>>> {
    let mut b = a.clone();
    nalgebra::linalg::balancing::balance_parlett_reinsch(&mut b);
    let n = a.nrows();
    for eps in [f64::EPSILON, 1e-12] {
        if let Some(s) = nalgebra::linalg::Schur::try_new(b.clone(), eps, SCHUR_SWEEPS * n) {
            return Some(s.complex_eigenvalues());
        }
    }
    None
}

/// The modes of A, named by `states` (none if its eigenvalues cannot be found).
pub fn modes_of(a: &DMatrix<f64>, states: &[String]) -> Vec<LinearMode> {
    let n = a.nrows();
    if n == 0 {
        return Vec::new();
    }
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1.0);
    let Some(eigenvalues) = eigenvalues(a) else { return Vec::new() };
    let mut modes: Vec<LinearMode> = eigenvalues
        .iter()
        .filter(|l| l.im >= 0.0)
        .map(|&l| {
            let mag = l.norm();
            let shape = shape_of(a, l, scale);
            let top = shape.iter().fold(0.0f64, |m, v| m.max(*v));
            let mut part: Vec<(String, f64)> = shape
                .iter()
                .enumerate()
                .filter(|(_, v)| top > 0.0 && **v / top > 0.01)
                .map(|(i, v)| (states[i].clone(), v / top))
                .collect();
            part.sort_by(|p, q| q.1.total_cmp(&p.1));
            part.truncate(8);
            LinearMode {
                real: l.re,
                imag: l.im,
                natural_frequency: mag / std::f64::consts::TAU,
                damped_frequency: l.im.abs() / std::f64::consts::TAU,
                damping_ratio: if mag > ZERO_EIGENVALUE { -l.re / mag } else { f64::NAN },
                participation: part,
            }
        })
        .collect();
    modes.sort_by(|p, q| p.natural_frequency.total_cmp(&q.natural_frequency));
    modes
}

/// The magnitudes of the right eigenvector of A for λ: one solve of (A − (λ + ε)I)·v = 1,
/// ε a small shift so the matrix is not exactly singular.
fn shape_of(a: &DMatrix<f64>, l: Complex<f64>, scale: f64) -> Vec<f64> {
    let n = a.nrows();
    let shift = l + Complex::new(1e-9 * scale, 1e-9 * scale);
    let m = DMatrix::from_fn(n, n, |i, j| Complex::new(a[(i, j)], 0.0) - if i == j { shift } else { Complex::new(0.0, 0.0) });
    let rhs = DVector::from_element(n, Complex::new(1.0, 0.0));
    match m.lu().solve(&rhs) {
        Some(v) => v.iter().map(|c| c.norm()).collect(),
        None => vec![0.0; n],
    }
}

/// Linearises a configured case about its trimmed initial state, or about the state it
/// reaches at time `at` (integrated with its solver and events), for the output channels
/// named (`time` not among them).
pub fn linearise_case(cfg: &crate::config::Config, at: Option<f64>, outputs: &[String]) -> Result<Linearisation, super::RunError> {
    crate::with_scenario!(&cfg.scenario, s => case(s, cfg, at, outputs))
}

fn case<S: super::Scenario>(
    s: &S,
    cfg: &crate::config::Config,
    at: Option<f64>,
    outputs: &[String],
) -> Result<Linearisation, super::RunError> {
    let model = super::run::assemble(cfg)?;
    let channels: Vec<Channel> =
        super::run::select_channels(&model, outputs, &cfg.path)?.into_iter().filter(|c| c.name != "time").collect();
    let mut sim = Sim::new(model);
    let (mut x0, _) = s.initial_state(&mut sim).map_err(|source| super::RunError::Trim { file: cfg.path.clone(), source })?;
    if at.is_none() {
        s.undisturb(&sim.model, &mut x0);
    }
    let (t, x) = match at {
        Some(t) if t > 0.0 => {
            let out = super::simulate(&mut sim, &x0, 0.0, t, &cfg.solver, &[], &mut crate::record::Discard, &mut super::driver::Quiet);
            (out.final_time, out.final_state)
        }
        _ => (0.0, x0),
    };
    Ok(linearise(&mut sim, t, &x, &channels))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The time response of an oscillator ẍ + 2ζωẋ + ω²x = ω²u to a unit step is the closed
    /// form 1 − e^{−ζωt}(cos ω_d t + ζω/ω_d·sin ω_d t), to 1e-9 at a 1 ms RK4 step; and its
    /// frequency response at ω is 1/(2iζ), amplitude 1/(2ζ) and phase −90°.
    #[test]
    fn oscillator_step_and_frequency_responses() {
        let (w, z) = (std::f64::consts::TAU * 2.0, 0.1);
        let lin = Linearisation {
            time: 0.0,
            states: vec!["x".into(), "v".into()],
            inputs: vec!["u".into()],
            outputs: vec!["x".into()],
            a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]),
            b: DMatrix::from_row_slice(2, 1, &[0.0, w * w]),
            c: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            d: DMatrix::zeros(1, 1),
            modes: vec![],
        };
        let rows = lin.time_response(1e-3, 1000, &mut |_, u| u[0] = 1.0);
        let wd = w * (1.0 - z * z).sqrt();
        let exact = 1.0 - (-z * w).exp() * (wd.cos() + z * w / wd * wd.sin());
        assert!((rows[999][0] - exact).abs() < 1e-9, "{} vs {exact}", rows[999][0]);
        let h = lin.frequency_response(w, &[(0, Complex::new(1.0, 0.0))]).unwrap()[0];
        assert!((h.norm() - 1.0 / (2.0 * z)).abs() < 1e-9 && (h.arg().to_degrees() + 90.0).abs() < 1e-9, "{h}");
    }

    /// A damped oscillator ẍ + 2ζω ẋ + ω² x = 0 (ω = 2π·3 rad/s, ζ = 0.05) and a decoupled
    /// first-order lag (time constant 0.1 s): the modes are 3 Hz at ζ = 0.05 with its
    /// states x and ẋ, and a real mode at 1/(2π·0.1) Hz with ζ = 1 carried by the lag.
    #[test]
    fn oscillator_and_lag_give_their_closed_forms() {
        let (w, z) = (std::f64::consts::TAU * 3.0, 0.05);
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -w * w, -2.0 * z * w, 0.0, 0.0, 0.0, -10.0]);
        let names: Vec<String> = ["x", "v", "lag"].iter().map(|s| s.to_string()).collect();
        let m = modes_of(&a, &names);
        assert_eq!(m.len(), 2, "{m:?}");
        let osc = m.iter().find(|m| m.imag > 0.0).unwrap();
        assert!((osc.natural_frequency - 3.0).abs() < 1e-9 && (osc.damping_ratio - 0.05).abs() < 1e-9, "{osc:?}");
        assert!((osc.damped_frequency - 3.0 * (1.0f64 - z * z).sqrt()).abs() < 1e-9);
        assert!(osc.participation.iter().all(|(s, _)| s != "lag") && osc.participation.len() == 2);
        let lag = m.iter().find(|m| m.imag == 0.0).unwrap();
        assert!((lag.natural_frequency - 10.0 / std::f64::consts::TAU).abs() < 1e-9 && (lag.damping_ratio - 1.0).abs() < 1e-12);
        assert_eq!(lag.participation[0].0, "lag");
    }
}
