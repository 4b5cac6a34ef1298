//! The orientations a stand can reach (docs/method.md 11.1): the `SPEC` strings of
//! `accalib design --reachable`, each turned into a finite list of candidate directions with the
//! stand setting that realises each one (gimbal angles, turntable mounting and angle, the face
//! or edge a cube rests on, a tilt and its azimuth).
//!
//! Entry points: [`Reachable`], [`Reachable::parse`], [`Reachable::candidates`], [`Candidate`],
//! [`Setting`].

use crate::error::{Error, Result};
use crate::method::plan::unit_direction;
use nalgebra::{Rotation3, Vector3};
use serde::{Deserialize, Serialize};

/// The largest candidate set a design accepts (the LP over all candidates has twice as many
/// variables).
pub const MAX_CANDIDATES: usize = 20_000;

/// Default grid step of `sphere`, `cone` and `turntable`, in degrees: a divisor of 45°, so that
/// the grids hold the faces and the 45° positions of the optimal 18-position plan.
pub const DEFAULT_STEP_DEG: f64 = 15.0;

/// Two candidate directions closer than this (Euclidean) are the same orientation.
const SAME_DIRECTION: f64 = 1e-9;

/// The set of orientations a stand can reach.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Reachable {
    /// Every direction, on a grid of latitude and longitude steps (`sphere`, `sphere:STEP_DEG`):
    /// n = (sin β, −sin α cos β, cos α cos β), α ∈ (−180°, 180°], β ∈ [−90°, 90°].
    Sphere {
        /// Grid step in degrees.
        step_deg: f64,
    },
    /// At most θ from level (n3 ≥ cos θ), a vehicle that cannot be inverted
    /// (`cone:THETA_DEG[,STEP_DEG]`): tilts 0, STEP, … ≤ θ toward azimuths in steps near STEP.
    Cone {
        /// The largest tilt from level, degrees.
        theta_deg: f64,
        /// Grid step in degrees.
        step_deg: f64,
    },
    /// A two-axis gimbal (`gimbal:LIMIT_DEG,STEP_DEG`): outer α and inner β within ±LIMIT in
    /// steps of STEP, n = (sin β, −sin α cos β, cos α cos β).
    Gimbal {
        /// The travel of both axes, ± degrees.
        limit_deg: f64,
        /// Grid step in degrees.
        step_deg: f64,
    },
    /// A single-axis turntable with a horizontal axis (a dividing head), the block mounted with
    /// one of its axes along the table axis (`turntable:STEP_DEG[,p1,p2,p3]`, every mounting when
    /// none is listed): the up direction runs around the great circle normal to that axis.
    Turntable {
        /// Table angle step in degrees.
        step_deg: f64,
        /// The mountings: the block axis (0, 1, 2 for p1, p2, p3) along the table axis.
        mountings: Vec<usize>,
    },
    /// A cube laid on a bench (`cube-bench`): its 6 faces and its 12 edges.
    CubeBench,
    /// A finite list of directions (a plan file with the header `n1,n2,n3`, or a built-in plan's
    /// name).
    Directions {
        /// Where the list came from.
        name: String,
        /// Unit directions of the specific force (pointing up), block coordinates.
        directions: Vec<[f64; 3]>,
    },
}

/// How a stand realises a candidate direction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Setting {
    /// A direction from a list: no stand coordinates (instructions from the block's axes).
    Free,
    /// Gimbal angles, degrees (outer α, inner β).
    Gimbal {
        /// Outer axis angle α.
        outer_deg: f64,
        /// Inner axis angle β.
        inner_deg: f64,
    },
    /// A tilt from level toward an azimuth of the block (from +p1 toward +p2), degrees.
    Tilt {
        /// Tilt from level.
        tilt_deg: f64,
        /// Azimuth of the raised side.
        azimuth_deg: f64,
    },
    /// A turntable mounting and table angle.
    Turntable {
        /// The block axis along the table axis (1, 2 or 3).
        axis: usize,
        /// The table angle, degrees, right-handed about the block axis; 0 has the next axis
        /// (p2 for p1, p3 for p2, p1 for p3) up.
        angle_deg: f64,
    },
    /// A cube resting on a face or an edge: the outward normals (±1, ±2, ±3 for ±p1, ±p2, ±p3)
    /// of the face or the two faces touching the bench.
    Bench {
        /// One face (a face) or two (an edge).
        down: Vec<i8>,
    },
}

/// One candidate orientation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// The unit direction of the specific force (pointing up), block coordinates.
    pub direction: [f64; 3],
    /// How the stand reaches it.
    pub setting: Setting,
}

fn bad(reason: String) -> Error {
    Error::InvalidOption {
        option: "reachable".into(),
        reason,
    }
}

const FORMS: &str = "`sphere[:STEP_DEG]`, `cone:THETA_DEG[,STEP_DEG]`, `gimbal:LIMIT_DEG,STEP_DEG`, `turntable:STEP_DEG[,p1,p2,p3]`, `cube-bench`, a built-in plan's name, or a plan file (header `n1,n2,n3`)";

fn number(spec: &str, what: &str, text: &str) -> Result<f64> {
    let v: f64 = text.trim().parse().map_err(|_| {
        bad(format!(
            "`{spec}`: the {what} `{}` is not a number",
            crate::io::columns::quote(text.trim())
        ))
    })?;
    if !v.is_finite() {
        return Err(bad(format!(
            "`{spec}`: the {what} must be a finite number, got `{}`",
            text.trim()
        )));
    }
    Ok(v)
}

fn in_range(spec: &str, what: &str, v: f64, lo: f64, hi: f64) -> Result<f64> {
    if v > lo && v <= hi {
        Ok(v)
    } else {
        Err(bad(format!(
            "`{spec}`: the {what} must be more than {lo}° and at most {hi}°, got {v}°"
        )))
    }
}

impl Reachable {
    /// Read a `SPEC`: `sphere[:STEP_DEG]`, `cone:THETA_DEG[,STEP_DEG]`,
    /// `gimbal:LIMIT_DEG,STEP_DEG`, `turntable:STEP_DEG[,p1,p2,p3]`, `cube-bench`; otherwise a
    /// built-in plan's name or a plan file read by [`crate::io::read_plan`]. Every other string
    /// is refused saying which forms exist.
    pub fn parse(spec: &str) -> Result<Reachable> {
        let s = spec.trim();
        let (head, rest) = match s.split_once(':') {
            Some((h, r)) => (h.trim().to_ascii_lowercase(), Some(r)),
            None => (s.to_ascii_lowercase(), None),
        };
        let args: Vec<&str> = rest
            .map(|r| r.split(',').map(str::trim).collect())
            .unwrap_or_default();
        if rest.is_some() && args.iter().any(|a| a.is_empty()) {
            return Err(bad(format!(
                "`{s}`: an empty value after `:` or between commas; the forms are {FORMS}"
            )));
        }
        let step = |i: usize| -> Result<f64> {
            match args.get(i) {
                Some(t) => in_range(s, "step", number(s, "step", t)?, 0.0, 180.0),
                None => Ok(DEFAULT_STEP_DEG),
            }
        };
        let count = |allowed: &[usize], form: &str| -> Result<()> {
            if allowed.contains(&args.len()) {
                Ok(())
            } else {
                Err(bad(format!(
                    "`{s}`: expected `{form}`, got {} value(s) after `{head}`",
                    args.len()
                )))
            }
        };
        let r = match head.as_str() {
            "sphere" => {
                count(&[0, 1], "sphere[:STEP_DEG]")?;
                Reachable::Sphere { step_deg: step(0)? }
            }
            "cone" => {
                count(&[1, 2], "cone:THETA_DEG[,STEP_DEG]")?;
                let theta = in_range(
                    s,
                    "cone angle",
                    number(s, "cone angle", args[0])?,
                    0.0,
                    180.0,
                )?;
                Reachable::Cone {
                    theta_deg: theta,
                    step_deg: step(1)?,
                }
            }
            "gimbal" => {
                count(&[2], "gimbal:LIMIT_DEG,STEP_DEG")?;
                let limit = in_range(s, "limit", number(s, "limit", args[0])?, 0.0, 180.0)?;
                Reachable::Gimbal {
                    limit_deg: limit,
                    step_deg: step(1)?,
                }
            }
            "turntable" => {
                if args.is_empty() {
                    return Err(bad(format!(
                        "`{s}`: expected `turntable:STEP_DEG[,p1,p2,p3]` (the table step, then the block axes that can be mounted along the table axis)"
                    )));
                }
                let mut mountings = Vec::new();
                for a in &args[1..] {
                    let k = match a.to_ascii_lowercase().as_str() {
                        "p1" | "1" => 0,
                        "p2" | "2" => 1,
                        "p3" | "3" => 2,
                        other => {
                            return Err(bad(format!(
                                "`{s}`: the mounting `{}` is not a block axis; give p1, p2 or p3 (the axis along the table axis)",
                                crate::io::columns::quote(other)
                            )));
                        }
                    };
                    if mountings.contains(&k) {
                        return Err(bad(format!(
                            "`{s}`: the mounting p{} is listed twice",
                            k + 1
                        )));
                    }
                    mountings.push(k);
                }
                if mountings.is_empty() {
                    mountings = vec![0, 1, 2];
                }
                Reachable::Turntable {
                    step_deg: step(0)?,
                    mountings,
                }
            }
            "cube-bench" => {
                count(&[0], "cube-bench")?;
                Reachable::CubeBench
            }
            _ if rest.is_some() && !std::path::Path::new(s).exists() => {
                return Err(bad(format!(
                    "unknown reachable set `{}`; the forms are {FORMS}",
                    crate::io::columns::quote(&head)
                )));
            }
            _ => {
                let plan = crate::io::read_plan(s).map_err(|e| match e {
                    Error::InvalidPlan(m) => bad(format!(
                        "`{}` is neither a stand ({FORMS}) nor a plan: {m}",
                        crate::io::columns::quote(s)
                    )),
                    other => other,
                })?;
                Reachable::Directions {
                    name: plan.name().to_string(),
                    directions: plan.directions(),
                }
            }
        };
        Ok(r)
    }

    /// The `SPEC` that reads back as this set (a list is named by where it came from).
    pub fn spec(&self) -> String {
        match self {
            Reachable::Sphere { step_deg } => format!("sphere:{step_deg}"),
            Reachable::Cone {
                theta_deg,
                step_deg,
            } => format!("cone:{theta_deg},{step_deg}"),
            Reachable::Gimbal {
                limit_deg,
                step_deg,
            } => format!("gimbal:{limit_deg},{step_deg}"),
            Reachable::Turntable {
                step_deg,
                mountings,
            } => {
                let m: Vec<String> = mountings.iter().map(|k| format!("p{}", k + 1)).collect();
                format!("turntable:{step_deg},{}", m.join(","))
            }
            Reachable::CubeBench => "cube-bench".into(),
            Reachable::Directions { name, .. } => name.clone(),
        }
    }

    /// The candidate orientations, without repeats (the first setting of a direction is kept),
    /// each with the stand setting that reaches it. Refused when the grid would exceed
    /// [`MAX_CANDIDATES`] or a listed direction is not a unit vector.
    pub fn candidates(&self) -> Result<Vec<Candidate>> {
        let mut out: Vec<Candidate> = Vec::new();
        let too_many = |n: usize| -> Result<()> {
            if n > MAX_CANDIDATES {
                Err(bad(format!(
                    "`{}` has about {n} candidate orientations, more than the {MAX_CANDIDATES} a design takes; use a coarser step",
                    self.spec()
                )))
            } else {
                Ok(())
            }
        };
        let steps = |limit: f64, step: f64| -> Vec<f64> {
            let k = (limit / step + 1e-9).floor() as i64;
            (-k..=k).map(|i| i as f64 * step).collect()
        };
        let gimbal = |alpha: f64, beta: f64| -> [f64; 3] {
            let (a, b) = (alpha.to_radians(), beta.to_radians());
            [b.sin(), -a.sin() * b.cos(), a.cos() * b.cos()]
        };
        match self {
            Reachable::Sphere { step_deg } => {
                let s = *step_deg;
                let betas = steps(90.0, s);
                let n_alpha = (360.0 / s).round().max(1.0) as i64;
                too_many((betas.len() * n_alpha as usize).saturating_sub(0))?;
                let da = 360.0 / n_alpha as f64;
                let mut alphas: Vec<f64> = (0..n_alpha)
                    .map(|i| {
                        let a = i as f64 * da;
                        if a > 180.0 + 1e-9 { a - 360.0 } else { a }
                    })
                    .collect();
                alphas.sort_by(|x, y| x.abs().total_cmp(&y.abs()).then(y.total_cmp(x)));
                let mut all = Vec::new();
                for &b in &betas {
                    for &a in &alphas {
                        all.push((a, b));
                    }
                }
                all.sort_by(|x, y| (x.0.abs() + x.1.abs()).total_cmp(&(y.0.abs() + y.1.abs())));
                for (a, b) in all {
                    push(
                        &mut out,
                        gimbal(a, b),
                        Setting::Gimbal {
                            outer_deg: a,
                            inner_deg: b,
                        },
                    );
                }
            }
            Reachable::Gimbal {
                limit_deg,
                step_deg,
            } => {
                let v = steps(*limit_deg, *step_deg);
                too_many(v.len() * v.len())?;
                let mut all = Vec::new();
                for &a in &v {
                    for &b in &v {
                        all.push((a, b));
                    }
                }
                all.sort_by(|x, y| (x.0.abs() + x.1.abs()).total_cmp(&(y.0.abs() + y.1.abs())));
                for (a, b) in all {
                    push(
                        &mut out,
                        gimbal(a, b),
                        Setting::Gimbal {
                            outer_deg: a,
                            inner_deg: b,
                        },
                    );
                }
            }
            Reachable::Cone {
                theta_deg,
                step_deg,
            } => {
                let s = *step_deg;
                let k = (theta_deg / s + 1e-9).floor() as usize;
                let n_az = (360.0 / s).round().max(1.0) as usize;
                too_many(1 + k * n_az)?;
                let mut tilts: Vec<f64> = (0..=k).map(|i| i as f64 * s).collect();
                if theta_deg - tilts[k] > 1e-9 {
                    tilts.push(*theta_deg);
                }
                for &t in &tilts {
                    for j in 0..n_az {
                        let psi = j as f64 * 360.0 / n_az as f64;
                        let (tr, pr) = (t.to_radians(), psi.to_radians());
                        push(
                            &mut out,
                            [tr.sin() * pr.cos(), tr.sin() * pr.sin(), tr.cos()],
                            Setting::Tilt {
                                tilt_deg: t,
                                azimuth_deg: if t == 0.0 { 0.0 } else { psi },
                            },
                        );
                    }
                }
            }
            Reachable::Turntable {
                step_deg,
                mountings,
            } => {
                let n_phi = (360.0 / step_deg).round().max(1.0) as usize;
                too_many(n_phi * mountings.len())?;
                for &k in mountings {
                    let axis = Vector3::ith_axis(k);
                    let zero = Vector3::ith((k + 1) % 3, 1.0);
                    for i in 0..n_phi {
                        let phi = i as f64 * 360.0 / n_phi as f64;
                        // Turning the block by +φ about its own +p_k turns the up direction, seen
                        // in block coordinates, by −φ about p_k (as in the plan's instructions).
                        let n = Rotation3::from_axis_angle(&axis, -phi.to_radians()) * zero;
                        push(
                            &mut out,
                            [n.x, n.y, n.z],
                            Setting::Turntable {
                                axis: k + 1,
                                angle_deg: phi,
                            },
                        );
                    }
                }
            }
            Reachable::CubeBench => {
                for (i, n) in crate::method::plan::optimal18_directions()
                    .iter()
                    .enumerate()
                {
                    let down: Vec<i8> = (0..3)
                        .filter(|&k| n[k].abs() > 1e-9)
                        .map(|k| {
                            if n[k] > 0.0 {
                                -(k as i8 + 1)
                            } else {
                                k as i8 + 1
                            }
                        })
                        .collect();
                    debug_assert!(i < 18);
                    push(&mut out, [n.x, n.y, n.z], Setting::Bench { down });
                }
            }
            Reachable::Directions { name, directions } => {
                if directions.is_empty() {
                    return Err(Error::Empty {
                        what: format!("the reachable set `{name}`"),
                        hint: "list at least nine candidate directions n1,n2,n3".into(),
                    });
                }
                too_many(directions.len())?;
                for (i, d) in directions.iter().enumerate() {
                    let n = unit_direction(i + 1, d)?;
                    push(&mut out, [n.x, n.y, n.z], Setting::Free);
                }
            }
        }
        Ok(out)
    }
}

/// Append a candidate unless its direction is already there (tiny components rounded to 0).
fn push(out: &mut Vec<Candidate>, d: [f64; 3], setting: Setting) {
    let d = d.map(|v| if v.abs() < 1e-12 { 0.0 } else { v });
    let near = |c: &Candidate| {
        (0..3)
            .map(|k| (c.direction[k] - d[k]).powi(2))
            .sum::<f64>()
            .sqrt()
            < SAME_DIRECTION
    };
    if !out.iter().any(near) {
        out.push(Candidate {
            direction: d,
            setting,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_have_the_expected_sizes_and_hold_the_optimal_positions() {
        let sphere = Reachable::parse("sphere").unwrap().candidates().unwrap();
        // 24 longitudes × 11 inner latitudes + the two poles.
        assert_eq!(sphere.len(), 24 * 11 + 2);
        let cube = Reachable::parse("cube-bench")
            .unwrap()
            .candidates()
            .unwrap();
        assert_eq!(cube.len(), 18);
        for n in crate::method::plan::optimal18_directions() {
            assert!(
                sphere
                    .iter()
                    .any(|c| (Vector3::from(c.direction) - n).norm() < 1e-9),
                "{n:?}"
            );
        }
        let cone = Reachable::parse("cone:60").unwrap().candidates().unwrap();
        assert_eq!(cone.len(), 1 + 4 * 24);
        assert!(cone.iter().all(|c| c.direction[2] >= 0.5 - 1e-12));
        let g = Reachable::parse("gimbal:90,15")
            .unwrap()
            .candidates()
            .unwrap();
        assert!(g.iter().all(|c| c.direction[2] >= -1e-12));
        let t = Reachable::parse("turntable:45,p1")
            .unwrap()
            .candidates()
            .unwrap();
        assert_eq!(t.len(), 8);
        assert!(t.iter().all(|c| c.direction[0].abs() < 1e-12));
        // Zero has p2 up; turning the block +90° about +p1 turns the up direction by −90°
        // about p1, from +p2 to −p3.
        assert!((t[0].direction[1] - 1.0).abs() < 1e-12);
        assert!((t[2].direction[2] + 1.0).abs() < 1e-12, "{:?}", t[2]);
    }

    #[test]
    fn bad_specs_say_what_is_wrong() {
        let msg = |s: &str| Reachable::parse(s).unwrap_err().to_string();
        assert!(msg("gimbal:90").contains("expected `gimbal:LIMIT_DEG,STEP_DEG`"));
        assert!(msg("gimbal:abc,15").contains("the limit `abc` is not a number"));
        assert!(msg("cone:0").contains("more than 0° and at most 180°"));
        assert!(msg("sphere:-5").contains("the step must be more than 0°"));
        assert!(msg("turntable:15,p4").contains("`p4` is not a block axis"));
        assert!(msg("torus:3").contains("unknown reachable set `torus`"));
        assert!(msg("no-such-file.csv").contains("neither a stand"));
        let fine = Reachable::parse("sphere:0.01")
            .unwrap()
            .candidates()
            .unwrap_err();
        assert!(fine.to_string().contains("use a coarser step"), "{fine}");
    }
}
