// libFuzzer target for the BVH reader's read-from-memory entry point.
//
// Any input must either read or throw mocap::Error; a document that reads must convert to a
// Skeleton + Motion, write, and read back to the same hierarchy, channels and values (bit for
// bit). Anything else (a crash, a sanitizer report, a failed round trip) is a finding.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "mocap/bvh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  mocap::Warnings warnings;
  mocap::BvhReadOptions options;
  options.warnings = &warnings;
  // Both modes from the same bytes: the length's parity picks.
  options.allow_truncated = (size & 1) != 0;
  mocap::BvhDocument doc;
  try {
    doc = mocap::ReadBvhString(text, "<fuzz>", options);
  } catch (const mocap::Error&) {
    return 0;
  }
  if (doc.num_frames > 100000) return 0;  // keep each run fast
  mocap::Skeleton skeleton;
  mocap::Motion motion;
  mocap::ToSkeletonMotion(doc, &skeleton, &motion);
  const std::string written = mocap::WriteBvhString(doc);
  const mocap::BvhDocument back = mocap::ReadBvhString(written, "<fuzz-written>");
  bool same = back.joints.size() == doc.joints.size() && back.num_frames == doc.num_frames &&
              back.num_channels == doc.num_channels && back.values.size() == doc.values.size() &&
              std::memcmp(&back.frame_time, &doc.frame_time, sizeof(double)) == 0;
  for (std::size_t j = 0; same && j < doc.joints.size(); ++j)
    same = back.joints[j].name == doc.joints[j].name &&
           back.joints[j].parent == doc.joints[j].parent &&
           back.joints[j].channels == doc.joints[j].channels &&
           std::memcmp(back.joints[j].offset.data(), doc.joints[j].offset.data(),
                       3 * sizeof(double)) == 0;
  if (same && !doc.values.empty())
    same =
        std::memcmp(back.values.data(), doc.values.data(), doc.values.size() * sizeof(double)) == 0;
  if (!same) __builtin_trap();
  return 0;
}
