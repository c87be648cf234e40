//! Settings of root finding, as faer's `EvdParams` are for its
//! eigensolvers: the kernel and the iteration's limit.

/// Which implementation finds the roots. Both give roots with guaranteed
/// radii and the same verdicts (tested on every test polynomial); the
/// approximations differ in their last bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kernel {
    /// The plain route a reader meets first: Aberth's iteration one
    /// approximation at a time in Gauss–Seidel order
    /// (`roots/aberth/scalar.rs`), the Weierstrass–Gerschgorin radii by
    /// their scalar formula ([`crate::roots::inclusion`]), one polynomial at
    /// a time, and the verdict from the general Routh table.
    Reference,
    /// The fast kernels where they apply: the SIMD lane forms of Aberth's
    /// iteration, of the radii and of the Routh tables, sixteen polynomials
    /// of one degree at a time in the batched route; the reference forms for
    /// the rest.
    #[default]
    Auto,
}

/// Settings of root finding: the defaults ([`Default`]) changed by the
/// `with_*` methods, as faer's parameter structs are (new settings can be
/// added without breaking a caller):
///
/// ```
/// use sailstab_poly::roots::{Kernel, RootParams};
/// let p = RootParams::default().with_kernel(Kernel::Reference).with_tight_radii(false);
/// assert_eq!((p.kernel, p.tight_radii, p.max_iterations), (Kernel::Reference, false, 200));
/// ```
///
/// and never by a struct literal from another crate:
///
/// ```compile_fail
/// use sailstab_poly::roots::{Kernel, RootParams};
/// let p = RootParams { max_iterations: 10, kernel: Kernel::Auto, tight_radii: true };
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct RootParams {
    /// Largest number of sweeps of Aberth's iteration over all
    /// approximations.
    pub max_iterations: usize,
    /// The implementation.
    pub kernel: Kernel,
    /// For a polynomial with coefficient errors ([`crate::poly::Poly::with_errors`]):
    /// whether its own radii are recomputed from a residual in
    /// double-double before they are widened, and Rouché's radius tried
    /// beside the widened one (tight: about 1e-16 of the roots, some
    /// 50 µs for degree 6), or the radii kept from the double Horner's
    /// rounding bound and widened by Weierstrass–Gerschgorin's bound alone
    /// (about 1e-14 of the roots, enough where no disc comes near the
    /// question asked). Both are guaranteed.
    pub tight_radii: bool,
}

impl Default for RootParams {
    fn default() -> Self {
        RootParams {
            max_iterations: 200,
            kernel: Kernel::Auto,
            tight_radii: true,
        }
    }
}

impl RootParams {
    /// The default settings with the reference kernel.
    pub fn reference() -> Self {
        RootParams::default().with_kernel(Kernel::Reference)
    }

    /// The same settings with the kernel `kernel`.
    pub fn with_kernel(self, kernel: Kernel) -> Self {
        RootParams { kernel, ..self }
    }

    /// The same settings with `tight_radii`.
    pub fn with_tight_radii(self, tight_radii: bool) -> Self {
        RootParams {
            tight_radii,
            ..self
        }
    }

    /// The same settings with at most `max_iterations` sweeps.
    pub fn with_max_iterations(self, max_iterations: usize) -> Self {
        RootParams {
            max_iterations,
            ..self
        }
    }
}
