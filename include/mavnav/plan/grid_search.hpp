// Optimal search on the 26-connected voxel grid with a metric safety radius.
//
// A voxel is traversable when its centre's clearance is at least r (r = 0: simply not blocked). A
// move to one of the 26 neighbours costs 1, √2 or √3 voxels and is allowed only when every voxel
// of the move's bounding box is traversable — the Moving AI 3D rule, under which every point of
// the move keeps clearance ≥ r (see map/distance_field.hpp). The search state lives in flat arrays
// over the grid padded by one blocked layer (no bounds checks in the inner loop), stamped per query
// so nothing is cleared between queries; connected components of the traversable voxels are
// labelled once per radius, so an unreachable goal is answered without a search.
#pragma once

#include <chrono>
#include <map>
#include <optional>

#include "mavnav/plan/grid_moves.hpp"
#include "mavnav/plan/planner.hpp"

namespace mavnav::plan {

// Traversable voxels and their connected components for one radius (padded layout).
struct Traversability {
  double radius_m = 0.0;
  std::vector<std::uint8_t> traversable;
  std::vector<std::int32_t> component;  // 0 = not traversable
};

class GridSearch : public Planner {
 public:
  explicit GridSearch(const map::DistanceField& field);
  [[nodiscard]] std::string name() const override { return "astar"; }
  PlanResult plan(const PlanRequest& request) override;

  // Padded-grid helpers (public for tests and other grid planners).
  [[nodiscard]] std::int64_t padded_index(const map::Index3& v) const;
  [[nodiscard]] map::Index3 unpadded(std::int64_t padded) const;
  const Traversability& traversability(double radius_m);

  // The steps every grid planner shares. prepare() validates the query, resolves start and goal to
  // traversable voxels and rejects unreachable goals by their component; on failure it fills
  // `result` and returns nothing. budget_exceeded() is called once per expansion. complete() turns
  // a chain of padded voxel indices (start … goal; consecutive nodes joined by straight runs of
  // valid moves) into the result's waypoints, length and clearance.
  struct PreparedQuery {
    const Traversability* traversability = nullptr;
    std::int64_t start_node = 0;
    std::int64_t goal_node = 0;
    std::chrono::steady_clock::time_point started;
    std::chrono::steady_clock::time_point search_started;
  };
  std::optional<PreparedQuery> prepare(const PlanRequest& request, PlanResult& result);
  bool budget_exceeded(const PreparedQuery& query, const PlanRequest& request,
                       std::int64_t expanded, PlanResult& result) const;
  void complete(const PlanRequest& request, const PreparedQuery& query,
                const std::vector<std::int64_t>& nodes, PlanResult& result) const;
  void fail(const PreparedQuery& query, PlanStatus status, std::string reason,
            PlanResult& result) const;
  [[nodiscard]] const map::DistanceField& field() const { return field_; }

 private:
  struct HeapEntry {
    double f;
    double g;
    std::int64_t node;
  };
  const map::DistanceField& field_;
  map::Index3 padded_size_;
  std::int64_t stride_y_;
  std::int64_t stride_z_;
  std::map<double, std::unique_ptr<Traversability>> by_radius_;
  // Search workspace, reused across queries.
  std::vector<double> g_;
  std::vector<std::uint8_t> parent_;  // move index 0..25 into the node
  std::vector<std::uint32_t> stamp_;  // 2·query: seen this query; 2·query + 1: closed
  std::uint32_t query_ = 0;
  std::vector<HeapEntry> heap_;
  GridMoves moves_;
};

}  // namespace mavnav::plan
