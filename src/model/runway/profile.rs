//! Runway profiles beyond the analytic features: a measured profile read from CSV (one
//! elevation track per gear line, interpolated across), and a random profile generated
//! from a roughness PSD with a seed. Both are tabulated once, when the configuration is
//! read, and evaluated in the step loop by cubic Hermite interpolation, so the elevation
//! and its slope are continuous.
//!
//! Random profile: the one-sided displacement PSD G(n) = G₀·(n/n₀)^(−w) in spatial
//! frequency n (cycles/m) — the form of ISO 8608, whose road classes A, B, C, D have
//! G₀ = 16, 64, 256 and 1024·10⁻⁶ m³ at n₀ = 0.1 cycles/m with w = 2 — between
//! `shortest_wavelength` and `longest_wavelength`. The profile is the harmonic
//! superposition h(x) = Σ_k A_k·cos(2π·n_k·x + φ_k), n_k = k/L the harmonics of the
//! profile's length L, A_k = √(2·G(n_k)·Δn) with Δn = 1/L, and phases φ_k uniform in
//! [0, 2π) from a ChaCha8 generator seeded with `seed` (the same seed gives the same bits
//! on any machine). It is summed on a grid of 2^m points by an inverse FFT, with its slope
//! from the same spectrum, and repeats after L (the `length` rounded up to the grid).

use std::f64::consts::TAU;
use std::path::Path;
use std::sync::Arc;

use rand_chacha::rand_core::{RngCore, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::model::Checks;

/// A profile generated from a displacement PSD.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomProfile {
    /// G₀: the PSD at the reference spatial frequency (m³, i.e. m²/(cycle/m)).
    pub psd_at_reference: f64,
    /// n₀ (cycles/m).
    #[serde(default = "reference_frequency")]
    pub reference_frequency: f64,
    /// w, the PSD's slope on log–log axes (–).
    #[serde(default = "waviness")]
    pub waviness: f64,
    /// The band generated (m of wavelength).
    #[serde(default = "shortest")]
    pub shortest_wavelength: f64,
    #[serde(default = "longest")]
    pub longest_wavelength: f64,
    /// Length before the profile repeats (m), from x = 0.
    #[serde(default = "length")]
    pub length: f64,
    pub seed: u64,
}

fn reference_frequency() -> f64 {
    0.1
}
fn waviness() -> f64 {
    2.0
}
fn shortest() -> f64 {
    0.5
}
fn longest() -> f64 {
    100.0
}
fn length() -> f64 {
    4000.0
}

/// A measured profile: a CSV of distance against one or more elevation tracks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasuredProfile {
    /// The CSV file, relative to the runway file: a header row, then rows of distance (m,
    /// increasing) and elevations (m).
    pub file: String,
    /// The tracks: each CSV column's lateral position (m, positive right of the centreline).
    /// Between tracks the elevation is interpolated linearly across, outside them held.
    /// Empty: the one elevation column serves every gear line.
    #[serde(default)]
    pub tracks: Vec<Track>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Track {
    /// The CSV column's header.
    pub column: String,
    /// Its lateral position (m).
    pub y: f64,
}

/// Samples of one track: elevation and slope at distances, cubic Hermite between them.
#[derive(Debug, Clone, PartialEq)]
pub struct Samples {
    x: Vec<f64>,
    h: Vec<f64>,
    /// Each cell's Hermite cubic h = c₀ + c₁τ + c₂τ² + c₃τ³ in τ = (x − x_i)/(x_{i+1} − x_i),
    /// built once; a periodic profile's last cell closes the period back to x₀.
    cells: Vec<[f64; 4]>,
    /// For a periodic grid of 2^m points from 0 (a random profile), 1/dx: the step loop
    /// finds its cell by a floor and a mask instead of a floating-point remainder.
    periodic: Option<f64>,
}

impl Samples {
    /// A measured track (held level beyond its ends) or, with `periodic` = 1/dx, a random
    /// profile's 2^m-point grid from 0 that repeats after it; `dh` is the slope at each
    /// sample, kept in the cells (c₁ = dx·dh).
    fn new(x: Vec<f64>, h: Vec<f64>, dh: Vec<f64>, periodic: Option<f64>) -> Self {
        let n = x.len();
        let cell = |i: usize, j: usize, dx: f64| {
            let (h0, h1, d0, d1) = (h[i], h[j], dx * dh[i], dx * dh[j]);
            [h0, d0, 3.0 * (h1 - h0) - 2.0 * d0 - d1, 2.0 * (h0 - h1) + d0 + d1]
        };
        let cells = match periodic {
            Some(inv) => {
                debug_assert!(n.is_power_of_two() && x[0] == 0.0);
                (0..n).map(|i| cell(i, (i + 1) % n, 1.0 / inv)).collect()
            }
            None => (0..n - 1).map(|i| cell(i, i + 1, x[i + 1] - x[i])).collect(),
        };
        Self { x, h, cells, periodic }
    }

    /// Elevation and slope at x; held level beyond a measured profile's ends.
    #[inline]
    pub fn eval(&self, x: f64) -> (f64, f64) {
        let (i, tau, inv) = match self.periodic {
            Some(inv) => {
                let u = x * inv;
                let k = u.floor();
                // Two's complement: the mask is the remainder by 2^m for negative cells too.
                ((k as i64 as usize) & (self.cells.len() - 1), u - k, inv)
            }
            None => {
                let n = self.x.len();
                if x <= self.x[0] {
                    return (self.h[0], 0.0);
                }
                if x >= self.x[n - 1] {
                    return (self.h[n - 1], 0.0);
                }
                let i = self.x.partition_point(|&v| v <= x).clamp(1, n - 1) - 1;
                let inv = 1.0 / (self.x[i + 1] - self.x[i]);
                (i, (x - self.x[i]) * inv, inv)
            }
        };
        let [c0, c1, c2, c3] = self.cells[i];
        (c0 + tau * (c1 + tau * (c2 + tau * c3)), (c1 + tau * (2.0 * c2 + 3.0 * tau * c3)) * inv)
    }
}

/// A built profile: tracks at lateral positions (one track: everywhere).
#[derive(Debug, Clone, PartialEq)]
pub struct BuiltProfile {
    pub tracks: Vec<(f64, Samples)>,
}

impl BuiltProfile {
    /// Elevation and its slopes along and across (m, –, –) at (x, y).
    #[inline]
    pub fn eval(&self, x: f64, y: f64) -> (f64, f64, f64) {
        let t = &self.tracks;
        if t.len() == 1 || y <= t[0].0 {
            let (h, dh) = t[0].1.eval(x);
            return (h, dh, 0.0);
        }
        let k = t.partition_point(|(ty, _)| *ty <= y);
        if k >= t.len() {
            let (h, dh) = t[t.len() - 1].1.eval(x);
            return (h, dh, 0.0);
        }
        let ((y0, s0), (y1, s1)) = (&t[k - 1], &t[k]);
        let r = (y - y0) / (y1 - y0);
        let ((h0, d0), (h1, d1)) = (s0.eval(x), s1.eval(x));
        (h0 + r * (h1 - h0), d0 + r * (d1 - d0), (h1 - h0) / (y1 - y0))
    }
}

impl RandomProfile {
    pub fn check(&self, c: &mut Checks, at: &str) {
        c.positive(&format!("{at}.psd_at_reference"), self.psd_at_reference);
        c.positive(&format!("{at}.reference_frequency"), self.reference_frequency);
        c.in_range(&format!("{at}.waviness"), self.waviness, 0.0, 5.0);
        c.positive(&format!("{at}.shortest_wavelength"), self.shortest_wavelength);
        c.rule(
            self.longest_wavelength > self.shortest_wavelength && self.longest_wavelength <= self.length,
            &format!("{at}.longest_wavelength"),
            self.longest_wavelength,
            "must exceed the shortest wavelength and be at most the profile's length",
        );
        c.rule(
            self.length / self.shortest_wavelength * 8.0 <= (1u64 << 24) as f64,
            &format!("{at}.length"),
            self.length,
            "is too long for its shortest wavelength: the grid (8 points a shortest wave) would pass 2^24 points",
        );
    }

    /// G(n) (m³).
    pub fn psd(&self, n: f64) -> f64 {
        self.psd_at_reference * (n / self.reference_frequency).powf(-self.waviness)
    }

    /// The grid's size 2^m (at least 8 points a shortest wave over at least `length`) and
    /// the profile's period L.
    pub fn grid(&self) -> (usize, f64) {
        let n = ((self.length / self.shortest_wavelength * 8.0).ceil() as usize).next_power_of_two();
        let dx = self.shortest_wavelength / 8.0;
        (n, n as f64 * dx)
    }

    /// The harmonics k (of 1/L) in the band, their amplitudes A_k and phases φ_k.
    pub fn components(&self) -> Vec<(usize, f64, f64)> {
        let (n, period) = self.grid();
        let dn = 1.0 / period;
        let (lo, hi) = ((period / self.longest_wavelength).ceil() as usize, (period / self.shortest_wavelength).floor() as usize);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(self.seed);
        (lo.max(1)..=hi.min(n / 2 - 1))
            .map(|k| {
                let phase = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * TAU;
                (k, (2.0 * self.psd(k as f64 * dn) * dn).sqrt(), phase)
            })
            .collect()
    }

    /// The profile sampled on its grid, with its slope.
    pub fn build(&self) -> Samples {
        let (n, period) = self.grid();
        let mut re = vec![0.0; n];
        let mut im = vec![0.0; n];
        // h_j = Σ A_k cos(2π k j/N + φ_k) = Re Σ (A_k e^{iφ_k}) e^{2πi k j/N}, and the
        // slope's spectrum is the same times 2πi·k/L. Both are real: as the inverse DFTs of
        // the Hermitian spectra H_k = A_k e^{iφ_k}/2, H_{N−k} = conj(H_k) (and D_k likewise),
        // one inverse DFT of H + i·D gives the elevation as its real part and the slope as
        // its imaginary part — half the work of one transform each.
        for (k, a, phi) in self.components() {
            let (s, c) = phi.sin_cos();
            let (hr, hi) = (0.5 * a * c, 0.5 * a * s);
            let w = TAU * k as f64 / period;
            let (dr, di) = (-w * hi, w * hr);
            // Z_k = H_k + i·D_k and Z_{N−k} = conj(H_k) + i·conj(D_k); k < N/2, so the two
            // never meet.
            re[k] = hr - di;
            im[k] = hi + dr;
            re[n - k] = hr + di;
            im[n - k] = dr - hi;
        }
        inverse_fft(&mut re, &mut im);
        let (elevation, slope) = (re, im);
        let dx = period / n as f64;
        Samples::new((0..n).map(|j| j as f64 * dx).collect(), elevation, slope, Some(1.0 / dx))
    }
}

/// In-place unnormalised inverse DFT, x_j = Σ_k X_k·e^{2πi·jk/N}, N a power of two
/// (iterative radix-2 Cooley–Tukey).
pub fn inverse_fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    assert!(n.is_power_of_two() && im.len() == n);
    let bits = n.trailing_zeros();
    for i in 0..n {
        let j = i.reverse_bits() >> (usize::BITS - bits);
        if j > i {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    // The twiddles e^{2πi·k/N}, k < N/2, once: a pass of length `len` takes every
    // (N/len)-th (a sine and cosine per butterfly took most of a 2^16-point profile's build).
    let twiddles: Vec<(f64, f64)> = (0..n / 2).map(|k| (TAU * k as f64 / n as f64).sin_cos()).collect();
    let mut len = 2;
    while len <= n {
        let stride = n / len;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (s, c) = twiddles[k * stride];
                let (a, b) = (start + k, start + k + len / 2);
                let (tr, ti) = (re[b] * c - im[b] * s, re[b] * s + im[b] * c);
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
            }
        }
        len <<= 1;
    }
}

impl MeasuredProfile {
    /// Whether the profile is the same either side of the centreline: one track, which
    /// every gear line reads, or each track's column also at its mirrored lateral position
    /// (a track on the centreline mirrors itself). Only then can a symmetric aircraft roll
    /// over it without rolling.
    pub fn is_symmetric(&self) -> bool {
        self.tracks.len() <= 1 || self.tracks.iter().all(|t| self.tracks.iter().any(|m| m.column == t.column && m.y == -t.y))
    }

    /// Tabulates the CSV's `text` (read by the configuration from `path`, which the errors
    /// name with the row or column and the rule).
    pub fn parse(&self, text: &str, path: &Path) -> Result<BuiltProfile, (String, String, String)> {
        let at = |row: usize| format!("{} row {row}", path.display());
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let Some((_, header)) = lines.next() else {
            return Err(("measured.file".into(), path.display().to_string(), "has no header row".into()));
        };
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        if names.len() < 2 {
            return Err((
                "measured.file".into(),
                path.display().to_string(),
                format!("header `{header}` must name the distance and at least one elevation column"),
            ));
        }
        let mut cols: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
        for (i, line) in lines {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != names.len() {
                return Err((at(i + 1), line.to_string(), format!("has {} values for {} columns", cells.len(), names.len())));
            }
            for (c, cell) in cells.iter().enumerate() {
                let v: f64 = cell.parse().map_err(|_| (at(i + 1), cell.to_string(), format!("column `{}` must be a number", names[c])))?;
                if !v.is_finite() {
                    return Err((at(i + 1), cell.to_string(), format!("column `{}` must be finite", names[c])));
                }
                cols[c].push(v);
            }
            let x = &cols[0];
            if x.len() > 1 && x[x.len() - 1] <= x[x.len() - 2] {
                return Err((at(i + 1), x[x.len() - 1].to_string(), format!("the distance (column `{}`) must increase", names[0])));
            }
        }
        if cols[0].len() < 2 {
            return Err(("measured.file".into(), path.display().to_string(), "needs at least two rows".into()));
        }
        let x = cols[0].clone();
        let samples = |h: &Vec<f64>| {
            // Slopes: centred divided differences (one-sided at the ends) — a
            // Catmull–Rom-type spline through the points.
            let n = x.len();
            let dh = (0..n)
                .map(|i| {
                    let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                    (h[b] - h[a]) / (x[b] - x[a])
                })
                .collect();
            Samples::new(x.clone(), h.clone(), dh, None)
        };
        let tracks = if self.tracks.is_empty() {
            if names.len() != 2 {
                return Err((
                    "measured.tracks".into(),
                    format!("{} elevation columns", names.len() - 1),
                    "must give each column's lateral position when the file has more than one".into(),
                ));
            }
            vec![(0.0, samples(&cols[1]))]
        } else {
            let mut t = Vec::new();
            for (i, tr) in self.tracks.iter().enumerate() {
                let Some(c) = names.iter().skip(1).position(|n| *n == tr.column) else {
                    return Err((
                        format!("measured.tracks[{i}].column"),
                        format!("\"{}\"", tr.column),
                        format!("is not a column of {} (columns: {})", path.display(), names[1..].join(", ")),
                    ));
                };
                t.push((tr.y, samples(&cols[c + 1])));
            }
            t.sort_by(|a, b| a.0.total_cmp(&b.0));
            if t.windows(2).any(|w| w[0].0 == w[1].0) {
                return Err((
                    "measured.tracks".into(),
                    format!("{:?}", t.iter().map(|x| x.0).collect::<Vec<_>>()),
                    "two tracks at one lateral position".into(),
                ));
            }
            t
        };
        Ok(BuiltProfile { tracks })
    }
}

/// The random profile as a one-track built profile.
pub fn random_built(r: &RandomProfile) -> Arc<BuiltProfile> {
    Arc::new(r.built())
}

impl RandomProfile {
    /// The profile as a one-track built profile (the same everywhere across).
    pub fn built(&self) -> BuiltProfile {
        BuiltProfile { tracks: vec![(0.0, self.build())] }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A measured profile is the same either side of the centreline with one track (every
    /// gear line reads it, wherever it lies) or with each column at ±y (one on the
    /// centreline mirrors itself), and not with a column at y alone or two columns at ±y.
    #[test]
    fn measured_profile_symmetry() {
        let m = |tracks: &[(&str, f64)]| MeasuredProfile {
            file: "p.csv".into(),
            tracks: tracks.iter().map(|&(c, y)| Track { column: c.into(), y }).collect(),
        };
        assert!(m(&[]).is_symmetric());
        assert!(m(&[("a", 3.0)]).is_symmetric());
        assert!(m(&[("a", -3.0), ("b", 0.0), ("a", 3.0)]).is_symmetric());
        assert!(!m(&[("a", -3.0), ("b", 3.0)]).is_symmetric());
        assert!(!m(&[("a", -3.0), ("a", 2.0)]).is_symmetric());
        assert!(!m(&[("a", -3.0), ("b", 0.0)]).is_symmetric());
    }

    /// The FFT against the direct sum Σ X_k e^{2πi jk/N} on 64 points.
    #[test]
    fn inverse_fft_is_the_direct_sum() {
        let n = 64;
        let (re0, im0): (Vec<f64>, Vec<f64>) = (0..n).map(|k| (((k * 7) % 13) as f64 - 6.0, ((k * 5) % 11) as f64 - 5.0)).unzip();
        let (mut re, mut im) = (re0.clone(), im0.clone());
        inverse_fft(&mut re, &mut im);
        for j in 0..n {
            let (mut sr, mut si) = (0.0, 0.0);
            for k in 0..n {
                let (s, c) = (TAU * (j * k) as f64 / n as f64).sin_cos();
                sr += re0[k] * c - im0[k] * s;
                si += re0[k] * s + im0[k] * c;
            }
            assert!((re[j] - sr).abs() < 1e-9 && (im[j] - si).abs() < 1e-9, "{j}");
        }
    }

    /// An ISO 8608 class B profile over 2 km, seed 7 (also the component cache's tests').
    pub(crate) fn class_b() -> RandomProfile {
        RandomProfile {
            psd_at_reference: 64e-6,
            reference_frequency: 0.1,
            waviness: 2.0,
            shortest_wavelength: 0.5,
            longest_wavelength: 100.0,
            length: 2000.0,
            seed: 7,
        }
    }

    /// The generated profile has the PSD it was generated from: its periodogram over one
    /// period, |DFT_k|²·2/(N²·Δn) at each harmonic in the band, is G(n_k) to rounding — the
    /// harmonic superposition fixes each amplitude, only the phases are random — and
    /// nothing outside the band. Its variance is ∫G dn over the band (Parseval), here
    /// 64e-6·0.01·(1/0.01 − 1/2) = 6.368e-5 m² (σ = 8.0 mm, an ISO 8608 class B road) to
    /// the band's discretisation (0.2 %).
    #[test]
    fn random_profile_has_its_psd() {
        let r = class_b();
        let s = r.build();
        let (n, period) = r.grid();
        let dn = 1.0 / period;
        // Forward DFT of the samples by the inverse FFT of the conjugate.
        let (mut re, mut im) = (s.h.clone(), vec![0.0; n]);
        inverse_fft(&mut re, &mut im);
        let (lo, hi) = ((period / r.longest_wavelength).ceil() as usize, (period / r.shortest_wavelength).floor() as usize);
        for k in 1..n / 2 {
            let p = (re[k] * re[k] + im[k] * im[k]) * 2.0 / (n as f64 * n as f64 * dn);
            if (lo..=hi).contains(&k) {
                assert!((p / r.psd(k as f64 * dn) - 1.0).abs() < 1e-9, "k {k}: {p} against {}", r.psd(k as f64 * dn));
            } else {
                assert!(p < 1e-20, "k {k} outside the band: {p}");
            }
        }
        let var = s.h.iter().map(|h| h * h).sum::<f64>() / n as f64;
        let exact = 64e-6 * 0.01 * (1.0 / 0.01 - 1.0 / 2.0);
        assert!((var / exact - 1.0).abs() < 2e-3, "variance {var} against {exact}");
        // The slope is the elevation's derivative, and the interpolation is smooth.
        let e = 1e-5;
        for x in [3.3, 117.9, 1999.0] {
            let num = (s.eval(x + e).0 - s.eval(x - e).0) / (2.0 * e);
            assert!((num - s.eval(x).1).abs() < 1e-3 * s.eval(x).1.abs().max(1e-3), "{x}: {num} {}", s.eval(x).1);
        }
        // Against the direct sum of its components, between grid points.
        let x = 12.345;
        let direct: f64 = r.components().iter().map(|&(k, a, phi)| a * (TAU * k as f64 / period * x + phi).cos()).sum();
        assert!((s.eval(x).0 - direct).abs() < 2e-3 * var.sqrt(), "{} against {direct}", s.eval(x).0);
        // At the grid points the elevation and the slope (the one transform's real and
        // imaginary parts) are their components' direct sums, to roundoff.
        let dx = period / n as f64;
        let slope_rms: f64 = r.components().iter().map(|&(k, a, _)| (a * TAU * k as f64 / period).powi(2) / 2.0).sum::<f64>().sqrt();
        for j in [0, 1, 777, n / 3, n - 1] {
            let x = j as f64 * dx;
            let (h, dh): (f64, f64) = r.components().iter().fold((0.0, 0.0), |(h, dh), &(k, a, phi)| {
                let w = TAU * k as f64 / period;
                (h + a * (w * x + phi).cos(), dh - a * w * (w * x + phi).sin())
            });
            let (eh, edh) = s.eval(x);
            assert!(
                (eh - h).abs() < 1e-9 * var.sqrt() && (edh - dh).abs() < 1e-9 * slope_rms,
                "grid point {j}: ({eh}, {edh}) against ({h}, {dh})"
            );
        }
    }

    /// The random profile's look-up by floor and mask is its Hermite interpolant through
    /// the samples and slopes, written out here in the Hermite basis: the same elevation
    /// and slope to roundoff before the start, inside and several periods on (the cell
    /// found by the remainder of x by the period), and the samples at the grid points.
    #[test]
    fn periodic_look_up_is_the_hermite_interpolant() {
        let s = class_b().build();
        let (n, period) = class_b().grid();
        let dx = period / n as f64;
        // The samples' slopes, as the cells keep them (c₁ = dx·h′ᵢ).
        let dh: Vec<f64> = s.cells.iter().map(|c| c[1] / dx).collect();
        let hermite = |x: f64| {
            let r = x.rem_euclid(period);
            let i = ((r / dx) as usize).min(n - 1);
            let t = (r - i as f64 * dx) / dx;
            let j = (i + 1) % n;
            let (h0, h1, d0, d1) = (s.h[i], s.h[j], dh[i] * dx, dh[j] * dx);
            let (t2, t3) = (t * t, t * t * t);
            let h = (2.0 * t3 - 3.0 * t2 + 1.0) * h0 + (t3 - 2.0 * t2 + t) * d0 + (3.0 * t2 - 2.0 * t3) * h1 + (t3 - t2) * d1;
            let dh =
                ((6.0 * t2 - 6.0 * t) * h0 + (3.0 * t2 - 4.0 * t + 1.0) * d0 + (6.0 * t - 6.0 * t2) * h1 + (3.0 * t2 - 2.0 * t) * d1) / dx;
            (h, dh)
        };
        let scale = s.h.iter().fold(0.0f64, |a, h| a.max(h.abs()));
        let slope = dh.iter().fold(0.0f64, |a, h| a.max(h.abs()));
        for k in -2000..2000 {
            let x = k as f64 * 3.0717 + 0.37;
            for x in [x, x + period, x - 7.0 * period] {
                let (a, b) = (s.eval(x), hermite(x));
                assert!((a.0 - b.0).abs() < 1e-9 * scale && (a.1 - b.1).abs() < 1e-7 * slope, "x {x}: {a:?} against {b:?}");
            }
        }
        for j in [0, 1, 77, n - 1] {
            let (h, dh_j) = s.eval(j as f64 * dx);
            assert!((h - s.h[j]).abs() < 1e-15 * scale && (dh_j - dh[j]).abs() < 1e-12 * slope, "grid point {j}");
        }
    }

    /// The same seed gives the same bits; another seed another profile.
    #[test]
    fn random_profile_is_reproducible() {
        let a = class_b().build();
        assert_eq!(a, class_b().build());
        let b = RandomProfile { seed: 8, ..class_b() };
        assert_ne!(a.h, b.build().h);
    }

    /// A measured CSV: exact at its points, interpolated between, level beyond; two tracks
    /// at ±3 m interpolate linearly across with the cross slope their difference; bad rows
    /// are refused naming the row and the rule, and two columns without their tracks'
    /// positions are refused.
    #[test]
    fn measured_profile_reads_and_interpolates() {
        let two = "distance,left,right\n0,0,0\n1,0.01,0.03\n2,0.02,0.02\n3,0,0\n";
        let p = Path::new("p.csv");
        let m = MeasuredProfile {
            file: "p.csv".into(),
            tracks: vec![Track { column: "right".into(), y: 3.0 }, Track { column: "left".into(), y: -3.0 }],
        };
        let b = m.parse(two, p).unwrap();
        assert_eq!(b.eval(1.0, -3.0).0, 0.01);
        assert_eq!(b.eval(1.0, 3.0).0, 0.03);
        let (h, _, dy) = b.eval(1.0, 0.0);
        assert!((h - 0.02).abs() < 1e-15 && (dy - 0.02 / 6.0).abs() < 1e-15);
        assert_eq!(b.eval(-5.0, -9.0), (0.0, 0.0, 0.0));
        assert_eq!(b.eval(10.0, 9.0).0, 0.0);
        let e = MeasuredProfile { file: "bad.csv".into(), tracks: vec![] }
            .parse("distance,h\n0,0\n2,0.01\n1,0\n", Path::new("bad.csv"))
            .unwrap_err();
        assert!(e.0 == "bad.csv row 4" && e.2.contains("must increase"), "{e:?}");
        let e = MeasuredProfile { file: "p.csv".into(), tracks: vec![] }.parse(two, p).unwrap_err();
        assert!(e.0 == "measured.tracks", "{e:?}");
    }
}
