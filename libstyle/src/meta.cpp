// Checkpoint metadata as JSON.
#include "meta.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "mocap/error.h"

namespace style {

namespace {

// A run's transfer choice as meta.json keeps it; NaN (not measured) is written as null.
nlohmann::json RecipeToJson(const TransferRecipe& r) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::json j = {{"mode", r.mode},
                      {"strength", r.strength},
                      {"tempo", r.tempo},
                      {"chosen", r.chosen},
                      {"basis", r.basis},
                      {"judge_style_true", r.judge_style_true},
                      {"judge_content_true", r.judge_content_true},
                      {"style_hit", r.style_hit},
                      {"content_kept", r.content_kept},
                      {"activity_kept", num(r.activity_kept)},
                      {"skating_ratio", num(r.skating_ratio)},
                      {"pairs", r.pairs}};
  auto& cands = j["candidates"] = nlohmann::json::array();
  for (const auto& c : r.candidates)
    cands.push_back({{"mode", c.mode},
                     {"strength", c.strength},
                     {"style_hit", c.style_hit},
                     {"content_kept", c.content_kept},
                     {"activity_kept", num(c.activity_kept)},
                     {"skating_ratio", num(c.skating_ratio)},
                     {"score", c.score}});
  return j;
}

}  // namespace

std::string TransferRecipeJson(const TransferRecipe& r) { return RecipeToJson(r).dump(); }

std::string ToJson(const RunMeta& m) {
  nlohmann::json j;
  j["format"] = kCheckpointFormat;
  j["version"] = kCheckpointVersion;
  const auto& o = m.model;
  j["model"] = {{"kind", ToString(o.kind)},
                {"cell", ToString(o.cell)},
                {"layers", o.layers},
                {"hidden", o.hidden},
                {"code", o.code},
                {"style_code", o.style_code},
                {"condition_every_layer", o.condition_every_layer},
                {"prior_hidden", o.prior_hidden},
                {"style_hidden", o.style_hidden},
                {"w_rec", o.w_rec},
                {"w_velocity", o.w_velocity},
                {"w_prior", o.w_prior},
                {"w_style_adv", o.w_style_adv},
                {"w_style_cls", o.w_style_cls},
                {"w_cycle", o.w_cycle},
                {"w_content_adv", o.w_content_adv},
                {"w_content_cls", o.w_content_cls},
                {"w_content_judge", o.w_content_judge},
                {"w_content_kin", o.w_content_kin},
                {"w_realism", o.w_realism},
                {"w_ground", o.w_ground},
                {"w_cell", o.w_cell},
                {"cell_parts", o.cell_parts},
                {"cell_course", o.cell_course},
                {"cycle_residual", o.cycle_residual},
                {"content_norm", o.content_norm},
                {"film_content", o.film_content},
                {"film_time", o.film_time},
                {"target", o.target}};
  const auto& t = m.train;
  j["train"] = {{"epochs", t.epochs},
                {"batch", t.batch},
                {"lr", t.lr},
                {"seed", t.seed},
                {"threads", t.threads},
                {"time_budget_min", t.time_budget_min},
                {"patience", t.patience},
                {"max_steps", t.max_steps},
                {"lr_late", t.lr_late},
                {"lr_late_at", t.lr_late_at},
                {"select_transfer", t.select_transfer},
                {"select_modes", t.select_modes},
                {"select_tempo", t.select_tempo},
                {"balance", t.balance}};
  j["transfer"] = RecipeToJson(m.transfer);
  j["shape"] = {{"dims", m.shape.dims},
                {"window", m.shape.window},
                {"styles", m.shape.styles},
                {"contents", m.shape.contents}};
  j["data_dir"] = m.data_dir;
  if (!m.init_from.empty()) j["init_from"] = m.init_from;
  j["layout"] = std::string(mocap::LayoutName(m.layout));
  j["layout_version"] = m.layout_version;
  j["fps"] = m.fps;
  j["stride"] = m.stride;
  j["labels"] = {{"content", m.content_names}, {"style", m.style_names}};
  j["stats"] = {{"kind", m.normalizer.kind}, {"a", m.normalizer.a}, {"b", m.normalizer.b}};
  j["position"] = {{"epoch", m.epoch},
                   {"step_in_epoch", m.step_in_epoch},
                   {"global_step", m.global_step},
                   {"best_val", m.best_val == std::numeric_limits<double>::infinity()
                                    ? nlohmann::json(nullptr)
                                    : nlohmann::json(m.best_val)},
                   {"best_epoch", m.best_epoch},
                   {"bad_epochs", m.bad_epochs},
                   {"elapsed_s", m.elapsed_s},
                   {"stop_reason", m.stop_reason}};
  return j.dump(1);
}

RunMeta RunMetaFromJson(const std::string& text, const std::string& source) {
  RunMeta m;
  try {
    const auto j = nlohmann::json::parse(text);
    if (j.value("format", std::string()) != kCheckpointFormat)
      throw mocap::Error(source + ": not a mocap-style checkpoint");
    if (j.value("version", 0) != kCheckpointVersion)
      throw mocap::Error(source + ": checkpoint version " + std::to_string(j.value("version", 0)) +
                         " is not supported (expected " + std::to_string(kCheckpointVersion) + ")");
    const auto& o = j.at("model");
    m.model.kind = ParseModelKind(o.at("kind").get<std::string>());
    m.model.cell = ParseCellType(o.at("cell").get<std::string>());
    m.model.layers = o.at("layers").get<int>();
    m.model.hidden = o.at("hidden").get<int>();
    m.model.code = o.at("code").get<int>();
    m.model.style_code = o.at("style_code").get<int>();
    m.model.condition_every_layer = o.at("condition_every_layer").get<bool>();
    m.model.prior_hidden = o.at("prior_hidden").get<std::vector<int>>();
    m.model.style_hidden = o.at("style_hidden").get<std::vector<int>>();
    m.model.w_rec = o.at("w_rec").get<double>();
    m.model.w_velocity = o.at("w_velocity").get<double>();
    m.model.w_prior = o.at("w_prior").get<double>();
    m.model.w_style_adv = o.at("w_style_adv").get<double>();
    m.model.w_style_cls = o.at("w_style_cls").get<double>();
    m.model.w_cycle = o.value("w_cycle", 0.0);  // absent in checkpoints before it existed
    m.model.w_content_adv = o.value("w_content_adv", 0.0);
    m.model.w_content_cls = o.value("w_content_cls", 0.0);
    m.model.w_content_judge = o.value("w_content_judge", 0.0);
    m.model.w_content_kin = o.value("w_content_kin", 0.0);
    m.model.w_realism = o.value("w_realism", 0.0);
    m.model.w_ground = o.value("w_ground", 0.0);
    m.model.w_cell = o.value("w_cell", 0.0);
    m.model.cell_parts = o.value("cell_parts", 1);
    m.model.cell_course = o.value("cell_course", 0);
    m.model.cycle_residual = o.value("cycle_residual", false);
    m.model.content_norm = o.value("content_norm", std::string("instance"));
    m.model.film_content = o.value("film_content", false);
    m.model.film_time = o.value("film_time", false);
    m.model.target = o.at("target").get<std::string>();
    const auto& t = j.at("train");
    m.train.epochs = t.at("epochs").get<int>();
    m.train.batch = t.at("batch").get<int>();
    m.train.lr = t.at("lr").get<double>();
    m.train.seed = t.at("seed").get<std::uint64_t>();
    m.train.threads = t.at("threads").get<int>();
    m.train.time_budget_min = t.at("time_budget_min").get<double>();
    m.train.patience = t.at("patience").get<int>();
    m.train.max_steps = t.at("max_steps").get<std::int64_t>();
    m.train.lr_late = t.value("lr_late", 1.0);  // absent before the transfer recipe
    m.train.lr_late_at = t.value("lr_late_at", 0.6);
    m.train.select_transfer = t.value("select_transfer", false);
    m.train.select_modes = t.value("select_modes", std::string("both"));  // absent before it
    m.train.select_tempo = t.value("select_tempo", false);                // absent before it
    m.train.balance = t.value("balance", std::string("none"));            // absent before balancing
    if (j.contains("transfer")) {
      const auto& r = j.at("transfer");
      m.transfer.mode = r.at("mode").get<std::string>();
      m.transfer.strength = r.at("strength").get<double>();
      m.transfer.tempo = r.value("tempo", false);  // absent before the style's tempo
      m.transfer.chosen = r.at("chosen").get<bool>();
      m.transfer.judge_style_true = r.value("judge_style_true", 0.0);
      m.transfer.judge_content_true = r.value("judge_content_true", 0.0);
      m.transfer.style_hit = r.value("style_hit", 0.0);
      m.transfer.content_kept = r.value("content_kept", 0.0);
      m.transfer.pairs = r.value("pairs", std::int64_t{0});
      // Fields added with the whole-clip choice; a number, or null for "not measured".
      auto num = [](const nlohmann::json& from, const char* key) {
        return from.contains(key) && from.at(key).is_number() ? from.at(key).get<double>() : NAN;
      };
      m.transfer.basis = r.value("basis", std::string("windows"));
      m.transfer.activity_kept = num(r, "activity_kept");
      m.transfer.skating_ratio = num(r, "skating_ratio");
      if (r.contains("candidates"))
        for (const auto& c : r.at("candidates")) {
          TransferCandidate k;
          k.mode = c.at("mode").get<std::string>();
          k.strength = c.at("strength").get<double>();
          k.style_hit = num(c, "style_hit");
          k.content_kept = num(c, "content_kept");
          k.activity_kept = num(c, "activity_kept");
          k.skating_ratio = num(c, "skating_ratio");
          k.score = num(c, "score");
          m.transfer.candidates.push_back(k);
        }
      if (m.transfer.mode != "decode" && m.transfer.mode != "residual")
        throw mocap::Error(source + ": unknown transfer mode '" + m.transfer.mode + "'");
    }
    const auto& s = j.at("shape");
    m.shape.dims = s.at("dims").get<int>();
    m.shape.window = s.at("window").get<int>();
    m.shape.styles = s.at("styles").get<int>();
    m.shape.contents = s.at("contents").get<int>();
    m.data_dir = j.at("data_dir").get<std::string>();
    m.init_from = j.value("init_from", std::string());
    m.layout = mocap::ParseLayout(j.at("layout").get<std::string>());
    m.layout_version = j.at("layout_version").get<int>();
    m.fps = j.at("fps").get<double>();
    m.stride = j.at("stride").get<int>();
    m.content_names = j.at("labels").at("content").get<std::vector<std::string>>();
    m.style_names = j.at("labels").at("style").get<std::vector<std::string>>();
    m.normalizer.kind = j.at("stats").at("kind").get<std::string>();
    m.normalizer.a = j.at("stats").at("a").get<std::vector<float>>();
    m.normalizer.b = j.at("stats").at("b").get<std::vector<float>>();
    if (static_cast<int>(m.normalizer.a.size()) != m.shape.dims ||
        static_cast<int>(m.normalizer.b.size()) != m.shape.dims)
      throw mocap::Error(source + ": normalization statistics do not match dims");
    const auto& p = j.at("position");
    m.epoch = p.at("epoch").get<int>();
    m.step_in_epoch = p.at("step_in_epoch").get<std::int64_t>();
    m.global_step = p.at("global_step").get<std::int64_t>();
    if (!p.at("best_val").is_null()) m.best_val = p.at("best_val").get<double>();
    m.best_epoch = p.at("best_epoch").get<int>();
    m.bad_epochs = p.at("bad_epochs").get<int>();
    m.elapsed_s = p.at("elapsed_s").get<double>();
    m.stop_reason = p.at("stop_reason").get<std::string>();
    m.model.Validate();
  } catch (const nlohmann::json::exception& e) {
    throw mocap::Error(source + ": checkpoint metadata is damaged: " + e.what());
  } catch (const mocap::UsageError& e) {
    throw mocap::Error(source + ": checkpoint metadata is damaged: " + e.what());
  }
  return m;
}

}  // namespace style
