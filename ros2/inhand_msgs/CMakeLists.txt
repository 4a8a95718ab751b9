cmake_minimum_required(VERSION 3.8)
project(inhand_msgs)

find_package(ament_cmake REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/FrameStamp.msg"
  "msg/Grasp.msg"
  "msg/Registration.msg"
  "msg/Estimate.msg"
  "msg/PlannedPush.msg"
  "msg/Plan.msg"
  "msg/ExecutedPush.msg"
  "msg/Step.msg"
  "msg/SessionOutcome.msg"
  DEPENDENCIES geometry_msgs
)

ament_package()
