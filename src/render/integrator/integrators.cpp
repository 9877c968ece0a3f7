// normals, depth, heatmap, ao and path (see integrator.h).
#include <algorithm>
#include <cmath>

#include "boxwood/core/error.h"
#include "boxwood/render/integrator/integrator.h"
#include "bsdf.h"

namespace boxwood::render {

using namespace detail;

std::vector<std::string> integrator_names() { return {"path", "ao", "normals", "depth", "heatmap"}; }

IntegratorKind parse_integrator_kind(const std::string& name) {
    const auto names = integrator_names();
    for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == name) return IntegratorKind(i);
    throw InvalidArgument("unknown integrator '" + name + "' (expected path, ao, normals, depth, heatmap)");
}

std::string to_string(IntegratorKind kind) { return integrator_names()[std::size_t(kind)]; }

Vec3 face_normal(const Triangle& t) {
    const Vec3 n = cross(t.p1 - t.p0, t.p2 - t.p0);
    const float len = length(n);
    return len > 0.0f ? n / len : Vec3{0, 0, 1};
}

Vec3 cosine_hemisphere(Vec2f u) { return cosine_sample(u); }

namespace {

/// Hit point, geometric normal (front side) and shading normal (same side as the geometric one).
struct SurfacePoint {
    Vec3 p, ng, ns;
};

SurfacePoint surface_at(const RenderScene& scene, const Ray& ray, const Hit& hit) {
    SurfacePoint sp;
    const Triangle& tri = scene.triangles[hit.prim];
    const float w = 1.0f - hit.u - hit.v;
    sp.p = tri.p0 * w + tri.p1 * hit.u + tri.p2 * hit.v;
    (void)ray;
    sp.ng = face_normal(tri);
    sp.ns = sp.ng;
    if (!scene.normals.empty()) {
        const auto& n = scene.normals[hit.prim];
        const Vec3 s = n[0] * w + n[1] * hit.u + n[2] * hit.v;
        const float len = length(s);
        if (len > 0.0f && std::isfinite(len)) {
            sp.ns = s / len;
            if (dot(sp.ns, sp.ng) < 0.0f) sp.ns = -sp.ns;
        }
    }
    return sp;
}

/// A ray leaving p on the side of n that `dir` points into, offset against self-intersection.
Ray spawn(const RenderScene& scene, Vec3 p, Vec3 ng, Vec3 dir, float tmax = infinity) {
    const float scale = scene.epsilon + 1e-6f * std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
    Ray r;
    r.org = p + ng * (dot(ng, dir) >= 0.0f ? scale : -scale);
    r.dir = dir;
    r.tmin = 0.0f;
    r.tmax = tmax;
    return r;
}

class NormalsIntegrator final : public Integrator {
public:
    bool draws_samples() const override { return false; }
    explicit NormalsIntegrator(const RenderScene& s) : scene_(s) {}
    Vec3 li(const Ray& ray, Sampler& sampler, std::uint64_t& rays) const override {
        return li_first(ray, scene_.accel->intersect(ray), sampler, rays);
    }
    bool takes_first_hit() const override { return true; }
    Vec3 li_first(const Ray&, const Hit& hit, Sampler&, std::uint64_t& rays) const override {
        ++rays;
        if (!hit.is_hit()) return {};
        return face_normal(scene_.triangles[hit.prim]);
    }

private:
    const RenderScene& scene_;
};

class DepthIntegrator final : public Integrator {
public:
    bool draws_samples() const override { return false; }
    explicit DepthIntegrator(const RenderScene& s) : scene_(s) {}
    Vec3 li(const Ray& ray, Sampler& sampler, std::uint64_t& rays) const override {
        return li_first(ray, scene_.accel->intersect(ray), sampler, rays);
    }
    bool takes_first_hit() const override { return true; }
    Vec3 li_first(const Ray& ray, const Hit& hit, Sampler&, std::uint64_t& rays) const override {
        ++rays;
        if (!hit.is_hit()) return {};
        const float d = hit.t * length(ray.dir);
        return {d, d, d};
    }

private:
    const RenderScene& scene_;
};

class HeatmapIntegrator final : public Integrator {
public:
    bool draws_samples() const override { return false; }
    explicit HeatmapIntegrator(const RenderScene& s) : scene_(s) {}
    Vec3 li(const Ray& ray, Sampler&, std::uint64_t& rays) const override {
        ++rays;
        TraversalCounters c;
        const Hit hit = scene_.accel->intersect_counted(ray, c);
        if (!hit.is_hit()) return {};  // DESIGN.md s.3: misses are black
        const auto total = float(c.nodes_visited + c.triangles_tested);
        return {total, float(c.nodes_visited), float(c.triangles_tested)};
    }

private:
    const RenderScene& scene_;
};

class AoIntegrator final : public Integrator {
public:
    AoIntegrator(const RenderScene& s, float distance) : scene_(s), distance_(distance) {}
    Vec3 li(const Ray& ray, Sampler& sampler, std::uint64_t& rays) const override {
        return li_first(ray, scene_.accel->intersect(ray), sampler, rays);
    }
    bool takes_first_hit() const override { return true; }
    Vec3 li_first(const Ray& ray, const Hit& hit, Sampler& sampler, std::uint64_t& rays) const override {
        ++rays;
        if (!hit.is_hit()) return {};
        const SurfacePoint sp = surface_at(scene_, ray, hit);
        // Cosine-weighted directions about the geometric normal on the viewer's side, so the
        // estimate of the cosine-weighted unoccluded fraction is the mean of 0/1 visibilities.
        const Vec3 n = dot(sp.ng, ray.dir) < 0.0f ? sp.ng : -sp.ng;
        const Vec3 dir = Frame(n).to_world(cosine_sample(sampler.next_2d()));
        ++rays;
        const float v = scene_.accel->occluded(spawn(scene_, sp.p, n, dir, distance_)) ? 0.0f : 1.0f;
        return {v, v, v};
    }

private:
    const RenderScene& scene_;
    float distance_;
};

class PathIntegrator final : public Integrator {
public:
    PathIntegrator(const RenderScene& s, const IntegratorParams& p) : scene_(s), params_(p) {
        has_env_ = max_component(s.environment) > 0.0f;
        has_emitters_ = !s.emitters.empty();
        p_env_ = has_env_ ? (has_emitters_ ? 0.5f : 1.0f) : 0.0f;
    }

    Vec3 li(const Ray& camera_ray, Sampler& sampler, std::uint64_t& rays) const override {
        return trace(camera_ray, nullptr, sampler, rays);
    }
    bool takes_first_hit() const override { return true; }
    Vec3 li_first(const Ray& camera_ray, const Hit& first, Sampler& sampler, std::uint64_t& rays) const override {
        return trace(camera_ray, &first, sampler, rays);
    }

private:
    /// The path from `camera_ray`; `first`, when given, is its closest hit (else traced here).
    Vec3 trace(const Ray& camera_ray, const Hit* first, Sampler& sampler, std::uint64_t& rays) const {
        Vec3 radiance{}, throughput{1, 1, 1};
        Ray ray = camera_ray;
        float prev_pdf = 0.0f;   // solid-angle pdf of the BSDF sample that made `ray`
        bool prev_delta = true;  // camera rays count as delta: no MIS on what they see
        for (int segment = 1;; ++segment) {
            ++rays;
            const Hit hit = segment == 1 && first ? *first : scene_.accel->intersect(ray);
            const Vec3 wo_world = -normalize(ray.dir);
            if (!hit.is_hit()) {
                if (has_env_) {
                    const float w = prev_delta ? 1.0f : power_heuristic(prev_pdf, p_env_ * inv_four_pi);
                    radiance += throughput * scene_.environment * w;
                }
                break;
            }
            const SurfacePoint sp = surface_at(scene_, ray, hit);
            const RenderMaterial& m = scene_.material(hit.prim);

            // Emission from the front face only (counter-clockwise side).
            if (m.is_emissive() && dot(sp.ng, wo_world) > 0.0f) {
                float w = 1.0f;
                if (!prev_delta) {
                    const float d2 = hit.t * hit.t * dot(ray.dir, ray.dir);
                    const float light_pdf = (1.0f - p_env_) * emitter_pdf(hit.prim) * d2 / dot(sp.ng, wo_world);
                    w = power_heuristic(prev_pdf, light_pdf);
                }
                radiance += throughput * m.emission * w;
            }
            if (segment >= params_.max_depth) break;

            // Local frame: dielectrics keep the front side (to know inside from outside);
            // reflective surfaces use the viewer's side (both sides reflect).
            Vec3 ns = sp.ns, ng = sp.ng;
            Bsdf bsdf{&m};
            if (m.kind == BsdfKind::dielectric) {
                bsdf.entering = dot(ng, wo_world) > 0.0f;
            } else if (dot(ng, wo_world) < 0.0f) {
                ns = -ns;
                ng = -ng;
            }
            if (m.kind != BsdfKind::dielectric && dot(ns, wo_world) <= 0.0f) ns = ng;
            const Frame frame(ns);
            const Vec3 wo = frame.to_local(wo_world);

            // Next-event estimation (one light sample, MIS against the BSDF).
            const Vec2f u_light = sampler.next_2d();
            const float u_pick = sampler.next_1d();
            if (!bsdf.has_smooth_lobe_only()) radiance += throughput * direct_light(sp.p, ng, frame, wo, bsdf, u_light, u_pick, rays);

            // Continue the path by sampling the BSDF.
            const Vec2f u_bsdf = sampler.next_2d();
            const float u_lobe = sampler.next_1d();
            BsdfSample bs;
            if (!bsdf.sample(wo, u_bsdf, u_lobe, bs)) break;
            throughput = throughput * bs.weight;
            if (!(max_component(throughput) > 0.0f) || !std::isfinite(max_component(throughput))) break;
            const Vec3 wi_world = frame.to_world(bs.wi);
            prev_pdf = bs.pdf;
            prev_delta = bs.delta;
            ray = spawn(scene_, sp.p, sp.ng, wi_world);

            // Russian roulette after a few segments.
            const float u_rr = sampler.next_1d();
            if (segment >= params_.rr_depth) {
                const float q = std::min(max_component(throughput), 0.95f);
                if (u_rr >= q) break;
                throughput = throughput / q;
            }
        }
        return radiance;
    }

private:
    static constexpr float inv_four_pi = 0.25f * inv_pi;

    static float power_heuristic(float a, float b) {
        const float a2 = a * a, b2 = b * b;
        return a2 + b2 > 0.0f ? a2 / (a2 + b2) : 0.0f;
    }

    float emitter_pdf(std::uint32_t prim) const {
        const std::int32_t i = scene_.emitter_index[prim];
        if (i < 0) return 0.0f;
        const Triangle& t = scene_.triangles[prim];
        const float area = 0.5f * length(cross(t.p1 - t.p0, t.p2 - t.p0));
        return scene_.emitter_probability(std::size_t(i)) / area;
    }

    Vec3 direct_light(Vec3 p, Vec3 ng, const Frame& frame, Vec3 wo, const Bsdf& bsdf, Vec2f u, float u_pick,
                      std::uint64_t& rays) const {
        if (!has_env_ && !has_emitters_) return {};
        const bool pick_env = has_env_ && (!has_emitters_ || u_pick < p_env_);
        Vec3 wi_world, le;
        float light_pdf, tmax;
        if (pick_env) {
            const float z = 1.0f - 2.0f * u.x, r = std::sqrt(std::max(0.0f, 1.0f - z * z)), phi = 2.0f * pi * u.y;
            wi_world = {r * std::cos(phi), r * std::sin(phi), z};
            light_pdf = p_env_ * inv_four_pi;
            le = scene_.environment;
            tmax = infinity;
        } else {
            // Re-use u_pick (rescaled) to choose the emitter; u picks the point on it.
            const float up = has_env_ ? (u_pick - p_env_) / (1.0f - p_env_) : u_pick;
            const auto it = std::upper_bound(scene_.emitter_cdf.begin(), scene_.emitter_cdf.end(), up);
            const std::size_t i = std::min(std::size_t(it - scene_.emitter_cdf.begin()), scene_.emitters.size() - 1);
            const std::uint32_t prim = scene_.emitters[i];
            const Triangle& t = scene_.triangles[prim];
            const float su = std::sqrt(u.x), b1 = 1.0f - su, b2 = u.y * su;
            const Vec3 q = t.p0 * (1.0f - b1 - b2) + t.p1 * b1 + t.p2 * b2;
            const Vec3 d = q - p;
            const float d2 = dot(d, d), dist = std::sqrt(d2);
            if (!(dist > 0.0f)) return {};
            wi_world = d / dist;
            const float cos_l = -dot(face_normal(t), wi_world);
            if (cos_l <= 0.0f) return {};  // the back of an emitter is dark
            light_pdf = (1.0f - p_env_) * emitter_pdf(prim) * d2 / cos_l;
            le = scene_.material(prim).emission;
            tmax = dist * (1.0f - 1e-4f) - scene_.epsilon;
        }
        if (dot(ng, wi_world) <= 0.0f) return {};  // below the (viewer-side) surface
        const Vec3 wi = frame.to_local(wi_world);
        const Vec3 f = bsdf.eval(wo, wi);
        if (!(max_component(f) > 0.0f)) return {};
        ++rays;
        if (scene_.accel->occluded(spawn(scene_, p, ng, wi_world, tmax))) return {};
        const float w = power_heuristic(light_pdf, bsdf.pdf(wo, wi));
        return f * le * (w / light_pdf);
    }

    const RenderScene& scene_;
    IntegratorParams params_;
    bool has_env_ = false, has_emitters_ = false;
    float p_env_ = 0.0f;
};

}  // namespace

std::unique_ptr<Integrator> make_integrator(const RenderScene& scene, const IntegratorParams& params) {
    switch (params.kind) {
    case IntegratorKind::normals: return std::make_unique<NormalsIntegrator>(scene);
    case IntegratorKind::depth: return std::make_unique<DepthIntegrator>(scene);
    case IntegratorKind::heatmap: return std::make_unique<HeatmapIntegrator>(scene);
    case IntegratorKind::ao:
        return std::make_unique<AoIntegrator>(scene, params.ao_distance > 0.0f ? params.ao_distance
                                                                               : 0.1f * scene.diagonal);
    case IntegratorKind::path: return std::make_unique<PathIntegrator>(scene, params);
    }
    throw InvalidArgument("unknown integrator");
}

}  // namespace boxwood::render
