// Inverse kinematics: joint rotations from world positions, bone lengths fixed, and feet
// pinned against sliding.
//
// Positions are world positions (the skeleton's units, Y up), one per joint, frame-major for
// whole motions like Motion. A joint with two or more children gets the rotation that best
// maps its children's rest offsets onto the observed directions (least squares over unit
// vectors, which fixes the twist); a joint with one child gets the smallest swing that points
// its bone at the child, starting from a twist reference (its parent's rotation carried over
// by default); a leaf keeps its reference (identity local rotation by default). The root's
// translation is the root's position. Only directions are used, so bones keep the skeleton's
// lengths whatever the input lengths.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "mocap/motion.h"
#include "mocap/skeleton.h"

namespace mocap {

// One frame. `positions`: num_joints world positions. `twist_reference`: num_joints world
// rotations or null. Outputs: `local_rotations` (num_joints, required) and `world_rotations`
// (num_joints, may be null). The root translation to use is positions[root].
void FitPoseToPositions(const Skeleton& skeleton, const Eigen::Vector3d* positions,
                        const Eigen::Quaterniond* twist_reference,
                        Eigen::Quaterniond* local_rotations, Eigen::Quaterniond* world_rotations);

// FitPoseToPositions with the twist taken from another pose of the same skeleton:
// `local_reference` (num_joints local rotations, required), each joint's reference being its
// fitted parent times its local rotation there. A joint with one child gets the smallest swing
// from that reference onto the observed bone, so it keeps the other pose's twist about the bone;
// a leaf keeps the other pose's local rotation; joints with two or more children are fitted as
// above. Fitting a pose's own positions with that pose as reference gives the pose back wherever
// its joints with two or more children are their own best fit, as in every pose this IK makes.
void FitPoseKeepingTwist(const Skeleton& skeleton, const Eigen::Vector3d* positions,
                         const Eigen::Quaterniond* local_reference,
                         Eigen::Quaterniond* local_rotations, Eigen::Quaterniond* world_rotations);

// Whole motion from frame-major positions (num_frames * num_joints). Non-root translations are
// the skeleton's offsets.
Motion FitMotionToPositions(const Skeleton& skeleton, const std::vector<Eigen::Vector3d>& positions,
                            int num_frames, double frame_time);

// Two-bone IK: world positions of a chain a -> b -> c (hip, knee, ankle) and a goal for c.
// Returns the world rotation deltas to apply (pre-multiply) to a's and b's world rotations
// so that c reaches the goal, keeping the bend on the side given by the current knee position.
// The chain is never stretched beyond its current extension (a goal farther away is only
// pointed at), unless `may_straighten`: then up to its full length, the straight chain.
void SolveTwoBone(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                  const Eigen::Vector3d& goal, Eigen::Quaterniond* delta_a,
                  Eigen::Quaterniond* delta_b, bool may_straighten = false);

// mocap21 only. Each leg bent by two-bone IK (SolveTwoBone) so that its ankle reaches the ankle
// position in `positions` (frame-major, num_frames * 21, the positions the motion was fitted
// to), then its foot turned so that the toes point where the toes there do; the hips and the
// leg's bend side stay. FitPoseToPositions keeps the skeleton's bone lengths by following
// directions, so positions whose legs are shorter than the skeleton's (a model's output) put
// the fitted feet below the given ones, into the floor; after this they stand where the
// positions say, where the legs reach (a chain is never stretched). A leg whose ankle and toes
// are within 0.1 mm already is left as it is. Throws mocap::Error on a
// skeleton that is not mocap21 or a size mismatch.
void ReachFeet(const Skeleton& mocap21_skeleton, Motion* motion,
               const std::vector<Eigen::Vector3d>& positions);

struct FootPinOptions {
  // Frames over which a pinned joint blends back to its free path before and after a contact
  // run. Default 4.
  int blend_frames = 4;
  // Largest horizontal distance (skeleton units) a joint is moved towards its pin; a contact
  // run whose joint drifts further is only partly pinned. Default 0.005 (5 mm on mocap21).
  double max_correction = 0.005;
  // The world positions (num_frames x mocap21::kCount, frame after frame) of the motion that
  // this one was made from by a residual transfer, or null. A pinned joint is then held at its
  // run's mean plus the reference joint's own horizontal drift from its mean over the same
  // frames: the pin takes out the sliding the transfer added and keeps the reference's own roll
  // of the foot, so a motion equal to its reference is not moved. Not owned.
  const std::vector<Eigen::Vector3d>* reference = nullptr;
};

struct FootPinReport {
  int contact_frames = 0;
  double slide_before_cm = 0.0;  // FootSlidingCm before and after (features.h)
  double slide_after_cm = 0.0;
};

// mocap21 only. `contacts`: num_frames x 4 (LeftFoot, LeftToes, RightFoot, RightToes, > 0.5 =
// in contact). During each contact run of an ankle, the ankle is held at its mean position
// over the run (height kept per frame, moved at most max_correction; with a reference, the mean
// plus the reference's drift) by two-bone IK on the leg; a toe contact turns the foot so that the
// toe stays at its run's mean. Throws mocap::Error on a skeleton that is not mocap21 or a size
// mismatch (of the contacts or the reference).
void PinFeet(const Skeleton& mocap21_skeleton, Motion* motion, const Eigen::MatrixXf& contacts,
             const FootPinOptions& options = {}, FootPinReport* report = nullptr);

}  // namespace mocap
