//! Integration tests, one binary with modules by concern (ripgrep's layout).

mod aircraft;
mod bogie;
mod braking;
mod common;
mod config_errors;
mod end_to_end;
mod optimise;
mod physics;
mod regression;
mod report;
mod shaker;
mod shimmy;
mod structure;
mod study;
