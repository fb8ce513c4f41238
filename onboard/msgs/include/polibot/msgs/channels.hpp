#pragma once
// The LCM channel names of the stack: the one place they are spelled. Every process, tool and test
// names a channel through these constants; the message type of each is in lcmtypes/*.lcm.
#include <cstring>

namespace polibot::msgs {

constexpr const char* kClock = "POLIBOT_CLOCK";                            // clock_t
constexpr const char* kSimTruth = "POLIBOT_SIM_TRUTH";                     // sim_ground_truth_t
constexpr const char* kPose = "POLIBOT_POSE";                              // pose_t
constexpr const char* kPoseFix = "POLIBOT_POSE_FIX";                       // pose_fix_t
constexpr const char* kOdometry = "POLIBOT_ODOMETRY";                      // odometry_state_t
constexpr const char* kTerrainPatch = "POLIBOT_TERRAIN_PATCH";             // terrain_patch_t
constexpr const char* kTerrainPatchDelta = "POLIBOT_TERRAIN_PATCH_DELTA";  // terrain_patch_delta_t
constexpr const char* kSensors = "POLIBOT_SENSORS";                        // sensor_summary_t
constexpr const char* kTerrain = "POLIBOT_TERRAIN";                        // terrain_class_t
constexpr const char* kSuspension = "POLIBOT_SUSPENSION";                  // suspension_state_t
constexpr const char* kPlannerStatus = "POLIBOT_PLANNER_STATUS";           // planner_status_t
constexpr const char* kPathGlobal = "POLIBOT_PATH_GLOBAL";                 // path_t
constexpr const char* kPathLocal = "POLIBOT_PATH_LOCAL";                   // path_t
constexpr const char* kDriveCommand = "POLIBOT_DRIVE_COMMAND";             // drive_command_t
constexpr const char* kHealth = "POLIBOT_HEALTH";                          // health_t

// How many messages of a channel a subscriber's LCM queue keeps while the subscriber is busy (a
// long step, a replan, a host that descheduled it). liblcm's default is 30 and it drops beyond
// that silently; 30 POSE messages are 75 ms at the demo's 8x, so a 0.1 s stall lost the poses
// the planner must check (test_system_faults counted 1 of 20 NaN poses on a loaded host). 1024
// small messages hold ~2.5 s of the fastest subscribed channel at 8x (20 s at 1x) in a few
// hundred kB; the ~100 kB terrain patch keyframes (2 Hz at most) keep 32 (3.2 MB).
inline int subscriber_queue_capacity(const char* channel) {
  return std::strcmp(channel, kTerrainPatch) == 0 ? 32 : 1024;
}

}  // namespace polibot::msgs
