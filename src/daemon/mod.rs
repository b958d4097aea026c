//! The outer shell: everything that touches the file system, the clock or the environment.
//! The one-shot commands in `main.rs` and the hot-folder service use it; the core
//! modules never do.

pub mod config;
pub mod fs;
pub mod guard;
pub mod hotfolder;
pub mod names;
pub mod service;
pub mod worker;
