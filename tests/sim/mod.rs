//! The simulated lab: push outcomes and the depth camera.

mod camera;
mod fixtures;
mod push;
mod robot;
mod world;
