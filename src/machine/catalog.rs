//! Probe, stylus and machine catalogs (RON, bundled from assets/).
pub struct Catalog;
