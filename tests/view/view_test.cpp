#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mavnav/core/error.hpp"
#include "mavnav/view/view.hpp"

namespace mavnav::view {
namespace {

using map::Index3;
using map::VoxelGrid;
using map::VoxelState;

void fill_box(VoxelGrid& grid, const Index3& lo, const Index3& hi) {
  for (int z = lo.z(); z < hi.z(); ++z)
    for (int y = lo.y(); y < hi.y(); ++y)
      for (int x = lo.x(); x < hi.x(); ++x) grid.set_state(Index3(x, y, z), VoxelState::kOccupied);
}

TEST(VisibleCubes, SolidBlockHidesOnlyItsCentre) {
  VoxelGrid grid(Index3(7, 7, 7), 0.5, Eigen::Vector3d::Zero(), VoxelState::kFree);
  fill_box(grid, Index3(2, 2, 2), Index3(5, 5, 5));
  EXPECT_EQ(visible_cubes(grid, VoxelState::kOccupied, 1, true).size(), 26u);  // 27 − centre
  EXPECT_EQ(visible_cubes(grid, VoxelState::kOccupied, 1, false).size(), 27u);
}

TEST(VisibleCubes, GridBorderCountsAsExposed) {
  // A grid completely occupied: only the 3×3×3 = 27 minus its 1 interior voxel are drawn.
  VoxelGrid grid(Index3(3, 3, 3), 1.0, Eigen::Vector3d::Zero(), VoxelState::kOccupied);
  EXPECT_EQ(visible_cubes(grid, VoxelState::kOccupied, 1, true).size(), 26u);
}

TEST(VisibleCubes, CoarseLevelMergesBlocks) {
  VoxelGrid grid(Index3(8, 8, 8), 0.25, Eigen::Vector3d::Zero(), VoxelState::kFree);
  fill_box(grid, Index3(0, 0, 0), Index3(4, 4, 4));        // exactly 2×2×2 cubes of level 2
  grid.set_state(Index3(7, 7, 7), VoxelState::kOccupied);  // one voxel makes a whole level-2 cube
  const auto cubes = visible_cubes(grid, VoxelState::kOccupied, 2, true);
  ASSERT_EQ(cubes.size(), 9u);
  EXPECT_EQ(cubes.back(), (std::array<std::uint16_t, 3>{3, 3, 3}));
  // Level 4: cube (0,0,0) covers the block, cube (1,1,1) the lone voxel.
  EXPECT_EQ(visible_cubes(grid, VoxelState::kOccupied, 4, true).size(), 2u);
}

TEST(VisibleCubes, ChooseLevelPicksTheFinestThatFits) {
  VoxelGrid grid(Index3(16, 16, 1), 1.0, Eigen::Vector3d::Zero(), VoxelState::kOccupied);
  std::vector<std::array<std::uint16_t, 3>> cubes;
  // 256 exposed voxels at level 1, 64 at level 2, 16 at level 4.
  EXPECT_EQ(choose_level(grid, VoxelState::kOccupied, true, 256, cubes), 1);
  EXPECT_EQ(cubes.size(), 256u);
  EXPECT_EQ(choose_level(grid, VoxelState::kOccupied, true, 255, cubes), 2);
  EXPECT_EQ(cubes.size(), 64u);
  EXPECT_EQ(choose_level(grid, VoxelState::kOccupied, true, 20, cubes), 4);
  EXPECT_EQ(cubes.size(), 16u);
  EXPECT_THROW(choose_level(grid, VoxelState::kOccupied, true, 0, cubes), Error);
}

ViewerAssets stub_assets() {
  ViewerAssets a;
  a.template_html =
      "<title>{{TITLE}}</title><data>{{SCENE_DATA}}</data><core>{{THREE_CORE}}</core>"
      "<module>{{THREE_MODULE}}</module><js>{{VIEWER_JS}}</js>{{UNKNOWN_KEY}}";
  a.viewer_js = "run({{TITLE}});";
  a.three_core_js = "export const A = '</script>';";
  a.three_module_js = "import {A} from './three.core.js';";
  return a;
}

std::string between(const std::string& text, const std::string& open, const std::string& close) {
  const std::size_t a = text.find(open);
  const std::size_t b = text.find(close, a);
  if (a == std::string::npos || b == std::string::npos) return {};
  return text.substr(a + open.size(), b - a - open.size());
}

TEST(ViewHtml, InlinesEscapedDataAndSources) {
  VoxelGrid grid(Index3(7, 7, 7), 0.5, Eigen::Vector3d(-1, -2, 0), VoxelState::kFree);
  fill_box(grid, Index3(2, 2, 2), Index3(5, 5, 5));
  ViewScene scene;
  scene.title = "a <b> & {{SCENE_DATA}}";
  scene.path = {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(2, 0, 1)};
  scene.safety_radius_m = 0.4;
  scene.metrics = {{"note", "</script><script>alert(1)</script>"}};
  std::ostringstream out;
  const ViewStats stats = write_view_html(out, grid, scene, stub_assets());
  const std::string page = out.str();
  EXPECT_EQ(stats.occupied.instances, 26u);
  EXPECT_EQ(stats.occupied.level, 1);
  EXPECT_EQ(stats.path_points, 3u);
  EXPECT_EQ(stats.bytes, page.size());
  // Nothing inlined can close the <script> element it lives in.
  EXPECT_EQ(page.find("</script"), std::string::npos);
  EXPECT_EQ(between(page, "<title>", "</title>"), "a &lt;b&gt; &amp; {{SCENE_DATA}}");
  EXPECT_EQ(between(page, "<js>", "</js>"),
            "run({{TITLE}});");  // substituted text is not rescanned
  EXPECT_NE(page.find("{{UNKNOWN_KEY}}"), std::string::npos);
  const auto data = nlohmann::json::parse(between(page, "<data>", "</data>"));
  EXPECT_EQ(data["occupied"]["count"], 26);
  EXPECT_EQ(data["occupied"]["cubes"].get<std::string>().size(), 4 * ((26 * 6 + 2) / 3));
  EXPECT_EQ(data["path"].size(), 3u);
  EXPECT_DOUBLE_EQ(data["radius"].get<double>(), 0.4);
  EXPECT_EQ(data["bounds_max"][0].get<double>(), 2.5);
  EXPECT_EQ(data["metrics"][0][1], "</script><script>alert(1)</script>");
  EXPECT_EQ(nlohmann::json::parse(between(page, "<core>", "</core>")).get<std::string>(),
            "export const A = '</script>';");
}

TEST(ViewHtml, ThinsLongFlightsByConstantStride) {
  VoxelGrid grid(Index3(4, 4, 4), 1.0, Eigen::Vector3d::Zero(), VoxelState::kFree);
  ViewScene scene;
  for (int i = 0; i < 1001; ++i) {
    FlightLogRow row;
    row.t = i * 0.01;
    scene.flight.rows.push_back(row);
  }
  ViewOptions options;
  options.max_flight_samples = 100;
  std::ostringstream out;
  // Stride ⌈1001/100⌉ = 11 keeps rows 0, 11, …, 990 (91 rows) plus the last one.
  EXPECT_EQ(write_view_html(out, grid, scene, stub_assets(), options).flight_points, 92u);
}

TEST(ViewHtml, RejectsBadInput) {
  VoxelGrid grid(Index3(4, 4, 4), 1.0, Eigen::Vector3d::Zero(), VoxelState::kFree);
  std::ostringstream out;
  ViewScene scene;
  scene.path = {Eigen::Vector3d(0, std::nan(""), 0)};
  EXPECT_THROW(write_view_html(out, grid, scene, stub_assets()), Error);
  ViewerAssets missing = stub_assets();
  missing.template_html = "{{TITLE}}";
  try {
    (void)write_view_html(out, grid, ViewScene{}, missing);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("{{SCENE_DATA}}"), std::string::npos) << e.what();
  }
  ViewerAssets closing = stub_assets();
  closing.viewer_js = "x = '</script>';";
  EXPECT_THROW(write_view_html(out, grid, ViewScene{}, closing), Error);
}

TEST(ViewAssets, MissingFilesNameTheFileAndTheFix) {
  const auto dir = std::filesystem::temp_directory_path() / "mavnav_view_assets_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  try {
    (void)load_viewer_assets(dir);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kIo);
    EXPECT_NE(std::string(e.what()).find("template.html"), std::string::npos);
  }
  std::ofstream(dir / "template.html") << "t";
  std::ofstream(dir / "viewer.js") << "v";
  try {
    (void)load_viewer_assets(dir);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("npm ci"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(ViewAssets, RepositoryTemplateHasEveryPlaceholder) {
  const std::filesystem::path viewer = std::filesystem::path(MAVNAV_SOURCE_DIR) / "viewer";
  ViewerAssets assets = stub_assets();
  std::ifstream in(viewer / "template.html");
  ASSERT_TRUE(in) << "viewer/template.html is part of the repository";
  std::stringstream text;
  text << in.rdbuf();
  assets.template_html = text.str();
  VoxelGrid grid(Index3(2, 2, 2), 1.0, Eigen::Vector3d::Zero(), VoxelState::kOccupied);
  std::ostringstream out;
  EXPECT_NO_THROW(write_view_html(out, grid, ViewScene{}, assets));
}

}  // namespace
}  // namespace mavnav::view
