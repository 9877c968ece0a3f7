// boxwood._boxwood: the nanobind module under the `boxwood` Python package. It is thin over the
// same library the CLI uses (load_scene, build_accel, Accel::intersect_batch/occluded_batch,
// RenderScene + render). The pure-Python layer (python/boxwood/__init__.py) converts dtypes and
// checks shapes; this module takes only C-contiguous float32/uint32 arrays, so such inputs are
// read in place, and it writes results straight into numpy arrays the caller allocated.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <thread>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "boxwood/accel/accel.h"
#include "boxwood/core/error.h"
#include "boxwood/geometry/default_scene.h"
#include "boxwood/io/import.h"
#include "boxwood/render/camera/camera.h"
#include "boxwood/render/integrator/integrator.h"
#include "boxwood/render/render_scene.h"
#include "boxwood/render/renderer.h"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using boxwood::Accel;
using boxwood::BuildOptions;
using boxwood::Hit;
using boxwood::InvalidArgument;
using boxwood::Ray;
using boxwood::Triangle;
using boxwood::Vec3;

using Vec3In = nb::ndarray<const float, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using IndexIn = nb::ndarray<const std::uint32_t, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using FloatIn = nb::ndarray<const float, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using FloatOut = nb::ndarray<float, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using PrimOut = nb::ndarray<std::int32_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Vec3Out = nb::ndarray<float, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using ByteOut = nb::ndarray<std::uint8_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using ImageOut = nb::ndarray<float, nb::shape<-1, -1, 3>, nb::c_contig, nb::device::cpu>;

/// Throws InvalidArgument if `threads` is out of the library's range (its own message).
void check_threads(int threads) {
    BuildOptions probe;
    probe.threads = threads;
    probe.validate();
}

/// Runs body(begin, end) over [0, n) in blocks on `threads` threads (0 = all cores).
template <typename Body>
void parallel_blocks(std::size_t n, int threads, Body&& body) {
    auto run = [&] {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024),
                          [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
    };
    if (threads > 0) {
        tbb::task_arena arena(threads);
        arena.execute(run);
    } else {
        run();
    }
}

/// Runs work() without the GIL. Long work (`long_running`) runs on a worker thread while this,
/// the Python thread, waits and polls for Ctrl-C (PyErr_CheckSignals) every 20 ms; on a signal it
/// sets `cancel`, which the work polls to stop early, and raises the KeyboardInterrupt once the
/// work has returned. Short work runs here directly (a thread start would cost more than it).
template <typename Work>
void run_interruptible(bool long_running, std::atomic<bool>& cancel, Work&& work) {
    if (!long_running) {
        nb::gil_scoped_release release;
        work();
        return;
    }
    std::exception_ptr error;
    bool interrupted = false;
    {
        nb::gil_scoped_release release;
        std::mutex m;
        std::condition_variable cv;
        bool done = false;
        std::thread worker([&] {
            try {
                work();
            } catch (...) {
                error = std::current_exception();
            }
            std::lock_guard<std::mutex> lock(m);
            done = true;
            cv.notify_one();
        });
        std::unique_lock<std::mutex> lock(m);
        while (!cv.wait_for(lock, std::chrono::milliseconds(20), [&] { return done; })) {
            if (interrupted) continue;
            lock.unlock();
            {
                nb::gil_scoped_acquire acquire;
                if (PyErr_CheckSignals() != 0) {
                    interrupted = true;
                    cancel = true;
                }
            }
            lock.lock();
        }
        lock.unlock();
        worker.join();
    }
    if (interrupted) throw nb::python_error();  // the KeyboardInterrupt PyErr_CheckSignals set
    if (error) std::rethrow_exception(error);
}

/// Batches at least this long run on a worker thread so that Ctrl-C can stop them.
constexpr std::size_t interruptible_rays = 16384;

/// Rays taken in place from the caller's arrays: origins and directions (N,3), tmin and tmax of
/// length 1 (one value for every ray) or N.
struct RayInput {
    const float* org = nullptr;
    const float* dir = nullptr;
    const float* tmin = nullptr;
    const float* tmax = nullptr;
    std::size_t n = 0;
    bool tmin_per_ray = false, tmax_per_ray = false;

    Ray ray(std::size_t i) const {
        Ray r;
        r.org = {org[3 * i], org[3 * i + 1], org[3 * i + 2]};
        r.dir = {dir[3 * i], dir[3 * i + 1], dir[3 * i + 2]};
        r.tmin = tmin[tmin_per_ray ? i : 0];
        r.tmax = tmax[tmax_per_ray ? i : 0];
        return r;
    }
};

std::string where(const char* name, std::size_t i) { return std::string(name) + "[" + std::to_string(i) + "]"; }

/// Checks shapes and values with the GIL held, so a bad input raises ValueError before any work:
/// origins and directions finite, tmin/tmax not NaN (tmax may be +inf), lengths consistent.
RayInput ray_input(const Vec3In& origins, const Vec3In& directions, const FloatIn& tmin, const FloatIn& tmax) {
    RayInput in;
    in.n = origins.shape(0);
    if (directions.shape(0) != in.n)
        throw InvalidArgument("directions: " + std::to_string(directions.shape(0)) + " rows but origins has " +
                              std::to_string(in.n) + " (both must be (N, 3))");
    const auto per_ray = [&](const FloatIn& a, const char* name) {
        if (a.shape(0) == in.n && in.n != 1) return true;
        if (a.shape(0) == 1) return false;
        throw InvalidArgument(std::string(name) + ": length " + std::to_string(a.shape(0)) +
                              " does not match the " + std::to_string(in.n) + " rays (give a scalar or an (N,) array)");
    };
    in.tmin_per_ray = per_ray(tmin, "tmin");
    in.tmax_per_ray = per_ray(tmax, "tmax");
    in.org = origins.data();
    in.dir = directions.data();
    in.tmin = tmin.data();
    in.tmax = tmax.data();
    for (std::size_t i = 0; i < 3 * in.n; ++i) {
        if (!std::isfinite(in.org[i])) throw InvalidArgument(where("origins", i / 3) + " is not finite (NaN or inf)");
        if (!std::isfinite(in.dir[i])) throw InvalidArgument(where("directions", i / 3) + " is not finite (NaN or inf)");
    }
    for (std::size_t i = 0; i < tmin.shape(0); ++i)
        if (std::isnan(in.tmin[i]) || in.tmin[i] == std::numeric_limits<float>::infinity())
            throw InvalidArgument(where("tmin", i) + " is NaN or +inf");
    for (std::size_t i = 0; i < tmax.shape(0); ++i)
        if (std::isnan(in.tmax[i])) throw InvalidArgument(where("tmax", i) + " is NaN");
    return in;
}

void check_out(std::size_t got, std::size_t n, const char* name) {
    if (got != n) throw InvalidArgument(std::string(name) + ": output array has the wrong length");
}

/// A scene as Python sees it: the imported geometry and materials (immutable), the accelerator
/// built from them on demand, and the render-ready copy the renderer needs (cached).
class PyScene {
public:
    explicit PyScene(boxwood::Scene scene, bool builtin = false)
        : scene_(std::make_shared<const boxwood::Scene>(std::move(scene))),
          triangles_(std::make_shared<const std::vector<Triangle>>(scene_->triangles())),
          builtin_(builtin) {
        if (triangles_->size() > std::size_t(std::numeric_limits<std::int32_t>::max()))
            throw InvalidArgument("scene has " + std::to_string(triangles_->size()) +
                                  " triangles: more than the int32 primitive ids Python returns can number");
    }

    /// Builds (or rebuilds) the accelerator. The GIL is released while building.
    void build(const BuildOptions& options) {
        options.validate();
        std::shared_ptr<const Accel> accel;
        {
            nb::gil_scoped_release release;
            accel = boxwood::build_accel(*triangles_, options);
        }
        std::lock_guard<std::mutex> lock(mutex_);
        options_ = options;
        accel_ = std::move(accel);
        render_scene_.reset();
    }

    /// The current accelerator, building the default on first use. Called with the GIL held.
    std::shared_ptr<const Accel> accel() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (accel_) return accel_;
        }
        build(current_options());
        std::lock_guard<std::mutex> lock(mutex_);
        return accel_;
    }

    BuildOptions current_options() {
        std::lock_guard<std::mutex> lock(mutex_);
        return options_;
    }

    /// A RenderScene with the current build options and this environment (cached while neither
    /// changes). Called with the GIL released.
    std::shared_ptr<const boxwood::render::RenderScene> render_scene(Vec3 environment) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (render_scene_ && render_scene_->environment == environment) return render_scene_;
        render_scene_ = std::make_shared<const boxwood::render::RenderScene>(boxwood::render::RenderScene::build(
            *scene_, options_, boxwood::render::material_mapping_for(scene_->source), environment));
        return render_scene_;
    }

    const boxwood::Scene& scene() const { return *scene_; }
    const std::vector<Triangle>& triangles() const { return *triangles_; }
    bool builtin() const { return builtin_; }

private:
    std::shared_ptr<const boxwood::Scene> scene_;
    std::shared_ptr<const std::vector<Triangle>> triangles_;
    bool builtin_ = false;
    std::mutex mutex_;
    BuildOptions options_;
    std::shared_ptr<const Accel> accel_;
    std::shared_ptr<const boxwood::render::RenderScene> render_scene_;
};

PyScene* scene_from_arrays(const Vec3In& vertices, const IndexIn& faces) {
    const std::size_t nv = vertices.shape(0), nf = faces.shape(0);
    boxwood::Mesh mesh;
    mesh.name = "arrays";
    mesh.positions.assign(vertices.data(), vertices.data() + 3 * nv);
    mesh.indices.assign(faces.data(), faces.data() + 3 * nf);
    for (std::size_t i = 0; i < 3 * nv; ++i)
        if (!std::isfinite(mesh.positions[i]))
            throw InvalidArgument(where("vertices", i / 3) + " is not finite (NaN or inf)");
    for (std::size_t i = 0; i < 3 * nf; ++i)
        if (mesh.indices[i] >= nv)
            throw InvalidArgument(where("faces", i / 3) + " refers to vertex " + std::to_string(mesh.indices[i]) +
                                  " but there are " + std::to_string(nv) + " vertices");
    boxwood::Scene scene;
    scene.meshes.push_back(std::move(mesh));
    scene.source = "arrays";
    return new PyScene(std::move(scene));
}

BuildOptions make_options(const std::string& accel, const std::string& builder, int leaf_size, int bins,
                          const std::string& order, const std::string& kernel, const std::string& triangle_test,
                          float sah_traversal_cost, float sah_intersection_cost, int threads) {
    BuildOptions o;
    o.accel = accel;
    o.builder = builder;
    o.leaf_size = leaf_size;
    o.bins = bins;
    o.order = boxwood::parse_traversal_order(order);
    o.kernel = boxwood::parse_traversal_kernel(kernel);
    o.triangle_test = boxwood::parse_triangle_test(triangle_test);
    o.sah_traversal_cost = sah_traversal_cost;
    o.sah_intersection_cost = sah_intersection_cost;
    o.threads = threads;
    o.validate();
    return o;
}

/// The per-structure tuning options of build(), by the names of their BuildOptions fields (the
/// CLI's --bvh-width, --isa, --kd-max-depth, ... with underscores). Unknown names and wrong
/// types raise; ranges are checked by BuildOptions::validate.
void apply_tuning(BuildOptions& o, const nb::dict& tuning) {
    for (const auto& [key, value] : tuning) {
        const std::string name = nb::cast<std::string>(key);
        auto as_int = [&] {
            if (!nb::isinstance<nb::int_>(value) || nb::isinstance<nb::bool_>(value))
                throw InvalidArgument(name + ": expected an integer");
            return nb::cast<int>(value);
        };
        auto as_float = [&] {
            if (!(nb::isinstance<nb::int_>(value) || nb::isinstance<nb::float_>(value)) ||
                nb::isinstance<nb::bool_>(value))
                throw InvalidArgument(name + ": expected a number");
            return nb::cast<float>(value);
        };
        if (name == "width") o.width = as_int();
        else if (name == "isa") {
            if (!nb::isinstance<nb::str>(value)) throw InvalidArgument("isa: expected a string");
            o.isa = boxwood::parse_simd_isa(nb::cast<std::string>(value));
        } else if (name == "kd_max_depth") o.kd_max_depth = as_int();
        else if (name == "kd_max_references") o.kd_max_references = as_float();
        else if (name == "kd_empty_bonus") o.kd_empty_bonus = as_float();
        else if (name == "grid_lambda") o.grid_lambda = as_float();
        else if (name == "grid_max_resolution") o.grid_max_resolution = as_int();
        else if (name == "max_references") o.max_references = as_int();
        else if (name == "octree_leaf_size") o.octree_leaf_size = as_int();
        else if (name == "octree_max_depth") o.octree_max_depth = as_int();
        else if (name == "sbvh_budget") o.sbvh_budget = as_float();
        else
            throw InvalidArgument("unknown build option '" + name +
                                  "' (expected width, isa, kd_max_depth, kd_max_references, kd_empty_bonus, "
                                  "grid_lambda, grid_max_resolution, max_references, octree_leaf_size, "
                                  "octree_max_depth, sbvh_budget)");
    }
    o.validate();
}

nb::dict stats_dict(const boxwood::AccelStats& s, const BuildOptions& o) {
    nb::dict d;
    d["triangles"] = s.triangles;
    d["degenerate"] = s.degenerate;
    d["accel"] = s.accel;
    d["builder"] = s.builder;
    d["leaf_size"] = o.leaf_size;
    d["build_ms"] = s.build_ms;
    d["sah_cost"] = s.sah_cost;
    d["nodes"] = s.nodes;
    d["leaves"] = s.leaves;
    d["max_depth"] = s.max_depth;
    d["bytes"] = s.bytes;
    // The structure-specific fields `boxwood stats --json` prints, under the same names.
    if (s.accel == "bvh") {
        d["width"] = s.width;
        d["isa"] = s.isa;
    }
    if (s.references > 0) d["references"] = s.references;
    if (s.accel == "kdtree") d["reference_limit_leaves"] = s.reference_limit_leaves;
    if (s.depth_limit > 0) {
        d["depth_limit"] = s.depth_limit;
        d["depth_limit_leaves"] = s.depth_limit_leaves;
    }
    if (s.accel == "grid" || s.accel == "octree") {
        d["reference_cap"] = s.reference_cap;
        d["capped"] = s.capped;
        d["empty_leaves"] = s.empty_leaves;
    }
    if (s.accel == "grid") d["resolution"] = nb::make_tuple(s.resolution[0], s.resolution[1], s.resolution[2]);
    return d;
}

constexpr std::size_t chunk = 256;  // rays packed per intersect_batch call

void intersect(PyScene& self, const Vec3In& origins, const Vec3In& directions, const FloatIn& tmin,
               const FloatIn& tmax, FloatOut t, PrimOut prim, FloatOut u, FloatOut v,
               std::optional<Vec3Out> normal, std::optional<Vec3Out> point, int threads) {
    check_threads(threads);
    const RayInput in = ray_input(origins, directions, tmin, tmax);
    check_out(t.shape(0), in.n, "t");
    check_out(prim.shape(0), in.n, "prim");
    check_out(u.shape(0), in.n, "u");
    check_out(v.shape(0), in.n, "v");
    if (normal) check_out(normal->shape(0), in.n, "normal");
    if (point) check_out(point->shape(0), in.n, "point");
    const std::shared_ptr<const Accel> accel = self.accel();
    const std::vector<Triangle>& tris = self.triangles();
    float* t_out = t.data();
    std::int32_t* prim_out = prim.data();
    float* u_out = u.data();
    float* v_out = v.data();
    float* n_out = normal ? normal->data() : nullptr;
    float* p_out = point ? point->data() : nullptr;
    std::atomic<bool> cancel{false};
    const auto trace = [&](std::size_t begin, std::size_t end) {
        Ray rays[chunk];
        Hit hits[chunk];
        for (std::size_t b = begin; b < end; b += chunk) {
            if (cancel.load(std::memory_order_relaxed)) return;
            const std::size_t m = std::min(chunk, end - b);
            for (std::size_t j = 0; j < m; ++j) rays[j] = in.ray(b + j);
            accel->intersect_batch(std::span<const Ray>(rays, m), std::span<Hit>(hits, m), 0);
            for (std::size_t j = 0; j < m; ++j) {
                const std::size_t i = b + j;
                const Hit& h = hits[j];
                const bool hit = h.is_hit();
                t_out[i] = h.t;
                prim_out[i] = hit ? std::int32_t(h.prim) : -1;
                u_out[i] = h.u;
                v_out[i] = h.v;
                if (n_out) {
                    const Vec3 nn = hit ? boxwood::render::face_normal(tris[h.prim])
                                        : Vec3{NAN, NAN, NAN};
                    n_out[3 * i] = nn.x;
                    n_out[3 * i + 1] = nn.y;
                    n_out[3 * i + 2] = nn.z;
                }
                if (p_out) {
                    const Ray& r = rays[j];
                    const Vec3 p = hit ? r.org + r.dir * h.t : Vec3{NAN, NAN, NAN};
                    p_out[3 * i] = p.x;
                    p_out[3 * i + 1] = p.y;
                    p_out[3 * i + 2] = p.z;
                }
            }
        }
    };
    run_interruptible(in.n >= interruptible_rays, cancel, [&] { parallel_blocks(in.n, threads, trace); });
}

void occluded(PyScene& self, const Vec3In& origins, const Vec3In& directions, const FloatIn& tmin,
              const FloatIn& tmax, ByteOut out, int threads) {
    check_threads(threads);
    const RayInput in = ray_input(origins, directions, tmin, tmax);
    check_out(out.shape(0), in.n, "out");
    const std::shared_ptr<const Accel> accel = self.accel();
    std::uint8_t* result = out.data();
    std::atomic<bool> cancel{false};
    run_interruptible(in.n >= interruptible_rays, cancel, [&] {
        parallel_blocks(in.n, threads, [&](std::size_t begin, std::size_t end) {
            Ray rays[chunk];
            for (std::size_t b = begin; b < end; b += chunk) {
                if (cancel.load(std::memory_order_relaxed)) return;
                const std::size_t m = std::min(chunk, end - b);
                for (std::size_t j = 0; j < m; ++j) rays[j] = in.ray(b + j);
                accel->occluded_batch(std::span<const Ray>(rays, m), std::span<std::uint8_t>(result + b, m), 0);
            }
        });
    });
}

using OptVec = std::optional<std::array<float, 3>>;

Vec3 to_vec(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }

/// Renders into `out` (height, width, 3): the film's linear values, the ones an EXR gets.
/// Returns the render statistics as a dict.
nb::dict render(PyScene& self, ImageOut out, int width, int height, int spp, const std::string& sampler,
                const std::string& rng, std::uint64_t seed, const std::string& integrator, int max_depth,
                std::optional<float> ao_distance, OptVec env, OptVec eye, OptVec target, OptVec up,
                std::optional<float> fov, std::optional<float> aperture, std::optional<float> focus_distance,
                const std::string& focus_surface, int threads) {
    namespace r = boxwood::render;
    r::RenderOptions ro;
    ro.width = width;
    ro.height = height;
    ro.spp = spp;
    ro.sampler = r::parse_sampler_kind(sampler);
    ro.rng = r::parse_rng_kind(rng);
    ro.seed = seed;
    ro.threads = threads;
    ro.validate();
    if (out.shape(0) != std::size_t(height) || out.shape(1) != std::size_t(width))
        throw InvalidArgument("out: image array must be (height, width, 3)");
    r::IntegratorParams ip;
    ip.kind = r::parse_integrator_kind(integrator);
    if (max_depth < 1) throw InvalidArgument("max_depth " + std::to_string(max_depth) + ": must be >= 1");
    ip.max_depth = max_depth;
    if (ao_distance && !(*ao_distance > 0.0f && std::isfinite(*ao_distance)))
        throw InvalidArgument("ao_distance: must be finite and > 0");
    ip.ao_distance = ao_distance.value_or(0.0f);
    if (env && !(std::isfinite((*env)[0]) && std::isfinite((*env)[1]) && std::isfinite((*env)[2]) &&
                 (*env)[0] >= 0 && (*env)[1] >= 0 && (*env)[2] >= 0))
        throw InvalidArgument("env: radiance must be finite and >= 0");
    const Vec3 environment = env ? to_vec(*env) : r::default_environment(self.scene());

    // The camera: given fields over the scene's own camera, else a framing of its bounds.
    const float aspect = float(width) / float(height);
    boxwood::Camera camera = self.scene().camera ? *self.scene().camera
                                                 : r::frame_bounds(self.scene().bounds(), fov.value_or(40.0f), aspect);
    const bool moved = eye || target;
    if (eye) camera.eye = to_vec(*eye);
    if (target) camera.target = to_vec(*target);
    if (up) camera.up = to_vec(*up);
    if (fov) camera.fov_deg = *fov;
    r::CameraParams cp;
    cp.eye = camera.eye;
    cp.target = camera.target;
    cp.up = camera.up;
    cp.fov_deg = camera.fov_deg;
    cp.focus_surface = r::parse_focus_surface(focus_surface);
    if (self.builtin()) {
        const boxwood::DefaultSceneLens lens = boxwood::default_render_scene_lens();
        cp.aperture = lens.aperture;
        if (!moved) cp.focus_distance = lens.focus_distance;
    }
    if (aperture) cp.aperture = *aperture;
    if (focus_distance) cp.focus_distance = *focus_distance;
    cp.validate();

    // On a worker thread, so that Ctrl-C cancels the render (KeyboardInterrupt) instead of waiting.
    float* pixels = out.data();
    r::RenderStats stats;
    std::atomic<bool> cancel{false};
    run_interruptible(true, cancel, [&] {
        const std::shared_ptr<const r::RenderScene> rs = self.render_scene(environment);
        const r::ThinLensCamera lens_camera(cp, width, height);
        const std::unique_ptr<r::Integrator> integ = r::make_integrator(*rs, ip);
        r::RenderControl control;
        control.cancel = &cancel;
        const r::Film film = r::render(*rs, lens_camera, *integ, ro, &stats, control);
        std::copy(film.rgb.begin(), film.rgb.end(), pixels);
    });
    nb::dict d;
    d["seconds"] = stats.seconds;
    d["rays"] = stats.rays;
    d["spp"] = stats.spp;
    return d;
}

nb::object camera_dict(const boxwood::Scene& s) {
    if (!s.camera) return nb::none();
    nb::dict d;
    d["eye"] = std::array<float, 3>{s.camera->eye.x, s.camera->eye.y, s.camera->eye.z};
    d["target"] = std::array<float, 3>{s.camera->target.x, s.camera->target.y, s.camera->target.z};
    d["up"] = std::array<float, 3>{s.camera->up.x, s.camera->up.y, s.camera->up.z};
    d["fov"] = s.camera->fov_deg;
    return d;
}

}  // namespace

NB_MODULE(_boxwood, m) {
    m.doc() = "boxwood's compiled core. Use the `boxwood` package, which wraps it with dtype conversion.";

    nb::register_exception_translator([](const std::exception_ptr& p, void*) {
        try {
            std::rethrow_exception(p);
        } catch (const boxwood::InvalidArgument& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        } catch (const boxwood::ParseError& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        } catch (const boxwood::IoError& e) {
            PyErr_SetString(PyExc_OSError, e.what());
        } catch (const boxwood::Error& e) {
            PyErr_SetString(PyExc_RuntimeError, e.what());
        }
    });

    nb::class_<PyScene>(m, "Scene", "Triangles, materials and an optional camera, with an accelerator built on demand.")
        .def_static("from_arrays", &scene_from_arrays, "vertices"_a, "faces"_a,
                    "A one-mesh scene from (V, 3) float32 vertices and (F, 3) uint32 faces (C-contiguous). "
                    "Raises ValueError for non-finite vertices or out-of-range indices.",
                    nb::rv_policy::take_ownership)
        .def("build", [](PyScene& self, const std::string& accel, const std::string& builder, int leaf_size,
                         int bins, const std::string& order, const std::string& kernel,
                         const std::string& triangle_test, float sah_traversal_cost, float sah_intersection_cost,
                         int threads, const nb::dict& tuning) {
                 BuildOptions o = make_options(accel, builder, leaf_size, bins, order, kernel, triangle_test,
                                               sah_traversal_cost, sah_intersection_cost, threads);
                 apply_tuning(o, tuning);
                 self.build(o);
             },
             "accel"_a, "builder"_a, "leaf_size"_a, "bins"_a, "order"_a, "kernel"_a, "triangle_test"_a,
             "sah_traversal_cost"_a, "sah_intersection_cost"_a, "threads"_a, "tuning"_a = nb::dict(),
             "Builds the accelerator (names checked by the library's BuildOptions::validate).")
        .def("stats", [](PyScene& self) {
                 const auto accel = self.accel();
                 return stats_dict(accel->stats(), self.current_options());
             },
             "Statistics of the current accelerator (building the default first if needed).")
        .def("intersect", &intersect, "origins"_a, "directions"_a, "tmin"_a, "tmax"_a, "t"_a, "prim"_a, "u"_a,
             "v"_a, "normal"_a.none(), "point"_a.none(), "threads"_a,
             "Closest hits written into the given arrays (GIL released, parallel).")
        .def("occluded", &occluded, "origins"_a, "directions"_a, "tmin"_a, "tmax"_a, "out"_a, "threads"_a,
             "Any-hit queries written into `out` as 0/1 bytes (GIL released, parallel).")
        .def("render", &render, "out"_a, "width"_a, "height"_a, "spp"_a, "sampler"_a, "rng"_a, "seed"_a,
             "integrator"_a, "max_depth"_a, "ao_distance"_a.none(), "env"_a.none(), "eye"_a.none(),
             "target"_a.none(), "up"_a.none(), "fov"_a.none(), "aperture"_a.none(), "focus_distance"_a.none(),
             "focus_surface"_a, "threads"_a, "Renders into `out` (height, width, 3) float32; returns statistics.")
        .def_prop_ro("triangle_count", [](const PyScene& s) { return s.triangles().size(); },
                     "Number of triangles (primitive ids run from 0 to triangle_count - 1).")
        .def_prop_ro("source", [](const PyScene& s) { return s.scene().source; }, "File the scene came from.")
        .def_prop_ro("bounds", [](const PyScene& s) {
                         const boxwood::BBox b = s.scene().bounds();
                         return nb::make_tuple(std::array<float, 3>{b.lo.x, b.lo.y, b.lo.z},
                                               std::array<float, 3>{b.hi.x, b.hi.y, b.hi.z});
                     },
                     "Bounding box as ((xmin, ymin, zmin), (xmax, ymax, zmax)).")
        .def_prop_ro("camera", [](const PyScene& s) { return camera_dict(s.scene()); },
                     "The camera stored in the file (glTF), as a dict, or None.")
        .def("triangle_array", [](const PyScene& s, nb::ndarray<float, nb::shape<-1, 3, 3>, nb::c_contig> out) {
                 if (out.shape(0) != s.triangles().size())
                     throw InvalidArgument("out: must be (triangle_count, 3, 3)");
                 float* p = out.data();
                 for (const Triangle& t : s.triangles())
                     for (const Vec3& q : {t.p0, t.p1, t.p2}) {
                         *p++ = q.x;
                         *p++ = q.y;
                         *p++ = q.z;
                     }
             },
             "out"_a, "Writes every triangle's three vertices, by primitive id, into `out`.");

    m.def("load", [](const std::string& path) {
              boxwood::Scene scene;
              {
                  nb::gil_scoped_release release;
                  scene = boxwood::load_scene(path);
              }
              return new PyScene(std::move(scene));
          },
          "path"_a, nb::rv_policy::take_ownership,
          "Loads .obj (+.mtl), .ply, .gltf or .glb. OSError if unreadable, ValueError if malformed.");
    m.def("default_scene", [] { return new PyScene(boxwood::make_default_render_scene(), true); },
          nb::rv_policy::take_ownership, "The built-in render scene (the one `boxwood render` draws by default).");
    m.def("accel_names", &boxwood::accel_names, "Accelerator names the library accepts.");
    m.def("bvh_builder_names", &boxwood::bvh_builder_names, "BVH builder names the library accepts.");
    m.def("sampler_names", &boxwood::render::sampler_names, "Sampler names the renderer accepts.");
    m.def("check_render_options", [](int width, int height, int spp, int threads) {
              boxwood::render::RenderOptions ro;
              ro.width = width;
              ro.height = height;
              ro.spp = spp;
              ro.threads = threads;
              ro.validate();
          },
          "width"_a, "height"_a, "spp"_a, "threads"_a,
          "Raises ValueError when the image size, spp or thread count is out of range.");
    m.def("integrator_names", &boxwood::render::integrator_names, "Integrator names the renderer accepts.");
}
