#pragma once
/// \file grid.h
/// Uniform grid: resolution from the density heuristic (cells ~ lambda x N), triangles assigned
/// to every cell their (slightly grown) bounding box touches, 3D-DDA traversal (Amanatides and
/// Woo) that stops once the closest hit provably lies before every later cell.
#include <array>
#include <vector>

#include "boxwood/accel/accel.h"

namespace boxwood {

class Grid final : public Accel {
public:
    /// Builds over `triangles` (degenerate ones are skipped and counted) with options.grid_lambda,
    /// grid_max_resolution and max_references.
    Grid(std::span<const Triangle> triangles, const BuildOptions& options);

    Hit intersect(const Ray& ray) const override;
    bool occluded(const Ray& ray) const override;
    Hit intersect_counted(const Ray& ray, TraversalCounters& counters) const override;
    AccelStats stats() const override { return stats_; }

    /// Cells per axis (x, y, z); cell (x, y, z) has index x + rx * (y + ry * z).
    std::array<int, 3> resolution() const { return res_; }
    /// Kept-triangle indices of cell `cell` (see triangles() and prim_ids()).
    std::span<const std::uint32_t> cell(std::size_t cell) const {
        return {refs_.data() + cell_start_[cell], refs_.data() + cell_start_[cell + 1]};
    }
    std::size_t cell_count() const { return cell_start_.empty() ? 0 : cell_start_.size() - 1; }
    /// The grid box (double) and cell size per axis.
    const double* lo() const { return lo_; }
    const double* cell_size() const { return cell_size_; }
    const std::vector<Triangle>& triangles() const { return triangles_; }
    const std::vector<std::uint32_t>& prim_ids() const { return prim_ids_; }

    /// The cells a ray visits, in visiting order, up to the first `limit` (for tests).
    std::vector<std::size_t> visit_order(const Ray& ray, std::size_t limit) const;

private:
    /// The DDA walk; visitor(cell index, t_exit) returns true to stop.
    template <typename Visitor>
    void walk(const Ray& ray, Visitor&& visitor) const;
    template <TriangleTest Test, bool AnyHit, bool Count>
    bool trace(const Ray& ray, Hit& hit, TraversalCounters* counters) const;

    std::vector<Triangle> triangles_;      ///< non-degenerate triangles, scene order
    std::vector<std::uint32_t> prim_ids_;  ///< their primitive ids
    std::vector<std::uint32_t> cell_start_;  ///< cells + 1 offsets into refs_
    std::vector<std::uint32_t> refs_;      ///< kept-triangle indices, cell by cell
    std::vector<std::uint64_t> occupied_;  ///< one bit per cell: 1 if it holds any triangle
    std::array<int, 3> res_{0, 0, 0};
    double lo_[3] = {0, 0, 0}, hi_[3] = {0, 0, 0}, cell_size_[3] = {1, 1, 1}, inv_cell_[3] = {1, 1, 1};
    TriangleTest test_;
    AccelStats stats_;
};

}  // namespace boxwood
