// Shared by `mocap train` and `mocap tune`: a run's chosen transfer (style::TransferRecipe) as
// JSON and as one line for people.
#pragma once

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "style/options.h"

namespace mocap_cli {

inline nlohmann::ordered_json RecipeJson(const style::TransferRecipe& r) {
  auto num = [](double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json();
  };
  nlohmann::ordered_json j = {{"mode", r.mode},
                              {"strength", r.strength},
                              {"chosen", r.chosen},
                              {"basis", r.basis},
                              {"pairs", r.pairs},
                              {"judge_style_true", r.judge_style_true},
                              {"judge_content_true", r.judge_content_true},
                              {"style_hit", r.style_hit},
                              {"content_kept", r.content_kept},
                              {"activity_kept", num(r.activity_kept)},
                              {"skating_ratio", num(r.skating_ratio)}};
  auto& c = j["candidates"] = nlohmann::ordered_json::array();
  for (const auto& k : r.candidates)
    c.push_back({{"mode", k.mode},
                 {"strength", k.strength},
                 {"style_hit", k.style_hit},
                 {"content_kept", k.content_kept},
                 {"activity_kept", num(k.activity_kept)},
                 {"skating_ratio", num(k.skating_ratio)},
                 {"score", k.score}});
  return j;
}

inline std::string RecipeLine(const style::TransferRecipe& r) {
  auto f = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return std::string(b);
  };
  std::string s = "default transfer (chosen on " + std::to_string(r.pairs) + " validation " +
                  (r.basis == "clips" ? "clip" : "window") + " pairs): " + r.mode +
                  " at strength " + f(r.strength) + "; the judges read the target style " +
                  f(r.style_hit) + " (true " + f(r.judge_style_true) + ") and keep the activity " +
                  f(r.content_kept) + " (true " + f(r.judge_content_true) + ")";
  if (std::isfinite(r.activity_kept)) s += "; the kinematic reading keeps it " + f(r.activity_kept);
  if (std::isfinite(r.skating_ratio))
    s += "; foot skating " + f(r.skating_ratio) + "x the content's";
  return s;
}

}  // namespace mocap_cli
