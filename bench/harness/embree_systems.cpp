// Embree 3 rows: rtcIntersect1/rtcOccluded1 (kernel "single") and rtcIntersect16 (kernel
// "packet16") over one scene built from the same triangle array boxwood gets. Compiled to stubs
// that throw when the build has no Embree (BOXWOOD_HAVE_EMBREE undefined).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>

#include "boxwood/core/error.h"
#include "bench_harness.h"
#include "systems.h"

#if BOXWOOD_HAVE_EMBREE
#include <embree3/rtcore.h>
#endif

namespace boxwood::bench {

#if BOXWOOD_HAVE_EMBREE

bool embree_available() { return true; }

struct EmbreeScene {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    int threads = 1;
    std::vector<double> build_ms;
    std::atomic<std::int64_t> live_bytes{0};  ///< from the device's memory monitor
    std::int64_t bytes = 0;                   ///< live bytes once the scene is committed

    ~EmbreeScene() { release(); }
    void release() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
        scene = nullptr;
        device = nullptr;
    }
};

namespace {

bool memory_monitor(void* user, ssize_t bytes, bool /*post*/) {
    static_cast<EmbreeScene*>(user)->live_bytes += std::int64_t(bytes);
    return true;  // never refuse an allocation
}

void check_device(RTCDevice device, const char* what) {
    const RTCError error = rtcGetDeviceError(device);
    if (error != RTC_ERROR_NONE) throw Error(std::string("embree: ") + what + " failed (error " +
                                             std::to_string(int(error)) + ")");
}

/// One Embree build: device, scene, one triangle-soup geometry, commit.
void build_once(EmbreeScene& s, std::span<const Triangle> triangles) {
    s.release();
    s.live_bytes = 0;
    const std::string config = "threads=" + std::to_string(s.threads) + ",verbose=0";
    s.device = rtcNewDevice(config.c_str());
    if (!s.device) throw Error("embree: rtcNewDevice failed");
    rtcSetDeviceMemoryMonitorFunction(s.device, memory_monitor, &s);
    s.scene = rtcNewScene(s.device);
    RTCGeometry geometry = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    const std::size_t n = triangles.size();
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n));
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n));
    check_device(s.device, "buffer allocation");
    // A triangle soup in primitive-id order, so Embree's primID is boxwood's prim id.
    for (std::size_t i = 0; i < n; ++i) {
        std::memcpy(vertices + 9 * i, &triangles[i], 9 * sizeof(float));
        indices[3 * i] = unsigned(3 * i);
        indices[3 * i + 1] = unsigned(3 * i + 1);
        indices[3 * i + 2] = unsigned(3 * i + 2);
    }
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(s.scene, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(s.scene);
    check_device(s.device, "scene commit");
    s.bytes = s.live_bytes;
}

void set_ray(RTCRay& r, const Ray& ray) {
    r.org_x = ray.org.x;
    r.org_y = ray.org.y;
    r.org_z = ray.org.z;
    r.tnear = ray.tmin;
    r.dir_x = ray.dir.x;
    r.dir_y = ray.dir.y;
    r.dir_z = ray.dir.z;
    r.time = 0.0f;
    r.tfar = ray.tmax;
    r.mask = ~0u;
    r.id = 0;
    r.flags = 0;
}

class EmbreeRow : public System {
public:
    explicit EmbreeRow(std::shared_ptr<EmbreeScene> scene, const char* kernel_name) : scene_(std::move(scene)) {
        system = "embree";
        accel = "bvh";
        builder = "default";  // RTC_BUILD_QUALITY_MEDIUM, no scene flags
        kernel = kernel_name;
        triangle_test = "embree";
        threads = scene_->threads;
        build_ms = scene_->build_ms;
        bytes = std::uint64_t(std::max<std::int64_t>(scene_->bytes, 0));
    }

protected:
    std::shared_ptr<EmbreeScene> scene_;
};

class EmbreeSingle final : public EmbreeRow {
public:
    using EmbreeRow::EmbreeRow;

    void trace(const Workload& w, std::size_t begin, std::size_t end, PassOutput out) const override {
        const Ray* rays = w.rays.data();
        if (w.any_hit) {
            for (std::size_t i = begin; i < end; ++i) out.occluded[i] = occluded_one(rays[i]) ? 1 : 0;
        } else {
            for (std::size_t i = begin; i < end; ++i) out.hits[i] = intersect_one(rays[i]);
        }
    }
    Hit intersect_one(const Ray& ray) const override {
        if (!is_valid_ray(ray)) return {};  // boxwood's contract: invalid rays miss
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        RTCRayHit rh;
        set_ray(rh.ray, ray);
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene_->scene, &context, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return {};
        return {rh.ray.tfar, rh.hit.primID, rh.hit.u, rh.hit.v};
    }
    bool occluded_one(const Ray& ray) const override {
        if (!is_valid_ray(ray)) return false;
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        RTCRay r;
        set_ray(r, ray);
        rtcOccluded1(scene_->scene, &context, &r);
        return r.tfar < 0.0f;  // Embree sets tfar to -inf on a hit
    }
};

class EmbreePacket16 final : public EmbreeRow {
public:
    using EmbreeRow::EmbreeRow;

    bool supports(const Workload& w) const override { return !w.any_hit && (w.name == "primary" || w.name == "file"); }

    void prepare(const Workload& w) override { groups_ = packet_groups(w, 16); }  // 4x4 pixel tiles
    std::size_t work_items(const Workload&) const override { return groups_.size() / 16; }

    void trace(const Workload& w, std::size_t begin, std::size_t end, PassOutput out) const override {
        for (std::size_t p = begin; p < end; ++p) trace_packet(w.rays.data(), groups_.data() + 16 * p, out.hits.data());
    }
    Hit intersect_one(const Ray& ray) const override {
        // A packet with one active lane: checks the packet code path itself.
        std::uint32_t lanes[16];
        std::fill(lanes, lanes + 16, no_ray);
        lanes[0] = 0;
        Hit hit;
        trace_packet(&ray, lanes, &hit);
        return hit;
    }
    bool occluded_one(const Ray& ray) const override { return false; }  // never asked: see supports()

private:

    void trace_packet(const Ray* rays, const std::uint32_t* lanes, Hit* hits) const {
        alignas(64) int valid[16];
        alignas(64) RTCRayHit16 rh;
        for (int k = 0; k < 16; ++k) {
            const std::uint32_t i = lanes[k];
            valid[k] = (i != no_ray && is_valid_ray(rays[i])) ? -1 : 0;
            const Ray& ray = i != no_ray ? rays[i] : rays[lanes[0]];
            rh.ray.org_x[k] = ray.org.x;
            rh.ray.org_y[k] = ray.org.y;
            rh.ray.org_z[k] = ray.org.z;
            rh.ray.tnear[k] = ray.tmin;
            rh.ray.dir_x[k] = ray.dir.x;
            rh.ray.dir_y[k] = ray.dir.y;
            rh.ray.dir_z[k] = ray.dir.z;
            rh.ray.time[k] = 0.0f;
            rh.ray.tfar[k] = ray.tmax;
            rh.ray.mask[k] = ~0u;
            rh.ray.id[k] = unsigned(k);
            rh.ray.flags[k] = 0;
            rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
        }
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        rtcIntersect16(valid, scene_->scene, &context, &rh);
        for (int k = 0; k < 16; ++k) {
            const std::uint32_t i = lanes[k];
            if (i == no_ray) continue;
            hits[i] = (valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID)
                          ? Hit{rh.ray.tfar[k], rh.hit.primID[k], rh.hit.u[k], rh.hit.v[k]}
                          : Hit{};
        }
    }

    std::vector<std::uint32_t> groups_;  ///< ray index per lane, 16 per packet
};

}  // namespace

std::shared_ptr<EmbreeScene> build_embree_scene(std::span<const Triangle> triangles, int threads,
                                                int build_reps, double build_budget_ms) {
    auto s = std::make_shared<EmbreeScene>();
    s->threads = threads;
    double spent = 0.0;
    for (int r = 0; r < std::max(build_reps, 1); ++r) {
        const auto start = std::chrono::steady_clock::now();
        build_once(*s, triangles);  // device creation + scene creation + buffers + commit
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        s->build_ms.push_back(ms);
        spent += ms;
        if (spent + ms > build_budget_ms) break;
    }
    return s;
}

std::unique_ptr<System> make_embree_single(std::shared_ptr<EmbreeScene> scene) {
    return std::make_unique<EmbreeSingle>(std::move(scene), "single");
}
std::unique_ptr<System> make_embree_packet16(std::shared_ptr<EmbreeScene> scene) {
    return std::make_unique<EmbreePacket16>(std::move(scene), "packet16");
}

std::string embree_version() {
    RTCDevice device = rtcNewDevice("threads=1,verbose=0");
    const auto v = rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_VERSION);
    rtcReleaseDevice(device);
    return std::to_string(v / 10000) + "." + std::to_string(v / 100 % 100) + "." + std::to_string(v % 100);
}

bool embree_native_ray16() {
    RTCDevice device = rtcNewDevice("threads=1,verbose=0");
    const bool native = rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) != 0;
    rtcReleaseDevice(device);
    return native;
}

#else  // no Embree in this build

bool embree_available() { return false; }
struct EmbreeScene {};
std::shared_ptr<EmbreeScene> build_embree_scene(std::span<const Triangle>, int, int, double) {
    throw Error("this boxwood was built without Embree (configure with libembree-dev installed and "
                "-DBOXWOOD_WITH_EMBREE=ON)");
}
std::unique_ptr<System> make_embree_single(std::shared_ptr<EmbreeScene>) { return nullptr; }
std::unique_ptr<System> make_embree_packet16(std::shared_ptr<EmbreeScene>) { return nullptr; }
std::string embree_version() { return ""; }
bool embree_native_ray16() { return false; }

#endif

}  // namespace boxwood::bench
