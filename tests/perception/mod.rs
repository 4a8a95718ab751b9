//! Perception tests: depth I/O on a real frame, segmentation, ICP, fusion and the grasp estimate,
//! on views rendered by a small ray-casting pinhole camera ([`render`]).

mod artefacts;
mod camera_refinement;
mod depth_io;
mod finger_clearance;
mod fusion;
mod grasp;
mod icp;
mod lab;
mod planar_icp;
mod render;
mod segment;
mod symmetry;
mod urdf_filter;
