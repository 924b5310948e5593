//! haptics
