//! Sobol' sensitivity indices from a Saltelli design.
//!
//! With f_A, f_B and f_ABᵢ the model outputs on the rows of A, B and A-with-column-i-from-B
//! (N each), and V the variance of f over A ∪ B:
//! - first order (Saltelli et al. 2010, eq. (b)): Sᵢ = (1/N)·Σ (f_B − f̄)·(f_ABᵢ − f_A) / V,
//!   with f_B centred on the sample mean f̄;
//! - total (Jansen 1999): S_Tᵢ = (1/2N)·Σ (f_A − f_ABᵢ)² / V.
//!
//! Confidence intervals are percentile bootstrap intervals (95 %) over resamples of the N
//! base rows, drawn from a ChaCha stream fixed by the study seed, so they reproduce.
//! Rows where any of the d + 2 evaluations failed (NaN) are left out.

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use serde::Serialize;

/// Indices of one input for one output.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Indices {
    pub first_order: f64,
    pub first_order_low: f64,
    pub first_order_high: f64,
    pub total: f64,
    pub total_low: f64,
    pub total_high: f64,
}

fn estimate(fa: &[f64], fb: &[f64], fab: &[f64], rows: &[usize]) -> (f64, f64) {
    let n = rows.len() as f64;
    let mean = rows.iter().map(|&j| fa[j] + fb[j]).sum::<f64>() / (2.0 * n);
    let var = rows.iter().map(|&j| (fa[j] - mean).powi(2) + (fb[j] - mean).powi(2)).sum::<f64>() / (2.0 * n);
    if var <= 0.0 {
        return (0.0, 0.0);
    }
    // Centring f_B leaves the estimator's expectation unchanged (Σ(f_ABᵢ − f_A) → 0) but
    // removes the mean's contribution to its variance: loads of 4e5 N varying by a few
    // percent otherwise swamp the signal.
    let s1 = rows.iter().map(|&j| (fb[j] - mean) * (fab[j] - fa[j])).sum::<f64>() / n / var;
    let st = rows.iter().map(|&j| (fa[j] - fab[j]).powi(2)).sum::<f64>() / (2.0 * n) / var;
    (s1, st)
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let k = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[k]
}

/// Indices for each of the d inputs from outputs laid out as the Saltelli block's rows
/// (A: 0..N, B: N..2N, AB_i: (2+i)N..(3+i)N).
pub fn sobol_indices(f: &[f64], d: usize, bootstrap: usize, seed: u64) -> Vec<Indices> {
    let n = f.len() / (d + 2);
    let fa = &f[..n];
    let fb = &f[n..2 * n];
    let ok: Vec<usize> = (0..n).filter(|&j| (0..d + 2).all(|b| f[b * n + j].is_finite())).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xB007_5742);
    let resamples: Vec<Vec<usize>> =
        (0..bootstrap).map(|_| (0..ok.len()).map(|_| ok[(rng.next_u64() % ok.len() as u64) as usize]).collect()).collect();
    (0..d)
        .map(|i| {
            let fab = &f[(2 + i) * n..(3 + i) * n];
            let (s1, st) = if ok.is_empty() { (f64::NAN, f64::NAN) } else { estimate(fa, fb, fab, &ok) };
            let mut b1 = Vec::with_capacity(bootstrap);
            let mut bt = Vec::with_capacity(bootstrap);
            for r in &resamples {
                let (a, b) = estimate(fa, fb, fab, r);
                b1.push(a);
                bt.push(b);
            }
            b1.sort_by(f64::total_cmp);
            bt.sort_by(f64::total_cmp);
            let ci = |v: &[f64], p: f64| if v.is_empty() { f64::NAN } else { percentile(v, p) };
            Indices {
                first_order: s1,
                first_order_low: ci(&b1, 0.025),
                first_order_high: ci(&b1, 0.975),
                total: st,
                total_low: ci(&bt, 0.025),
                total_high: ci(&bt, 0.975),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::design::{Block, BlockKind, Sample};
    use super::*;

    /// The Ishigami function f = sin x₁ + 7 sin² x₂ + 0.1 x₃⁴ sin x₁ on [−π, π]³ has
    /// analytic indices (Ishigami & Homma 1990; Saltelli et al. 2010): S = (0.3139, 0.4424,
    /// 0), S_T = (0.5576, 0.4424, 0.2437). A Saltelli design with N = 8192 recovers them
    /// to 0.02 and the bootstrap intervals contain them.
    #[test]
    fn ishigami_indices_match_analytic_values() {
        let n = 8192;
        let d = 3;
        let b = Block::new(BlockKind::Saltelli { base_samples: n }, vec![0, 1, 2], 1, 0);
        let pi = std::f64::consts::PI;
        let f: Vec<f64> = (0..b.rows())
            .map(|r| {
                let x: Vec<f64> = (0..d)
                    .map(|k| match b.sample(r, k, 0, 1) {
                        Sample::Unit(u) => -pi + 2.0 * pi * u,
                        _ => unreachable!(),
                    })
                    .collect();
                x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
            })
            .collect();
        let idx = sobol_indices(&f, d, 200, 3);
        let s1 = [0.3139, 0.4424, 0.0];
        let st = [0.5576, 0.4424, 0.2437];
        for i in 0..3 {
            assert!((idx[i].first_order - s1[i]).abs() < 0.02, "S{} = {:?}", i + 1, idx[i]);
            assert!((idx[i].total - st[i]).abs() < 0.02, "ST{} = {:?}", i + 1, idx[i]);
            assert!(idx[i].total_low <= st[i] + 0.01 && idx[i].total_high >= st[i] - 0.01, "{:?}", idx[i]);
        }
        assert_eq!(idx, sobol_indices(&f, d, 200, 3), "bootstrap reproduces");
        // Adding a large constant to f (a load of 4e5 N varying by a few kN) changes neither
        // the indices nor, much, their intervals: the estimator is centred.
        let shifted: Vec<f64> = f.iter().map(|v| v + 4e5).collect();
        let idx2 = sobol_indices(&shifted, d, 200, 3);
        for i in 0..3 {
            assert!((idx2[i].first_order - idx[i].first_order).abs() < 1e-6);
            assert!(idx2[i].first_order_high - idx2[i].first_order_low < 0.1, "{:?}", idx2[i]);
        }
    }
}
