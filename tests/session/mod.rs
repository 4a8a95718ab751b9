//! The interactive-perception loop end to end in simulation.

mod closed_loop;
mod faults;
mod recording;
mod support;
