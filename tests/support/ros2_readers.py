"""Decodes every message of an inhand MCAP with two ROS 2 readers that inhand did not write
(`mcap` + `mcap-ros2-support`, and `rosbags`) and checks the values against what the session
used, as the Rust test wrote them: `expected.json` and the depth frames' raw 16-bit values in
`depth.u16` (little-endian, frame after frame).

Usage: python ros2_readers.py SESSION.mcap EXPECTED.json DEPTH.u16
Prints one JSON line per reader ({"reader", "messages", "topics"}); exits 1 on the first
mismatch, saying what differs.
"""

import json
import math
import sys
from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore


def fail(reader, what):
    print(f"{reader}: {what}", file=sys.stderr)
    sys.exit(1)


def close(a, b, tol=1e-12):
    return all(math.isclose(x, y, rel_tol=0, abs_tol=tol) for x, y in zip(a, b)) and len(a) == len(b)


def channel_counts(path):
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    by_id = summary.statistics.channel_message_counts
    return {summary.channels[cid].topic: n for cid, n in by_id.items()}


def mcap_ros2_messages(path):
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _schema, channel, message, ros_msg in reader.iter_decoded_messages():
            yield channel.topic, message.log_time, ros_msg


def rosbags_messages(path):
    with AnyReader([Path(path)], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        for connection, timestamp, raw in reader.messages():
            yield connection.topic, timestamp, reader.deserialize(raw, connection.msgtype)


def stamp_ns(header):
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def pose_of(transform):
    t, q = transform.translation, transform.rotation
    return [t.x, t.y, t.z], [q.x, q.y, q.z, q.w]


def check(name, messages, expected, depth, counts):
    frames, states, steps = expected["frames"], expected["robot_states"], expected["steps"]
    frame_size = 2 * frames[0]["width"] * frames[0]["height"] if frames else 0
    seen = {}
    images = infos = joints = frame_stamps = 0
    step_index = 0
    outcome = None
    tf_poses = {}
    for topic, _log_time, msg in messages:
        seen[topic] = seen.get(topic, 0) + 1
        if topic == "/camera/depth/image_raw":
            f = frames[images]
            if (msg.width, msg.height, msg.encoding, msg.step) != (f["width"], f["height"], "16UC1", 2 * f["width"]):
                fail(name, f"image {images}: {msg.width}x{msg.height} {msg.encoding}")
            if bytes(msg.data) != depth[images * frame_size:(images + 1) * frame_size]:
                fail(name, f"image {images}: 16-bit values differ from the session's")
            if stamp_ns(msg.header) != f["stamp_ns"]:
                fail(name, f"image {images}: stamp {stamp_ns(msg.header)} != {f['stamp_ns']}")
            images += 1
        elif topic == "/camera/depth/camera_info":
            f = frames[infos]
            k = list(msg.k)
            if (msg.width, msg.height) != (f["width"], f["height"]) or not close([k[0], k[4], k[2], k[5]], f["fx_fy_cx_cy"], 0.0):
                fail(name, f"camera info {infos}: K {k} != {f['fx_fy_cx_cy']}")
            infos += 1
        elif topic == "/inhand/frame":
            f = frames[frame_stamps]
            if (msg.step, msg.timestamp) != (f["step"], f["timestamp"]):
                fail(name, f"frame stamp {frame_stamps}: ({msg.step}, {msg.timestamp}) != ({f['step']}, {f['timestamp']})")
            frame_stamps += 1
        elif topic == "/joint_states":
            s = states[joints]
            if list(msg.position)[: len(s["joint_positions"])] != s["joint_positions"] or list(msg.position)[-2:] != s["finger_positions"]:
                fail(name, f"joint state {joints}: positions differ")
            if list(msg.name)[: len(expected["joint_names"])] != expected["joint_names"]:
                fail(name, f"joint state {joints}: names {list(msg.name)}")
            joints += 1
        elif topic in ("/tf", "/tf_static"):
            for t in msg.transforms:
                tf_poses[(t.child_frame_id, stamp_ns(t.header))] = pose_of(t.transform)
        elif topic == "/inhand/step":
            s = steps[step_index]
            estimate = list(msg.estimate)
            if msg.step != s["step"] or msg.time != s["time"] or msg.decision != s["decision"]:
                fail(name, f"step {step_index}: ({msg.step}, {msg.time}, {msg.decision!r}) != {s}")
            if (s["estimate"] is None) != (len(estimate) == 0):
                fail(name, f"step {step_index}: estimate presence differs")
            if estimate and (list(estimate[0].grasp.contact) != s["estimate"]["grasp"]["contact"] or estimate[0].grasp.angle != s["estimate"]["grasp"]["angle"]):
                fail(name, f"step {step_index}: estimated grasp differs")
            plan = list(msg.plan)
            if (s["plan"] is None) != (len(plan) == 0) or (plan and len(plan[0].pushes) != len(s["plan"]["pushes"])):
                fail(name, f"step {step_index}: plan differs")
            if [[p.x, p.y, p.z] for p in msg.avoided] != s["avoided"]:
                fail(name, f"step {step_index}: avoided points differ")
            step_index += 1
        elif topic == "/inhand/outcome":
            outcome = msg
    for (frame, key) in (("camera_depth_optical_frame", "camera"),):
        for i, f in enumerate(frames):
            t, q = tf_poses.get((frame, f["stamp_ns"]), (None, None))
            if t is None or not close(t, f[key]["translation"]) or not close(q, f[key]["rotation_xyzw"]):
                fail(name, f"/tf {frame} at frame {i}: {t} {q} != {f[key]}")
    for i, s in enumerate(states):
        for frame in ("fingertip", "pusher"):
            t, q = tf_poses.get((frame, s["stamp_ns"]), (None, None))
            want = s[f"{frame}_in_world"]
            if t is None or not close(t, want["translation"]) or not close(q, want["rotation_xyzw"]):
                fail(name, f"/tf {frame} at state {i}: {t} {q} != {want}")
    want = expected["outcome"]
    if outcome is None or (outcome.success, outcome.seed, outcome.pushes_executed, outcome.verdict) != (
        want["success"], want["seed"], want["pushes_executed"], want["verdict"]
    ) or outcome.position_error_m != want["position_error_m"]:
        fail(name, f"outcome {outcome} != {want}")
    if (images, infos, frame_stamps, joints, step_index) != (len(frames), len(frames), len(frames), len(states), len(steps)):
        fail(name, f"decoded {images} images, {infos} camera infos, {frame_stamps} frame stamps, {joints} joint states, {step_index} steps")
    if seen != counts:
        fail(name, f"decoded per topic {seen}, the file holds {counts}")
    print(json.dumps({"reader": name, "messages": sum(seen.values()), "topics": len(seen)}))


def main():
    path, expected_path, depth_path = sys.argv[1:4]
    expected = json.loads(Path(expected_path).read_text())
    depth = Path(depth_path).read_bytes()
    counts = channel_counts(path)
    check("mcap_ros2", mcap_ros2_messages(path), expected, depth, counts)
    check("rosbags", rosbags_messages(path), expected, depth, counts)


if __name__ == "__main__":
    main()
