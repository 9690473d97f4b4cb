//! Study designs: how the cases cover the parameters.
//!
//! A design is a list of blocks whose rows are crossed (the full factorial of blocks, the
//! last block varying fastest): a grid over weight × sink rate crossed with a Monte Carlo
//! block over C_d and friction is two blocks. Each block gives, for each of its parameters
//! and each of its rows, a [`Sample`]: a level of the parameter's value list, an explicit
//! value, or a uniform u ∈ (0, 1) that the parameter's distribution turns into a value.
//!
//! Reproducibility: every uniform is a pure function of (seed, case id, parameter) for Monte
//! Carlo blocks (ChaCha8 with the case id as stream and the parameter as word position),
//! and of (seed, block, row, parameter) for the blocks that must be built whole (Latin
//! hypercube, Sobol', Saltelli), which are generated up front, so any case can be
//! recomputed alone — for a shard, a resume, or a re-run of the critical case.
//!
//! What this means for crossed designs: a Monte Carlo block crossed with a grid draws fresh
//! values in every grid cell (its uniforms follow the case id), while Latin hypercube and
//! Sobol' rows repeat the same points in every cell (they follow the block row). A Monte
//! Carlo block with `common_random_numbers = true` follows its row instead: every grid cell
//! then sees the same sample — common random numbers, so differences between cells are
//! not blurred by sampling noise.

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

/// One parameter's value in one block row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sample {
    /// Index into the parameter's `values` or `files`.
    Level(usize),
    /// An explicit number (list designs).
    Value(f64),
    /// A uniform for the parameter's distribution.
    Unit(f64),
}

/// The kinds of block.
#[derive(Debug, Clone, PartialEq)]
pub enum BlockKind {
    /// Full factorial over the parameters' levels; the last parameter varies fastest.
    Grid {
        levels: Vec<usize>,
    },
    /// Explicit rows.
    List {
        rows: Vec<Vec<Sample>>,
    },
    /// Independent uniforms per case, or with `common` per block row (common random
    /// numbers across the cells of the blocks it is crossed with).
    MonteCarlo {
        samples: usize,
        common: bool,
    },
    LatinHypercube {
        samples: usize,
        maximin: bool,
    },
    Sobol {
        samples: usize,
    },
    /// Saltelli's scheme for Sobol' indices from N base samples: rows are A (N), B (N),
    /// then A with column i taken from B (N each, i = 1..d): N·(d + 2) rows.
    Saltelli {
        base_samples: usize,
    },
}

/// A block with its parameter indices and, for built-up-front kinds, its uniforms.
#[derive(Debug, Clone)]
pub struct Block {
    pub kind: BlockKind,
    /// Indices of the study parameters this block sets.
    pub params: Vec<usize>,
    /// Row-major uniforms (rows × params) for LHS, Sobol' and Saltelli.
    units: Vec<f64>,
}

/// Uniform in (0, 1) from 64 random bits: (k + ½)·2⁻⁵³ for the top 53 bits, never 0 or 1.
#[inline]
pub fn unit_from_bits(x: u64) -> f64 {
    ((x >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

/// The Monte Carlo uniform of (seed, case id, parameter).
pub fn mc_uniform(seed: u64, case: u64, param: usize) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(case);
    rng.set_word_pos(2 * param as u128);
    unit_from_bits(rng.next_u64())
}

fn block_rng(seed: u64, block: usize, purpose: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5DEE_CE66_D1CE_4E5B);
    rng.set_stream(((block as u64) << 32) | purpose);
    rng
}

/// `n` points of the `dim`-dimensional Sobol' sequence (Joe & Kuo direction numbers),
/// skipping the origin, whose quantiles are infinite for unbounded distributions.
pub fn sobol_points(n: usize, dim: usize) -> Vec<Vec<f64>> {
    let params = sobol::params::JoeKuoD6::standard();
    sobol::Sobol::<f64>::new(dim, &params).skip(1).take(n).collect()
}

/// A Latin hypercube: in each dimension the n rows fall one in each of n equal strata,
/// in an independent random order, at a random point inside the stratum.
fn latin_hypercube(rng: &mut ChaCha8Rng, n: usize, d: usize) -> Vec<f64> {
    let mut u = vec![0.0; n * d];
    for j in 0..d {
        let mut perm: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let k = (rng.next_u64() % (i as u64 + 1)) as usize;
            perm.swap(i, k);
        }
        for i in 0..n {
            u[i * d + j] = (perm[i] as f64 + unit_from_bits(rng.next_u64())) / n as f64;
        }
    }
    u
}

fn min_distance(u: &[f64], n: usize, d: usize) -> f64 {
    let mut best = f64::INFINITY;
    for a in 0..n {
        for b in a + 1..n {
            let s: f64 = (0..d).map(|j| (u[a * d + j] - u[b * d + j]).powi(2)).sum();
            best = best.min(s);
        }
    }
    best.sqrt()
}

/// Candidates tried by the maximin Latin hypercube.
const MAXIMIN_CANDIDATES: usize = 32;
/// Largest sample count for which maximin search is done (it is O(n²) per candidate).
pub const MAXIMIN_LIMIT: usize = 4000;

impl Block {
    /// Builds the block; `seed` and `index` fix its uniforms.
    pub fn new(kind: BlockKind, params: Vec<usize>, seed: u64, index: usize) -> Self {
        let d = params.len();
        let units = match &kind {
            BlockKind::LatinHypercube { samples, maximin } => {
                let mut rng = block_rng(seed, index, 1);
                if *maximin && *samples <= MAXIMIN_LIMIT && *samples > 1 {
                    let mut best = latin_hypercube(&mut rng, *samples, d);
                    let mut best_d = min_distance(&best, *samples, d);
                    for _ in 1..MAXIMIN_CANDIDATES {
                        let c = latin_hypercube(&mut rng, *samples, d);
                        let cd = min_distance(&c, *samples, d);
                        if cd > best_d {
                            best = c;
                            best_d = cd;
                        }
                    }
                    best
                } else {
                    latin_hypercube(&mut rng, *samples, d)
                }
            }
            BlockKind::Sobol { samples } => sobol_points(*samples, d).into_iter().flatten().collect(),
            BlockKind::Saltelli { base_samples } => {
                let n = *base_samples;
                let pts = sobol_points(n, 2 * d);
                let mut u = Vec::with_capacity(n * (d + 2) * d);
                for p in &pts {
                    u.extend_from_slice(&p[..d]);
                }
                for p in &pts {
                    u.extend_from_slice(&p[d..]);
                }
                for i in 0..d {
                    for p in &pts {
                        for j in 0..d {
                            u.push(if j == i { p[d + j] } else { p[j] });
                        }
                    }
                }
                u
            }
            _ => Vec::new(),
        };
        Self { kind, params, units }
    }

    /// The block's kind as written in study files.
    pub fn kind_name(&self) -> &'static str {
        match self.kind {
            BlockKind::Grid { .. } => "grid",
            BlockKind::List { .. } => "list",
            BlockKind::MonteCarlo { .. } => "monte_carlo",
            BlockKind::LatinHypercube { .. } => "latin_hypercube",
            BlockKind::Sobol { .. } => "sobol",
            BlockKind::Saltelli { .. } => "saltelli",
        }
    }

    /// Rows in the block.
    pub fn rows(&self) -> usize {
        match &self.kind {
            BlockKind::Grid { levels } => levels.iter().product(),
            BlockKind::List { rows } => rows.len(),
            BlockKind::MonteCarlo { samples, .. } | BlockKind::LatinHypercube { samples, .. } | BlockKind::Sobol { samples } => *samples,
            BlockKind::Saltelli { base_samples } => base_samples * (self.params.len() + 2),
        }
    }

    /// The sample of the block's k-th parameter in row `row` of case `case`.
    pub fn sample(&self, row: usize, k: usize, case: u64, seed: u64) -> Sample {
        let d = self.params.len();
        match &self.kind {
            BlockKind::Grid { levels } => {
                let stride: usize = levels[k + 1..].iter().product();
                Sample::Level((row / stride) % levels[k])
            }
            BlockKind::List { rows } => rows[row][k],
            BlockKind::MonteCarlo { common: false, .. } => Sample::Unit(mc_uniform(seed, case, self.params[k])),
            // Keyed by row, on streams no case id reaches.
            BlockKind::MonteCarlo { common: true, .. } => Sample::Unit(mc_uniform(seed, (1 << 63) | row as u64, self.params[k])),
            _ => Sample::Unit(self.units[row * d + k]),
        }
    }
}

/// A crossed design: case id ↔ one row of each block.
#[derive(Debug, Clone)]
pub struct Design {
    pub blocks: Vec<Block>,
}

impl Design {
    pub fn cases(&self) -> u64 {
        self.blocks.iter().map(|b| b.rows() as u64).product()
    }

    /// The row of each block for case `case` (mixed radix, last block fastest).
    pub fn rows_of(&self, case: u64) -> Vec<usize> {
        let mut rest = case;
        let mut rows = vec![0; self.blocks.len()];
        for (i, b) in self.blocks.iter().enumerate().rev() {
            let n = b.rows() as u64;
            rows[i] = (rest % n) as usize;
            rest /= n;
        }
        rows
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A Monte Carlo block crossed with a grid draws fresh values in every cell; with
    /// common random numbers every cell sees the same values row by row.
    #[test]
    fn common_random_numbers_repeat_across_cells() {
        for common in [false, true] {
            let d = Design {
                blocks: vec![
                    Block::new(BlockKind::Grid { levels: vec![3] }, vec![0], 1, 0),
                    Block::new(BlockKind::MonteCarlo { samples: 4, common }, vec![1], 1, 1),
                ],
            };
            let value = |case: u64| {
                let rows = d.rows_of(case);
                d.blocks[1].sample(rows[1], 0, case, 42)
            };
            // Cases 1 and 5 are MC row 1 in grid cells 0 and 1.
            assert_eq!(value(1) == value(5), common, "common = {common}");
            assert_ne!(value(1), value(2));
        }
    }

    /// Grid count and ordering: 2 × 3 levels, last varying fastest.
    #[test]
    fn grid_counts_and_orders() {
        let b = Block::new(BlockKind::Grid { levels: vec![2, 3] }, vec![0, 1], 1, 0);
        assert_eq!(b.rows(), 6);
        let rows: Vec<(Sample, Sample)> = (0..6).map(|r| (b.sample(r, 0, 0, 1), b.sample(r, 1, 0, 1))).collect();
        assert_eq!(rows[0], (Sample::Level(0), Sample::Level(0)));
        assert_eq!(rows[1], (Sample::Level(0), Sample::Level(1)));
        assert_eq!(rows[3], (Sample::Level(1), Sample::Level(0)));
        assert_eq!(rows[5], (Sample::Level(1), Sample::Level(2)));
    }

    /// A crossed design enumerates every combination once.
    #[test]
    fn crossed_design_decomposes_case_ids() {
        let d = Design {
            blocks: vec![
                Block::new(BlockKind::Grid { levels: vec![2, 3] }, vec![0, 1], 1, 0),
                Block::new(BlockKind::MonteCarlo { samples: 4, common: false }, vec![2], 1, 1),
            ],
        };
        assert_eq!(d.cases(), 24);
        let mut seen = std::collections::HashSet::new();
        for c in 0..24 {
            assert!(seen.insert(d.rows_of(c)));
        }
        assert_eq!(d.rows_of(5), vec![1, 1]);
    }

    /// Latin hypercube stratification: in each dimension, exactly one point per stratum;
    /// maximin spreads the points at least as well as a plain draw.
    #[test]
    fn latin_hypercube_is_stratified() {
        for maximin in [false, true] {
            let n = 50;
            let b = Block::new(BlockKind::LatinHypercube { samples: n, maximin }, vec![0, 1, 2], 42, 0);
            for k in 0..3 {
                let mut strata: Vec<usize> = (0..n)
                    .map(|r| match b.sample(r, k, 0, 42) {
                        Sample::Unit(u) => (u * n as f64) as usize,
                        _ => unreachable!(),
                    })
                    .collect();
                strata.sort();
                assert_eq!(strata, (0..n).collect::<Vec<_>>());
            }
        }
        let plain = Block::new(BlockKind::LatinHypercube { samples: 30, maximin: false }, vec![0, 1], 7, 0);
        let mm = Block::new(BlockKind::LatinHypercube { samples: 30, maximin: true }, vec![0, 1], 7, 0);
        assert!(min_distance(&mm.units, 30, 2) >= min_distance(&plain.units, 30, 2));
    }

    /// The first points of the 2-D Sobol' sequence with Joe–Kuo direction numbers, as
    /// published (e.g. SciPy's unscrambled `qmc.Sobol(d=2)`, after the origin).
    #[test]
    fn sobol_matches_published_first_points() {
        let p = sobol_points(7, 2);
        let expect = [[0.5, 0.5], [0.75, 0.25], [0.25, 0.75], [0.375, 0.375], [0.875, 0.875], [0.625, 0.125], [0.125, 0.625]];
        for (a, e) in p.iter().zip(expect.iter()) {
            assert_eq!(a.as_slice(), e.as_slice());
        }
    }

    /// Monte Carlo uniforms are pure functions of (seed, case, parameter), distinct across
    /// all three, and uniform: mean ½ and variance 1/12 over many cases.
    #[test]
    fn monte_carlo_uniforms_are_counter_based() {
        assert_eq!(mc_uniform(9, 1234, 2), mc_uniform(9, 1234, 2));
        assert_ne!(mc_uniform(9, 1234, 2), mc_uniform(9, 1235, 2));
        assert_ne!(mc_uniform(9, 1234, 2), mc_uniform(9, 1234, 3));
        assert_ne!(mc_uniform(9, 1234, 2), mc_uniform(10, 1234, 2));
        let n = 100_000;
        let us: Vec<f64> = (0..n).map(|c| mc_uniform(1, c, 0)).collect();
        let m = us.iter().sum::<f64>() / n as f64;
        let v = us.iter().map(|u| (u - m).powi(2)).sum::<f64>() / n as f64;
        assert!((m - 0.5).abs() < 5e-3 && (v - 1.0 / 12.0).abs() < 2e-3, "{m} {v}");
    }

    /// Saltelli's rows: A, B, then AB_i equal to A except column i from B.
    #[test]
    fn saltelli_layout() {
        let n = 8;
        let b = Block::new(BlockKind::Saltelli { base_samples: n }, vec![0, 1, 2], 1, 0);
        assert_eq!(b.rows(), n * 5);
        let u = |r: usize, k: usize| match b.sample(r, k, 0, 1) {
            Sample::Unit(u) => u,
            _ => unreachable!(),
        };
        for j in 0..n {
            for i in 0..3 {
                let ab = 2 * n + i * n + j;
                for k in 0..3 {
                    assert_eq!(u(ab, k), if k == i { u(n + j, k) } else { u(j, k) });
                }
            }
        }
    }
}
