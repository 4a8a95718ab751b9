//! The interactive-perception loop end to end in simulation.

mod closed_loop;
mod faults;
mod initial_grasp;
mod open_loop;
mod perceived;
mod push_effect;
mod reach;
mod recording;
mod ros2_readers;
mod support;
