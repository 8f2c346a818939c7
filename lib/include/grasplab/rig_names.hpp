// The names of a robot's parts that GraspLab's sensors and controllers drive: the arm's joints,
// the hand link and its palm (control) frame, the wrist force/torque joint, the spread and the
// fingers' joints and tip frames, as they appear in the robot's URDF. Plain data: a study sets
// them from its descriptor's [scene.rig] for a robot whose URDF names its parts otherwise (for
// example a vendor's or ROS's description of the same WAM and BH8-280).
#pragma once

#include <string>
#include <vector>

namespace grasplab {

// Defaults: assets/robots/wam7_bh280.urdf. Fingers: three (the plugin interface's
// GRASPLAB_FINGERS), finger f's inner joint, outer joint and tip frame at index f.
struct RigNames {
  std::vector<std::string> arm_joints{"wam_j1", "wam_j2", "wam_j3", "wam_j4", "wam_j5", "wam_j6", "wam_j7"};  // base to tip
  std::string hand_link = "bh_base";             // the tip link
  std::string control_frame = "bh_palm_surface";  // a link or folded frame on the tip link
  std::string wrist_ft_joint = "wrist_ft";       // fixed joint whose child is the hand side ("" = none)
  std::string spread_joint = "bh_finger1_spread_joint";          // "" = no spread
  std::string spread_follower_joint = "bh_finger2_spread_joint";  // mimics spread_joint ("" = none)
  std::vector<std::string> inner_joints{"bh_finger1_inner_joint", "bh_finger2_inner_joint", "bh_finger3_inner_joint"};
  std::vector<std::string> outer_joints{"bh_finger1_outer_joint", "bh_finger2_outer_joint", "bh_finger3_outer_joint"};
  std::vector<std::string> tip_frames{"bh_finger1_tip", "bh_finger2_tip", "bh_finger3_tip"};  // links or folded frames
};

}  // namespace grasplab
