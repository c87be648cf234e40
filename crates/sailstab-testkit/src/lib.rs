//! The shared tolerance helper of sailstab's tests: one definition of "close",
//! so every test states its tolerance in the same units.

/// Relative difference |a − b| / max(|a|, |b|, floor), where `floor` is the
/// natural scale below which a difference is absolute (use 0 for a purely
/// relative comparison). Returns 0 for a == b, infinity if either is NaN.
///
/// ```
/// use sailstab_testkit::rel_diff;
/// assert_eq!(rel_diff(1.0, 1.0, 0.0), 0.0);
/// assert!((rel_diff(1.0, 1.0 + 1e-12, 0.0) - 1e-12).abs() < 1e-15);
/// assert!(rel_diff(f64::NAN, 1.0, 0.0).is_infinite());
/// ```
pub fn rel_diff(a: f64, b: f64, floor: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        return f64::INFINITY;
    }
    if a == b {
        return 0.0;
    }
    (a - b).abs() / a.abs().max(b.abs()).max(floor)
}

/// Largest [`rel_diff`] over two equally long slices (infinity if the lengths
/// differ).
pub fn max_rel_diff(a: &[f64], b: &[f64], floor: f64) -> f64 {
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    a.iter()
        .zip(b)
        .map(|(&x, &y)| rel_diff(x, y, floor))
        .fold(0.0, f64::max)
}

/// Asserts `rel_diff(a, b, floor) <= tol`, showing both values on failure.
#[macro_export]
macro_rules! assert_close {
    ($a:expr, $b:expr, $tol:expr) => {
        $crate::assert_close!($a, $b, $tol, 0.0)
    };
    ($a:expr, $b:expr, $tol:expr, $floor:expr) => {{
        let (a, b, tol): (f64, f64, f64) = ($a, $b, $tol);
        let d = $crate::rel_diff(a, b, $floor);
        assert!(
            d <= tol,
            "not close: {} = {a:e} vs {} = {b:e} (relative difference {d:e} > {tol:e})",
            stringify!($a),
            stringify!($b)
        );
    }};
}

/// A fixed pseudo-random stream (xorshift64) for tests and benches: the same
/// seed gives the same inputs on every run and machine.
///
/// ```
/// let mut s = sailstab_testkit::Stream::new(7);
/// let x = s.unit();
/// assert!((0.0..1.0).contains(&x));
/// assert!((-1.0..1.0).contains(&s.signed()));
/// // Marsaglia's xorshift64 (13, 7, 17) from 1: 1 ^ 1 << 13 = 8193,
/// // ^ 8193 >> 7 = 8257, ^ 8257 << 17 = 1082269761. `sailstab check`'s
/// // sampler and every test draw from this one stream.
/// assert_eq!(sailstab_testkit::Stream::new(1).next_u64(), 1_082_269_761);
/// ```
#[derive(Debug, Clone)]
pub struct Stream(u64);

impl Stream {
    /// A stream from a nonzero seed (used as the first state).
    pub fn new(seed: u64) -> Self {
        Stream(seed)
    }

    /// The next 64-bit word (Marsaglia's xorshift64: 13, 7, 17).
    pub fn next_u64(&mut self) -> u64 {
        let mut s = self.0;
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        self.0 = s;
        s
    }

    /// Uniform in [0, 1): the next word's top 53 bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [−1, 1).
    pub fn signed(&mut self) -> f64 {
        self.unit() * 2.0 - 1.0
    }
}
