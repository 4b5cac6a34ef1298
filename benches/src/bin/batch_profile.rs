//! The per-unit work of a batch, for callgrind (issue 21): `batch_profile DIR N` calibrates
//! units 0..N of the batch in DIR (written by `batch_units`) on one thread, in memory
//! (`calibrate_all`, no file written), with one plan shared by all. `valgrind --tool=callgrind
//! target/release/batch_profile DIR N` for N = 1 and 21 gives the instructions of 20 units.

use accalib_core::batch::{BatchContext, calibrate_all};

fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(dir), Some(n)) = (
        args.next(),
        args.next().and_then(|n| n.parse::<usize>().ok()),
    ) else {
        eprintln!("usage: batch_profile DIR N");
        std::process::exit(2);
    };
    let dir = std::path::PathBuf::from(dir);
    let plan = accalib_core::io::read_plan_choice("optimal18").expect("a built-in plan");
    let requests: Vec<_> = (0..n)
        .map(|k| accalib_benches::unit_request(&dir, k, &plan))
        .collect();
    let out = calibrate_all(&requests, &BatchContext::new(None), Some(1)).expect("a pool");
    let passed = out
        .iter()
        .filter(|o| o.summary.verdict == accalib_core::batch::Verdict::Pass)
        .count();
    println!("{passed} of {n} units passed");
}
