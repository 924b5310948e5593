//! The live application outside the toolkits' details: the editing [`session::Session`]
//! (plan + scene + segment statuses, shared with `hvcmm render`), the mouse stylus
//! ([`stylus`]: ray → tip touch through the servo → MP capture), the [`editor::Editor`]
//! state with its background jobs, the mouse teach pendant ([`teach_drive`]), the
//! simulated CMM run ([`simulate`]) and the winit [`window`].

pub mod editor;
pub mod live_stylus;
pub mod pointer;
pub mod recovery;
pub mod session;
pub mod simulate;
pub mod stylus;
pub mod teach_drive;
pub mod window;
