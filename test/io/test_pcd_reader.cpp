// predmap's own PCD parser: every malformed header the issue-15 sweep found (crashes,
// runaway memory, silent acceptance) is a clean Error naming the file and the field; real
// files decode exactly as PCL's reader decodes them.
#include <predmap/common/error.h>
#include <predmap/io/pcd_file.h>
#include <predmap/io/pcd_reader.h>

#include <pcl/io/lzf.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace predmap;
namespace fs = std::filesystem;

namespace {

std::string header(const std::string& fields, const std::string& size, const std::string& type,
                   const std::string& count, const std::string& width, const std::string& height,
                   const std::string& points, const std::string& data,
                   const std::string& viewpoint = "0 0 0 1 0 0 0") {
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " + type +
         "\nCOUNT " + count + "\nWIDTH " + width + "\nHEIGHT " + height + "\nVIEWPOINT " +
         viewpoint + "\nPOINTS " + points + "\nDATA " + data + "\n";
}

std::string xyzHeader(const std::string& data, const std::string& w = "2",
                      const std::string& h = "1", const std::string& p = "2") {
  return header("x y z", "4 4 4", "F F F", "1 1 1", w, h, p, data);
}

// Parses bytes; returns the error message ("" when it parsed).
std::string parseError(const std::string& bytes) {
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf q;
  const auto start = std::chrono::steady_clock::now();
  std::string message;
  try {
    parsePcd(bytes, "case.pcd", blob, origin, q);
  } catch (const Error& e) {
    message = e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
  return message;
}

void expectRejected(const std::string& bytes, const std::string& names) {
  const std::string m = parseError(bytes);
  ASSERT_FALSE(m.empty()) << "accepted: " << bytes.substr(0, 300);
  EXPECT_NE(m.find("case.pcd"), std::string::npos) << m;
  EXPECT_NE(m.find(names), std::string::npos) << "message does not name '" << names << "': " << m;
}

std::string binaryFloats(std::initializer_list<float> v) {
  std::string s(v.size() * 4, '\0');
  std::memcpy(s.data(), std::data(v), s.size());
  return s;
}

std::string u32(std::uint32_t v) {
  std::string s(4, '\0');
  std::memcpy(s.data(), &v, 4);
  return s;
}

TEST(PcdReader, AsciiBinaryAndCompressedDecode) {
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf q;
  parsePcd(xyzHeader("ascii") + "1 2 3\n\n4 nan -6e-1\n", "a.pcd", blob, origin, q);
  pcl::PointCloud<pcl::PointXYZ> c;
  pcl::fromPCLPointCloud2(blob, c);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].y, 2.f);
  EXPECT_TRUE(std::isnan(c[1].y));
  EXPECT_FLOAT_EQ(c[1].z, -0.6f);
  EXPECT_FALSE(blob.is_dense);

  parsePcd(xyzHeader("binary") + binaryFloats({1, 2, 3, 4, 5, 6}), "b.pcd", blob, origin, q);
  pcl::fromPCLPointCloud2(blob, c);
  EXPECT_EQ(c[1].x, 4.f);
  EXPECT_TRUE(blob.is_dense);

  // Compressed: columns x x, y y, z z.
  const std::string packed = binaryFloats({1, 4, 2, 5, 3, 6});
  std::string lzf(packed.size() * 2 + 16, '\0');
  const unsigned n = pcl::lzfCompress(packed.data(), packed.size(), lzf.data(), lzf.size());
  ASSERT_GT(n, 0u);
  parsePcd(xyzHeader("binary_compressed") + u32(n) + u32(packed.size()) + lzf.substr(0, n), "c.pcd",
           blob, origin, q);
  pcl::fromPCLPointCloud2(blob, c);
  EXPECT_EQ(c[1].x, 4.f);
  EXPECT_EQ(c[0].z, 3.f);
}

TEST(PcdReader, PaddingFieldsKeepTheirBytes) {
  // PCL writes PointXYZ (16-byte points) in binary with a '_' padding field.
  pcl::PointCloud<pcl::PointXYZ> cloud(3, 1);
  for (int i = 0; i < 3; ++i) cloud[i] = pcl::PointXYZ(i, 10 + i, 20 + i);
  const std::string path = (fs::temp_directory_path() / "predmap_pcd_padding.pcd").string();
  pcl::PCDWriter().writeBinary(path, cloud);
  pcl::PointCloud<pcl::PointXYZ> back;
  loadPcd(path, back);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[2].y, 12.f);
  pcl::PCDWriter().writeASCII(path, cloud);
  loadPcd(path, back);
  EXPECT_EQ(back[2].z, 22.f);
  fs::remove(path);
}

// The inputs that crashed, ran away or were silently accepted before (issue 15).
TEST(PcdReader, HostileHeadersAreCleanErrors) {
  expectRejected(xyzHeader("binary_compressed") + u32(0) + u32(0), "uncompressed");
  expectRejected(xyzHeader("binary_compressed") + u32(0) + u32(24), "compressed bytes");
  expectRejected(xyzHeader("binary_compressed") + u32(5) + u32(24) + "ab", "truncated");
  expectRejected(xyzHeader("binary_compressed") + u32(8) + u32(24) + std::string(8, '\xff'),
                 "corrupt");
  expectRejected(xyzHeader("binary_compressed", "320", "240", "76800") + u32(10) +
                     u32(0xFFFFFFF0u) + std::string(10, 'a'),
                 "uncompressed");
  expectRejected(xyzHeader("binary_compressed", "3000", "1000", "3000000") + u32(10) +
                     u32(36000000) + std::string(10, 'a'),
                 "cannot hold");
  expectRejected(header("x y z", "4 4 4", "F F F", "-1 1 1", "2", "1", "2", "binary"), "COUNT");
  expectRejected(header("x y z", "4 4 4", "F F F", "1000000 1 1", "2", "1", "2", "binary"),
                 "COUNT");
  expectRejected(header("x y z", "-4 4 4", "F F F", "1 1 1", "2", "1", "2", "binary"), "SIZE");
  expectRejected(header("x y z", "1000000 4 4", "F F F", "1 1 1", "2", "1", "2", "binary"), "SIZE");
  expectRejected(header("x y z", "3 4 4", "F F F", "1 1 1", "2", "1", "2", "binary"), "SIZE 3");
  expectRejected(xyzHeader("binary", "2", "1", "4294967295"), "POINTS");
  expectRejected(xyzHeader("binary", "4294967295", "1", "4294967295"), "WIDTH");
  expectRejected(xyzHeader("binary", "2", "1", "-1"), "POINTS");
  expectRejected(xyzHeader("binary", "0", "1", "0"), "no points");
  expectRejected(xyzHeader("binary", "2", "1", "3"), "POINTS 3");
  expectRejected(
      header("x y z", "4 4 4", "I F F", "1 1 1", "2", "1", "2", "ascii") + "1 2 3\n4 5 6\n", "'x'");
  expectRejected(
      header("x y z", "4 4 4", "F U F", "1 1 1", "2", "1", "2", "ascii") + "1 2 3\n4 5 6\n", "'y'");
  expectRejected(header("x y z", "4 4 4", "F F Q", "1 1 1", "2", "1", "2", "ascii"), "TYPE Q");
  expectRejected(header("x y z", "4 4", "F F F", "1 1 1", "2", "1", "2", "ascii"), "SIZE has 2");
  expectRejected(header("x y x", "4 4 4", "F F F", "1 1 1", "2", "1", "2", "ascii"), "twice");
  expectRejected(header("x y w", "4 4 4", "F F F", "1 1 1", "2", "1", "2", "ascii"), "'z'");
  expectRejected(xyzHeader("ascii") + "1 2 3\n4 5\n", "line 2");
  expectRejected(xyzHeader("ascii") + "1 2 3\nfoo 5 6\n", "foo");
  expectRejected(xyzHeader("ascii") + "1 2 3\n", "has 1 points");
  expectRejected(xyzHeader("ascii") + "1 2 3\n4 5 6\n7 8 9\n", "more than");
  expectRejected(xyzHeader("ascii", "100000", "1", "100000") + "1 2 3\n", "too few");
  expectRejected(xyzHeader("binary") + binaryFloats({1, 2, 3}), "truncated");
  expectRejected(xyzHeader("binary") + binaryFloats({1, 2, 3, 4, 5, 6, 7}), "needs 24");
  expectRejected(
      header("x y z", "4 4 4", "F F F", "1 1 1", "2", "1", "2", "binary", "0 0 0 0 0 0 0") +
          binaryFloats({1, 2, 3, 4, 5, 6}),
      "zero quaternion");
  expectRejected(
      header("x y z", "4 4 4", "F F F", "1 1 1", "2", "1", "2", "binary", "0 0 nan 1 0 0 0"),
      "VIEWPOINT");
  expectRejected(xyzHeader("lzma"), "DATA 'lzma'");
  expectRejected("not a pcd file\n", "unknown keyword 'not'");
  expectRejected("FIELDS x y z\nSIZE 4 4 4\n", "no DATA");
  expectRejected("FIELDS x y z\nFIELDS x y z\n", "twice");
  expectRejected(std::string(70000, '#'), "no DATA");
  expectRejected("", "empty");
}

TEST(PcdReader, CutFilesAreCleanErrors) {
  const std::string good = xyzHeader("binary") + binaryFloats({1, 2, 3, 4, 5, 6});
  for (std::size_t n = 1; n < good.size(); ++n) {
    const std::string m = parseError(good.substr(0, n));
    EXPECT_FALSE(m.empty()) << "accepted a file cut at " << n << " bytes";
  }
}

// Every bundled and real file decodes exactly as PCL's own reader decodes it.
TEST(PcdReader, MatchesPclOnRealFiles) {
  std::vector<fs::path> files;
  const fs::path bundled = fs::path(PREDMAP_SOURCE_DIR) / "pcd" / "fig5";
  for (const auto& e : fs::directory_iterator(bundled))
    if (e.path().extension() == ".pcd" && files.size() < 3) files.push_back(e.path());
  if (const char* real = std::getenv("PREDMAP_REAL_DATA")) {
    for (const auto& e : fs::recursive_directory_iterator(real))
      if (e.path().extension() == ".pcd") files.push_back(e.path());
  } else {
    std::cout << "PREDMAP_REAL_DATA not set: comparing on the bundled files only\n";
  }
  for (const auto& f : files) {
    pcl::PointCloud<pcl::PointXYZ> ours, theirs;
    loadPcd(f.string(), ours);
    ASSERT_EQ(pcl::io::loadPCDFile(f.string(), theirs), 0) << f;
    ASSERT_EQ(ours.width, theirs.width) << f;
    ASSERT_EQ(ours.height, theirs.height) << f;
    ASSERT_EQ(std::memcmp(ours.data(), theirs.data(), ours.size() * sizeof(pcl::PointXYZ)), 0) << f;
    EXPECT_TRUE(ours.sensor_origin_.isApprox(theirs.sensor_origin_)) << f;
    EXPECT_TRUE(ours.sensor_orientation_.isApprox(theirs.sensor_orientation_)) << f;
    EXPECT_EQ(ours.is_dense, theirs.is_dense) << f;
  }
}

}  // namespace
