// NumPy .npy files (format version 1.0 and 2.0), readable by numpy.load with nothing else.
//
// Supported dtypes: little-endian float32 ('<f4'), float64 ('<f8'), int32 ('<i4'), int64
// ('<i8'), C order. Writing is atomic (temporary file, then rename). Reading checks the header
// against the file size, so a corrupt file throws mocap::ParseError, never over-allocates.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace mocap {

class AtomicFile;  // mocap/io.h

enum class NpyType { Float32, Float64, Int32, Int64 };

struct NpyArray {
  NpyType type = NpyType::Float32;
  std::vector<std::int64_t> shape;
  std::vector<unsigned char> data;  // raw little-endian bytes, C order
  std::int64_t size() const;        // product of shape
  // Typed views; throw mocap::Error if the dtype differs.
  const float* f32() const;
  const std::int32_t* i32() const;
  const double* f64() const;
  const std::int64_t* i64() const;
};

void WriteNpy(const std::string& path, NpyType type, const std::vector<std::int64_t>& shape,
              const void* data);
NpyArray ReadNpy(const std::string& path);

// The header bytes (magic, version, length, dict, padding to 64) of an array of this shape.
std::string NpyHeaderBytes(NpyType type, const std::vector<std::int64_t>& shape);

// Streaming writer for arrays too large to hold twice: the header first, then the data in
// pieces (C order). Commit() checks that exactly the shape's bytes came, flushes and renames
// the temporary file over PATH; without Commit() the destructor removes the temporary file.
class NpyStreamWriter {
 public:
  NpyStreamWriter(const std::string& path, NpyType type, const std::vector<std::int64_t>& shape);
  ~NpyStreamWriter();
  NpyStreamWriter(const NpyStreamWriter&) = delete;
  NpyStreamWriter& operator=(const NpyStreamWriter&) = delete;
  void Write(const void* data, std::size_t bytes);
  void Commit();

 private:
  std::string path_;
  std::unique_ptr<AtomicFile> file_;  // null once committed
  std::size_t expected_ = 0, written_ = 0;
};
// Header only: dtype, shape and the byte offset of the data (for memory mapping).
struct NpyHeader {
  NpyType type = NpyType::Float32;
  std::vector<std::int64_t> shape;
  bool fortran_order = false;
  std::size_t data_offset = 0;
};
NpyHeader ReadNpyHeader(const std::string& path);

// A read-only memory map of a C-order .npy file: the data stays on disk and the kernel pages
// it in on access (and out again under memory pressure), so arrays larger than RAM can be
// read. The header is checked against the file size like ReadNpy. Move-only; unmaps on
// destruction. A zero-size array maps nothing and data() is null.
class NpyMap {
 public:
  NpyMap() = default;
  explicit NpyMap(const std::string& path);
  ~NpyMap();
  NpyMap(NpyMap&& o) noexcept;
  NpyMap& operator=(NpyMap&& o) noexcept;
  NpyMap(const NpyMap&) = delete;
  NpyMap& operator=(const NpyMap&) = delete;

  const NpyHeader& header() const { return header_; }
  std::int64_t size() const;  // product of the shape
  const void* data() const { return data_; }
  // Typed view; throws mocap::Error if the dtype differs.
  const float* f32() const;
  // Hint that access is random (batches of shuffled windows): no read-ahead.
  void AdviseRandom() const;
  // Asks the kernel to start reading these bytes of the data (offset from data()) now, without
  // waiting: a batch's windows can be fetched while the previous batch trains.
  void Prefetch(std::size_t offset, std::size_t bytes) const;

 private:
  void Reset();
  NpyHeader header_;
  void* base_ = nullptr;  // the mapping (the whole file)
  std::size_t length_ = 0;
  const unsigned char* data_ = nullptr;
};

// Helper for tests and for memory.
template <typename T>
struct NpyTypeOf;
template <>
struct NpyTypeOf<float> {
  static constexpr NpyType value = NpyType::Float32;
};
template <>
struct NpyTypeOf<double> {
  static constexpr NpyType value = NpyType::Float64;
};
template <>
struct NpyTypeOf<std::int32_t> {
  static constexpr NpyType value = NpyType::Int32;
};
template <>
struct NpyTypeOf<std::int64_t> {
  static constexpr NpyType value = NpyType::Int64;
};

}  // namespace mocap
