//! Stage 5: writers. Every writer takes values and an `impl Write`; numbers are written with
//! fixed decimals so that outputs are byte-stable.

pub mod obj;
