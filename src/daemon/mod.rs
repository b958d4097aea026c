//! The outer shell: everything that touches the file system, the clock or the environment.
//! The one-shot commands in `main.rs` and (later) the hot-folder service use it; the core
//! modules never do.

pub mod fs;
pub mod hotfolder;
