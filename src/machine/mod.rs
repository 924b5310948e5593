//! The virtual CMM: machine frame (table, bridge, ram), probe head with A/B indexing,
//! probe body, extension, stylus and tip; catalogs in assets/*.ron.

pub mod assembly;
pub mod catalog;
pub mod frame;
pub mod head;

pub use assembly::{
    to_parry, AssemblyTemplate, Component, ComponentShape, PosedAssembly, PosedComponent,
    MAX_COMPONENTS,
};
pub use catalog::{
    Catalog, CatalogError, ExtensionSpec, HeadSpec, MachineSpec, ProbeAssemblySpec, ProbeSpec,
    StylusSpec,
};
pub use frame::{FramePart, MachineFrame};
pub use head::HeadAngles;
