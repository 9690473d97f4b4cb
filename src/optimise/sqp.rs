//! Trust-region SQP for minimax problems with constraints: the Sℓ₁QP method of Fletcher
//! (Practical Methods of Optimization, 2nd ed., 1987, §14.5) with a damped BFGS Hessian.
//!
//! The problem, in variables x with bounds and linear inequalities kept exactly:
//!
//! ```text
//! minimise  max_k f_k(x)   subject to  c_j(x) ≤ 0 (j ∈ I),  c_j(x) = 0 (j ∈ E),
//!           l ≤ x ≤ u,  G x ≤ h
//! ```
//!
//! A weighted sum is the case of one objective component. Each iteration works in scaled
//! variables u = x / scale and solves the quadratic subproblem in epigraph form,
//!
//! ```text
//! minimise  τ + ρ Σ (slacks) + ½ dᵀ B d
//! subject to  f_k + ∇f_k·d ≤ τ,   c_j + ∇c_j·d ≤ s_j (I),   c_j + ∇c_j·d = p_j − q_j (E),
//!             s, p, q ≥ 0,   G(x + d) ≤ h,   max(l − x, −Δ) ≤ d ≤ min(u − x, Δ)
//! ```
//!
//! whose elastic slacks keep it feasible from any start (an infeasible start is relaxed,
//! not refused; ρ grows tenfold while slacks stay positive). Its optimum is the model of
//! the exact-penalty merit φ(x) = max_k f_k + ρ(Σ_I max(c_j, 0) + Σ_E |c_j|); the step is
//! accepted on the ratio of actual to predicted reduction of φ, with a second-order
//! correction before a rejection (against the Maratos effect). B is updated by BFGS on the
//! Lagrangian gradient with Powell's damping (θ-blend when sᵀy < 0.2 sᵀBs), so it stays
//! positive definite. Gradients are finite differences (forward or central, relative
//! step), every perturbation of an iteration evaluated in one batch, which the problem may
//! evaluate in parallel; the order of results never depends on the thread count.

use super::qp::{self, Qp};

/// A subproblem's solution: the step d, the model merit, the multipliers per objective
/// component and per constraint (in the problem's order).
type Subproblem = (Vec<f64>, f64, Vec<f64>, Vec<f64>);

/// A constraint's sense.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// c(x) ≤ 0
    Le,
    /// c(x) = 0
    Eq,
}

/// The value of the problem's functions at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Objective components (the objective is their maximum).
    pub f: Vec<f64>,
    /// Constraint values, in the order of [`Problem::senses`].
    pub c: Vec<f64>,
}

/// A point the problem could not evaluate (a diverged simulation, an invalid design),
/// with the problem's reason.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{reason}")]
pub struct EvaluationError {
    pub reason: String,
}

impl From<String> for EvaluationError {
    fn from(reason: String) -> Self {
        Self { reason }
    }
}

/// Why the minimisation stopped without an outcome.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SqpError {
    #[error("bounds and scales must have one entry per variable")]
    Dimensions,
    #[error("the problem returned a different number of constraints than it declared")]
    ConstraintCount,
    #[error("the initial point cannot be evaluated: {0}")]
    InitialPoint(EvaluationError),
    #[error("the initial point gives a non-finite objective or constraint: {0}")]
    NonFinite(String),
    #[error("variable {0} has no room between its bounds for a finite-difference step")]
    NoRoom(usize),
    #[error("the finite-difference perturbation of variable {variable} failed: {source}")]
    Perturbation { variable: usize, source: EvaluationError },
    #[error(transparent)]
    Qp(#[from] super::qp::QpError),
}

/// A problem the driver can minimise.
pub trait Problem: Sync {
    fn senses(&self) -> Vec<Sense>;
    /// Evaluates many points at once (in parallel if it likes), results in order. A point
    /// that cannot be evaluated (a diverged simulation) is an error with its reason.
    fn evaluate(&self, xs: &[Vec<f64>]) -> Vec<Result<Point, EvaluationError>>;
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gradient {
    Forward,
    Central,
}

/// Everything about a run but the functions.
#[derive(Debug, Clone)]
pub struct Options {
    pub x0: Vec<f64>,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// Typical magnitude of each variable; the trust region is measured in x / scale.
    pub scale: Vec<f64>,
    /// Linear inequalities on x: (g, h) for g·x ≤ h.
    pub linear: Vec<(Vec<f64>, f64)>,
    pub gradient: Gradient,
    /// Finite-difference step relative to max(|x|, scale).
    pub fd_step: f64,
    /// Initial trust radius (∞-norm, scaled units).
    pub radius: f64,
    pub max_iterations: usize,
    /// Converged when the step is below `xtol` (scaled, relative to 1 + ‖u‖∞) …
    pub xtol: f64,
    /// … or the predicted merit decrease is below `ftol` (relative to 1 + |φ|) …
    pub ftol: f64,
    /// … with every constraint violated by at most `ctol`.
    pub ctol: f64,
    /// Initial penalty on constraint violation.
    pub penalty: f64,
}

impl Options {
    pub fn new(x0: Vec<f64>, lower: Vec<f64>, upper: Vec<f64>) -> Self {
        let n = x0.len();
        Options {
            x0,
            lower,
            upper,
            scale: vec![1.0; n],
            linear: Vec::new(),
            gradient: Gradient::Central,
            fd_step: 1e-6,
            radius: 1.0,
            max_iterations: 100,
            xtol: 1e-10,
            ftol: 1e-14,
            ctol: 1e-9,
            penalty: 10.0,
        }
    }
}

/// One iteration's record.
#[derive(Debug, Clone, PartialEq)]
pub struct Iteration {
    pub iteration: usize,
    /// The iterate after this iteration (the trial point if accepted).
    pub x: Vec<f64>,
    pub point: Point,
    pub objective: f64,
    pub merit: f64,
    pub max_violation: f64,
    /// Trust radius used for this iteration's step.
    pub radius: f64,
    /// ∞-norm of the step, scaled.
    pub step: f64,
    /// Actual over predicted merit reduction (NaN at iteration 0).
    pub ratio: f64,
    pub accepted: bool,
    pub penalty: f64,
    /// Points evaluated so far (every finite-difference perturbation counts).
    pub evaluations: usize,
}

impl Iteration {
    /// Its status as the progress lines and the history table name it.
    pub fn status(&self) -> &'static str {
        if self.iteration == 0 {
            "start"
        } else if self.accepted {
            "accepted"
        } else {
            "rejected"
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Termination {
    /// First-order optimality: the predicted decrease of the merit vanished.
    Optimal,
    /// The step fell below tolerance.
    SmallStep,
    /// The trust region shrank below tolerance without progress.
    RadiusCollapsed,
    IterationLimit,
}

impl Termination {
    pub fn describe(&self) -> &'static str {
        match self {
            Termination::Optimal => "first-order optimality (predicted decrease below tolerance)",
            Termination::SmallStep => "step below tolerance",
            Termination::RadiusCollapsed => "trust region shrank below the step tolerance (no better design within xtol)",
            Termination::IterationLimit => "iteration limit reached",
        }
    }
}

#[derive(Debug, Clone)]
pub struct Outcome {
    pub x: Vec<f64>,
    pub point: Point,
    pub history: Vec<Iteration>,
    pub termination: Termination,
    pub evaluations: usize,
    /// Whether the final point satisfies every constraint to `ctol`.
    pub feasible: bool,
}

fn objective(p: &Point) -> f64 {
    p.f.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

fn violation(p: &Point, senses: &[Sense]) -> f64 {
    p.c.iter().zip(senses).map(|(&c, s)| if *s == Sense::Eq { c.abs() } else { c.max(0.0) }).fold(0.0, f64::max)
}

fn merit(p: &Point, senses: &[Sense], rho: f64) -> f64 {
    objective(p) + rho * p.c.iter().zip(senses).map(|(&c, s)| if *s == Sense::Eq { c.abs() } else { c.max(0.0) }).sum::<f64>()
}

/// Jacobians in scaled variables: rows per objective component and per constraint.
struct Jacobian {
    f: Vec<Vec<f64>>,
    c: Vec<Vec<f64>>,
}

struct Driver<'a, P: Problem> {
    problem: &'a P,
    o: &'a Options,
    senses: Vec<Sense>,
    evaluations: usize,
}

impl<P: Problem> Driver<'_, P> {
    fn eval(&mut self, xs: &[Vec<f64>]) -> Vec<Result<Point, EvaluationError>> {
        self.evaluations += xs.len();
        self.problem.evaluate(xs)
    }

    /// Finite-difference Jacobian at x (in x), returned per scaled variable.
    fn jacobian(&mut self, x: &[f64], at: &Point) -> Result<Jacobian, SqpError> {
        let n = x.len();
        let central = self.o.gradient == Gradient::Central;
        let mut pts = Vec::new();
        let mut steps = Vec::new();
        for i in 0..n {
            let h = self.o.fd_step * x[i].abs().max(self.o.scale[i]);
            // Stay inside the bounds: step away from a bound that is too near.
            let room_up = self.o.upper[i] - x[i];
            let room_down = x[i] - self.o.lower[i];
            let (up, down) = if central && room_up >= h && room_down >= h {
                (h, h)
            } else if room_up >= h || room_up >= room_down {
                (h.min(room_up.max(0.0)), 0.0)
            } else {
                (0.0, h.min(room_down.max(0.0)))
            };
            steps.push((up, down));
            if up > 0.0 {
                let mut p = x.to_vec();
                p[i] += up;
                pts.push(p);
            }
            if down > 0.0 {
                let mut p = x.to_vec();
                p[i] -= down;
                pts.push(p);
            }
        }
        let vals = self.eval(&pts);
        let mut vals = vals.into_iter();
        let (nf, nc) = (at.f.len(), at.c.len());
        let mut jac = Jacobian { f: vec![vec![0.0; n]; nf], c: vec![vec![0.0; n]; nc] };
        for (i, &(up, down)) in steps.iter().enumerate() {
            if up == 0.0 && down == 0.0 {
                return Err(SqpError::NoRoom(i));
            }
            let hi = if up > 0.0 { Some(vals.next().unwrap()) } else { None };
            let lo = if down > 0.0 { Some(vals.next().unwrap()) } else { None };
            let (a, b, span) = match (hi, lo) {
                (Some(Ok(h)), Some(Ok(l))) => (h, l, up + down),
                (Some(Ok(h)), Some(Err(_))) | (Some(Ok(h)), None) => (h, at.clone(), up),
                (Some(Err(_)), Some(Ok(l))) | (None, Some(Ok(l))) => (at.clone(), l, down),
                (Some(Err(e)), _) | (_, Some(Err(e))) => return Err(SqpError::Perturbation { variable: i, source: e }),
                (None, None) => unreachable!(),
            };
            let s = self.o.scale[i] / span;
            for k in 0..nf {
                jac.f[k][i] = (a.f[k] - b.f[k]) * s;
            }
            for j in 0..nc {
                jac.c[j][i] = (a.c[j] - b.c[j]) * s;
            }
        }
        Ok(jac)
    }

    /// Builds and solves the subproblem. `consts` are the objective and constraint values
    /// used as the constant terms (the point's own, or the trial's for a second-order
    /// correction, minus the linear term of the first step). Returns (d, model merit, duals).
    fn subproblem(&self, x: &[f64], fc: &Point, jac: &Jacobian, b: &[f64], radius: f64, rho: f64) -> Result<Subproblem, SqpError> {
        let n = x.len();
        let nf = fc.f.len();
        let le: Vec<usize> = (0..fc.c.len()).filter(|&j| self.senses[j] == Sense::Le).collect();
        let eq: Vec<usize> = (0..fc.c.len()).filter(|&j| self.senses[j] == Sense::Eq).collect();
        // Variables: d (n), τ, s (|le|), p (|eq|), q (|eq|).
        let nv = n + 1 + le.len() + 2 * eq.len();
        let (it, is, ip, iq) = (n, n + 1, n + 1 + le.len(), n + 1 + le.len() + eq.len());
        let mut qp = Qp { n: nv, p: vec![0.0; nv * nv], q: vec![0.0; nv], eq: Vec::new(), ineq: Vec::new() };
        for i in 0..n {
            for j in 0..n {
                qp.p[i * nv + j] = b[i * n + j];
            }
        }
        qp.q[it] = 1.0;
        for k in is..nv {
            qp.q[k] = rho;
        }
        let row = |coef: &[f64]| {
            let mut r = vec![0.0; nv];
            r[..n].copy_from_slice(coef);
            r
        };
        for (k, &j) in eq.iter().enumerate() {
            let mut r = row(&jac.c[j]);
            r[ip + k] = -1.0;
            r[iq + k] = 1.0;
            qp.eq.push((r, -fc.c[j]));
        }
        // τ is measured from the largest component, so the QP's values stay near zero as
        // the iterates converge and its tolerances act on what matters.
        let fmax = objective(fc);
        for k in 0..nf {
            let mut r = row(&jac.f[k]);
            r[it] = -1.0;
            qp.ineq.push((r, fmax - fc.f[k]));
        }
        for (k, &j) in le.iter().enumerate() {
            let mut r = row(&jac.c[j]);
            r[is + k] = -1.0;
            qp.ineq.push((r, -fc.c[j]));
        }
        for k in is..nv {
            let mut r = vec![0.0; nv];
            r[k] = -1.0;
            qp.ineq.push((r, 0.0));
        }
        for (g, h) in &self.o.linear {
            let coef: Vec<f64> = g.iter().zip(&self.o.scale).map(|(a, s)| a * s).collect();
            let gx: f64 = g.iter().zip(x).map(|(a, b)| a * b).sum();
            qp.ineq.push((row(&coef), h - gx));
        }
        for i in 0..n {
            let s = self.o.scale[i];
            let hi = radius.min((self.o.upper[i] - x[i]) / s).max(0.0);
            let lo = radius.min((x[i] - self.o.lower[i]) / s).max(0.0);
            let mut r = vec![0.0; nv];
            r[i] = 1.0;
            qp.ineq.push((r.clone(), hi));
            r[i] = -1.0;
            qp.ineq.push((r, lo));
        }
        let sol = qp::solve(&qp)?;
        let d = sol.x[..n].to_vec();
        let mut bd = 0.0;
        for i in 0..n {
            for j in 0..n {
                bd += d[i] * b[i * n + j] * d[j];
            }
        }
        // The model merit of this d, evaluated from d itself (not from the QP's τ and
        // slacks), so the predicted reduction carries no solver tolerance.
        let lin = |row: &[f64], c: f64| c + row.iter().zip(&d).map(|(a, b)| a * b).sum::<f64>();
        let mf = (0..nf).map(|k| lin(&jac.f[k], fc.f[k])).fold(f64::NEG_INFINITY, f64::max);
        let mc: f64 = (0..fc.c.len())
            .map(|j| {
                let v = lin(&jac.c[j], fc.c[j]);
                if self.senses[j] == Sense::Eq {
                    v.abs()
                } else {
                    v.max(0.0)
                }
            })
            .sum();
        let model = mf + rho * mc + 0.5 * bd;
        // Multipliers per objective component and per constraint (in the problem's order).
        let lam = sol.ineq_duals[..nf].to_vec();
        let mut mu = vec![0.0; fc.c.len()];
        for (k, &j) in eq.iter().enumerate() {
            mu[j] = sol.eq_duals[k];
        }
        for (k, &j) in le.iter().enumerate() {
            mu[j] = sol.ineq_duals[nf + k];
        }
        Ok((d, model, lam, mu))
    }
}

fn lagrangian_gradient(jac: &Jacobian, lam: &[f64], mu: &[f64]) -> Vec<f64> {
    let n = jac.f.first().or(jac.c.first()).map_or(0, |r| r.len());
    let mut g = vec![0.0; n];
    for (row, &l) in jac.f.iter().zip(lam) {
        for i in 0..n {
            g[i] += l * row[i];
        }
    }
    for (row, &m) in jac.c.iter().zip(mu) {
        for i in 0..n {
            g[i] += m * row[i];
        }
    }
    g
}

/// Damped BFGS update of the row-major n × n matrix `b` (Powell 1978).
fn bfgs(b: &mut [f64], s: &[f64], y: &[f64]) {
    let n = s.len();
    let bs: Vec<f64> = (0..n).map(|i| (0..n).map(|j| b[i * n + j] * s[j]).sum()).collect();
    let sbs: f64 = s.iter().zip(&bs).map(|(a, b)| a * b).sum();
    let sy: f64 = s.iter().zip(y).map(|(a, b)| a * b).sum();
    if sbs <= 1e-300 {
        return;
    }
    let theta = if sy >= 0.2 * sbs { 1.0 } else { 0.8 * sbs / (sbs - sy) };
    let r: Vec<f64> = (0..n).map(|i| theta * y[i] + (1.0 - theta) * bs[i]).collect();
    let sr: f64 = s.iter().zip(&r).map(|(a, b)| a * b).sum();
    if sr <= 1e-300 {
        return;
    }
    for i in 0..n {
        for j in 0..n {
            b[i * n + j] += r[i] * r[j] / sr - bs[i] * bs[j] / sbs;
        }
    }
}

/// Minimises the problem from `o.x0`; `progress` sees every iteration as it ends.
pub fn minimise<P: Problem>(problem: &P, o: &Options, progress: &mut dyn FnMut(&Iteration)) -> Result<Outcome, SqpError> {
    let n = o.x0.len();
    if o.lower.len() != n || o.upper.len() != n || o.scale.len() != n {
        return Err(SqpError::Dimensions);
    }
    let mut d = Driver { problem, o, senses: problem.senses(), evaluations: 0 };
    let mut x: Vec<f64> = (0..n).map(|i| o.x0[i].clamp(o.lower[i], o.upper[i])).collect();
    let mut at = d.eval(std::slice::from_ref(&x)).pop().unwrap().map_err(SqpError::InitialPoint)?;
    if !merit(&at, &d.senses, 1.0).is_finite() {
        return Err(SqpError::NonFinite(format!("{at:?}")));
    }
    if at.c.len() != d.senses.len() {
        return Err(SqpError::ConstraintCount);
    }
    let mut jac = d.jacobian(&x, &at)?;
    let mut bmat = vec![0.0; n * n];
    for i in 0..n {
        bmat[i * n + i] = 1.0;
    }
    let mut rho = o.penalty;
    let mut radius = o.radius;
    let mut history = vec![Iteration {
        iteration: 0,
        x: x.clone(),
        point: at.clone(),
        objective: objective(&at),
        merit: merit(&at, &d.senses, rho),
        max_violation: violation(&at, &d.senses),
        radius,
        step: 0.0,
        ratio: f64::NAN,
        accepted: true,
        penalty: rho,
        evaluations: d.evaluations,
    }];
    progress(&history[0]);
    let unorm = |x: &[f64]| x.iter().zip(&o.scale).map(|(a, s)| (a / s).abs()).fold(0.0, f64::max);
    let mut termination = Termination::IterationLimit;
    for iter in 1..=o.max_iterations {
        // Subproblem, raising the penalty while the linearised constraints stay relaxed.
        let (step, model, lam, mu) = loop {
            let (step, model, lam, mu) = d.subproblem(&x, &at, &jac, &bmat, radius, rho)?;
            let lin_viol = (0..at.c.len())
                .map(|j| {
                    let v = at.c[j] + jac.c[j].iter().zip(&step).map(|(a, b)| a * b).sum::<f64>();
                    if d.senses[j] == Sense::Eq {
                        v.abs()
                    } else {
                        v.max(0.0)
                    }
                })
                .fold(0.0, f64::max);
            let cur = violation(&at, &d.senses);
            // Raise ρ when the step does not reduce the linearised infeasibility enough.
            if lin_viol > o.ctol && lin_viol > 0.1 * cur.max(o.ctol) && rho < 1e8 {
                rho *= 10.0;
                continue;
            }
            break (step, model, lam, mu);
        };
        let phi = merit(&at, &d.senses, rho);
        let pred = phi - model;
        let snorm = step.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let viol = violation(&at, &d.senses);
        if pred <= o.ftol * (1.0 + phi.abs()) && viol <= o.ctol {
            termination = Termination::Optimal;
            break;
        }
        if snorm <= o.xtol * (1.0 + unorm(&x)) && viol <= o.ctol {
            termination = Termination::SmallStep;
            break;
        }
        let trial_x = |s: &[f64]| -> Vec<f64> { (0..n).map(|i| (x[i] + s[i] * o.scale[i]).clamp(o.lower[i], o.upper[i])).collect() };
        let xt = trial_x(&step);
        let trial = d.eval(std::slice::from_ref(&xt)).pop().unwrap();
        let senses = d.senses.clone();
        let ratio_of = |p: &Result<Point, EvaluationError>| match p {
            Ok(p) if merit(p, &senses, rho).is_finite() => (phi - merit(p, &senses, rho)) / pred.max(1e-300),
            Ok(_) => f64::NEG_INFINITY,
            Err(_) => f64::NEG_INFINITY,
        };
        let mut ratio = ratio_of(&trial);
        let mut accepted = (xt, trial);
        if ratio < 1e-4 {
            // Second-order correction: constants from the trial point, minus the first
            // step's linear term, so the corrected step re-linearises the curvature.
            if let Ok(tp) = &accepted.1 {
                let lin = |row: &[f64]| row.iter().zip(&step).map(|(a, b)| a * b).sum::<f64>();
                let fc = Point {
                    f: (0..at.f.len()).map(|k| tp.f[k] - lin(&jac.f[k])).collect(),
                    c: (0..at.c.len()).map(|j| tp.c[j] - lin(&jac.c[j])).collect(),
                };
                if let Ok((s2, _, _, _)) = d.subproblem(&x, &fc, &jac, &bmat, radius, rho) {
                    let x2 = trial_x(&s2);
                    let p2 = d.eval(std::slice::from_ref(&x2)).pop().unwrap();
                    let r2 = ratio_of(&p2);
                    if r2 >= 1e-4 {
                        ratio = r2;
                        accepted = (x2, p2);
                    }
                }
            }
        }
        let used_radius = radius;
        let ok = ratio >= 1e-4;
        if ratio < 0.25 {
            radius = 0.25 * snorm.max(1e-3 * radius).min(radius);
        } else if ratio > 0.75 && snorm >= 0.8 * radius {
            radius = (2.0 * radius).min(1e6);
        }
        if ok {
            let (xn, pn) = accepted;
            let pn = pn.expect("accepted points evaluated");
            let jn = d.jacobian(&xn, &pn)?;
            let g0 = lagrangian_gradient(&jac, &lam, &mu);
            let g1 = lagrangian_gradient(&jn, &lam, &mu);
            let y: Vec<f64> = g1.iter().zip(&g0).map(|(a, b)| a - b).collect();
            let s: Vec<f64> = (0..n).map(|i| (xn[i] - x[i]) / o.scale[i]).collect();
            bfgs(&mut bmat, &s, &y);
            x = xn;
            at = pn;
            jac = jn;
        }
        let it = Iteration {
            iteration: iter,
            x: x.clone(),
            point: at.clone(),
            objective: objective(&at),
            merit: merit(&at, &d.senses, rho),
            max_violation: violation(&at, &d.senses),
            radius: used_radius,
            step: snorm,
            ratio,
            accepted: ok,
            penalty: rho,
            evaluations: d.evaluations,
        };
        progress(&it);
        history.push(it);
        if radius <= o.xtol * (1.0 + unorm(&x)) {
            termination = Termination::RadiusCollapsed;
            break;
        }
    }
    let feasible = violation(&at, &d.senses) <= o.ctol;
    Ok(Outcome { x, point: at, history, termination, evaluations: d.evaluations, feasible })
}
