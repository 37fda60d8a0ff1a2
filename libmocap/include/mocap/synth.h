// Synthetic, labelled sample motion on mocap21, made procedurally (nothing from elsewhere).
//
// Contents: walk, run, wave (standing, waving the right hand), turn (walking on a curve to the
// left). Styles, told apart by posture, tempo, amplitude and arm swing:
//   proud  - chest lifted and leaning back, head up, long strides, arms swinging freely;
//   sad    - chest slumped, head hanging, slow short steps, arms hanging with little swing;
//   tired  - trunk bent forward from the hips, very slow, feet shuffling, arms dangling,
//            a wide side-to-side sway;
//   angry  - fast, stomping high knees, head thrust forward, fists held bent and pumping.
// Every take draws a small seeded variation of tempo, amplitude, posture and phase, so clips
// differ but stay in their style. Motion is on Mocap21Skeleton() (metres, Y up, facing +Z at
// the start), 30 fps; the root is moved so that the supporting foot stays planted (no foot
// sliding on the stance foot) and the lowest point of the feet is on the floor y = 0.
// The default set is 4 x 4 x 5 clips of 2 s, 160 s in all: five takes so that a stratified
// 60/20/20 split puts a take of every (content, style) in every split, two seconds so that each
// clip holds a whole gait cycle (use `mocap windows --window 30 --stride 5` on it).
// Everything is deterministic for a given seed (own generator, no std::random distributions
// whose output differs between standard libraries).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mocap/motion.h"
#include "mocap/skeleton.h"

namespace mocap {

struct SynthOptions {
  std::uint64_t seed = 1;  // default 1
  int takes = 5;           // takes per (content, style); default 5 (a 60/20/20 split needs 5)
  int frames = 60;    // frames per clip; default 60 (2 s: a full gait cycle of the slowest style)
  double fps = 30.0;  // default 30
  // Subsets to make; empty = all (walk, run, wave, turn / proud, sad, tired, angry).
  std::vector<std::string> contents;
  std::vector<std::string> styles;
  void Validate() const;  // throws mocap::UsageError
};

struct SynthClip {
  std::string content;
  std::string style;
  int take = 1;      // 1-based
  std::string name;  // "synth_{content}_{style}_{take:03}.bvh"
  Motion motion;     // on Mocap21Skeleton()
};

const std::vector<std::string>& SynthContents();
const std::vector<std::string>& SynthStyles();

// One clip; take is 1-based. Throws mocap::UsageError on an unknown content or style.
SynthClip SynthesizeClip(const std::string& content, const std::string& style, int take,
                         const SynthOptions& options = {});
// All clips, contents outer, styles, then takes.
std::vector<SynthClip> Synthesize(const SynthOptions& options = {});

}  // namespace mocap
