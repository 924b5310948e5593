//! Guiding-path checking and repair (paper §3.2–3.3): continuous swept checks of the whole
//! probe assembly along each segment.

pub mod check;
