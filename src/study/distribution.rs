//! Probability distributions for sampled parameters, applied to uniforms by inverse CDF so
//! every design (Monte Carlo, Latin hypercube, Sobol', Saltelli) shares one transform, and
//! the Gaussian copula that correlates inputs.
//!
//! The normal quantile is Wichura's AS 241 (PPND16, relative accuracy about 1e-16); the
//! normal CDF is Φ(x) = ½·erfc(−x/√2) with libm's erfc.

use serde::{Deserialize, Serialize};

/// A distribution as written in a study file's `distribution = { kind = ..., ... }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Distribution {
    Uniform {
        low: f64,
        high: f64,
    },
    Normal {
        mean: f64,
        sd: f64,
    },
    /// A normal truncated to [low, high].
    TruncatedNormal {
        mean: f64,
        sd: f64,
        low: f64,
        high: f64,
    },
    /// exp(N(mu, sigma)): `mu` and `sigma` are of the logarithm.
    Lognormal {
        mu: f64,
        sigma: f64,
    },
    Triangular {
        low: f64,
        mode: f64,
        high: f64,
    },
    /// Weibull with shape k and scale λ: F(x) = 1 − exp(−(x/λ)^k).
    Weibull {
        shape: f64,
        scale: f64,
    },
    /// One of the values, with optional weights (equal when omitted).
    Choice {
        values: Vec<f64>,
        #[serde(default)]
        weights: Vec<f64>,
    },
}

/// A distribution whose parameters break its rule.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{rule}")]
pub struct DistributionError {
    /// The rule broken, e.g. "normal needs sd > 0".
    pub rule: &'static str,
}

impl Distribution {
    /// Checks the parameters; the rule broken, if any.
    pub fn check(&self) -> Result<(), DistributionError> {
        let ok = |c: bool, rule: &'static str| if c { Ok(()) } else { Err(DistributionError { rule }) };
        match self {
            Distribution::Uniform { low, high } => ok(low < high, "uniform needs low < high"),
            Distribution::Normal { sd, mean } => ok(*sd > 0.0 && mean.is_finite(), "normal needs sd > 0"),
            Distribution::TruncatedNormal { sd, low, high, .. } => {
                ok(*sd > 0.0 && low < high, "truncated_normal needs sd > 0 and low < high")
            }
            Distribution::Lognormal { sigma, mu } => ok(*sigma > 0.0 && mu.is_finite(), "lognormal needs sigma > 0"),
            Distribution::Triangular { low, mode, high } => {
                ok(low <= mode && mode <= high && low < high, "triangular needs low ≤ mode ≤ high, low < high")
            }
            Distribution::Weibull { shape, scale } => ok(*shape > 0.0 && *scale > 0.0, "weibull needs shape > 0 and scale > 0"),
            Distribution::Choice { values, weights } => {
                ok(!values.is_empty(), "choice needs at least one value")?;
                ok(
                    weights.is_empty()
                        || (weights.len() == values.len() && weights.iter().all(|w| *w >= 0.0) && weights.iter().sum::<f64>() > 0.0),
                    "choice weights must match the values, be ≥ 0 and not all 0",
                )
            }
        }
    }

    /// The quantile x = F⁻¹(u) for u in (0, 1).
    pub fn quantile(&self, u: f64) -> f64 {
        let u = u.clamp(1e-300, 1.0 - 1e-16);
        match self {
            Distribution::Uniform { low, high } => low + (high - low) * u,
            Distribution::Normal { mean, sd } => mean + sd * normal_quantile(u),
            Distribution::TruncatedNormal { mean, sd, low, high } => {
                let a = normal_cdf((low - mean) / sd);
                let b = normal_cdf((high - mean) / sd);
                (mean + sd * normal_quantile(a + u * (b - a))).clamp(*low, *high)
            }
            Distribution::Lognormal { mu, sigma } => (mu + sigma * normal_quantile(u)).exp(),
            Distribution::Triangular { low, mode, high } => {
                let c = (mode - low) / (high - low);
                if u < c {
                    low + ((high - low) * (mode - low) * u).sqrt()
                } else {
                    high - ((high - low) * (high - mode) * (1.0 - u)).sqrt()
                }
            }
            Distribution::Weibull { shape, scale } => scale * (-(1.0 - u).ln()).powf(1.0 / shape),
            Distribution::Choice { values, weights } => {
                if weights.is_empty() {
                    values[((u * values.len() as f64) as usize).min(values.len() - 1)]
                } else {
                    let total: f64 = weights.iter().sum();
                    let mut acc = 0.0;
                    for (v, w) in values.iter().zip(weights) {
                        acc += w / total;
                        if u < acc {
                            return *v;
                        }
                    }
                    *values.last().unwrap()
                }
            }
        }
    }

    /// Mean and variance, for tests and `study plan`.
    pub fn moments(&self) -> (f64, f64) {
        match self {
            Distribution::Uniform { low, high } => (0.5 * (low + high), (high - low).powi(2) / 12.0),
            Distribution::Normal { mean, sd } => (*mean, sd * sd),
            Distribution::TruncatedNormal { mean, sd, low, high } => {
                let (a, b) = ((low - mean) / sd, (high - mean) / sd);
                let z = normal_cdf(b) - normal_cdf(a);
                let (pa, pb) = (normal_pdf(a), normal_pdf(b));
                let m = mean + sd * (pa - pb) / z;
                let v = sd * sd * (1.0 + (a * pa - b * pb) / z - ((pa - pb) / z).powi(2));
                (m, v)
            }
            Distribution::Lognormal { mu, sigma } => {
                ((mu + 0.5 * sigma * sigma).exp(), ((sigma * sigma).exp() - 1.0) * (2.0 * mu + sigma * sigma).exp())
            }
            Distribution::Triangular { low, mode, high } => {
                let (a, c, b) = (*low, *mode, *high);
                ((a + b + c) / 3.0, (a * a + b * b + c * c - a * b - a * c - b * c) / 18.0)
            }
            Distribution::Weibull { shape, scale } => {
                let g1 = libm::tgamma(1.0 + 1.0 / shape);
                let g2 = libm::tgamma(1.0 + 2.0 / shape);
                (scale * g1, scale * scale * (g2 - g1 * g1))
            }
            Distribution::Choice { values, weights } => {
                let w: Vec<f64> = if weights.is_empty() { vec![1.0; values.len()] } else { weights.clone() };
                let t: f64 = w.iter().sum();
                let m = values.iter().zip(&w).map(|(v, w)| v * w).sum::<f64>() / t;
                (m, values.iter().zip(&w).map(|(v, w)| w * (v - m).powi(2)).sum::<f64>() / t)
            }
        }
    }
}

pub fn normal_pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// Φ(x).
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

/// Φ⁻¹(p), Wichura's algorithm AS 241 (PPND16).
pub fn normal_quantile(p: f64) -> f64 {
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        let r = 0.180625 - q * q;
        return q
            * (((((((r * 2509.0809287301226727 + 33430.575583588128105) * r + 67265.770927008700853) * r + 45921.953931549871457) * r
                + 13731.693765509461125)
                * r
                + 1971.5909503065514427)
                * r
                + 133.14166789178437745)
                * r
                + 3.387132872796366608)
            / (((((((r * 5226.495278852545925 + 28729.085735721942674) * r + 39307.89580009271061) * r + 21213.794301586595867) * r
                + 5394.1960214247511077)
                * r
                + 687.1870074920579083)
                * r
                + 42.313330701600911252)
                * r
                + 1.0);
    }
    let mut r = if q < 0.0 { p } else { 1.0 - p };
    r = (-r.ln()).sqrt();
    let val = if r <= 5.0 {
        r -= 1.6;
        (((((((r * 7.7454501427834140764e-4 + 0.0227238449892691845833) * r + 0.24178072517745061177) * r + 1.27045825245236838258) * r
            + 3.64784832476320460504)
            * r
            + 5.7694972214606914055)
            * r
            + 4.6303378461565452959)
            * r
            + 1.42343711074968357734)
            / (((((((r * 1.05075007164441684324e-9 + 5.475938084995344946e-4) * r + 0.0151986665636164571966) * r
                + 0.14810397642748007459)
                * r
                + 0.68976733498510000455)
                * r
                + 1.6763848301838038494)
                * r
                + 2.05319162663775882187)
                * r
                + 1.0)
    } else {
        r -= 5.0;
        (((((((r * 2.01033439929228813265e-7 + 2.71155556874348757815e-5) * r + 0.0012426609473880784386) * r + 0.026532189526576123093)
            * r
            + 0.29656057182850489123)
            * r
            + 1.7848265399172913358)
            * r
            + 5.4637849111641143699)
            * r
            + 6.6579046435011037772)
            / (((((((r * 2.04426310338993978564e-15 + 1.4215117583164458887e-7) * r + 1.8463183175100546818e-5) * r
                + 7.868691311456132591e-4)
                * r
                + 0.0148753612908506148525)
                * r
                + 0.13692988092273580531)
                * r
                + 0.59983220655588793769)
                * r
                + 1.0)
    };
    if q < 0.0 {
        -val
    } else {
        val
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Φ⁻¹ against published values (Φ⁻¹(0.975) = 1.959963984540054, Φ⁻¹(1e-10) =
    /// −6.361340902404056) and as the inverse of Φ.
    #[test]
    fn normal_quantile_is_accurate() {
        assert!((normal_quantile(0.975) - 1.959963984540054).abs() < 1e-14);
        assert!((normal_quantile(1e-10) + 6.361340902404056).abs() < 1e-12);
        assert_eq!(normal_quantile(0.5), 0.0);
        for k in 1..100 {
            let p = k as f64 / 100.0;
            assert!((normal_cdf(normal_quantile(p)) - p).abs() < 1e-14);
        }
    }

    /// Every distribution's quantile, averaged over a fine midpoint grid of u, reproduces
    /// its closed-form mean and variance.
    #[test]
    fn quantiles_reproduce_moments() {
        let ds = [
            Distribution::Uniform { low: 2.0, high: 5.0 },
            Distribution::Normal { mean: 0.69, sd: 0.03 },
            Distribution::TruncatedNormal { mean: 1.0, sd: 0.5, low: 0.5, high: 2.0 },
            Distribution::Lognormal { mu: 0.1, sigma: 0.25 },
            Distribution::Triangular { low: 0.0, mode: 0.3, high: 1.0 },
            Distribution::Weibull { shape: 2.0, scale: 1.5 },
            Distribution::Choice { values: vec![1.0, 2.0, 4.0], weights: vec![1.0, 1.0, 2.0] },
        ];
        let n = 200_000;
        for d in &ds {
            d.check().unwrap();
            let xs: Vec<f64> = (0..n).map(|i| d.quantile((i as f64 + 0.5) / n as f64)).collect();
            let m = xs.iter().sum::<f64>() / n as f64;
            let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n as f64;
            let (em, ev) = d.moments();
            assert!((m - em).abs() < 1e-3 * em.abs().max(1.0), "{d:?}: mean {m} vs {em}");
            assert!((v - ev).abs() < 1e-2 * ev, "{d:?}: variance {v} vs {ev}");
        }
    }

    #[test]
    fn bad_parameters_are_named() {
        assert!(Distribution::Normal { mean: 0.0, sd: 0.0 }.check().unwrap_err().rule.contains("sd > 0"));
        assert!(Distribution::Triangular { low: 0.0, mode: 2.0, high: 1.0 }.check().is_err());
    }
}
