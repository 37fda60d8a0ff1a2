// Shared by `mocap train` and `mocap tune`: a run's chosen transfer (style::TransferRecipe) as
// JSON (the run's own form) and as one line for people.
#pragma once

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "style/options.h"

namespace mocap_cli {

// The recipe as the run keeps it (style::TransferRecipeJson).
inline nlohmann::ordered_json RecipeJson(const style::TransferRecipe& r) {
  return nlohmann::ordered_json::parse(style::TransferRecipeJson(r));
}

inline std::string RecipeLine(const style::TransferRecipe& r) {
  auto f = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return std::string(b);
  };
  std::string s = "default transfer (chosen on " + std::to_string(r.pairs) + " validation " +
                  (r.basis == "clips" ? "clip" : "window") + " pairs): " + r.mode +
                  " at strength " + f(r.strength) + (r.tempo ? " with the style's tempo" : "") +
                  "; the judges read the target style " + f(r.style_hit) + " (true " +
                  f(r.judge_style_true) + ") and keep the activity " + f(r.content_kept) +
                  " (true " + f(r.judge_content_true) + ")";
  if (std::isfinite(r.activity_kept)) s += "; the kinematic reading keeps it " + f(r.activity_kept);
  if (std::isfinite(r.skating_ratio))
    s += "; foot skating " + f(r.skating_ratio) + "x the content's";
  return s;
}

}  // namespace mocap_cli
