//! lumen-scene's integration tests: one test binary, one module per area.

mod builder;
mod common;
mod errors;
mod inline;
mod meshes;
mod obj;
mod scene;
