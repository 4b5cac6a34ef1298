//! Plans designed for a stand (docs/method.md 11).

use accalib_core::{DesignOptions, Reachable, design_plan};

#[test]
#[ignore]
fn explore() {
    for (spec, ns) in [
        ("sphere", vec![18, 12, 9]),
        ("cube-bench", vec![9, 12, 18]),
        ("cone:60", vec![9, 12, 18]),
        ("gimbal:90,15", vec![9, 12, 18]),
    ] {
        for n in ns {
            let t = std::time::Instant::now();
            let d = design_plan(&Reachable::parse(spec).unwrap(), n, &DesignOptions::default()).unwrap();
            println!("{spec} N={n}: {:.4} lb {:.4} ({}) gap {:.1}% evals {} {:?}; dopt {:?}; named {:?} bounds {:?}",
                d.value, d.lower_bound.value, d.lower_bound.method, 100.0*d.gap, d.evaluations, t.elapsed(),
                d.d_optimal.value, d.best_named, d.bounds);
        }
    }
}

#[test]
#[ignore]
fn show() {
    let spec = std::env::var("SPEC").unwrap_or("cube-bench".into());
    let n: usize = std::env::var("N").map(|v| v.parse().unwrap()).unwrap_or(12);
    let d = design_plan(&Reachable::parse(&spec).unwrap(), n, &DesignOptions::default()).unwrap();
    print!("{}", d.plan_file_text());
}

/// `count` directions spread evenly over the sphere (a Fibonacci lattice).
pub fn fibonacci(count: usize) -> Vec<[f64; 3]> {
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

#[test]
#[ignore]
fn thousand() {
    let r = Reachable::Directions { name: "fib1000".into(), directions: fibonacci(1000) };
    let t = std::time::Instant::now();
    let d = design_plan(&r, 18, &DesignOptions::default()).unwrap();
    println!("1000: {:.4} lb {:.4} gap {:.1}% evals {} {:?} dopt {:?}", d.value, d.lower_bound.value, 100.0*d.gap, d.evaluations, t.elapsed(), d.d_optimal.value);
}
