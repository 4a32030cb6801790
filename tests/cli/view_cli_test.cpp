// `mavnav view`, `mavnav plot` and `plan --view` from the command line: the page carries what the
// plan's own JSON says, and bad inputs exit 2 with a message naming the problem.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_support.hpp"

namespace mavnav {
namespace {

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The scene the page will draw, as embedded in viewer/template.html.
nlohmann::json embedded_scene(const std::string& page) {
  const std::string open = "id=\"scene-data\">";
  const std::size_t a = page.find(open);
  const std::size_t b = page.find("</script>", a);
  if (a == std::string::npos || b == std::string::npos) return {};
  return nlohmann::json::parse(page.substr(a + open.size(), b - a - open.size()));
}

bool viewer_installed() {
  return std::filesystem::exists(
      test::repo_path("viewer/node_modules/three/build/three.module.js"));
}

TEST(ViewCli, PlanViewEmbedsThePlannedPathAndTrajectory) {
  if (!viewer_installed()) GTEST_SKIP() << "three.js missing: run scripts/install-deps";
  const auto page = test::temp_path("plan_view.html");
  const auto plan = test::temp_path("plan_view.json");
  const auto r = test::run_cli("plan " + test::bundled_power_plant_map() +
                               " --start 0,0,1 --goal -14,-8,5 --trajectory --vmax 3 --amax 3 -o " +
                               plan.string() + " --view " + page.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto plan_json = nlohmann::json::parse(read_text(plan));
  const auto scene = embedded_scene(read_text(page));
  ASSERT_FALSE(scene.is_null()) << "no scene data in " << page;
  EXPECT_EQ(scene["path"].size(), plan_json["waypoints"].size());
  EXPECT_EQ(scene["path"].front(), nlohmann::json({0.0, 0.0, 1.0}));
  EXPECT_EQ(scene["path"].back(), nlohmann::json({-14.0, -8.0, 5.0}));
  EXPECT_DOUBLE_EQ(scene["radius"].get<double>(), 0.5);
  EXPECT_GT(scene["occupied"]["count"].get<int>(), 1000);
  // The trajectory at the default 100 Hz: one sample per 10 ms of its duration, plus the end.
  const double duration = plan_json["trajectory"]["duration_s"].get<double>();
  EXPECT_NEAR(scene["trajectory"]["count"].get<double>(), duration * 100.0, 2.0);
}

TEST(ViewCli, ViewAndPlotOfAFlight) {
  if (!viewer_installed()) GTEST_SKIP() << "three.js missing: run scripts/install-deps";
  const auto log = test::temp_path("view_flight.csv");
  ASSERT_EQ(test::run_cli("fly --task t4.1 --seed 1 --log " + log.string()).exit_code, 0);
  const auto page = test::temp_path("view_flight.html");
  const auto view = test::run_cli("view " + test::bundled_power_plant_map() + " --log " +
                                  log.string() + " -o " + page.string());
  ASSERT_EQ(view.exit_code, 0) << view.out;
  const auto scene = embedded_scene(read_text(page));
  ASSERT_FALSE(scene.is_null());
  EXPECT_TRUE(scene.contains("flight")) << scene.dump().substr(0, 400);

  const auto svg = test::temp_path("view_flight.svg");
  const auto plot = test::run_cli("plot " + log.string() + " -o " + svg.string());
  ASSERT_EQ(plot.exit_code, 0) << plot.out;
  const std::string text = read_text(svg);
  EXPECT_EQ(text.rfind("<?xml", 0), 0u) << text.substr(0, 80);
  EXPECT_NE(text.find("</svg>"), std::string::npos);
}

TEST(ViewCli, FlyViewEmbedsTheFlownTrack) {
  if (!viewer_installed()) GTEST_SKIP() << "three.js missing: run scripts/install-deps";
  const auto page = test::temp_path("fly_view.html");
  const auto r = test::run_cli("fly --task t4.1 --seed 1 --json --view " + page.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto flight = nlohmann::json::parse(r.out);
  const auto scene = embedded_scene(read_text(page));
  ASSERT_FALSE(scene.is_null()) << "no scene data in " << page;
  // The mission's start and its published waypoints stand for the path.
  EXPECT_EQ(scene["path"].size(), flight["waypoints"].size() + 1);
  ASSERT_TRUE(scene.contains("flight"));
  // The 100 Hz log of the whole simulated flight (thinned only beyond 20,000 samples).
  EXPECT_GT(scene["flight"]["count"].get<double>(), 1000.0);
}

TEST(ViewCli, BadInputsExitTwoNamingTheProblem) {
  const auto page = test::temp_path("bad_view.html");
  const auto missing_plan = test::run_cli("view " + test::bundled_power_plant_map() +
                                              " --plan /nonexistent/plan.json -o " + page.string(),
                                          true);
  EXPECT_EQ(missing_plan.exit_code, 2);
  EXPECT_NE(missing_plan.out.find("/nonexistent/plan.json"), std::string::npos) << missing_plan.out;
  const auto no_viewer = test::run_cli("view " + test::bundled_power_plant_map() +
                                           " --viewer-dir /nonexistent/viewer -o " + page.string(),
                                       true);
  EXPECT_EQ(no_viewer.exit_code, 2);
  EXPECT_NE(no_viewer.out.find("/nonexistent/viewer"), std::string::npos) << no_viewer.out;
  const auto missing_log = test::run_cli("plot /nonexistent/log.csv -o /tmp/x.svg", true);
  EXPECT_EQ(missing_log.exit_code, 2);
  EXPECT_NE(missing_log.out.find("/nonexistent/log.csv"), std::string::npos) << missing_log.out;
}

}  // namespace
}  // namespace mavnav
