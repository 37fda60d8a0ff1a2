#include "mocap/windows.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include <time.h>

#include "mocap/bvh.h"
#include "mocap/error.h"
#include "mocap/io.h"
#include "mocap/npy.h"
#include "mocap/parallel.h"
#include "mocap/random.h"
#include "mocap/retarget.h"

namespace mocap {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool EndsWithNoCase(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && Lower(s.substr(s.size() - suffix.size())) == Lower(suffix);
}

bool AllDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::vector<std::string> SplitOn(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

// File name without folder and without a ".bvh" extension (any case).
std::string Stem(const std::string& path) {
  std::string name = fs::path(path).filename().string();
  if (EndsWithNoCase(name, ".bvh")) name.resize(name.size() - 4);
  return name;
}

// "{content}_{style}_{take}" on the part after a prefix: the last two fields are style and
// take, the rest (which may hold '_') the content.
bool ContentStyleTake(const std::string& rest, ClipLabels* out) {
  const std::vector<std::string> f = SplitOn(rest, '_');
  if (f.size() < 3) return false;
  std::string content = f[0];
  for (std::size_t i = 1; i + 2 < f.size(); ++i) content += "_" + f[i];
  const std::string& style = f[f.size() - 2];
  const std::string& take = f.back();
  if (content.empty() || style.empty() || take.empty()) return false;
  out->content = content;
  out->style = style;
  out->take = take;
  return true;
}

const std::vector<std::string>& EmilyaEmotions() {
  static const std::vector<std::string> v = {"Anger",      "Anxiety", "Joy",     "Neutral",
                                             "Panic Fear", "Pride",   "Sadness", "Shame"};
  return v;
}

// Emotion folder names compared without case, spaces, '_' or '-' ("Panic Fear" = "PanicFear").
std::string Squash(const std::string& s) {
  std::string out;
  for (char c : s)
    if (c != ' ' && c != '_' && c != '-')
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

const std::vector<std::string>& XiaStyles() {
  static const std::vector<std::string> v = {"angry", "childlike", "depressed", "neutral",
                                             "old",   "proud",     "sexy",      "strutting"};
  return v;
}

struct PatternToken {
  bool field = false;
  std::string text;  // literal text, or the field name
};

std::vector<PatternToken> ParsePattern(const std::string& pattern) {
  std::vector<PatternToken> tokens;
  std::size_t i = 0;
  bool any_label = false;
  while (i < pattern.size()) {
    if (pattern[i] == '{') {
      const std::size_t close = pattern.find('}', i);
      if (close == std::string::npos)
        throw UsageError("label pattern '" + pattern + "': '{' without '}'");
      const std::string name = pattern.substr(i + 1, close - i - 1);
      if (name != "content" && name != "style" && name != "take" && name != "actor" && name != "*")
        throw UsageError("label pattern '" + pattern + "': unknown field {" + name +
                         "} (want {content}, {style}, {take}, {actor}, {*})");
      if (name == "content" || name == "style") any_label = true;
      if (!tokens.empty() && tokens.back().field)
        throw UsageError("label pattern '" + pattern + "': two fields need text between them");
      tokens.push_back({true, name});
      i = close + 1;
    } else {
      if (pattern[i] == '}') throw UsageError("label pattern '" + pattern + "': stray '}'");
      if (tokens.empty() || tokens.back().field) tokens.push_back({false, ""});
      tokens.back().text += pattern[i++];
    }
  }
  if (!any_label)
    throw UsageError("label pattern '" + pattern + "' has neither {content} nor {style}");
  return tokens;
}

bool MatchTokens(const std::vector<PatternToken>& tokens, std::size_t ti, const std::string& s,
                 std::size_t pos, std::map<std::string, std::string>* fields) {
  if (ti == tokens.size()) return pos == s.size();
  const PatternToken& t = tokens[ti];
  if (!t.field) {
    if (s.compare(pos, t.text.size(), t.text) != 0) return false;
    return MatchTokens(tokens, ti + 1, s, pos + t.text.size(), fields);
  }
  const std::size_t slash = s.find('/', pos);
  const std::size_t limit = slash == std::string::npos ? s.size() : slash;
  if (ti + 1 == tokens.size()) {
    if (limit != s.size() || limit == pos) return false;
    (*fields)[t.text] = s.substr(pos);
    return true;
  }
  for (std::size_t end = pos + 1; end <= limit; ++end) {
    if (MatchTokens(tokens, ti + 1, s, end, fields)) {
      (*fields)[t.text] = s.substr(pos, end - pos);
      return true;
    }
  }
  return false;
}

bool MatchPattern(const std::string& pattern, const std::string& path, ClipLabels* out) {
  const std::vector<PatternToken> tokens = ParsePattern(pattern);
  const int segments = static_cast<int>(std::count(pattern.begin(), pattern.end(), '/')) + 1;
  std::vector<std::string> parts;
  fs::path p(path);
  parts.push_back(Stem(path));
  for (fs::path d = p.parent_path(); static_cast<int>(parts.size()) < segments && !d.empty();
       d = d.parent_path()) {
    const std::string name = d.filename().string();
    if (name.empty() || name == d.string()) break;
    parts.push_back(name);
  }
  if (static_cast<int>(parts.size()) < segments) return false;
  std::reverse(parts.begin(), parts.end());
  std::string subject = parts[0];
  for (std::size_t i = 1; i < parts.size(); ++i) subject += "/" + parts[i];
  std::map<std::string, std::string> fields;
  if (!MatchTokens(tokens, 0, subject, 0, &fields)) return false;
  out->content = fields["content"];
  out->style = fields["style"];
  out->take = fields["take"];
  out->actor = fields["actor"];
  return true;
}

// Bandai-Namco cfg/{content,style}_label.txt: one name a line, index = line number.
std::vector<std::string> ReadLabelNames(const fs::path& file) {
  std::vector<std::string> names;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return names;
  const std::string text = ReadFileToString(file.string());
  for (std::string line : SplitOn(text, '\n')) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    // "dataset-2_walk" -> "walk"
    if (line.rfind("dataset-", 0) == 0) {
      const std::size_t u = line.find('_');
      if (u != std::string::npos) line = line.substr(u + 1);
    }
    names.push_back(line);
  }
  while (!names.empty() && names.back().empty()) names.pop_back();
  return names;
}

bool JsonLabels(const std::string& path, ClipLabels* out) {
  fs::path p(path);
  fs::path j = p;
  j.replace_extension(".json");
  std::error_code ec;
  if (!fs::is_regular_file(j, ec)) return false;
  json doc;
  try {
    doc = json::parse(ReadFileToString(j.string()));
  } catch (const json::exception&) {
    return false;
  }
  if (!doc.is_object() || !doc.contains("content") || !doc.contains("style")) return false;
  auto name_of = [&](const json& v, const char* which) -> std::string {
    if (v.is_string()) return v.get<std::string>();
    if (!v.is_number_integer()) return "";
    const long long i = v.get<long long>();
    const std::string file = std::string(which) + "_label.txt";
    for (const fs::path& dir : {p.parent_path() / "cfg", p.parent_path().parent_path() / "cfg",
                                p.parent_path().parent_path().parent_path() / "cfg"}) {
      const std::vector<std::string> names = ReadLabelNames(dir / file);
      if (!names.empty()) {
        if (i >= 0 && i < static_cast<long long>(names.size()))
          return names[static_cast<std::size_t>(i)];
        break;
      }
    }
    return std::string(which) + std::to_string(i);
  };
  out->content = name_of(doc["content"], "content");
  out->style = name_of(doc["style"], "style");
  return out->labelled();
}

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// CPU time of the calling thread: stage figures that do not depend on how busy the machine is.
double ThreadCpuSeconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

json StatsJson(const NormStats& s) {
  json j;
  j["kind"] = s.kind;
  if (s.kind == "minmax") {
    j["min"] = s.a;
    j["max"] = s.b;
  } else {
    j["mean"] = s.a;
    j["std"] = s.b;
  }
  return j;
}

}  // namespace

// --- Labels -------------------------------------------------------------------------------

bool IsSkippedDuplicate(const std::string& path) { return EndsWithNoCase(path, "zyx.bvh"); }

ClipLabels ParseLabels(const std::string& path, const LabelOptions& options) {
  ClipLabels out;
  if (!options.pattern.empty()) {
    if (MatchPattern(options.pattern, path, &out)) out.source = "pattern";
    return out;
  }
  const std::string stem = Stem(path);
  // Bandai-Namco: dataset-N_{content}_{style}_{take}
  if (stem.rfind("dataset-", 0) == 0) {
    const std::size_t u = stem.find('_');
    if (u != std::string::npos && AllDigits(stem.substr(8, u - 8)) &&
        ContentStyleTake(stem.substr(u + 1), &out)) {
      out.source = "bandai-namco";
      return out;
    }
    out = {};
  }
  if (stem.rfind("synth_", 0) == 0 && ContentStyleTake(stem.substr(6), &out)) {
    out.source = "synth";
    return out;
  }
  out = {};
  // Emilya: {Activity}/{Emotion}/{Actor}/{take}.bvh
  {
    const fs::path actor_dir = fs::path(path).parent_path();
    const fs::path emotion_dir = actor_dir.parent_path();
    const fs::path activity_dir = emotion_dir.parent_path();
    const std::string emotion = emotion_dir.filename().string();
    const std::string activity = activity_dir.filename().string();
    if (!emotion.empty() && !activity.empty() && !actor_dir.filename().empty()) {
      for (const auto& e : EmilyaEmotions()) {
        if (Squash(e) == Squash(emotion)) {
          out.content = activity;
          out.style = emotion;
          out.actor = actor_dir.filename().string();
          out.take = stem;
          out.source = "emilya";
          return out;
        }
      }
    }
  }
  // Xia: ..._{style}_{content}_{take} with a Xia style and a numeric take.
  {
    const std::vector<std::string> f = SplitOn(stem, '_');
    if (f.size() >= 3) {
      const std::string style = Lower(f[f.size() - 3]);
      if (std::find(XiaStyles().begin(), XiaStyles().end(), style) != XiaStyles().end() &&
          AllDigits(f.back()) && !f[f.size() - 2].empty()) {
        out.style = style;
        out.content = f[f.size() - 2];
        out.take = f.back();
        out.source = "xia";
        return out;
      }
    }
  }
  if (options.json_labels && JsonLabels(path, &out)) {
    out.source = "json";
    return out;
  }
  return ClipLabels{};
}

// --- Options ------------------------------------------------------------------------------

void WindowOptions::Validate() const {
  if (length < 1 || length > 100000) throw UsageError("window length must be 1..100000 frames");
  if (stride < 1 || stride > 100000) throw UsageError("window stride must be 1..100000 frames");
  if (!(fps >= 0 && fps <= 10000)) throw UsageError("fps must be 0 (the file's own) to 10000");
}

std::vector<int> WindowStarts(int frames, const WindowOptions& options) {
  options.Validate();
  std::vector<int> starts;
  for (int s = 0; s + options.length <= frames; s += options.stride) starts.push_back(s);
  return starts;
}

const char* SplitName(Split s) {
  switch (s) {
    case Split::Train:
      return "train";
    case Split::Val:
      return "val";
    case Split::Test:
      return "test";
    case Split::None:
      break;
  }
  return "none";
}

Split ParseSplit(const std::string& s) {
  if (s == "train") return Split::Train;
  if (s == "val" || s == "validation") return Split::Val;
  if (s == "test") return Split::Test;
  throw UsageError("unknown split '" + s + "' (want train, val, test)");
}

void SplitOptions::Validate() const {
  if (!(train > 0 && val >= 0 && train + val <= 1.0 + 1e-12))
    throw UsageError("split fractions must satisfy train > 0, val >= 0, train + val <= 1");
}

namespace {

// Splits a fraction asks for: train always, val and test when their fraction is positive.
std::array<bool, 3> WantedSplits(const SplitOptions& o) {
  return {true, o.val > 0, 1.0 - o.train - o.val > 1e-9};
}

// Clips per split for a group of n: the fractions with largest-remainder rounding. With
// `force`, every wanted split then gets one or more while the group has enough clips.
void CutCounts(std::size_t n, const SplitOptions& o, bool force, std::size_t count[3]) {
  const double want[3] = {n * o.train, n * o.val, n * (1.0 - o.train - o.val)};
  std::size_t total = 0;
  for (int s = 0; s < 3; ++s)
    total += count[s] = static_cast<std::size_t>(std::floor(want[s] + 1e-9));
  while (total < n) {
    int best = 0;
    double best_frac = -1;
    for (int s = 0; s < 3; ++s) {
      const double frac = want[s] - count[s];
      if (frac > best_frac + 1e-12) best = s, best_frac = frac;
    }
    ++count[best];
    ++total;
  }
  if (!force) return;
  const std::array<bool, 3> wanted = WantedSplits(o);
  for (int s = 0; s < 3; ++s) {
    if (!wanted[static_cast<std::size_t>(s)]) continue;
    while (count[s] == 0) {
      const int big = static_cast<int>(std::max_element(count, count + 3) - count);
      if (count[big] <= 1) return;  // too few clips to give every wanted split one
      --count[big];
      ++count[s];
    }
  }
}

// True when a wanted split got no clip.
bool Deficient(const std::size_t count[3], const SplitOptions& o) {
  const std::array<bool, 3> wanted = WantedSplits(o);
  for (int s = 0; s < 3; ++s)
    if (wanted[static_cast<std::size_t>(s)] && count[s] == 0) return true;
  return false;
}

// Orders a group by name (so that the input order does not matter), then shuffles it.
void OrderAndShuffle(std::vector<std::size_t>* idx, const std::vector<std::string>& names,
                     SplitMix64* rng) {
  std::sort(idx->begin(), idx->end(), [&](std::size_t a, std::size_t b) {
    return names[a] != names[b] ? names[a] < names[b] : a < b;
  });
  for (std::size_t i = idx->size(); i > 1; --i) std::swap((*idx)[i - 1], (*idx)[rng->Modulo(i)]);
}

void Assign(const std::vector<std::size_t>& idx, const std::size_t count[3],
            std::vector<Split>* out) {
  std::size_t k = 0;
  for (int s = 0; s < 3; ++s)
    for (std::size_t c = 0; c < count[s]; ++c)
      (*out)[idx[k++]] = kSplits[static_cast<std::size_t>(s)];
}

std::string Plural(std::size_t n, const std::string& one, const std::string& many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace

std::vector<Split> SplitClips(const std::vector<std::pair<int, int>>& keys,
                              const std::vector<std::string>& names, const SplitOptions& o,
                              SplitReport* report) {
  o.Validate();
  if (keys.size() != names.size()) throw UsageError("SplitClips: keys and names differ in size");
  std::map<std::pair<int, int>, std::vector<std::size_t>> strata;
  for (std::size_t i = 0; i < keys.size(); ++i) strata[keys[i]].push_back(i);
  std::vector<Split> out(keys.size(), Split::None);
  SplitReport rep;
  rep.strata = static_cast<int>(strata.size());
  // 1. (content, style) strata. Every stratum is shuffled from one stream in key order, as
  // before the fall-backs existed, so that data sets whose strata are all large enough keep
  // their split exactly.
  SplitMix64 rng{o.seed * 0xD1B54A32D192ED03ull + 0x2545F4914F6CDD1Dull};
  const bool force_strata = o.val > 0 && o.train + o.val < 1.0;
  std::map<int, std::vector<std::size_t>> by_content;  // clips of the strata too small
  for (auto& [key, idx] : strata) {
    OrderAndShuffle(&idx, names, &rng);
    std::size_t count[3];
    CutCounts(idx.size(), o, force_strata && idx.size() >= 5, count);
    if (!Deficient(count, o)) {
      Assign(idx, count, &out);
      continue;
    }
    ++rep.small_strata;
    rep.small_strata_clips += static_cast<int>(idx.size());
    auto& pool = by_content[key.first];
    pool.insert(pool.end(), idx.begin(), idx.end());
  }
  // 2. Those clips by content alone; 3. what is still too small, as plain clips. Each level
  // has its own stream, so it never disturbs the levels above.
  std::vector<std::size_t> plain;
  SplitMix64 rng_content{o.seed * 0x9E6C63D0676A9A99ull + 0x7F4A7C159E3779B9ull};
  for (auto& [content, idx] : by_content) {
    OrderAndShuffle(&idx, names, &rng_content);
    std::size_t count[3];
    CutCounts(idx.size(), o, true, count);
    if (!Deficient(count, o)) {
      Assign(idx, count, &out);
      ++rep.content_groups;
      rep.content_clips += static_cast<int>(idx.size());
      continue;
    }
    plain.insert(plain.end(), idx.begin(), idx.end());
  }
  if (!plain.empty()) {
    SplitMix64 rng_plain{o.seed * 0xC2B2AE3D27D4EB4Full + 0x165667B19E3779F9ull};
    OrderAndShuffle(&plain, names, &rng_plain);
    std::size_t count[3];
    CutCounts(plain.size(), o, true, count);
    Assign(plain, count, &out);
    rep.plain_clips = static_cast<int>(plain.size());
  }
  for (Split s : out)
    if (s != Split::None) ++rep.clips[static_cast<std::size_t>(s)];
  const std::array<bool, 3> wanted = WantedSplits(o);
  std::string want_names, empty_names;
  int nwanted = 0;
  for (Split s : kSplits) {
    const auto k = static_cast<std::size_t>(s);
    if (!wanted[k]) continue;
    want_names +=
        std::string(nwanted++ ? (k == 2 || !wanted[2] ? " and " : ", ") : "") + SplitName(s);
    if (rep.clips[k] == 0 && !keys.empty()) {
      rep.empty.push_back(s);
      empty_names += std::string(empty_names.empty() ? "" : ", ") + SplitName(s);
    }
  }
  if (rep.small_strata > 0) {
    std::string w = std::to_string(rep.small_strata) + " of " + std::to_string(rep.strata) +
                    (rep.strata == 1 ? " (content, style) stratum " : " (content, style) strata ") +
                    (rep.small_strata == 1 ? "has" : "have") + " too few clips to give " +
                    want_names + " one each (" +
                    Plural(static_cast<std::size_t>(rep.small_strata_clips), "clip", "clips") +
                    "); ";
    std::vector<std::string> parts;
    if (rep.content_clips > 0)
      parts.push_back(
          Plural(static_cast<std::size_t>(rep.content_clips), "clip was", "clips were") +
          " split by content alone (" +
          Plural(static_cast<std::size_t>(rep.content_groups), "content", "contents") + ")");
    if (rep.plain_clips > 0)
      parts.push_back(Plural(static_cast<std::size_t>(rep.plain_clips), "clip was", "clips were") +
                      " split as plain clips, without strata");
    for (std::size_t i = 0; i < parts.size(); ++i) w += (i ? ", " : "") + parts[i];
    rep.warning = w;
  }
  if (!rep.empty.empty()) {
    rep.warning += std::string(rep.warning.empty() ? "" : "; ") + "too few clips (" +
                   std::to_string(keys.size()) + ") for every split: " + empty_names +
                   (rep.empty.size() == 1 ? " is" : " are") + " empty";
  }
  if (report) *report = std::move(rep);
  return out;
}

// --- Statistics ---------------------------------------------------------------------------

NormStats ComputeStats(Layout layout, const std::vector<WindowRef>& windows, int length) {
  NormStats s;
  const int D = kFeatureDims;
  if (layout == Layout::Euler70) {
    s.kind = "minmax";
    s.a.assign(D, 0.0);
    s.b.assign(D, 1.0);
    if (windows.empty()) return s;
    std::vector<double> mn(D, 1e300), mx(D, -1e300);
    for (const auto& w : windows)
      for (int t = 0; t < length; ++t) {
        const float* row = w.clip + static_cast<std::size_t>(w.start + t) * D;
        for (int d = 0; d < D; ++d) {
          mn[d] = std::min(mn[d], static_cast<double>(row[d]));
          mx[d] = std::max(mx[d], static_cast<double>(row[d]));
        }
      }
    for (int d = 0; d < D; ++d) {
      s.a[d] = mn[d];
      s.b[d] = mx[d] > mn[d] ? mx[d] : mn[d] + 1.0;
    }
    return s;
  }
  s.kind = "standard";
  s.a.assign(D, 0.0);
  s.b.assign(D, 1.0);
  if (windows.empty()) return s;
  // Two passes in double: mean, then the centred sum of squares (stable for large offsets).
  std::vector<double> sum(D, 0.0), sq(D, 0.0);
  double n = 0;
  for (const auto& w : windows)
    for (int t = 0; t < length; ++t) {
      const float* row = w.clip + static_cast<std::size_t>(w.start + t) * D;
      for (int d = 0; d < D; ++d) sum[d] += row[d];
      n += 1;
    }
  for (int d = 0; d < D; ++d) s.a[d] = sum[d] / n;
  for (const auto& w : windows)
    for (int t = 0; t < length; ++t) {
      const float* row = w.clip + static_cast<std::size_t>(w.start + t) * D;
      for (int d = 0; d < D; ++d) {
        const double e = row[d] - s.a[d];
        sq[d] += e * e;
      }
    }
  for (int d = 0; d < D; ++d) {
    const double sd = std::sqrt(sq[d] / n);
    if (d >= positions70::kContactsBegin) {
      s.a[d] = 0.0;
      s.b[d] = 1.0;
    } else if (sd < 1e-8) {
      s.b[d] = 1.0;
    } else {
      s.b[d] = std::max(sd, 1e-4);
    }
  }
  return s;
}

// --- Building -----------------------------------------------------------------------------

int Dataset::Count(Split s) const {
  int n = 0;
  for (const auto& c : clips)
    if (c.skipped.empty() && c.split == s) n += static_cast<int>(c.starts.size());
  return n;
}

int Dataset::UsedClips() const {
  int n = 0;
  for (const auto& c : clips) n += c.skipped.empty() ? 1 : 0;
  return n;
}

std::vector<std::pair<std::string, std::string>> CollectBvhFiles(
    const std::vector<std::string>& inputs) {
  std::vector<std::pair<std::string, std::string>> out;  // (path, recorded name)
  for (const auto& in : inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      const fs::path root(in);
      for (fs::recursive_directory_iterator
               it(root, fs::directory_options::skip_permission_denied, ec),
           end;
           it != end; it.increment(ec)) {
        if (ec) break;
        if (!it->is_regular_file(ec)) continue;
        const std::string p = it->path().string();
        if (!EndsWithNoCase(p, ".bvh")) continue;
        out.emplace_back(p, it->path().lexically_relative(root).generic_string());
      }
      if (ec) throw IoError(in + ": cannot list: " + ec.message());
    } else if (fs::is_regular_file(in, ec)) {
      out.emplace_back(in, fs::path(in).generic_string());
    } else {
      throw IoError(in + ": no such file or folder");
    }
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second < b.second : a.first < b.first;
  });
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

Dataset BuildDataset(const std::vector<std::string>& inputs, const DatasetOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  options.windows.Validate();
  options.split.Validate();
  if (!options.labels.pattern.empty()) ParsePattern(options.labels.pattern);  // validate early
  if (options.threads < 0 || options.threads > 1024) throw UsageError("threads must be 0..1024");
  Dataset ds;
  ds.layout = options.pipeline.features.layout;
  ds.windows = options.windows;
  ds.seed = options.split.seed;
  PipelineOptions pipe = options.pipeline;
  pipe.fps = options.windows.fps;
  const Skeleton canonical = TargetSkeleton(LayoutTarget(ds.layout));
  const int extra = RootExtraDims(ds.layout);

  const auto files = CollectBvhFiles(inputs);
  ds.clips.resize(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    DatasetClip& c = ds.clips[i];
    c.path = files[i].first;
    c.file = files[i].second;
    c.labels = ParseLabels(c.path, options.labels);
    if (IsSkippedDuplicate(c.path))
      c.skipped = "Emilya *zyx.bvh duplicate (skipped as the authors did)";
  }

  int threads = ResolveThreads(options.threads);
  threads = std::max(1, std::min<int>(threads, static_cast<int>(files.size())));
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  std::vector<StageTimes> per_thread(static_cast<std::size_t>(threads));
  ParallelFor(threads, ds.clips.size(), [&](std::size_t i, int tid) {
    StageTimes& tm = per_thread[static_cast<std::size_t>(tid)];
    {
      DatasetClip& c = ds.clips[i];
      if (c.skipped.empty()) {
        try {
          const double t0 = ThreadCpuSeconds();
          Skeleton sk;
          Motion m;
          {
            const BvhDocument doc = ReadBvhFile(c.path);
            ToSkeletonMotion(doc, &sk, &m);
          }
          c.source_fps = m.fps();
          tm.source_frames += m.num_frames;
          const double t1 = ThreadCpuSeconds();
          const Motion canon = ToCanonical(sk, m, pipe);
          const double t2 = ThreadCpuSeconds();
          const FeatureClip fc = ExtractFeatureClip(canonical, canon, pipe.features);
          const double t3 = ThreadCpuSeconds();
          c.frames = fc.num_frames();
          tm.frames += c.frames;
          c.features.assign(fc.frames.data(), fc.frames.data() + fc.frames.size());
          if (extra > 0 && fc.root_extra.cols() == extra && fc.root_extra.rows() == c.frames) {
            c.root_extra.assign(fc.root_extra.data(), fc.root_extra.data() + fc.root_extra.size());
          } else if (extra > 0) {
            c.root_extra.assign(static_cast<std::size_t>(c.frames) * extra, 0.0f);
          }
          tm.read_s += t1 - t0;
          tm.retarget_s += t2 - t1;
          tm.features_s += t3 - t2;
        } catch (const std::exception& e) {
          c.skipped = e.what();
          c.features.clear();
          c.root_extra.clear();
        }
      }
      const int d = done.fetch_add(1) + 1;
      if (options.progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        options.progress(d, static_cast<int>(ds.clips.size()));
      }
    }
  });
  for (const auto& t : per_thread) {
    ds.times.read_s += t.read_s;
    ds.times.retarget_s += t.retarget_s;
    ds.times.features_s += t.features_s;
    ds.times.source_frames += t.source_frames;
    ds.times.frames += t.frames;
  }

  // Windows, labels, split.
  std::set<std::string> contents, styles, rates;
  for (auto& c : ds.clips) {
    if (!c.skipped.empty()) continue;
    c.starts = WindowStarts(c.frames, options.windows);
    if (c.starts.empty()) {
      c.skipped = "shorter than a window of " + std::to_string(options.windows.length) + " frames";
      c.features.clear();
      c.root_extra.clear();
      continue;
    }
    if (!c.labels.content.empty()) contents.insert(c.labels.content);
    if (!c.labels.style.empty()) styles.insert(c.labels.style);
  }
  ds.content_names.assign(contents.begin(), contents.end());
  ds.style_names.assign(styles.begin(), styles.end());
  std::vector<std::pair<int, int>> keys;
  std::vector<std::string> names;
  std::vector<std::size_t> used;
  double rate = -1;
  bool mixed = false;
  for (std::size_t i = 0; i < ds.clips.size(); ++i) {
    DatasetClip& c = ds.clips[i];
    if (!c.skipped.empty()) continue;
    auto index_of = [](const std::vector<std::string>& v, const std::string& s) {
      if (s.empty()) return -1;
      return static_cast<int>(std::lower_bound(v.begin(), v.end(), s) - v.begin());
    };
    c.content = index_of(ds.content_names, c.labels.content);
    c.style = index_of(ds.style_names, c.labels.style);
    keys.emplace_back(c.content, c.style);
    names.push_back(c.file);
    used.push_back(i);
    if (rate < 0) rate = c.source_fps;
    if (std::fabs(c.source_fps - rate) > 1e-6) mixed = true;
  }
  ds.fps = options.windows.fps > 0 ? options.windows.fps : (mixed || rate < 0 ? 0.0 : rate);
  const std::vector<Split> splits = SplitClips(keys, names, options.split, &ds.split_report);
  for (std::size_t k = 0; k < used.size(); ++k) ds.clips[used[k]].split = splits[k];

  std::vector<WindowRef> train;
  for (const auto& c : ds.clips)
    if (c.skipped.empty() && c.split == Split::Train)
      for (int s : c.starts) train.push_back({c.features.data(), s});
  ds.stats = ComputeStats(ds.layout, train, options.windows.length);
  ds.times.wall_s = Seconds(t_start, std::chrono::steady_clock::now());
  return ds;
}

void WriteWindows(const Dataset& ds, const std::string& out_dir) {
  if (ds.UsedClips() == 0) throw Error("no usable clips: nothing to write");
  const int T = ds.windows.length;
  const int D = kFeatureDims;
  const int extra = RootExtraDims(ds.layout);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw IoError(out_dir + ": cannot create: " + ec.message());
  // Manifest clip index of each used clip.
  std::vector<int> clip_index(ds.clips.size(), -1);
  int next = 0;
  for (std::size_t i = 0; i < ds.clips.size(); ++i)
    if (ds.clips[i].skipped.empty()) clip_index[i] = next++;
  json counts = json::object();
  for (Split s : kSplits) {
    const std::string dir = (fs::path(out_dir) / SplitName(s)).string();
    fs::create_directories(dir, ec);
    if (ec) throw IoError(dir + ": cannot create: " + ec.message());
    // Temporaries a killed run left beside these files (their writers are gone).
    for (const char* name : {"windows.npy", "root_extra.npy", "labels.npy", "provenance.npy"})
      RemoveStaleTemporaries(dir + "/" + name);
    const int n = ds.Count(s);
    counts[SplitName(s)] = n;
    std::vector<std::int32_t> labels, prov;
    labels.reserve(static_cast<std::size_t>(n) * 2);
    prov.reserve(static_cast<std::size_t>(n) * 2);
    NpyStreamWriter w(dir + "/windows.npy", NpyType::Float32, {n, T, D});
    std::unique_ptr<NpyStreamWriter> wx;
    if (extra > 0)
      wx = std::make_unique<NpyStreamWriter>(dir + "/root_extra.npy", NpyType::Float32,
                                             std::vector<std::int64_t>{n, T, extra});
    for (std::size_t i = 0; i < ds.clips.size(); ++i) {
      const DatasetClip& c = ds.clips[i];
      if (!c.skipped.empty() || c.split != s) continue;
      for (int st : c.starts) {
        w.Write(c.features.data() + static_cast<std::size_t>(st) * D,
                static_cast<std::size_t>(T) * D * sizeof(float));
        if (wx)
          wx->Write(c.root_extra.data() + static_cast<std::size_t>(st) * extra,
                    static_cast<std::size_t>(T) * extra * sizeof(float));
        labels.push_back(c.content);
        labels.push_back(c.style);
        prov.push_back(clip_index[i]);
        prov.push_back(st);
      }
    }
    w.Commit();
    if (wx) wx->Commit();
    WriteNpy(dir + "/labels.npy", NpyType::Int32, {n, 2}, labels.data());
    WriteNpy(dir + "/provenance.npy", NpyType::Int32, {n, 2}, prov.data());
  }
  json m;
  m["format"] = "mocap-windows";
  m["version"] = 1;
  m["layout"] = std::string(LayoutName(ds.layout));
  m["layout_version"] = LayoutVersion(ds.layout);
  m["fps"] = ds.fps;
  m["window"] = T;
  m["stride"] = ds.windows.stride;
  m["dims"] = D;
  m["root_extra_dims"] = extra;
  m["labels"] = {{"content", ds.content_names}, {"style", ds.style_names}};
  json clips = json::array();
  json skipped = json::array();
  for (const auto& c : ds.clips) {
    if (!c.skipped.empty()) {
      skipped.push_back({{"file", c.file}, {"reason", c.skipped}});
      continue;
    }
    json e = {{"file", c.file},
              {"split", SplitName(c.split)},
              {"content", c.content},
              {"style", c.style},
              {"frames", c.frames},
              {"windows", c.starts.size()},
              {"source_fps", c.source_fps},
              {"label_source", c.labels.source}};
    if (!c.labels.take.empty()) e["take"] = c.labels.take;
    if (!c.labels.actor.empty()) e["actor"] = c.labels.actor;
    clips.push_back(std::move(e));
  }
  m["clips"] = std::move(clips);
  m["skipped"] = std::move(skipped);
  m["counts"] = counts;
  m["seed"] = ds.seed;
  m["stats"] = StatsJson(ds.stats);
  WriteFileAtomic((fs::path(out_dir) / "manifest.json").string(), m.dump(1) + "\n");
}

}  // namespace mocap
