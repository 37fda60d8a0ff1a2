// BVH reading: one inline file per feature, one per bad input (with the line and column the
// error must point at).
#include <fast_float/fast_float.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <sstream>
#include <string>

#include "mocap/bvh.h"
#include "mocap/fk.h"
#include "support/test_support.h"

namespace {

using mocap::BvhDocument;
using mocap::Channel;
using mocap::ParseError;
using mocap::ReadBvhString;

// Root with 6 channels, a child with 3, an End Site; two frames.
const char* kSmall =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 1 2 3\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT Spine\n"
    "  {\n"
    "    OFFSET 0 10 0\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 5 0\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.0333333\n"
    "1 2 3 0 0 0 0 0 0\n"
    "4 5 6 10 20 30 40 50 60\n";

// Expects `text` to fail with a ParseError at line:col whose message contains `what`.
void ExpectError(const std::string& text, std::size_t line, std::size_t col,
                 const std::string& what, const mocap::BvhReadOptions& options = {}) {
  try {
    ReadBvhString(text, "t.bvh", options);
    ADD_FAILURE() << "no error; expected " << line << ":" << col << " " << what;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.source(), "t.bvh");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.column(), col) << e.what();
    EXPECT_NE(e.message().find(what), std::string::npos) << e.what();
  }
}

// kSmall's hierarchy with a given motion section.
std::string WithMotion(const std::string& motion) {
  std::string s = kSmall;
  return s.substr(0, s.find("MOTION")) + motion;
}

TEST(BvhRead, SmallFileStructure) {
  const BvhDocument d = ReadBvhString(kSmall);
  ASSERT_EQ(d.joints.size(), 3u);
  EXPECT_EQ(d.joints[0].name, "Hips");
  EXPECT_EQ(d.joints[0].parent, -1);
  EXPECT_EQ(d.joints[1].name, "Spine");
  EXPECT_EQ(d.joints[1].parent, 0);
  EXPECT_EQ(d.joints[1].first_channel, 6);
  EXPECT_EQ(d.joints[2].name, "Spine_end");
  EXPECT_TRUE(d.joints[2].is_end_site);
  EXPECT_EQ(d.joints[2].parent, 1);
  EXPECT_EQ(d.joints[2].offset, Eigen::Vector3d(0, 5, 0));
  EXPECT_EQ(d.num_channels, 9);
  EXPECT_EQ(d.num_frames, 2);
  EXPECT_DOUBLE_EQ(d.frame_time, 0.0333333);
  ASSERT_EQ(d.values.size(), 18u);
  EXPECT_EQ(d.value(1, 8), 60.0);
  EXPECT_EQ(d.joints[0].channels[3], Channel::Zrotation);
  EXPECT_EQ(d.Find("Spine"), 1);
  EXPECT_EQ(d.Find("nope"), -1);
}

TEST(BvhRead, LineEndsCrLfCrOnlyMixedAndBom) {
  std::string crlf, cr, mixed;
  int n = 0;
  for (char c : std::string(kSmall)) {
    if (c == '\n') {
      crlf += "\r\n";
      cr += "\r";
      mixed += (n++ % 2) ? "\r\n" : "\n";
    } else {
      crlf += c;
      cr += c;
      mixed += c;
    }
  }
  const BvhDocument ref = ReadBvhString(kSmall);
  for (const std::string& t : {crlf, cr, mixed, "\xEF\xBB\xBF" + std::string(kSmall)}) {
    const BvhDocument d = ReadBvhString(t);
    EXPECT_EQ(d.values, ref.values);
    EXPECT_EQ(d.joints.size(), ref.joints.size());
  }
  // Line numbers count CR-only line ends too.
  std::string bad = cr;
  bad.replace(bad.find("40 50"), 2, "xx");
  try {
    ReadBvhString(bad);
    ADD_FAILURE();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 20u);
    EXPECT_EQ(e.column(), 16u);
  }
}

TEST(BvhRead, TabsBlankLinesTrailingBlanksAndSpacedLabels) {
  const std::string t =
      "\n\nHIERARCHY  \n\tROOT\tHips\t\n{\n\n\tOFFSET\t1\t2\t3  "
      "\n\tCHANNELS\t3\tXposition\tYposition"
      "\tZposition\t\n\tEnd site\n\t{\n\t\tOFFSET 0 1 0\n\t}\n}\n\nMOTION\nFrames:\t\t 2\n"
      "Frame Time:    .0083333  \n\n1\t2\t3\t\n\n  4 5 6   \n\n";
  const BvhDocument d = ReadBvhString(t);
  EXPECT_EQ(d.num_frames, 2);
  EXPECT_DOUBLE_EQ(d.frame_time, 0.0083333);
  EXPECT_EQ(d.values, (std::vector<double>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(d.joints[1].name, "Hips_end");
}

TEST(BvhRead, NumberForms) {
  const std::string t =
      "HIERARCHY\nROOT a\n{\nOFFSET -0.000000 1e-05 8.3333E-03\nCHANNELS 6 Xposition Yposition "
      "Zposition Xrotation Yrotation Zrotation\n}\nMOTION\nFrames: 1\nFrame Time: 8.3333E-03\n"
      ".5 -.25 +3 1E2 -0 123456.78901234567890\n";
  const BvhDocument d = ReadBvhString(t);
  EXPECT_TRUE(std::signbit(d.joints[0].offset.x()));
  EXPECT_EQ(d.joints[0].offset.y(), 1e-05);
  EXPECT_EQ(d.joints[0].offset.z(), 8.3333E-03);
  EXPECT_EQ(d.frame_time, 8.3333e-03);
  EXPECT_EQ(d.values, (std::vector<double>{0.5, -0.25, 3, 100, -0.0, 123456.78901234567890}));
}

TEST(BvhRead, ValuesAreBitIdenticalToFastFloat) {
  // The reader's decimal fast path must give exactly what fast_float gives, for every form.
  std::mt19937_64 rng(11);
  std::string row;
  std::vector<std::string> tokens;
  const char* fixed[] = {"0",
                         "-0",
                         "0.000000",
                         "-0.000000",
                         ".5",
                         "-.5",
                         "5.",
                         "9007199254740993",
                         "9007199254740992.5",
                         "0.1234567890123456789",
                         "1234567890123456789",
                         "12345678901234567890",
                         "1.7976931348623157e308",
                         "4.9e-324",
                         "0.30000000000000004",
                         "123.4560000000000000000001",
                         "1e22",
                         "1e23",
                         "0.0000000000000000000001",
                         "00000000000000000000001.5"};
  for (const char* f : fixed) tokens.push_back(f);
  for (int i = 0; i < 20000; ++i) {
    const int digits = 1 + static_cast<int>(rng() % 20);
    std::string t = (rng() & 1) ? "-" : "";
    const int dot = static_cast<int>(rng() % (digits + 1));
    for (int d = 0; d < digits; ++d) {
      if (d == dot) t += '.';
      t += static_cast<char>('0' + rng() % 10);
    }
    tokens.push_back(t);
  }
  // Values beyond the reader's bound (kBvhMaxValue) are refused, each where it is written; the
  // rest must read bit-identically.
  const std::string head =
      "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\nMOTION\nFrames: 1\n"
      "Frame Time: 1\n";
  std::vector<std::string> within;
  int beyond = 0;
  for (const auto& t : tokens) {
    double v = 0;
    fast_float::from_chars(t.data(), t.data() + t.size(), v);
    if (std::fabs(v) <= mocap::kBvhMaxValue) {
      within.push_back(t);
      continue;
    }
    ++beyond;
    ExpectError(head + t + "\n", 10, 1, "beyond the bound");
  }
  EXPECT_GT(beyond, 1000);
  EXPECT_GT(within.size(), 10000u);
  tokens = within;
  for (const auto& t : tokens) row += t + " ";
  const std::string text =
      "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\nMOTION\n"
      "Frames: " +
      std::to_string(tokens.size()) + "\nFrame Time: 1\n" + [&] {
        std::string rows;
        for (const auto& t : tokens) rows += t + "\n";
        return rows;
      }();
  const BvhDocument d = ReadBvhString(text);
  ASSERT_EQ(d.values.size(), tokens.size());
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    double expect = 0;
    fast_float::from_chars(tokens[i].data(), tokens[i].data() + tokens[i].size(), expect);
    ASSERT_EQ(std::memcmp(&expect, &d.values[i], sizeof(double)), 0) << tokens[i];
  }
}

TEST(BvhRead, RotationsMatchEulerToQuatForAnyAngle) {
  // ToSkeletonMotion's own sine/cosine against Eigen's AngleAxis product, angles up to the
  // reader's bound (kBvhMaxValue, 1e6 degrees).
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::string rows;
  std::vector<Eigen::Vector3d> angles;
  for (int i = 0; i < 3000; ++i) {
    const double scale = i < 1000 ? 180 : i < 2000 ? 1e5 : mocap::kBvhMaxValue;
    Eigen::Vector3d a(u(rng) * scale, u(rng) * scale, u(rng) * scale);
    if (i < 24) a = Eigen::Vector3d(90.0 * i, -45.0 * i, 180.0 * i);  // exact quarter turns
    angles.push_back(a);
    char buf[128];
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g\n", a[0], a[1], a[2]);
    rows += buf;
  }
  const std::string text =
      "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Yrotation Xrotation "
      "Zrotation\n}\nMOTION\nFrames: 3000\nFrame Time: 1\n" +
      rows;
  mocap::Skeleton s;
  mocap::Motion m;
  mocap::ToSkeletonMotion(ReadBvhString(text), &s, &m);
  const auto order = mocap::EulerOrder::Parse("YXZ");
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d rad = angles[i] * (mocap::kPi / 180.0);
    // Beyond 1e5 degrees, the radian conversion of the reference itself loses digits.
    const double tol = i < 2000 ? 1e-12 : 1e-3;
    const Eigen::Vector4d a = m.rotation(i, 0).coeffs(),
                          b = mocap::EulerToQuat(rad, order).coeffs();
    EXPECT_LT(std::min((a - b).cwiseAbs().maxCoeff(), (a + b).cwiseAbs().maxCoeff()), tol) << i;
    EXPECT_NEAR(m.rotation(i, 0).norm(), 1.0, 1e-14);
  }
}

TEST(BvhRead, EndSiteInAnyCase) {
  for (const char* kw : {"End Site", "end site", "END SITE", "End  Site", "End\tsite"}) {
    const std::string t = std::string("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n") + kw +
                          "\n{\nOFFSET 1 0 0\n}\n}\nMOTION\nFrames: 0\nFrame Time: 0.1\n";
    const BvhDocument d = ReadBvhString(t);
    ASSERT_EQ(d.joints.size(), 2u) << kw;
    EXPECT_TRUE(d.joints[1].is_end_site);
    EXPECT_EQ(d.joints[1].name, "a_end");
  }
}

TEST(BvhRead, JointNamesWithColonsDotsSpacesAndUtf8) {
  const std::string t =
      "HIERARCHY\nROOT mixamorig:Hips\n{\nOFFSET 0 0 0\nCHANNELS 0\n"
      "JOINT Left Up.Leg 001\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\n"
      "JOINT H\xC3\xBC"
      "fte_\xE8\x85\xB0 {\nOFFSET 0 0 0\nCHANNELS 0\n}\n}\n"
      "MOTION\nFrames: 0\nFrame Time: 0.1\n";
  const BvhDocument d = ReadBvhString(t);
  ASSERT_EQ(d.joints.size(), 3u);
  EXPECT_EQ(d.joints[0].name, "mixamorig:Hips");
  EXPECT_EQ(d.joints[1].name, "Left Up.Leg 001");
  EXPECT_EQ(d.joints[2].name,
            "H\xC3\xBC"
            "fte_\xE8\x85\xB0");
  EXPECT_EQ(d.joints[2].parent, 0);
}

TEST(BvhRead, EndSiteNamesGiveWayToRealJoints) {
  // A real joint "a_end" keeps its name; the End Site of a (read first) becomes "a_end2", and
  // a second End Site of the same joint gets the next number.
  const std::string t =
      "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nEnd Site\n{\nOFFSET 0 1 0\n}\nEnd Site\n{\n"
      "OFFSET 0 2 0\n}\nJOINT a_end\n{\nOFFSET 1 0 0\n}\n}\nMOTION\nFrames: 0\nFrame Time: 1\n";
  const BvhDocument d = ReadBvhString(t);
  ASSERT_EQ(d.joints.size(), 4u);
  EXPECT_EQ(d.joints[1].name, "a_end2");
  EXPECT_EQ(d.joints[2].name, "a_end3");
  EXPECT_EQ(d.joints[3].name, "a_end");
  EXPECT_FALSE(d.joints[3].is_end_site);
}

TEST(BvhRead, SeveralRoots) {
  const std::string t =
      "HIERARCHY\nROOT a\n{\nOFFSET 1 0 0\nCHANNELS 1 Xposition\n}\n"
      "ROOT b\n{\nOFFSET 0 1 0\nCHANNELS 1 Yrotation\nJOINT c\n{\nOFFSET 0 0 1\nCHANNELS 0\n}\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.1\n7 8\n";
  const BvhDocument d = ReadBvhString(t);
  ASSERT_EQ(d.joints.size(), 3u);
  EXPECT_EQ(d.joints[1].parent, -1);
  EXPECT_EQ(d.joints[2].parent, 1);
  EXPECT_EQ(d.joints[1].first_channel, 1);
  EXPECT_EQ(d.value(0, 1), 8.0);
}

TEST(BvhRead, ChannelsZeroToSixInAnyOrderPerJoint) {
  const std::string t =
      "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 0\n"
      "JOINT a\n{\nOFFSET 0 0 0\nCHANNELS 2 Yrotation Zposition\n"
      "JOINT b\n{\nOFFSET 0 0 0\nCHANNELS 6 Zrotation Yposition Xrotation Xposition Yrotation "
      "Zposition\n}\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n1 2 3 4 5 6 7 8\n";
  const BvhDocument d = ReadBvhString(t);
  EXPECT_EQ(d.joints[0].channels.size(), 0u);
  EXPECT_EQ(d.joints[1].channels, (std::vector<Channel>{Channel::Yrotation, Channel::Zposition}));
  EXPECT_EQ(d.joints[2].first_channel, 2);
  EXPECT_EQ(d.joints[2].channels[1], Channel::Yposition);
  EXPECT_EQ(d.num_channels, 8);
}

TEST(BvhRead, ZeroFramesWarnOrFailWhereFramesAreNeeded) {
  // A hierarchy without motion reads, with a warning at the Frames: line...
  const std::string t = WithMotion("MOTION\nFrames: 0\nFrame Time: 0.1\n");
  mocap::Warnings w;
  mocap::BvhReadOptions o;
  o.warnings = &w;
  EXPECT_EQ(ReadBvhString(t, "t.bvh", o).num_frames, 0);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].line, 17u);
  EXPECT_NE(w[0].message.find("no frames"), std::string::npos) << w[0].ToString();
  // ... and is a located error for a caller that needs frames, also when truncation is allowed
  // and no complete row came.
  o.require_frames = true;
  ExpectError(t, 17, 9, "no frames (Frames: 0)", o);
  o.allow_truncated = true;
  ExpectError(WithMotion("MOTION\nFrames: 3\nFrame Time: 0.1\n1 2 3"), 17, 9,
              "no frames (no complete motion row)", o);
  EXPECT_EQ(ReadBvhString(kSmall, "t.bvh", o).num_frames, 2);
}

TEST(BvhReadError, FrameTimeMustGiveAFrameRate) {
  // Not positive, not finite, or more than 10,000 fps: refused at the frame time.
  for (const char* ft :
       {"0", "-0", "0.0", "1e-320", "-0.1", "0.00009", "inf", "nan", "-inf", "1e7", "1e999"}) {
    SCOPED_TRACE(ft);
    ExpectError(WithMotion(std::string("MOTION\nFrames: 0\nFrame Time: ") + ft + "\n"), 18, 13,
                "frame time");
  }
  // The bounds themselves are fine: 10,000 fps, and a frame every 1e6 s.
  for (const char* ft : {"0.0001", "1e-4", "1000000", ".0083333"}) {
    SCOPED_TRACE(ft);
    EXPECT_EQ(ReadBvhString(WithMotion(std::string("MOTION\nFrames: 2\nFrame Time: ") + ft + "\n" +
                                       "1 2 3 0 0 0 0 0 0\n4 5 6 10 20 30 40 50 60\n"))
                  .num_frames,
              2);
  }
}

TEST(BvhReadError, ValuesBeyondTheBound) {
  // OFFSETs and channel values beyond kBvhMaxValue (1e6) in magnitude are refused where they
  // are written, on the fast path (plain decimals) and the slow one (exponents) alike.
  std::string t = kSmall;
  t.replace(t.find("OFFSET 0 10 0"), 13, "OFFSET 0 1e308 0");
  ExpectError(t, 8, 14, "OFFSET value '1e308' is beyond the bound");
  t = kSmall;
  t.replace(t.find("OFFSET 1 2 3"), 12, "OFFSET 1 2 -1000000.5");
  ExpectError(t, 4, 14, "beyond the bound");
  const std::string h = "MOTION\nFrames: 2\nFrame Time: 0.1\n1 2 3 0 0 0 0 0 0\n";
  ExpectError(WithMotion(h + "4 5 6 10 20 12345678 40 50 60\n"), 20, 13,
              "motion row 2: value '12345678' is beyond the bound");
  ExpectError(WithMotion(h + "4 5 6 10 20 30 40 50 -1.5e6\n"), 20, 22,
              "motion row 2: value '-1.5e6' is beyond the bound");
  ExpectError(WithMotion(h + "9007199254740993 5 6 10 20 30 40 50 60\n"), 20, 1, "beyond");
  // The bound itself is read.
  const BvhDocument d = ReadBvhString(WithMotion(h + "4 5 6 10 20 30 40 1e6 -1000000\n"));
  EXPECT_EQ(d.value(1, 7), 1e6);
  EXPECT_EQ(d.value(1, 8), -1e6);
}

TEST(BvhReadError, JointNamesMustBeUtf8AndAreEscapedInMessages) {
  struct Case {
    const char* name;  // the bytes after "ROOT "
    std::size_t column;
    const char* what;
  };
  const Case cases[] = {
      {"Hips\xFF", 10, "joint name 'Hips\\xFF' is not valid UTF-8"},  // Latin-1 byte
      {"H\xFC"
       "fte",
       7, "'H\\xFCfte' is not valid UTF-8"},
      {"a\xC0\xAF", 7, "'a\\xC0\\xAF' is not valid UTF-8"},           // overlong '/'
      {"a\xED\xA0\x80", 7, "'a\\xED\\xA0\\x80' is not valid UTF-8"},  // a surrogate
      {"a\xE2\x82", 7, "is not valid UTF-8"},                         // cut short
      {"Hi\x01ps", 8, "'Hi\\x01ps' holds a control character"},
      {"Hi\x1B[31mps", 8, "'Hi\\x1B[31mps' holds a control character"},  // terminal escape
      {"a\xC2\x9B", 7, "holds a control character"},                     // C1 CSI
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    std::string t = kSmall;
    t.replace(t.find("ROOT Hips"), 9, std::string("ROOT ") + c.name);
    ExpectError(t, 2, c.column, c.what);
    try {
      ReadBvhString(t, "t.bvh");
    } catch (const ParseError& e) {
      for (const char ch : std::string(e.what())) {
        const auto b = static_cast<unsigned char>(ch);
        EXPECT_TRUE(b >= 0x20 && b < 0x7F)
            << "raw byte " << static_cast<int>(b) << " in " << e.what();
      }
    }
  }
}

TEST(BvhReadError, OtherFormatsAreNamed) {
  const std::pair<std::string, std::string> files[] = {
      {std::string("glTF\x02\0\0\0\x10\x02\0\0JSON{\"asset\"", 20), "glTF binary"},
      {"{\n  \"asset\": {\"version\": \"2.0\"}\n}\n", "glTF JSON"},
      {"\x89PNG\r\n\x1A\n", "a PNG image"},
      {std::string("\x93NUMPY\x01\0v\0{'descr'", 18), "a NumPy array"},
      {"PK\x03\x04\x14\0", "a ZIP archive"},
      {"Kaydara FBX Binary  \0", "FBX binary"},
      {"\x1F\x8B\x08\0", "gzip-compressed data"},
      {std::string("\x01\x02\x03\x04\0\x05", 6), "binary data"},
  };
  for (const auto& [text, kind] : files) {
    SCOPED_TRACE(kind);
    ExpectError(text, 1, 1, "not a BVH file (it looks like " + kind + ")");
  }
  // Text that is simply not BVH keeps the message that quotes it, control bytes escaped.
  ExpectError("ROOT a\n", 1, 1, "expected HIERARCHY, found 'ROOT'");
  ExpectError("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: \x7F\x01\n", 8, 9,
              "found '\\x7F\\x01'");
}

TEST(BvhRead, FromStreamAndFile) {
  std::istringstream in(kSmall);
  EXPECT_EQ(mocap::ReadBvhStream(in).num_frames, 2);
  const std::string dir = mocap_test::TempDir("bvh_read");
  mocap::WriteBvhFile(ReadBvhString(kSmall), dir + "/a.bvh");
  EXPECT_EQ(mocap::ReadBvhFile(dir + "/a.bvh").num_frames, 2);
  EXPECT_THROW(mocap::ReadBvhFile(dir + "/missing.bvh"), mocap::IoError);
}

// ---- bad input, one test each ----

const std::string kRows = "1 2 3 0 0 0 0 0 0\n4 5 6 10 20 30 40 50 60\n";

TEST(BvhReadError, TruncatedMotion) {
  // Declares 3 frames and holds 2: the error is at the end of input.
  ExpectError(WithMotion("MOTION\nFrames: 3\nFrame Time: 0.1\n" + kRows), 21, 1,
              "truncated motion");
}

TEST(BvhReadError, TruncatedMotionAcceptedWithWarning) {
  mocap::Warnings w;
  mocap::BvhReadOptions o;
  o.allow_truncated = true;
  o.warnings = &w;
  const BvhDocument d =
      ReadBvhString(WithMotion("MOTION\nFrames: 3\nFrame Time: 0.1\n" + kRows), "t.bvh", o);
  EXPECT_EQ(d.num_frames, 2);
  EXPECT_EQ(d.values.size(), 18u);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].message.find("truncated"), std::string::npos);
}

TEST(BvhReadError, TruncatedInsideARow) {
  const std::string t = WithMotion("MOTION\nFrames: 3\nFrame Time: 0.1\n" + kRows + "7 8 9");
  ExpectError(t, 21, 6, "truncated motion");
  mocap::Warnings w;
  mocap::BvhReadOptions o;
  o.allow_truncated = true;
  o.warnings = &w;
  const BvhDocument d = ReadBvhString(t, "t.bvh", o);
  EXPECT_EQ(d.num_frames, 2);  // the partial row is dropped
  EXPECT_EQ(w.size(), 2u);
}

TEST(BvhReadError, ExtraRowsWarn) {
  mocap::Warnings w;
  mocap::BvhReadOptions o;
  o.warnings = &w;
  const BvhDocument d =
      ReadBvhString(WithMotion("MOTION\nFrames: 1\nFrame Time: 0.1\n" + kRows), "t.bvh", o);
  EXPECT_EQ(d.num_frames, 1);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].line, 20u);
  EXPECT_NE(w[0].message.find("1 line(s) after the 1 frames"), std::string::npos);
}

TEST(BvhReadError, TooFewValuesOnARow) {
  ExpectError(WithMotion("MOTION\nFrames: 2\nFrame Time: 0.1\n1 2 3\n4 5 6 7 8 9 1 2 3\n"), 19, 6,
              "too few values");
}

TEST(BvhReadError, TooManyValuesOnARow) {
  ExpectError(WithMotion("MOTION\nFrames: 1\nFrame Time: 0.1\n1 2 3 0 0 0 0 0 0 9\n"), 19, 19,
              "too many values");
}

TEST(BvhReadError, NotANumber) {
  ExpectError(WithMotion("MOTION\nFrames: 1\nFrame Time: 0.1\n1 2 abc 0 0 0 0 0 0\n"), 19, 5,
              "expected a number, found 'abc'");
  ExpectError(WithMotion("MOTION\nFrames: 1\nFrame Time: 0.1\n1 2 1.5x 0 0 0 0 0 0\n"), 19, 5,
              "expected a number, found '1.5x'");
  ExpectError(WithMotion("MOTION\nFrames: 1\nFrame Time: 0.1\n1 2 3 4 5 6 7,5 8 9\n"), 19, 13,
              "expected a number");
}

TEST(BvhReadError, NanAndInfinity) {
  ExpectError(WithMotion("MOTION\nFrames: 1\nFrame Time: 0.1\n1 2 nan 0 0 0 0 0 0\n"), 19, 5,
              "finite");
  ExpectError(WithMotion("MOTION\nFrames: 1\nFrame Time: 0.1\n1 2 3 -inf 0 0 0 0 0\n"), 19, 7,
              "finite");
  ExpectError(WithMotion("MOTION\nFrames: 1\nFrame Time: 0.1\n1 2 3 0 1e999 0 0 0 0\n"), 19, 9, "");
  std::string t = kSmall;
  t.replace(t.find("OFFSET 1 2 3"), 12, "OFFSET 1 nan 3");
  ExpectError(t, 4, 12, "finite");
}

TEST(BvhReadError, MissingClosingBraceAtEnd) {
  ExpectError("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n", 6, 1, "missing '}'");
}

TEST(BvhReadError, MissingClosingBraceBeforeMotion) {
  ExpectError("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\nMOTION\nFrames: 0\n", 6, 1,
              "missing '}'");
}

TEST(BvhReadError, MissingOpeningBrace) {
  ExpectError("HIERARCHY\nROOT a\nOFFSET 0 0 0\n", 3, 1, "expected '{'");
}

TEST(BvhReadError, MissingMotion) {
  std::string t = kSmall;
  ExpectError(t.substr(0, t.find("MOTION")), 16, 1, "missing MOTION");
}

TEST(BvhReadError, MissingFramesLabel) {
  ExpectError(WithMotion("MOTION\nFrame Time: 0.1\n"), 17, 1, "expected 'Frames:'");
}

TEST(BvhReadError, DuplicateJointNames) {
  std::string t = kSmall;
  t.replace(t.find("JOINT Spine"), 11, "JOINT Hips");
  ExpectError(t, 6, 9, "duplicate joint name 'Hips'");
}

TEST(BvhReadError, AbsurdFrameCountNeverAllocatesIt) {
  // 2e9 frames of 9 channels would be 144 GB; the input holds two rows.
  const std::string t = WithMotion("MOTION\nFrames: 2000000000\nFrame Time: 0.1\n" + kRows);
  ExpectError(t, 21, 1, "truncated motion");
  mocap::BvhReadOptions o;
  o.allow_truncated = true;
  EXPECT_EQ(ReadBvhString(t, "t.bvh", o).num_frames, 2);
  ExpectError(WithMotion("MOTION\nFrames: 1e30\nFrame Time: 0.1\n"), 17, 9, "absurd frame count");
  ExpectError(WithMotion("MOTION\nFrames: -1\nFrame Time: 0.1\n"), 17, 9, "frame count");
  ExpectError(WithMotion("MOTION\nFrames: 2.5\nFrame Time: 0.1\n"), 17, 9, "frame count");
}

TEST(BvhReadError, AbsurdFrameCountWithoutChannels) {
  // No channels: rows are empty lines, and Frames: cannot claim more lines than follow.
  const std::string h = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\n";
  ExpectError(h + "Frames: 2000000000\nFrame Time: 0.1\n\n", 9, 16, "truncated motion");
  EXPECT_EQ(ReadBvhString(h + "Frames: 2\nFrame Time: 0.1\n\n\n").num_frames, 2);
}

TEST(BvhReadError, NegativeFrameTime) {
  ExpectError(WithMotion("MOTION\nFrames: 0\nFrame Time: -0.1\n"), 18, 13, "frame time");
}

TEST(BvhReadError, BadChannelCount) {
  std::string t = kSmall;
  t.replace(t.find("CHANNELS 6"), 10, "CHANNELS 7");
  ExpectError(t, 5, 12, "channel count (0 to 6)");
}

TEST(BvhReadError, FewerChannelNamesThanCount) {
  std::string t = kSmall;
  t.replace(t.find("CHANNELS 3 Zrotation Xrotation Yrotation"), 40,
            "CHANNELS 3 Zrotation Xrotation");
  ExpectError(t, 9, 35, "expected a channel name");
}

TEST(BvhReadError, UnknownAndRepeatedChannel) {
  std::string t = kSmall;
  t.replace(t.find("Zrotation Xrotation Yrotation\n    End"), 9, "Wrotation");
  ExpectError(t, 9, 16, "expected a channel name");
  t = kSmall;
  t.replace(t.find("Zrotation Xrotation Yrotation\n    End"), 9, "Xrotation");
  ExpectError(t, 9, 26, "listed twice");
}

TEST(BvhReadError, NestingDepthIsBounded) {
  std::string t = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\n";
  for (int k = 1; k <= 5000; ++k) t += "JOINT j" + std::to_string(k) + "\n{\nOFFSET 0 0 0\n";
  ExpectError(t, 2 + 3 * 1024, 1, "nested deeper than 1024");
}

TEST(BvhReadError, MissingHierarchyAndEmptyInput) {
  ExpectError("ROOT a\n", 1, 1, "expected HIERARCHY");
  ExpectError("", 1, 1, "expected HIERARCHY");
  ExpectError("HIERARCHY\nMOTION\n", 2, 1, "expected ROOT");
}

TEST(BvhReadError, MissingOffset) {
  ExpectError("HIERARCHY\nROOT a\n{\nCHANNELS 0\n}\n", 5, 1, "expected OFFSET");
}

TEST(BvhReadError, UnexpectedKeyword) {
  ExpectError("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANELS 0\n}\n", 5, 1,
              "expected OFFSET, CHANNELS, JOINT, End Site or '}'");
}

TEST(BvhReadError, ChannelsInEndSite) {
  ExpectError("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nEnd Site\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\n}\n",
              8, 1, "cannot have CHANNELS");
}

}  // namespace
