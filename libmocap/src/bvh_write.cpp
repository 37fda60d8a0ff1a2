// BVH writing: std::to_chars (shortest round-trip by default), one buffer, atomic file writes;
// and the model-to-file conversion with continuous Euler angles.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <string>
#include <system_error>
#include <vector>

#include "mocap/bvh.h"
#include "mocap/io.h"
#include "mocap/ops.h"

namespace mocap {

namespace {

void AppendNumber(std::string* out, double v, int precision) {
  char buf[64];
  std::to_chars_result r;
  if (precision <= 0)
    r = std::to_chars(buf, buf + sizeof buf, v);
  else
    r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, precision);
  out->append(buf, r.ptr);
}

void Indent(std::string* out, const std::string& indent, std::size_t depth) {
  for (std::size_t i = 0; i < depth; ++i) out->append(indent);
}

}  // namespace

std::string WriteBvhString(const BvhDocument& doc, const BvhWriteOptions& options) {
  const int J = static_cast<int>(doc.joints.size());
  const int C = doc.num_channels;
  if (options.precision < 0 || options.precision > 17)
    throw UsageError("BVH precision must be 0 (shortest exact) to 17, got " +
                     std::to_string(options.precision));
  if (doc.values.size() != static_cast<std::size_t>(doc.num_frames) * static_cast<std::size_t>(C))
    throw UsageError("BVH document holds " + std::to_string(doc.values.size()) +
                     " values, expected " + std::to_string(doc.num_frames) + " x " +
                     std::to_string(C));
  std::vector<std::vector<int>> children(J);
  std::vector<int> roots;
  for (int j = 0; j < J; ++j) {
    const BvhJoint& bj = doc.joints[j];
    if (bj.parent < -1 || bj.parent >= j)
      throw UsageError("BVH document joint '" + bj.name + "' is not after its parent");
    if (bj.first_channel < 0 || bj.first_channel + static_cast<int>(bj.channels.size()) > C)
      throw UsageError("BVH document joint '" + bj.name + "' has channels outside a row");
    if (bj.is_end_site && !bj.channels.empty())
      throw UsageError("BVH End Site '" + bj.name + "' cannot have channels");
    if (bj.parent < 0 && bj.is_end_site)
      throw UsageError("BVH End Site '" + bj.name + "' has no parent");
    if (bj.name.empty() || bj.name.find_first_of("\r\n") != std::string::npos)
      throw UsageError("BVH joint names must be non-empty single lines");
    (bj.parent < 0 ? roots : children[bj.parent]).push_back(j);
  }
  if (roots.empty()) throw UsageError("BVH document has no joints");

  std::string out;
  out.reserve(static_cast<std::size_t>(J) * 96 + doc.values.size() * 12 + 64);
  out.append("HIERARCHY\n");
  // Depth-first, iteratively (no recursion on depth). The written order of channels in a row
  // follows the written order of joints.
  std::vector<int> order;  // joints in written order, for the rows
  order.reserve(J);
  struct Item {
    int joint;
    std::size_t next_child;
  };
  std::vector<Item> stack;
  auto header = [&](int j, std::size_t depth) {
    const BvhJoint& bj = doc.joints[j];
    Indent(&out, options.indent, depth);
    if (bj.is_end_site) {
      out.append("End Site\n");
    } else {
      out.append(bj.parent < 0 ? "ROOT " : "JOINT ");
      out.append(bj.name);
      out.push_back('\n');
    }
    Indent(&out, options.indent, depth);
    out.append("{\n");
    Indent(&out, options.indent, depth + 1);
    out.append("OFFSET");
    for (int k = 0; k < 3; ++k) {
      out.push_back(' ');
      AppendNumber(&out, bj.offset[k], options.precision);
    }
    out.push_back('\n');
    if (!bj.is_end_site) {
      Indent(&out, options.indent, depth + 1);
      out.append("CHANNELS ");
      out.append(std::to_string(bj.channels.size()));
      for (Channel c : bj.channels) {
        out.push_back(' ');
        out.append(ChannelName(c));
      }
      out.push_back('\n');
    }
    order.push_back(j);
    stack.push_back({j, 0});
  };
  for (int root : roots) {
    header(root, 0);
    while (!stack.empty()) {
      Item& it = stack.back();
      if (it.next_child < children[it.joint].size()) {
        const int child = children[it.joint][it.next_child++];
        header(child, stack.size());
      } else {
        Indent(&out, options.indent, stack.size() - 1);
        out.append("}\n");
        stack.pop_back();
      }
    }
  }
  out.append("MOTION\nFrames: ");
  out.append(std::to_string(doc.num_frames));
  out.append("\nFrame Time: ");
  AppendNumber(&out, doc.frame_time, 0);
  out.push_back('\n');
  for (int f = 0; f < doc.num_frames; ++f) {
    const double* row = doc.values.data() + static_cast<std::size_t>(f) * C;
    bool first = true;
    for (int j : order) {
      const BvhJoint& bj = doc.joints[j];
      for (std::size_t k = 0; k < bj.channels.size(); ++k) {
        if (!first) out.push_back(' ');
        first = false;
        AppendNumber(&out, row[bj.first_channel + static_cast<int>(k)], options.precision);
      }
    }
    out.push_back('\n');
  }
  return out;
}

void WriteBvhFile(const BvhDocument& doc, const std::string& path, const BvhWriteOptions& options) {
  WriteFileAtomic(path, WriteBvhString(doc, options));
}

void ScaleBvh(BvhDocument* doc, double factor) {
  if (!(factor > 0) || !std::isfinite(factor))
    throw UsageError("scale factor must be a finite number > 0");
  const int C = doc->num_channels;
  std::vector<int> positions;
  for (BvhJoint& j : doc->joints) {
    j.offset *= factor;
    for (std::size_t k = 0; k < j.channels.size(); ++k)
      if (!IsRotation(j.channels[k])) positions.push_back(j.first_channel + static_cast<int>(k));
  }
  for (int f = 0; f < doc->num_frames; ++f) {
    double* row = doc->values.data() + static_cast<std::size_t>(f) * C;
    for (int c : positions) row[c] *= factor;
  }
}

BvhDocument BvhFrameRange(const BvhDocument& doc, int begin, int end) {
  if (begin < 0 || end > doc.num_frames || begin > end)
    throw UsageError("frame range " + std::to_string(begin + 1) + ":" + std::to_string(end) +
                     " is outside the document's 1:" + std::to_string(doc.num_frames));
  BvhDocument out;
  out.joints = doc.joints;
  out.frame_time = doc.frame_time;
  out.num_channels = doc.num_channels;
  out.num_frames = end - begin;
  const std::size_t C = static_cast<std::size_t>(doc.num_channels);
  out.values.assign(doc.values.begin() + static_cast<std::ptrdiff_t>(begin * C),
                    doc.values.begin() + static_cast<std::ptrdiff_t>(end * C));
  return out;
}

namespace {

// Decimal places of the shortest exact text of v ("86.4584" 4, "1e-05" 5, "1.5e+20" 0).
int Decimals(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  const char* p = buf;
  const char* end = r.ptr;
  int frac = 0, exponent = 0;
  while (p < end && *p != '.' && *p != 'e') ++p;
  if (p < end && *p == '.') {
    ++p;
    while (p < end && *p != 'e') {
      ++frac;
      ++p;
    }
  }
  if (p < end && *p == 'e') std::from_chars(p + 1 + (p[1] == '+'), end, exponent);
  return std::max(0, frac - exponent);
}

}  // namespace

int BvhValueDecimals(const BvhDocument& doc) {
  if (doc.values.empty()) return -1;
  int most = 0;
  for (const double v : doc.values) {
    if (!std::isfinite(v)) return -1;
    most = std::max(most, Decimals(v));
    if (most > 9) return -1;
  }
  return most;
}

void RoundBvhValues(BvhDocument* doc, int decimals) {
  if (decimals < 0 || decimals > 9) return;
  const double scale = std::pow(10.0, decimals);
  for (double& v : doc->values) {
    // round(v * 10^d) is an exact integer below 2^53 for |v| <= kBvhMaxValue, and its
    // quotient by 10^d the double nearest the decimal (IEEE division is correctly rounded).
    if (!(std::abs(v) <= kBvhMaxValue)) continue;
    const double r = std::round(v * scale) / scale;
    v = r == 0 ? 0.0 : r;  // no "-0"
  }
}

BvhDocument FromSkeletonMotion(const Skeleton& skeleton, const Motion& motion,
                               const BvhChannelLayout& layout) {
  skeleton.Validate();
  const int J = skeleton.num_joints();
  if (motion.num_joints != J)
    throw UsageError("motion has " + std::to_string(motion.num_joints) + " joints, skeleton " +
                     std::to_string(J));
  BvhDocument doc;  // the layout alone, no frames: MotionOnDocument gives the values
  const auto& axes = layout.rotation_order.axes;
  for (int j = 0; j < J; ++j) {
    BvhJoint bj;
    bj.name = skeleton.names[j];
    bj.parent = skeleton.parents[j];
    bj.offset = skeleton.offsets[j];
    bj.is_end_site = skeleton.is_end_site[j] && bj.parent >= 0;
    bj.first_channel = doc.num_channels;
    if (!bj.is_end_site) {
      if (layout.all_translation || (layout.root_translation && bj.parent < 0)) {
        bj.channels.push_back(Channel::Xposition);
        bj.channels.push_back(Channel::Yposition);
        bj.channels.push_back(Channel::Zposition);
      }
      for (Axis a : axes)
        bj.channels.push_back(
            static_cast<Channel>(static_cast<int>(Channel::Xrotation) + static_cast<int>(a)));
    }
    doc.num_channels += static_cast<int>(bj.channels.size());
    doc.joints.push_back(std::move(bj));
  }
  // The values: the motion on this layout (each joint's channels in `layout`'s order).
  return MotionOnDocument(doc, motion);
}

BvhDocument MotionOnDocument(const BvhDocument& like, const Motion& motion) {
  const int J = static_cast<int>(like.joints.size());
  if (motion.num_joints != J)
    throw UsageError("motion has " + std::to_string(motion.num_joints) + " joints, the BVH " +
                     std::to_string(J));
  if (motion.rotations.size() != motion.Index(motion.num_frames, 0) ||
      motion.translations.size() != motion.Index(motion.num_frames, 0))
    throw UsageError("motion arrays do not match its frame and joint counts");
  BvhDocument doc;
  doc.joints = like.joints;
  doc.num_channels = like.num_channels;
  doc.frame_time = motion.frame_time;
  doc.num_frames = motion.num_frames;
  // Each joint's rotation order: its rotation channels in file order, completed by the axes it
  // lacks (so that a joint with one or two rotation channels still decomposes).
  std::vector<EulerOrder> order(J);
  std::vector<int> rotations(J, 0);
  for (int j = 0; j < J; ++j) {
    std::array<bool, 3> used{false, false, false};
    int n = 0;
    for (Channel c : doc.joints[j].channels)
      if (IsRotation(c) && n < 3) {
        const int a = static_cast<int>(c) - static_cast<int>(Channel::Xrotation);
        if (used[a]) continue;
        used[a] = true;
        order[j].axes[n++] = static_cast<Axis>(a);
      }
    rotations[j] = n;
    for (int a = 0; a < 3 && n < 3; ++a)
      if (!used[a]) order[j].axes[n++] = static_cast<Axis>(a);
  }
  const int C = doc.num_channels;
  doc.values.assign(static_cast<std::size_t>(doc.num_frames) * C, 0.0);
  // The first frame's angles are the equivalent solution closest to `like`'s first frame, so
  // that a clip written back onto its own file has its own values (179 stays 179, not -181).
  std::vector<Eigen::Vector3d> previous(J, Eigen::Vector3d::Zero());
  if (like.num_frames > 0)
    for (int j = 0; j < J; ++j) {
      int k = doc.joints[j].first_channel;
      for (Channel c : doc.joints[j].channels) {
        const double v = like.value(0, k++);
        if (!IsRotation(c)) continue;
        for (int a = 0; a < 3; ++a)
          if (static_cast<int>(order[j].axes[a]) ==
              static_cast<int>(c) - static_cast<int>(Channel::Xrotation))
            previous[j][a] = DegToRad(v);
      }
    }
  for (int f = 0; f < doc.num_frames; ++f) {
    double* row = doc.values.data() + static_cast<std::size_t>(f) * C;
    for (int j = 0; j < J; ++j) {
      const BvhJoint& bj = doc.joints[j];
      if (bj.channels.empty()) continue;
      Eigen::Vector3d by_axis = Eigen::Vector3d::Zero();  // degrees, indexed by axis
      if (rotations[j] > 0) {
        const Eigen::Vector3d e = QuatToEuler(motion.rotation(f, j), order[j], previous[j]);
        previous[j] = e;
        for (int k = 0; k < 3; ++k) by_axis[static_cast<int>(order[j].axes[k])] = RadToDeg(e[k]);
      }
      const Eigen::Vector3d& t = motion.translation(f, j);
      int k = bj.first_channel;
      for (Channel c : bj.channels)
        row[k++] = IsRotation(c)
                       ? by_axis[static_cast<int>(c) - static_cast<int>(Channel::Xrotation)]
                       : t[static_cast<int>(c)];
    }
  }
  return doc;
}

BvhDocument RetimeDocument(const BvhDocument& doc, double factor) {
  if (!(factor > 0) || !std::isfinite(factor)) throw UsageError("retime: factor must be > 0");
  if (factor == 1.0) return doc;
  Skeleton skeleton;
  Motion motion;
  ToSkeletonMotion(doc, &skeleton, &motion);
  return MotionOnDocument(doc, Retime(motion, factor));
}

}  // namespace mocap
