// The frame syntax of cli_kit.h.
#include "cli_kit.h"

#include <sstream>

#include "mocap/error.h"

namespace mocap_cli {
namespace {

// A frame number, or `fallback` for an empty side of a range.
int Number(const std::string& s, int fallback, const std::string& option) {
  if (s.empty()) return fallback;
  std::size_t used = 0;
  long v = 0;
  try {
    v = std::stol(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != s.size() || v < -(1L << 30) || v > (1L << 30))
    throw mocap::UsageError(option + ": '" + s + "' is not a frame number (1-based)");
  return static_cast<int>(v);
}

// One item, "A", "A:B", "A:" or ":B", as a 1-based inclusive [a, b].
void Item(const std::string& item, int num_frames, const std::string& option, int* a, int* b) {
  const auto colon = item.find(':');
  if (colon == std::string::npos) {
    *a = *b = Number(item, 0, option);
    if (item.empty()) throw mocap::UsageError(option + ": an empty item");
  } else {
    *a = Number(item.substr(0, colon), 1, option);
    *b = Number(item.substr(colon + 1), num_frames, option);
  }
  if (*a > *b) throw mocap::UsageError(option + ": '" + item + "' selects no frames");
  if (*a < 1 || *b > num_frames)
    throw mocap::UsageError(option + ": '" + item + "' is outside 1.." +
                            std::to_string(num_frames) + " (frames count from 1)");
}

}  // namespace

std::vector<int> ParseFrames(const std::string& spec, int num_frames, const std::string& option) {
  std::vector<int> out;
  if (spec.empty()) {
    for (int f = 0; f < num_frames; ++f) out.push_back(f);
    return out;
  }
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    int a = 0, b = 0;
    Item(item, num_frames, option, &a, &b);
    for (int f = a; f <= b; ++f) out.push_back(f - 1);
  }
  if (!spec.empty() && spec.back() == ',') throw mocap::UsageError(option + ": an empty item");
  return out;
}

FrameRange ParseFrameRange(const std::string& spec, int num_frames, const std::string& option) {
  if (spec.empty()) return {0, num_frames};
  if (spec.find(',') != std::string::npos)
    throw mocap::UsageError(option + " takes one range here (A:B, A: or :B), not a list");
  int a = 0, b = 0;
  Item(spec, num_frames, option, &a, &b);
  return {a - 1, b - a + 1};
}

}  // namespace mocap_cli
