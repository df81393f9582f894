// Scan clouds as PLY: written and read back exactly (float), other scanners' layouts (ascii,
// big-endian, double, no normals), and one-line errors for bad files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "sightline/core/error.hpp"
#include "sightline/io/scan_ply.hpp"

namespace sightline::io {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() / ("sightline_scanply_" + std::to_string(::getpid()) + name);
}

void write(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

std::string error_of(const fs::path& p) {
  try {
    (void)read_scan_ply(p);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ScanPly, RoundTrip) {
  ScanCloud c;
  c.frame = "scanner";
  for (int i = 0; i < 10000; ++i) {
    c.points.emplace_back(0.001 * i, -0.5 + 1e-4 * i, 0.25);
    c.normals.emplace_back(0, 0, 1);
    c.views.push_back(i % 7);
    c.cameras.push_back(std::uint8_t(i % 2));
  }
  const fs::path p = temp("rt.ply");
  write_scan_ply(p, c);
  const ScanCloud r = read_scan_ply(p);
  EXPECT_EQ(r.frame, "scanner");
  ASSERT_EQ(r.points.size(), c.points.size());
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    EXPECT_EQ(r.points[i], c.points[i].cast<float>().cast<double>());
    EXPECT_EQ(r.views[i], c.views[i]);
    EXPECT_EQ(r.cameras[i], c.cameras[i]);
  }
  fs::remove(p);
}

TEST(ScanPly, AsciiAndBigEndianDoubleClouds) {
  const fs::path a = temp("a.ply");
  write(a,
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
        "property double z\nproperty uchar red\nend_header\n1 2 3 255\n-1 0.5 4e-3 0\n");
  const ScanCloud ca = read_scan_ply(a);
  ASSERT_EQ(ca.points.size(), 2u);
  EXPECT_EQ(ca.points[1], Vec3(-1, 0.5, 4e-3));
  EXPECT_TRUE(ca.normals.empty());
  EXPECT_TRUE(ca.views.empty());
  EXPECT_EQ(ca.frame, "");
  const fs::path b = temp("b.ply");
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty double x\n"
      "property double y\nproperty double z\nend_header\n";
  for (double v : {0.125, -2.0, 3.5}) {
    char raw[8];
    std::memcpy(raw, &v, 8);
    for (int i = 7; i >= 0; --i) bytes += raw[i];
  }
  write(b, bytes);
  EXPECT_EQ(read_scan_ply(b).points.at(0), Vec3(0.125, -2.0, 3.5));
  fs::remove(a);
  fs::remove(b);
}

TEST(ScanPly, BadFilesGiveOneLineErrors) {
  const fs::path p = temp("bad.ply");
  EXPECT_THAT(error_of(p), HasSubstr("no such scan file"));
  write(p, "");
  EXPECT_THAT(error_of(p), HasSubstr("not a PLY file"));
  write(p,
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n1 2 3\n");
  EXPECT_THAT(error_of(p), HasSubstr("truncated"));
  write(p,
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
        "property float z\nend_header\nnan 2 3\n");
  EXPECT_THAT(error_of(p), HasSubstr("vertex 0 has a non-finite coordinate"));
  write(p,
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
        "end_header\n1 2\n");
  EXPECT_THAT(error_of(p), HasSubstr("no x, y, z"));
  write(p,
        "ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty float x\n"
        "property float y\nproperty float z\nend_header\nabc");
  EXPECT_THAT(error_of(p), HasSubstr("truncated"));
  for (const std::string& e : {error_of(p)}) EXPECT_EQ(e.find('\n'), std::string::npos);
  fs::remove(p);
}

}  // namespace
}  // namespace sightline::io
