//! The depth camera: analytic depth, occlusion by the fingers, dropouts and noise statistics.
