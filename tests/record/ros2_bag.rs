//! A real `ros2 bag record` MCAP (`data/ros2/`, rosbag2's writer): `inhand info` lists it, and
//! `inhand replay` refuses it in one line saying what is missing.

use crate::support::{data_file, inhand};

const BAG: &str = "ros2/rosbag2_2025_09_10-13_03_56_0.mcap";

#[test]
fn info_lists_the_topics_schemas_and_counts_of_a_real_ros2_bag() {
    let bag = data_file(BAG);
    let (code, stdout, stderr) = inhand(&["info", bag.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let info: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(info["profile"], "ros2");
    assert_eq!(info["message_count"], 194);
    let topics = info["topics"].as_array().unwrap();
    assert_eq!(topics.len(), 28);
    let topic = |name: &str| topics.iter().find(|t| t["topic"] == name).unwrap_or_else(|| panic!("no {name} in {info}"));
    assert_eq!(topic("/image")["schema_name"], "sensor_msgs/msg/Image");
    assert_eq!(topic("/rosout")["message_count"], 117);
    assert_eq!(topic("/joint_state")["message_count"], 15);
    assert!(topics.iter().all(|t| t["schema_encoding"] == "ros2msg" && t["message_encoding"] == "cdr"));
    assert!(info["metadata"]["rosbag2"].as_array().unwrap().iter().any(|k| k == "ROS_DISTRO"));
}

#[test]
fn replay_refuses_a_bag_that_is_not_a_session_in_one_line() {
    let bag = data_file(BAG);
    let (code, stdout, stderr) = inhand(&["replay", bag.to_str().unwrap()]);
    assert_eq!(code, 1, "{stdout}");
    assert!(stdout.is_empty());
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("not an inhand session") && stderr.contains("`session` metadata") && stderr.contains("/inhand/step"), "{stderr}");
}
