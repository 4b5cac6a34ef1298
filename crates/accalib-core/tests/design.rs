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
