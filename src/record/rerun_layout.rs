//! The viewer layout an inhand recording opens with: the 3-D scene large on the left; the depth
//! image, the error curves and the loop's decisions on the right; the `step` timeline selected.

use rerun::blueprint::{
    Blueprint, Horizontal, Spatial2DView, Spatial3DView, Tabs, TextDocumentView, TextLogView, TimePanel, TimeSeriesView,
    Vertical,
};

/// The default blueprint (a user's own layout in the viewer takes precedence once saved).
pub(super) fn session_blueprint() -> Blueprint {
    // The depth image is shown in its own view; in 3-D its back-projected cloud stands for it.
    let scene = Spatial3DView::new("scene").with_origin("/world").with_contents(["+ /world/**", "- /world/camera/depth"]);
    let depth = Spatial2DView::new("depth camera").with_origin("/world/camera/depth");
    let position = TimeSeriesView::new("position errors (mm)")
        .with_origin("/metrics")
        .with_contents(["/metrics/position_error_mm", "/metrics/estimate_error_mm", "/metrics/icp_rmse_mm"]);
    let angle = TimeSeriesView::new("angle errors (rad)")
        .with_origin("/metrics")
        .with_contents(["/metrics/angle_error_rad", "/metrics/estimate_error_rad"]);
    let pushes = TimeSeriesView::new("pushes")
        .with_origin("/metrics")
        .with_contents(["/metrics/pushes_planned", "/metrics/pushes_executed"]);
    let curves = Tabs::new([position.into(), angle.into(), pushes.into()]);
    let notes = Tabs::new([
        TextLogView::new("decisions").with_origin("/log").into(),
        TextDocumentView::new("session").with_origin("/session").into(),
    ]);
    let side = Vertical::new([depth.into(), curves.into(), notes.into()]).with_row_shares([1.0, 1.0, 1.0]);
    Blueprint::new(Horizontal::new([scene.into(), side.into()]).with_column_shares([3.0, 2.0]))
        .with_time_panel(TimePanel::new().with_timeline("step"))
}
