// The canonical skeletons every feature layout is defined on (docs/features.md).
//
// mocap21: the 21 joints of spec section 2, in that order, metres, Y up, the body facing +Z
// (so the character's left is +X), rest pose a T-pose with arms along +-X, no End Sites.
// Rest offsets are those of a 1.75 m adult; retargeting keeps these bone lengths.
// mvn23: the 23-segment Xsens MVN topology for euler70, named as MVN writes BVH.
#pragma once

#include <array>
#include <string_view>

#include "mocap/skeleton.h"

namespace mocap {

namespace mocap21 {
enum Joint : int {
  Hips,
  Spine,
  Chest,
  Neck,
  Head,
  LeftShoulder,
  LeftUpperArm,
  LeftLowerArm,
  LeftHand,
  RightShoulder,
  RightUpperArm,
  RightLowerArm,
  RightHand,
  LeftUpperLeg,
  LeftLowerLeg,
  LeftFoot,
  LeftToes,
  RightUpperLeg,
  RightLowerLeg,
  RightFoot,
  RightToes,
  kCount
};
constexpr std::array<std::string_view, kCount> kNames = {
    "Hips",          "Spine",         "Chest",         "Neck",          "Head",
    "LeftShoulder",  "LeftUpperArm",  "LeftLowerArm",  "LeftHand",      "RightShoulder",
    "RightUpperArm", "RightLowerArm", "RightHand",     "LeftUpperLeg",  "LeftLowerLeg",
    "LeftFoot",      "LeftToes",      "RightUpperLeg", "RightLowerLeg", "RightFoot",
    "RightToes"};
constexpr std::array<int, kCount> kParents = {-1, 0,  1, 2,  3,  2,  5, 6,  7,  2, 9,
                                              10, 11, 0, 13, 14, 15, 0, 17, 18, 19};
// Mirror partner of each joint (itself on the centre line).
constexpr std::array<int, kCount> kMirror = {0, 1, 2,  3,  4,  9,  10, 11, 12, 5, 6,
                                             7, 8, 17, 18, 19, 20, 13, 14, 15, 16};
}  // namespace mocap21

// The mocap21 skeleton in its rest pose (offsets in metres).
Skeleton Mocap21Skeleton();

namespace mvn23 {
constexpr int kCount = 23;
constexpr std::array<std::string_view, kCount> kNames = {
    "Hips",         "Chest",       "Chest2",        "Chest3",     "Chest4",     "Neck",
    "Head",         "RightCollar", "RightShoulder", "RightElbow", "RightWrist", "LeftCollar",
    "LeftShoulder", "LeftElbow",   "LeftWrist",     "RightHip",   "RightKnee",  "RightAnkle",
    "RightToe",     "LeftHip",     "LeftKnee",      "LeftAnkle",  "LeftToe"};
constexpr std::array<int, kCount> kParents = {-1, 0,  1,  2, 3,  4,  5,  4, 7,  8,  9, 4,
                                              11, 12, 13, 0, 15, 16, 17, 0, 19, 20, 21};
}  // namespace mvn23

// The mvn23 skeleton in a T-pose (metres, Y up, facing +Z).
Skeleton Mvn23Skeleton();

}  // namespace mocap
