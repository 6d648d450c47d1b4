//! `lm run --replay R.html` (cli.md): a self-contained 3D replay of a run.
//! `scene` turns the cell, the world as the run started and the run's
//! thinned trace rows into the scene as data (meshes, per-frame poses in
//! STATION, the TCP path, collisions); `page` writes it into one HTML file
//! with the viewer and three.js inlined. docs/decisions-replay.md.

pub mod page;
pub mod scene;

pub use page::html;
pub use scene::{scene, Scene, SceneOptions, Start};

/// Rows per robot the replay keeps from the trace ([`crate::executive::trace::Thinned`]
/// keeps between this and twice this): enough for its 2,000 frames.
pub const REPLAY_ROWS: usize = 2000;
