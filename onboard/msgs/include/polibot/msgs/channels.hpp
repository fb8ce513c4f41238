#pragma once
// The LCM channel names of the stack: the one place they are spelled. Every process, tool and test
// names a channel through these constants; the message type of each is in lcmtypes/*.lcm.
namespace polibot::msgs {

constexpr const char* kClock = "POLIBOT_CLOCK";                   // clock_t
constexpr const char* kSimTruth = "POLIBOT_SIM_TRUTH";            // sim_ground_truth_t
constexpr const char* kPose = "POLIBOT_POSE";                     // pose_t
constexpr const char* kPoseFix = "POLIBOT_POSE_FIX";              // pose_fix_t
constexpr const char* kOdometry = "POLIBOT_ODOMETRY";             // odometry_state_t
constexpr const char* kTerrainPatch = "POLIBOT_TERRAIN_PATCH";    // terrain_patch_t
constexpr const char* kTerrainPatchDelta = "POLIBOT_TERRAIN_PATCH_DELTA";  // terrain_patch_delta_t
constexpr const char* kSensors = "POLIBOT_SENSORS";               // sensor_summary_t
constexpr const char* kTerrain = "POLIBOT_TERRAIN";               // terrain_class_t
constexpr const char* kSuspension = "POLIBOT_SUSPENSION";         // suspension_state_t
constexpr const char* kPlannerStatus = "POLIBOT_PLANNER_STATUS";  // planner_status_t
constexpr const char* kPathGlobal = "POLIBOT_PATH_GLOBAL";        // path_t
constexpr const char* kPathLocal = "POLIBOT_PATH_LOCAL";          // path_t
constexpr const char* kDriveCommand = "POLIBOT_DRIVE_COMMAND";    // drive_command_t
constexpr const char* kHealth = "POLIBOT_HEALTH";                 // health_t

}  // namespace polibot::msgs
