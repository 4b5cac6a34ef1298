//! Shared helpers for the accalib benchmarks.
