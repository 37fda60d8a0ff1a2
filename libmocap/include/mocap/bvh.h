// BVH (Biovision Hierarchy) reading and writing.
//
// Two levels, kept apart so that writing back is faithful:
//  - BvhDocument is the file form: each joint's name, OFFSET, channel list in the order the
//    file gives it (0 to 6 channels, translation on any joint, rotation orders mixed within a
//    file), End Sites, the frame time, and every channel value as written (degrees and file
//    units), frame-major: values[f * num_channels + c].
//  - ToSkeletonMotion() turns it into a Skeleton + Motion (radians, quaternions). Semantics
//    (docs/conventions.md, checked against Blender's importer): a joint's translation
//    channels replace the matching components of its OFFSET; rotation channels compose in the
//    order listed (Zrotation Xrotation Yrotation gives R = Rz * Rx * Ry).
//
// Reading accepts tabs and spaces, CRLF / CR / LF and mixed line ends, a UTF-8 BOM, blank lines,
// `End Site` in any case, numbers such as `.0083333` or `8.3333E-03`, joint names with colons,
// dots, spaces and non-ASCII letters, and several ROOTs. Bad input throws mocap::ParseError with
// source, line and column (1-based; columns count UTF-8 characters). Sizes declared in the
// header never cause an allocation larger than the input can hold; nesting depth is bounded
// (1024). End Sites become leaf joints named "<parent>_end" ("<parent>_end2", ... when that
// name is taken by a joint of the file or another End Site). Full conventions:
// docs/conventions.md.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "mocap/error.h"
#include "mocap/motion.h"
#include "mocap/rotation.h"
#include "mocap/skeleton.h"

namespace mocap {

enum class Channel : std::uint8_t {
  Xposition,
  Yposition,
  Zposition,
  Xrotation,
  Yrotation,
  Zrotation
};
std::string_view ChannelName(Channel c);
inline bool IsRotation(Channel c) { return c >= Channel::Xrotation; }

struct BvhJoint {
  std::string name;  // as written (End Sites: "<parent>_end")
  int parent = -1;   // index into BvhDocument::joints, -1 for a ROOT
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<Channel> channels;  // in file order
  bool is_end_site = false;
  int first_channel = 0;  // index of this joint's first channel in a frame row
};

struct BvhDocument {
  std::vector<BvhJoint> joints;  // topological: parent < child, in file order
  double frame_time = 0.0;       // seconds, as written
  int num_frames = 0;            // rows actually read
  int num_channels = 0;          // values per row
  std::vector<double> values;    // num_frames * num_channels, degrees and file units

  double value(int frame, int channel) const {
    return values[static_cast<std::size_t>(frame) * num_channels + channel];
  }
  int Find(std::string_view name) const;
};

struct BvhReadOptions {
  // Accept a file with fewer motion rows than `Frames:` declares (keep the rows that are
  // complete) and record a warning, instead of failing. Default: fail.
  bool allow_truncated = false;
  // Where to collect warnings (extra rows, truncation accepted, zero frame time); may be null.
  Warnings* warnings = nullptr;
};

// Name used in messages ("-" for standard input, "<string>" for memory).
BvhDocument ReadBvhFile(const std::string& path, const BvhReadOptions& options = {});
BvhDocument ReadBvhString(std::string_view text, std::string_view source_name = "<string>",
                          const BvhReadOptions& options = {});
BvhDocument ReadBvhStream(std::istream& in, std::string_view source_name = "-",
                          const BvhReadOptions& options = {});

struct BvhWriteOptions {
  // Significant digits for channel values and offsets; 0 = shortest text that reads back to
  // the identical double (round-trip exact). Default: 0.
  int precision = 0;
  // Indentation for the hierarchy.
  std::string indent = "\t";
};

std::string WriteBvhString(const BvhDocument& doc, const BvhWriteOptions& options = {});
// Atomic: writes PATH.tmp-XXXX then renames over PATH. "-" writes to standard output.
void WriteBvhFile(const BvhDocument& doc, const std::string& path,
                  const BvhWriteOptions& options = {});

// Document edits used by `mocap convert` (file form in, file form out).
// Multiplies every OFFSET and every translation channel value by `factor` (> 0, finite).
void ScaleBvh(BvhDocument* doc, double factor);
// Frames [begin, end) (0-based) of a document; throws mocap::UsageError if out of range.
BvhDocument BvhFrameRange(const BvhDocument& doc, int begin, int end);

// File form to model. Rotations to quaternions, angles from degrees.
void ToSkeletonMotion(const BvhDocument& doc, Skeleton* skeleton, Motion* motion);

// How to lay out channels when writing a Motion as BVH.
struct BvhChannelLayout {
  EulerOrder rotation_order;     // default ZXY (the order most exporters use)
  bool root_translation = true;  // Xposition Yposition Zposition on roots
  bool all_translation = false;  // translation channels on every joint (Bandai-Namco style)
};

// Model to file form: Euler angles recomputed per joint and frame, continuous between frames
// (no 360-degree jumps, the closest of the equivalent solutions to the previous frame).
BvhDocument FromSkeletonMotion(const Skeleton& skeleton, const Motion& motion,
                               const BvhChannelLayout& layout = {});

}  // namespace mocap
