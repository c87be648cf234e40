//! A bi-symmetric logarithmic axis (matplotlib's "symlog"): linear within
//! ±t of zero, logarithmic beyond, the sign kept,
//! $$ s(v) = \operatorname{sign}(v)\,\log_{10}\!\big(1 + |v|/t\big), $$
//! so that eigenvalues' real parts from −1 to −10⁻⁶ and zero share one
//! axis. plotters has none; this implements its `Ranged`.

use plotters::coord::ranged1d::{KeyPointHint, NoDefaultFormatting, Ranged, ValueFormatter};
use std::ops::Range;

/// The axis from `lo` to `hi` with linear threshold `threshold` > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SymLog {
    pub lo: f64,
    pub hi: f64,
    pub threshold: f64,
}

impl SymLog {
    /// s(v).
    pub fn transform(&self, v: f64) -> f64 {
        v.signum() * (1.0 + v.abs() / self.threshold).log10()
    }

    /// The ticks: 0 and ±t·10^k inside the range.
    pub fn ticks(&self) -> Vec<f64> {
        let mut t = Vec::new();
        if self.lo <= 0.0 && self.hi >= 0.0 {
            t.push(0.0);
        }
        let mut m = self.threshold;
        while m <= self.lo.abs().max(self.hi.abs()) * 1.000_001 {
            for v in [m, -m] {
                if v >= self.lo && v <= self.hi {
                    t.push(v);
                }
            }
            m *= 10.0;
        }
        t.sort_by(f64::total_cmp);
        t
    }
}

impl Ranged for SymLog {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let (a, b) = (self.transform(self.lo), self.transform(self.hi));
        let f = (self.transform(*value) - a) / (b - a);
        limit.0 + (f * (limit.1 - limit.0) as f64).round() as i32
    }

    /// The ticks, thinned to every n-th decade counted from the largest
    /// where there are too many; 0 always kept, and ±threshold (a third
    /// of a decade from 0 on the axis) left out beside it.
    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        let mut t = self.ticks();
        if t.contains(&0.0) && t.len() > 3 {
            t.retain(|v| v.abs() != self.threshold);
        }
        let max = hint.max_num_points().max(1);
        if t.len() <= max {
            return t;
        }
        let step = t.len().div_ceil(max) as i32;
        let decade = |v: f64| v.abs().log10().round() as i32;
        let top = t.iter().map(|v| decade(*v)).max().unwrap_or(0);
        t.into_iter()
            .filter(|v| *v == 0.0 || (top - decade(*v)) % step == 0)
            .collect()
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

impl ValueFormatter<f64> for SymLog {
    fn format_ext(&self, value: &f64) -> String {
        if *value == 0.0 {
            return "0".into();
        }
        let e = value.abs().log10().round() as i32;
        let sign = if *value < 0.0 { "−" } else { "" };
        format!("{sign}10{}", superscript(e))
    }
}

/// An integer in superscript digits (DejaVu Sans has them).
pub fn superscript(e: i32) -> String {
    let digits = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s: String = e
        .unsigned_abs()
        .to_string()
        .chars()
        .map(|c| digits[c.to_digit(10).unwrap_or(0) as usize])
        .collect();
    if e < 0 {
        s.insert(0, '⁻');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_axis_is_odd_monotone_and_linear_near_zero() {
        let a = SymLog {
            lo: -1.0,
            hi: 1e-2,
            threshold: 1e-6,
        };
        assert_eq!(a.transform(0.0), 0.0);
        assert_eq!(a.transform(-3e-4), -a.transform(3e-4));
        let (x, y) = (a.transform(1e-9), a.transform(2e-9));
        assert!(
            (y / x - 2.0).abs() < 1e-2,
            "linear well inside the threshold"
        );
        let mut last = i32::MIN;
        for k in 0..=1000 {
            let v = -1.0 + (1.01 * k as f64 / 1000.0);
            let p = a.map(&v, (0, 1000));
            assert!(p >= last);
            last = p;
        }
        assert_eq!(a.map(&-1.0, (0, 1000)), 0);
        assert_eq!(a.map(&1e-2, (0, 1000)), 1000);
        let t = a.ticks();
        assert!(t.contains(&0.0));
        for v in t.iter().filter(|v| **v != 0.0) {
            let e = v.abs().log10();
            assert!((e - e.round()).abs() < 1e-9, "{v}");
        }
        assert_eq!(a.format_ext(&-0.01), "−10⁻²");
    }
}
