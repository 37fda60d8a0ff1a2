#include "mocap/npy.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <string>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "mocap/error.h"
#include "mocap/io.h"

namespace mocap {

namespace {

const char* Descr(NpyType t) {
  switch (t) {
    case NpyType::Float32:
      return "<f4";
    case NpyType::Float64:
      return "<f8";
    case NpyType::Int32:
      return "<i4";
    case NpyType::Int64:
      return "<i8";
  }
  return "<f4";
}

std::size_t ItemSize(NpyType t) { return (t == NpyType::Float64 || t == NpyType::Int64) ? 8 : 4; }

std::int64_t Product(const std::vector<std::int64_t>& shape) {
  std::int64_t n = 1;
  for (auto d : shape) n *= d;
  return n;
}

// Parses the header dict "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }".
NpyHeader ParseHeader(const std::string& path, const unsigned char* bytes, std::size_t size) {
  static const unsigned char magic[6] = {0x93, 'N', 'U', 'M', 'P', 'Y'};
  if (size < 10 || std::memcmp(bytes, magic, 6) != 0)
    throw ParseError(path, 0, 0, "not a .npy file (magic string missing)");
  const int major = bytes[6];
  std::size_t header_len = 0, prefix = 0;
  if (major == 1) {
    header_len = bytes[8] | (bytes[9] << 8);
    prefix = 10;
  } else if (major == 2 || major == 3) {
    if (size < 12) throw ParseError(path, 0, 0, "truncated .npy header");
    header_len = bytes[8] | (bytes[9] << 8) | (static_cast<std::size_t>(bytes[10]) << 16) |
                 (static_cast<std::size_t>(bytes[11]) << 24);
    prefix = 12;
  } else {
    throw ParseError(path, 0, 0, "unsupported .npy version " + std::to_string(major));
  }
  if (prefix + header_len > size) throw ParseError(path, 0, 0, "truncated .npy header");
  const std::string h(reinterpret_cast<const char*>(bytes + prefix), header_len);
  NpyHeader out;
  out.data_offset = prefix + header_len;
  auto value_of = [&](const char* key) -> std::size_t {
    const std::size_t k = h.find(key);
    if (k == std::string::npos)
      throw ParseError(path, 0, 0, std::string("npy header lacks ") + key);
    std::size_t c = h.find(':', k);
    if (c == std::string::npos) throw ParseError(path, 0, 0, "malformed npy header");
    ++c;
    while (c < h.size() && h[c] == ' ') ++c;
    return c;
  };
  std::size_t d = value_of("'descr'");
  if (d >= h.size() || (h[d] != '\'' && h[d] != '"'))
    throw ParseError(path, 0, 0, "malformed descr");
  const std::size_t d_end = h.find(h[d], d + 1);
  if (d_end == std::string::npos) throw ParseError(path, 0, 0, "malformed descr");
  const std::string descr = h.substr(d + 1, d_end - d - 1);
  if (descr == "<f4")
    out.type = NpyType::Float32;
  else if (descr == "<f8")
    out.type = NpyType::Float64;
  else if (descr == "<i4")
    out.type = NpyType::Int32;
  else if (descr == "<i8")
    out.type = NpyType::Int64;
  else
    throw ParseError(path, 0, 0, "unsupported npy dtype '" + descr + "' (want <f4, <f8, <i4, <i8)");
  std::size_t f = value_of("'fortran_order'");
  out.fortran_order = h.compare(f, 4, "True") == 0;
  if (out.fortran_order)
    throw ParseError(path, 0, 0, "Fortran-order .npy arrays are not supported");
  std::size_t s = value_of("'shape'");
  if (s >= h.size() || h[s] != '(') throw ParseError(path, 0, 0, "malformed shape");
  const std::size_t s_end = h.find(')', s);
  if (s_end == std::string::npos) throw ParseError(path, 0, 0, "malformed shape");
  std::size_t p = s + 1;
  while (p < s_end) {
    while (p < s_end && (h[p] == ' ' || h[p] == ',')) ++p;
    if (p >= s_end) break;
    std::int64_t v = 0;
    bool any = false;
    while (p < s_end && h[p] >= '0' && h[p] <= '9') {
      v = v * 10 + (h[p] - '0');
      if (v > (std::int64_t{1} << 50)) throw ParseError(path, 0, 0, "absurd npy dimension");
      ++p;
      any = true;
    }
    if (!any) throw ParseError(path, 0, 0, "malformed shape");
    out.shape.push_back(v);
  }
  return out;
}

}  // namespace

std::int64_t NpyArray::size() const { return Product(shape); }

template <typename T>
static const T* View(const NpyArray& a, NpyType want) {
  if (a.type != want) throw Error("npy array has another dtype than requested");
  return reinterpret_cast<const T*>(a.data.data());
}
const float* NpyArray::f32() const { return View<float>(*this, NpyType::Float32); }
const double* NpyArray::f64() const { return View<double>(*this, NpyType::Float64); }
const std::int32_t* NpyArray::i32() const { return View<std::int32_t>(*this, NpyType::Int32); }
const std::int64_t* NpyArray::i64() const { return View<std::int64_t>(*this, NpyType::Int64); }

std::string NpyHeaderBytes(NpyType type, const std::vector<std::int64_t>& shape) {
  std::string dict =
      std::string("{'descr': '") + Descr(type) + "', 'fortran_order': False, 'shape': (";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (shape[i] < 0) throw UsageError("npy: negative dimension");
    dict += std::to_string(shape[i]);
    if (shape.size() == 1 || i + 1 < shape.size()) dict += ",";
    if (i + 1 < shape.size()) dict += " ";
  }
  dict += "), }";
  // Pad so that magic + version + length + dict + '\n' is a multiple of 64 bytes.
  std::size_t total = 10 + dict.size() + 1;
  const bool v2 = total > 65535;
  if (v2) total += 2;
  const std::size_t padded = (total + 63) / 64 * 64;
  dict.append(padded - total, ' ');
  dict += '\n';
  std::string out;
  out += "\x93NUMPY";
  out += static_cast<char>(v2 ? 2 : 1);
  out += '\0';
  const std::size_t len = dict.size();
  out += static_cast<char>(len & 0xff);
  out += static_cast<char>((len >> 8) & 0xff);
  if (v2) {
    out += static_cast<char>((len >> 16) & 0xff);
    out += static_cast<char>((len >> 24) & 0xff);
  }
  out += dict;
  return out;
}

NpyStreamWriter::NpyStreamWriter(const std::string& path, NpyType type,
                                 const std::vector<std::int64_t>& shape)
    : path_(path), file_(std::make_unique<AtomicFile>(path)) {
  const std::string header = NpyHeaderBytes(type, shape);
  expected_ = static_cast<std::size_t>(Product(shape)) * ItemSize(type);
  file_->Write(header.data(), header.size());
}

NpyStreamWriter::~NpyStreamWriter() = default;

void NpyStreamWriter::Write(const void* data, std::size_t bytes) {
  if (!file_) throw Error(path_ + ": npy writer already committed");
  if (written_ + bytes > expected_) throw Error(path_ + ": more npy data than its shape holds");
  file_->Write(data, bytes);
  written_ += bytes;
}

void NpyStreamWriter::Commit() {
  if (!file_) throw Error(path_ + ": npy writer already committed");
  if (written_ != expected_)
    throw Error(path_ + ": npy data is " + std::to_string(written_) + " bytes, shape needs " +
                std::to_string(expected_));
  file_->Commit();
  file_.reset();
}

void WriteNpy(const std::string& path, NpyType type, const std::vector<std::int64_t>& shape,
              const void* data) {
  NpyStreamWriter w(path, type, shape);
  w.Write(data, static_cast<std::size_t>(Product(shape)) * ItemSize(type));
  w.Commit();
}

NpyHeader ReadNpyHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open");
  std::string head(65536 + 16, '\0');
  in.read(&head[0], static_cast<std::streamsize>(head.size()));
  const std::size_t got = static_cast<std::size_t>(in.gcount());
  return ParseHeader(path, reinterpret_cast<const unsigned char*>(head.data()), got);
}

NpyArray ReadNpy(const std::string& path) {
  const std::string bytes = ReadFileToString(path);
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  const NpyHeader h = ParseHeader(path, b, bytes.size());
  NpyArray a;
  a.type = h.type;
  a.shape = h.shape;
  const std::size_t available = bytes.size() - h.data_offset;
  const std::size_t need_items = static_cast<std::size_t>(Product(h.shape));
  if (need_items > available / ItemSize(h.type) || need_items * ItemSize(h.type) != available)
    throw ParseError(
        path, 0, 0,
        "npy data size " + std::to_string(available) + " bytes does not match its shape");
  a.data.assign(b + h.data_offset, b + bytes.size());
  return a;
}

NpyMap::NpyMap(const std::string& path) {
  header_ = ReadNpyHeader(path);
  if (header_.fortran_order) throw ParseError(path, 0, 0, "npy array is in Fortran order");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    throw IoError(path + ": cannot stat: " + std::strerror(e));
  }
  const auto file_size = static_cast<std::size_t>(st.st_size);
  const std::size_t item = ItemSize(header_.type);
  const auto items = static_cast<std::size_t>(Product(header_.shape));
  const std::size_t available =
      file_size > header_.data_offset ? file_size - header_.data_offset : 0;
  if (items > available / item || items * item != available) {
    ::close(fd);
    throw ParseError(
        path, 0, 0,
        "npy data size " + std::to_string(available) + " bytes does not match its shape");
  }
  if (items > 0) {
    void* p = ::mmap(nullptr, file_size, PROT_READ, MAP_SHARED, fd, 0);
    if (p == MAP_FAILED) {
      const int e = errno;
      ::close(fd);
      throw IoError(path + ": cannot map: " + std::strerror(e));
    }
    base_ = p;
    length_ = file_size;
    data_ = static_cast<const unsigned char*>(p) + header_.data_offset;
  }
  ::close(fd);  // the mapping keeps the file open
}

NpyMap::~NpyMap() { Reset(); }

void NpyMap::Reset() {
  if (base_) ::munmap(base_, length_);
  base_ = nullptr;
  length_ = 0;
  data_ = nullptr;
}

NpyMap::NpyMap(NpyMap&& o) noexcept
    : header_(std::move(o.header_)), base_(o.base_), length_(o.length_), data_(o.data_) {
  o.base_ = nullptr;
  o.length_ = 0;
  o.data_ = nullptr;
}

NpyMap& NpyMap::operator=(NpyMap&& o) noexcept {
  if (this != &o) {
    Reset();
    header_ = std::move(o.header_);
    base_ = o.base_;
    length_ = o.length_;
    data_ = o.data_;
    o.base_ = nullptr;
    o.length_ = 0;
    o.data_ = nullptr;
  }
  return *this;
}

std::int64_t NpyMap::size() const { return Product(header_.shape); }

const float* NpyMap::f32() const {
  if (header_.type != NpyType::Float32) throw Error("npy array is not float32");
  return reinterpret_cast<const float*>(data_);
}

void NpyMap::AdviseRandom() const {
  if (base_) ::madvise(base_, length_, MADV_RANDOM);
}

void NpyMap::Prefetch(std::size_t offset, std::size_t bytes) const {
  if (!base_ || bytes == 0) return;
  static const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  const std::size_t begin = header_.data_offset + offset;
  const std::size_t end = std::min(length_, begin + bytes);
  const std::size_t aligned = begin / page * page;
  if (end > aligned)
    ::madvise(static_cast<unsigned char*>(base_) + aligned, end - aligned, MADV_WILLNEED);
}

}  // namespace mocap
