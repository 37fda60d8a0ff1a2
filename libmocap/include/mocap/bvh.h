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
//
// What no later stage could use is refused while reading, with a ParseError at its line and
// column:
//  - an OFFSET or channel value beyond kBvhMaxValue (1e6) in magnitude, or not finite;
//  - a Frame Time that is not from kBvhMinFrameTime (0.0001 s, i.e. at most 10,000 fps) to
//    kBvhMaxValue seconds: 0, -0, subnormals, negative, inf and nan included;
//  - a joint name that is not UTF-8 text (bytes that are not well-formed UTF-8, or control
//    characters other than tab); the message shows such bytes escaped as \xNN;
//  - a file that is something else (glTF, PNG, NumPy, ZIP, FBX, compressed or binary data):
//    "not a BVH file (it looks like glTF binary)" at 1:1.
// Messages never carry raw control bytes: excerpts of the input escape them as \xNN.
// `Frames: 0` (a hierarchy without motion) is read, with a warning, unless the caller needs
// frames (BvhReadOptions::require_frames): then it is a ParseError at the frame count. Every
// `mocap` command that uses or writes motion asks for frames; `mocap info` does not.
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

// Largest magnitude of an OFFSET value, a channel value (file units or degrees) and a frame
// time (seconds) the reader accepts: a kilometre in millimetres, 2,778 turns in degrees.
inline constexpr double kBvhMaxValue = 1e6;
// Smallest frame time the reader accepts, in seconds: 10,000 frames per second.
inline constexpr double kBvhMinFrameTime = 1e-4;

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
  // Where the reader met the joint (1-based; the name after ROOT/JOINT, or the End keyword);
  // 0 for joints made in code. Lets a later stage that finds fault with a joint locate it.
  std::size_t line = 0, column = 0;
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
  // Refuse a document with no frames (`Frames: 0`, or no complete row where truncation is
  // allowed) with a ParseError at the frame count, instead of a warning. Default: accept.
  bool require_frames = false;
  // Where to collect warnings (extra rows, truncation accepted, no frames); may be null.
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
// The input precision of a document's channel values: the fewest decimal places (0 to 9)
// with which every value's shortest exact text is written (4 for "86.4584 -0.5 12"), or -1
// when some value needs more than 9 or there are none.
int BvhValueDecimals(const BvhDocument& doc);
// Rounds every channel value to `decimals` places (0 to 9; others leave the document as it is),
// so that values recomputed from the model (Euler angles from quaternions: 86.45840000000001)
// are written with the precision the source had (86.4584).
void RoundBvhValues(BvhDocument* doc, int decimals);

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

// Model to file form on the layout of an existing document: `like`'s hierarchy, names, offsets,
// End Sites and every joint's own channel list (order, rotation order, translation channels on
// any joint), with `motion`'s frames and frame time. Rotations are decomposed in each joint's own
// channel order, continuous between frames; a translation channel takes its component of the
// joint's translation. A joint with fewer than three rotation channels keeps only those angles
// of the decomposition (its file cannot hold the rest). Round trip: the document `like` read by
// ToSkeletonMotion and written back gives its values again (to rounding in the last digit).
// Throws mocap::UsageError when the joint counts differ.
BvhDocument MotionOnDocument(const BvhDocument& like, const Motion& motion);

// The document's motion played `factor` times as long at its own frame time (mocap::Retime,
// rotations by slerp), written back on its own layout (MotionOnDocument). Factor 1 returns it
// as it is. Throws UsageError as Retime does.
BvhDocument RetimeDocument(const BvhDocument& doc, double factor);

}  // namespace mocap
