<?xml version="1.0"?>
<package format="2">
  <name>acme_gripper</name>
  <version>1.0.0</version>
  <description>Test package in the style of a ROS robot description.</description>
  <maintainer email="lab@example.org">GraspLab tests</maintainer>
  <license>BSD</license>
</package>
