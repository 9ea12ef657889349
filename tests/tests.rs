//! lumen's integration tests: one test binary, one module per area.

mod util;

mod bad_inputs;
mod cli;
mod debug;
mod ecs;
mod far;
mod gltf;
mod gltf_cli;
mod hard;
mod precision;
mod rayfile;
mod reliability;
mod sampling;
mod scenes;
mod script;
mod serve;
mod shard;
mod tev;
