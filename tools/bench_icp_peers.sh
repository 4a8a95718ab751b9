#!/usr/bin/env bash
# Side-by-side ICP table: ours (benches/perception.rs) and the peers of
# the peer script bench_peers.py (small_gicp, Open3D, KISS-ICP; not shipped here), on the same clouds
# (`--shape depthview --trans-m 0.01`: a Kinect v2 view of a hammer at 0.6 m, ~4,700 points,
# against a 50,000-point model), 1 and 2 threads, registration time and final error.
#
# Usage:   tools/bench_icp_peers.sh [extra bench_peers.py args...]
# Set-up:  python3 -m venv /var/tmp/venv-peers
#          /var/tmp/venv-peers/bin/pip install numpy scipy small_gicp open3d kiss-icp
#          apt-get install -y libusb-1.0-0          # the open3d wheel links libusb-1.0
# Environment: PEERS_PYTHON (default /var/tmp/venv-peers/bin/python), BENCH_PEERS (path of
#          bench_peers.py, required),
#          CARGO_TARGET_DIR as usual. Peer code is not vendored: it comes from the venv.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
python="${PEERS_PYTHON:-/var/tmp/venv-peers/bin/python}"
bench_peers="${BENCH_PEERS:?set BENCH_PEERS to the path of bench_peers.py}"
export_dir="$(mktemp -d)"
trap 'rm -rf "$export_dir"' EXIT

echo "# peers (bench_peers.py, each pinned to its thread count)"
"$python" "$bench_peers" --shape depthview --trans-m 0.01 --points 50000 --threads 1 2 --runs 5 \
    --peers sg_plane sg_gicp o3d_plane kiss --export-dir "$export_dir" "$@" | tee "$export_dir/peers.txt"

cd "$here"
cargo bench --bench perception --no-run >/dev/null 2>&1
echo
echo "# ours (benches/perception.rs on the exported clouds)"
for threads in 1 2; do
    cpus="$(seq -s, 0 $((threads - 1)))"
    INHAND_PEER_EXPORT="$export_dir" taskset -c "$cpus" \
        cargo bench --bench perception -- "icp_peer_export/50000/threads_${threads}\$" 2>/dev/null \
        | tee "$export_dir/ours_$threads.txt" >/dev/null
done

echo
printf '%-12s %4s %10s %9s %9s\n' peer thr "reg ms" "rot deg" "t mm"
awk '/^(sg_plane|sg_gicp|o3d_plane|kiss) / { printf "%-12s %4s %10s %9s %9s\n", $1, $3, $8, $11, $12 }' "$export_dir/peers.txt"
for threads in 1 2; do
    file="$export_dir/ours_$threads.txt"
    ms="$(grep -A1 "icp_peer_export/50000/threads_${threads}" "$file" | grep -o 'time: *\[[^]]*\]' | awk '{ v=$4; u=$5; if (u=="µs") v/=1000; print v }')"
    err="$(grep "RESULT ours_plane N=50000 threads=${threads}" "$file" | head -1)"
    rot="$(sed -n 's/.*rot_err_deg=\([0-9.]*\).*/\1/p' <<<"$err")"
    trans="$(sed -n 's/.*trans_err_mm=\([0-9.]*\).*/\1/p' <<<"$err")"
    printf '%-12s %4s %10s %9s %9s\n' ours_plane "$threads" "$ms" "$rot" "$trans"
done
