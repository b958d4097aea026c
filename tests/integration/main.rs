//! Integration tests, one binary (faster to link): readers against files with known answers,
//! the malformed-input catalogue, the shared real data sets, the bundled examples, the CLI,
//! and fuzzing of every reader.

mod adversarial;
mod common;
mod deploy;
mod examples;
mod exports;
mod flatten;
mod fuzz;
mod hardening;
mod hotfolder;
mod inspect_cli;
mod malformed;
mod nest;
mod readers;
mod schema;
mod shared_data;
mod skin;
mod svg;
mod truths;
