//! `inhand plan --rrd FILE`: the planner's view of one task in the Rerun viewer, drawn in 2-D in
//! the sliding-plane frame (`plane/`; a 2-D view draws y downwards, so it shows the slice as
//! the fingertip sees it, looking along the closing axis z̃): the slice at the initial contact (P_s green, obstacles red, the rest of the
//! footprint grey), the border's push surfaces with their outward normals, the goal, and either
//! the plan (the contact's path red, push points and directions orange, finger directions blue)
//! or, when there is none, the explanation: every candidate motion tried where the search ended,
//! coloured and labelled by the rule that rejected it.

use super::rerun_scene::{FINGER_BLUE, GOAL_GREEN, PATH_RED, PUSH_ORANGE};
use crate::geometry::{unit_at, PlanarGrasp};
use crate::planner::slice::SliceCell;
use crate::planner::{CandidateMotion, Explanation, Plan, PlanningContext, PushMotion, Rule};
use crate::{Error, Result};
use nalgebra::Vector2;
use rerun::{Arrows2D, AsComponents, LineStrips2D, Points2D, RecordingStream, RecordingStreamBuilder, TextDocument};
use std::path::Path;

/// Length of the drawn candidate directions and finger directions, metres.
const ARROW_M: f64 = 0.02;
/// Length of the drawn border normals, metres.
const NORMAL_M: f64 = 0.006;

/// Writes the drawing of a planned task (`Ok`) or of why it has no plan (`Err`).
pub fn write_plan_rrd(
    path: &Path,
    context: &PlanningContext<'_>,
    initial: &PlanarGrasp,
    goal: &PlanarGrasp,
    outcome: std::result::Result<&Plan, &Explanation>,
) -> Result<()> {
    let stream = RecordingStreamBuilder::new(super::RERUN_APPLICATION_ID)
        .save(path)
        .map_err(|e| Error::file(path, format!("cannot start the Rerun recording: {e}")))?;
    let drawing = Drawing { stream: &stream, path, context };
    drawing.slice()?;
    drawing.grasp("plane/start", initial, FINGER_BLUE)?;
    drawing.grasp("plane/goal", goal, GOAL_GREEN)?;
    let text = match outcome {
        Ok(plan) => {
            drawing.plan(plan)?;
            format!("{} push(es), planned by the {} search", plan.pushes.len(), plan.search.name())
        }
        Err(explanation) => {
            drawing.explanation(explanation)?;
            format!("no plan: {}", explanation.summary())
        }
    };
    drawing.log("summary", &TextDocument::new(text))?;
    stream.flush_blocking().map_err(|e| Error::file(path, format!("cannot write the Rerun recording: {e}")))
}

struct Drawing<'a> {
    stream: &'a RecordingStream,
    path: &'a Path,
    context: &'a PlanningContext<'a>,
}

impl Drawing<'_> {
    fn log(&self, entity: &str, archetype: &impl AsComponents) -> Result<()> {
        let logged = self.stream.log_static(entity, archetype);
        logged.map_err(|e| Error::file(self.path, format!("cannot log {entity}: {e}")))
    }


    fn slice(&self) -> Result<()> {
        let slice = self.context.slice();
        for (kind, entity, color) in [
            (SliceCell::Support, "plane/slice/support", [60, 170, 90, 255]),
            (SliceCell::Obstacle, "plane/slice/obstacles", [210, 60, 50, 255]),
            (SliceCell::Footprint, "plane/slice/footprint", [150, 150, 150, 255]),
        ] {
            let points: Vec<[f32; 2]> = slice.cells().filter(|(_, k)| *k == kind).map(|(p, _)| f32x2(&p)).collect();
            let radius = (slice.cell_size() / 2.0) as f32;
            self.log(entity, &Points2D::new(points).with_radii([radius]).with_colors([color]))?;
        }
        let border: Vec<_> = slice.border().collect();
        let normals = Arrows2D::from_vectors(border.iter().map(|(_, n, _)| f32x2(&(n * NORMAL_M))))
            .with_origins(border.iter().map(|(p, _, _)| f32x2(p)))
            .with_colors([[90, 90, 200, 255]])
            .with_radii([0.0003]);
        self.log("plane/slice/border_normals", &normals)
    }

    fn grasp(&self, entity: &str, grasp: &PlanarGrasp, color: [u8; 4]) -> Result<()> {
        let arrow = Arrows2D::from_vectors([f32x2(&(unit_at(grasp.angle) * ARROW_M))])
            .with_origins([f32x2(&grasp.contact)])
            .with_colors([color])
            .with_radii([0.0012]);
        self.log(entity, &arrow)
    }

    fn plan(&self, plan: &Plan) -> Result<()> {
        let mut path = vec![f32x2(&plan.initial.contact)];
        let mut fingers = Vec::new();
        for push in &plan.pushes {
            fingers.push((push.before.contact, push.before.angle));
            if let PushMotion::Translation(t) = push.motion {
                path.push(f32x2(&(push.before.contact + t)));
            }
        }
        fingers.push((plan.final_grasp.contact, plan.final_grasp.angle));
        self.log("plane/plan/path", &LineStrips2D::new([path]).with_colors([PATH_RED]).with_radii([0.0008]))?;
        let arrows = Arrows2D::from_vectors(fingers.iter().map(|(_, a)| f32x2(&(unit_at(*a) * ARROW_M))))
            .with_origins(fingers.iter().map(|(p, _)| f32x2(p)))
            .with_colors([FINGER_BLUE])
            .with_radii([0.0006]);
        self.log("plane/plan/fingers", &arrows)?;
        let pushes = Arrows2D::from_vectors(plan.pushes.iter().map(|p| f32x2(&(p.point.direction_plane * ARROW_M))))
            .with_origins(plan.pushes.iter().map(|p| f32x2(&(p.point.point_plane - p.point.direction_plane * ARROW_M))))
            .with_colors([PUSH_ORANGE])
            .with_radii([0.001])
            .with_labels(plan.pushes.iter().enumerate().map(|(i, _)| format!("push {}", i + 1)));
        self.log("plane/plan/pushes", &pushes)
    }

    fn explanation(&self, explanation: &Explanation) -> Result<()> {
        let end = explanation.at;
        self.grasp("plane/explanation/at", &end, [255, 255, 255, 255])?;
        let (mut vectors, mut labels, mut colors) = (Vec::new(), Vec::new(), Vec::new());
        for candidate in &explanation.candidates {
            let (direction, what) = match candidate.motion {
                CandidateMotion::Translation(d) => (d, "slide".to_string()),
                CandidateMotion::Rotation(r) => (unit_at(end.angle + r), format!("turn {r:+.2}")),
            };
            vectors.push(f32x2(&(direction * ARROW_M)));
            labels.push(format!("{what}: {}", candidate.rejection.rule.name()));
            colors.push(rule_color(candidate.rejection.rule));
        }
        let origin = f32x2(&end.contact);
        let arrows = Arrows2D::from_vectors(vectors.clone())
            .with_origins(std::iter::repeat_n(origin, vectors.len()))
            .with_colors(colors)
            .with_radii([0.0004])
            .with_labels(labels);
        self.log("plane/explanation/candidates", &arrows)
    }
}

/// A plane point or vector, f32.
fn f32x2(v: &Vector2<f64>) -> [f32; 2] {
    [v.x as f32, v.y as f32]
}

/// One colour per rule, so the rejections read at a glance.
fn rule_color(rule: Rule) -> [u8; 4] {
    match rule {
        Rule::Eta => [250, 200, 40, 255],
        Rule::NormalAway => [240, 120, 40, 255],
        Rule::NoBorder => [160, 160, 160, 255],
        Rule::BorderUnobserved => [110, 110, 140, 255],
        Rule::ApproachBlocked => [180, 90, 200, 255],
        Rule::NearGripper => [60, 120, 240, 255],
        Rule::Unreachable => [230, 40, 160, 255],
        Rule::FingertipLeavesSlice => [40, 200, 200, 255],
        Rule::FingerBodyCollides => [220, 40, 40, 255],
        Rule::SweepCollides => [120, 40, 40, 255],
    }
}
