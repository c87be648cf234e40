//! Roots by construction: polynomials whose coefficients are exact in
//! double precision (expanded in integer arithmetic, kept only when every
//! coefficient fits in 53 bits), so that the constructed roots are the true
//! roots of the stored polynomial. Every true root must lie in a reported
//! disc, and each disc must hold as many true roots as its multiplicity.

use num_complex::Complex64;
use proptest::prelude::*;
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::companion::companion_roots;
use sailstab_poly::roots::RootParams;
use sailstab_poly::roots::{find_roots_batch, Root};

/// A factor of the constructed polynomial in w = 2z: a real root r/2
/// (w − r) or a conjugate pair (a ± bi)/2 (w² − 2aw + a² + b²).
#[derive(Debug, Clone, Copy)]
enum Factor {
    Real(i64),
    Pair(i64, i64),
}

/// Expands the factors exactly (i128, ascending powers of w), then rescales
/// to z = w/2. `None` if a coefficient would not be exact in f64.
fn expand(factors: &[Factor]) -> Option<(Vec<f64>, Vec<Complex64>)> {
    let mut c: Vec<i128> = vec![1];
    let mut roots = Vec::new();
    let mul = |c: &[i128], f: &[i128]| -> Option<Vec<i128>> {
        let mut out = vec![0i128; c.len() + f.len() - 1];
        for (i, &x) in c.iter().enumerate() {
            for (j, &y) in f.iter().enumerate() {
                out[i + j] = out[i + j].checked_add(x.checked_mul(y)?)?;
            }
        }
        Some(out)
    };
    for f in factors {
        match *f {
            Factor::Real(r) => {
                c = mul(&c, &[-(r as i128), 1])?;
                roots.push(Complex64::new(r as f64 / 2.0, 0.0));
            }
            Factor::Pair(a, b) => {
                c = mul(&c, &[(a * a + b * b) as i128, -2 * a as i128, 1])?;
                roots.push(Complex64::new(a as f64 / 2.0, b as f64 / 2.0));
                roots.push(Complex64::new(a as f64 / 2.0, -b as f64 / 2.0));
            }
        }
    }
    // p(z) = Σ c_i (2z)^i = Σ c_i 2^i z^i: exact while the odd part of
    // each |c_i| has fewer than 54 bits.
    let n = c.len() - 1;
    let exact = |x: i128| x == 0 || (x.unsigned_abs() >> x.trailing_zeros()) < 1u128 << 53;
    if !c.iter().all(|&x| exact(x)) {
        return None;
    }
    let desc: Vec<f64> = (0..=n)
        .rev()
        .map(|i| c[i] as f64 * 2f64.powi(i as i32))
        .collect();
    Some((desc, roots))
}

/// Checks the guarantee: each true root in exactly one reported disc, and
/// the multiplicities equal the counts.
fn check_inclusion(reported: &[Root], truth: &[Complex64]) -> Result<(), String> {
    let mut counts = vec![0usize; reported.len()];
    for t in truth {
        let holders: Vec<usize> = (0..reported.len())
            .filter(|&i| (reported[i].value() - t).norm() <= reported[i].radius)
            .collect();
        match holders.as_slice() {
            [i] => counts[*i] += 1,
            [] => return Err(format!("true root {t} in no disc: {reported:?}")),
            _ => {
                return Err(format!(
                    "true root {t} in several discs {holders:?}: {reported:?}"
                ))
            }
        }
    }
    for (r, c) in reported.iter().zip(&counts) {
        if r.multiplicity != *c {
            return Err(format!("disc {r:?} holds {c} true roots"));
        }
    }
    Ok(())
}

fn factor() -> impl Strategy<Value = Factor> {
    prop_oneof![
        (-16i64..=16).prop_map(Factor::Real),
        ((-16i64..=16), (1i64..=16)).prop_map(|(a, b)| Factor::Pair(a, b)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn constructed_roots_lie_in_their_discs(factors in prop::collection::vec(factor(), 1..12)) {
        let Some((coeffs, truth)) = expand(&factors) else {
            return Err(TestCaseError::reject("coefficients not exact in f64"));
        };
        let p = Poly::new(&coeffs).unwrap();
        let r = p.roots().unwrap();
        prop_assert_eq!(r.roots.iter().map(|x| x.multiplicity).sum::<usize>(), p.degree());
        if let Err(e) = check_inclusion(&r.roots, &truth) {
            return Err(TestCaseError::fail(format!("{e}\nfactors {factors:?}")));
        }
        // Non-real roots come in exact conjugate pairs.
        for x in r.roots.iter().filter(|x| x.im != 0.0) {
            prop_assert!(r.roots.iter().any(|y| y.re == x.re && y.im == -x.im && y.radius == x.radius));
        }
    }

    #[test]
    fn batched_roots_lie_in_their_discs(
        sets in prop::collection::vec(prop::collection::vec(factor(), 1..7), 1..40)
    ) {
        let (polys, truths): (Vec<Poly>, Vec<Vec<Complex64>>) = sets
            .iter()
            .filter_map(|f| expand(f))
            .map(|(c, t)| (Poly::new(&c).unwrap(), t))
            .unzip();
        let batched = find_roots_batch(&polys, &RootParams::default());
        prop_assert_eq!(batched.len(), polys.len());
        for ((p, truth), r) in polys.iter().zip(&truths).zip(batched) {
            let r = r.unwrap();
            prop_assert_eq!(r.roots.iter().map(|x| x.multiplicity).sum::<usize>(), p.degree());
            if let Err(e) = check_inclusion(&r.roots, truth) {
                return Err(TestCaseError::fail(format!("{e}\npolynomial {p:?}")));
            }
            for x in r.roots.iter().filter(|x| x.im != 0.0) {
                prop_assert!(r.roots.iter().any(|y| y.re == x.re && y.im == -x.im && y.radius == x.radius));
            }
        }
    }

    #[test]
    fn companion_route_agrees(factors in prop::collection::vec(factor(), 1..10)) {
        let Some((coeffs, _)) = expand(&factors) else {
            return Err(TestCaseError::reject("coefficients not exact in f64"));
        };
        let p = Poly::new(&coeffs).unwrap();
        let r = p.roots().unwrap();
        // The companion matrix's Frobenius norm: QR's backward error is a
        // small multiple of u times it.
        let lead = coeffs[0].abs();
        let norm = ((coeffs.len() - 2) as f64
            + coeffs[1..].iter().map(|c| (c / lead).powi(2)).sum::<f64>())
        .sqrt();
        for z in companion_roots(&p).unwrap() {
            // Within a disc, inflated by the companion route's own accuracy:
            // backward stable QR perturbs an m-fold root by about
            // (u ‖C‖)^{1/m}.
            let ok = r.roots.iter().any(|x| {
                let m = x.multiplicity as f64;
                let slack = 8.0 * (f64::EPSILON / 2.0 * (1.0 + norm)).powf(1.0 / m) * (1.0 + z.norm());
                (x.value() - z).norm() <= x.radius + slack
            });
            prop_assert!(ok, "{z} outside every disc: {:?}", r.roots);
        }
    }
}

#[test]
fn isolated_real_roots_are_exactly_real() {
    let (c, _) = expand(&[Factor::Real(2), Factor::Real(-6), Factor::Pair(1, 3)]).unwrap();
    let r = Poly::new(&c).unwrap().roots().unwrap();
    let reals: Vec<&Root> = r.roots.iter().filter(|x| x.im == 0.0).collect();
    assert_eq!(reals.len(), 2);
    assert_eq!(reals[0].re.to_bits(), 1.0f64.to_bits()); // exactly 1 here: the disc is tiny
}

#[test]
fn double_and_triple_roots_are_clusters() {
    let (c, truth) = expand(&[
        Factor::Real(2),
        Factor::Real(2),
        Factor::Real(-4),
        Factor::Real(-4),
        Factor::Real(-4),
        Factor::Real(7),
    ])
    .unwrap();
    let r = Poly::new(&c).unwrap().roots().unwrap();
    check_inclusion(&r.roots, &truth).unwrap();
    let mult: Vec<usize> = r.roots.iter().map(|x| x.multiplicity).collect();
    assert_eq!(mult, vec![1, 2, 3]); // 3.5, then 1 (double), then −2 (triple)
                                     // A double complex pair (an exceptional point of a real system has these).
    let (c, truth) = expand(&[Factor::Pair(-1, 4), Factor::Pair(-1, 4)]).unwrap();
    let r = Poly::new(&c).unwrap().roots().unwrap();
    check_inclusion(&r.roots, &truth).unwrap();
    assert!(r.roots.iter().all(|x| x.multiplicity == 2));
}

#[test]
fn wilkinson_like_degrees_up_to_fifteen() {
    for n in 1..=15 {
        let factors: Vec<Factor> = (1..=n).map(|k| Factor::Real(2 * k)).collect(); // roots 1..n
        let (c, truth) = expand(&factors).unwrap();
        let r = Poly::new(&c).unwrap().roots().unwrap();
        check_inclusion(&r.roots, &truth).unwrap_or_else(|e| panic!("n = {n}: {e}"));
    }
}

#[test]
fn wide_dynamic_range() {
    // Roots 2^-1 … 2^8 spaced by factors of two and 3·2^-1 … 3·2^8 between
    // them (w = 2z: integers), three decades, expanded exactly.
    let factors: Vec<Factor> = (0..=9)
        .flat_map(|e| [Factor::Real(1 << e), Factor::Real(3 << e)])
        .take(16)
        .collect();
    let (c, truth) = expand(&factors).expect("exact in f64");
    let r = Poly::new(&c).unwrap().roots().unwrap();
    check_inclusion(&r.roots, &truth).unwrap();
    for x in &r.roots {
        // Radii reflect the conditioning (about 1e-9 relative at 48 here).
        assert!(x.radius <= 1e-6 * x.re.abs(), "{x:?}");
    }
}

#[test]
fn degree_twenty_with_zero_roots() {
    let mut factors: Vec<Factor> = (0..9).map(|k| Factor::Pair(k - 4, 1 + k % 3)).collect();
    factors.push(Factor::Real(1));
    let (mut c, mut truth) = expand(&factors).unwrap();
    c.push(0.0); // times z: one exact zero root
    truth.push(Complex64::new(0.0, 0.0));
    let p = Poly::new(&c).unwrap();
    assert_eq!(p.degree(), 20);
    let r = p.roots().unwrap();
    check_inclusion(&r.roots, &truth).unwrap();
    assert!(r
        .roots
        .iter()
        .any(|x| x.re == 0.0 && x.im == 0.0 && x.radius == 0.0));
}

mod routh_against_roots {
    use super::*;
    use sailstab_poly::verdict::routh::routh;
    use sailstab_poly::verdict::{classify, Stability};

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]

        /// Routh's counts equal the root discs' counts wherever no disc
        /// meets the imaginary axis. A disc that meets it is on the boundary
        /// (its sign cannot be resolved at the radius): then Routh's count to
        /// the right lies between the discs certainly right and those plus
        /// the boundary ones, and the verdict is never "asymptotically stable".
        #[test]
        ///
        /// Degrees up to 10: the Routh recursion amplifies rounding with depth
        /// (at degree 14 it miscounts well-separated roots), which is why the
        /// verdict rests on the discs and Routh is the cross-check.
        fn counts_agree(factors in prop::collection::vec(factor(), 1..6)) {
            let Some((coeffs, truth)) = expand(&factors) else {
            return Err(TestCaseError::reject("coefficients not exact in f64"));
        };
            let p = Poly::new(&coeffs).unwrap();
            let r = p.roots().unwrap();
            let t = routh(&coeffs).counts;
            let v = classify(&p, &r);
            let boundary = v.disc_counts.imag_axis;
            if boundary == 0 {
                prop_assert_eq!(t, v.disc_counts, "on {:?}", factors);
                let exact_rhp = truth.iter().filter(|z| z.re > 0.0).count();
                prop_assert_eq!(t.rhp, exact_rhp);
                let expected = if exact_rhp > 0 { Stability::Unstable } else { Stability::AsymptoticallyStable };
                prop_assert_eq!(v.stability, expected);
            } else {
                prop_assert!(v.disc_counts.rhp <= t.rhp && t.rhp <= v.disc_counts.rhp + boundary, "Routh {:?}, discs {:?} on {:?}", t, v.disc_counts, factors);
                prop_assert!(v.stability != Stability::AsymptoticallyStable);
            }
        }
    }
}

#[test]
fn extreme_ranges_are_refused_or_bounded_never_falsely() {
    // Roots ≈ −1e300 and −1e-300: |z|² overflows. The second root once came
    // back as 0 with radius 0 (a false guarantee) when |z| was √(x² + y²).
    let p = Poly::new(&[1.0, 1e300, 1.0]).unwrap();
    match p.roots() {
        Err(e) => assert!(e.to_string().contains("cannot be bounded")),
        Ok(r) => check_inclusion(
            &r.roots,
            &[Complex64::new(-1e300, 0.0), Complex64::new(-1e-300, 0.0)],
        )
        .unwrap(),
    }
    // Tiny but representable roots: z² + 2e-200 z + 1e-400 underflows; z(z + 1e-200).
    let p = Poly::new(&[1.0, 1e-200, 0.0]).unwrap();
    let r = p.roots().unwrap();
    check_inclusion(
        &r.roots,
        &[Complex64::new(0.0, 0.0), Complex64::new(-1e-200, 0.0)],
    )
    .unwrap();
}

/// The reference and the fast kernel hold each other: every disc of one
/// meets a disc of the other (both hold the true roots), and the verdicts
/// and their counts are the same.
fn kernels_agree(p: &Poly) -> Result<(), String> {
    use sailstab_poly::roots::find_roots;
    use sailstab_poly::verdict::{classify, classify_reference};
    let fast = find_roots(p, &RootParams::default()).map_err(|e| e.to_string())?;
    let slow = find_roots(p, &RootParams::reference()).map_err(|e| e.to_string())?;
    for (a, b) in [(&fast, &slow), (&slow, &fast)] {
        for r in &a.roots {
            let meets = b
                .roots
                .iter()
                .any(|s| (r.value() - s.value()).norm() <= r.radius + s.radius);
            if !meets {
                return Err(format!("{r:?} meets no disc of {:?}", b.roots));
            }
        }
    }
    let (v, w) = (classify(p, &fast), classify_reference(p, &slow));
    if v.stability != w.stability || v.routh.counts != w.routh.counts {
        return Err(format!("verdicts differ: {v:?} and {w:?}"));
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn the_reference_kernel_holds_the_fast_one_on_constructed_roots(
        factors in prop::collection::vec(factor(), 1..12),
    ) {
        let Some((coeffs, _)) = expand(&factors) else {
            return Err(TestCaseError::reject("coefficients not exact in f64"));
        };
        kernels_agree(&Poly::new(&coeffs).unwrap()).map_err(TestCaseError::fail)?;
    }

    #[test]
    fn the_reference_kernel_holds_the_fast_one_on_random_coefficients(
        coeffs in prop::collection::vec(-1.0..1.0f64, 2..22),
        scale in -30i32..30,
    ) {
        // Coefficients spread over many magnitudes, as the sails' are.
        let a: Vec<f64> = coeffs
            .iter()
            .enumerate()
            .map(|(i, c)| c * 2f64.powi(scale * i as i32 / 8))
            .collect();
        prop_assume!(a[0] != 0.0);
        kernels_agree(&Poly::new(&a).unwrap()).map_err(TestCaseError::fail)?;
    }
}

#[test]
fn the_batched_route_and_verdicts_agree_with_the_reference() {
    use sailstab_poly::roots::Kernel;
    use sailstab_poly::verdict::{classify_all, classify_all_with};
    let mut s = sailstab_testkit::Stream::new(99);
    // The kernels are different code: their approximations differ in the
    // last bits somewhere (else the switch would select nothing).
    let mut differing = 0;
    for degree in [3, 6, 6, 10, 20] {
        let polys: Vec<Poly> = (0..200)
            .map(|_| {
                let a: Vec<f64> = std::iter::once(1.0)
                    .chain((0..degree).map(|_| s.signed()))
                    .collect();
                Poly::new(&a).unwrap()
            })
            .collect();
        let fast: Vec<_> = find_roots_batch(&polys, &RootParams::default())
            .into_iter()
            .map(Result::unwrap)
            .collect();
        let slow: Vec<_> = find_roots_batch(&polys, &RootParams::reference())
            .into_iter()
            .map(Result::unwrap)
            .collect();
        let v = classify_all(&polys, &fast);
        let w = classify_all_with(&polys, &slow, Kernel::Reference);
        for (i, p) in polys.iter().enumerate() {
            differing += usize::from(fast[i].roots != slow[i].roots);
            kernels_agree(p).unwrap();
            assert_eq!(
                fast[i].roots.iter().map(|r| r.multiplicity).sum::<usize>(),
                degree
            );
            assert_eq!(v[i].stability, w[i].stability, "{p:?}");
            assert_eq!(v[i].routh.counts, w[i].routh.counts, "{p:?}");
            for r in &slow[i].roots {
                assert!(
                    fast[i]
                        .roots
                        .iter()
                        .any(|f| (r.value() - f.value()).norm() <= r.radius + f.radius),
                    "{p:?}: {r:?}"
                );
            }
        }
    }
    assert!(differing > 100, "only {differing} of 1000 differ");
}

/// A multiple root's cluster is centred on the root to rounding (its
/// approximations scatter by u^{1/m}), and its disc still holds it.
#[test]
fn clusters_are_centred_on_their_multiple_roots() {
    let cases: [(&[f64], Complex64, usize); 5] = [
        (&[1.0, 2.0, 1.0], Complex64::new(-1.0, 0.0), 2),
        (&[1.0, -3.0, 3.0, -1.0], Complex64::new(1.0, 0.0), 3),
        (&[1.0, 0.0, 2.0, 0.0, 1.0], Complex64::new(0.0, 1.0), 2),
        // (z − 1/2)²(z + 2) = z³ + z² − 1.75z + 0.5
        (&[1.0, 1.0, -1.75, 0.5], Complex64::new(0.5, 0.0), 2),
        // (z + 3)⁴
        (
            &[1.0, 12.0, 54.0, 108.0, 81.0],
            Complex64::new(-3.0, 0.0),
            4,
        ),
    ];
    for (coeffs, root, m) in cases {
        let r = Poly::new(coeffs).unwrap().roots().unwrap();
        let c = r
            .roots
            .iter()
            .find(|x| x.multiplicity == m)
            .unwrap_or_else(|| panic!("{coeffs:?}: no cluster of {m}: {:?}", r.roots));
        assert!(
            (c.value() - root).norm() <= 4e-15 * root.norm().max(1.0),
            "{coeffs:?}: {c:?}"
        );
        assert!((c.value() - root).norm() <= c.radius, "{coeffs:?}: {c:?}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// The exact counts and verdict against the constructed roots, which
    /// are exact: roots on the axis (a = 0), at zero, repeated, mirrored.
    #[test]
    fn exact_counts_are_the_constructed_roots_counts(
        factors in prop::collection::vec(factor(), 1..10),
    ) {
        use sailstab_poly::verdict::{exact::exact_counts, Stability};
        let Some((coeffs, truth)) = expand(&factors) else {
            return Err(TestCaseError::reject("coefficients not exact in f64"));
        };
        let (c, s) = exact_counts(&coeffs).unwrap();
        let rhp = truth.iter().filter(|z| z.re > 0.0).count();
        let axis = truth.iter().filter(|z| z.re == 0.0).count();
        prop_assert_eq!((c.rhp, c.imag_axis, c.lhp), (rhp, axis, truth.len() - rhp - axis));
        let repeated_on_axis = truth
            .iter()
            .enumerate()
            .any(|(i, z)| z.re == 0.0 && truth[..i].contains(z));
        let want = if rhp > 0 || repeated_on_axis {
            Stability::Unstable
        } else if axis == 0 {
            Stability::AsymptoticallyStable
        } else {
            Stability::MarginallyStable
        };
        prop_assert_eq!(s, want, "{:?}", truth);
    }
}

/// Where the floating verdict claims certainty (every disc off the axis,
/// the Routh table regular and agreeing), the exact counts say the same;
/// elsewhere the verdict is the exact one.
#[test]
fn floating_verdicts_claim_certainty_only_where_the_exact_counts_agree() {
    use sailstab_poly::verdict::{classify, exact::exact_counts, Basis};
    let mut s = sailstab_testkit::Stream::new(5);
    let mut exact_used = 0;
    for i in 0..600 {
        let degree = 1 + i % 20;
        // Every third polynomial even in s (its roots mirrored: Routh's
        // zero rows), every fifth with an exact zero root.
        let mut a: Vec<f64> = (0..=degree).map(|_| s.signed()).collect();
        if i % 3 == 0 {
            for (j, c) in a.iter_mut().enumerate() {
                if (degree - j) % 2 == 1 {
                    *c = 0.0;
                }
            }
        }
        if i % 5 == 0 {
            *a.last_mut().unwrap() = 0.0;
        }
        if a[0] == 0.0 {
            continue;
        }
        let p = Poly::new(&a).unwrap();
        let v = classify(&p, &p.roots().unwrap());
        let (counts, stability) = exact_counts(&a).unwrap();
        assert_eq!(v.stability, stability, "{a:?} ({:?})", v.basis);
        assert_eq!(v.routh.counts, counts, "{a:?} ({:?})", v.basis);
        assert!(v.consistent, "{a:?}");
        exact_used += usize::from(v.basis == Basis::Exact);
    }
    assert!(
        exact_used > 100,
        "only {exact_used} needed the exact counts"
    );
}

/// Quadratics s² − 2as + 1 with a = ±1e-300 … ±1e-8: their roots have real
/// part a exactly, so the verdict is exact: unstable for a > 0, stable for
/// a < 0, however close to the axis.
#[test]
fn roots_a_hair_from_the_axis_get_their_exact_verdict() {
    use sailstab_poly::verdict::{classify, Stability};
    for e in [-300, -200, -100, -50, -20, -8] {
        for sign in [1.0, -1.0] {
            let a = sign * 10f64.powi(e);
            let p = Poly::new(&[1.0, -2.0 * a, 1.0]).unwrap();
            let v = classify(&p, &p.roots().unwrap());
            let want = if a > 0.0 {
                Stability::Unstable
            } else {
                Stability::AsymptoticallyStable
            };
            assert_eq!(v.stability, want, "a = {a:e}");
        }
    }
}
