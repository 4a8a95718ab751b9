//! The lattice search against an exhaustive breadth-first oracle on small synthetic slices: the
//! oracle visits every configuration of the same lattice (contacts by the t_Δ cell they fall in,
//! angles α_d + k r_Δ, the last push's kind and heading) reachable by the paper's pushes, written
//! here from the public rules alone, and the two must agree on whether a plan exists.

use super::check;
use crate::support::{boxes_cloud, p3};
use inhand::geometry::{wrap_angle, ObjectGrasp, PlanarGrasp, Tolerance};
use inhand::planner::finger::FingerModel;
use inhand::planner::{Coverage, Goal, GoalContact, PlanTask, Planner, PlannerConfig, PlanningContext};
use inhand::{Error, Infeasible};
use nalgebra::{Unit, Vector2, Vector3};
use std::collections::{HashSet, VecDeque};

/// The last push of a configuration, part of its key as in the search: none, a rotation, or a
/// translation with its heading in bins of r_Δ / 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Last {
    None,
    Rotation,
    Translation(i32),
}

/// Whether any configuration reached by pushes from `start` passes the reached test.
fn oracle_reaches(context: &PlanningContext<'_>, config: &PlannerConfig, start: PlanarGrasp, goal: PlanarGrasp) -> bool {
    let tolerance = Tolerance::from_paper(config.delta, config.r_delta);
    let finger = FingerModel { length: config.finger_length, width: config.finger_width };
    let steps = (std::f64::consts::PI / config.r_delta).floor() as i32;
    let key = |g: &PlanarGrasp, last: Last| {
        let k = (wrap_angle(g.angle - goal.angle) / config.r_delta).round() as i32;
        let on_lattice = wrap_angle(goal.angle + k as f64 * config.r_delta - g.angle).abs() < 1e-9;
        let cell = ((g.contact.x / config.t_delta).round() as i64, (g.contact.y / config.t_delta).round() as i64);
        (cell, if on_lattice { k } else { i32::MIN }, last)
    };
    let heading = |d: &Vector2<f64>| Last::Translation((d.y.atan2(d.x) / (0.5 * config.r_delta)).round() as i32);
    let mut seen = HashSet::new();
    let mut queue = VecDeque::from([(start, Last::None)]);
    seen.insert(key(&start, Last::None));
    while let Some((grasp, last)) = queue.pop_front() {
        if tolerance.reached(&grasp, &goal) {
            return true;
        }
        let mut next = Vec::new();
        if last != Last::Rotation {
            for k in -steps..=steps {
                let rotation = wrap_angle(goal.angle + k as f64 * config.r_delta - grasp.angle);
                if rotation.abs() > 1e-12
                    && !finger.sweep_collides(context.slice(), &grasp, rotation)
                    && context.rotation_push(&grasp, rotation).is_ok()
                {
                    next.push((PlanarGrasp::new(grasp.contact, grasp.angle + rotation), Last::Rotation));
                }
            }
        }
        let to_goal = goal.contact - grasp.contact;
        let towards = to_goal.try_normalize(1e-9).unwrap_or_else(|| grasp.finger_direction());
        for d in context.candidate_directions(&grasp.contact, &towards) {
            let straight = to_goal.try_normalize(1e-9).is_some_and(|u| (u - d).norm() < 1e-9);
            let mut contact = grasp.contact;
            for _ in 0..config.max_iterations {
                let length = if straight { config.t_delta.min((goal.contact - contact).norm()) } else { config.t_delta };
                if length < 1e-9 {
                    break;
                }
                let here = PlanarGrasp::new(contact, grasp.angle);
                let end = contact + d * length;
                if context.translation_push(&here, &d).is_err() || context.segment_admissible(&contact, &end, grasp.angle).is_err() {
                    break;
                }
                contact = end;
                next.push((PlanarGrasp::new(contact, grasp.angle), heading(&d)));
            }
        }
        for (g, last) in next {
            if seen.insert(key(&g, last)) {
                queue.push_back((g, last));
            }
        }
    }
    false
}

/// A coarse lattice, so the oracle stays small: r_Δ = 0.5 rad (13 angles), t_Δ = 10 mm; and a
/// budget the search never meets, so that each verdict is the exhausted lattice's.
fn coarse() -> PlannerConfig {
    PlannerConfig { r_delta: 0.5, max_graph_expansions: usize::MAX, ..PlannerConfig::default() }
}

#[test]
fn the_lattice_search_and_the_oracle_agree_on_feasibility() {
    let config = coarse();
    // Plates of 140 × 90 mm, some with a notch cut into one side (two boxes leave a gap) or a
    // block standing on them, and tasks across them.
    let slices: Vec<Vec<([f64; 3], [f64; 3])>> = vec![
        vec![([0.0, 0.0, 0.0], [0.07, 0.045, 0.005])],
        vec![([-0.04, 0.0, 0.0], [0.03, 0.045, 0.005]), ([0.04, 0.0, 0.0], [0.03, 0.045, 0.005]), ([0.0, -0.03, 0.0], [0.011, 0.015, 0.005])],
        vec![([0.0, 0.0, 0.0], [0.07, 0.045, 0.005]), ([0.02, 0.01, 0.015], [0.005, 0.03, 0.01])],
    ];
    let tasks = [
        ((-0.04, 0.0, 0.0), (0.05, 0.0, 0.0)),
        ((-0.04, 0.02, 1.2), (0.04, -0.02, 1.2)),
        ((0.0, 0.0, -1.0), (0.0, 0.0, 1.5)),
        ((-0.05, -0.02, 0.3), (0.05, 0.03, -2.5)),
        ((0.03, 0.03, 2.0), (-0.03, -0.03, 2.0)),
    ];
    let mut verdicts = [0usize; 2];
    let mut progressed = 0;
    for boxes in &slices {
        let cloud = boxes_cloud(boxes);
        for &((x0, y0, a0), (xd, yd, ad)) in &tasks {
            let initial = ObjectGrasp { contact: p3(x0, y0, 0.005), closing_axis: Unit::new_normalize(-Vector3::z()), angle: a0 };
            // Plane y is −object y for this closing axis.
            let goal = Goal { contact: GoalContact::Offset(Vector2::new(xd - x0, -(yd - y0))), angle: ad };
            let mut planner = Planner::new(cloud.clone(), Coverage::Full, config.clone()).unwrap();
            let task = PlanTask { initial, goal, tolerance: None, pusher_side: None, admissibility: None };
            let searched = planner.plan(&task);
            let context = planner.context(&initial.contact, &initial.closing_axis).unwrap();
            let start = PlanarGrasp::new(Vector2::zeros(), a0);
            let goal_grasp = PlanarGrasp::new(Vector2::new(xd - x0, -(yd - y0)), ad);
            let oracle = oracle_reaches(&context, &config, start, goal_grasp);
            match &searched {
                Ok(plan) => {
                    assert!(oracle, "the search planned what the oracle calls infeasible: {boxes:?} {x0} {y0} → {xd} {yd}");
                    check::assert_obeys_rules(&context, plan, &config, &Tolerance::from_paper(config.delta, config.r_delta));
                }
                Err(Error::Infeasible(Infeasible::NoPlan(explanation))) => {
                    assert!(explanation.exhausted, "{}", explanation.summary());
                    assert!(explanation.candidate_counts().total() > 0, "a no plan without a rejection: {}", explanation.summary());
                    assert!(!oracle, "the oracle reaches what the search calls infeasible: {boxes:?} {x0} {y0} → {xd} {yd}");
                    // The pushes towards the goal obey the rules and end where the search did,
                    // a lattice step nearer the goal than the start.
                    if let Some(progress) = &explanation.progress {
                        let end = check::assert_pushes_obey_rules(&context, progress, &config);
                        assert!((end.contact - explanation.at.contact).norm() < 1e-9 && (end.angle - explanation.at.angle).abs() < 1e-9);
                        let distance = |g: &PlanarGrasp| {
                            (g.contact - goal_grasp.contact).norm() + wrap_angle(g.angle - goal_grasp.angle).abs() * config.finger_length
                        };
                        let step = config.t_delta.min(config.r_delta * config.finger_length);
                        assert!(distance(&start) - distance(&end) >= step - 1e-12, "{:?} is not nearer the goal than {start:?}", end);
                        // Every push ends nearer the goal than it began: none turns away first.
                        let grasps: Vec<PlanarGrasp> = progress.pushes.iter().map(|p| p.before).chain([end]).collect();
                        for pair in grasps.windows(2) {
                            assert!(distance(&pair[1]) < distance(&pair[0]), "a push towards the goal turns away: {:?} -> {:?}", pair[0], pair[1]);
                        }
                        let told = format!("reached by {} feasible push(es) towards the goal", progress.pushes.len());
                        assert!(explanation.summary().contains(&told), "{}", explanation.summary());
                    }
                    progressed += usize::from(explanation.progress.is_some());
                }
                Err(e) => panic!("{e}"),
            }
            verdicts[usize::from(searched.is_ok())] += 1;
        }
    }
    // The cases are not all of one kind.
    assert!(verdicts[0] > 0 && verdicts[1] > 0, "feasible and infeasible cases both occur: {verdicts:?}");
    // Some infeasible tasks allow progress towards the goal, and some do not.
    assert!(progressed > 0 && progressed < verdicts[0], "{progressed} of {} infeasible tasks with progress", verdicts[0]);
}
