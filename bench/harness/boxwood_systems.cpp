// boxwood's rows: any accelerator built through the public build_accel(), answered through the
// public single-ray Accel interface (one virtual call per ray, as every client pays).
#include <algorithm>
#include <chrono>

#include "boxwood/accel/accel.h"
#include "systems.h"

namespace boxwood::bench {

std::string System::label() const {
    std::string s = system + " " + accel;
    if (!builder.empty()) s += " " + builder;
    s += " " + kernel;
    if (!order.empty()) s += " " + order;
    return s + " x" + std::to_string(threads);
}

namespace {

class BoxwoodSystem final : public System {
public:
    BoxwoodSystem(std::span<const Triangle> triangles, const BuildOptions& options, int build_reps,
                  double build_budget_ms) {
        // Repeat small builds (median reported) while they stay under the time budget.
        double spent = 0.0;
        for (int r = 0; r < std::max(build_reps, 1); ++r) {
            accel_.reset();  // free the previous copy before timing the next build
            accel_ = build_accel(triangles, options);
            const double ms = accel_->stats().build_ms;
            build_ms.push_back(ms);
            spent += ms;
            if (spent + ms > build_budget_ms) break;
        }
        const AccelStats s = accel_->stats();
        system = "boxwood";
        accel = s.accel;
        builder = s.builder;
        const bool bvh = s.accel == "bvh";
        // `single` is the default path (auto width and ISA, iterative, distance order): the
        // fastest one-ray kernel; every other configuration is named after what it runs.
        BuildOptions fastest;
        const bool is_fastest = options.kernel == TraversalKernel::iterative &&
                                options.order == TraversalOrder::distance &&
                                resolve_bvh_width(options) == resolve_bvh_width(fastest) &&
                                (s.width == 2 || resolve_simd_isa(options.isa) == resolve_simd_isa(fastest.isa));
        if (!bvh) kernel = "single";
        else if (options.kernel == TraversalKernel::recursive) kernel = "recursive";
        else if (is_fastest && options.order == TraversalOrder::distance) kernel = "single";
        else if (s.width == 2) kernel = "bvh2";
        else kernel = "wide" + std::to_string(s.width) + "-" + s.isa;
        if (bvh) {
            width = s.width;
            isa = s.isa;
        }
        order = bvh ? to_string(options.order) : "";
        triangle_test = to_string(options.triangle_test);
        threads = options.threads;
        sah_cost = s.sah_cost;
        bytes = s.bytes;
        nodes = s.nodes;
        leaves = s.leaves;
        max_depth = s.max_depth;
        sampled = s.accel == "brute";
    }

    void trace(const Workload& w, std::size_t begin, std::size_t end, PassOutput out) const override {
        const Accel& a = *accel_;
        const Ray* rays = w.rays.data();
        if (w.any_hit) {
            for (std::size_t i = begin; i < end; ++i) out.occluded[i] = a.occluded(rays[i]) ? 1 : 0;
        } else {
            for (std::size_t i = begin; i < end; ++i) out.hits[i] = a.intersect(rays[i]);
        }
    }
    Hit intersect_one(const Ray& ray) const override { return accel_->intersect(ray); }
    bool occluded_one(const Ray& ray) const override { return accel_->occluded(ray); }
    bool count_one(const Ray& ray, TraversalCounters& counters) const override {
        accel_->intersect_counted(ray, counters);
        return true;
    }

    const Accel& structure() const { return *accel_; }

private:
    std::unique_ptr<Accel> accel_;
};

/// boxwood's packet rows: the default BVH answered through Accel::intersect_packet, 4x4 (16
/// lanes) or 4x2 (8 lanes) pixel tiles of the primary image, `lanes` consecutive rays elsewhere.
class BoxwoodPacketSystem final : public System {
public:
    BoxwoodPacketSystem(std::span<const Triangle> triangles, const BuildOptions& options, int lanes, int build_reps,
                        double build_budget_ms)
        : single_(triangles, options, build_reps, build_budget_ms), lanes_(lanes) {
        static_cast<System&>(*this) = static_cast<const System&>(single_);  // identity and build results
        kernel = "packet" + std::to_string(lanes);
    }

    bool supports(const Workload& w) const override {
        return w.name == "primary" || w.name == "file";
    }
    void prepare(const Workload& w) override { groups_ = packet_groups(w, lanes_); }
    std::size_t work_items(const Workload&) const override { return groups_.size() / std::size_t(lanes_); }

    void trace(const Workload& w, std::size_t begin, std::size_t end, PassOutput out) const override {
        const Accel& a = single_.structure();
        const std::size_t lanes = std::size_t(lanes_);
        for (std::size_t p = begin; p < end; ++p) {
            const std::uint32_t* idx = groups_.data() + lanes * p;
            // The rays are gathered into a packet (the tile's rows are apart in the ray array).
            Ray rays[max_packet_rays];
            Hit hits[max_packet_rays];
            std::uint32_t active = 0;
            for (std::size_t k = 0; k < lanes; ++k) {
                if (idx[k] == no_ray) continue;
                rays[k] = w.rays[idx[k]];
                active |= 1u << k;
            }
            if (w.any_hit) {
                const std::uint32_t occ = a.occluded_packet({rays, lanes}, active);
                for (std::size_t k = 0; k < lanes; ++k)
                    if (active >> k & 1u) out.occluded[idx[k]] = std::uint8_t(occ >> k & 1u);
            } else {
                a.intersect_packet({rays, lanes}, active, {hits, lanes});
                for (std::size_t k = 0; k < lanes; ++k)
                    if (active >> k & 1u) out.hits[idx[k]] = hits[k];
            }
        }
    }
    // The checks go through the packet kernel with one active lane (the whole-workload
    // agreement with Embree's single-ray row covers full packets).
    Hit intersect_one(const Ray& ray) const override {
        Hit hit;
        single_.structure().intersect_packet({&ray, 1}, 1u, {&hit, 1});
        return hit;
    }
    bool occluded_one(const Ray& ray) const override { return single_.structure().occluded_packet({&ray, 1}, 1u) != 0; }

private:
    BoxwoodSystem single_;
    int lanes_;
    std::vector<std::uint32_t> groups_;  ///< ray index per lane, `lanes_` per packet
};

}  // namespace

std::unique_ptr<System> make_boxwood_packet_system(std::span<const Triangle> triangles, const BuildOptions& options,
                                                   int lanes, int build_reps, double build_budget_ms) {
    return std::make_unique<BoxwoodPacketSystem>(triangles, options, lanes, build_reps, build_budget_ms);
}

std::unique_ptr<System> make_boxwood_system(std::span<const Triangle> triangles, const BuildOptions& options,
                                            int build_reps, double build_budget_ms) {
    return std::make_unique<BoxwoodSystem>(triangles, options, build_reps, build_budget_ms);
}

}  // namespace boxwood::bench
