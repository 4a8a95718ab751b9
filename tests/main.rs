//! All integration tests in one binary (each test binary links the whole stack), a module per area.

mod cli;
mod control;
mod eval;
mod fuzz;
mod perception;
mod planner;
mod record;
mod repository;
mod session;
mod sim;
mod support;
