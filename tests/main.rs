//! All integration tests in one binary (each test binary links the whole stack).

mod cli;
mod planner;
mod sim;
mod support;
