//! Look-up tables, built once at assembly and read in the step loop.
//!
//! [`Table1`] is a piecewise-linear function y(x) through user breakpoints. Evaluation
//! clamps outside the breakpoints (the end values hold) and costs no division and no
//! search: a uniform grid's segment is its index, and other breakpoints are bracketed
//! through a uniform index grid computed at construction, so a look-up is O(1) whatever
//! the table length, takes no data-dependent branch, and never allocates.
//! [`Table2`] is a bilinear function z(x, y) on a rectangular grid.

/// Why a table could not be built. The caller adds the file and field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    #[error("needs at least 2 points, has {0}")]
    TooShort(usize),
    #[error("x and y have different lengths ({0} and {1})")]
    LengthMismatch(usize, usize),
    #[error("x must increase strictly: x[{index}] = {value} does not exceed the point before it")]
    NotIncreasing { index: usize, value: f64 },
    #[error("value {value} at index {index} is not a finite number")]
    NotFinite { index: usize, value: f64 },
}

/// A piecewise-linear function through breakpoints `(x[i], y[i])`, clamped at the ends.
#[derive(Debug, Clone, PartialEq)]
pub struct Table1 {
    x: Vec<f64>,
    y: Vec<f64>,
    /// Each segment's left breakpoint, value and slope side by side (32 bytes, one cache
    /// line), so a look-up reads one line once its segment is known: a sampled gas curve
    /// of 1 024 points would otherwise spread a look-up over three arrays and miss the
    /// first-level cache in each.
    seg: Vec<Seg>,
    /// `cell[k]` is the segment that contains `x0 + k / inv_cell`, for O(1) bracketing;
    /// empty on a uniform grid, whose segment is the cell itself, and on a counted one.
    cell: Vec<u32>,
    inv_cell: f64,
    /// A short table's interior breakpoints, padded with +∞: its segment is the count of
    /// those at or below x, eight comparisons at once ([`Lookup::Count`]).
    interior: [f64; COUNT_MAX],
    /// How a look-up brackets x (see [`Lookup`]).
    lookup: Lookup,
}

/// The most interior breakpoints a table counts over instead of looking its cell up.
const COUNT_MAX: usize = 8;

/// One segment of a [`Table1`]: y = y + slope·(x' − x) from its left breakpoint x.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(32))]
struct Seg {
    x: f64,
    y: f64,
    slope: f64,
}

/// How [`Table1`] finds the segment holding x.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Lookup {
    /// Up to [`COUNT_MAX`] interior breakpoints (a tyre's load curve): count those at or
    /// below x — independent comparisons, where the cell look-up is a chain of two
    /// dependent loads.
    Count,
    /// Equally spaced breakpoints (a sampled curve): the segment is ⌊(x − x₀)/Δx⌋. Within
    /// a few units in the last place of a breakpoint it may be the neighbour, whose line
    /// meets there to roundoff.
    Uniform,
    /// Cells at most half the narrowest segment wide: a cell meets at most one
    /// breakpoint, so the segment is the cell's or the next, chosen without a branch.
    Cells,
    /// A table too irregular for the 2¹⁶-cell grid: walk forward from the cell's segment.
    CellsWalk,
}

impl Table1 {
    /// A table through the points; x must increase strictly.
    ///
    /// ```
    /// use gearsim::table::Table1;
    /// let t = Table1::new(vec![0.0, 0.22, 0.24, 0.5], vec![470e-6, 470e-6, 320e-6, 320e-6]).unwrap();
    /// assert_eq!(t.eval(0.1), 470e-6);
    /// assert!((t.eval(0.23) - 395e-6).abs() < 1e-12);
    /// assert!(Table1::new(vec![0.0, 0.0], vec![1.0, 2.0]).is_err());
    /// ```
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Result<Self, TableError> {
        if x.len() != y.len() {
            return Err(TableError::LengthMismatch(x.len(), y.len()));
        }
        if x.len() < 2 {
            return Err(TableError::TooShort(x.len()));
        }
        for (i, v) in x.iter().chain(y.iter()).enumerate() {
            if !v.is_finite() {
                return Err(TableError::NotFinite { index: i % x.len(), value: *v });
            }
        }
        for i in 1..x.len() {
            if x[i] <= x[i - 1] {
                return Err(TableError::NotIncreasing { index: i, value: x[i] });
            }
        }
        let n = x.len();
        // The last entry carries the end point, so that `seg[s + 1].x` is the right end of
        // every segment s; its slope is the last segment's.
        let seg: Vec<Seg> = (0..n)
            .map(|i| {
                let j = i.min(n - 2);
                Seg { x: x[i], y: y[i], slope: (y[j + 1] - y[j]) / (x[j + 1] - x[j]) }
            })
            .collect();
        let span = x[n - 1] - x[0];
        let mut interior = [f64::INFINITY; COUNT_MAX];
        if n - 2 <= COUNT_MAX {
            interior[..n - 2].copy_from_slice(&x[1..n - 1]);
            return Ok(Self { x, y, seg, cell: Vec::new(), inv_cell: 0.0, interior, lookup: Lookup::Count });
        }
        let uniform = (0..n).all(|i| (x[i] - (x[0] + span * i as f64 / (n - 1) as f64)).abs() <= 1e-12 * span);
        if uniform {
            let inv_cell = (n - 1) as f64 / span;
            return Ok(Self { x, y, seg, cell: Vec::new(), inv_cell, interior, lookup: Lookup::Uniform });
        }
        // A grid fine enough that each cell meets at most one breakpoint.
        let min_gap = x.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
        let wanted = (span / min_gap).ceil() * 2.0;
        let n_cells = (wanted as usize).clamp(1, 1 << 16);
        let lookup = if wanted <= (1 << 16) as f64 { Lookup::Cells } else { Lookup::CellsWalk };
        let inv_cell = n_cells as f64 / span;
        let mut cell = Vec::with_capacity(n_cells + 1);
        let mut s = 0usize;
        for k in 0..=n_cells {
            let xk = x[0] + k as f64 / inv_cell;
            while s + 2 < n && x[s + 1] <= xk {
                s += 1;
            }
            cell.push(s as u32);
        }
        Ok(Self { x, y, seg, cell, inv_cell, interior, lookup })
    }

    /// A constant function (two breakpoints, equal values).
    pub fn constant(value: f64) -> Self {
        Self::new(vec![0.0, 1.0], vec![value, value]).expect("valid constant table")
    }

    /// The grid cell holding x, for x strictly inside the breakpoints (so the index is at
    /// most the grid's 2¹⁶ cells, and its conversion through i32 is exact — and cheaper
    /// than the saturating one to usize).
    #[inline(always)]
    fn cell_of(&self, x: f64) -> usize {
        ((x - self.seg[0].x) * self.inv_cell) as i32 as usize
    }

    /// The segment holding x, for x strictly inside the breakpoints.
    #[inline(always)]
    fn segment(&self, x: f64) -> usize {
        let last = self.seg.len() - 2;
        match self.lookup {
            Lookup::Count => self.interior.iter().map(|&b| (b <= x) as usize).sum(),
            Lookup::Uniform => self.cell_of(x).min(last),
            Lookup::Cells => {
                let s = self.cell[self.cell_of(x).min(self.cell.len() - 1)] as usize;
                s + (s < last && self.seg[s + 1].x <= x) as usize
            }
            Lookup::CellsWalk => {
                let mut s = self.cell[self.cell_of(x).min(self.cell.len() - 1)] as usize;
                while s < last && self.seg[s + 1].x <= x {
                    s += 1;
                }
                s
            }
        }
    }

    /// y(x), holding the end values outside the breakpoints.
    #[inline(always)]
    pub fn eval(&self, x: f64) -> f64 {
        let n = self.seg.len();
        if x <= self.seg[0].x {
            return self.seg[0].y;
        }
        if x >= self.seg[n - 1].x {
            return self.seg[n - 1].y;
        }
        let s = &self.seg[self.segment(x)];
        s.y + s.slope * (x - s.x)
    }

    /// y(x) extrapolating the end segments linearly instead of clamping.
    #[inline(always)]
    pub fn eval_extrapolate(&self, x: f64) -> f64 {
        let n = self.seg.len();
        let s = if x <= self.seg[0].x {
            &self.seg[0]
        } else if x >= self.seg[n - 1].x {
            &self.seg[n - 1]
        } else {
            &self.seg[self.segment(x)]
        };
        s.y + s.slope * (x - s.x)
    }

    /// dy/dx of the segment containing x (the end slopes outside the breakpoints).
    #[inline]
    pub fn slope_at(&self, x: f64) -> f64 {
        let n = self.seg.len();
        if x <= self.seg[0].x {
            return self.seg[0].slope;
        }
        if x >= self.seg[n - 1].x {
            return self.seg[n - 1].slope;
        }
        self.seg[self.segment(x)].slope
    }

    pub fn x(&self) -> &[f64] {
        &self.x
    }
    pub fn y(&self) -> &[f64] {
        &self.y
    }
    pub fn is_increasing(&self) -> bool {
        self.y.windows(2).all(|w| w[1] > w[0])
    }
    pub fn is_non_decreasing(&self) -> bool {
        self.y.windows(2).all(|w| w[1] >= w[0])
    }

    /// The running integral Y(x) = ∫_{x[0]}^{x} y dx, exact for the piecewise-linear y,
    /// as a table on the same breakpoints. Between breakpoints the integral is quadratic, so
    /// [`Table1::integral_at`] evaluates it exactly from this table and `self`.
    pub fn cumulative_integral(&self) -> Vec<f64> {
        let mut acc = vec![0.0; self.x.len()];
        for i in 1..self.x.len() {
            acc[i] = acc[i - 1] + 0.5 * (self.y[i] + self.y[i - 1]) * (self.x[i] - self.x[i - 1]);
        }
        acc
    }

    /// ∫_{x[0]}^{x} y dx, exact, given `cum = self.cumulative_integral()`; below x[0] it is
    /// y[0]·(x − x[0]) and above the last point the last value holds, like [`Table1::eval`].
    pub fn integral_at(&self, cum: &[f64], x: f64) -> f64 {
        let n = self.x.len();
        if x <= self.x[0] {
            return self.y[0] * (x - self.x[0]);
        }
        if x >= self.x[n - 1] {
            return cum[n - 1] + self.y[n - 1] * (x - self.x[n - 1]);
        }
        let s = self.segment(x);
        let g = &self.seg[s];
        let dx = x - g.x;
        cum[s] + g.y * dx + 0.5 * g.slope * dx * dx
    }
}

/// A bilinear function z(x, y) on the grid `x × y`, with `z[i][j] = z(x[i], y[j])`,
/// clamped outside the grid.
#[derive(Debug, Clone)]
pub struct Table2 {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
}

impl Table2 {
    pub fn new(x: Vec<f64>, y: Vec<f64>, z: Vec<Vec<f64>>) -> Result<Self, TableError> {
        for axis in [&x, &y] {
            if axis.len() < 2 {
                return Err(TableError::TooShort(axis.len()));
            }
            for i in 1..axis.len() {
                if axis[i] <= axis[i - 1] {
                    return Err(TableError::NotIncreasing { index: i, value: axis[i] });
                }
            }
        }
        if z.len() != x.len() {
            return Err(TableError::LengthMismatch(x.len(), z.len()));
        }
        let mut flat = Vec::with_capacity(x.len() * y.len());
        for row in &z {
            if row.len() != y.len() {
                return Err(TableError::LengthMismatch(y.len(), row.len()));
            }
            for (j, v) in row.iter().enumerate() {
                if !v.is_finite() {
                    return Err(TableError::NotFinite { index: j, value: *v });
                }
            }
            flat.extend_from_slice(row);
        }
        Ok(Self { x, y, z: flat })
    }

    #[inline]
    fn bracket(axis: &[f64], v: f64) -> (usize, f64) {
        let n = axis.len();
        if v <= axis[0] {
            return (0, 0.0);
        }
        if v >= axis[n - 1] {
            return (n - 2, 1.0);
        }
        // Short axes (a handful of velocities or strokes): linear search is fastest.
        let mut i = 0;
        while axis[i + 1] <= v {
            i += 1;
        }
        (i, (v - axis[i]) / (axis[i + 1] - axis[i]))
    }

    #[inline]
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        let (i, fx) = Self::bracket(&self.x, x);
        let (j, fy) = Self::bracket(&self.y, y);
        let ny = self.y.len();
        let z00 = self.z[i * ny + j];
        let z01 = self.z[i * ny + j + 1];
        let z10 = self.z[(i + 1) * ny + j];
        let z11 = self.z[(i + 1) * ny + j + 1];
        (1.0 - fx) * ((1.0 - fy) * z00 + fy * z01) + fx * ((1.0 - fy) * z10 + fy * z11)
    }

    pub fn x(&self) -> &[f64] {
        &self.x
    }
    pub fn y(&self) -> &[f64] {
        &self.y
    }
    /// The value at grid node (i, j).
    pub fn node(&self, i: usize, j: usize) -> f64 {
        self.z[i * self.y.len() + j]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_clamps_and_extrapolates() {
        let t = Table1::new(vec![0.0, 1.0, 3.0], vec![0.0, 2.0, 0.0]).unwrap();
        assert_eq!(t.eval(-1.0), 0.0);
        assert_eq!(t.eval(0.5), 1.0);
        assert_eq!(t.eval(2.0), 1.0);
        assert_eq!(t.eval(5.0), 0.0);
        assert_eq!(t.eval_extrapolate(4.0), -1.0);
        assert_eq!(t.slope_at(2.5), -1.0);
    }

    /// The O(1) bracketing must agree with a plain search on an irregular grid.
    #[test]
    fn fast_bracketing_matches_linear_search() {
        let x: Vec<f64> = (0..50).map(|i| (i as f64).powf(1.7) * 0.01).collect();
        let y: Vec<f64> = x.iter().map(|v| v.sin()).collect();
        let t = Table1::new(x.clone(), y.clone()).unwrap();
        for k in 0..5000 {
            let q = k as f64 / 5000.0 * x[49];
            let i = x.windows(2).position(|w| q < w[1]).unwrap_or(48);
            let expect = y[i] + (y[i + 1] - y[i]) * (q - x[i]) / (x[i + 1] - x[i]);
            assert!((t.eval(q) - expect).abs() < 1e-12, "at {q}");
        }
    }

    /// A uniform grid (a sampled curve) finds its segment by its index: it must agree with
    /// a plain search everywhere, at the breakpoints themselves and beside them within
    /// roundoff; a grid with one segment 10⁶ times narrower than the span takes the
    /// walking look-up and agrees too.
    #[test]
    fn uniform_and_walking_lookups_match_linear_search() {
        let search = |x: &[f64], y: &[f64], q: f64| {
            let i = x.windows(2).position(|w| q < w[1]).unwrap_or(x.len() - 2);
            y[i] + (y[i + 1] - y[i]) * (q - x[i]) / (x[i + 1] - x[i])
        };
        let n = 1024;
        let x: Vec<f64> = (0..n).map(|i| -0.01 + 0.42 * i as f64 / (n - 1) as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| 1e5 / (0.5 - v)).collect();
        let t = Table1::new(x.clone(), y.clone()).unwrap();
        assert_eq!(t.lookup, Lookup::Uniform);
        for k in 0..20_000 {
            let q = -0.02 + 0.44 * k as f64 / 20_000.0;
            let expect = search(&x, &y, q.clamp(x[0], x[n - 1]));
            assert!((t.eval(q) - expect).abs() <= 1e-12 * expect.abs(), "at {q}: {} against {expect}", t.eval(q));
        }
        for &q in &x[1..n - 1] {
            for q in [q, q.next_up(), q.next_down()] {
                assert!((t.eval(q) - search(&x, &y, q)).abs() <= 1e-12 * y[n - 1], "at {q}");
            }
        }
        let mut x: Vec<f64> = (0..=10).map(f64::from).collect();
        x.insert(2, 1.0 + 1e-6);
        let y: Vec<f64> = x.iter().enumerate().map(|(i, v)| v + if i == 2 { 2.0 } else { 0.0 }).collect();
        let t = Table1::new(x.clone(), y.clone()).unwrap();
        assert_eq!(t.lookup, Lookup::CellsWalk);
        for k in 0..=20_000 {
            let q = 10.0 * k as f64 / 20_000.0;
            assert!((t.eval(q) - search(&x, &y, q)).abs() < 1e-9, "at {q}");
        }
        assert!((t.eval(1.0 + 0.5e-6) - (2.0 + 0.5e-6)).abs() < 1e-9, "inside the narrow segment: {}", t.eval(1.0 + 0.5e-6));
    }

    /// A short table (a tyre's load–deflection curve) counts its breakpoints: the same
    /// values as a plain search, at the breakpoints, beside them and between them.
    #[test]
    fn counted_lookup_matches_linear_search() {
        let x = vec![0.0, 0.03, 0.06, 0.106, 0.16, 0.22, 0.28];
        let y = vec![0.0, 45e3, 100e3, 204.6e3, 340e3, 480e3, 614e3];
        let t = Table1::new(x.clone(), y.clone()).unwrap();
        assert_eq!(t.lookup, Lookup::Count);
        let mut qs: Vec<f64> = (0..=2800).map(|k| k as f64 * 1e-4).collect();
        qs.extend(x.iter().flat_map(|&b| [b, b.next_up(), b.next_down()]));
        for q in qs {
            let i = x.windows(2).position(|w| q < w[1]).unwrap_or(x.len() - 2);
            let expect = if q <= 0.0 { 0.0 } else { y[i] + (y[i + 1] - y[i]) / (x[i + 1] - x[i]) * (q - x[i]) };
            assert!((t.eval(q) - expect).abs() <= 1e-9, "at {q}: {} against {expect}", t.eval(q));
        }
        assert_eq!(t.slope_at(0.1), (204.6e3 - 100e3) / 0.046);
    }

    /// The running integral of a piecewise-linear function is exact (trapezoids at nodes,
    /// a quadratic between): ∫0^2 of y = x is 2, ∫0^1.5 is 1.125.
    #[test]
    fn integral_is_exact() {
        let t = Table1::new(vec![0.0, 1.0, 2.0], vec![0.0, 1.0, 2.0]).unwrap();
        let cum = t.cumulative_integral();
        assert!((t.integral_at(&cum, 2.0) - 2.0).abs() < 1e-15);
        assert!((t.integral_at(&cum, 1.5) - 1.125).abs() < 1e-15);
        assert!((t.integral_at(&cum, 3.0) - 4.0).abs() < 1e-15);
    }

    #[test]
    fn rejects_bad_tables() {
        assert_eq!(Table1::new(vec![0.0], vec![1.0]).unwrap_err(), TableError::TooShort(1));
        assert!(matches!(Table1::new(vec![0.0, 0.0], vec![1.0, 2.0]), Err(TableError::NotIncreasing { index: 1, .. })));
        assert!(Table1::new(vec![0.0, 1.0], vec![1.0]).is_err());
        assert!(Table1::new(vec![0.0, f64::NAN], vec![1.0, 2.0]).is_err());
    }

    #[test]
    fn bilinear_reproduces_a_bilinear_function() {
        let x = vec![0.0, 1.0, 2.0];
        let y = vec![0.0, 2.0];
        let f = |a: f64, b: f64| 1.0 + 2.0 * a - b + 0.5 * a * b;
        let z = x.iter().map(|&a| y.iter().map(|&b| f(a, b)).collect()).collect();
        let t = Table2::new(x, y, z).unwrap();
        for &(a, b) in &[(0.3, 0.7), (1.5, 1.9), (0.0, 2.0)] {
            assert!((t.eval(a, b) - f(a, b)).abs() < 1e-12);
        }
        assert_eq!(t.eval(5.0, 5.0), f(2.0, 2.0));
    }
}
