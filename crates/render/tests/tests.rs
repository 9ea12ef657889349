//! lumen-render's integration tests: one test binary, one module per area.

/// The test kit's helpers, under the name the modules use.
mod util {
    pub use lumen_testkit::*;
}

mod bins;
mod debug;
mod ecs;
mod far;
mod hard;
mod precision;
mod rayfile;
mod rows;
mod sampling;
mod scenes;
mod sync;
