//! The designed plan in the operator's terms (docs/method.md 11.6): an order of the positions
//! that keeps the stand's moves short (nearest neighbour, then 2-opt, on a distance of that
//! stand), and one instruction per position in the stand's own coordinates (gimbal angles,
//! turntable mounting and angle, the face or edge that rests on the bench, a tilt and its
//! azimuth), followed by the block's axes and the turn from the previous position as in
//! [`crate::Plan::instructions`].
//!
//! Entry points: [`order_positions`], [`instruction`].

use super::reachable::{Candidate, Setting};

fn angle_deg(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let d: f64 = (0..3).map(|k| a[k] * b[k]).sum();
    d.clamp(-1.0, 1.0).acos().to_degrees()
}

/// The cost of moving the stand from one candidate to the next: the larger gimbal axis move,
/// the table angle plus 360° per remounting, otherwise the angle between the up directions.
fn distance(a: &Candidate, b: &Candidate) -> f64 {
    match (&a.setting, &b.setting) {
        (
            Setting::Gimbal {
                outer_deg: a1,
                inner_deg: b1,
            },
            Setting::Gimbal {
                outer_deg: a2,
                inner_deg: b2,
            },
        ) => (a1 - a2).abs().max((b1 - b2).abs()),
        (
            Setting::Turntable {
                axis: k1,
                angle_deg: p1,
            },
            Setting::Turntable {
                axis: k2,
                angle_deg: p2,
            },
        ) => {
            let d = (p1 - p2).rem_euclid(360.0);
            let turn = d.min(360.0 - d);
            if k1 == k2 { turn } else { 360.0 + turn }
        }
        _ => angle_deg(&a.direction, &b.direction),
    }
}

/// An order of the positions (indices into `positions`) that keeps the moves short: start at
/// the position nearest level (p3 up) and the stand's zero, go to the nearest unvisited one,
/// then improve by 2-opt reversals.
pub(crate) fn order_positions(positions: &[Candidate]) -> Vec<usize> {
    let n = positions.len();
    if n <= 2 {
        return (0..n).collect();
    }
    let home = |c: &Candidate| match &c.setting {
        Setting::Gimbal {
            outer_deg,
            inner_deg,
        } => outer_deg.abs() + inner_deg.abs(),
        Setting::Turntable { axis, angle_deg } => *axis as f64 * 1000.0 + angle_deg,
        _ => angle_deg(&c.direction, &[0.0, 0.0, 1.0]),
    };
    let start = (0..n)
        .min_by(|&a, &b| home(&positions[a]).total_cmp(&home(&positions[b])))
        .unwrap_or(0);
    let mut order = vec![start];
    let mut used = vec![false; n];
    used[start] = true;
    for _ in 1..n {
        let last = *order.last().unwrap_or(&start);
        let next = (0..n)
            .filter(|&i| !used[i])
            .min_by(|&a, &b| {
                distance(&positions[last], &positions[a])
                    .total_cmp(&distance(&positions[last], &positions[b]))
            })
            .unwrap_or(0);
        used[next] = true;
        order.push(next);
    }
    // 2-opt on the open path (the first position stays first).
    let mut improved = true;
    let mut rounds = 0;
    while improved && rounds < 50 {
        improved = false;
        rounds += 1;
        for i in 1..n - 1 {
            for j in i + 1..n {
                let a = &positions[order[i - 1]];
                let b = &positions[order[i]];
                let c = &positions[order[j]];
                let before = distance(a, b)
                    + if j + 1 < n {
                        distance(c, &positions[order[j + 1]])
                    } else {
                        0.0
                    };
                let after = distance(a, c)
                    + if j + 1 < n {
                        distance(b, &positions[order[j + 1]])
                    } else {
                        0.0
                    };
                if after < before - 1e-9 {
                    order[i..=j].reverse();
                    improved = true;
                }
            }
        }
    }
    order
}

fn axis(k: i8) -> String {
    format!("{}p{}", if k < 0 { "-" } else { "+" }, k.unsigned_abs())
}

fn deg(v: f64) -> String {
    if (v - v.round()).abs() < 1e-6 {
        format!("{:.0}°", v.round() + 0.0)
    } else {
        format!("{v:.1}°")
    }
}

/// The stand's part of the instruction for one position.
pub(crate) fn instruction(c: &Candidate) -> String {
    match &c.setting {
        Setting::Free => String::new(),
        Setting::Gimbal {
            outer_deg,
            inner_deg,
        } => format!(
            "gimbal outer α = {}, inner β = {}",
            deg(*outer_deg),
            deg(*inner_deg)
        ),
        Setting::Tilt {
            tilt_deg,
            azimuth_deg,
        } => {
            if *tilt_deg == 0.0 {
                "level (p3 up)".into()
            } else {
                format!(
                    "tilt {} from level, raising the side at azimuth {} (from +p1 toward +p2)",
                    deg(*tilt_deg),
                    deg(*azimuth_deg)
                )
            }
        }
        Setting::Turntable { axis: k, angle_deg } => format!(
            "block mounted with p{k} along the table axis, table at {}",
            deg(*angle_deg)
        ),
        Setting::Bench { down } => match down.as_slice() {
            [f] => format!("on the bench on face {} (that face down)", axis(*f)),
            [f, g] => format!(
                "on the bench on the edge of faces {} and {} (both 45° from down)",
                axis(*f),
                axis(*g)
            ),
            _ => String::new(),
        },
    }
}
