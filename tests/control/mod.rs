//! Tests of `inhand::control`: the YuMi model against its URDF, the ECTS (eq. 5), the relative
//! motions (eq. 3, 4) and the push primitive on an ideal kinematic backend.

mod backend;
mod ects;
mod ik;
mod kinematics;
mod primitive;
mod urdf;
