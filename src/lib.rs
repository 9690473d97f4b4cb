//! gearsim: landing-gear dynamics simulation, parametric studies and optimisation.
//!
//! Layers, with data flowing one way: [`config`] (files, checks) → [`system`] (assembled
//! model, the sub-system tree) → [`integrate`] → [`record`] (recorders and reducers) →
//! [`output`] (Parquet, manifests, plots, results folders). [`scenario`] defines test and
//! flight cases with trim, and runs one case; [`study`] and [`optimise`] run many. Models
//! live in [`model`], one file per sub-system. The library never prints: progress and
//! cancellation reach it through observers and cancel flags.
//!
//! Conventions: SI units throughout; earth axes x forward, z down; stroke positive in
//! compression; drag positive aft; see the README's conventions section.

pub mod config;
pub mod integrate;
pub mod model;
pub mod optimise;
pub mod output;
pub mod record;
pub mod report;
pub mod scenario;
pub mod study;
pub mod system;
pub mod table;

/// The crate version and the git revision it was built from.
pub fn version() -> &'static str {
    concat!(env!("CARGO_PKG_VERSION"), " (", env!("GEARSIM_GIT_REV"), ")")
}
