//! The values of a swept parameter: `n` points from `from` to `to`, evenly
//! spaced or evenly in the logarithm ([`Spacing`]), the ends exactly as
//! given and, on a logarithmic grid between powers of ten, the points that
//! fall on a decade exactly 10^k. The one grid of every sweep, map and
//! ensemble.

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
            if log {
                (from.ln() + t * (to.ln() - from.ln())).exp()
            } else {
                from + t * (to - from)
            }
        })
        .collect())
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
