//! Nominal dimensional scales (paper Appendix C, Eq. `eq:MLT_scale_factors`)
//! and conversions of non-dimensional eigenvalues and times.

use crate::mm;
use serde::Serialize;

/// Speed of light in vacuum, m/s.
pub const C: f64 = 299_792_458.0;

/// The dimensional inputs of Appendix C.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NominalInputs {
    /// Mass of the reference 3D sail, kg (10⁻³).
    pub m_sail: f64,
    /// Area of the reference sail, m² (10).
    pub a_sail: f64,
    /// Final speed, m/s (0.2c).
    pub v_final: f64,
    /// Acceleration time, s (15 min).
    pub t_accel: f64,
    /// Area A of each point mirror, m² (10⁻²).
    pub area: f64,
    /// Half-length L of the sail, m (1).
    pub l: f64,
    /// δ₀ (0.1).
    pub delta0: f64,
    /// ε (0.1).
    pub epsilon: f64,
    /// φ/φ_min (1.15).
    pub phi_ratio: f64,
}

impl Default for NominalInputs {
    fn default() -> Self {
        NominalInputs {
            m_sail: 1e-3,
            a_sail: 10.0,
            v_final: 0.2 * C,
            t_accel: 15.0 * 60.0,
            area: 1e-2,
            l: 1.0,
            delta0: 0.1,
            epsilon: 0.1,
            phi_ratio: 1.15,
        }
    }
}

/// The MM sail's scale factors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Scales {
    /// Mirror mass m₁ = A ρ_sail, kg.
    pub m1: f64,
    /// m_s = M = 2m₁/(1 − ε), kg.
    pub m_s: f64,
    /// x_s = L, m.
    pub x_s: f64,
    /// t_s = √(MLc/(2I₀A)), s.
    pub t_s: f64,
    /// k_s = m_s/t_s², kg/s².
    pub k_s: f64,
    /// Γ_s = m_s/t_s, kg/s.
    pub gamma_s: f64,
    /// Peak intensity I₀, W/m², that gives the target acceleration.
    pub i0: f64,
}

impl Scales {
    /// Appendix C: the MM sail (mirrors of mass m₁ = Aρ_sail, ε = m₂/M) must
    /// reach the reference sail's acceleration a = v_final/t_accel. Its
    /// non-dimensional ÿ = 2(1 + δ₀)cos³φ (Sec. IV), so
    /// t_s = √(2(1 + δ₀)cos³φ · L / a) and I₀ = MLc/(2A t_s²).
    ///
    /// ```
    /// use sailstab_model::nominal::{NominalInputs, Scales};
    /// let s = Scales::from_inputs(&NominalInputs::default());
    /// assert!((s.t_s - 2.92e-3).abs() < 5e-6);   // Appendix C: t_s ≈ 2.92 × 10⁻³ s
    /// ```
    pub fn from_inputs(n: &NominalInputs) -> Scales {
        let rho = n.m_sail / n.a_sail;
        let m1 = n.area * rho;
        let m_s = 2.0 * m1 / (1.0 - n.epsilon);
        let phi = n.phi_ratio * mm::phi_min(n.delta0, n.epsilon);
        let a_target = n.v_final / n.t_accel;
        let ydd = 2.0 * (1.0 + n.delta0) * phi.cos().powi(3);
        let t_s = (ydd * n.l / a_target).sqrt();
        let i0 = m_s * n.l * C / (2.0 * n.area * t_s * t_s);
        Scales {
            m1,
            m_s,
            x_s: n.l,
            t_s,
            k_s: m_s / (t_s * t_s),
            gamma_s: m_s / t_s,
            i0,
        }
    }

    /// A non-dimensional rate or angular frequency (Re λ, Im λ) in 1/s (rad/s).
    pub fn per_second(&self, lambda: f64) -> f64 {
        lambda / self.t_s
    }

    /// A non-dimensional time in seconds.
    pub fn seconds(&self, t: f64) -> f64 {
        t * self.t_s
    }
}

/// The MA time scale from first principles, √(m₁Lc/(I₀A)): with it the
/// printed MA equations of motion follow from d'Alembert's principle.
pub fn ma_time_scale(m1: f64, l: f64, i0: f64, area: f64) -> f64 {
    (m1 * l * C / (i0 * area)).sqrt()
}

/// The MA time scale as printed in Eq. `eq:MLT_scale_factors_ma`,
/// √(MLc/(I₀A)) with M = 2m₁: larger by √2 than [`ma_time_scale`].
pub fn ma_time_scale_printed(m1: f64, l: f64, i0: f64, area: f64) -> f64 {
    (2.0 * m1 * l * C / (i0 * area)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn appendix_c_values() {
        // Appendix C: m_s ≈ 2.22e-6 kg, t_s ≈ 2.92e-3 s, k_s ≈ 0.260 kg/s²,
        // Γ_s ≈ 7.6e-4 kg/s, I₀ ≈ 3.9e9 W/m².
        let s = Scales::from_inputs(&NominalInputs::default());
        assert!((s.m_s - 2.22e-6).abs() < 5e-9);
        assert!((s.t_s - 2.92e-3).abs() < 5e-6);
        assert!((s.k_s - 0.260).abs() < 5e-4);
        assert!((s.gamma_s - 7.6e-4).abs() < 5e-6);
        assert!((s.i0 - 3.9e9).abs() < 5e7);
    }
}
