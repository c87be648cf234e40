//! The d'Alembert engine on a design that is not in the paper: the MM sail
//! with its damped mass sliding across the rod (`CrossMassGeometry`), next
//! to the MM sail and the MA sail with an internal torsion spring, all from
//! geometry alone. Run: `cargo run --release -p sailstab-model --example new_design`.

use sailstab_model::dalembert::Engine;
use sailstab_model::geometry::{CrossMassGeometry, MaInternalGeometry, MmGeometry};
use sailstab_model::linearise::linearise;
use sailstab_model::ma::DEFAULT;
use sailstab_model::mm::MmSpec;
use sailstab_model::sail::Sail;
use sailstab_poly::poly::Poly;
use sailstab_poly::verdict::classify;

fn report<S: Sail<8>>(name: &str, sail: &S) -> Result<(), Box<dyn std::error::Error>> {
    let lin = linearise(sail)?;
    let p = Poly::new(&lin.char_poly)?;
    let roots = p.roots()?;
    let v = classify(&p, &roots);
    println!("{name}: equilibrium {:?}", lin.equilibrium.state);
    for r in &roots.roots {
        println!(
            "  lambda = {:+.6e} {:+.6e}i  (radius {:.1e}, x{})",
            r.re, r.im, r.radius, r.multiplicity
        );
    }
    println!("  verdict: {}\n", v.stability.as_str());
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let p = MmSpec {
        gamma: 0.04,
        ..MmSpec::default()
    }
    .resolve()?;
    report("MM sail (mass along the rod)", &Engine(MmGeometry(p)))?;
    report(
        "cross-mass sail (mass across the rod)",
        &Engine(CrossMassGeometry(p)),
    )?;
    report(
        "MA sail, internal torsion spring",
        &Engine(MaInternalGeometry(DEFAULT)),
    )?;
    Ok(())
}
