// mocap::ParseError's "file:line:col: message" and Warning's text, as every command prints them.
#include "mocap/error.h"

#include <gtest/gtest.h>

namespace {

TEST(ParseError, WhatNamesFileLineAndColumn) {
  const mocap::ParseError e("walk.bvh", 12, 7, "expected a number");
  EXPECT_STREQ(e.what(), "walk.bvh:12:7: expected a number");
  EXPECT_EQ(e.source(), "walk.bvh");
  EXPECT_EQ(e.line(), 12u);
  EXPECT_EQ(e.column(), 7u);
  EXPECT_EQ(e.message(), "expected a number");
  // Without a column, without a line (a whole-file fault), and without a name.
  EXPECT_STREQ(mocap::ParseError("a.bvh", 3, 0, "m").what(), "a.bvh:3: m");
  EXPECT_STREQ(mocap::ParseError("manifest.json", 0, 0, "m").what(), "manifest.json: m");
  EXPECT_STREQ(mocap::ParseError("", 1, 2, "m").what(), "<input>:1:2: m");
}

TEST(ParseError, EveryKindIsAnError) {
  // The CLI maps UsageError to exit 2 and every other Error to 1: each must be catchable as one.
  EXPECT_THROW(throw mocap::ParseError("f", 1, 1, "m"), mocap::Error);
  EXPECT_THROW(throw mocap::IoError("f: cannot open"), mocap::Error);
  EXPECT_THROW(throw mocap::UsageError("--x"), mocap::Error);
  try {
    throw mocap::IoError("f: cannot open");
  } catch (const mocap::UsageError&) {
    ADD_FAILURE() << "an IoError is not a usage error";
  } catch (const mocap::Error&) {
  }
}

TEST(Warning, ReadsAsAWarningAtItsLine) {
  EXPECT_EQ((mocap::Warning{"walk.bvh", 40, "Frames: says 10, found 9"}).ToString(),
            "walk.bvh:40: warning: Frames: says 10, found 9");
  EXPECT_EQ((mocap::Warning{"walk.bvh", 0, "no frames"}).ToString(),
            "walk.bvh: warning: no frames");
}

}  // namespace
