//! Designs as sails (`sailstab_sails::design`): the shipped designs against
//! the models and engine geometries they describe, on response tables, on
//! both routes, and under random edits.

mod shipped_designs {
    #![allow(unused_imports)]
    use sailstab_design::compiled::Route;
    use sailstab_design::file::*;
    use sailstab_model::dalembert::Engine;
    use sailstab_model::geometry::{
        CrossMassGeometry, MaGeometry, MaInternalGeometry, SimpleGeometry,
    };
    use sailstab_model::linearise::linearise;
    use sailstab_model::sail::Sail;
    use sailstab_sails::any::*;
    use sailstab_sails::design::*;
    use sailstab_testkit::max_rel_diff;
    use std::sync::Arc;

    fn load(name: &str) -> Arc<Design> {
        let path = format!("{}/../../data/designs/{name}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        Arc::new(Design::parse(&text).unwrap_or_else(|e| panic!("{path}:{e}")))
    }

    /// The design's equations against a sail's at random states near `base`,
    /// and their equilibria and characteristic polynomials (each test runs
    /// three parameter points).
    fn same<const N: usize>(a: &impl Sail<N>, b: &impl Sail<N>, base: [f64; N], seed: u64) {
        let mut s = sailstab_testkit::Stream::new(seed);
        for _ in 0..50 {
            let z: [f64; N] = std::array::from_fn(|i| base[i] + 0.2 * s.signed());
            let (x, y) = (a.rhs(&z), b.rhs(&z));
            assert!(max_rel_diff(&x, &y, 1e-3) < 1e-12, "{x:?}\n{y:?}");
            assert_eq!(
                a.dissipated_power(&z).is_some(),
                b.dissipated_power(&z).is_some()
            );
        }
        let (la, lb) = (linearise(a).unwrap(), linearise(b).unwrap());
        assert!(max_rel_diff(&la.equilibrium.state, &lb.equilibrium.state, 1e-3) < 1e-12);
        assert!(max_rel_diff(&la.char_poly, &lb.char_poly, 0.0) < 1e-12);
    }

    fn values(d: &Design, by_name: impl Fn(&str) -> f64) -> Vec<f64> {
        d.params.iter().map(|p| by_name(&p.name)).collect()
    }

    #[test]
    fn simple_cross_mass_and_the_two_ma_are_the_engine_geometries() {
        use sailstab_model::params::Value;
        let mut seed = 3;
        for (delta0, phi_ratio) in [(0.0, 1.05), (0.1, 1.2), (0.3, 1.5)] {
            let d = load("simple.toml");
            let spec = sailstab_model::simple::SimpleSpec {
                delta0,
                phi: Value::Ratio(phi_ratio),
            };
            let p = spec.resolve().unwrap();
            let v = values(&d, |n| if n == "delta0" { p.delta0 } else { p.phi });
            seed += 1;
            same(
                &DesignEngine(DesignGeometry::<3>::new(d, v).unwrap()),
                &Engine(SimpleGeometry(p)),
                [0.0; 6],
                seed,
            );
        }
        for (delta0, epsilon, phi_ratio, k_ratio, gamma) in [
            (0.0, 0.1, 1.05, 1.1, 0.01),
            (0.1, 0.25, 1.15, 4.6869, 0.04),
            (0.3, 0.4, 1.2, 2.0, 0.1),
        ] {
            let d = load("cross-mass.toml");
            let spec = sailstab_model::mm::MmSpec {
                delta0,
                epsilon,
                phi: Value::Ratio(phi_ratio),
                k: Value::Ratio(k_ratio),
                gamma,
            };
            let p = spec.resolve().unwrap();
            let by = |n: &str| match n {
                "delta0" => p.delta0,
                "epsilon" => p.epsilon,
                "phi" => p.phi,
                "k" => p.k,
                _ => p.gamma,
            };
            let v = values(&d, by);
            seed += 1;
            same(
                &DesignEngine(DesignGeometry::<4>::new(d, v).unwrap()),
                &Engine(CrossMassGeometry(p)),
                [0.0; 8],
                seed,
            );
        }
        for (delta0, phi, k, gamma, alpha0) in [
            (0.1, 0.2, 1.0, 0.1, 1.0),
            (0.0, 0.1, 0.5, 0.02, 0.8),
            (0.3, 0.3, 2.0, 0.5, 1.3),
        ] {
            let p = sailstab_model::ma::MaParams::new(delta0, phi, k, gamma, alpha0).unwrap();
            let by = |n: &str| match n {
                "delta0" => p.delta0,
                "phi" => p.phi,
                "k" => p.k,
                "gamma" => p.gamma,
                _ => p.alpha0,
            };
            let mut base = [0.0; 8];
            base[3] = p.alpha0;
            let d = load("ma-internal.toml");
            let v = values(&d, by);
            seed += 1;
            same(
                &DesignEngine(DesignGeometry::<4>::new(d, v.clone()).unwrap()),
                &Engine(MaInternalGeometry(p)),
                base,
                seed,
            );
            let d = load("ma.toml");
            same(
                &DesignEngine(DesignGeometry::<4>::new(d, v).unwrap()),
                &Engine(MaGeometry(p)),
                base,
                seed + 100,
            );
        }
    }
}

mod response_tables {
    #![allow(unused_imports)]
    use num_complex::Complex64;
    use sailstab_design::compiled::Route;
    use sailstab_design::file::*;
    use sailstab_sails::any::*;
    use sailstab_sails::any::{AnySail, SailSpec};
    use sailstab_sails::design::*;
    use std::sync::Arc;

    fn path(name: &str) -> std::path::PathBuf {
        format!("{}/../../data/designs/{name}", env!("CARGO_MANIFEST_DIR")).into()
    }

    fn text(name: &str) -> String {
        std::fs::read_to_string(path(name)).unwrap()
    }

    /// A design's text with its tables from `tables` (path → CSV).
    fn with_tables(text: &str, tables: &[(&str, String)]) -> Arc<Design> {
        let lookup = |p: &str| {
            tables
                .iter()
                .find(|(q, _)| *q == p)
                .map(|(_, t)| t.clone())
                .ok_or_else(|| format!("no table {p}"))
        };
        Arc::new(Design::parse_with(text, &lookup).unwrap_or_else(|e| panic!("{e}")))
    }

    /// The law (f_x, f_y) at every `step` degrees over [−90°, 90°], as CSV.
    fn sampled(step: f64, law: impl Fn(f64) -> (f64, f64)) -> String {
        let mut t = String::from("angle,fx,fy\n");
        let n = (180.0 / step).round() as i64;
        for i in 0..=n {
            let a = (-90.0 + step * i as f64).to_radians();
            let (x, y) = law(a);
            t.push_str(&format!("{a:e},{x:e},{y:e}\n"));
        }
        t
    }

    fn ideal(a: f64) -> (f64, f64) {
        (-a.cos().powi(2) * a.sin(), a.cos().powi(3))
    }

    fn grating(lateral: f64) -> impl Fn(f64) -> (f64, f64) {
        move |a: f64| (a.cos().powi(2) * (lateral - a.sin()), a.cos().powi(3))
    }

    /// The eigenvalues of the design at the parameters `given` over its
    /// defaults.
    fn eigenvalues(d: &Arc<Design>, given: &[(&str, f64)]) -> Vec<Complex64> {
        let mut spec = SailSpec::design(d.clone());
        for (n, v) in given {
            spec = spec.with(n, *v).unwrap();
        }
        let sail: AnySail = spec.resolve().unwrap();
        let lin = sail.linearise().unwrap();
        let roots = sailstab_poly::poly::Poly::new(&lin.char_poly)
            .unwrap()
            .roots()
            .unwrap();
        roots
            .roots
            .iter()
            .map(|r| Complex64::new(r.re, r.im))
            .collect()
    }

    /// The largest distance from an eigenvalue of `a` to the nearest of
    /// `b`'s, relative to the largest modulus.
    fn distance(a: &[Complex64], b: &[Complex64]) -> f64 {
        let scale = b.iter().map(|z| z.norm()).fold(0.0, f64::max);
        a.iter()
            .map(|z| {
                b.iter()
                    .map(|w| (z - w).norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
            / scale
    }

    const POINTS: [&[(&str, f64)]; 3] = [
        &[],
        &[("gamma", 0.04), ("k", 0.006)],
        &[("epsilon", 0.2), ("phi", 0.9), ("k", 0.02)],
    ];

    /// mm-table.toml (the ideal mirror at every degree) has mm.toml's
    /// eigenvalues to the spline's accuracy, and the error falls by more
    /// than 6× when the table's step halves (the Jacobian reads the
    /// spline's first derivative, O(h³)).
    #[test]
    fn the_tabulated_ideal_mirror_is_mm_toml() {
        let shipped = Arc::new(Design::read(&path("mm-table.toml")).unwrap());
        let formula = Arc::new(Design::read(&path("mm.toml")).unwrap());
        let source = text("mm-table.toml");
        let at = |step: f64| with_tables(&source, &[("tables/mm-ideal.csv", sampled(step, ideal))]);
        let (coarse, fine) = (at(2.0), at(1.0));
        for given in POINTS {
            let exact = eigenvalues(&formula, given);
            let e_shipped = distance(&eigenvalues(&shipped, given), &exact);
            let e2 = distance(&eigenvalues(&coarse, given), &exact);
            let e1 = distance(&eigenvalues(&fine, given), &exact);
            assert!(e_shipped < 5e-6, "{given:?}: {e_shipped:.2e}");
            assert!(
                (e_shipped - e1).abs() <= 1e-12,
                "{given:?}: {e_shipped:.2e} {e1:.2e}"
            );
            assert!(e2 / e1 > 6.0, "{given:?}: 2°: {e2:.2e}, 1°: {e1:.2e}");
        }
    }

    /// A two-axis table constant along the wavelength is the one-axis
    /// table; one that varies is its formula twin's law at every
    /// wavelength (the law is linear in λ, which the spline holds exactly:
    /// what differs is the angle's spline error, as on one axis).
    #[test]
    fn two_axis_tables_against_one_axis_and_formulas() {
        let two_axes = |lambdas: &[f64], law: &dyn Fn(f64, f64) -> (f64, f64)| {
            let mut t = String::from("wavelength,angle,fx,fy\n");
            for &w in lambdas {
                for i in 0..=180 {
                    let a = (-90.0 + i as f64).to_radians();
                    let (x, y) = law(a, w);
                    t.push_str(&format!("{w:e},{a:e},{x:e},{y:e}\n"));
                }
            }
            t
        };
        let lambdas = [0.8, 0.9, 1.0, 1.1, 1.2, 1.3];
        // Constant in λ.
        let source = text("mm-table.toml");
        let one = with_tables(&source, &[("tables/mm-ideal.csv", sampled(1.0, ideal))]);
        let constant = source.replace(
            "response = { table = \"tables/mm-ideal.csv\" }",
            "response = { table = \"tables/mm-2d.csv\", wavelength = \"1.05 + 0.1*xi\" }",
        );
        let two = with_tables(
            &constant,
            &[("tables/mm-2d.csv", two_axes(&lambdas, &|a, _| ideal(a)))],
        );
        for given in POINTS {
            let d = distance(&eigenvalues(&two, given), &eigenvalues(&one, given));
            assert!(d <= 1e-12, "{given:?}: {d:.2e}");
        }
        // Varying in λ: f_x = cos²ϑ (0.05 λ − sin ϑ) against the formulas.
        let param = "[parameters]\nlambda = { default = 1.0, min = 0.8, max = 1.3 }\n";
        let table = text("grating-table.toml")
            .replacen("[parameters]\n", param, 1)
            .replace(
                "response = { table = \"tables/grating.csv\" }",
                "response = { table = \"tables/grating-2d.csv\", wavelength = \"lambda\" }",
            );
        let law = |a: f64, w: f64| grating(0.05 * w)(a);
        let table = with_tables(
            &table,
            &[("tables/grating-2d.csv", two_axes(&lambdas, &law))],
        );
        let twin = text("grating.toml")
            .replacen("[parameters]\n", param, 1)
            .replace("(0.05 - sin", "(0.05*lambda - sin");
        let twin = Arc::new(Design::parse(&twin).unwrap());
        let one_axis = Arc::new(Design::read(&path("grating-table.toml")).unwrap());
        let formula = Arc::new(Design::read(&path("grating.toml")).unwrap());
        let tolerance = 10.0 * distance(&eigenvalues(&one_axis, &[]), &eigenvalues(&formula, &[]));
        for lambda in [0.85, 1.0, 1.17, 1.3] {
            let given = [("lambda", lambda)];
            let d = distance(&eigenvalues(&table, &given), &eigenvalues(&twin, &given));
            assert!(
                d <= tolerance,
                "λ = {lambda}: {d:.2e} (tolerance {tolerance:.2e})"
            );
        }
        assert!(tolerance < 1e-4, "{tolerance:.2e}");
    }

    /// grating-table.toml against its formula twin grating.toml: the same
    /// eigenvalues to the spline's accuracy over Γ, on both routes.
    #[test]
    fn the_grating_table_is_its_formula_twin() {
        let table = Arc::new(Design::read(&path("grating-table.toml")).unwrap());
        let reference = Arc::new((*table).clone().with_route(Route::Reference));
        let twin = Arc::new(Design::read(&path("grating.toml")).unwrap());
        for gamma in [0.001, 0.01, 0.1, 1.0] {
            let given = [("gamma", gamma)];
            let exact = eigenvalues(&twin, &given);
            let fast = eigenvalues(&table, &given);
            assert!(distance(&fast, &exact) < 5e-6, "Γ = {gamma}");
            assert!(
                distance(&eigenvalues(&reference, &given), &fast) < 1e-13,
                "Γ = {gamma}: the routes differ"
            );
        }
    }

    /// A table's problems are refused at the design's `response` with the
    /// table's own line; a design given as text reads no table file.
    #[test]
    fn table_problems_name_the_table_and_its_line() {
        let source = text("mm-table.toml");
        let mut bad = sampled(1.0, ideal);
        bad = bad.replacen("\n-1.5533", "\n-1.5533x", 1);
        let lookup = |_: &str| Ok::<_, String>(bad.clone());
        let e = Design::parse_with(&source, &lookup).unwrap_err();
        assert!(
            e.message
                .starts_with("table 'tables/mm-ideal.csv':3: angle = '-1.5533"),
            "{e}"
        );
        let line = source
            .lines()
            .position(|l| l.contains("response = {"))
            .unwrap()
            + 1;
        assert_eq!(e.line, line, "{e}");
        let e = Design::parse(&source).unwrap_err();
        assert!(e.message.contains("reads no files"), "{e}");
        let two = source.replace(
            "response = { table = \"tables/mm-ideal.csv\" }",
            "response = { table = \"tables/mm-ideal.csv\", wavelength = \"1\" }",
        );
        let good = sampled(1.0, ideal);
        let lookup = |_: &str| Ok::<_, String>(good.clone());
        let e = Design::parse_with(&two, &lookup).unwrap_err();
        assert!(e.message.contains("no wavelength column"), "{e}");
    }
}

mod the_mm_design {
    #![allow(unused_imports)]
    use sailstab_design::compiled::Route;
    use sailstab_design::file::*;
    use sailstab_model::linearise::linearise;
    use sailstab_model::mm::MmSail;
    use sailstab_model::sail::Sail;
    use sailstab_sails::any::*;
    use sailstab_sails::design::*;
    use sailstab_testkit::max_rel_diff;
    use std::sync::Arc;

    fn shipped(name: &str) -> Arc<Design> {
        let path = format!("{}/../../data/designs/{name}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        Arc::new(Design::parse(&text).unwrap_or_else(|e| panic!("{path}:{e}")))
    }

    /// data/designs/mm.toml is the MM sail: the same equations of motion at
    /// random states, the same equilibrium and characteristic polynomial,
    /// at the defaults and at other parameter points.
    #[test]
    fn the_mm_design_is_the_mm_model() {
        let design = shipped("mm.toml");
        let mut s = sailstab_testkit::Stream::new(19);
        for (delta0, epsilon, phi_ratio, k_ratio, gamma) in [
            (0.0, 0.1, 1.05, 1.1, 0.01),
            (0.1, 0.1, 1.15, 4.6869, 0.04),
            (0.3, 0.35, 1.2, 2.0, 0.1),
        ] {
            let spec = sailstab_sails::any::SailSpec::new(sailstab_sails::any::Model::Mm)
                .with("delta0", delta0)
                .and_then(|s| s.with("epsilon", epsilon))
                .and_then(|s| s.with("phi_ratio", phi_ratio))
                .and_then(|s| s.with("k_ratio", k_ratio))
                .and_then(|s| s.with("gamma", gamma))
                .unwrap();
            let values = spec.resolve().unwrap().values();
            let p = sailstab_model::mm::MmParams {
                delta0,
                epsilon,
                phi: values.get("phi").unwrap(),
                k: values.get("k").unwrap(),
                gamma,
            };
            let hand = MmSail::new(p);
            // The design's parameters in its file's order (sorted names).
            let by_name = |n: &str| match n {
                "delta0" => p.delta0,
                "epsilon" => p.epsilon,
                "phi" => p.phi,
                "k" => p.k,
                _ => p.gamma,
            };
            let vals: Vec<f64> = design.params.iter().map(|q| by_name(&q.name)).collect();
            let file = DesignEngine(DesignGeometry::<4>::new(design.clone(), vals).unwrap());
            for _ in 0..50 {
                let z: [f64; 8] = std::array::from_fn(|_| 0.3 * s.signed());
                let (a, b) = (file.rhs(&z), hand.rhs(&z));
                assert!(max_rel_diff(&a, &b, 1e-3) < 1e-12, "{a:?}\n{b:?}");
                let (w1, w2) = (
                    file.dissipated_power(&z).unwrap(),
                    hand.dissipated_power(&z).unwrap(),
                );
                assert!((w1 - w2).abs() <= 1e-14 * w2.abs().max(1e-3));
                let (e1, e2) = (
                    file.intercepted_power(&z).unwrap(),
                    hand.intercepted_power(&z).unwrap(),
                );
                assert!((e1 - e2).abs() <= 1e-13 * e2.abs());
            }
            let (l1, l2) = (linearise(&file).unwrap(), linearise(&hand).unwrap());
            assert!(max_rel_diff(&l1.equilibrium.state, &l2.equilibrium.state, 1e-3) < 1e-12);
            assert!(
                max_rel_diff(&l1.char_poly, &l2.char_poly, 0.0) < 1e-12,
                "{:?}\n{:?}",
                l1.char_poly,
                l2.char_poly
            );
        }
    }
}

mod mutations {
    #![allow(unused_imports)]
    use proptest::prelude::*;
    use sailstab_design::compiled::Route;
    use sailstab_design::file::*;
    use sailstab_sails::any::SailSpec;
    use sailstab_sails::any::*;
    use sailstab_sails::design::*;
    use std::sync::Arc;

    const SHIPPED: [&str; 9] = [
        "mm.toml",
        "simple.toml",
        "ma.toml",
        "ma-internal.toml",
        "cross-mass.toml",
        "pendulum.toml",
        "mm-table.toml",
        "grating-table.toml",
        "grating.toml",
    ];

    fn text(name: &str) -> String {
        std::fs::read_to_string(format!(
            "{}/../../data/designs/{name}",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap()
    }

    /// Whatever parses goes the whole way: the sail at its defaults, its
    /// equilibrium and linearisation, and the equations away from rest;
    /// every failure is an error, not a panic.
    fn all_the_way(text: &str) -> Result<(), TestCaseError> {
        all_the_way_with(text, &shipped_table)
    }

    /// A shipped table, by the path a design names it with.
    fn shipped_table(path: &str) -> Result<String, String> {
        std::fs::read_to_string(format!(
            "{}/../../data/designs/{path}",
            env!("CARGO_MANIFEST_DIR")
        ))
        .map_err(|e| e.to_string())
    }

    fn all_the_way_with(text: &str, tables: TableSource) -> Result<(), TestCaseError> {
        match Design::parse_with(text, tables) {
            Err(e) => prop_assert!(e.line >= 1 && e.column >= 1),
            Ok(d) => {
                if let Ok(sail) = SailSpec::design(Arc::new(d)).resolve() {
                    let _ = sail.linearise();
                    let _ = sail.rhs(&vec![0.01; sail.dim()]);
                    let _ = sail.dissipated_power(&vec![0.01; sail.dim()]);
                }
            }
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        /// Random edits of a shipped file (a character replaced, deleted or
        /// inserted, several times) never panic: the file is refused with a
        /// position, or it parses and the sail built from it answers or
        /// fails with an error.
        #[test]
        fn mutated_files_never_panic(
            file in 0usize..SHIPPED.len(),
            edits in proptest::collection::vec((any::<u16>(), 0u8..3, "[-+*/^()=\\[\\]{}\",.a-z0-9 \n]"), 1..6)
        ) {
            let mut text: Vec<char> = text(SHIPPED[file]).chars().collect();
            for (at, kind, ch) in edits {
                let i = at as usize % text.len().max(1);
                let c = ch.chars().next().unwrap_or(' ');
                match kind {
                    0 => text[i] = c,
                    1 => { text.remove(i); }
                    _ => text.insert(i, c),
                }
            }
            all_the_way(&text.into_iter().collect::<String>())?;
        }

        /// Random edits of a shipped response table never panic: the
        /// design is refused with a position, or it answers or fails with
        /// an error.
        #[test]
        fn mutated_tables_never_panic(
            which in 0usize..2,
            edits in proptest::collection::vec((any::<u16>(), 0u8..3, "[-+.,e0-9 \n#a-z]"), 1..6)
        ) {
            let (design, table) = [
                ("mm-table.toml", "tables/mm-ideal.csv"),
                ("grating-table.toml", "tables/grating.csv"),
            ][which];
            let mut csv: Vec<char> = shipped_table(table).unwrap().chars().collect();
            for (at, kind, ch) in edits {
                let i = at as usize % csv.len().max(1);
                let c = ch.chars().next().unwrap_or(' ');
                match kind {
                    0 => csv[i] = c,
                    1 => { csv.remove(i); }
                    _ => csv.insert(i, c),
                }
            }
            let csv: String = csv.into_iter().collect();
            all_the_way_with(&text(design), &|_| Ok(csv.clone()))?;
        }

        /// Random bytes never panic.
        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
            all_the_way(&String::from_utf8_lossy(&bytes))?;
        }
    }
}

mod routes {
    #![allow(unused_imports)]
    use sailstab_design::compiled::Route;
    use sailstab_design::file::*;
    use sailstab_sails::any::*;
    use sailstab_sails::design::*;
    use std::sync::Arc;
    const SHIPPED: [&str; 9] = [
        "mm.toml",
        "ma.toml",
        "ma-internal.toml",
        "pendulum.toml",
        "simple.toml",
        "cross-mass.toml",
        "mm-table.toml",
        "grating-table.toml",
        "grating.toml",
    ];

    fn shipped(name: &str) -> Design {
        let path = format!("{}/../../data/designs/{name}", env!("CARGO_MANIFEST_DIR"));
        Design::read(std::path::Path::new(&path)).unwrap()
    }

    /// The design sail on the compiled route and on the reference route:
    /// the same characteristic polynomial at the equilibrium.
    #[test]
    fn both_routes_give_the_same_linearisation() {
        use sailstab_sails::design::DesignSail;
        for name in SHIPPED {
            let design = shipped(name);
            let values = design.defaults();
            let fast = DesignSail::new(Arc::new(design.clone()), values.clone()).unwrap();
            let slow =
                DesignSail::new(Arc::new(design.with_route(Route::Reference)), values).unwrap();
            let (a, b) = (
                sailstab_sails::any::AnySail::Design(fast)
                    .linearise()
                    .unwrap(),
                sailstab_sails::any::AnySail::Design(slow)
                    .linearise()
                    .unwrap(),
            );
            assert!(
                sailstab_testkit::max_rel_diff(&a.char_poly, &b.char_poly, 1e-12) <= 1e-12,
                "{name}: {:?} against {:?}",
                a.char_poly,
                b.char_poly
            );
        }
    }
}
