//! Golden-case helpers.
