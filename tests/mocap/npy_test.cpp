// .npy files: ours load in NumPy with the right shape and values, NumPy's load in ReadNpy.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mocap/error.h"
#include "mocap/npy.h"
#include "support/test_support.h"

namespace {

namespace fs = std::filesystem;

// A python3 that can import numpy ("" when none): the pyenv shim may lack it, Debian's has it.
std::string NumpyPython() {
  static const std::string found = [] {
    for (const char* py : {"/usr/bin/python3", "python3"}) {
      const std::string cmd = std::string(py) + " -c 'import numpy' >/dev/null 2>&1";
      if (mocap_test::Run(cmd) == 0) return std::string(py);
    }
    return std::string();
  }();
  return found;
}

#define REQUIRE_NUMPY()                                                            \
  do {                                                                             \
    if (NumpyPython().empty()) GTEST_SKIP() << "python3 with numpy not installed"; \
  } while (0)

std::string Py(const std::string& script) {
  std::string out;
  const int rc = mocap_test::Run(NumpyPython() + " -c \"" + script + "\"", &out);
  EXPECT_EQ(rc, 0) << out;
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

TEST(Npy, OursLoadInNumpyWithShapeDtypeAndValues) {
  REQUIRE_NUMPY();
  const std::string dir = mocap_test::TempDir("npy-ours");
  // float32 2 x 3 x 4 with values i * 0.5 - 3, int32 5 x 2, float64 7, int64 3 x 1.
  std::vector<float> f(24);
  for (int i = 0; i < 24; ++i) f[i] = i * 0.5f - 3.0f;
  std::vector<std::int32_t> a(10);
  for (int i = 0; i < 10; ++i) a[i] = (i % 2 ? -1 : 1) * i * 1000;
  std::vector<double> d = {0.1, -2.5, 1e300, -1e-300, 3.0, 4.0, 5.0};
  std::vector<std::int64_t> l = {std::int64_t{1} << 40, -7, 0};
  mocap::WriteNpy(dir + "/f.npy", mocap::NpyType::Float32, {2, 3, 4}, f.data());
  mocap::WriteNpy(dir + "/a.npy", mocap::NpyType::Int32, {5, 2}, a.data());
  mocap::WriteNpy(dir + "/d.npy", mocap::NpyType::Float64, {7}, d.data());
  mocap::WriteNpy(dir + "/l.npy", mocap::NpyType::Int64, {3, 1}, l.data());
  mocap::WriteNpy(dir + "/e.npy", mocap::NpyType::Float32, {0, 60, 70}, nullptr);
  EXPECT_EQ(
      Py("import numpy as np; x = np.load('" + dir +
         "/f.npy'); print(x.dtype, x.shape, x[1, 2, 3], x[0, 1, 0], bool(x.flags.c_contiguous))"),
      "float32 (2, 3, 4) 8.5 -1.0 True");
  EXPECT_EQ(Py("import numpy as np; x = np.load('" + dir +
               "/a.npy'); print(x.dtype, x.shape, x[4].tolist())"),
            "int32 (5, 2) [8000, -9000]");
  EXPECT_EQ(Py("import numpy as np; x = np.load('" + dir +
               "/d.npy'); print(x.dtype, x.shape, repr(x[2]), repr(x[3]))"),
            "float64 (7,) 1e+300 -1e-300");
  EXPECT_EQ(Py("import numpy as np; x = np.load('" + dir +
               "/l.npy'); print(x.dtype, x.shape, x[:, 0].tolist())"),
            "int64 (3, 1) [1099511627776, -7, 0]");
  EXPECT_EQ(Py("import numpy as np; x = np.load('" + dir + "/e.npy'); print(x.dtype, x.shape)"),
            "float32 (0, 60, 70)");
  // The header is version 1.0 and the data starts at a multiple of 64 bytes.
  EXPECT_EQ(
      Py("import numpy as np; print(np.lib.format.read_magic(open('" + dir + "/f.npy', 'rb')))"),
      "(1, 0)");
  EXPECT_EQ(mocap::ReadNpyHeader(dir + "/f.npy").data_offset % 64, 0u);
}

TEST(Npy, NumpyFilesReadBackRight) {
  REQUIRE_NUMPY();
  const std::string dir = mocap_test::TempDir("npy-numpy");
  // Values are arange-based so they can be checked here: x.flat[i] = i * scale + offset.
  Py("import numpy as np; d = '" + dir +
     "'; "
     "np.save(d + '/f32_1.npy', (np.arange(5) * 0.25 - 1).astype('<f4')); "
     "np.save(d + '/f32_3.npy', (np.arange(2 * 3 * 70) * 0.5).astype('<f4').reshape(2, 3, 70)); "
     "np.save(d + '/f64_2.npy', (np.arange(12) * 1.5 - 4).astype('<f8').reshape(3, 4)); "
     "np.save(d + '/i32_2.npy', (np.arange(8) * 3 - 10).astype('<i4').reshape(4, 2)); "
     "np.save(d + '/i64_3.npy', (np.arange(24) * 100000000000).astype('<i8').reshape(2, 3, 4)); "
     "np.save(d + '/fortran.npy', np.asfortranarray(np.arange(6, dtype='<f4').reshape(2, 3))); "
     "np.save(d + '/u8.npy', np.arange(3, dtype='u1')); "
     "np.save(d + '/scalar.npy', np.float32(2.5)); "
     "np.lib.format.write_array(open(d + '/v2.npy', 'wb'), np.arange(4, dtype='<i4'), "
     "version=(2, 0))");
  {
    const mocap::NpyArray a = mocap::ReadNpy(dir + "/f32_1.npy");
    ASSERT_EQ(a.type, mocap::NpyType::Float32);
    ASSERT_EQ(a.shape, (std::vector<std::int64_t>{5}));
    for (int i = 0; i < 5; ++i) EXPECT_EQ(a.f32()[i], i * 0.25f - 1.0f);
  }
  {
    const mocap::NpyArray a = mocap::ReadNpy(dir + "/f32_3.npy");
    ASSERT_EQ(a.shape, (std::vector<std::int64_t>{2, 3, 70}));
    for (int i = 0; i < 420; ++i) ASSERT_EQ(a.f32()[i], i * 0.5f);
    EXPECT_THROW(a.i32(), mocap::Error);
  }
  {
    const mocap::NpyArray a = mocap::ReadNpy(dir + "/f64_2.npy");
    ASSERT_EQ(a.type, mocap::NpyType::Float64);
    ASSERT_EQ(a.shape, (std::vector<std::int64_t>{3, 4}));
    for (int i = 0; i < 12; ++i) EXPECT_EQ(a.f64()[i], i * 1.5 - 4);
  }
  {
    const mocap::NpyArray a = mocap::ReadNpy(dir + "/i32_2.npy");
    ASSERT_EQ(a.type, mocap::NpyType::Int32);
    ASSERT_EQ(a.shape, (std::vector<std::int64_t>{4, 2}));
    for (int i = 0; i < 8; ++i) EXPECT_EQ(a.i32()[i], i * 3 - 10);
  }
  {
    const mocap::NpyArray a = mocap::ReadNpy(dir + "/i64_3.npy");
    ASSERT_EQ(a.type, mocap::NpyType::Int64);
    ASSERT_EQ(a.shape, (std::vector<std::int64_t>{2, 3, 4}));
    for (int i = 0; i < 24; ++i) EXPECT_EQ(a.i64()[i], i * std::int64_t{100000000000});
  }
  {
    const mocap::NpyArray a = mocap::ReadNpy(dir + "/scalar.npy");
    EXPECT_TRUE(a.shape.empty());
    EXPECT_EQ(a.size(), 1);
    EXPECT_EQ(a.f32()[0], 2.5f);
  }
  {
    const mocap::NpyArray a = mocap::ReadNpy(dir + "/v2.npy");
    ASSERT_EQ(a.shape, (std::vector<std::int64_t>{4}));
    EXPECT_EQ(a.i32()[3], 3);
  }
  EXPECT_THROW(mocap::ReadNpy(dir + "/fortran.npy"), mocap::ParseError);
  EXPECT_THROW(mocap::ReadNpy(dir + "/u8.npy"), mocap::ParseError);
}

TEST(Npy, RoundTripAndHeader) {
  const std::string dir = mocap_test::TempDir("npy-rt");
  std::vector<float> f(3 * 5 * 70);
  for (std::size_t i = 0; i < f.size(); ++i) f[i] = static_cast<float>(i) * 0.125f;
  mocap::WriteNpy(dir + "/w.npy", mocap::NpyType::Float32, {3, 5, 70}, f.data());
  const mocap::NpyHeader h = mocap::ReadNpyHeader(dir + "/w.npy");
  EXPECT_EQ(h.type, mocap::NpyType::Float32);
  EXPECT_EQ(h.shape, (std::vector<std::int64_t>{3, 5, 70}));
  EXPECT_EQ(h.data_offset, 128u);  // 10 + dict + padding, a multiple of 64
  EXPECT_EQ(fs::file_size(dir + "/w.npy"), h.data_offset + f.size() * 4);
  const mocap::NpyArray a = mocap::ReadNpy(dir + "/w.npy");
  ASSERT_EQ(a.size(), static_cast<std::int64_t>(f.size()));
  for (std::size_t i = 0; i < f.size(); ++i) ASSERT_EQ(a.f32()[i], f[i]);
}

TEST(Npy, CorruptFilesThrowParseError) {
  const std::string dir = mocap_test::TempDir("npy-bad");
  std::vector<std::int32_t> v = {1, 2, 3, 4};
  mocap::WriteNpy(dir + "/ok.npy", mocap::NpyType::Int32, {4}, v.data());
  std::string bytes;
  {
    std::ifstream in(dir + "/ok.npy", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& name, const std::string& b) {
    std::ofstream(dir + "/" + name, std::ios::binary) << b;
    return dir + "/" + name;
  };
  EXPECT_THROW(mocap::ReadNpy(write("short.npy", bytes.substr(0, bytes.size() - 3))),
               mocap::ParseError);
  EXPECT_THROW(mocap::ReadNpy(write("long.npy", bytes + "xxxx")), mocap::ParseError);
  EXPECT_THROW(mocap::ReadNpy(write("magic.npy", "\x93NUMPX" + bytes.substr(6))),
               mocap::ParseError);
  EXPECT_THROW(mocap::ReadNpy(write("head.npy", bytes.substr(0, 20))), mocap::ParseError);
  std::string huge = bytes;
  const std::size_t p = huge.find("(4,)");
  ASSERT_NE(p, std::string::npos);
  huge.replace(p, 4, "(9999999999999,)");
  EXPECT_THROW(mocap::ReadNpy(write("huge.npy", huge)), mocap::ParseError);
  EXPECT_THROW(mocap::ReadNpy(dir + "/missing.npy"), mocap::IoError);
}

TEST(Npy, StreamWriterChecksItsSizeAndLeavesNothingBehind) {
  const std::string dir = mocap_test::TempDir("npy-stream");
  std::vector<float> row(70, 1.5f);
  {
    mocap::NpyStreamWriter w(dir + "/s.npy", mocap::NpyType::Float32, {2, 70});
    w.Write(row.data(), row.size() * 4);
    EXPECT_THROW(w.Commit(), mocap::Error);  // one row short
  }
  {
    mocap::NpyStreamWriter w(dir + "/t.npy", mocap::NpyType::Float32, {1, 70});
    EXPECT_THROW(w.Write(std::vector<float>(71).data(), 71 * 4), mocap::Error);
  }
  EXPECT_TRUE(fs::is_empty(dir));  // neither the files nor temporaries remain
  {
    mocap::NpyStreamWriter w(dir + "/u.npy", mocap::NpyType::Float32, {2, 70});
    w.Write(row.data(), row.size() * 4);
    w.Write(row.data(), row.size() * 4);
    w.Commit();
  }
  const mocap::NpyArray a = mocap::ReadNpy(dir + "/u.npy");
  EXPECT_EQ(a.shape, (std::vector<std::int64_t>{2, 70}));
  EXPECT_EQ(a.f32()[139], 1.5f);
}

}  // namespace

namespace {

TEST(Npy, MemoryMapSeesNumpysValuesAndChecksTheSize) {
  REQUIRE_NUMPY();
  const std::string dir = mocap_test::TempDir("npy-map");
  // A header of format 1.0 and one of 2.0 (data at another offset); x.flat[i] = i * 0.5 - 7.
  Py("import numpy as np; d = '" + dir +
     "'; x = (np.arange(4 * 10 * 70) * 0.5 - 7).astype('<f4').reshape(4, 10, 70); "
     "np.save(d + '/v1.npy', x); "
     "np.lib.format.write_array(open(d + '/v2.npy', 'wb'), x, version=(2, 0)); "
     "np.save(d + '/empty.npy', np.zeros((0, 10, 70), dtype='<f4'))");
  for (const char* name : {"/v1.npy", "/v2.npy"}) {
    mocap::NpyMap m(dir + name);
    ASSERT_EQ(m.header().shape, (std::vector<std::int64_t>{4, 10, 70})) << name;
    ASSERT_EQ(m.size(), 2800);
    m.AdviseRandom();
    for (int i = 0; i < 2800; ++i) ASSERT_EQ(m.f32()[i], i * 0.5f - 7.0f) << name << " " << i;
    mocap::NpyMap moved = std::move(m);  // the mapping moves, the source is empty
    EXPECT_EQ(moved.f32()[2799], 2799 * 0.5f - 7.0f);
    EXPECT_EQ(m.data(), nullptr);
  }
  EXPECT_EQ(mocap::NpyMap(dir + "/empty.npy").data(), nullptr);
  // One byte short, or one too many: the header no longer matches the data.
  const auto size = fs::file_size(dir + "/v1.npy");
  fs::copy_file(dir + "/v1.npy", dir + "/short.npy");
  fs::resize_file(dir + "/short.npy", size - 1);
  EXPECT_THROW(mocap::NpyMap(dir + "/short.npy"), mocap::ParseError);
  fs::copy_file(dir + "/v1.npy", dir + "/long.npy");
  fs::resize_file(dir + "/long.npy", size + 1);
  EXPECT_THROW(mocap::NpyMap(dir + "/long.npy"), mocap::ParseError);
  EXPECT_THROW(mocap::NpyMap(dir + "/absent.npy"), mocap::IoError);
}

}  // namespace
