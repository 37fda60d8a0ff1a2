// Feet on the ground after a motion is put on a skeleton of other proportions: which frames a
// canonical foot is planted on, and a vertical shift of the body carried across the frames
// between contacts. Shared by the glTF character writer (character.cpp) and the BVH rig
// retarget (retarget_rig.cpp). Private to libmocap.
#pragma once

#include <vector>

#include "mocap/features.h"
#include "mocap/fk.h"

namespace mocap::detail {

// Per frame, whether a mocap21 foot is planted: its ankle (`ankle`) lower than
// ContactOptions::foot_height or its toe (`toe`, -1 for none) lower than toes_height, moving
// slower than max_speed (central differences; the floor at y = 0, metres), as the feature
// pipeline marks contacts.
std::vector<char> PlantedFrames(const WorldPose& canonical, double frame_time, int ankle, int toe,
                                const ContactOptions& contacts = {});

// A shift per frame from the frames where it is known (known[f] != 0): carried linearly from one
// known frame's to the next's (held before the first and after the last), then a 5-frame moving
// mean takes the steps out. All zeros when no frame is known.
std::vector<double> CarryAndSmooth(std::vector<double> shift, const std::vector<char>& known);

}  // namespace mocap::detail
