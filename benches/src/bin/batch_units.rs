//! Writes the simulated production batch of the batch benchmark (issue 21): `batch_units DIR N`
//! writes N units of 18-position raw sessions (200 samples per pose: 2.5 s dwells at 80 Hz,
//! 1 s moves; raw f32 frames, rough stand, noise 1e-5 g, errors within 2e-3) as
//! DIR/unit-NNNNN.f32 and the manifest DIR/units.csv, in parallel over the cores. The units are
//! those of `accalib_benches::batch_unit`, the same as the criterion bench `batch`.

fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(dir), Some(n)) = (
        args.next(),
        args.next().and_then(|n| n.parse::<usize>().ok()),
    ) else {
        eprintln!("usage: batch_units DIR N");
        std::process::exit(2);
    };
    let dir = std::path::PathBuf::from(dir);
    std::fs::create_dir_all(&dir).expect("the folder can be made");
    let start = std::time::Instant::now();
    accalib_benches::write_batch(&dir, n).expect("the units can be written");
    eprintln!(
        "{n} units written to {} in {:.1} s",
        dir.display(),
        start.elapsed().as_secs_f64()
    );
}
