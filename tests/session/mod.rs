//! The interactive-perception loop end to end in simulation.

mod closed_loop;
mod faults;
mod open_loop;
mod recording;
mod support;
