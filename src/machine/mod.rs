//! The virtual CMM: machine frame (table, bridge, ram), probe head with A/B indexing,
//! probe body, extension, stylus and tip; catalogs in assets/*.ron.

pub mod assembly;
pub mod catalog;
pub mod frame;
pub mod head;

pub use assembly::{AssemblyTemplate, Component, ComponentShape, PosedComponent};
pub use catalog::Catalog;
pub use frame::MachineFrame;
pub use head::HeadAngles;
