// Small case-insensitive text helpers shared by libmocap's .cpp files (not installed).
#pragma once

#include <cctype>
#include <string>

namespace mocap::detail {

inline std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

inline bool EndsWithNoCase(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && Lower(s.substr(s.size() - suffix.size())) == Lower(suffix);
}

}  // namespace mocap::detail
