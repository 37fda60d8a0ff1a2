// The split of a windows folder: clips into train / val / test by (content, style) strata,
// with its fall-backs (mocap/windows.h).
#include "mocap/windows.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "mocap/error.h"
#include "mocap/random.h"

namespace mocap {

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

std::array<bool, 3> SplitOptions::Wanted() const {
  return {true, val > 0, 1.0 - train - val > 1e-9};
}

namespace {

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
  const std::array<bool, 3> wanted = o.Wanted();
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
  const std::array<bool, 3> wanted = o.Wanted();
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
  const std::array<bool, 3> wanted = o.Wanted();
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

}  // namespace mocap
