//! The values of a swept parameter: `n` points from `from` to `to`, evenly
//! spaced or evenly in the logarithm ([`Spacing`]), the ends exactly as
//! given; on a logarithmic grid between powers of ten, the points that
//! fall on a decade exactly 10^k; on an even grid between two short
//! decimals, a point whose exact value is a decimal as that decimal (0.1
//! to 0.4 in 7 points is 0.1, 0.15, …, 0.3, 0.35, 0.4, not
//! 0.30000000000000004). The one grid of every sweep, map and ensemble.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// How a grid's points are spaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Spacing {
    /// Evenly.
    #[default]
    Linear,
    /// Evenly in the logarithm (both ends positive).
    Log,
}

impl Spacing {
    pub fn name(self) -> &'static str {
        match self {
            Spacing::Linear => "linear",
            Spacing::Log => "log",
        }
    }

    pub fn is_log(self) -> bool {
        self == Spacing::Log
    }
}

/// Why the ends and the number of points make no grid.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GridError {
    #[error("at least one point is needed")]
    NoPoints,
    #[error("the ends {from} and {to} must be finite")]
    NotFinite { from: f64, to: f64 },
    #[error("a logarithmic grid needs positive ends, got {from} and {to}")]
    NotPositive { from: f64, to: f64 },
    #[error("both ends are {0}: nothing to sweep")]
    Empty(f64),
}

/// `n` values from `from` to `to` (see the module documentation).
pub fn spaced(from: f64, to: f64, n: usize, spacing: Spacing) -> Result<Vec<f64>, GridError> {
    let log = spacing.is_log();
    if n == 0 {
        return Err(GridError::NoPoints);
    }
    if !from.is_finite() || !to.is_finite() {
        return Err(GridError::NotFinite { from, to });
    }
    if log && (from <= 0.0 || to <= 0.0) {
        return Err(GridError::NotPositive { from, to });
    }
    if n > 1 && from == to {
        return Err(GridError::Empty(from));
    }
    // Between two powers of ten, the points the grid puts on a decade in
    // exact arithmetic: index i is on one when (q − p)·i/(n − 1) is whole.
    let decades = match (log, power_of_ten(from), power_of_ten(to)) {
        (true, Some(p), Some(q)) => Some((p, q)),
        _ => None,
    };
    // The ends as integers over one power of ten, where both are short
    // decimals: from = f/10^d, to = t/10^d.
    let decimal = match (log, short_decimal(from), short_decimal(to)) {
        (false, Some((f, a)), Some((t, b))) => {
            let d = a.max(b);
            Some((f * 10i128.pow(d - a), t * 10i128.pow(d - b), d))
        }
        _ => None,
    };
    // n − 1 without its factors 2 and 5: 10^e supplies only those, so the
    // rest must divide a point's numerator for it to be a decimal.
    let mut odd = (n.max(2) - 1) as i128;
    for p in [2, 5] {
        while odd % p == 0 {
            odd /= p;
        }
    }
    Ok((0..n)
        .map(|i| {
            if i == 0 {
                return from;
            }
            if i == n - 1 {
                return to;
            }
            let t = i as f64 / (n - 1) as f64;
            if let Some((p, q)) = decades {
                let (num, den) = ((q - p) as i64 * i as i64, (n - 1) as i64);
                if num % den == 0 {
                    return exact_power_of_ten(p + (num / den) as i32);
                }
            }
            if let Some((f, to_int, d)) = decimal {
                // Exactly (f(n − 1 − i) + t·i) / ((n − 1) 10^d).
                // A decimal where num·10^e / (n − 1) is whole for some e.
                let (m, i) = ((n - 1) as i128, i as i128);
                let num = f * (m - i) + to_int * i;
                let mut scaled = (num % odd == 0).then_some(num);
                for e in 0..=12 {
                    match scaled {
                        Some(v) if v % m == 0 => return decimal_value(v / m, d + e),
                        Some(v) => scaled = v.checked_mul(10),
                        None => break,
                    }
                }
            }
            if log {
                (from.ln() + t * (to.ln() - from.ln())).exp()
            } else {
                from + t * (to - from)
            }
        })
        .collect())
}

/// `x` as f·10^−d with integers, where its shortest decimal form has at
/// most 15 significant digits and no exponent (`0.15` is (15, 2)).
fn short_decimal(x: f64) -> Option<(i128, u32)> {
    let text = format!("{x}");
    if text.contains(['e', 'E']) || text.len() > 18 {
        return None;
    }
    let (whole, frac) = text.split_once('.').unwrap_or((&text, ""));
    let digits: String = whole.chars().chain(frac.chars()).collect();
    let significant = digits.trim_start_matches(['-', '0']).len();
    (significant <= 15)
        .then(|| digits.parse::<i128>().ok().map(|v| (v, frac.len() as u32)))
        .flatten()
}

/// The f64 nearest to v·10^−d (the value of that decimal literal).
fn decimal_value(v: i128, d: u32) -> f64 {
    let sign = if v < 0 { "-" } else { "" };
    let digits = format!("{:0>width$}", v.unsigned_abs(), width = d as usize + 1);
    let (whole, frac) = digits.split_at(digits.len() - d as usize);
    format!("{sign}{whole}.{frac}0").parse().unwrap_or(f64::NAN)
}

/// 10^k correctly rounded (the value of the literal `1e{k}`).
fn exact_power_of_ten(k: i32) -> f64 {
    format!("1e{k}").parse().unwrap_or(f64::NAN)
}

/// k where `x` is 10^k as the literal `1e{k}` reads, if it is one.
fn power_of_ten(x: f64) -> Option<i32> {
    let k = x.log10().round();
    (k.is_finite() && k.abs() < 400.0 && exact_power_of_ten(k as i32) == x).then_some(k as i32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_decades_are_exact() {
        let g = spaced(1e-4, 1.0, 9, Spacing::Log).unwrap();
        assert_eq!(g, vec![1e-4, g[1], 1e-3, g[3], 1e-2, g[5], 1e-1, g[7], 1.0]);
        assert!((g[1] - 10f64.powf(-3.5)).abs() < 1e-18);
        let l = spaced(0.0, 0.3, 7, Spacing::Linear).unwrap();
        assert_eq!((l[0], l[6]), (0.0, 0.3));
        assert!((l[3] - 0.15).abs() < 1e-16);
        assert_eq!(
            spaced(2.0, 1.0, 3, Spacing::Linear).unwrap(),
            vec![2.0, 1.5, 1.0]
        );
        assert_eq!(spaced(5.0, 5.0, 1, Spacing::Log).unwrap(), vec![5.0]);
    }

    /// Between short decimals, the points that are decimals exactly are
    /// those decimals (where plain arithmetic gives 0.30000000000000004);
    /// the others are computed as before.
    #[test]
    fn decimal_steps_are_decimals() {
        let g = spaced(0.1, 0.4, 7, Spacing::Linear).unwrap();
        assert_eq!(g, vec![0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4]);
        let h = spaced(0.0, 0.3, 4, Spacing::Linear).unwrap();
        assert_eq!(h, vec![0.0, 0.1, 0.2, 0.3]);
        let n = spaced(-0.5, 0.25, 4, Spacing::Linear).unwrap();
        assert_eq!(n, vec![-0.5, -0.25, 0.0, 0.25]);
        assert_eq!(
            spaced(1.05, 1.2, 4, Spacing::Linear).unwrap(),
            vec![1.05, 1.1, 1.15, 1.2]
        );
        // A third is no decimal: from + t(to − from), as before.
        let t = spaced(0.0, 1.0, 4, Spacing::Linear).unwrap();
        assert_eq!(t[1], 1.0 / 3.0);
        // Ends that are not short decimals: unchanged arithmetic.
        let p = spaced(0.0, std::f64::consts::PI, 3, Spacing::Linear).unwrap();
        assert_eq!(p[1], std::f64::consts::PI / 2.0);
        assert_eq!(decimal_value(-5, 3), -0.005);
        assert_eq!(short_decimal(0.15), Some((15, 2)));
        assert_eq!(short_decimal(1e-30), None);
    }

    #[test]
    fn what_makes_no_grid_is_named() {
        assert_eq!(
            spaced(0.0, 1.0, 0, Spacing::Linear),
            Err(GridError::NoPoints)
        );
        assert!(matches!(
            spaced(0.0, 1.0, 3, Spacing::Log),
            Err(GridError::NotPositive { .. })
        ));
        assert_eq!(
            spaced(1.0, 1.0, 2, Spacing::Linear),
            Err(GridError::Empty(1.0))
        );
        assert!(matches!(
            spaced(f64::NAN, 1.0, 2, Spacing::Linear),
            Err(GridError::NotFinite { .. })
        ));
    }
}
