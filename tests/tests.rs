//! lumen's end-to-end tests: the real `lumen` binary run as a user would, one test binary, one
//! module per area. The libraries' own tests are in their crates' `tests/`.

mod util;

mod bad_inputs;
mod cli;
mod debug;
mod gltf;
mod gltf_cli;
mod precision;
mod rayfile;
mod reliability;
mod script;
mod serve;
mod shard;
mod tev;
