#include "mavnav/map/map_io.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <fstream>

#include "mavnav/core/error.hpp"
#include "mavnav/map/generate.hpp"
#include "test_support.hpp"

namespace mavnav::map {
namespace {

std::filesystem::path write_text(const std::string& name, const std::string& text) {
  const auto path = test::temp_path(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

ErrorKind load_error_kind(const std::filesystem::path& path, const LoadOptions& options = {}) {
  try {
    (void)load_map(path, options);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos)
        << "message does not name the file: " << e.what();
    return e.kind();
  }
  ADD_FAILURE() << "no error for " << path;
  return ErrorKind::kIo;
}

TEST(MovingAi3d, HandWrittenMapPutsVoxelCentresOnIntegers) {
  const auto path = write_text("small.3dmap", "voxel 4 3 2\n1 2 0\n3 0 1\n");
  const LoadedMap map = load_map(path);
  EXPECT_EQ(map.format, MapFormat::kMovingAi3d);
  EXPECT_EQ(map.grid.size(), Index3(4, 3, 2));
  EXPECT_DOUBLE_EQ(map.grid.resolution(), 1.0);
  EXPECT_TRUE(map.grid.centre(Index3(1, 2, 0)).isApprox(Eigen::Vector3d(1, 2, 0)));
  EXPECT_EQ(map.grid.state(Index3(1, 2, 0)), VoxelState::kOccupied);
  EXPECT_EQ(map.grid.state(Index3(3, 0, 1)), VoxelState::kOccupied);
  EXPECT_EQ(map.grid.counts().occupied, 2);
  EXPECT_EQ(map.grid.counts().free, 22);
  EXPECT_EQ(map.grid.counts().unknown, 0);
}

TEST(MovingAi3d, FormatIsChosenByContentNotExtension) {
  const auto path = write_text("disguised.bt", "voxel 2 2 2\n0 0 0\n");
  EXPECT_EQ(detect_format(path), MapFormat::kMovingAi3d);
}

TEST(MovingAi3d, BadInputsAreRejectedWithTheFileNamed) {
  EXPECT_EQ(load_error_kind(write_text("empty.3dmap", "")), ErrorKind::kBadInput);
  EXPECT_EQ(load_error_kind(write_text("header.3dmap", "voxel 4 3\n")), ErrorKind::kBadInput);
  EXPECT_EQ(load_error_kind(write_text("neg.3dmap", "voxel 4 -3 2\n")), ErrorKind::kBadInput);
  EXPECT_EQ(load_error_kind(write_text("range.3dmap", "voxel 4 3 2\n1 3 0\n")),
            ErrorKind::kBadInput);
  EXPECT_EQ(load_error_kind(write_text("word.3dmap", "voxel 4 3 2\n1 x 0\n")),
            ErrorKind::kBadInput);
  EXPECT_EQ(load_error_kind(write_text("nan.3dmap", "voxel 4 3 2\nnan 1 0\n")),
            ErrorKind::kBadInput);
  EXPECT_EQ(load_error_kind(write_text("four.3dmap", "voxel 4 3 2\n1 1 0 1\n")),
            ErrorKind::kBadInput);
  EXPECT_EQ(load_error_kind(write_text("garbage.bin", std::string("\x01\x02\xff\x00zz", 6))),
            ErrorKind::kBadInput);
  EXPECT_EQ(load_error_kind("/nonexistent/map.bt"), ErrorKind::kIo);
}

TEST(MovingAi3d, MemoryLimitNamesTheMapSize) {
  const auto path = write_text("huge.3dmap", "voxel 100000 100000 100000\n");
  try {
    (void)load_map(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kResourceLimit);
    EXPECT_NE(std::string(e.what()).find("100000 x 100000 x 100000"), std::string::npos)
        << e.what();
  }
  LoadOptions tight;
  tight.memory_limit_bytes = 100;
  EXPECT_EQ(load_error_kind(write_text("small2.3dmap", "voxel 10 10 10\n"), tight),
            ErrorKind::kResourceLimit);
}

TEST(MovingAi3d, SharedBenchmarkMapsMatchTheirLineCounts) {
  for (const char* name : {"Simple.3dmap", "Complex.3dmap"}) {
    const auto path = test::shared_data(std::string("movingai3d/") + name);
    MAVNAV_REQUIRE_SHARED(path);
    std::ifstream in(path);
    std::string line;
    std::int64_t lines = 0;
    while (std::getline(in, line)) lines += line.empty() ? 0 : 1;
    const LoadedMap map = load_map(path);
    EXPECT_EQ(map.grid.counts().occupied, lines - 1) << name;
  }
}

// liboctomap's own leaf iteration, counted in finest-resolution voxels: the independent reference.
VoxelCounts octomap_counts(const std::filesystem::path& path) {
  octomap::OcTree tree(0.1);
  EXPECT_TRUE(tree.readBinary(path.string()));
  VoxelCounts c;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const auto side = std::int64_t{1} << (16 - it.getDepth());
    (tree.isNodeOccupied(*it) ? c.occupied : c.free) += side * side * side;
  }
  return c;
}

TEST(Octomap, SharedMapsMatchLiboctomapLeafCounts) {
  for (const char* name : {"euroc_power_plant_2015.bt", "euroc_stage2_leoc6_mavsaver.bt",
                           "asl_forest0.bt", "fr_078_tidyup.bt"}) {
    const auto path = test::shared_data(std::string("octomaps/") + name);
    MAVNAV_REQUIRE_SHARED(path);
    const LoadedMap map = load_map(path);
    const VoxelCounts expected = octomap_counts(path);
    const VoxelCounts got = map.grid.counts();
    EXPECT_EQ(map.format, MapFormat::kOctomapBinary);
    EXPECT_EQ(got.occupied, expected.occupied) << name;
    EXPECT_EQ(got.free, expected.free) << name;
    EXPECT_EQ(got.free + got.occupied + got.unknown, map.grid.voxel_count());
  }
}

TEST(Octomap, BundledPowerPlantIsAlignedToTheOctreeLattice) {
  const auto path = test::repo_path("data/euroc_power_plant_2015.bt");
  const LoadedMap map = load_map(path);
  EXPECT_DOUBLE_EQ(map.grid.resolution(), 0.25);
  EXPECT_TRUE(map.grid.bounds_min().isApprox(Eigen::Vector3d(-15, -35, 0)));
  EXPECT_TRUE(map.grid.bounds_max().isApprox(Eigen::Vector3d(35, 15, 50)));
  // Cross-check single voxels against liboctomap's search at the voxel centre.
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(path.string()));
  SplitMix64 rng(3);
  for (int i = 0; i < 2000; ++i) {
    const Index3 v(rng.integer(0, 199), rng.integer(0, 199), rng.integer(0, 199));
    const Eigen::Vector3d c = map.grid.centre(v);
    const octomap::OcTreeNode* node = tree.search(c.x(), c.y(), c.z());
    const VoxelState expected = node == nullptr             ? VoxelState::kUnknown
                                : tree.isNodeOccupied(node) ? VoxelState::kOccupied
                                                            : VoxelState::kFree;
    ASSERT_EQ(map.grid.state(v), expected) << v.transpose();
  }
}

TEST(Octomap, CropKeepsTheBoxOnly) {
  const auto path = test::repo_path("data/euroc_power_plant_2015.bt");
  LoadOptions options;
  options.crop = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(9.9, 4.9, 2.4));
  const LoadedMap map = load_map(path, options);
  EXPECT_EQ(map.grid.size(), Index3(40, 20, 10));
  EXPECT_TRUE(map.grid.origin().isApprox(Eigen::Vector3d(0, 0, 0)));
}

TEST(Octomap, TruncatedAndCorruptFilesAreRejected) {
  const auto path = test::repo_path("data/euroc_power_plant_2015.bt");
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000U);
  for (const std::size_t keep :
       {std::size_t{10}, std::size_t{120}, bytes.size() / 2, bytes.size() - 1}) {
    EXPECT_EQ(load_error_kind(write_text("cut.bt", bytes.substr(0, keep))), ErrorKind::kBadInput)
        << "kept " << keep << " bytes";
  }
  std::string wrong_size = bytes;
  const auto at = wrong_size.find("size ");
  wrong_size.replace(at, 5, "size 1");
  EXPECT_EQ(load_error_kind(write_text("size.bt", wrong_size)), ErrorKind::kBadInput);
  std::string wrong_id = bytes;
  wrong_id.replace(wrong_id.find("id OcTree"), 9, "id Foobar");
  EXPECT_EQ(load_error_kind(write_text("id.bt", wrong_id)), ErrorKind::kBadInput);
  std::string bad_res = bytes;
  bad_res.replace(bad_res.find("res "), 4, "res nan ");
  EXPECT_EQ(load_error_kind(write_text("res.bt", bad_res)), ErrorKind::kBadInput);
  // Random bytes after a valid header.
  std::string garbage = bytes.substr(0, bytes.find("data\n") + 5);
  SplitMix64 rng(1);
  for (int i = 0; i < 5000; ++i) garbage.push_back(static_cast<char>(rng.next() & 0xFF));
  EXPECT_EQ(load_error_kind(write_text("garbage.bt", garbage)), ErrorKind::kBadInput);
}

// A full binary tree, every inner node down to `inner_depth` with 8 inner children and those at
// `inner_depth` with 8 leaves: 2 bytes per inner node in the stream, so the file is small while
// the tree it describes is large.
std::string full_tree_bt(int inner_depth, std::int64_t* nodes) {
  std::string data;
  std::int64_t inner = 0;
  std::int64_t per_level = 1;
  for (int depth = 0; depth <= inner_depth; ++depth) inner += per_level, per_level *= 8;
  *nodes = inner + per_level;  // per_level is now 8^(inner_depth + 1): the leaves
  const auto node = [&](auto&& self, int depth) -> void {
    const char pairs = depth < inner_depth ? char(0xFF) : char(0x55);  // 11: inner, 01: leaf
    data += pairs;
    data += pairs;
    if (depth < inner_depth) {
      for (int child = 0; child < 8; ++child) self(self, depth + 1);
    }
  };
  node(node, 0);
  return "# Octomap OcTree binary file\nid OcTree\nsize " + std::to_string(*nodes) +
         "\nres 0.1\ndata\n" + data;
}

TEST(Octomap, TreeMemoryIsCheckedFromTheStreamBeforeTheTreeIsBuilt) {
  std::int64_t nodes = 0;
  const std::string text = full_tree_bt(4, &nodes);
  ASSERT_EQ(nodes, 4681 + 32768);  // Σ 8^k for k ≤ 4 inner nodes, 8^5 leaves
  ASSERT_LT(text.size(), 10'000U);
  const auto path = write_text("bomb.bt", text);
  // ≥ 37449 nodes of ≥ 16 bytes: at least 0.57 MiB of tree, refused under a 0.5 MiB limit.
  LoadOptions tight;
  tight.memory_limit_bytes = std::int64_t{1} << 19;
  try {
    (void)load_map(path, tight);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kResourceLimit);
    EXPECT_NE(std::string(e.what()).find("OctoMap tree of 37449 nodes"), std::string::npos)
        << e.what();
  }
  // Under the default limit the tree is read; its leaves then span 2^16 voxels per axis, which
  // the dense grid's own check refuses.
  try {
    (void)load_map(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kResourceLimit);
    EXPECT_NE(std::string(e.what()).find("map of 65536 x 65536 x 65536"), std::string::npos)
        << e.what();
  }
}

TEST(Octomap, WriterRoundTripsThroughLiboctomap) {
  VoxelGrid grid(Index3(12, 9, 7), 0.25, Eigen::Vector3d(-1.0, 0.5, 0.0), VoxelState::kFree);
  SplitMix64 rng(8);
  for (std::int64_t i = 0; i < grid.voxel_count(); ++i) {
    const double u = rng.uniform();
    if (u < 0.2) grid.set_state(i, VoxelState::kOccupied);
    if (u > 0.9) grid.set_state(i, VoxelState::kUnknown);
  }
  grid.set_state(Index3(0, 0, 0), VoxelState::kOccupied);  // pin the bounding box
  grid.set_state(Index3(11, 8, 6), VoxelState::kFree);
  const auto path = test::temp_path("roundtrip.bt");
  write_octomap_binary(grid, path);
  const LoadedMap back = load_map(path);
  ASSERT_EQ(back.grid.size(), grid.size());
  EXPECT_TRUE(back.grid.origin().isApprox(grid.origin()));
  for (std::int64_t i = 0; i < grid.voxel_count(); ++i) {
    ASSERT_EQ(back.grid.state(i), grid.state(i)) << grid.index_from_linear(i).transpose();
  }
  // And liboctomap reads it on its own.
  octomap::OcTree tree(0.1);
  EXPECT_TRUE(tree.readBinary(path.string()));
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.25);
}

TEST(Generate, SameSeedSameMapOtherSeedOtherMap) {
  for (const auto& name : map_kind_names()) {
    const MapKind kind = *parse_map_kind(name);
    const VoxelGrid a = generate_map({kind, 7, 0.5});
    const VoxelGrid b = generate_map({kind, 7, 0.5});
    const VoxelGrid c = generate_map({kind, 8, 0.5});
    ASSERT_EQ(a.size(), b.size());
    EXPECT_TRUE(std::equal(a.states().begin(), a.states().end(), b.states().begin())) << name;
    EXPECT_FALSE(std::equal(a.states().begin(), a.states().end(), c.states().begin())) << name;
    EXPECT_GE(a.bounds_max().x(), 49.0);
    EXPECT_GT(a.counts().occupied, a.size().x() * a.size().y()) << name << ": only the ground?";
    EXPECT_GT(a.counts().free, a.voxel_count() / 2) << name;
  }
}

}  // namespace
}  // namespace mavnav::map
