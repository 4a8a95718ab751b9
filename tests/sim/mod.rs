//! The simulated lab: push outcomes and the depth camera.

mod camera;
mod fixtures;
mod friction;
mod push;
mod robot;
mod world;
