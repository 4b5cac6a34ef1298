//! Independent pieces of one calibration spread over the cores (docs/method.md 8.4): the
//! gyro's motions, the linear programs of a bound. Each piece is computed exactly as it would
//! be alone and the results come back in order, so a result does not depend on the number of
//! threads, to the last bit. Inside a batch (whose units already share the cores) the pieces
//! run in the batch's own pool.
//!
//! Entry point: [`map`].

use rayon::prelude::*;

/// `f` of every item, in order, the items spread over the threads of the current pool.
pub(crate) fn map<T: Sync, U: Send>(items: &[T], f: impl Fn(&T) -> U + Sync + Send) -> Vec<U> {
    if items.len() < 2 {
        return items.iter().map(f).collect();
    }
    items.par_iter().map(f).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_results_come_back_in_order() {
        let items: Vec<u64> = (0..1000).collect();
        let out = map(&items, |&i| i * i);
        assert_eq!(out, items.iter().map(|i| i * i).collect::<Vec<_>>());
        assert_eq!(map(&[7u64], |&i| i + 1), vec![8]);
        assert!(map(&[] as &[u64], |&i| i).is_empty());
    }

    #[test]
    fn one_thread_and_many_give_the_same_bits() {
        let items: Vec<f64> = (0..257).map(|i| 0.1 * i as f64).collect();
        let f = |x: &f64| (0..100).fold(*x, |a, k| (a * 1.000_001 + k as f64).sin());
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| map(&items, f));
        let many = rayon::ThreadPoolBuilder::new()
            .num_threads(4)
            .build()
            .unwrap()
            .install(|| map(&items, f));
        assert_eq!(
            one.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            many.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
    }
}
