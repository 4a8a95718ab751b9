//! The planning census (`inhand eval --planning-only`): tasks drawn as the evaluation draws them
//! (its grasp filters, but not its "the planner solves it" filter), each planned on the object's
//! full model with the loop's settings; per object, how many the greedy Algorithm 3 plans, how
//! many only the lattice search plans, how many are proven infeasible at the planner's
//! resolution, and the rules that rejected the candidates where those searches ended.

use super::tasks::{draw_candidates, task_planner, TaskRanges};
use crate::planner::{RuleCounts, SearchKind};
use crate::scenario::Scenario;
use crate::{Error, Infeasible, Result};
use serde_json::{json, Value};

/// The census of one object.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CensusRow {
    /// The scenario's name.
    pub object: String,
    /// Tasks planned.
    pub tasks: usize,
    /// Planned by the greedy Algorithm 3.
    pub greedy: usize,
    /// Planned by the lattice search only.
    pub graph_only: usize,
    /// Proven infeasible: the lattice search exhausted its graph.
    pub infeasible: usize,
    /// The lattice search stopped at its budget.
    pub search_limit: usize,
    /// The goal needs a regrasp (section III-D).
    pub regrasp_needed: usize,
    /// The goal is off the model.
    pub goal_off_object: usize,
    /// The rules that rejected the candidates where the infeasible searches ended.
    pub infeasible_rules: RuleCounts,
}

/// Plans `count` tasks drawn on the scenario's object (deterministically from `seed`), holding
/// only those the simulated lab can hold (`check_lab`).
pub fn census(
    scenario: &Scenario,
    count: usize,
    seed: u64,
    ranges: &TaskRanges,
    check_lab: &dyn Fn(&super::EvalTask) -> bool,
) -> Result<CensusRow> {
    let mut planner = task_planner(scenario)?;
    let mut row = CensusRow { object: scenario.name.clone(), ..CensusRow::default() };
    let mut failure = None;
    draw_candidates(scenario, count, seed, ranges, &mut |task| {
        if failure.is_some() || !check_lab(task) {
            return false;
        }
        row.tasks += 1;
        match planner.plan(&task.plan_task()) {
            Ok(plan) if plan.search == SearchKind::Greedy => row.greedy += 1,
            Ok(_) => row.graph_only += 1,
            Err(Error::Infeasible(Infeasible::NoPlan(explanation))) => {
                if explanation.exhausted {
                    row.infeasible += 1;
                    row.infeasible_rules.merge(&explanation.candidate_counts());
                } else {
                    row.search_limit += 1;
                }
            }
            Err(Error::Infeasible(Infeasible::RegraspNeeded)) => row.regrasp_needed += 1,
            Err(Error::Infeasible(Infeasible::GoalOffObject)) => row.goal_off_object += 1,
            Err(e) => failure = Some(e),
        }
        true
    })?;
    match failure {
        Some(e) => Err(e),
        None => Ok(row),
    }
}

/// The census as a Markdown table.
pub fn census_markdown(rows: &[CensusRow]) -> String {
    let mut text = String::from(
        "# Planning census\n\nTasks drawn as `inhand eval` draws them, without its \"the planner solves it\" filter, \
         planned on each object's full model with the loop's settings.\n\n\
         | object | tasks | greedy | graph only | infeasible | search limit | regrasp | goal off object | rules where infeasible |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for row in rows {
        let rules: Vec<String> = row.infeasible_rules.iter().map(|(r, c)| format!("{} {c}", r.name())).collect();
        text.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            row.object,
            row.tasks,
            row.greedy,
            row.graph_only,
            row.infeasible,
            row.search_limit,
            row.regrasp_needed,
            row.goal_off_object,
            if rules.is_empty() { "—".to_string() } else { rules.join(", ") }
        ));
    }
    text
}

/// The census as JSON (`{"schema_version": 1, "objects": [...]}`).
pub fn census_json(rows: &[CensusRow]) -> Value {
    let objects: Vec<Value> = rows
        .iter()
        .map(|row| {
            json!({
                "object": row.object,
                "tasks": row.tasks,
                "greedy": row.greedy,
                "graph_only": row.graph_only,
                "infeasible": row.infeasible,
                "search_limit": row.search_limit,
                "regrasp_needed": row.regrasp_needed,
                "goal_off_object": row.goal_off_object,
                "infeasible_rules": row.infeasible_rules.to_json(),
            })
        })
        .collect();
    json!({"schema_version": 1, "objects": objects})
}
