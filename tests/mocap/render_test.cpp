// Stick-figure filmstrips: layout, colours, contacts, PNG output, and the CLI.
#include <filesystem>
#include <fstream>
#include <string>

#include "mocap/canonical.h"
#include "mocap/error.h"
#include "mocap/render.h"
#include "mocap/synth.h"
#include "support/test_support.h"

namespace {

int CountColour(const mocap::Image& img, int r, int g, int b, int tol) {
  int n = 0;
  for (std::size_t i = 0; i + 2 < img.rgb.size(); i += 3)
    if (std::abs(img.rgb[i] - r) <= tol && std::abs(img.rgb[i + 1] - g) <= tol &&
        std::abs(img.rgb[i + 2] - b) <= tol)
      ++n;
  return n;
}

TEST(Render, FilmstripLayoutColoursAndContacts) {
  const mocap::Skeleton sk = mocap::Mocap21Skeleton();
  const mocap::SynthClip walk = mocap::SynthesizeClip("walk", "proud", 1);
  mocap::RenderOptions o;
  o.frames = 5;
  o.panel_height = 100;
  const mocap::Image one = mocap::RenderFilmstrip(sk, walk.motion, o);
  // 5 panels of 0.6 x 100 px, two views and a caption line.
  EXPECT_EQ(one.width, 5 * 60);
  EXPECT_GT(one.height, 200);
  EXPECT_LT(one.height, 240);
  EXPECT_EQ(one.rgb.size(), static_cast<std::size_t>(one.width) * one.height * 3);
  EXPECT_GT(CountColour(one, 40, 90, 200, 30), 100);  // left limbs
  EXPECT_GT(CountColour(one, 205, 50, 45, 30), 100);  // right limbs
  EXPECT_GT(CountColour(one, 20, 170, 60, 30), 10);   // foot contacts
  // Rows stack; a label widens the strip.
  const mocap::SynthClip sad = mocap::SynthesizeClip("walk", "sad", 1);
  const mocap::Image two =
      mocap::RenderFilmstrip({{&sk, &walk.motion, "proud"}, {&sk, &sad.motion, "sad"}}, o);
  const int header = 16;  // at this panel height, one header strip above every row
  EXPECT_EQ(two.height - header, 2 * (one.height - header));
  EXPECT_GT(two.width, one.width);
  // The header holds the colour key: a blue and a red swatch and a green contact dot.
  mocap::Image top = one;
  top.height = header;
  top.rgb.resize(static_cast<std::size_t>(one.width) * header * 3);
  EXPECT_GT(CountColour(top, 40, 90, 200, 30), 10);
  EXPECT_GT(CountColour(top, 205, 50, 45, 30), 10);
  EXPECT_GT(CountColour(top, 20, 170, 60, 30), 10);
  // A title is drawn in the text colour at the left of the header; no title, no text there.
  const auto dark_left = [&](const mocap::Image& im) {
    int n = 0;
    for (int y = 0; y < header; ++y)
      for (int x = 0; x < 60; ++x) {
        const std::size_t i = (static_cast<std::size_t>(y) * im.width + x) * 3;
        n += im.rgb[i] < 80 && im.rgb[i + 1] < 80 && im.rgb[i + 2] < 80;
      }
    return n;
  };
  EXPECT_EQ(dark_left(one), 0);
  o.title = "walk";
  EXPECT_GT(dark_left(mocap::RenderFilmstrip(sk, walk.motion, o)), 10);
  o.title.clear();
  // Any units: the same motion in centimetres draws the same picture.
  mocap::Skeleton cm = sk;
  for (auto& v : cm.offsets) v *= 100;
  mocap::Motion mcm = walk.motion;
  for (auto& t : mcm.translations) t *= 100;
  const mocap::Image scaled = mocap::RenderFilmstrip(cm, mcm, o);
  ASSERT_EQ(scaled.rgb.size(), one.rgb.size());
  int differ = 0;
  for (std::size_t i = 0; i < one.rgb.size(); ++i) differ += one.rgb[i] != scaled.rgb[i];
  EXPECT_LT(differ, static_cast<int>(one.rgb.size() / 1000));
}

TEST(Render, PngAndBadInput) {
  const mocap::Skeleton sk = mocap::Mocap21Skeleton();
  const mocap::SynthClip c = mocap::SynthesizeClip("wave", "angry", 1);
  const std::string dir = mocap_test::TempDir("render");
  mocap::WritePng(dir + "/w.png", mocap::RenderFilmstrip(sk, c.motion));
  std::ifstream in(dir + "/w.png", std::ios::binary);
  std::string head(8, '\0');
  in.read(&head[0], 8);
  EXPECT_EQ(head, "\x89PNG\r\n\x1a\n");
  mocap::RenderOptions o;
  o.frames = 0;
  EXPECT_THROW(mocap::RenderFilmstrip(sk, c.motion, o), mocap::UsageError);
  EXPECT_THROW(mocap::RenderFilmstrip(std::vector<mocap::RenderRow>{}), mocap::UsageError);
  mocap::Motion wrong = c.motion;
  wrong.num_joints = 3;
  EXPECT_THROW(mocap::RenderFilmstrip(sk, wrong), mocap::UsageError);
}

TEST(Render, CliSynthThenRender) {
  const std::string bin = mocap_test::MocapBinary();
  const std::string dir = mocap_test::TempDir("render-cli");
  std::string out;
  ASSERT_EQ(mocap_test::Run(bin + " synth -o " + dir +
                                "/s --takes 1 --length 45 --contents walk"
                                " --styles sad proud",
                            &out),
            0)
      << out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/s/synth_walk_sad_001.bvh"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/s/synth_walk_proud_001.bvh"));
  ASSERT_EQ(mocap_test::Run(bin + " render " + dir + "/s/synth_walk_sad_001.bvh " + dir +
                                "/s/synth_walk_proud_001.bvh -o " + dir + "/r.png --figures 4",
                            &out),
            0)
      << out;
  EXPECT_GT(std::filesystem::file_size(dir + "/r.png"), 1000u);
  EXPECT_EQ(mocap_test::Run(bin + " render /no/such.bvh -o " + dir + "/x.png", &out), 1);
  EXPECT_EQ(mocap_test::Run(bin + " synth -o " + dir + "/t --styles happy", &out), 2);
}

}  // namespace
