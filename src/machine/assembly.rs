//! The probe assembly as collision shapes, posed from the tip-centre position.
pub struct AssemblyTemplate;
pub enum Component {}
pub enum ComponentShape {}
pub struct PosedComponent;
