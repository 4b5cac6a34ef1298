//! The ulog reader (the first byte picks the options): `accalib_core::recording::fuzzing::run(Target::Ulog, data)` returns Ok or a typed
//! error and never panics.
#![no_main]
use accalib_core::recording::fuzzing::{Target, run};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = run(Target::Ulog, data);
});
