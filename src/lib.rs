//! hb
