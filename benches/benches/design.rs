//! Criterion benches of the plan design (docs/method.md 11): 18 positions from 1,000 candidate
//! directions spread over the sphere (a Fibonacci lattice; the target is under 2 s),
//! and, for scale, the named stands of docs/method.md 11.7: the sphere on its 15° grid
//! (266 candidates) with 12 positions, a ±90° gimbal in 15° steps with 18, and the cube on a
//! bench with 12 (proven optimal by the branch and bound).

use accalib_core::design::{DesignOptions, Reachable, design_plan};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;

/// `count` directions spread evenly over the sphere.
fn fibonacci(count: usize) -> Vec<[f64; 3]> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..count)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / count as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * i as f64;
            [r * phi.cos(), r * phi.sin(), z]
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("design");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    let thousand = Reachable::Directions {
        name: "fibonacci-1000".into(),
        directions: fibonacci(1000),
    };
    let options = DesignOptions::default();
    g.bench_function("18 of 1000 candidates", |b| {
        b.iter(|| design_plan(black_box(&thousand), 18, &options).expect("a design"))
    });
    for (spec, n) in [("sphere", 12), ("gimbal:90,15", 18), ("cube-bench", 12)] {
        let r = Reachable::parse(spec).expect("a stand");
        g.bench_function(format!("{n} of {spec}"), |b| {
            b.iter(|| design_plan(black_box(&r), n, &options).expect("a design"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
