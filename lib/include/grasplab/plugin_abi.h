/* GraspLab primitive plugin ABI, version 2: the C boundary between the host and a plugin shared
 * library. A plugin exports `grasplab_plugin_entry`, which returns a grasplab_plugin_api whose
 * abi_version and struct_size the host checks before using anything else. Plugins written in C++
 * use primitive.hpp instead of this header directly.
 *
 * Frames: "world" is the robot's world frame (z up) as the robot knows it (from its own joint
 * encoders and perception, so it carries their errors); "palm" is the palm frame (origin on the
 * palm surface, z along the palm normal, away from the palm toward the fingertips); "sensor" is
 * the wrist force/torque sensor frame (z along the palm normal too). Units SI. */
#ifndef GRASPLAB_PLUGIN_ABI_H
#define GRASPLAB_PLUGIN_ABI_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define GRASPLAB_PLUGIN_ABI_VERSION 8u   /* 2: host services (the grasp planner) in the frame; 3: lift-capacity ranking; 4: finger motor positions; 5: status reasons of up to 255 characters; 6: the planner's pose-error robustness; 7: the sensor frame's origin in the palm frame; 8: the arm's hold gains as a command */
#define GRASPLAB_FINGERS 3
#define GRASPLAB_MAX_ARM_JOINTS 8
#define GRASPLAB_MAX_METRICS 16
#define GRASPLAB_TEXT 64          /* metric names (NUL terminated) */
#define GRASPLAB_REASON_TEXT 256  /* a status reason: failure class, then what happened (NUL terminated) */

/* Sensor channels a plugin may need (bit mask). */
enum grasplab_sensor_channel {
  GRASPLAB_SENSE_WRIST_FT = 1u << 0,
  GRASPLAB_SENSE_STRAIN = 1u << 1,
  GRASPLAB_SENSE_JOINTS = 1u << 2,         /* arm and finger encoders, finger flags */
  GRASPLAB_SENSE_HAND_POSE = 1u << 3,      /* palm pose and fingertips from forward kinematics */
  GRASPLAB_SENSE_PERCEPTION = 1u << 4,     /* perceived object and support surface */
  GRASPLAB_SENSE_GROUND_TRUTH = 1u << 5,   /* only when an experiment grants it */
  GRASPLAB_SENSE_GRASP_PLANNER = 1u << 6   /* the host's geometric grasp planner on the perceived scene */
};

/* A request to the host's geometric grasp planner (see grasp_planner.hpp for the meaning of each
 * field; angles in rad, lengths in m). It plans on the perceived object's model and the perceived
 * table, never on the true scene. */
typedef struct grasplab_grasp_request {
  uint32_t struct_size;
  uint32_t samples;                 /* candidate hand poses */
  double table_margin_m;            /* clearance every hand link keeps from the table */
  double friction;                  /* Coulomb mu assumed by the epsilon quality */
  double min_quality;               /* epsilon at or below this is rejected */
  double max_tilt_rad;              /* approach within this of straight down the table normal */
  double max_roll_rad;              /* palm x within +-this of the object's x */
  double max_spread_rad;            /* spread sampled in [0, this] */
  double axial_range_m;             /* grasp centre within +-this along the object's x from its grasp site */
  double standoff_max_m;            /* back-off after approaching until contact, sampled in [0, this] */
  double open_inner_min_rad;        /* open hand's inner-joint angle, sampled in [min, max] */
  double open_inner_max_rad;
  double approach_distance_m;       /* straight approach from the pre-grasp checked free */
  double approach_clearance_m;      /* the open hand stays this far from the object on its approach */
  int32_t rank_by_lift;             /* 1: rank by lift capacity (then epsilon); 0: by epsilon */
  uint32_t robust_candidates;       /* best candidates re-scored on perturbed object poses (0: off) */
  double robust_offset_m;           /* the perturbation: shifts along and across the object's axis on the table */
  double robust_yaw_rad;            /*   and turns about its normal */
} grasplab_grasp_request;

typedef struct grasplab_grasp_plan {
  uint32_t struct_size;
  int32_t found;                    /* 1: a grasp; 0: none (reason says why) */
  char reason[GRASPLAB_REASON_TEXT];
  double palm_position_m[3];        /* planned palm frame in world (the frame of palm_position_m) */
  double palm_orientation_xyzw[4];  /* its z axis is the approach direction */
  double spread_rad;
  double open_inner_rad;            /* the open hand's inner-joint angle on the approach */
  double finger_inner_rad[GRASPLAB_FINGERS];  /* at first contact (kinematic closing) */
  double finger_outer_rad[GRASPLAB_FINGERS];
  double quality;                   /* Ferrari-Canny epsilon */
  double lift_capacity;             /* upward force per newton of summed normal force */
  double table_clearance_m;         /* smallest hand-table clearance of the plan */
  double robust_score;              /* mean lift capacity (or epsilon) over the perturbed poses (0: off) */
  uint32_t candidates, near_table, hits_object, low_quality;  /* how the candidates fared */
} grasplab_grasp_plan;

/* What the host offers a plugin besides measurements. Valid only during the call that received
 * it; a member is NULL when the host does not offer it (or the plugin did not declare its
 * channel). */
typedef struct grasplab_host_services {
  uint32_t struct_size;
  void* context;
  /* Returns 0 when the planner ran (plan->found says whether it found a grasp); otherwise an
   * error, with the text in plan->reason. */
  int (*plan_grasp)(void* context, const grasplab_grasp_request* request, grasplab_grasp_plan* plan);
} grasplab_host_services;

/* Command channels a plugin may use (bit mask; also the flags of grasplab_command). */
enum grasplab_command_channel {
  GRASPLAB_COMMAND_HAND_TWIST = 1u << 0,
  GRASPLAB_COMMAND_FINGER_TARGETS = 1u << 1,
  GRASPLAB_COMMAND_SPREAD = 1u << 2,
  GRASPLAB_COMMAND_FINGER_TORQUE = 1u << 3,
  GRASPLAB_COMMAND_ARM_HOLD = 1u << 4           /* how stiffly the arm holds the hand on its path */
};

typedef struct grasplab_sensor_frame {
  uint32_t struct_size;
  double time_s;                                /* since the primitive started */
  double wrist_force_n[3];                      /* sensor frame: the arm's force on the hand */
  double wrist_torque_nm[3];                    /* sensor frame, about the sensor origin */
  int32_t strain_counts[GRASPLAB_FINGERS];      /* raw 0..4095 */
  double finger_inner_rad[GRASPLAB_FINGERS];    /* finger joint angles (see finger_motor_rad) */
  double finger_outer_rad[GRASPLAB_FINGERS];
  double spread_rad;
  uint8_t finger_reached[GRASPLAB_FINGERS];     /* finger controller flags */
  uint8_t finger_stuck[GRASPLAB_FINGERS];
  uint8_t finger_broken_away[GRASPLAB_FINGERS];
  uint32_t arm_joint_count;
  double arm_q_rad[GRASPLAB_MAX_ARM_JOINTS];    /* arm encoders (with calibration bias) */
  double arm_qdot_radps[GRASPLAB_MAX_ARM_JOINTS];
  double palm_position_m[3];                    /* palm frame in world, from the encoders */
  double palm_orientation_xyzw[4];
  double fingertip_palm_m[GRASPLAB_FINGERS][3]; /* fingertip centres in the palm frame */
  double sensor_in_palm_xyzw[4];                /* orientation of the sensor frame in the palm frame */
  double object_position_m[3];                  /* perceived object frame in world */
  double object_orientation_xyzw[4];
  double surface_point_m[3];                    /* perceived support surface in world */
  double surface_normal[3];                     /* unit, outward */
  uint8_t has_ground_truth;                     /* the rest is valid only when granted */
  double true_object_position_m[3];
  double true_object_orientation_xyzw[4];
  double true_finger_force_n[GRASPLAB_FINGERS];
  const grasplab_host_services* services;       /* NULL when the host offers none */
  /* The finger motors' encoders, rad in inner-joint units: what a finger target is compared with.
   * Equal to finger_inner_rad while the outer link is coupled; after the TorqueSwitch breaks away
   * the inner link holds and the motor's further travel goes to the outer link (3 rad of motor
   * per rad of outer link), so the motor reads more than the inner joint. */
  double finger_motor_rad[GRASPLAB_FINGERS];
  /* The sensor frame's origin in the palm frame (m): the point wrist_torque_nm is about. */
  double sensor_in_palm_m[3];
} grasplab_sensor_frame;

typedef struct grasplab_command {
  uint32_t struct_size;
  uint32_t flags;                               /* grasplab_command_channel bits in use */
  int32_t twist_frame;                          /* 0: palm, 1: world */
  double twist_linear_mps[3];                   /* palm frame origin's velocity */
  double twist_angular_radps[3];
  double finger_target_rad[GRASPLAB_FINGERS];   /* motor targets, inner-joint units (finger_motor_rad) */
  double spread_target_rad;
  double finger_torque_limit_nm[GRASPLAB_FINGERS];
  /* The arm's pull back toward the path the hand twists integrate to (1/s): position, orientation.
   * Lower is more compliant: contact forces push the hand off its path more. Negative: the arm's
   * configured gain. Every primitive starts with the configured gains. */
  double arm_hold_gain_per_s[2];
} grasplab_command;

typedef enum grasplab_status_code {
  GRASPLAB_RUNNING = 0,
  GRASPLAB_SUCCEEDED = 1,
  GRASPLAB_FAILED = 2,
  GRASPLAB_PLUGIN_ERROR = 3                     /* an exception or internal error in the plugin */
} grasplab_status_code;

typedef struct grasplab_metric {
  char name[GRASPLAB_TEXT];
  double value;
} grasplab_metric;

typedef struct grasplab_status {
  uint32_t struct_size;
  int32_t code;                                 /* grasplab_status_code */
  char reason[GRASPLAB_REASON_TEXT];            /* failure class or error text */
  uint32_t metric_count;                        /* figures the primitive reports (touch times, ...) */
  grasplab_metric metrics[GRASPLAB_MAX_METRICS];
} grasplab_status;

typedef enum grasplab_parameter_type {
  GRASPLAB_PARAM_REAL = 0,
  GRASPLAB_PARAM_INTEGER = 1,
  GRASPLAB_PARAM_BOOLEAN = 2,
  GRASPLAB_PARAM_CHOICE = 3                     /* value is the index into `choices` */
} grasplab_parameter_type;

typedef struct grasplab_parameter_spec {
  const char* name;
  int32_t type;
  double default_value;
  double min_value, max_value;                  /* allowed range (inclusive) */
  const char* unit;                             /* "m/s", "N", "rad", "" */
  const char* choices;                          /* comma separated, for CHOICE */
  const char* description;                      /* one line */
} grasplab_parameter_spec;

typedef struct grasplab_plugin_api {
  uint32_t abi_version;                         /* GRASPLAB_PLUGIN_ABI_VERSION */
  uint32_t struct_size;                         /* sizeof(grasplab_plugin_api) */
  uint32_t frame_size;                          /* sizeof(grasplab_sensor_frame) */
  uint32_t command_size;                        /* sizeof(grasplab_command) */
  const char* name;
  const char* version;
  const char* description;
  uint32_t parameter_count;
  const grasplab_parameter_spec* parameters;
  uint32_t sensor_channels;
  uint32_t command_channels;
  /* All functions return 0 on success; on failure they fill `error` (NUL terminated). */
  void* (*create)(char* error, uint32_t error_size);
  void (*destroy)(void* instance);
  int (*configure)(void* instance, const double* values, uint32_t count, char* error, uint32_t error_size);
  int (*start)(void* instance, const grasplab_sensor_frame* frame, char* error, uint32_t error_size);
  void (*update)(void* instance, const grasplab_sensor_frame* frame, double dt_s, grasplab_command* command,
                 grasplab_status* status);
} grasplab_plugin_api;

typedef const grasplab_plugin_api* (*grasplab_plugin_entry_fn)(void);
#define GRASPLAB_PLUGIN_ENTRY_SYMBOL "grasplab_plugin_entry"

#ifdef __cplusplus
}
#endif

#endif /* GRASPLAB_PLUGIN_ABI_H */
