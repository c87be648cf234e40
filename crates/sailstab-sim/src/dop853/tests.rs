//! DOP853 against published answers: Hairer's van der Pol run of
//! `dr_dop853.f`, the Arenstorf orbit, a time-dependent right-hand side
//! that exposes wrong nodes, the order of convergence, the tableau's order
//! conditions and events on the dense output.

use super::*;
use sailstab_testkit::rel_diff;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The quadrature conditions Σ b_i c_i^q = 1/(q + 1) up to q = 7 (order 8),
/// the row sums Σ_j a_ij = c_i of every stage, the dense stages included,
/// and the embedded estimates' vanishing moments.
#[test]
fn the_tableau_satisfies_the_order_conditions() {
    for q in 0..8 {
        let cq: Vec<f64> = C[..STAGES].iter().map(|c| c.powi(q)).collect();
        let s = dot(&B, &cq);
        assert!((s - 1.0 / (q + 1) as f64).abs() < 1e-14, "q = {q}: {s}");
    }
    for (i, row) in A.iter().enumerate() {
        let sum: f64 = row.iter().sum();
        assert!(
            (sum - C[i]).abs() < 1e-14,
            "row {i}: {sum} against c = {}",
            C[i]
        );
    }
    // Two conditions with the matrix: Σ b_i c_i a_ij c_j = 1/8 and
    // Σ b_i a_ij c_j² = 1/12.
    let ac: Vec<f64> = (0..STAGES)
        .map(|i| dot(&A[i][..STAGES], &C[..STAGES]))
        .collect();
    let c2: Vec<f64> = C[..STAGES].iter().map(|c| c * c).collect();
    let ac2: Vec<f64> = (0..STAGES).map(|i| dot(&A[i][..STAGES], &c2)).collect();
    let bc: Vec<f64> = (0..STAGES).map(|i| B[i] * C[i]).collect();
    assert!((dot(&bc, &ac) - 1.0 / 8.0).abs() < 1e-14);
    assert!((dot(&B, &ac2) - 1.0 / 12.0).abs() < 1e-14);
    // The error weights are differences of consistent methods: zero moments
    // below their orders (the 13th stage sits at c = 1).
    let c13: Vec<f64> = C[..STAGES].iter().copied().chain([1.0]).collect();
    for (e, order) in [(&E5, 5), (&E3, 3)] {
        for q in 0..order {
            let cq: Vec<f64> = c13.iter().map(|c| c.powi(q)).collect();
            assert!(dot(e, &cq).abs() < 1e-13, "order {order}, q = {q}");
        }
    }
}

/// Van der Pol with ε = 1e-3 on [0, 2] at rtol = atol = 1e-9 with dense
/// output, as Hairer's driver `dr_dop853.f` runs it; his published output:
/// y(2) = (1.763234540172087, −0.8356886819301910), fcn = 21553,
/// step = 1469, accpt = 1348, rejct = 120.
#[test]
#[allow(clippy::excessive_precision)] // the digits as published
fn van_der_pol_as_hairer_ran_it() {
    let eps = 1e-3;
    let f = move |_t: f64, y: &[f64; 2]| [y[1], ((1.0 - y[0] * y[0]) * y[1] - y[0]) / eps];
    let params = Dop853Params {
        rtol: 1e-9,
        atol: 1e-9,
        ..Dop853Params::default()
    };
    let run = integrate(&f, 0.0, [2.0, 0.0], 2.0, &params, |_| {});
    assert_eq!(run.outcome, Outcome::Completed);
    assert_eq!(run.t, 2.0);
    assert!(
        rel_diff(run.y[0], 1.763234540172087, 0.0) < 1e-10,
        "{:?}",
        run.y
    );
    assert!(
        rel_diff(run.y[1], -0.8356886819301910, 0.0) < 1e-9,
        "{:?}",
        run.y
    );
    let s = run.stats;
    let near = |ours: usize, his: usize| (ours as f64 / his as f64 - 1.0).abs() < 0.03;
    assert!(near(s.steps, 1469), "{s:?}");
    assert!(near(s.accepted, 1348), "{s:?}");
    assert!(near(s.rhs_evaluations, 21553), "{s:?}");
    assert!((s.rejected as f64 - 120.0).abs() <= 12.0, "{s:?}");
}

/// The Arenstorf orbit of the restricted three-body problem (Hairer,
/// Nørsett, Wanner, Sec. II.0): periodic with period T, so one period
/// brings it back to its start, to within what the tolerance allows; the
/// error shrinks with the tolerance.
#[test]
#[allow(clippy::excessive_precision)] // the digits as published
fn the_arenstorf_orbit_closes_after_one_period() {
    let mu = 0.012277471;
    let mu1 = 1.0 - mu;
    let f = move |_t: f64, y: &[f64; 4]| {
        let (x, yy) = (y[0], y[1]);
        let d1 = ((x + mu).powi(2) + yy * yy).powf(1.5);
        let d2 = ((x - mu1).powi(2) + yy * yy).powf(1.5);
        [
            y[2],
            y[3],
            x + 2.0 * y[3] - mu1 * (x + mu) / d1 - mu * (x - mu1) / d2,
            yy - 2.0 * y[2] - mu1 * yy / d1 - mu * yy / d2,
        ]
    };
    let y0 = [0.994, 0.0, 0.0, -2.00158510637908252240537862224];
    let period = 17.0652165601579625588917206249;
    let error = |tol: f64| {
        let params = Dop853Params {
            rtol: tol,
            atol: tol,
            ..Dop853Params::default()
        };
        let run = integrate(&f, 0.0, y0, period, &params, |_| {});
        assert_eq!(run.outcome, Outcome::Completed);
        run.y
            .iter()
            .zip(&y0)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let (coarse, fine) = (error(1e-8), error(1e-12));
    assert!(fine < 1e-7, "{fine:e}");
    assert!(fine < coarse / 100.0, "{coarse:e} {fine:e}");
}

/// y′ = 7t⁶, y(0) = 0: y = t⁷ exactly. An 8th-order method integrates a
/// degree-6 right-hand side in t exactly whatever its step sizes, but only
/// with the right nodes c_i (the stages sample f at t + c_i h).
#[test]
fn a_time_dependent_right_hand_side_is_integrated_exactly() {
    let f = |t: f64, _y: &[f64; 1]| [7.0 * t.powi(6)];
    let params = Dop853Params {
        rtol: 1e-6,
        atol: 1e-6,
        ..Dop853Params::default()
    };
    let run = integrate(&f, 0.0, [0.0], 2.0, &params, |_| {});
    assert_eq!(run.outcome, Outcome::Completed);
    assert!(rel_diff(run.y[0], 128.0, 0.0) < 1e-14, "{}", run.y[0]);
    // The dense output too, between the steps.
    let mut worst = 0.0f64;
    let run = integrate(&f, 0.0, [0.0], 2.0, &params, |s| {
        for k in 1..10 {
            let t = s.t_old + (s.t_new - s.t_old) * k as f64 / 10.0;
            worst = worst.max((s.eval(t)[0] - t.powi(7)).abs());
        }
    });
    assert!(run.stats.accepted > 1);
    assert!(worst < 1e-12, "{worst:e}");
}

/// Order ≈ 8: with fixed steps h and h/2 on y″ = −y (y = cos t), the error
/// at t = 10 falls by about 2⁸.
#[test]
fn the_order_of_convergence_is_eight() {
    let f = |_t: f64, y: &[f64; 2]| [y[1], -y[0]];
    let error = |h: f64| {
        let params = Dop853Params {
            rtol: 1.0,
            atol: 1.0,
            first_step: Some(h),
            max_step: Some(h),
            ..Dop853Params::default()
        };
        let run = integrate(&f, 0.0, [1.0, 0.0], 10.0, &params, |_| {});
        (run.y[0] - 10f64.cos()).abs()
    };
    let (e1, e2) = (error(0.5), error(0.25));
    let order = (e1 / e2).log2();
    assert!((order - 8.0).abs() < 0.5, "{e1:e} {e2:e}: order {order}");
}

/// Leaving the validity region is located on the dense output: y = sin t
/// must stay below 1/2, which it leaves at π/6.
#[test]
fn leaving_the_valid_region_is_located_and_reported() {
    struct Bounded;
    impl Problem<2> for Bounded {
        fn rhs(&self, _t: f64, y: &[f64; 2]) -> [f64; 2] {
            [y[1], -y[0]]
        }
        fn check(&self, y: &[f64; 2]) -> Result<(), String> {
            if y[0] < 0.5 {
                Ok(())
            } else {
                Err("y < 1/2".into())
            }
        }
    }
    let params = Dop853Params {
        rtol: 1e-12,
        atol: 1e-12,
        ..Dop853Params::default()
    };
    let mut last = None;
    let run = integrate(&Bounded, 0.0, [0.0, 1.0], 10.0, &params, |s| {
        last = Some(s.clone())
    });
    let Outcome::LeftValidRegion { t, condition } = &run.outcome else {
        panic!("{:?}", run.outcome)
    };
    assert_eq!(condition, "y < 1/2");
    let pi6 = std::f64::consts::FRAC_PI_6;
    assert!((t - pi6).abs() < 1e-10, "{t} against {pi6}");
    // On the interpolant the crossing is bracketed to EVENT_TOLERANCE.
    let step = last.unwrap();
    assert_eq!(step.t_new, *t);
    assert!(step.eval(*t)[0] < 0.5 && step.eval(t + EVENT_TOLERANCE * 2.0)[0] >= 0.5);
    assert_eq!(run.y, step.eval(*t));
}

/// Where the equations are undefined past the boundary (NaN beyond it, as
/// a design's response table ends), the exit is still `left_valid_region`
/// at the crossing, to the exit tolerance, not `diverged`: y = sin t with
/// f NaN for y ≥ 1/2 leaves at π/6.
#[test]
fn leaving_where_the_equations_end_is_a_validity_exit() {
    struct Edge;
    impl Problem<2> for Edge {
        fn rhs(&self, _t: f64, y: &[f64; 2]) -> [f64; 2] {
            if y[0] < 0.5 {
                [y[1], -y[0]]
            } else {
                [f64::NAN; 2]
            }
        }
        fn check(&self, y: &[f64; 2]) -> Result<(), String> {
            if y[0] < 0.5 {
                Ok(())
            } else {
                Err("y < 1/2".into())
            }
        }
    }
    let run = integrate(
        &Edge,
        0.0,
        [0.0, 1.0],
        10.0,
        &Dop853Params::default(),
        |_| {},
    );
    let Outcome::LeftValidRegion { t, condition } = &run.outcome else {
        panic!("{:?}", run.outcome)
    };
    assert_eq!(condition, "y < 1/2");
    let pi6 = std::f64::consts::FRAC_PI_6;
    assert!((t - pi6).abs() < 1e-8, "{t} against {pi6}");
    assert!(run.y[0] < 0.5 && run.t <= *t, "{:?} at {}", run.y, run.t);
    // A NaN inside the region is still a divergence.
    let inside = |_t: f64, y: &[f64; 1]| if y[0] > 1.5 { [f64::NAN] } else { [1.0] };
    let run = integrate(&inside, 0.0, [1.0], 2.0, &Dop853Params::default(), |_| {});
    assert!(
        matches!(run.outcome, Outcome::Diverged { .. }),
        "{:?}",
        run.outcome
    );
}

#[test]
fn a_blow_up_ends_as_diverged_or_too_small_a_step_never_quietly() {
    // y′ = y², y(0) = 1: y = 1/(1 − t) blows up at t = 1.
    let f = |_t: f64, y: &[f64; 1]| [y[0] * y[0]];
    let run = integrate(&f, 0.0, [1.0], 2.0, &Dop853Params::default(), |_| {});
    assert!(
        matches!(
            run.outcome,
            Outcome::Diverged { .. } | Outcome::StepSizeTooSmall { .. }
        ),
        "{:?}",
        run.outcome
    );
    assert!((run.t - 1.0).abs() < 1e-6, "{}", run.t);
    let few = Dop853Params {
        max_steps: 3,
        ..Dop853Params::default()
    };
    let g = |_t: f64, y: &[f64; 1]| [-y[0]];
    let run = integrate(&g, 0.0, [1.0], 100.0, &few, |_| {});
    assert!(
        matches!(run.outcome, Outcome::MaxStepsReached { .. }),
        "{:?}",
        run.outcome
    );
    assert_eq!(run.stats.steps, 3);
}

/// Quadratures ride along: for y″ = −y from (1, 0), w′ = ẏ² = sin²t gives
/// w(T) = T/2 − sin(2T)/4, at the end and on the dense output.
#[test]
fn quadratures_are_integrated_with_the_state() {
    struct Oscillator;
    impl Problem<2, 1> for Oscillator {
        fn rhs(&self, _t: f64, y: &[f64; 2]) -> [f64; 2] {
            [y[1], -y[0]]
        }
        fn quadrature(&self, _t: f64, y: &[f64; 2]) -> [f64; 1] {
            [y[1] * y[1]]
        }
    }
    let exact = |t: f64| t / 2.0 - (2.0 * t).sin() / 4.0;
    let mut worst = 0.0f64;
    let run = integrate(
        &Oscillator,
        0.0,
        [1.0, 0.0],
        20.0,
        &Dop853Params::default(),
        |s| {
            let t = 0.5 * (s.t_old + s.t_new);
            worst = worst.max((s.eval_quadratures(t)[0] - exact(t)).abs());
        },
    );
    assert_eq!(run.outcome, Outcome::Completed);
    assert!(
        (run.w[0] - exact(20.0)).abs() < 1e-9,
        "{}",
        run.w[0] - exact(20.0)
    );
    assert!(worst < 1e-9, "{worst:e}");
}
