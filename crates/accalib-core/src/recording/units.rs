//! Raw units: bring ADC counts or readings with a large offset into the method's range
//! (docs/method.md 2.2 assumes |norm/g' − 1| small), by a nominal offset and scale or a coarse
//! fit to the static segments' means.
//!
//! Entry points: [`RawUnits`], [`RawUnits::resolve`].

use crate::recording::detect::Segmentation;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// How the readings' units relate to the method's range (docs/method.md 2.2 assumes |norm/g' − 1| small).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum RawUnits {
    /// Readings already in the unit of g' and near nominal.
    Physical,
    /// Subtract a nominal offset per axis; g' is then `scale` input units.
    Nominal {
        /// Offset per axis (input unit).
        offset: [f64; 3],
        /// Input units per g' (common to the three axes).
        scale: f64,
    },
    /// A coarse fit from the segment means: per-axis offset and a common scale.
    Auto,
}

impl RawUnits {
    /// The units to use for a segmentation: `Physical` becomes `Auto` when the median norm of
    /// the kept segments is not within [`crate::method::observe::UNIT_MISMATCH_LIMIT`] of g' (ADC
    /// counts, a large offset, another unit); an explicit choice is kept.
    pub fn resolve(self, seg: &Segmentation, g: f64) -> RawUnits {
        match self {
            RawUnits::Physical => {
                let mut norms: Vec<f64> = seg
                    .kept()
                    .map(|s| Vector3::from(s.mean).norm() / g)
                    .collect();
                norms.sort_by(|a, b| a.total_cmp(b));
                match norms.get(norms.len() / 2) {
                    Some(&m) if (m - 1.0).abs() > crate::method::observe::UNIT_MISMATCH_LIMIT => {
                        RawUnits::Auto
                    }
                    _ => RawUnits::Physical,
                }
            }
            other => other,
        }
    }
}

pub(crate) fn coarse_units(means: &[Vector3<f64>]) -> ([f64; 3], f64) {
    let mut offset = [0.0; 3];
    let mut scale = [0.0; 3];
    for k in 0..3 {
        let max = means.iter().map(|m| m[k]).fold(f64::NEG_INFINITY, f64::max);
        let min = means.iter().map(|m| m[k]).fold(f64::INFINITY, f64::min);
        offset[k] = 0.5 * (max + min);
        scale[k] = 0.5 * (max - min);
    }
    // With enough segments, a diagonal ellipsoid fit refines both:
    // Σ w_k u_k² + Σ v_k u_k = 1, offset_k = −v_k/(2 w_k), radius² = 1 + Σ w_k offset_k². It is
    // solved on the means centred and scaled by the coarse offset and half-range (u = (m − o)/r),
    // where the origin is inside the ellipsoid (so the equation is not degenerate, as it would be
    // with a free constant term as well) and the normal equations keep their digits (on raw ADC
    // counts, offsets of 32768, the squares are 1e9).
    let r0 = (scale[0] + scale[1] + scale[2]) / 3.0;
    if means.len() >= 9 && r0 > 0.0 && r0.is_finite() {
        let mut ata = nalgebra::SMatrix::<f64, 6, 6>::zeros();
        let mut atb = nalgebra::SVector::<f64, 6>::zeros();
        for m in means {
            let u = [0, 1, 2].map(|k| (m[k] - offset[k]) / r0);
            let row = nalgebra::SVector::<f64, 6>::from_column_slice(&[
                u[0] * u[0],
                u[1] * u[1],
                u[2] * u[2],
                u[0],
                u[1],
                u[2],
            ]);
            ata += row * row.transpose();
            atb += row;
        }
        if let Some(u) = ata.cholesky().map(|c| c.solve(&atb)) {
            let w = [u[0], u[1], u[2]];
            if w.iter().all(|&x| x > 0.0) {
                let o = [
                    -u[3] / (2.0 * w[0]),
                    -u[4] / (2.0 * w[1]),
                    -u[5] / (2.0 * w[2]),
                ];
                let r2 = 1.0 + (0..3).map(|k| w[k] * o[k] * o[k]).sum::<f64>();
                if r2 > 0.0 {
                    let s: Vec<f64> = (0..3).map(|k| (r2 / w[k]).sqrt() * r0).collect();
                    let o = [0, 1, 2].map(|k| offset[k] + o[k] * r0);
                    if s.iter().chain(&o).all(|v| v.is_finite()) {
                        return (o, (s[0] + s[1] + s[2]) / 3.0);
                    }
                }
            }
        }
    }
    (offset, (scale[0] + scale[1] + scale[2]) / 3.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The coarse fit on ADC counts (offset 32768, 4000 counts per g): the normal equations are
    /// solved on centred, scaled means, so the offset and scale come out right whatever the
    /// counts' magnitude (before, the squares of 1e9 lost the fit and g' came out 2.4× off).
    #[test]
    fn the_coarse_fit_recovers_counts_offsets_and_scale() {
        let mut rng = crate::simulate::rng::Rng::new(3);
        for trial in 0..50 {
            let offset = [32768.0 + 300.0 * rng.symmetric(1.0), 32768.0, 30000.0];
            let gains = [4000.0, 4100.0, 3950.0];
            let means: Vec<Vector3<f64>> = (0..(9 + trial % 30))
                .map(|_| {
                    let n = Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
                    Vector3::from_fn(|k, _| offset[k] + gains[k] * n[k])
                })
                .collect();
            let (o, s) = coarse_units(&means);
            for k in 0..3 {
                assert!(
                    (o[k] - offset[k]).abs() < 60.0,
                    "trial {trial}: offset {o:?}"
                );
            }
            assert!((s / 4016.7 - 1.0).abs() < 0.03, "trial {trial}: scale {s}");
        }
    }
}
