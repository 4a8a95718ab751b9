//! Why a plan was not found: every candidate motion the planner tried at the configuration where
//! its search ended, and the rule of sections III-D to III-F that rejected it.
//!
//! Each rule is one test of the paper: a translation along d needs a border where the ray from
//! the contact along d leaves the object (III-E-1), whose outward normal n satisfies n·d > 0 and
//! |n⊥·d| ≤ η, clear of the grasping gripper, with room for the pusher to come in; the fingertip
//! must stay on P_s (eq. 1) and the finger body must not hit the object (III-F); a rotation must
//! sweep a free sector (III-F) and have a push point (III-E-2). The caller's admissibility
//! predicate (the pushing arm's reach) is the last test of a push.

use crate::geometry::PlanarGrasp;
use nalgebra::Vector2;
use serde::Serialize;
use std::collections::BTreeMap;

/// The rule that rejected a candidate motion (the `"rule"` strings of the JSON interface).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Rule {
    /// |n⊥·d| / (‖n⊥‖‖d‖) > η (η_rotation for a rotation's push, against its direction and
    /// against the push point's arc): the push is too oblique to the border (III-E).
    Eta,
    /// n·d ≤ 0: the border there faces away from the motion (III-E).
    NormalAway,
    /// No border along the ray from the contact, or no straight border there to push on (a
    /// corner), or no push point on the side the rotation needs (III-E).
    NoBorder,
    /// In a partial view with observed free space: the ray from the contact runs from the
    /// observed surface into unknown space (an occlusion edge, the image border, the space the
    /// fingers hide) before any observed free space, or through unknown space alone into observed
    /// free space, so the object's border there is not known.
    BorderUnobserved,
    /// The pusher cannot come to the push point without touching the object first.
    ApproachBlocked,
    /// The push point is too close to the grasping gripper (III-E).
    NearGripper,
    /// The caller's predicate refused the push (out of the pushing arm's reach, or avoided).
    Unreachable,
    /// The fingertip would leave the sliding area P_s (eq. 1, III-F's second case).
    FingertipLeavesSlice,
    /// The finger body would hit the object (III-F's third case).
    FingerBodyCollides,
    /// The circle sector the finger sweeps during the rotation hits the object (III-F).
    SweepCollides,
}

impl Rule {
    /// Every rule, in the order a push is tested.
    pub const ALL: [Rule; 10] = [
        Rule::NoBorder,
        Rule::BorderUnobserved,
        Rule::NormalAway,
        Rule::Eta,
        Rule::NearGripper,
        Rule::ApproachBlocked,
        Rule::Unreachable,
        Rule::FingertipLeavesSlice,
        Rule::FingerBodyCollides,
        Rule::SweepCollides,
    ];

    /// The JSON name of the rule.
    pub fn name(&self) -> &'static str {
        match self {
            Rule::Eta => "eta",
            Rule::NormalAway => "normal_away",
            Rule::NoBorder => "no_border",
            Rule::BorderUnobserved => "border_unobserved",
            Rule::ApproachBlocked => "approach_blocked",
            Rule::NearGripper => "near_gripper",
            Rule::Unreachable => "unreachable",
            Rule::FingertipLeavesSlice => "fingertip_leaves_slice",
            Rule::FingerBodyCollides => "finger_body_collides",
            Rule::SweepCollides => "sweep_collides",
        }
    }

    /// How far down the sequence of tests of a push this rule sits (a candidate rejected by a
    /// later rule came closer to being feasible).
    pub(super) fn stage(&self) -> usize {
        Rule::ALL.iter().position(|r| r == self).unwrap_or(0)
    }
}

/// A rejection: the rule, and for [`Rule::Unreachable`] what the predicate said.
#[derive(Debug, Clone, PartialEq)]
pub struct Rejection {
    /// The rule.
    pub rule: Rule,
    /// The predicate's reason, for [`Rule::Unreachable`].
    pub detail: Option<String>,
}

impl Rejection {
    /// A rejection by a geometric rule.
    pub fn by(rule: Rule) -> Self {
        Self { rule, detail: None }
    }
}

impl From<Rule> for Rejection {
    fn from(rule: Rule) -> Self {
        Self::by(rule)
    }
}

/// A candidate motion at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CandidateMotion {
    /// A translation of the fingertip along this unit direction (sliding-plane frame).
    Translation(Vector2<f64>),
    /// A rotation of the finger by this angle, radians.
    Rotation(f64),
}

/// One candidate and why it was rejected.
#[derive(Debug, Clone, PartialEq)]
pub struct RejectedCandidate {
    /// The motion tried.
    pub motion: CandidateMotion,
    /// Why it was not taken.
    pub rejection: Rejection,
}

/// Which search a plan or an explanation comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SearchKind {
    /// The paper's greedy Algorithm 3.
    Greedy,
    /// The lattice search run when the greedy fails.
    Graph,
    /// What a closed loop had left of its previous plan, re-anchored (module `continuation`).
    Continued,
}

impl SearchKind {
    /// The JSON name.
    pub fn name(&self) -> &'static str {
        match self {
            SearchKind::Greedy => "greedy",
            SearchKind::Graph => "graph",
            SearchKind::Continued => "continued",
        }
    }
}

/// Counts of rejections by rule.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RuleCounts(BTreeMap<Rule, usize>);

impl RuleCounts {
    /// Counts one rejection.
    pub fn add(&mut self, rule: Rule) {
        *self.0.entry(rule).or_default() += 1;
    }

    /// Adds another tally.
    pub fn merge(&mut self, other: &RuleCounts) {
        for (rule, count) in &other.0 {
            *self.0.entry(*rule).or_default() += count;
        }
    }

    /// The count of one rule.
    pub fn get(&self, rule: Rule) -> usize {
        self.0.get(&rule).copied().unwrap_or(0)
    }

    /// The total number of rejections.
    pub fn total(&self) -> usize {
        self.0.values().sum()
    }

    /// (rule, count) pairs with a non-zero count, in [`Rule`] order.
    pub fn iter(&self) -> impl Iterator<Item = (Rule, usize)> + '_ {
        self.0.iter().map(|(r, c)| (*r, *c))
    }

    /// The counts as a JSON object keyed by rule name.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::Value::Object(self.iter().map(|(r, c)| (r.name().to_string(), c.into())).collect())
    }
}

/// Why no plan was found: the configuration where the search ended, every candidate tried there
/// and its rejection, and for the graph search how much of the graph it explored.
#[derive(Debug, Clone, PartialEq)]
pub struct Explanation {
    /// The search whose end this explains (the graph search when it ran).
    pub search: SearchKind,
    /// Where the search ended: the greedy's stuck configuration, or the explored configuration
    /// closest to the goal among those reached by pushes that each end nearer it (sliding-plane
    /// frame).
    pub at: PlanarGrasp,
    /// The candidates tried at `at` and the rule that rejected each.
    pub candidates: Vec<RejectedCandidate>,
    /// What the greedy search said, when the graph search ran after it.
    pub greedy_detail: String,
    /// Configurations the graph search expanded (0 when it did not run).
    pub nodes_expanded: usize,
    /// Whether the graph search visited every configuration it could reach (a proof of
    /// infeasibility at its resolution), rather than stopping at its budget.
    pub exhausted: bool,
    /// Rejections of every motion the graph search evaluated, by rule.
    pub search_counts: RuleCounts,
    /// The graph search's plan to `at`, when `at` is at least one lattice step nearer the goal
    /// than the start: feasible pushes towards a goal out of reach, each ending nearer it than
    /// it began (so that executing the first and planning again never turns away). On a partial
    /// view the loop may take them to see more of the object (section VI: "the object
    /// information is increased at the same time as the object is manipulated"), then plan
    /// again.
    pub progress: Option<super::Plan>,
}

impl Explanation {
    /// The rejections of the candidates at `at`, by rule.
    pub fn candidate_counts(&self) -> RuleCounts {
        let mut counts = RuleCounts::default();
        for candidate in &self.candidates {
            counts.add(candidate.rejection.rule);
        }
        counts
    }

    /// One line: where the search ended (and how many feasible pushes reach it, when they bring
    /// the grasp nearer the goal) and the rules that rejected the candidates there.
    pub fn summary(&self) -> String {
        let rules: Vec<String> =
            self.candidate_counts().iter().map(|(rule, count)| format!("{} {count}", rule.name())).collect();
        let search = match self.search {
            SearchKind::Greedy => "greedy search".to_string(),
            // (Not an explanation's search: a continuation that fails gives way to a new plan.)
            SearchKind::Continued => "the previous plan continued".to_string(),
            SearchKind::Graph if self.exhausted => {
                format!("graph search exhausted after {} configurations", self.nodes_expanded)
            }
            SearchKind::Graph => format!("graph search stopped at its budget of {} configurations", self.nodes_expanded),
        };
        let reached_by = match &self.progress {
            Some(plan) => format!(" (reached by {} feasible push(es) towards the goal)", plan.pushes.len()),
            None => String::new(),
        };
        format!(
            "{search}; closest configuration ({:.4}, {:.4}) m, {:.3} rad{reached_by}: {} candidates rejected ({})",
            self.at.contact.x,
            self.at.contact.y,
            self.at.angle,
            self.candidates.len(),
            if rules.is_empty() { "none tried".to_string() } else { rules.join(", ") }
        )
    }

    /// The `"explanation"` object of the JSON interface.
    pub fn to_json(&self) -> serde_json::Value {
        let candidates: Vec<serde_json::Value> = self
            .candidates
            .iter()
            .map(|c| {
                let mut entry = match c.motion {
                    CandidateMotion::Translation(d) => serde_json::json!({"kind": "translation", "direction": [d.x, d.y]}),
                    CandidateMotion::Rotation(r) => serde_json::json!({"kind": "rotation", "rotation": r}),
                };
                entry["rule"] = c.rejection.rule.name().into();
                if let Some(detail) = &c.rejection.detail {
                    entry["detail"] = detail.clone().into();
                }
                entry
            })
            .collect();
        serde_json::json!({
            "search": self.search.name(),
            "at": {"contact": [self.at.contact.x, self.at.contact.y], "angle": self.at.angle},
            "candidates": candidates,
            "rule_counts": self.candidate_counts().to_json(),
            "greedy": self.greedy_detail,
            "nodes_expanded": self.nodes_expanded,
            "exhausted": self.exhausted,
            "search_rule_counts": self.search_counts.to_json(),
            "progress_pushes": self.progress.as_ref().map(|plan| plan.pushes.len()),
        })
    }
}

impl super::context::PlanningContext<'_> {
    /// Every candidate motion at `at` towards `goal` that the rules reject, with the rule: the
    /// translations along the candidate directions of the whole circle (push, then the step's
    /// segment) and the rotations to every angle α_d + k r_Δ (sweep, then push).
    pub(super) fn rejections_at(&self, at: &PlanarGrasp, goal: &PlanarGrasp) -> Vec<RejectedCandidate> {
        let to_goal = goal.contact - at.contact;
        let remaining = to_goal.norm();
        let towards = to_goal.try_normalize(1e-9).unwrap_or_else(|| at.finger_direction());
        let mut rejected = Vec::new();
        for d in self.candidate_directions(&at.contact, &towards) {
            let next = at.contact + d * self.step_length(&d, &towards, remaining).max(self.config.t_delta * 1e-3);
            let checked = self
                .translation_push(at, &d)
                .and_then(|_| self.segment_admissible(&at.contact, &next, at.angle).map_err(Rejection::by));
            if let Err(rejection) = checked {
                rejected.push(RejectedCandidate { motion: CandidateMotion::Translation(d), rejection });
            }
        }
        let steps = (std::f64::consts::PI / self.config.r_delta).floor() as i32;
        for k in -steps..=steps {
            let rotation = crate::geometry::wrap_angle(goal.angle + k as f64 * self.config.r_delta - at.angle);
            if rotation.abs() < 1e-12 {
                continue;
            }
            let checked = if self.finger.sweep_collides(&self.slice, at, rotation) {
                Err(Rejection::by(Rule::SweepCollides))
            } else {
                self.rotation_push(at, rotation).map(|_| ())
            };
            if let Err(rejection) = checked {
                rejected.push(RejectedCandidate { motion: CandidateMotion::Rotation(rotation), rejection });
            }
        }
        rejected
    }
}
