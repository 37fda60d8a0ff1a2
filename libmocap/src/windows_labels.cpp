// Clip labels of a windows folder: the naming rules, patterns and JSON sidecars (mocap/windows.h).
#include "mocap/windows.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "detail/text.h"
#include "mocap/error.h"
#include "mocap/io.h"

namespace mocap {

namespace fs = std::filesystem;
using json = nlohmann::json;

using detail::EndsWithNoCase;
using detail::Lower;

namespace {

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

}  // namespace

void LabelOptions::Validate() const {
  if (!pattern.empty()) ParsePattern(pattern);
}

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

}  // namespace mocap
