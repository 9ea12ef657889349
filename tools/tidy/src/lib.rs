//! The workspace's own checks, in the habit of rust-analyzer's `tidy` tests: they run with
//! `cargo test` (`tests/tidy.rs` applies them to this checkout), so the map and the code cannot
//! drift apart unnoticed.
//!
//! - [`layers`]: the `layers` block of ARCHITECTURE.md as rules, and the crate graph of
//!   `cargo metadata` checked against them.
//! - [`size`]: no source file over 900 lines and no function over 150, test code exempt.

pub mod layers;
pub mod size;
