//! gearsim: landing-gear dynamics simulation, parametric studies and optimisation.
//!
//! Layers, with data flowing one way: [`config`] (files, checks) → [`system`] (assembled
//! model) → [`integrate`] → [`record`] (recorders and reducers) → [`output`] (Parquet,
//! manifests, plots). [`scenario`] defines test and flight cases with trim. Models live in
//! [`model`], one file per sub-system.
//!
//! Conventions: SI units throughout; earth axes x forward, z down; stroke positive in
//! compression; drag positive aft; see the README's conventions section.

pub mod config;
pub mod integrate;
pub mod job;
pub mod model;
pub mod optimise;
pub mod output;
pub mod record;
pub mod scenario;
pub mod study;
pub mod system;
pub mod table;

/// The crate version and the git revision it was built from.
pub fn version() -> &'static str {
    concat!(env!("CARGO_PKG_VERSION"), " (", env!("GEARSIM_GIT_REV"), ")")
}
