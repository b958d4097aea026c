//! Tessellation of the patches (filled in below).
