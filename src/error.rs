//! The library's error type: one enum whose messages say what is wrong and where, so the CLI can
//! print them on one line (exit code 1), and the planner's negative verdicts (exit code 2).

use std::path::PathBuf;

/// Result alias used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in `inhand`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A file was read but its content is not what it should be.
    #[error("{}: {message}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A point cloud that cannot be used (empty, NaN or infinite coordinates, ...).
    #[error("invalid point cloud: {0}")]
    InvalidCloud(String),
    /// An initial grasp that cannot be used (zero closing axis, contact far from the cloud, ...).
    #[error("invalid grasp: {0}")]
    InvalidGrasp(String),
    /// A desired grasp that cannot be used (NaN, ...).
    #[error("invalid goal: {0}")]
    InvalidGoal(String),
    /// A parameter outside its meaningful range.
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
    /// The user interrupted the command (Ctrl-C); recordings were finalised.
    #[error("interrupted (Ctrl-C); the recordings written so far are complete")]
    Interrupted,
    /// The planner found no plan: a clean negative verdict, not a failure of the program.
    #[error("no plan: {0}")]
    Infeasible(#[from] Infeasible),
}

/// Why the planner returned no plan (section III-D and Algorithm 3). These are verdicts about the
/// task, reported with exit code 2; `reason()` is the stable string of the JSON interface.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Infeasible {
    /// |P_d| > 0 and P_s ∩ P_d = ∅: the desired contact is visible but not on the sliding area.
    #[error("regrasp needed: the desired contact is on the object but not on the sliding area")]
    RegraspNeeded,
    /// P_d = ∅ on a full model: the desired contact is not on the object.
    #[error("the desired contact is off the object (no model point within δ of it)")]
    GoalOffObject,
    /// Neither the greedy Algorithm 3 nor the lattice search reached cd; the explanation says
    /// where the search ended and which rule rejected each candidate there.
    #[error("{}", .0.summary())]
    NoPlan(Box<crate::planner::Explanation>),
}

impl Infeasible {
    /// The `"reason"` string of the JSON interface.
    pub fn reason(&self) -> &'static str {
        match self {
            Infeasible::RegraspNeeded => "regrasp_needed",
            Infeasible::GoalOffObject => "goal_off_object",
            // The lattice search visited every configuration it could reach: no plan at its
            // resolution.
            Infeasible::NoPlan(e) if e.exhausted => "infeasible",
            // It stopped at its budget (or did not run): not a proof.
            Infeasible::NoPlan(e) if e.search == crate::planner::SearchKind::Graph => "search_limit",
            Infeasible::NoPlan(_) => "max_iterations",
        }
    }
}

impl Error {
    /// The process exit code for this error: 2 for a clean negative verdict, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Infeasible(_) => 2,
            _ => 1,
        }
    }

    /// An error about the content of a file.
    pub fn file(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::File { path: path.into(), message: message.into() }
    }

    /// An I/O error on a file.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), source }
    }
}
