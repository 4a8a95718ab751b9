//! The simulated lab: object models (meshes and the paper's procedural shapes).

mod objects;

pub use objects::{ObjectModel, Part, ProceduralShape};
