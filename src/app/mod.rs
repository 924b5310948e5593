//! The live application outside the toolkits' details: the editing [`session::Session`]
//! (plan + scene + segment statuses, shared with `hvcmm render`), the mouse stylus
//! ([`stylus`]: ray → tip touch through the servo → MP capture), the [`editor::Editor`]
//! state with its background jobs, and the winit [`window`].

pub mod editor;
pub mod live_stylus;
pub mod pointer;
pub mod recovery;
pub mod session;
pub mod stylus;
pub mod window;
