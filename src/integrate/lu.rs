//! Dense LU factorisation with partial pivoting, and the solves with its factors: the
//! linear algebra of the Rosenbrock–W integrator's stages.
//!
//! Column-major n × n (a Jacobian's columns are stored contiguously), so the pivot search,
//! the column scaling and every update of the trailing block run down contiguous columns,
//! and entries that are zero — most of a multi-leg aircraft's Jacobian — skip their update.
//!
//! Every inner loop is an element-wise y ← y − l·u, each element rounded twice (the
//! product, then the difference) whatever the vector width. On an x86-64 processor with
//! AVX2 that loop runs four lanes at a time, chosen at run time; without fused
//! multiply–add, so both forms give the same bits and a result does not depend on the
//! machine it ran on.

/// Factorises `a` (column-major n × n) in place into L (unit lower, below the diagonal)
/// and U, with the row pivot of each column in `pivots`; false if a pivot is zero (the
/// matrix is singular), leaving `a` part-factorised. The diagonal holds U's reciprocals,
/// so the back substitution multiplies where it would divide: its divisions, each waiting
/// on the one before, were most of a solve's time.
pub fn factorise(a: &mut [f64], n: usize, pivots: &mut [usize]) -> bool {
    debug_assert!(a.len() >= n * n && pivots.len() >= n);
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor has AVX2, checked on the line above.
        return unsafe { factorise_avx2(a, n, pivots) };
    }
    factorise_body::<Portable>(a, n, pivots)
}

/// Solves L·U·x = P·b in place on `x` (length n), with the factors of [`factorise`].
pub fn solve(lu: &[f64], pivots: &[usize], x: &mut [f64]) {
    debug_assert!(lu.len() >= x.len() * x.len() && pivots.len() >= x.len());
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor has AVX2, checked on the line above.
        return unsafe { solve_avx2(lu, pivots, x) };
    }
    solve_body::<Portable>(lu, pivots, x)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn factorise_avx2(a: &mut [f64], n: usize, pivots: &mut [usize]) -> bool {
    factorise_body::<Avx2>(a, n, pivots)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn solve_avx2(lu: &[f64], pivots: &[usize], x: &mut [f64]) {
    solve_body::<Avx2>(lu, pivots, x)
}

/// The inner loop y ← y − s·x, element by element.
trait Kernel {
    fn sub_scaled(y: &mut [f64], x: &[f64], s: f64);
}

/// The portable form, which the compiler vectorises for the baseline target.
struct Portable;

impl Kernel for Portable {
    #[inline(always)]
    fn sub_scaled(y: &mut [f64], x: &[f64], s: f64) {
        for (y, &x) in y.iter_mut().zip(x) {
            *y -= x * s;
        }
    }
}

/// Four lanes at a time with AVX2, and the last one to three under a mask: the columns
/// here are 1 to 40 long, too short for the compiler's own vector loop (sixteen a pass),
/// which leaves most of them to its scalar remainder.
#[cfg(target_arch = "x86_64")]
struct Avx2;

/// Lane masks: the four lanes from `MASKS[4 - r]` select the first r.
#[cfg(target_arch = "x86_64")]
static MASKS: [i64; 8] = [-1, -1, -1, -1, 0, 0, 0, 0];

#[cfg(target_arch = "x86_64")]
impl Kernel for Avx2 {
    #[inline(always)]
    fn sub_scaled(y: &mut [f64], x: &[f64], s: f64) {
        use std::arch::x86_64::*;
        let n = y.len().min(x.len());
        let (py, px) = (y.as_mut_ptr(), x.as_ptr());
        // SAFETY: only reached from the `avx2` functions above, which run only where the
        // processor has AVX2. The full loads and stores are of elements i..i + 4 < n + 1;
        // the masked ones touch only the lanes below n (masked-off lanes are not accessed).
        unsafe {
            let sv = _mm256_set1_pd(s);
            let mut i = 0;
            while i + 4 <= n {
                let p = _mm256_mul_pd(_mm256_loadu_pd(px.add(i)), sv);
                _mm256_storeu_pd(py.add(i), _mm256_sub_pd(_mm256_loadu_pd(py.add(i)), p));
                i += 4;
            }
            let r = n - i;
            if r > 0 {
                let m = _mm256_loadu_si256(MASKS.as_ptr().add(4 - r).cast());
                let p = _mm256_mul_pd(_mm256_maskload_pd(px.add(i), m), sv);
                _mm256_maskstore_pd(py.add(i), m, _mm256_sub_pd(_mm256_maskload_pd(py.add(i), m), p));
            }
        }
    }
}

#[inline(always)]
fn factorise_body<K: Kernel>(a: &mut [f64], n: usize, pivots: &mut [usize]) -> bool {
    for k in 0..n {
        let col = &a[k * n..(k + 1) * n];
        let mut p = k;
        for r in k + 1..n {
            if col[r].abs() > col[p].abs() {
                p = r;
            }
        }
        pivots[k] = p;
        if col[p] == 0.0 {
            return false;
        }
        if p != k {
            for c in 0..n {
                a.swap(c * n + k, c * n + p);
            }
        }
        let (left, right) = a[..n * n].split_at_mut((k + 1) * n);
        let colk = &mut left[k * n..];
        let inv = 1.0 / colk[k];
        colk[k] = inv;
        for v in &mut colk[k + 1..] {
            *v *= inv;
        }
        let l = &colk[k + 1..];
        for cj in right.chunks_exact_mut(n) {
            let u = cj[k];
            if u != 0.0 {
                K::sub_scaled(&mut cj[k + 1..], l, u);
            }
        }
    }
    true
}

#[inline(always)]
fn solve_body<K: Kernel>(lu: &[f64], pivots: &[usize], x: &mut [f64]) {
    let n = x.len();
    for k in 0..n {
        x.swap(k, pivots[k]);
    }
    for k in 0..n {
        let v = x[k];
        if v != 0.0 {
            K::sub_scaled(&mut x[k + 1..], &lu[k * n + k + 1..(k + 1) * n], v);
        }
    }
    for k in (0..n).rev() {
        x[k] *= lu[k * n + k];
        let v = x[k];
        if v != 0.0 {
            let (head, _) = x.split_at_mut(k);
            K::sub_scaled(head, &lu[k * n..k * n + k], v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 37 × 37 matrix with a zero leading entry (so the first column must pivot) and some
    /// zero entries: A·x for a known x, solved back to 1e-12; and the AVX2 form, where the
    /// machine has it, gives the portable form's bits.
    #[test]
    fn solves_and_both_forms_agree_bit_for_bit() {
        let n = 37;
        let mut a = vec![0.0; n * n];
        for c in 0..n {
            for r in 0..n {
                let v = ((r * 7 + c * 13) % 17) as f64 - 8.0 + if r == c { 30.0 } else { 0.0 };
                a[c * n + r] = if (r + 2 * c) % 5 == 0 { 0.0 } else { v / 10.0 };
            }
        }
        a[0] = 0.0;
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin() + 0.1).collect();
        let mut b = vec![0.0; n];
        for c in 0..n {
            for r in 0..n {
                b[r] += a[c * n + r] * x[c];
            }
        }
        let (mut f, mut p) = (a.clone(), vec![0; n]);
        assert!(factorise(&mut f, n, &mut p));
        assert_ne!(p[0], 0, "the zero leading entry pivots");
        let mut y = b.clone();
        solve(&f, &p, &mut y);
        for (u, v) in y.iter().zip(&x) {
            assert!((u - v).abs() < 1e-12, "{u} against {v}");
        }
        let (mut g, mut q) = (a.clone(), vec![0; n]);
        assert!(factorise_body::<Portable>(&mut g, n, &mut q));
        let mut z = b.clone();
        solve_body::<Portable>(&g, &q, &mut z);
        assert_eq!(p, q);
        assert!(f.iter().zip(&g).all(|(u, v)| u.to_bits() == v.to_bits()));
        assert!(y.iter().zip(&z).all(|(u, v)| u.to_bits() == v.to_bits()));
    }

    /// A singular matrix (a zero column) is refused.
    #[test]
    fn singular_is_refused() {
        let mut a = vec![1.0, 2.0, 0.0, 0.0];
        assert!(!factorise(&mut a, 2, &mut [0, 0]));
    }
}
