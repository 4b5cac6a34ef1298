//! The fleet at a glance (docs/method.md 12.4): each parameter's distribution across the
//! calibrated units, and the units that stand out from it by a robust z-score, flagged as
//! suspect even when they pass (a miswired or damaged unit usually does).
//!
//! The robust z-score of a value x among the fleet's values of that parameter is
//! z = (x − median) / s with s = 1.4826 · MAD (the median absolute deviation from the median;
//! s estimates the standard deviation of normal data, and one unit in two can be wild without
//! moving it). When more than half the values are equal (MAD = 0), s = 1.2533 · the mean
//! absolute deviation instead (the same estimate for normal data); when that is 0 too every
//! value equals the median and z = 0. A unit is suspect on a parameter when |z| exceeds the
//! threshold ([`SUSPECT_Z`], 3.5 as Iglewicz and Hoaglin recommend). With fewer than
//! [`MIN_FLEET`] values no z-score is given.
//!
//! Entry points: [`Fleet`], [`ParamStats`], [`robust_stats`], [`SUSPECT_Z`], [`MIN_FLEET`].

use crate::method::param::{PARAM_COUNT, Param};
use serde::{Deserialize, Serialize};

/// The |z| above which a unit is suspect on a parameter.
pub const SUSPECT_Z: f64 = 3.5;

/// The fewest calibrated units with a parameter for its z-scores.
pub const MIN_FLEET: usize = 5;

/// 1/Φ⁻¹(3/4): MAD × this estimates σ of normal data.
const MAD_TO_SIGMA: f64 = 1.482_602_218_505_602;

/// √(π/2): the mean absolute deviation × this estimates σ of normal data.
const MEAN_AD_TO_SIGMA: f64 = 1.253_314_137_315_500_3;

/// The robust location and scale of one parameter across the fleet.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ParamStats {
    /// How many units had the parameter.
    pub count: usize,
    /// Their median.
    pub median: f64,
    /// The median absolute deviation from the median.
    pub mad: f64,
    /// The robust scale s the z-scores divide by (0 when every value is the median).
    pub scale: f64,
    /// The smallest and largest value.
    pub min: f64,
    /// The largest value.
    pub max: f64,
}

fn median_of_sorted(v: &[f64]) -> f64 {
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The robust statistics of a set of values (non-finite ones are left out); `None` when fewer
/// than [`MIN_FLEET`] remain.
pub fn robust_stats(values: &[f64]) -> Option<ParamStats> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.len() < MIN_FLEET {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let median = median_of_sorted(&v);
    let mut dev: Vec<f64> = v.iter().map(|x| (x - median).abs()).collect();
    dev.sort_by(f64::total_cmp);
    let mad = median_of_sorted(&dev);
    let scale = if mad > 0.0 {
        MAD_TO_SIGMA * mad
    } else {
        MEAN_AD_TO_SIGMA * dev.iter().sum::<f64>() / dev.len() as f64
    };
    Some(ParamStats {
        count: v.len(),
        median,
        mad,
        scale,
        min: v[0],
        max: v[v.len() - 1],
    })
}

impl ParamStats {
    /// The robust z-score of a value: 0 at the median; infinite for a value off the median of
    /// a fleet whose values are all equal.
    pub fn z(&self, x: f64) -> f64 {
        let d = x - self.median;
        if self.scale > 0.0 {
            d / self.scale
        } else if d == 0.0 {
            0.0
        } else {
            d.signum() * f64::INFINITY
        }
    }
}

/// The fleet's statistics: per parameter across the calibrated units, and the suspect
/// threshold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fleet {
    /// Per parameter (docs/method.md 2.2 order); `None` with too few units.
    pub stats: [Option<ParamStats>; PARAM_COUNT],
    /// The |z| above which a unit is suspect.
    pub threshold: f64,
}

impl Fleet {
    /// The fleet of these values (per parameter, every calibrated unit's estimate).
    pub fn from_values(values: &[Vec<f64>; PARAM_COUNT], threshold: f64) -> Fleet {
        Fleet {
            stats: std::array::from_fn(|j| robust_stats(&values[j])),
            threshold,
        }
    }

    /// The z-scores of a unit's estimates (`None` where it has none or the fleet is too
    /// small).
    pub fn z(&self, values: &[Option<f64>; PARAM_COUNT]) -> [Option<f64>; PARAM_COUNT] {
        std::array::from_fn(|j| Some(self.stats[j]?.z(values[j]?)))
    }

    /// The parameters on which z-scores mark a unit suspect.
    pub fn suspect(&self, z: &[Option<f64>; PARAM_COUNT]) -> Vec<Param> {
        Param::ALL
            .into_iter()
            .filter(|p| z[p.index()].is_some_and(|z| z.abs() > self.threshold))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wild_unit_stands_out_and_does_not_move_the_fleet() {
        let mut v: Vec<f64> = (0..99)
            .map(|k| 1e-3 + 1e-5 * ((k * 37 % 99) as f64 - 49.0) / 49.0)
            .collect();
        let clean = robust_stats(&v).unwrap();
        v.push(0.5);
        let s = robust_stats(&v).unwrap();
        assert!((s.median - clean.median).abs() < 2e-7);
        assert!((s.scale / clean.scale - 1.0) < 0.05);
        assert!(s.z(0.5) > 1e3);
        assert!(s.z(1e-3).abs() < 0.1);
        let values: [Vec<f64>; PARAM_COUNT] = std::array::from_fn(|_| v.clone());
        let f = Fleet::from_values(&values, SUSPECT_Z);
        let mut x = [Some(1e-3); PARAM_COUNT];
        x[4] = Some(0.5);
        x[8] = None;
        let z = f.z(&x);
        assert_eq!(f.suspect(&z), vec![Param::Scale2]);
        assert!(z[8].is_none());
    }

    #[test]
    fn equal_values_and_small_fleets() {
        assert!(robust_stats(&[1.0, 2.0, f64::NAN, 3.0, 4.0]).is_none());
        let mut v = vec![2.0; 10];
        let s = robust_stats(&v).unwrap();
        assert_eq!(s.z(2.0), 0.0);
        assert_eq!(s.z(3.0), f64::INFINITY);
        v[0] = 5.0;
        let s = robust_stats(&v).unwrap();
        assert_eq!(s.mad, 0.0);
        assert!((s.scale - MEAN_AD_TO_SIGMA * 0.3).abs() < 1e-12);
        assert!(s.z(5.0) > SUSPECT_Z);
    }
}
