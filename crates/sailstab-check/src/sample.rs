//! Reproducible random parameter points, from the workspace's one
//! pseudo-random stream ([`sailstab_testkit::Stream`], xorshift64).

use sailstab_model::ma::MaParams;
use sailstab_model::mm::{self, MmParams};
use sailstab_model::params::Value;
use sailstab_model::simple::{self, SimpleParams, SimpleSpec};
use sailstab_testkit::Stream;

/// A seeded stream of parameter points.
#[derive(Debug, Clone)]
pub struct Sampler(Stream);

impl Sampler {
    pub fn new(seed: u64) -> Self {
        // Zero is a fixed point of xorshift; mix the seed first.
        Sampler(Stream::new(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1))
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0.unit()
    }

    pub fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }

    pub fn log_uniform(&mut self, a: f64, b: f64) -> f64 {
        (a.ln() + (b.ln() - a.ln()) * self.unit()).exp()
    }

    /// An MM point: δ₀ ∈ [0, 1], ε ∈ [0.02, 0.5], φ/φ_min ∈ [1.02, 1.4]
    /// (φ < π/2 − 0.05), k/k_min ∈ [1.05, 40] (log), Γ ∈ [1e-3, 0.5] (log).
    pub fn mm(&mut self) -> MmParams {
        let delta0 = self.uniform(0.0, 1.0);
        let epsilon = self.uniform(0.02, 0.5);
        let phi = (self.uniform(1.02, 1.4) * mm::phi_min(delta0, epsilon))
            .min(std::f64::consts::FRAC_PI_2 - 0.05);
        let k = self.log_uniform(1.05, 40.0) * mm::k_min(delta0, epsilon, phi);
        let gamma = self.log_uniform(1e-3, 0.5);
        MmParams::new(delta0, epsilon, phi, k, gamma).unwrap_or_else(|_| mm_fallback())
    }

    /// A simple-sail point: δ₀ ∈ [0, 1], φ/φ_min ∈ [1.02, 1.5].
    pub fn simple(&mut self) -> SimpleParams {
        let delta0 = self.uniform(0.0, 1.0);
        let r = self.uniform(1.02, 1.5);
        let phi = (r * simple::phi_min(delta0)).min(std::f64::consts::FRAC_PI_2 - 0.05);
        SimpleSpec {
            delta0,
            phi: Value::Absolute(phi),
        }
        .resolve()
        .unwrap_or_else(|_| simple_fallback())
    }

    /// An MA point: δ₀ ∈ [0, 0.5], φ ∈ [0.1, 0.3], k ∈ [0.5, 3], Γ ∈ [0.02, 0.5]
    /// (log), α₀ ∈ [0.8, 1.2] (away from the pole at π/2).
    pub fn ma(&mut self) -> MaParams {
        let d = self.uniform(0.0, 0.5);
        let phi = self.uniform(0.1, 0.3);
        let k = self.uniform(0.5, 3.0);
        let g = self.log_uniform(0.02, 0.5);
        let a0 = self.uniform(0.8, 1.2);
        MaParams::new(d, phi, k, g, a0).unwrap_or(sailstab_model::ma::DEFAULT)
    }

    /// A small state offset in [−h, h].
    pub fn offset(&mut self, h: f64) -> f64 {
        self.uniform(-h, h)
    }
}

fn mm_fallback() -> MmParams {
    // The Sec. VI defaults always resolve.
    mm::MmSpec::default().resolve().unwrap_or(MmParams {
        delta0: 0.0,
        epsilon: 0.1,
        phi: 0.8,
        k: 0.004,
        gamma: 0.01,
    })
}

fn simple_fallback() -> SimpleParams {
    SimpleSpec::default().resolve().unwrap_or(SimpleParams {
        delta0: 0.0,
        phi: 0.8,
    })
}
