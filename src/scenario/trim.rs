//! General trim: solve for chosen states so that chosen combinations of derivatives vanish.
//!
//! The problem is given as free state indices and targets, each target a linear
//! combination Σ cᵢ·ẋ_{jᵢ} of derivative entries (so "the axle accelerates with the
//! airframe" is ẋ_axle − ẋ_airframe = 0). Newton's method with a forward-difference
//! Jacobian and a backtracking line search on the residual norm; the Jacobian columns are
//! perturbed by a step relative to each free state's magnitude.

use nalgebra::{DMatrix, DVector};

use crate::integrate::OdeSystem;

/// A target: Σ coefficient · dxdt[index].
#[derive(Debug, Clone)]
pub struct Target {
    pub name: String,
    pub terms: Vec<(usize, f64)>,
}

/// A trim problem.
#[derive(Debug, Clone)]
pub struct TrimProblem {
    /// Indices of the states the trim may change, with their names.
    pub free: Vec<(usize, String)>,
    pub targets: Vec<Target>,
    /// Typical magnitude of each free variable, which scales its Jacobian perturbation
    /// (1e-7 of the larger of it and the variable); missing entries are 1e-3.
    pub typical: Vec<f64>,
    /// Convergence: ‖targets‖∞ below this.
    pub tolerance: f64,
    pub max_iterations: usize,
}

/// What the trim found.
#[derive(Debug, Clone, serde::Serialize)]
pub struct TrimReport {
    pub converged: bool,
    pub iterations: usize,
    /// Largest absolute target value at the end.
    pub residual: f64,
    /// Final value of each free state, by name.
    pub free_states: Vec<(String, f64)>,
}

/// Why a trim failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrimError {
    #[error("trim problem has {free} free states but {targets} targets: they must match")]
    NotSquare { free: usize, targets: usize },
    #[error("trim Jacobian is singular at iteration {iteration}: the targets do not depend on the free states")]
    Singular { iteration: usize },
    #[error(
        "trim did not converge in {iterations} iterations: residual {residual:e} (tolerance {tolerance:e}), largest in target `{worst}`"
    )]
    NotConverged { iterations: usize, residual: f64, tolerance: f64, worst: String },
    /// An approach trimmed past the top of the lift curve: flying, but stalled.
    #[error("the approach trim at {speed:.1} m/s finds an angle of attack of {alpha_deg:.1}°, past the top of the lift curve (C_L {cl_max} at {peak_deg:.1}°): the aircraft is stalled. The aero data's 1-g stall speed out of ground effect is about {stall_speed:.1} m/s; raise scenario.forward_speed (or lower scenario.pitch)")]
    Stalled { speed: f64, alpha_deg: f64, peak_deg: f64, cl_max: f64, stall_speed: f64 },
    /// An approach speed given over the stall speed of an aircraft whose data give none.
    #[error("scenario.speed_over_stall needs the aircraft's 1-g stall speed, from a lift table (aero.cl_table) with a peak; this aircraft has none: give scenario.forward_speed instead")]
    NoStallSpeed,
    /// An approach trim that failed near or below the stall speed.
    #[error("{cause}. At {speed:.1} m/s the approach is near or below the aero data's 1-g stall speed out of ground effect, about {stall_speed:.1} m/s (C_L,max {cl_max} at α = {peak_deg:.1}°, the elevator's trim and the thrust aside): raise scenario.forward_speed")]
    NearStall { speed: f64, stall_speed: f64, cl_max: f64, peak_deg: f64, cause: Box<TrimError> },
    /// A ground start with a leg whose tyres do not reach the runway.
    #[error("{cause}. The ground start needs every leg on the runway, but gear.{leg}'s tyres hang {clearance:.3} m clear of it, on its extension stop, when the lowest tyre touches at a pitch of {pitch_deg:.2}° (the roll held as given): check gear.{leg}.attachment, its structure's length and its oleo against the other legs")]
    LegOffGround { leg: String, clearance: f64, pitch_deg: f64, cause: Box<TrimError> },
}

fn residuals<S: OdeSystem + ?Sized>(sys: &mut S, t: f64, x: &[f64], p: &TrimProblem, dxdt: &mut [f64], out: &mut DVector<f64>) {
    sys.rhs(t, x, dxdt);
    for (k, tg) in p.targets.iter().enumerate() {
        out[k] = tg.terms.iter().map(|&(j, c)| c * dxdt[j]).sum();
    }
}

/// The bogie pitches a trim frees, as (state offset of β, its name, its target's name —
/// zero pitch acceleration of the beam, the state after β): on the ground every bogie's,
/// where its axles' loads balance about its pivot; in the air only those a pitch trimmer
/// holds against its stop (a damper's beam has no spring and hangs where it is put).
pub fn bogie_unknowns(model: &crate::system::Model, on_ground: bool) -> Vec<(usize, String, String)> {
    model
        .legs
        .iter()
        .filter_map(|leg| {
            let b = leg.bogie.as_ref().filter(|b| on_ground || b.params.pitch_trimmer.is_some())?;
            Some((b.offset, format!("gear.{}.bogie.pitch", leg.name), format!("gear.{} bogie β̈", leg.name)))
        })
        .collect()
}

/// The spin and the longitudinal slip of every wheel a trim frees to roll at `speed`, as
/// [spin, slip], each (state offset, its name, its target's name, the value to start from):
/// no spin acceleration and a steady slip — the slip whose drag balances the rolling
/// resistance, the spin of the loaded tyre's rolling radius less that slip — from V/R₀ and
/// no slip. None at rest: a standing wheel does not roll, and its slip has no dynamics.
pub fn wheel_unknowns(model: &crate::system::Model, speed: f64) -> Vec<[(usize, String, String, f64); 2]> {
    if speed <= 0.0 {
        return Vec::new();
    }
    let mut v = Vec::new();
    for leg in &model.legs {
        for (i, w) in leg.wheels.iter().enumerate() {
            let name = format!("gear.{}.wheel[{i}]", leg.name);
            v.push([
                (w.omega, format!("{name}.omega"), format!("{name} ω̇"), speed / w.tyre.radius),
                (w.slip, format!("{name}.slip"), format!("{name} κ̇"), 0.0),
            ]);
        }
    }
    v
}

/// Solves the trim problem in place on `x` at time t.
pub fn trim<S: OdeSystem + ?Sized>(sys: &mut S, t: f64, x: &mut [f64], p: &TrimProblem) -> Result<TrimReport, TrimError> {
    sys.set_trimming(true);
    let r = solve(sys, t, x, p);
    sys.set_trimming(false);
    r
}

fn solve<S: OdeSystem + ?Sized>(sys: &mut S, t: f64, x: &mut [f64], p: &TrimProblem) -> Result<TrimReport, TrimError> {
    let n = p.free.len();
    if n != p.targets.len() {
        return Err(TrimError::NotSquare { free: n, targets: p.targets.len() });
    }
    let mut dxdt = vec![0.0; x.len()];
    let mut r = DVector::zeros(n);
    let mut r_try = DVector::zeros(n);
    residuals(sys, t, x, p, &mut dxdt, &mut r);
    let mut iterations = 0;
    while r.amax() > p.tolerance {
        if iterations >= p.max_iterations {
            return Err(TrimError::NotConverged {
                iterations,
                residual: r.amax(),
                tolerance: p.tolerance,
                worst: p.targets[r.iamax()].name.clone(),
            });
        }
        iterations += 1;
        let mut jac = DMatrix::zeros(n, n);
        for (c, &(i, _)) in p.free.iter().enumerate() {
            let h = 1e-7 * x[i].abs().max(p.typical.get(c).copied().unwrap_or(1e-3));
            let keep = x[i];
            x[i] = keep + h;
            residuals(sys, t, x, p, &mut dxdt, &mut r_try);
            x[i] = keep;
            jac.set_column(c, &((&r_try - &r) / h));
        }
        let step = jac.lu().solve(&(-&r)).ok_or(TrimError::Singular { iteration: iterations })?;
        let norm0 = r.norm();
        let mut alpha = 1.0;
        let base: Vec<f64> = p.free.iter().map(|&(i, _)| x[i]).collect();
        loop {
            for (c, &(i, _)) in p.free.iter().enumerate() {
                x[i] = base[c] + alpha * step[c];
            }
            residuals(sys, t, x, p, &mut dxdt, &mut r_try);
            if r_try.norm() < norm0 || alpha < 1e-6 {
                break;
            }
            alpha *= 0.5;
        }
        r.copy_from(&r_try);
    }
    Ok(TrimReport {
        converged: true,
        iterations,
        residual: r.amax(),
        free_states: p.free.iter().map(|(i, name)| (name.clone(), x[*i])).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mass on a cubic spring under gravity: ẍ = g − (k x + k₃ x³)/m. The trim finds the
    /// static deflection, checked against the root of the cubic.
    struct Cubic;
    impl OdeSystem for Cubic {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, x: &[f64], d: &mut [f64]) {
            d[0] = x[1];
            d[1] = 9.81 - (1000.0 * x[0] + 5e4 * x[0].powi(3)) / 10.0;
        }
    }

    #[test]
    fn finds_static_equilibrium() {
        let mut x = [0.0, 0.0];
        let p = TrimProblem {
            free: vec![(0, "x".into())],
            targets: vec![Target { name: "xddot".into(), terms: vec![(1, 1.0)] }],
            typical: vec![],
            tolerance: 1e-10,
            max_iterations: 50,
        };
        let rep = trim(&mut Cubic, 0.0, &mut x, &p).unwrap();
        assert!(rep.converged);
        let f = 1000.0 * x[0] + 5e4 * x[0].powi(3);
        assert!((f - 98.1).abs() < 1e-8, "{f}");
    }

    #[test]
    fn reports_a_mismatched_problem() {
        let mut x = [0.0, 0.0];
        let p = TrimProblem {
            free: vec![],
            typical: vec![],
            targets: vec![Target { name: "a".into(), terms: vec![(1, 1.0)] }],
            tolerance: 1e-9,
            max_iterations: 5,
        };
        assert_eq!(trim(&mut Cubic, 0.0, &mut x, &p).unwrap_err(), TrimError::NotSquare { free: 0, targets: 1 });
    }
}
