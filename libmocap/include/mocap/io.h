// File helpers shared by every writer: whole-file reads and atomic writes.
#pragma once

#include <string>
#include <string_view>

namespace mocap {

// Reads a whole file ("-" reads standard input). Throws mocap::IoError.
std::string ReadFileToString(const std::string& path);
// Writes PATH atomically: a temporary file in the same folder, flushed, then renamed over PATH,
// so a failure never leaves a half-written PATH. "-" writes to standard output.
void WriteFileAtomic(const std::string& path, std::string_view bytes);

}  // namespace mocap
