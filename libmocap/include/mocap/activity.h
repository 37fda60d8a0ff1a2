// What a motion does, read from its kinematics alone: a judge of the activity that no learned
// model is part of, so that a transfer's "content kept" does not rest on one classifier.
//
// Measured on the canonical mocap21 skeleton (metres, Y up, a 1.75 m figure; retarget first),
// from world positions:
//   - speed: the median over frames of the Hips' horizontal speed (m/s);
//   - flight: the share of frames with both feet off the ground (the lowest of the four foot
//     joints more than `flight_m` above the floor, the 5th percentile of that lowest joint);
//   - turn: the change of the facing direction (the horizontal line from the right upper leg to
//     the left one, turned a quarter) from the first frame to the last, unwrapped, degrees,
//     positive to the left (counter-clockwise seen from above);
//   - per hand: how high it gets above its shoulder joint (UpperArm) at its highest frame, and
//     its swings: reversals of the hand's sideways offset from its elbow (along the hips' left-
//     right line) by at least `swing_m`, counted over the frames where the hand is up (no lower
//     than `up_m` below its shoulder joint).
// Reading: moving when the speed is over `moving_m_per_s`; a run when it has a flight phase
// (flight at least `run_flight`) or is faster than `run_m_per_s`, else a walk; a turn to the left
// or right when the turn is over `turn_deg`. Still: the hands that are up, and a wave when an up
// hand has at least `wave_swings` swings, else a raise.
//
// Thresholds, measured on Bandai-Namco dataset-2 (240 clips, 24 per activity, retargeted):
// walks 0.64-1.43 m/s and never both feet off the ground, runs 1.89-3.80 m/s and in flight for
// up to 45% of their frames, gestures at most 0.08 m/s; turns 74-106 degrees,
// straight walks and runs at most 22; the gesturing hand is at most 7 cm below its shoulder at
// its highest, the other hand at least 31 cm below; raises make at most 4 swings, waves 4 to 26
// (one wave of 4). Over all 2,902 clips the reading agrees with the label for 98.7% (2,864):
// it reads 20 of 317 runs as walks (tired runs slower than 1.6 m/s without a flight phase), 7
// turns the other way and 10 waves of few swings as raises; no walk reads as a run.
// tests/mocap/activity_test.cpp checks it on every 12th clip.
#pragma once

#include <array>
#include <string>

#include "mocap/motion.h"
#include "mocap/skeleton.h"

namespace mocap {

struct ActivityOptions {
  double moving_m_per_s = 0.3;
  double run_m_per_s = 1.6;
  double run_flight = 0.02;
  double flight_m = 0.05;
  double turn_deg = 45.0;
  double up_m = 0.2;
  double swing_m = 0.03;
  int wave_swings = 5;
};

struct ActivityReading {
  double speed = 0.0;                // m/s
  double flight = 0.0;               // share of frames
  double turn_deg = 0.0;             // + = left
  std::array<double, 2> hand_top{};  // left, right: highest above the shoulder joint (m)
  std::array<int, 2> swings{};       // left, right
  std::array<bool, 2> hand_up{};     // left, right
  std::string gait;                  // "still", "walk" or "run"
  std::string turn;                  // "left", "right" or "straight" ("" when still)
  std::string gesture;               // "raise", "wave" or "none" (still only)
  std::string hands;                 // "left", "right", "both" or "none" (still only)
  // One word for the whole reading: "walk", "walk-turn-left", "run-turn-right", "wave-right",
  // "raise-both", "still", ...
  std::string Label() const;
};

// Throws mocap::Error when the skeleton is not mocap21 (by joint names) or the motion has no
// frames.
ActivityReading ReadActivity(const Skeleton& mocap21_skeleton, const Motion& motion,
                             const ActivityOptions& options = {});

}  // namespace mocap
