//! The Rosenbrock–W method ROS34PW2 with step-size control, dense output and event
//! location, for stiff runs.
//!
//! ROS34PW2 (Rang & Angermann, *New Rosenbrock W-methods of order 3 for partial
//! differential algebraic equations of index 1*, BIT 45 (2005) 761–787, table 4.2) has four
//! stages, order 3 with an embedded order-2 solution, is L-stable and stiffly accurate,
//! and is a W-method: it keeps its order with any matrix in place of the Jacobian. So the
//! Jacobian is computed by forward differences only now and then and reused over many
//! steps, the iteration matrix is refactorised only when the step has shrunk by more than
//! 5 % or grown by more than 30 % (a step up to 30 % longer is held at the factorised one),
//! and the explicit time dependence ∂f/∂t is left out (the method applied to the
//! autonomous form with that column of its matrix zero). Each accepted step then costs four
//! derivative evaluations — three stages and the end point, which is the next step's first
//! stage — and four solves with the factorised matrix.
//!
//! The stages are taken in Hairer & Wanner's transformed variables (*Solving ODEs II*,
//! IV.7, eq. 7.15): with W = I/(hγ) − J,
//!
//! W uᵢ = f(t + αᵢh, x + Σⱼ aᵢⱼ uⱼ) + Σⱼ (cᵢⱼ/h) uⱼ,  x₁ = x + Σ mᵢ uᵢ,
//!
//! where a = αΓ⁻¹, c = diag(1/γ) − Γ⁻¹ and m = bΓ⁻¹ come from the published table.
//!
//! States past [`OdeSystem::feedback_dim`] (an energy ledger) feed nothing back: their
//! columns of the Jacobian are zero and their rows are left out of it, so they are
//! integrated by the same formulas with the matrix I/(hγ) — still a W-method.
//!
//! Dense output, for event location and nothing else, is the cubic Hermite interpolant of
//! the step's end values and derivatives (third order, like the method).

use super::locate::{initial_step, power_start, restart_step, step_limit, EventTracker};
use super::lu;
use super::{AdaptiveOptions, EventFunctions, IntegrateError, OdeSystem, StepOutcome};

const STAGES: usize = 4;
/// ln 10⁻²: the floor of the error the predictive controller remembers.
const LN_ERR_ACC_FLOOR: f64 = -4.605_170_185_988_091;
const GAMMA: f64 = 4.358_665_215_084_590e-1;

/// The published table: α (strictly lower), Γ (lower, diagonal γ), b and the embedded b̂.
const ALPHA: [[f64; STAGES]; STAGES] = [
    [0.0, 0.0, 0.0, 0.0],
    [8.717_330_430_169_180e-1, 0.0, 0.0, 0.0],
    [8.445_706_001_536_942e-1, -1.129_906_423_648_419e-1, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
];
const GAMMA_TABLE: [[f64; STAGES]; STAGES] = [
    [GAMMA, 0.0, 0.0, 0.0],
    [-8.717_330_430_169_180e-1, GAMMA, 0.0, 0.0],
    [-9.033_805_701_304_408e-1, 5.418_067_238_809_533e-2, GAMMA, 0.0],
    [2.421_238_070_609_535e-1, -1.223_250_583_904_515, 5.452_602_553_351_021e-1, GAMMA],
];
const B: [f64; STAGES] = [2.421_238_070_609_535e-1, -1.223_250_583_904_515, 1.545_260_255_335_102, GAMMA];
const B_HAT: [f64; STAGES] = [3.781_090_314_581_937e-1, -9.604_229_221_242_318e-2, 0.5, 2.179_332_607_542_295e-1];

/// Accepted steps a Jacobian serves before it is recomputed (a located event — a contact
/// made or lost — recomputes it after the first step past it, and a second rejection in
/// a row on an aged one at once).
const JACOBIAN_AGE: usize = 40;
/// A step shorter than the factorised one by up to this factor is taken with its matrix;
/// further, it is refactorised. The method keeps its order with a matrix for another step,
/// but its error estimate grows with the mismatch: at 1.05 the shipped take-off, RTO and
/// VMCG cases take 1–10 % fewer instructions than at 1.2 (fewer steps and rejections
/// outweigh the factorisations; at 1.5 and 2 they take 12 % and 105 % more, refactorising
/// at every step 6 % fewer).
const REFACTOR_RATIO: f64 = 1.05;
/// A step the controller would lengthen by up to this factor over the factorised one is
/// held at the factorised one instead (as Hairer and Wanner's RADAU5 holds its step within
/// a fifth): a slightly shorter step with the exact matrix, and no factorisation. Only a
/// longer step is held, never a shorter one, so the error control is not overruled. On the
/// shipped take-off, RTO and VMCG cases 1.3 takes 6–15 % fewer instructions than no hold,
/// 11 % over the four (1.1: 6 %, 1.2: 8 %, 1.5: 11 %).
const HOLD_RATIO: f64 = 1.3;

/// Work counters; the tests bound them (fewer Jacobians than a tenth of the steps, fewer
/// factorisations than half the steps tried), so a change to the controller shows.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RosenbrockStats {
    pub accepted: usize,
    pub rejected: usize,
    /// Derivative evaluations, the Jacobians' included.
    pub evaluations: usize,
    pub jacobians: usize,
    pub factorisations: usize,
}

/// The transformed coefficients a, c, m, m̂ and the stage times α.
struct Tableau {
    a: [[f64; STAGES]; STAGES],
    c: [[f64; STAGES]; STAGES],
    m: [f64; STAGES],
    e: [f64; STAGES],
    alpha: [f64; STAGES],
}

impl Tableau {
    fn ros34pw2() -> Self {
        // Γ⁻¹ by forward substitution (Γ is lower triangular).
        let g = GAMMA_TABLE;
        let mut gi = [[0.0; STAGES]; STAGES];
        for i in 0..STAGES {
            gi[i][i] = 1.0 / g[i][i];
            for j in 0..i {
                let s: f64 = (j..i).map(|k| g[i][k] * gi[k][j]).sum();
                gi[i][j] = -s / g[i][i];
            }
        }
        let mut t =
            Tableau { a: [[0.0; STAGES]; STAGES], c: [[0.0; STAGES]; STAGES], m: [0.0; STAGES], e: [0.0; STAGES], alpha: [0.0; STAGES] };
        for i in 0..STAGES {
            for j in 0..STAGES {
                t.a[i][j] = (0..STAGES).map(|k| ALPHA[i][k] * gi[k][j]).sum();
                t.c[i][j] = if i == j { 1.0 / g[i][i] - gi[i][j] } else { -gi[i][j] };
            }
            t.m[i] = (0..STAGES).map(|k| B[k] * gi[k][i]).sum();
            let m_hat: f64 = (0..STAGES).map(|k| B_HAT[k] * gi[k][i]).sum();
            t.e[i] = t.m[i] - m_hat;
            t.alpha[i] = ALPHA[i].iter().sum();
        }
        t
    }
}

/// The adaptive Rosenbrock–W integrator; it owns the current time and state.
pub struct Rosenbrock {
    opts: AdaptiveOptions,
    tab: Tableau,
    n: usize,
    /// States the derivative depends on ([`OdeSystem::feedback_dim`]).
    nd: usize,
    t: f64,
    t_end: f64,
    h: f64,
    x: Vec<f64>,
    /// f(t, x), valid when `f_valid`.
    f: Vec<f64>,
    f_valid: bool,
    x_new: Vec<f64>,
    f_new: Vec<f64>,
    arg: Vec<f64>,
    u: [Vec<f64>; STAGES],
    /// The last accepted step's start (x, f) for the dense output; its end is (x, f).
    x_old: Vec<f64>,
    f_old: Vec<f64>,
    t_old: f64,
    h_old: f64,
    /// ∂f/∂x over the feedback states, column-major nd × nd.
    jac: Vec<f64>,
    jac_valid: bool,
    /// Accepted steps since the Jacobian was computed.
    jac_age: usize,
    /// Whether the Jacobian is to be renewed after the next accepted step: the one taken
    /// at a located event straddles the kink in the force law (see [`Rosenbrock::step`]).
    jac_after_event: bool,
    /// LU factors of I/(h_lu·γ) − J with row pivots; h_lu = 0 when there are none.
    lu: Vec<f64>,
    pivots: Vec<usize>,
    h_lu: f64,
    /// The last accepted step and the logarithm of its error (floored at 10⁻²), for
    /// Gustafsson's predictive controller.
    h_acc: f64,
    ln_err_acc: f64,
    /// Whether the system's last evaluation was at (t, x).
    current: bool,
    tracker: EventTracker,
    stats: RosenbrockStats,
    /// Whether each Jacobian's spectral radius is estimated ([`Rosenbrock::track_spectral_radius`]),
    /// the last estimate (s⁻¹), and the power iteration's two vectors.
    track_rho: bool,
    rho: f64,
    pv: Vec<f64>,
    pw: Vec<f64>,
}

/// Power iterations for the spectral radius, and how many of the last ones are averaged
/// (geometrically: a complex dominant pair turns the iterate rather than settling it).
const POWER_ITERATIONS: usize = 12;
const POWER_AVERAGED: usize = 6;

impl Rosenbrock {
    pub fn new(dim: usize, opts: AdaptiveOptions) -> Self {
        let v = || vec![0.0; dim];
        Self {
            opts,
            tab: Tableau::ros34pw2(),
            n: dim,
            nd: dim,
            t: 0.0,
            t_end: 0.0,
            h: 0.0,
            x: v(),
            f: v(),
            f_valid: false,
            x_new: v(),
            f_new: v(),
            arg: v(),
            u: [v(), v(), v(), v()],
            x_old: v(),
            f_old: v(),
            t_old: 0.0,
            h_old: 0.0,
            jac: vec![0.0; dim * dim],
            jac_valid: false,
            jac_age: 0,
            jac_after_event: false,
            lu: vec![0.0; dim * dim],
            pivots: vec![0; dim],
            h_lu: 0.0,
            h_acc: 0.0,
            ln_err_acc: 0.0,
            current: false,
            tracker: EventTracker::default(),
            stats: RosenbrockStats::default(),
            track_rho: false,
            rho: 0.0,
            pv: v(),
            pw: v(),
        }
    }

    /// Estimates the spectral radius of every Jacobian computed from now on (off by
    /// default): what an explicit integrator handed the problem back would be held by.
    pub(crate) fn track_spectral_radius(&mut self, on: bool) {
        self.track_rho = on;
    }

    /// The step the controller proposes next times the last Jacobian's spectral radius:
    /// how far past an explicit method's stability boundary the problem's steps now are.
    pub(crate) fn h_rho(&self) -> f64 {
        self.h * self.rho
    }

    /// Starts at (t0, x0) with the step `h` and a fresh Jacobian (a hand-over from another
    /// integrator).
    pub(crate) fn take_over<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(
        &mut self,
        sys: &mut S,
        events: &mut E,
        t0: f64,
        x0: &[f64],
        t_end: f64,
        h: f64,
    ) {
        self.nd = sys.feedback_dim().min(self.n);
        self.jac_valid = false;
        self.jac_after_event = false;
        self.h_lu = 0.0;
        self.place(sys, events, t0, x0, t_end, Some(h));
    }

    /// The spectral radius of the Jacobian by power iteration from a fixed start (so the
    /// same Jacobian gives the same bits).
    fn spectral_radius(&mut self) -> f64 {
        let nd = self.nd;
        let (v, w) = (&mut self.pv[..nd], &mut self.pw[..nd]);
        for (i, vi) in v.iter_mut().enumerate() {
            *vi = power_start(i);
        }
        let mut log_sum = 0.0;
        for it in 0..POWER_ITERATIONS {
            w.fill(0.0);
            for (j, &vj) in v.iter().enumerate() {
                for (wi, &jij) in w.iter_mut().zip(&self.jac[j * nd..(j + 1) * nd]) {
                    *wi += jij * vj;
                }
            }
            let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !(norm > 0.0 && norm.is_finite()) {
                return if norm == 0.0 { 0.0 } else { f64::INFINITY };
            }
            if it >= POWER_ITERATIONS - POWER_AVERAGED {
                log_sum += norm.ln();
            }
            for (vi, &wi) in v.iter_mut().zip(w.iter()) {
                *vi = wi / norm;
            }
        }
        (log_sum / POWER_AVERAGED as f64).exp()
    }

    /// Starts at (t0, x0), integrating towards t_end, with a fresh Jacobian and step.
    pub fn init<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(
        &mut self,
        sys: &mut S,
        events: &mut E,
        t0: f64,
        x0: &[f64],
        t_end: f64,
    ) {
        self.nd = sys.feedback_dim().min(self.n);
        self.jac_valid = false;
        self.jac_after_event = false;
        self.place(sys, events, t0, x0, t_end, None);
    }

    /// Restarts at (t0, x0) after an input jumped, keeping the step size, the Jacobian and
    /// its factors: a sampled controller's output changes the forcing, not the dynamics'
    /// local linearisation (which the W-method does not need exact anyway).
    pub fn resume<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(
        &mut self,
        sys: &mut S,
        events: &mut E,
        t0: f64,
        x0: &[f64],
        t_end: f64,
    ) {
        let h = (self.h > 0.0).then_some(self.h);
        self.place(sys, events, t0, x0, t_end, h);
    }

    fn place<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(
        &mut self,
        sys: &mut S,
        events: &mut E,
        t0: f64,
        x0: &[f64],
        t_end: f64,
        h: Option<f64>,
    ) {
        self.t = t0;
        self.t_end = t_end;
        self.x.copy_from_slice(x0);
        sys.rhs(t0, &self.x, &mut self.f);
        self.stats.evaluations += 1;
        self.f_valid = true;
        let h_max = self.h_max();
        let (h, estimated) = restart_step(h, &self.opts, h_max, || {
            initial_step(sys, &self.opts, 3, h_max, t0, &self.x, &self.f, &mut self.arg, &mut self.f_new)
        });
        self.h = h;
        self.stats.evaluations += estimated as usize;
        self.current = !estimated;
        self.tracker.start(events, t0, &self.x);
        self.h_acc = 0.0;
    }

    /// Makes the system's last evaluation be at the present point.
    pub fn refresh<S: OdeSystem + ?Sized>(&mut self, sys: &mut S) {
        if !self.current {
            sys.rhs(self.t, &self.x, &mut self.f);
            self.stats.evaluations += 1;
            self.f_valid = true;
            self.current = true;
        }
    }

    pub fn end_time(&self) -> f64 {
        self.t_end
    }
    pub fn time(&self) -> f64 {
        self.t
    }
    pub fn state(&self) -> &[f64] {
        &self.x
    }
    pub fn stats(&self) -> RosenbrockStats {
        self.stats
    }
    /// The step size the controller proposes next.
    pub fn next_step(&self) -> f64 {
        self.h
    }

    fn h_max(&self) -> f64 {
        step_limit(&self.opts, self.t, self.t_end)
    }

    /// ∂f/∂x at (t, x) over the feedback states by forward differences (Hairer's
    /// increment √(u·max(10⁻⁵, |xⱼ|))), from f = f(t, x).
    fn jacobian<S: OdeSystem + ?Sized>(&mut self, sys: &mut S) {
        let nd = self.nd;
        self.arg.copy_from_slice(&self.x);
        for j in 0..nd {
            let xj = self.x[j];
            let delta = (f64::EPSILON * xj.abs().max(1e-5)).sqrt();
            self.arg[j] = xj + delta;
            let delta = self.arg[j] - xj;
            sys.rhs(self.t, &self.arg, &mut self.f_new);
            self.arg[j] = xj;
            // Column j, stored contiguously (column-major).
            for (jij, (&fp, &f)) in self.jac[j * nd..(j + 1) * nd].iter_mut().zip(self.f_new.iter().zip(&self.f)) {
                *jij = (fp - f) / delta;
            }
        }
        self.stats.evaluations += nd;
        self.stats.jacobians += 1;
        if self.track_rho {
            self.rho = self.spectral_radius();
        }
        self.jac_valid = true;
        self.jac_age = 0;
        self.h_lu = 0.0;
        self.current = false;
    }

    /// LU factors of I/(hγ) − J with partial pivoting ([`lu`]); false if singular.
    fn factorise(&mut self, h: f64) -> bool {
        let nd = self.nd;
        let d = 1.0 / (h * GAMMA);
        let a = &mut self.lu[..nd * nd];
        for (w, &j) in a.iter_mut().zip(&self.jac[..nd * nd]) {
            *w = -j;
        }
        for i in 0..nd {
            a[i * nd + i] += d;
        }
        self.stats.factorisations += 1;
        if !lu::factorise(a, nd, &mut self.pivots[..nd]) {
            self.h_lu = 0.0;
            return false;
        }
        self.h_lu = h;
        true
    }

    /// Solves the factorised system in place on the feedback states; the other states'
    /// rows are the diagonal 1/(h_lu·γ).
    fn solve(factors: &[f64], pivots: &[usize], nd: usize, h_lu: f64, b: &mut [f64]) {
        let (x, rest) = b.split_at_mut(nd);
        lu::solve(&factors[..nd * nd], &pivots[..nd], x);
        let g = h_lu * GAMMA;
        for v in rest {
            *v *= g;
        }
    }

    /// One accepted step (retrying rejected ones), or the located event, or the end.
    pub fn step<S: OdeSystem + ?Sized, E: EventFunctions + ?Sized>(
        &mut self,
        sys: &mut S,
        events: &mut E,
    ) -> Result<StepOutcome, IntegrateError> {
        let n = self.n;
        if self.t >= self.t_end {
            return Ok(StepOutcome::Finished);
        }
        if !self.f_valid {
            sys.rhs(self.t, &self.x, &mut self.f);
            self.stats.evaluations += 1;
            self.f_valid = true;
        }
        let mut rejected_in_row = 0usize;
        loop {
            if self.stats.accepted + self.stats.rejected >= self.opts.max_steps {
                return Err(IntegrateError::TooManySteps { time: self.t, limit: self.opts.max_steps });
            }
            let mut h = self.h.min(self.h_max());
            let last = self.t + 1.01 * h >= self.t_end;
            if last {
                h = self.t_end - self.t;
            }
            if h.abs() <= 1e-14 * self.t.abs().max(1.0) {
                if last {
                    // The end lies a roundoff-sized interval ahead (an event or a sample
                    // located just short of it): one Euler step, whose error h²·|ẍ|/2 is far
                    // below any tolerance, reaches it, where a step this short is refused.
                    for (xi, fi) in self.x.iter_mut().zip(&self.f) {
                        *xi += h * fi;
                    }
                    self.t = self.t_end;
                    self.f_valid = false;
                    self.current = false;
                    return Ok(StepOutcome::Finished);
                }
                return Err(IntegrateError::StepSizeTooSmall { time: self.t, h });
            }
            if !self.jac_valid {
                self.jacobian(sys);
            }
            // A step up to HOLD_RATIO longer than the factorised one is taken at that one.
            if !last && self.h_lu > 0.0 && (1.0..=HOLD_RATIO).contains(&(h / self.h_lu)) {
                h = self.h_lu;
            }
            let ratio = h / self.h_lu;
            if (self.h_lu == 0.0 || !(1.0 / REFACTOR_RATIO..=REFACTOR_RATIO).contains(&ratio)) && !self.factorise(h) {
                // 1/(hγ) is an eigenvalue of J (a growing mode): another step size.
                self.stats.rejected += 1;
                rejected_in_row += 1;
                self.h = 0.5 * h;
                continue;
            }
            let t = self.t;
            self.current = false;
            let tab = &self.tab;
            let (nd, h_lu) = (self.nd, self.h_lu);
            for i in 0..STAGES {
                let (done, rest) = self.u.split_at_mut(i);
                let ui = &mut rest[0][..n];
                if i == 0 {
                    ui.copy_from_slice(&self.f[..n]);
                } else {
                    let arg = &mut self.arg[..n];
                    arg.copy_from_slice(&self.x[..n]);
                    for (j, uj) in done.iter().enumerate() {
                        let a = tab.a[i][j];
                        if a != 0.0 {
                            for (y, &v) in arg.iter_mut().zip(&uj[..n]) {
                                *y += a * v;
                            }
                        }
                    }
                    sys.rhs(t + tab.alpha[i] * h, arg, ui);
                    for (j, uj) in done.iter().enumerate() {
                        let c = tab.c[i][j] / h;
                        for (y, &v) in ui.iter_mut().zip(&uj[..n]) {
                            *y += c * v;
                        }
                    }
                }
                Self::solve(&self.lu, &self.pivots, nd, h_lu, ui);
            }
            self.stats.evaluations += STAGES - 1;
            let mut err = 0.0;
            let mut finite = true;
            for k in 0..n {
                let (mut xn, mut e) = (self.x[k], 0.0);
                for i in 0..STAGES {
                    xn += tab.m[i] * self.u[i][k];
                    e += tab.e[i] * self.u[i][k];
                }
                self.x_new[k] = xn;
                let sk = self.opts.atol + self.opts.rtol * self.x[k].abs().max(xn.abs());
                err += (e / sk).powi(2);
                finite &= xn.is_finite();
            }
            if !finite {
                // Not a result yet: a step this far off is retried shorter, with a fresh
                // Jacobian if the one in use is not.
                if rejected_in_row > 30 {
                    return Err(IntegrateError::NonFinite { time: t + h });
                }
                err = f64::INFINITY;
            }
            let err = (err / n as f64).sqrt();
            // The error estimate is of order 3 in h. The powers through one logarithm and
            // exponentials (cheaper than powers).
            let ln_err = err.ln();
            let mut fac = (0.9 * (-ln_err / 3.0).exp()).clamp(0.2, 6.0);
            if err <= 1.0 {
                // Gustafsson's predictive control (as in Hairer's RODAS): the error's
                // trend over the last two accepted steps tempers the growth.
                if self.h_acc > 0.0 {
                    let gus = (0.9 * (h / self.h_acc) * ((self.ln_err_acc - 2.0 * ln_err) / 3.0).exp()).clamp(0.2, 6.0);
                    fac = fac.min(gus);
                }
                self.h_acc = h;
                self.ln_err_acc = ln_err.max(LN_ERR_ACC_FLOOR);
                sys.rhs(t + h, &self.x_new, &mut self.f_new);
                self.stats.evaluations += 1;
                self.stats.accepted += 1;
                self.jac_age += 1;
                std::mem::swap(&mut self.x_old, &mut self.x);
                std::mem::swap(&mut self.f_old, &mut self.f);
                std::mem::swap(&mut self.x, &mut self.x_new);
                std::mem::swap(&mut self.f, &mut self.f_new);
                self.t_old = t;
                self.h_old = h;
                self.t = if last { self.t_end } else { t + h };
                self.current = true;
                // No growth straight after a rejection.
                self.h = if rejected_in_row > 0 { h * fac.min(1.0) } else { h * fac };
                if self.jac_age >= JACOBIAN_AGE || self.jac_after_event {
                    self.jac_valid = false;
                    self.jac_after_event = false;
                }
                if !events.is_empty() && self.tracker.crossed(events, t + h, &self.x) {
                    let (x0, f0, x1, f1) = (&self.x_old, &self.f_old, &self.x, &self.f);
                    let (te, index) =
                        self.tracker.locate(events, t, t + h, self.opts.event_tolerance, |tc, out| hermite(x0, f0, x1, f1, t, h, tc, out));
                    hermite(&self.x_old, &self.f_old, &self.x, &self.f, t, h, te, &mut self.x_new);
                    std::mem::swap(&mut self.x, &mut self.x_new);
                    self.t = te;
                    self.f_valid = false;
                    self.current = false;
                    // A contact made or lost, an end stop reached: the dynamics changed.
                    // The state is located just past the switch (by the event tolerance),
                    // so a forward difference from it may reach back across the kink and
                    // miss the new stiffness (an end stop's 10⁸ N/m, say): the Jacobian is
                    // renewed after the first step, from well inside.
                    self.jac_after_event = true;
                    self.tracker.restart_past(events, te, &self.x, index);
                    return Ok(StepOutcome::Event { t: te, index });
                }
                return Ok(if last { StepOutcome::Finished } else { StepOutcome::Step });
            }
            self.stats.rejected += 1;
            rejected_in_row += 1;
            self.h = h * fac.min(0.5);
            // A second rejection on a Jacobian from earlier steps may be its fault.
            if rejected_in_row > 1 && self.jac_age > 0 {
                self.jac_valid = false;
            }
        }
    }

    /// Integrates to t_end without events; returns the final state in `x`.
    pub fn solve_to<S: OdeSystem + ?Sized>(
        sys: &mut S,
        t0: f64,
        x: &mut [f64],
        t_end: f64,
        opts: AdaptiveOptions,
    ) -> Result<RosenbrockStats, IntegrateError> {
        let mut r = Rosenbrock::new(x.len(), opts);
        let mut none = super::NoEvents;
        r.init(sys, &mut none, t0, x, t_end);
        while r.step(sys, &mut none)? != StepOutcome::Finished {}
        x.copy_from_slice(&r.x);
        Ok(r.stats)
    }
}

/// The cubic Hermite interpolant of the step [t0, t0 + h] from its end values and
/// derivatives, at t.
#[allow(clippy::too_many_arguments)]
fn hermite(x0: &[f64], f0: &[f64], x1: &[f64], f1: &[f64], t0: f64, h: f64, t: f64, out: &mut [f64]) {
    let s = (t - t0) / h;
    let (h00, h10, h01, h11) = ((1.0 + 2.0 * s) * (1.0 - s).powi(2), s * (1.0 - s).powi(2), s * s * (3.0 - 2.0 * s), s * s * (s - 1.0));
    for i in 0..out.len() {
        out[i] = h00 * x0[i] + h * h10 * f0[i] + h01 * x1[i] + h * h11 * f1[i];
    }
}

#[cfg(test)]
mod tests {
    use super::super::rk4::tests::{burden_faires_error_held, cosine_crossings, Oscillator};
    use super::super::{Dopri5, OdeSystem};
    use super::*;

    /// The transformed table reproduces the published one: the method's weights sum to 1
    /// (consistency) and the stiffly accurate property bᵢ = α₄ᵢ + γ₄ᵢ holds.
    #[test]
    fn table_is_consistent_and_stiffly_accurate() {
        assert!((B.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        assert!((B_HAT.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        for i in 0..STAGES {
            assert!((B[i] - ALPHA[3][i] - GAMMA_TABLE[3][i]).abs() < 1e-14, "stage {i}");
        }
        // Order 2 conditions of the main solution: Σ bᵢ(αᵢ + γᵢ) = 1/2, with γᵢ = Σⱼ γᵢⱼ.
        let t = Tableau::ros34pw2();
        let s: f64 = (0..STAGES).map(|i| B[i] * (t.alpha[i] + GAMMA_TABLE[i].iter().sum::<f64>())).sum();
        assert!((s - 0.5).abs() < 1e-13, "{s}");
    }

    /// Third order: with the steps held (a huge tolerance, h fixed), halving the step
    /// divides the global error on the non-autonomous Burden–Faires problem by about 2³.
    #[test]
    fn observed_order_is_three() {
        let err = |n| burden_faires_error_held(n, |o| Rosenbrock::new(1, o));
        let p = (err(40) / err(80)).log2();
        assert!((p - 3.0).abs() < 0.2, "order {p}");
    }

    /// The Prothero–Robinson problem x' = −λ(x − cos t) − sin t, x(0) = 1, whose solution
    /// is cos t for any λ. At λ = 10⁶ an explicit method is held to h < 3.3/λ; the L-stable
    /// method follows cos t to the tolerance in a few hundred steps over 10 s.
    #[test]
    fn stiff_prothero_robinson_takes_accuracy_limited_steps() {
        struct Pr;
        impl OdeSystem for Pr {
            fn dim(&self) -> usize {
                1
            }
            fn rhs(&mut self, t: f64, x: &[f64], d: &mut [f64]) {
                d[0] = -1e6 * (x[0] - t.cos()) - t.sin();
            }
        }
        let opts = AdaptiveOptions { rtol: 1e-6, atol: 1e-8, ..Default::default() };
        let mut x = [1.0];
        let stats = Rosenbrock::solve_to(&mut Pr, 0.0, &mut x, 10.0, opts).unwrap();
        assert!((x[0] - 10f64.cos()).abs() < 1e-6, "{}", x[0]);
        assert!(stats.accepted < 500, "{stats:?}");
        let mut y = [1.0];
        let dp = Dopri5::solve(&mut Pr, 0.0, &mut y, 0.01, opts).unwrap();
        assert!(dp.accepted > 2_000, "Dormand–Prince in 0.01 s: {dp:?}");
    }

    /// A stiff oscillator with a fast, lightly damped mode (the wheel-hop kind: 130 Hz,
    /// ζ = 0.25) under a slow forcing: the fast mode decays, and the slow response matches
    /// a tight Dormand–Prince solution, with a Jacobian computed a few times only (the
    /// system is linear, so one serves every step) and the matrix refactorised for fewer
    /// than half the steps.
    #[test]
    fn stiff_oscillator_matches_explicit_reference() {
        struct Two;
        impl OdeSystem for Two {
            fn dim(&self) -> usize {
                4
            }
            fn rhs(&mut self, t: f64, x: &[f64], d: &mut [f64]) {
                // A 1 Hz sprung mass on a 130 Hz unsprung mass, forced at 0.5 Hz.
                let (w1, w2, z2) = (2.0 * std::f64::consts::PI, 2.0 * std::f64::consts::PI * 130.0, 0.25);
                d[0] = x[1];
                d[1] = -w1 * w1 * (x[0] - x[2]);
                d[2] = x[3];
                d[3] = -w2 * w2 * x[2] - 2.0 * z2 * w2 * x[3] + 0.01 * w1 * w1 * (x[0] - x[2]) + 1e4 * (std::f64::consts::PI * t).sin();
            }
        }
        let opts = AdaptiveOptions { rtol: 1e-6, atol: 1e-9, ..Default::default() };
        let mut x = [0.0, 0.0, 0.01, 0.0];
        let stats = Rosenbrock::solve_to(&mut Two, 0.0, &mut x, 4.0, opts).unwrap();
        let mut y = [0.0, 0.0, 0.01, 0.0];
        let tight = AdaptiveOptions { rtol: 1e-11, atol: 1e-13, ..Default::default() };
        let dp = Dopri5::solve(&mut Two, 0.0, &mut y, 4.0, tight).unwrap();
        for i in 0..4 {
            assert!((x[i] - y[i]).abs() < 1e-4 * (1e-2 + y[i].abs()), "state {i}: {} vs {}", x[i], y[i]);
        }
        assert!(stats.accepted * 5 < dp.accepted, "{stats:?} vs {dp:?}");
        assert!(stats.jacobians < stats.accepted / 10, "{stats:?}");
        // Holding a step that would grow by up to HOLD_RATIO at the factorised one: 1 625
        // factorisations in 4 394 steps tried; without the hold 3 678 in 6 332.
        assert!(2 * stats.factorisations < stats.accepted + stats.rejected, "{stats:?}");
    }

    /// A running integral past `feedback_dim` is integrated like the other states though
    /// it is left out of the Jacobian: the quadrature of x₀² on the oscillator over a
    /// period is π.
    #[test]
    fn quadrature_states_integrate_outside_the_jacobian() {
        struct WithIntegral(Oscillator);
        impl OdeSystem for WithIntegral {
            fn dim(&self) -> usize {
                3
            }
            fn feedback_dim(&self) -> usize {
                2
            }
            fn rhs(&mut self, t: f64, x: &[f64], d: &mut [f64]) {
                self.0.rhs(t, &x[..2], &mut d[..2]);
                d[2] = x[0] * x[0];
            }
        }
        let opts = AdaptiveOptions { rtol: 1e-9, atol: 1e-12, ..Default::default() };
        let mut x = [1.0, 0.0, 0.0];
        Rosenbrock::solve_to(&mut WithIntegral(Oscillator { omega: 1.0 }), 0.0, &mut x, 2.0 * std::f64::consts::PI, opts).unwrap();
        assert!((x[2] - std::f64::consts::PI).abs() < 1e-6, "{}", x[2]);
        assert!((x[0] - 1.0).abs() < 1e-6 && x[1].abs() < 1e-6, "{x:?}");
    }

    /// x = cos t falls through zero at π/2 and rises through it at 3π/2; both are
    /// located on the Hermite dense output with the right index, to 1e-7.
    #[test]
    fn locates_zero_crossings() {
        let opts = AdaptiveOptions { rtol: 1e-9, atol: 1e-12, event_tolerance: 1e-12, ..Default::default() };
        let found = cosine_crossings(Rosenbrock::new(2, opts));
        assert_eq!(found.len(), 2, "{found:?}");
        assert!((found[0].0 - std::f64::consts::FRAC_PI_2).abs() < 1e-7 && found[0].1 == 0, "{found:?}");
        assert!((found[1].0 - 1.5 * std::f64::consts::PI).abs() < 1e-7 && found[1].1 == 1, "{found:?}");
    }

    /// A mass falling 1 mm onto a critically damped end stop (10⁶ N/m on 1 kg, λ = −1000
    /// s⁻¹ twice) comes to rest on it. The contact is a located event, and the state is
    /// put just past it — 10⁻¹⁸ m into the stop — where a forward difference of the
    /// position (4.7·10⁻¹¹ m) reaches back to the free side and sees none of the stop's
    /// stiffness. So the Jacobian is renewed after the first step in contact, from inside:
    /// the next steps grow by the controller's factor, and three of them are shorter than
    /// a microsecond. Renewed at the contact itself (the code before), the stiffness stayed
    /// out of the matrix for the next 40 steps, each held by stability to 36 ns (41 steps
    /// under a microsecond; 165 accepted in all, against 124) — what the main gear's
    /// extension stop did on a touchdown bounce.
    #[test]
    fn jacobian_after_a_contact_sees_the_stop() {
        struct Stop;
        impl OdeSystem for Stop {
            fn dim(&self) -> usize {
                2
            }
            fn rhs(&mut self, _t: f64, x: &[f64], d: &mut [f64]) {
                let p = -x[0];
                let stop = if p > 0.0 { 1e6 * p - 2000.0 * x[1] } else { 0.0 };
                d[0] = x[1];
                d[1] = -9.81 + stop;
            }
        }
        struct Contact;
        impl EventFunctions for Contact {
            fn len(&self) -> usize {
                1
            }
            fn direction(&self, _: usize) -> super::super::Direction {
                super::super::Direction::Either
            }
            fn eval(&mut self, _t: f64, x: &[f64], g: &mut [f64]) {
                g[0] = x[0];
            }
        }
        let opts = AdaptiveOptions { rtol: 1e-5, atol: 1e-6, h_max: 0.05, ..Default::default() };
        let mut r = Rosenbrock::new(2, opts);
        let (mut sys, mut ev) = (Stop, Contact);
        r.init(&mut sys, &mut ev, 0.0, &[1e-3, 0.0], 1.0);
        let (mut contact, mut short_after) = (None, 0);
        loop {
            match r.step(&mut sys, &mut ev).unwrap() {
                StepOutcome::Finished => break,
                StepOutcome::Event { t, .. } => {
                    assert!(contact.is_none(), "it rests on the stop: no second contact change");
                    contact = Some(t);
                }
                StepOutcome::Step => short_after += (contact.is_some() && r.h_old < 1e-6) as usize,
            }
        }
        // Free fall of 1 mm: √(2·10⁻³/9.81) s.
        assert!((contact.unwrap() - (2e-3f64 / 9.81).sqrt()).abs() < 1e-8);
        // At rest, deflected by m·g/k.
        assert!((r.state()[0] + 9.81e-6).abs() < 1e-8, "{:?}", r.state());
        assert!(short_after <= 5, "{short_after} steps under 1 µs after the contact; {:?}", r.stats());
    }
}
