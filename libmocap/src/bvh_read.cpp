// BVH reading: a hand-written scanner over the bytes, fast_float for numbers.
//
// The hierarchy is parsed iteratively (an explicit stack, depth bounded by kMaxDepth), so no
// input can overflow the call stack. Motion rows are line-based: each row must hold exactly
// num_channels values. The value buffer is sized from what the remaining bytes can hold
// (every value takes at least two bytes), never from the header's frame count alone.
#include <fast_float/fast_float.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <istream>
#include <iterator>
#include <limits>
#include <memory>
#include <string>
#include <unordered_set>

#include "detail/bvh_fast.h"
#include "detail/bvh_scanner.h"
#include "mocap/bvh.h"
#include "mocap/io.h"

namespace mocap {

namespace {

using detail::BvhScanner;
using detail::IsBlank;
using detail::IsLineEnd;
using detail::IsSpace;

constexpr std::size_t kMaxDepth = 1024;  // far deeper than any real rig

bool EqualsNoCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'a' && x <= 'z') x = static_cast<char>(x - 'a' + 'A');
    if (y >= 'a' && y <= 'z') y = static_cast<char>(y - 'a' + 'A');
    if (x != y) return false;
  }
  return true;
}

// Length of the well-formed UTF-8 sequence at p (1 to 4), or 0 when the bytes there are not
// one (a stray continuation byte, an overlong form, a surrogate, beyond U+10FFFF, cut short).
std::size_t Utf8SequenceLength(const unsigned char* p, const unsigned char* end) {
  const unsigned char b = p[0];
  if (b < 0x80) return 1;
  std::size_t n;
  unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte
  if (b >= 0xC2 && b <= 0xDF) {
    n = 2;
  } else if (b >= 0xE0 && b <= 0xEF) {
    n = 3;
    if (b == 0xE0) lo = 0xA0;  // overlong
    if (b == 0xED) hi = 0x9F;  // surrogates
  } else if (b >= 0xF0 && b <= 0xF4) {
    n = 4;
    if (b == 0xF0) lo = 0x90;  // overlong
    if (b == 0xF4) hi = 0x8F;  // beyond U+10FFFF
  } else {
    return 0;
  }
  if (static_cast<std::size_t>(end - p) < n) return 0;
  if (p[1] < lo || p[1] > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if ((p[k] & 0xC0) != 0x80) return 0;
  return n;
}

// A character no message may print raw: C0 controls (tab aside), DEL, and C1 controls
// (U+0080..U+009F, which terminals take as escape sequences).
bool IsControl(const unsigned char* p, std::size_t len) {
  if (len == 1) return (p[0] < 0x20 && p[0] != '\t') || p[0] == 0x7F;
  return len == 2 && p[0] == 0xC2 && p[1] < 0xA0;
}

// Bytes fit to print: well-formed UTF-8 kept, control characters and bytes that are not UTF-8
// written as \xNN.
std::string EscapeBytes(std::string_view text) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  out.reserve(text.size());
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const auto* end = p + text.size();
  while (p < end) {
    const std::size_t n = Utf8SequenceLength(p, end);
    if (n == 0 || IsControl(p, n)) {
      const std::size_t bad = n == 0 ? 1 : n;
      for (std::size_t k = 0; k < bad; ++k) {
        out += "\\x";
        out += hex[p[k] >> 4];
        out += hex[p[k] & 15];
      }
      p += bad;
    } else {
      out.append(reinterpret_cast<const char*>(p), n);
      p += n;
    }
  }
  return out;
}

// The first byte of `name` that makes it unfit as a joint name (not UTF-8, or a control
// character), or nullptr.
const char* BadNameByte(std::string_view name) {
  const auto* p = reinterpret_cast<const unsigned char*>(name.data());
  const auto* end = p + name.size();
  while (p < end) {
    const std::size_t n = Utf8SequenceLength(p, end);
    if (n == 0 || IsControl(p, n)) return reinterpret_cast<const char*>(p);
    p += n;
  }
  return nullptr;
}

bool StartsWith(std::string_view text, std::string_view prefix) {
  return text.size() >= prefix.size() && text.compare(0, prefix.size(), prefix) == 0;
}

// What a file that does not start with HIERARCHY looks like, for the message; empty when it
// looks like text (then the message quotes what was found).
std::string SniffFormat(std::string_view t) {
  if (StartsWith(t, "glTF")) return "glTF binary";
  if (StartsWith(t, "\x89PNG")) return "a PNG image";
  if (StartsWith(t, "\xFF\xD8\xFF")) return "a JPEG image";
  if (StartsWith(t, "\x93NUMPY")) return "a NumPy array";
  if (StartsWith(t, "PK\x03\x04")) return "a ZIP archive";
  if (StartsWith(t, "Kaydara FBX Binary")) return "FBX binary";
  if (StartsWith(t, "; FBX")) return "FBX text";
  if (StartsWith(t, "\x1F\x8B")) return "gzip-compressed data";
  if (StartsWith(t, "\x28\xB5\x2F\xFD")) return "zstd-compressed data";
  if (StartsWith(t,
                 "\x7F"
                 "ELF"))
    return "an executable";
  if (StartsWith(t, "%PDF")) return "a PDF document";
  if (StartsWith(t, "\xFF\xFE") || StartsWith(t, "\xFE\xFF"))
    return "UTF-16 text; BVH is read as ASCII or UTF-8";
  std::size_t i = 0;
  while (i < t.size() && IsSpace(t[i])) ++i;
  if (i < t.size() && t[i] == '{')
    return t.substr(0, 4096).find("\"asset\"") != std::string_view::npos ? "glTF JSON" : "JSON";
  // Binary data: a NUL or several control bytes near the start.
  int controls = 0;
  const std::string_view head = t.substr(0, 512);
  for (const char c : head) {
    const auto b = static_cast<unsigned char>(c);
    if (b == 0) return "binary data";
    if (b < 0x20 && !IsSpace(c)) ++controls;
  }
  if (controls > 2) return "binary data";
  return "";
}

bool ParseChannel(std::string_view w, Channel* c) {
  static constexpr std::string_view kNames[] = {"Xposition", "Yposition", "Zposition",
                                                "Xrotation", "Yrotation", "Zrotation"};
  for (int i = 0; i < 6; ++i)
    if (EqualsNoCase(w, kNames[i])) {
      *c = static_cast<Channel>(i);
      return true;
    }
  return false;
}

class Reader {
 public:
  Reader(std::string_view text, std::string_view source, const BvhReadOptions& options)
      : s_(text, std::string(source)), options_(options), begin_(s_.pos()) {}

  BvhDocument Read() {
    ReadHierarchy();
    ReadMotionHeader();
    ReadRows();
    CheckFrames();
    return std::move(doc_);
  }

 private:
  void Warn(std::size_t line, std::string message) {
    if (options_.warnings) options_.warnings->push_back({s_.source(), line, std::move(message)});
  }

  // Quoted excerpt of the text at `at` for messages, as the scanner's but with control bytes
  // and bytes that are not UTF-8 escaped (\xNN): a message never carries raw control bytes.
  std::string Excerpt(const char* at) const {
    if (at >= s_.end()) return "end of input";
    if (IsLineEnd(*at)) return "end of line";
    const char* e = at;
    while (e < s_.end() && !IsSpace(*e) && e - at < 24) ++e;
    return "'" + EscapeBytes(std::string_view(at, static_cast<std::size_t>(e - at))) + "'";
  }

  // A value of the file beyond kBvhMaxValue (the messages name the bounds as numbers).
  static_assert(kBvhMaxValue == 1e6 && kBvhMinFrameTime == 1e-4, "update the messages");
  [[noreturn]] void BoundFail(const char* at, const std::string& what) {
    s_.FailAt(at, what + " " + Excerpt(at) + " is beyond the bound of 1e6 in magnitude");
  }

  // A number in the hierarchy or header: fast_float, then a separator must follow.
  double Number(const char* what) {
    s_.SkipBlanks();
    const char*& p = s_.pos();
    if (p >= s_.end() || IsLineEnd(*p))
      s_.Fail(std::string("expected ") + what + ", found " + Excerpt(p));
    const char* start = p;
    const char* q = (*p == '+') ? p + 1 : p;
    double v = 0;
    const auto r = fast_float::from_chars(q, s_.end(), v);
    if (r.ec != std::errc() || (r.ptr < s_.end() && !IsSpace(*r.ptr)))
      s_.FailAt(start, std::string("expected ") + what + ", found " + Excerpt(start));
    if (!std::isfinite(v))
      s_.FailAt(start,
                std::string("expected a finite number for ") + what + ", found " + Excerpt(start));
    p = r.ptr;
    return v;
  }

  // End Sites are named after the hierarchy is read (NameEndSites), so that a real joint
  // called "<parent>_end" keeps its name.
  int AddJoint(std::string name, int parent, bool end_site, const char* name_at) {
    if (!end_site) {
      if (name.empty()) s_.FailAt(name_at, "expected a joint name");
      if (const char* bad = BadNameByte(name)) {
        const bool utf8 =
            Utf8SequenceLength(reinterpret_cast<const unsigned char*>(bad),
                               reinterpret_cast<const unsigned char*>(name.data() + name.size())) >
            0;
        s_.FailAt(name_at + (bad - name.data()),
                  std::string("joint name '") + EscapeBytes(name) + "' " +
                      (utf8 ? "holds a control character" : "is not valid UTF-8") +
                      " (joint names must be UTF-8 text)");
      }
      if (name.back() == '{') s_.FailAt(name_at, "a joint name cannot end with '{'");
      if (!names_.insert(name).second) s_.FailAt(name_at, "duplicate joint name '" + name + "'");
    }
    BvhJoint j;
    j.name = std::move(name);
    j.parent = parent;
    j.is_end_site = end_site;
    j.first_channel = doc_.num_channels;
    j.line = s_.line();
    j.column = s_.ColumnOf(name_at);
    doc_.joints.push_back(std::move(j));
    return static_cast<int>(doc_.joints.size()) - 1;
  }

  // After ROOT or JOINT: the name is the rest of the line (it may hold spaces and colons);
  // a '{' at its end opens the body.
  int JointHeader(int parent, const char* keyword) {
    s_.SkipBlanks();
    const char* at = s_.pos();
    std::string_view name = s_.RestOfLine();
    bool brace = false;
    if (!name.empty() && name.back() == '{') {
      brace = true;
      name.remove_suffix(1);
      while (!name.empty() && IsBlank(name.back())) name.remove_suffix(1);
    }
    if (name.empty()) s_.FailAt(at, std::string("expected a joint name after ") + keyword);
    const int j = AddJoint(std::string(name), parent, false, at);
    if (!brace) OpenBrace(j);
    return j;
  }

  void OpenBrace(int j) {
    const std::string_view w = s_.Word();
    if (w != "{")
      s_.FailAt(w.data(), "expected '{' to open " + Describe(doc_.joints[j]) + ", found " +
                              Excerpt(w.data()));
  }

  void ReadHierarchy() {
    std::string_view w = s_.Word();
    if (!EqualsNoCase(w, "HIERARCHY")) {
      const std::string kind =
          SniffFormat(std::string_view(begin_, static_cast<std::size_t>(s_.end() - begin_)));
      if (!kind.empty()) s_.FailAt(w.data(), "not a BVH file (it looks like " + kind + ")");
      s_.FailAt(w.data(), "expected HIERARCHY, found " + Excerpt(w.data()));
    }
    for (;;) {
      w = s_.Word();
      if (EqualsNoCase(w, "ROOT")) {
        ReadJointTree();
      } else if (EqualsNoCase(w, "MOTION")) {
        if (doc_.joints.empty()) s_.FailAt(w.data(), "expected ROOT before MOTION");
        NameEndSites();
        return;
      } else if (w.empty()) {
        s_.Fail(doc_.joints.empty()
                    ? "expected ROOT, found end of input"
                    : "missing MOTION section: expected MOTION, found end of input");
      } else {
        s_.FailAt(w.data(), std::string("expected ") +
                                (doc_.joints.empty() ? "ROOT" : "ROOT or MOTION") + ", found " +
                                Excerpt(w.data()));
      }
    }
  }

  struct Open {
    int joint;
    std::size_t line;  // where it was opened, for "missing '}'" messages
    bool has_offset;
  };

  void ReadJointTree() {
    std::vector<Open> stack;
    const std::size_t root_line = s_.line();
    stack.push_back({JointHeader(-1, "ROOT"), root_line, false});
    while (!stack.empty()) {
      Open& top = stack.back();
      BvhJoint* joint = &doc_.joints[top.joint];
      const std::string_view w = s_.Word();
      const char* at = w.data();
      if (EqualsNoCase(w, "OFFSET")) {
        if (top.has_offset) s_.FailAt(at, "second OFFSET in joint '" + joint->name + "'");
        for (int k = 0; k < 3; ++k) {
          s_.SkipBlanks();
          const char* vat = s_.pos();
          joint->offset[k] = Number("an OFFSET value");
          if (!(std::fabs(joint->offset[k]) <= kBvhMaxValue)) BoundFail(vat, "OFFSET value");
        }
        top.has_offset = true;
      } else if (EqualsNoCase(w, "CHANNELS")) {
        if (joint->is_end_site)
          s_.FailAt(at, "End Site of '" + ParentName(*joint) + "' cannot have CHANNELS");
        if (!joint->channels.empty())
          s_.FailAt(at, "second CHANNELS in joint '" + joint->name + "'");
        s_.SkipBlanks();
        const char* nat = s_.pos();
        const double n = Number("a channel count (0 to 6)");
        if (n != std::floor(n) || n < 0 || n > 6)
          s_.FailAt(nat, "expected a channel count (0 to 6), found " + Excerpt(nat));
        bool seen[6] = {false, false, false, false, false, false};
        for (int k = 0; k < static_cast<int>(n); ++k) {
          s_.SkipBlanks();
          const char* cat = s_.pos();
          std::string_view cw;
          if (cat < s_.end() && !IsLineEnd(*cat)) cw = s_.Word();
          Channel c;
          if (!ParseChannel(cw, &c))
            s_.FailAt(cat,
                      "expected a channel name (Xposition Yposition Zposition Xrotation "
                      "Yrotation Zrotation), found " +
                          Excerpt(cat) + " (CHANNELS says " + std::to_string(static_cast<int>(n)) +
                          ")");
          if (seen[static_cast<int>(c)])
            s_.FailAt(cat, "channel " + std::string(ChannelName(c)) + " listed twice in joint '" +
                               joint->name + "'");
          seen[static_cast<int>(c)] = true;
          joint->channels.push_back(c);
        }
        doc_.num_channels += static_cast<int>(n);
      } else if (EqualsNoCase(w, "JOINT")) {
        if (joint->is_end_site)
          s_.FailAt(at, "End Site of '" + ParentName(*joint) + "' cannot have a JOINT");
        if (stack.size() >= kMaxDepth)
          s_.FailAt(at, "joints nested deeper than " + std::to_string(kMaxDepth));
        const std::size_t line = s_.line();
        const int parent = top.joint;
        const int j = JointHeader(parent, "JOINT");
        stack.push_back({j, line, false});
      } else if (EqualsNoCase(w, "End")) {
        const std::string_view site = s_.Word();
        if (!EqualsNoCase(site, "Site"))
          s_.FailAt(site.data(), "expected 'Site' after 'End', found " + Excerpt(site.data()));
        if (joint->is_end_site) s_.FailAt(at, "End Site cannot hold another End Site");
        if (stack.size() >= kMaxDepth)
          s_.FailAt(at, "joints nested deeper than " + std::to_string(kMaxDepth));
        const std::size_t line = s_.line();
        const int parent = top.joint;
        const int j = AddJoint(std::string(), parent, true, at);
        OpenBrace(j);
        stack.push_back({j, line, false});
      } else if (w == "}") {
        if (!top.has_offset)
          s_.FailAt(at, "expected OFFSET in " + Describe(*joint) + " before '}'");
        stack.pop_back();
      } else {
        const std::string what = "expected OFFSET, CHANNELS, JOINT, End Site or '}' in " +
                                 Describe(*joint) + " (opened at line " + std::to_string(top.line) +
                                 ")";
        if (w.empty() || EqualsNoCase(w, "MOTION") || EqualsNoCase(w, "ROOT"))
          s_.FailAt(at, "missing '}': " + what + ", found " + Excerpt(at));
        s_.FailAt(at, what + ", found " + Excerpt(at));
      }
    }
  }

  // "<parent>_end", then "<parent>_end2", ... where a name is taken.
  void NameEndSites() {
    for (BvhJoint& j : doc_.joints) {
      if (!j.is_end_site) continue;
      const std::string base = doc_.joints[j.parent].name + "_end";
      std::string name = base;
      for (int k = 2; !names_.insert(name).second; ++k) name = base + std::to_string(k);
      j.name = std::move(name);
    }
  }

  std::string ParentName(const BvhJoint& j) const {
    return j.parent >= 0 ? doc_.joints[j.parent].name : std::string("?");
  }
  std::string Describe(const BvhJoint& j) const {
    return j.is_end_site ? "End Site of '" + ParentName(j) + "'" : "joint '" + j.name + "'";
  }

  // `name:` with the colon attached, spaced off, or followed directly by the value.
  void Label(std::string_view name, const std::string& label) {
    const std::string_view w = s_.Word();
    const char* at = w.data();
    if (w.size() > name.size() && EqualsNoCase(w.substr(0, name.size()), name) &&
        w[name.size()] == ':') {
      s_.pos() = at + name.size() + 1;
      return;
    }
    if (EqualsNoCase(w, name)) {
      s_.SkipBlanks();
      if (!s_.AtEnd() && *s_.pos() == ':') {
        ++s_.pos();
        return;
      }
    }
    s_.FailAt(at, "expected '" + label + "', found " + Excerpt(at));
  }

  void ReadMotionHeader() {
    Label("Frames", "Frames:");
    s_.SkipBlanks();
    const char* at = s_.pos();
    const double frames = Number("a frame count");
    if (frames != std::floor(frames) || frames < 0)
      s_.FailAt(at, "expected a frame count (a whole number >= 0), found " + Excerpt(at));
    if (frames > static_cast<double>(std::numeric_limits<int>::max()))
      s_.FailAt(at, "absurd frame count " + Excerpt(at));
    declared_frames_ = static_cast<std::int64_t>(frames);
    frames_line_ = s_.line();
    frames_column_ = s_.ColumnOf(at);
    {
      const std::string_view w = s_.Word();
      if (!EqualsNoCase(w, "Frame"))
        s_.FailAt(w.data(), "expected 'Frame Time:', found " + Excerpt(w.data()));
      Label("Time", "Frame Time:");
    }
    s_.SkipBlanks();
    at = s_.pos();
    const double ft = Number("a frame time in seconds");
    // 0, -0, subnormals and negative times give no frame rate; beyond 10,000 fps no capture.
    if (!(ft >= kBvhMinFrameTime) || !(ft <= kBvhMaxValue))
      s_.FailAt(at,
                "expected a frame time from 0.0001 s (10,000 fps) to 1e6 s, found " + Excerpt(at));
    doc_.frame_time = ft;
    s_.SkipBlanks();
    if (!s_.AtEnd() && !IsLineEnd(*s_.pos()))
      s_.Fail("expected the end of the Frame Time line, found " + Excerpt(s_.pos()));
  }

  [[noreturn]] void RowFail(const char* at, std::int64_t row, int got, const char* why) {
    const int c = doc_.num_channels;
    s_.FailAt(at, "motion row " + std::to_string(row + 1) + ": " + why + " (expected " +
                      std::to_string(c) + " values, one per channel; found " + std::to_string(got) +
                      ")");
  }

  // The first value of a row (parsed into values[0..C), the text from row_start on the current
  // line) beyond kBvhMaxValue.
  [[noreturn]] void ValueBoundFail(const char* row_start, std::int64_t row, const double* values,
                                   int C) {
    const char* p = row_start;
    for (int c = 0; c < C; ++c) {
      while (p < s_.end() && IsBlank(*p)) ++p;
      if (!(std::fabs(values[c]) <= kBvhMaxValue))
        BoundFail(p, "motion row " + std::to_string(row + 1) + ": value");
      while (p < s_.end() && !IsSpace(*p)) ++p;
    }
    s_.FailAt(row_start, "motion row " + std::to_string(row + 1) + ": a value is out of range");
  }

  // A motion value the fast path declined: exponents, long mantissas, or an error.
  const char* SlowNumber(const char* start, std::int64_t row, double* out) {
    const char* const end = s_.end();
    const char* q = (*start == '+') ? start + 1 : start;
    const auto r = fast_float::from_chars(q, end, *out);
    if (r.ec != std::errc() || (r.ptr < end && !IsSpace(*r.ptr))) {
      if (r.ec == std::errc::result_out_of_range)
        s_.FailAt(start, "motion row " + std::to_string(row + 1) + ": value " + Excerpt(start) +
                             " is out of range");
      s_.FailAt(start, "motion row " + std::to_string(row + 1) + ": expected a number, found " +
                           Excerpt(start));
    }
    if (!std::isfinite(*out))
      s_.FailAt(start, "motion row " + std::to_string(row + 1) +
                           ": expected a finite number, found " + Excerpt(start));
    return r.ptr;
  }

  void ReadRows() {
    const int C = doc_.num_channels;
    const std::int64_t N = declared_frames_;
    if (C == 0) {
      // No channels: each frame is an empty line. Frames: may not claim more lines than follow.
      std::int64_t lines = 1;
      for (const char* q = s_.pos(); q < s_.end(); ++q)
        if (*q == '\n' || (*q == '\r' && (q + 1 == s_.end() || q[1] != '\n'))) ++lines;
      if (N > lines) {
        const std::string msg = "Frames: says " + std::to_string(N) + " but only " +
                                std::to_string(lines) + " lines follow (no channels)";
        if (!options_.allow_truncated) s_.Fail("truncated motion: " + msg);
        Warn(s_.line(), "truncated motion accepted: " + msg);
        doc_.num_frames = static_cast<int>(lines);
        return;
      }
      doc_.num_frames = static_cast<int>(N);
      return;
    }
    // Each value takes at least 2 bytes (a digit and a separator), so the remaining input
    // bounds the rows it can hold, whatever Frames: says.
    const std::int64_t can_hold =
        static_cast<std::int64_t>(s_.remaining() / (2 * static_cast<std::size_t>(C))) + 1;
    // Reserved, not resized: a zero-filled buffer would be written twice. Rows are parsed into
    // a small buffer and appended whole, so a row that fails leaves nothing behind.
    doc_.values.reserve(static_cast<std::size_t>(std::min(N, can_hold)) * C);
    std::vector<double> row_values(static_cast<std::size_t>(C));
    double* const out = row_values.data();
    const char*& p = s_.pos();
    const char* const end = s_.end();
    std::int64_t row = 0;
    for (; row < N; ++row) {
      // Skip to the next non-blank line.
      for (;;) {
        while (p < end && IsBlank(*p)) ++p;
        if (p < end && IsLineEnd(*p))
          s_.NewLine();
        else
          break;
      }
      if (p >= end) break;
      const char* const row_start = p;
      for (int c = 0; c < C; ++c) {
        while (p < end && IsBlank(*p)) ++p;
        if (p >= end) {
          if (options_.allow_truncated) {
            Warn(s_.line(), "last motion row " + std::to_string(row + 1) + " is incomplete (" +
                                std::to_string(c) + " of " + std::to_string(C) +
                                " values); dropped");
            goto done;
          }
          RowFail(p, row, c, "truncated motion: the input ends inside the row");
        }
        if (IsLineEnd(*p)) RowFail(p, row, c, "too few values");
        // Fast path for plain decimals (bit-identical to fast_float), else fast_float.
        const char* fast = detail::ParseSimpleDecimal(p, end, &out[c]);
        if (fast && (fast >= end || IsSpace(*fast))) {
          p = fast;
          continue;
        }
        p = SlowNumber(p, row, &out[c]);
      }
      // Values beyond the bound: one branch-free pass over the row (they are finite here),
      // and only on failure a second look for where the value is written.
      {
        bool within = true;
        for (int c = 0; c < C; ++c) within &= std::fabs(out[c]) <= kBvhMaxValue;
        if (!within) ValueBoundFail(row_start, row, out, C);
      }
      while (p < end && IsBlank(*p)) ++p;
      if (p < end) {
        if (!IsLineEnd(*p)) RowFail(p, row, C + 1, "too many values");
        s_.NewLine();
      }
      doc_.values.insert(doc_.values.end(), out, out + C);
    }
  done:
    doc_.num_frames = static_cast<int>(row);
    doc_.values.resize(static_cast<std::size_t>(row) * C);
    if (row < N) {
      const std::string msg = "motion has " + std::to_string(row) +
                              " complete rows but Frames: says " + std::to_string(N);
      if (!options_.allow_truncated) s_.Fail("truncated motion: " + msg);
      Warn(s_.line(), "truncated motion accepted: " + msg);
      return;
    }
    // Anything after the declared rows: count the extra non-blank lines and warn.
    std::int64_t extra = 0;
    const std::size_t first_extra_line = s_.line();
    while (p < end) {
      while (p < end && IsBlank(*p)) ++p;
      if (p >= end) break;
      if (IsLineEnd(*p)) {
        s_.NewLine();
        continue;
      }
      ++extra;
      while (p < end && !IsLineEnd(*p)) ++p;
    }
    if (extra > 0)
      Warn(first_extra_line, std::to_string(extra) + " line(s) after the " + std::to_string(N) +
                                 " frames declared by Frames: were ignored");
  }

  // Zero frames: refused where the caller needs frames, else a warning.
  void CheckFrames() {
    if (doc_.num_frames > 0) return;
    const std::string what =
        declared_frames_ == 0 ? std::string("Frames: 0") : "no complete motion row";
    if (options_.require_frames)
      throw ParseError(s_.source(), frames_line_, frames_column_,
                       "no frames (" + what + "): the file holds a hierarchy only, and this " +
                           "command needs at least one frame");
    Warn(frames_line_, "no frames (" + what + "): the file holds a hierarchy only");
  }

  BvhScanner s_;
  const BvhReadOptions& options_;
  const char* const begin_;  // the first byte after a byte order mark
  BvhDocument doc_;
  std::unordered_set<std::string> names_;
  std::int64_t declared_frames_ = 0;
  std::size_t frames_line_ = 0, frames_column_ = 0;  // where the frame count is written
};

}  // namespace

std::string_view ChannelName(Channel c) {
  switch (c) {
    case Channel::Xposition:
      return "Xposition";
    case Channel::Yposition:
      return "Yposition";
    case Channel::Zposition:
      return "Zposition";
    case Channel::Xrotation:
      return "Xrotation";
    case Channel::Yrotation:
      return "Yrotation";
    case Channel::Zrotation:
      return "Zrotation";
  }
  return "?";
}

int BvhDocument::Find(std::string_view name) const {
  for (std::size_t j = 0; j < joints.size(); ++j)
    if (joints[j].name == name) return static_cast<int>(j);
  return -1;
}

BvhDocument ReadBvhString(std::string_view text, std::string_view source_name,
                          const BvhReadOptions& options) {
  return Reader(text, source_name, options).Read();
}

BvhDocument ReadBvhFile(const std::string& path, const BvhReadOptions& options) {
  // A regular file is read with one read() into a per-thread buffer that is kept for the next
  // file (no zero-fill, no page faults, no unmapping when reading many files in a row: mapping
  // each file cost more in munmap than the copy). Files over 64 MB get a buffer of their own.
  // Pipes and standard input go through ReadFileToString.
  if (path != "-") {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw IoError(path + ": cannot open: " + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0 || S_ISDIR(st.st_mode)) {
      ::close(fd);
      throw IoError(path + ": not a readable file");
    }
    if (S_ISREG(st.st_mode)) {
      struct Buffer {
        std::unique_ptr<char[]> data;
        std::size_t capacity = 0;
      };
      constexpr std::size_t kKeep = std::size_t{64} << 20;
      thread_local Buffer kept;
      Buffer own;
      const std::size_t size = static_cast<std::size_t>(st.st_size);
      Buffer& buf = size <= kKeep ? kept : own;
      if (buf.capacity < size) {
        buf.data.reset(new char[size]);
        buf.capacity = size;
      }
      std::size_t got = 0;
      while (got < size) {
        const ssize_t n = ::read(fd, buf.data.get() + got, size - got);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
          const int e = errno;
          ::close(fd);
          throw IoError(path + ": read failed: " + std::strerror(e));
        }
        if (n == 0) break;  // the file shrank
        got += static_cast<std::size_t>(n);
      }
      char probe;
      const bool grew = got == size && ::read(fd, &probe, 1) > 0;
      ::close(fd);
      if (!grew) return ReadBvhString(std::string_view(buf.data.get(), got), path, options);
    } else {
      ::close(fd);
    }
  }
  const std::string text = ReadFileToString(path);
  return ReadBvhString(text, path, options);
}

BvhDocument ReadBvhStream(std::istream& in, std::string_view source_name,
                          const BvhReadOptions& options) {
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError(std::string(source_name) + ": cannot read");
  return ReadBvhString(text, source_name, options);
}

void ToSkeletonMotion(const BvhDocument& doc, Skeleton* skeleton, Motion* motion) {
  const int J = static_cast<int>(doc.joints.size());
  const int C = doc.num_channels;
  const int F = doc.num_frames;
  if (doc.values.size() != static_cast<std::size_t>(F) * static_cast<std::size_t>(C))
    throw Error("BVH document holds " + std::to_string(doc.values.size()) + " values, expected " +
                std::to_string(F) + " frames x " + std::to_string(C) + " channels");
  Skeleton sk;
  for (const BvhJoint& j : doc.joints) {
    if (j.parent < -1 || j.parent >= static_cast<int>(&j - doc.joints.data()))
      throw Error("BVH document joint '" + j.name + "' has its parent after it");
    if (j.first_channel < 0 || j.first_channel + static_cast<int>(j.channels.size()) > C)
      throw Error("BVH document joint '" + j.name + "' has channels outside a row");
    sk.Add(j.name, j.parent, j.offset, j.is_end_site);
  }
  // Per joint: which row entries give translation components, and the rotation channels in
  // the order listed (R = product left to right).
  struct Plan {
    int pos[3] = {-1, -1, -1};
    int rot_axis[6];
    int rot_index[6];
    int num_rot = 0;
  };
  std::vector<Plan> plans(J);
  for (int j = 0; j < J; ++j) {
    const BvhJoint& bj = doc.joints[j];
    for (std::size_t k = 0; k < bj.channels.size(); ++k) {
      const int idx = bj.first_channel + static_cast<int>(k);
      const int ch = static_cast<int>(bj.channels[k]);
      Plan& pl = plans[j];
      if (ch < 3) {
        pl.pos[ch] = idx;
      } else {
        pl.rot_axis[pl.num_rot] = ch - 3;
        pl.rot_index[pl.num_rot] = idx;
        ++pl.num_rot;
      }
    }
  }
  Motion m;
  m.frame_time = doc.frame_time;
  m.num_frames = F;
  m.num_joints = J;
  const std::size_t total = static_cast<std::size_t>(F) * J;
  m.rotations.resize(total);
  m.translations.resize(total);
  for (int f = 0; f < F; ++f) {
    const double* row = doc.values.data() + static_cast<std::size_t>(f) * C;
    Eigen::Quaterniond* rot = &m.rotations[static_cast<std::size_t>(f) * J];
    Eigen::Vector3d* tr = &m.translations[static_cast<std::size_t>(f) * J];
    for (int j = 0; j < J; ++j) {
      const Plan& pl = plans[j];
      Eigen::Vector3d t = doc.joints[j].offset;
      for (int k = 0; k < 3; ++k)
        if (pl.pos[k] >= 0) t[k] = row[pl.pos[k]];
      tr[j] = t;
      // Quaternion product of elementary rotations, written out: q = q * (c, s * e_axis).
      double w = 1, x = 0, y = 0, z = 0;
      for (int r = 0; r < pl.num_rot; ++r) {
        double c, s;
        detail::SinCosHalfDeg(row[pl.rot_index[r]], &s, &c);
        double nw, nx, ny, nz;
        switch (pl.rot_axis[r]) {
          case 0:  // X
            nw = w * c - x * s;
            nx = x * c + w * s;
            ny = y * c + z * s;
            nz = z * c - y * s;
            break;
          case 1:  // Y
            nw = w * c - y * s;
            nx = x * c - z * s;
            ny = y * c + w * s;
            nz = z * c + x * s;
            break;
          default:  // Z
            nw = w * c - z * s;
            nx = x * c + y * s;
            ny = y * c - x * s;
            nz = z * c + w * s;
            break;
        }
        w = nw;
        x = nx;
        y = ny;
        z = nz;
      }
      rot[j] = Eigen::Quaterniond(w, x, y, z);
    }
  }
  *skeleton = std::move(sk);
  *motion = std::move(m);
}

}  // namespace mocap
