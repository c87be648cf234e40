//! The starts of a multistart search: a Halton sequence in [0, 1)^d
//! (radical inverses in the first d primes; Halton 1960), shifted modulo 1 by
//! one offset per dimension drawn from the seed (a Cranley–Patterson
//! rotation), so that a different seed gives a different, equally even set.

/// The first primes, one base per dimension.
const PRIMES: [u64; 32] = [
    2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89, 97,
    101, 103, 107, 109, 113, 127, 131,
];

/// The most dimensions [`points`] serves.
pub const MAX_DIMENSIONS: usize = PRIMES.len();

/// The radical inverse of `i` in base `b`: its digits mirrored about the
/// point (i = 6 = 110₂ gives 0.011₂ = 0.375).
pub fn radical_inverse(mut i: u64, b: u64) -> f64 {
    let (mut x, mut scale) = (0.0, 1.0 / b as f64);
    while i > 0 {
        x += (i % b) as f64 * scale;
        i /= b;
        scale /= b as f64;
    }
    x
}

/// SplitMix64 (Steele, Lea and Flood 2014): one well-mixed 64-bit word per
/// step from a seed.
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// `n` points of the shifted Halton sequence in `d` ≤ [`MAX_DIMENSIONS`]
/// dimensions (indices 1…n: index 0 is the origin for every base).
pub fn points(n: usize, d: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut state = seed;
    let shift: Vec<f64> = (0..d)
        .map(|_| (splitmix(&mut state) >> 11) as f64 / (1u64 << 53) as f64)
        .collect();
    (1..=n as u64)
        .map(|i| {
            (0..d)
                .map(|j| (radical_inverse(i, PRIMES[j]) + shift[j]).fract())
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radical_inverses_mirror_the_digits() {
        assert_eq!(radical_inverse(6, 2), 0.375);
        assert_eq!(radical_inverse(1, 3), 1.0 / 3.0);
        assert_eq!(radical_inverse(5, 3), 2.0 / 3.0 + 1.0 / 9.0);
        assert_eq!(radical_inverse(0, 5), 0.0);
    }

    #[test]
    fn the_points_fill_the_box_evenly() {
        // Each of the 4 × 4 cells of the unit square holds 4 ± 2 of the
        // first 64 points, whatever the seed's rotation: the sequence's low
        // discrepancy (64 independent uniform points break this bound in 96 %
        // of draws).
        for seed in [0, 1, 20261218] {
            let p = points(64, 2, seed);
            let mut cells = [0usize; 16];
            for q in &p {
                assert!(q.iter().all(|&u| (0.0..1.0).contains(&u)));
                cells[(q[0] * 4.0) as usize * 4 + (q[1] * 4.0) as usize] += 1;
            }
            assert!(cells.iter().all(|&c| (2..=6).contains(&c)), "{cells:?}");
        }
        assert_ne!(points(4, 2, 1), points(4, 2, 2));
        assert_eq!(points(4, 2, 7), points(4, 2, 7));
    }
}
