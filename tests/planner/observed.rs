//! A partial view with what the camera saw of the space around it (section III-D's unseen space):
//! the model's edge where the view ends is not a border of the object, the space a finger hides
//! is crossed by the fingertip, and observed free space is off the object.

use crate::support::{p3, prisms_cloud};
use inhand::cloud::PointCloud;
use inhand::geometry::{ObjectGrasp, PlanarGrasp};
use inhand::planner::{Coverage, Goal, GoalContact, ObservedSpace, PlanTask, Planner, PlannerConfig, Rule};
use inhand::{Error, Infeasible};
use nalgebra::{Point3, Unit, Vector2, Vector3};
use std::f64::consts::FRAC_PI_2;
use std::sync::Arc;

/// Where the view ends: the plate (x from −0.1 to 0.1) is seen only for x < this.
const VIEW_EDGE: f64 = 0.03;

/// A square (x, y bounds) the grasping finger hides around the contact.
type Square = ([f64; 2], [f64; 2]);

/// The square a finger narrower than the plate hides.
const HIDDEN: Square = ([-0.07, -0.03], [-0.012, 0.012]);

/// The square a finger wider than the plate (80 mm) hides: the plate's whole width.
const WIDE_HIDDEN: Square = ([-0.07, -0.03], [-0.05, 0.05]);

fn inside(square: &Square, p: &Point3<f64>) -> bool {
    (square.0[0]..=square.0[1]).contains(&p.x) && (square.1[0]..=square.1[1]).contains(&p.y)
}

/// The plate as the camera saw it around the narrower finger ([`plate_seen_around`]).
fn partial_plate() -> PointCloud {
    plate_seen_around(&HIDDEN)
}

/// A 200 × 80 × 10 mm plate seen from above: its top face and sides for x < [`VIEW_EDGE`], less
/// the square `hidden` that the finger at (−0.05, 0) hides.
fn plate_seen_around(hidden: &Square) -> PointCloud {
    let full = prisms_cloud(&[(vec![[-0.1, -0.04], [0.1, -0.04], [0.1, 0.04], [-0.1, 0.04]], 0.0, 0.01)]);
    let points_normals: Vec<_> = full
        .points()
        .iter()
        .zip(full.normals().unwrap())
        .filter(|(p, n)| p.x < VIEW_EDGE && n.z > -0.5 && !inside(hidden, p))
        .map(|(p, n)| (*p, *n))
        .collect();
    let (points, normals) = points_normals.into_iter().unzip();
    PointCloud::new(points, Some(normals)).unwrap()
}

/// What the camera saw: everything outside the plate is free for x < [`VIEW_EDGE`]; beyond it
/// nothing was seen, nor under the finger (its square).
#[derive(Debug)]
struct SeenSpace(Square);

impl ObservedSpace for SeenSpace {
    fn is_free(&self, p: &Point3<f64>) -> bool {
        let in_plate = p.x.abs() <= 0.101 && p.y.abs() <= 0.041 && (-0.001..=0.011).contains(&p.z);
        p.x < VIEW_EDGE && !in_plate && !inside(&self.0, p)
    }
}

fn grasp() -> ObjectGrasp {
    ObjectGrasp { contact: p3(-0.05, 0.0, 0.01), closing_axis: Unit::new_normalize(-Vector3::z()), angle: FRAC_PI_2 }
}

fn planner(observed: bool) -> Planner {
    let mut planner = Planner::new(partial_plate(), Coverage::Partial, PlannerConfig::default()).unwrap();
    if observed {
        planner.observe_space(Arc::new(SeenSpace(HIDDEN)));
    }
    planner
}

fn slide(offset_x: f64) -> PlanTask<'static> {
    let initial = grasp();
    let goal = Goal { contact: GoalContact::Offset(Vector2::new(offset_x, 0.0)), angle: initial.angle };
    PlanTask { initial, goal, tolerance: None, pusher_side: None, admissibility: None }
}

#[test]
fn the_edge_of_the_view_is_never_a_push_point() {
    let g = grasp();
    let towards_edge = Vector3::x();
    // Without the observed space the view's edge looks like the object's border.
    let mut blind = planner(false);
    let context = blind.context(&g.contact, &g.closing_axis).unwrap();
    let (start, d) = (PlanarGrasp::new(Vector2::zeros(), g.angle), context.plane().project_direction(&towards_edge));
    let guessed = context.translation_push(&start, &d).expect("the view's edge taken for a border");
    assert!((guessed.point_object.x - VIEW_EDGE).abs() < 0.005, "{}", guessed.point_object);

    let mut seeing = planner(true);
    let context = seeing.context(&g.contact, &g.closing_axis).unwrap();
    let refused = context.translation_push(&start, &d).expect_err("no observed border towards the unseen part");
    assert_eq!(refused.rule, Rule::BorderUnobserved);
    // Towards the far end the plate's end face is seen, with free space beyond it.
    let away = context.translation_push(&start, &-d).expect("the seen end face is a push point");
    assert!((away.point_object.x + 0.1).abs() < 0.005, "{}", away.point_object);
    // No border point the planner pushes faces out of the view's edge.
    let mut seen_faces = 0;
    for (point, normal, _) in context.slice().border() {
        let object = context.plane().to_object(&point, 0.0);
        let facing_edge = context.plane().project_direction(&towards_edge).dot(&normal) > 0.7;
        assert!(!(facing_edge && object.x > VIEW_EDGE - 0.006), "a border point on the view's edge at {object}");
        seen_faces += 1;
    }
    assert!(seen_faces > 50, "the seen sides and end are border: {seen_faces} points");
}

#[test]
fn the_fingertip_crosses_unknown_space_but_not_space_seen_free() {
    let g = grasp();
    let mut seeing = planner(true);
    let context = seeing.context(&g.contact, &g.closing_axis).unwrap();
    let at = |x: f64, y: f64| context.plane().project(&p3(x, y, 0.01));
    assert!(context.slice().fingertip_admissible(&at(-0.035, 0.0)), "under the finger: unknown, assumed free");
    assert!(context.slice().fingertip_admissible(&at(0.06, 0.0)), "the unseen part: unknown, assumed free");
    assert!(context.slice().fingertip_admissible(&at(-0.02, 0.0)), "the seen top face");
    assert!(!context.slice().fingertip_admissible(&at(-0.05, -0.05)), "beside the plate: seen free");
    assert!(!context.slice().observed_free(&at(-0.05, 0.0)), "the finger's volume is never free");
}

#[test]
fn a_slide_across_the_hidden_square_plans_and_one_towards_the_unseen_part_says_why_not() {
    let mut seeing = planner(true);
    // 30 mm towards the seen end face, starting in the square the finger hides.
    let plan = seeing.plan(&slide(-0.03)).expect("a plan across unknown space to a seen border");
    let first = plan.pushes.first().expect("at least one push");
    assert!((first.point.point_object.x + 0.1).abs() < 0.005, "{}", first.point.point_object);
    // 60 mm towards the unseen part: its border was never observed.
    let outcome = seeing.plan(&slide(0.06));
    let Err(Error::Infeasible(Infeasible::NoPlan(explanation))) = outcome else { panic!("{outcome:?}") };
    assert!(explanation.search_counts.get(Rule::BorderUnobserved) > 0, "{}", explanation.summary());
}

#[test]
fn a_ray_from_under_the_finger_straight_into_free_space_has_an_unobserved_border() {
    // The finger hides the plate's whole width around the contact: across the plate, the ray
    // runs from the hidden square straight into space seen free. The plate's side is somewhere
    // in the hidden square, not "no border".
    let mut seeing = Planner::new(plate_seen_around(&WIDE_HIDDEN), Coverage::Partial, PlannerConfig::default()).unwrap();
    seeing.observe_space(Arc::new(SeenSpace(WIDE_HIDDEN)));
    let g = grasp();
    let context = seeing.context(&g.contact, &g.closing_axis).unwrap();
    let start = PlanarGrasp::new(Vector2::zeros(), g.angle);
    for across in [Vector3::y(), -Vector3::y()] {
        let d = context.plane().project_direction(&across);
        let refused = context.translation_push(&start, &d).expect_err("the side under the finger was never seen");
        assert_eq!(refused.rule, Rule::BorderUnobserved, "along {across:?}");
    }
    // Along the plate the end face beyond the hidden square is seen, with free space beyond it.
    let d = context.plane().project_direction(&-Vector3::x());
    let end = context.translation_push(&start, &d).expect("the seen end face is a push point");
    assert!((end.point_object.x + 0.1).abs() < 0.005, "{}", end.point_object);
}
