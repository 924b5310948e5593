//! The machine frame: table, bridge, ram.
pub struct MachineFrame;
