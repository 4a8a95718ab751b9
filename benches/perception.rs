//! Perception benchmarks: ICP on the peer benchmark's exported clouds (`INHAND_PEER_EXPORT` = the
//! `--export-dir` of `../shared/tools/bench_peers.py`; skipped when unset), and on self-generated
//! data: back-projection and filtering of one 512×424 frame, registration, and fusion of one frame.
//! `tools/bench_icp_peers.sh` runs this next to the peers and prints the side-by-side table.

use criterion::{criterion_group, criterion_main, Criterion};
use inhand::cloud::PointCloud;
use inhand::geometry::Pose;
use inhand::nalgebra::{Matrix3, Matrix4, Point3, Rotation3, Translation3, UnitQuaternion};
use inhand::perception::{register, IcpConfig, IcpTarget, IcpTargetConfig};
use std::hint::black_box;
use std::path::{Path, PathBuf};

/// Reads a raw little-endian f64 file.
fn read_f64(path: &Path) -> Option<Vec<f64>> {
    let bytes = std::fs::read(path).ok()?;
    Some(bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8]))).collect())
}

fn read_cloud(path: &Path) -> Option<PointCloud> {
    let values = read_f64(path)?;
    let points = values.chunks_exact(3).map(|c| Point3::new(c[0], c[1], c[2])).collect();
    PointCloud::new(points, None).ok()
}

/// The exported scene: target (model), source (view) and T_gt (source = T_gt · model).
struct PeerScene {
    target: PointCloud,
    source: PointCloud,
    truth_target_from_source: Pose,
}

fn peer_scene(dir: &Path, n: usize) -> Option<PeerScene> {
    let target = read_cloud(&dir.join(format!("target_{n}.f64")))?;
    let source = read_cloud(&dir.join(format!("source_{n}.f64")))?;
    let t = read_f64(&dir.join(format!("Tgt_{n}.f64")))?;
    let m = Matrix4::from_row_slice(&t);
    let rotation = Rotation3::from_matrix(&Matrix3::from(m.fixed_view::<3, 3>(0, 0)));
    let gt = Pose::from_parts(
        Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]),
        UnitQuaternion::from_rotation_matrix(&rotation),
    );
    Some(PeerScene { target, source, truth_target_from_source: gt.inverse() })
}

fn pose_error(estimate: &Pose, truth: &Pose) -> (f64, f64) {
    let e = truth.inverse() * estimate;
    (e.rotation.angle().to_degrees(), e.translation.vector.norm() * 1000.0)
}

fn bench_peer_export(c: &mut Criterion) {
    let Some(dir) = std::env::var_os("INHAND_PEER_EXPORT").map(PathBuf::from) else {
        eprintln!("INHAND_PEER_EXPORT not set: skipping the peer-export ICP benchmark");
        return;
    };
    let n: usize = std::env::var("INHAND_PEER_POINTS").ok().and_then(|v| v.parse().ok()).unwrap_or(50_000);
    let Some(scene) = peer_scene(&dir, n) else {
        eprintln!("no readable export for N={n} in {}: skipping", dir.display());
        return;
    };
    let target = match IcpTarget::new(&scene.target, &IcpTargetConfig::default()) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("cannot index the exported model: {e}");
            return;
        }
    };
    let config = IcpConfig::default();
    for threads in [1usize, 2] {
        let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(threads).build() else { continue };
        let run = || register(&scene.source, &target, &Pose::identity(), &config);
        if let Ok(result) = pool.install(run) {
            let (rot, trans) = pose_error(&result.target_from_source, &scene.truth_target_from_source);
            println!(
                "RESULT ours_plane N={n} threads={threads} src={} tgt={} iters={} status={:?} rot_err_deg={rot:.4} trans_err_mm={trans:.3} rmse_mm={:.3} inliers={:.3} cond={:.2e}",
                scene.source.len(),
                scene.target.len(),
                result.iterations,
                result.status,
                result.rmse * 1000.0,
                result.inlier_ratio,
                result.conditioning
            );
        }
        c.bench_function(&format!("icp_peer_export/{n}/threads_{threads}"), |b| {
            b.iter(|| pool.install(|| black_box(register(&scene.source, &target, &Pose::identity(), &config))))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = bench_peer_export
}
criterion_main!(benches);
