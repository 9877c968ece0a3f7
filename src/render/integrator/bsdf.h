#pragma once
// Private: the BSDFs of the path tracer in a local shading frame (z = normal).
// GGX: Walter et al. 2007; visible-normal sampling: Heitz 2018, "Sampling the GGX
// Distribution of Visible Normals"; Fresnel and refraction as in pbrt-v4 section 9.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "boxwood/render/integrator/material.h"
#include "boxwood/render/sampler/sampler.h"

namespace boxwood::render::detail {

inline constexpr float pi = std::numbers::pi_v<float>;
inline constexpr float inv_pi = 1.0f / pi;

/// Orthonormal frame around unit n (Duff et al. 2017).
struct Frame {
    Vec3 s, t, n;
    explicit Frame(Vec3 normal) : n(normal) {
        const float sign = std::copysign(1.0f, n.z);
        const float a = -1.0f / (sign + n.z), b = n.x * n.y * a;
        s = {1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x};
        t = {b, sign + n.y * n.y * a, -n.y};
    }
    Vec3 to_local(Vec3 v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
    Vec3 to_world(Vec3 v) const { return s * v.x + t * v.y + n * v.z; }
};

inline float luminance(Vec3 c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }
inline float max_component(Vec3 v) { return std::max(v.x, std::max(v.y, v.z)); }

inline Vec3 cosine_sample(Vec2f u) {
    const float r = std::sqrt(u.x), phi = 2.0f * pi * u.y;
    return {r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0f, 1.0f - u.x))};
}

/// Exact unpolarised Fresnel reflectance; cos_i > 0 on the incident side, eta = n_t / n_i.
inline float fresnel_dielectric(float cos_i, float eta) {
    const float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0f) return 1.0f;  // total internal reflection
    const float cos_t = std::sqrt(1.0f - sin2_t);
    const float r_par = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    const float r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return 0.5f * (r_par * r_par + r_perp * r_perp);
}

inline Vec3 schlick(Vec3 f0, float cos_theta) {
    const float m = std::clamp(1.0f - cos_theta, 0.0f, 1.0f), m5 = m * m * m * m * m;
    return f0 + (Vec3{1, 1, 1} - f0) * m5;
}

struct Ggx {
    float alpha;
    float d(Vec3 h) const {
        const float a2 = alpha * alpha, c2 = h.z * h.z;
        const float denom = c2 * (a2 - 1.0f) + 1.0f;
        return a2 / (pi * denom * denom);
    }
    float lambda(Vec3 w) const {
        const float c2 = w.z * w.z, s2 = std::max(0.0f, 1.0f - c2);
        if (s2 == 0.0f) return 0.0f;
        return 0.5f * (-1.0f + std::sqrt(1.0f + alpha * alpha * s2 / c2));
    }
    float g1(Vec3 w) const { return 1.0f / (1.0f + lambda(w)); }
    float g(Vec3 wo, Vec3 wi) const { return 1.0f / (1.0f + lambda(wo) + lambda(wi)); }
    /// Visible normal for wo (wo.z > 0).
    Vec3 sample_h(Vec3 wo, Vec2f u) const {
        const Vec3 vh = normalize(Vec3{alpha * wo.x, alpha * wo.y, wo.z});
        const float len2 = vh.x * vh.x + vh.y * vh.y;
        const Vec3 t1 = len2 > 0.0f ? Vec3{-vh.y, vh.x, 0.0f} / std::sqrt(len2) : Vec3{1, 0, 0};
        const Vec3 t2 = cross(vh, t1);
        const float r = std::sqrt(u.x), phi = 2.0f * pi * u.y;
        const float p1 = r * std::cos(phi);
        float p2 = r * std::sin(phi);
        const float s = 0.5f * (1.0f + vh.z);
        p2 = (1.0f - s) * std::sqrt(std::max(0.0f, 1.0f - p1 * p1)) + s * p2;
        const Vec3 nh = t1 * p1 + t2 * p2 + vh * std::sqrt(std::max(0.0f, 1.0f - p1 * p1 - p2 * p2));
        return normalize(Vec3{alpha * nh.x, alpha * nh.y, std::max(1e-6f, nh.z)});
    }
    /// Solid-angle pdf of reflecting wo into wi by sample_h.
    float pdf_reflect(Vec3 wo, Vec3 wi) const {
        Vec3 h = wo + wi;
        if (h == Vec3{0, 0, 0}) return 0.0f;
        h = normalize(h);
        return g1(wo) * d(h) / (4.0f * wo.z);
    }
};

inline Vec3 reflect_z(Vec3 w) { return {-w.x, -w.y, w.z}; }

/// One BSDF sample: direction, weight f * |cos| / pdf, pdf (solid angle; 0 for delta lobes).
struct BsdfSample {
    Vec3 wi;
    Vec3 weight;
    float pdf = 0.0f;
    bool delta = false;
};

/// A material at one hit, in a local frame whose z is the shading normal on wo's side
/// (for dielectrics: on the front side; `entering` says whether wo is outside).
struct Bsdf {
    const RenderMaterial* m;
    bool entering = true;

    bool has_smooth_lobe_only() const {
        return m->kind == BsdfKind::mirror || m->kind == BsdfKind::dielectric;
    }

    float plastic_specular_probability(Vec3 wo) const {
        const float f0 = (m->ior - 1.0f) * (m->ior - 1.0f) / ((m->ior + 1.0f) * (m->ior + 1.0f));
        const float fs = schlick(Vec3{f0, f0, f0}, wo.z).x;
        const float fd = (1.0f - fs) * luminance(m->albedo);
        return std::clamp(fs / std::max(fs + fd, 1e-6f), 0.1f, 0.9f);
    }

    /// f(wo, wi) * |cos wi| for the non-delta lobes (wo.z > 0 assumed).
    Vec3 eval(Vec3 wo, Vec3 wi) const {
        if (wi.z <= 0.0f || wo.z <= 0.0f) return {};
        switch (m->kind) {
        case BsdfKind::diffuse: return m->albedo * (inv_pi * wi.z);
        case BsdfKind::conductor: {
            const Ggx ggx{m->alpha};
            const Vec3 h = normalize(wo + wi);
            const Vec3 f = schlick(m->specular, dot(wi, h));
            return f * (ggx.d(h) * ggx.g(wo, wi) / (4.0f * wo.z));
        }
        case BsdfKind::plastic: {
            const Ggx ggx{m->alpha};
            const Vec3 h = normalize(wo + wi);
            const float f0 = (m->ior - 1.0f) * (m->ior - 1.0f) / ((m->ior + 1.0f) * (m->ior + 1.0f));
            const float fs = schlick(Vec3{f0, f0, f0}, dot(wi, h)).x;
            const float spec = fs * ggx.d(h) * ggx.g(wo, wi) / (4.0f * wo.z);
            const float fd_o = schlick(Vec3{f0, f0, f0}, wo.z).x, fd_i = schlick(Vec3{f0, f0, f0}, wi.z).x;
            return Vec3{spec, spec, spec} + m->albedo * ((1.0f - fd_o) * (1.0f - fd_i) * inv_pi * wi.z);
        }
        default: return {};
        }
    }

    float pdf(Vec3 wo, Vec3 wi) const {
        if (wi.z <= 0.0f || wo.z <= 0.0f) return 0.0f;
        switch (m->kind) {
        case BsdfKind::diffuse: return wi.z * inv_pi;
        case BsdfKind::conductor: return Ggx{m->alpha}.pdf_reflect(wo, wi);
        case BsdfKind::plastic: {
            const float ps = plastic_specular_probability(wo);
            return ps * Ggx{m->alpha}.pdf_reflect(wo, wi) + (1.0f - ps) * wi.z * inv_pi;
        }
        default: return 0.0f;
        }
    }

    bool sample(Vec3 wo, Vec2f u, float uc, BsdfSample& out) const {
        switch (m->kind) {
        case BsdfKind::diffuse:
            if (wo.z <= 0.0f) return false;
            out.wi = cosine_sample(u);
            out.pdf = out.wi.z * inv_pi;
            out.weight = m->albedo;
            return out.pdf > 0.0f;
        case BsdfKind::mirror:
            out.wi = reflect_z(wo);
            out.weight = m->specular;
            out.delta = true;
            return true;
        case BsdfKind::dielectric: {
            // wo.z > 0: outside (frame on the front side). eta = n_t / n_i.
            const float eta = entering ? m->ior : 1.0f / m->ior;
            const float cos_o = std::fabs(wo.z);
            const float f = fresnel_dielectric(cos_o, eta);
            out.delta = true;
            if (uc < f) {
                out.wi = reflect_z(wo);
                out.weight = {1, 1, 1};
                return true;
            }
            const float sin2_t = (1.0f - cos_o * cos_o) / (eta * eta);
            const float cos_t = std::sqrt(std::max(0.0f, 1.0f - sin2_t));
            const float sign = wo.z > 0.0f ? 1.0f : -1.0f;
            out.wi = normalize(Vec3{-wo.x / eta, -wo.y / eta, -sign * cos_t});
            // Radiance is scaled by 1/eta^2 when crossing into the denser medium (pbrt-v4 9.5.2).
            const float scale = 1.0f / (eta * eta);
            out.weight = {scale, scale, scale};
            return true;
        }
        case BsdfKind::conductor:
        case BsdfKind::plastic: {
            if (wo.z <= 0.0f) return false;
            const Ggx ggx{m->alpha};
            if (m->kind == BsdfKind::plastic && uc >= plastic_specular_probability(wo)) {
                out.wi = cosine_sample(u);
            } else {
                const Vec3 h = ggx.sample_h(wo, u);
                out.wi = h * (2.0f * dot(wo, h)) - wo;
            }
            if (out.wi.z <= 0.0f) return false;
            out.pdf = pdf(wo, out.wi);
            if (!(out.pdf > 0.0f)) return false;
            out.weight = eval(wo, out.wi) / out.pdf;
            return true;
        }
        }
        return false;
    }
};

}  // namespace boxwood::render::detail
