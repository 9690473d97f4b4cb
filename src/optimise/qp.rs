//! The one file that talks to clarabel: a small dense quadratic programme
//!
//! ```text
//! minimise ½ xᵀ P x + qᵀ x   subject to   A_eq x = b_eq,   A_in x ≤ b_in
//! ```
//!
//! is written in clarabel's conic form `A x + s = b, s ∈ {0}ᵐᵉ × ℝ₊ᵐⁱ` (equality rows first,
//! as clarabel orders its cones), with `P` passed as its upper triangle in compressed
//! sparse columns. The duals come back with clarabel's sign convention, `P x + q + Aᵀ z = 0`:
//! `z ≥ 0` on the inequality rows, so `z` is each row's Lagrange multiplier.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT, ZeroConeT};

/// A dense QP; rows are (coefficients, right-hand side).
#[derive(Debug, Clone, Default)]
pub struct Qp {
    pub n: usize,
    /// Row-major n × n, symmetric positive semi-definite.
    pub p: Vec<f64>,
    pub q: Vec<f64>,
    pub eq: Vec<(Vec<f64>, f64)>,
    pub ineq: Vec<(Vec<f64>, f64)>,
}

#[derive(Debug, Clone)]
pub struct QpSolution {
    pub x: Vec<f64>,
    pub eq_duals: Vec<f64>,
    pub ineq_duals: Vec<f64>,
    pub objective: f64,
}

fn csc(rows: usize, cols: usize, at: impl Fn(usize, usize) -> f64) -> CscMatrix<f64> {
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for j in 0..cols {
        for i in 0..rows {
            let v = at(i, j);
            if v != 0.0 {
                rowval.push(i);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

/// A QP clarabel could not solve.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum QpError {
    #[error("clarabel rejected the QP: {0}")]
    Rejected(String),
    #[error("the QP subproblem was not solved (clarabel status {0})")]
    NotSolved(String),
}

/// Solves the QP; an error names clarabel's status when it found no solution.
pub fn solve(qp: &Qp) -> Result<QpSolution, QpError> {
    let n = qp.n;
    let p = csc(n, n, |i, j| if i <= j { 0.5 * (qp.p[i * n + j] + qp.p[j * n + i]) } else { 0.0 });
    let rows: Vec<&(Vec<f64>, f64)> = qp.eq.iter().chain(qp.ineq.iter()).collect();
    let a = csc(rows.len(), n, |i, j| rows[i].0[j]);
    let b: Vec<f64> = rows.iter().map(|r| r.1).collect();
    let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
    if !qp.eq.is_empty() {
        cones.push(ZeroConeT(qp.eq.len()));
    }
    if !qp.ineq.is_empty() {
        cones.push(NonnegativeConeT(qp.ineq.len()));
    }
    let settings = DefaultSettings {
        verbose: false,
        max_iter: 200,
        tol_gap_abs: 1e-11,
        tol_gap_rel: 1e-11,
        tol_feas: 1e-11,
        tol_ktratio: 1e-9,
        ..Default::default()
    };
    let mut solver = DefaultSolver::new(&p, &qp.q, &a, &b, &cones, settings).map_err(|e| QpError::Rejected(e.to_string()))?;
    solver.solve();
    let s = &solver.solution;
    match s.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(QpSolution {
            x: s.x.clone(),
            eq_duals: s.z[..qp.eq.len()].to_vec(),
            ineq_duals: s.z[qp.eq.len()..].to_vec(),
            objective: s.obj_val,
        }),
        other => Err(QpError::NotSolved(format!("{other:?}"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// clarabel's own QP example (examples/rust/example_qp.rs): P = diag(6, 4), q = (−1, −4),
    /// x₁ = 2 x₂ and the unit box; the optimum is on x₁ − 2x₂ = 0 at x = (0.4286, 0.2143)
    /// (stationarity along the line: 6·2t − 1·2 + 4t − 4 = 0 → t = 3/14).
    #[test]
    fn solves_clarabel_example() {
        let qp = Qp {
            n: 2,
            p: vec![6.0, 0.0, 0.0, 4.0],
            q: vec![-1.0, -4.0],
            eq: vec![(vec![1.0, -2.0], 0.0)],
            ineq: vec![(vec![1.0, 0.0], 1.0), (vec![0.0, 1.0], 1.0), (vec![-1.0, 0.0], 1.0), (vec![0.0, -1.0], 1.0)],
        };
        let s = solve(&qp).unwrap();
        assert!((s.x[0] - 6.0 / 14.0).abs() < 1e-8 && (s.x[1] - 3.0 / 14.0).abs() < 1e-8, "{:?}", s.x);
        // Stationarity P x + q + Aᵀ z = 0 with the returned duals.
        let r0 = 6.0 * s.x[0] - 1.0 + s.eq_duals[0];
        assert!(r0.abs() < 1e-7, "{r0}");
    }
}
