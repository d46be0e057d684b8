#include "afm/synthetic.hpp"

#include <cmath>
#include <numbers>
#include <random>

namespace facedrive::afm
{

namespace
{

// A valid 2x2 RGB PNG (skin tones), enough for format and validator tests.
const std::vector<std::uint8_t>& tiny_png()
{
    static const std::vector<std::uint8_t> png = {
        0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44,
        0x52, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x02, 0x08, 0x02, 0x00, 0x00, 0x00, 0xfd,
        0xd4, 0x9a, 0x73, 0x00, 0x00, 0x00, 0x12, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0x78,
        0xb0, 0x61, 0xc6, 0x85, 0x05, 0x1d, 0x0c, 0x10, 0x0a, 0x00, 0x3b, 0x7e, 0x08, 0x41, 0x2a,
        0xed, 0xbe, 0x32, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
    return png;
}

} // namespace

FaceModel make_synthetic_face_model(const SyntheticModelOptions& options)
{
    FaceModel model;
    auto& mesh = model.neutral;
    const int rings = std::max(options.rings, 3);
    const int segments = std::max(options.segments, 3);
    // Poles plus (rings - 1) rings of `segments` vertices; the seam is shared (no UV seam duplication).
    const int v = 2 + (rings - 1) * segments;
    mesh.positions.resize(3, v);
    mesh.normals.resize(3, v);
    mesh.uvs.resize(2, v);
    auto put = [&](int i, double theta, double phi)
    {
        const Eigen::Vector3f n(static_cast<float>(std::sin(theta) * std::sin(phi)),
                                static_cast<float>(std::cos(theta)),
                                static_cast<float>(std::sin(theta) * std::cos(phi)));
        mesh.positions.col(i) = n;
        mesh.normals.col(i) = n;
        mesh.uvs.col(i) = Eigen::Vector2f(static_cast<float>(phi / (2 * std::numbers::pi)),
                                          static_cast<float>(1.0 - theta / std::numbers::pi));
    };
    put(0, 0.0, 0.0);
    for (int r = 1; r < rings; ++r)
    {
        for (int s = 0; s < segments; ++s)
        {
            put(1 + (r - 1) * segments + s, std::numbers::pi * r / rings,
                2 * std::numbers::pi * s / segments);
        }
    }
    put(v - 1, std::numbers::pi, 0.0);
    std::vector<std::uint32_t> tri;
    auto ring_vertex = [&](int r, int s)
    { return static_cast<std::uint32_t>(1 + (r - 1) * segments + (s % segments)); };
    for (int s = 0; s < segments; ++s)
    {
        // Counter-clockwise seen from outside: the sphere's outward normal.
        tri.insert(tri.end(), {0u, ring_vertex(1, s), ring_vertex(1, s + 1)});
        for (int r = 1; r < rings - 1; ++r)
        {
            tri.insert(tri.end(), {ring_vertex(r, s), ring_vertex(r + 1, s), ring_vertex(r + 1, s + 1)});
            tri.insert(tri.end(), {ring_vertex(r, s), ring_vertex(r + 1, s + 1), ring_vertex(r, s + 1)});
        }
        tri.insert(tri.end(), {ring_vertex(rings - 1, s), static_cast<std::uint32_t>(v - 1),
                               ring_vertex(rings - 1, s + 1)});
    }
    mesh.triangles = Eigen::Map<Eigen::Matrix<std::uint32_t, 3, Eigen::Dynamic>>(
        tri.data(), 3, static_cast<Eigen::Index>(tri.size() / 3));
    head::MeshPart skin{"skin", {}, {}};
    for (std::uint32_t t = 0; t < static_cast<std::uint32_t>(mesh.triangles.cols()); ++t)
    {
        skin.triangles.push_back(t);
    }
    for (std::uint32_t i = 0; i < static_cast<std::uint32_t>(v); ++i)
    {
        skin.vertices.push_back(i);
    }
    mesh.parts.push_back(std::move(skin));

    // Targets: smooth bumps about a random front-facing centre, pushing outward and a little sideways.
    std::mt19937 rng(options.seed);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    const float radius2 = options.bump_radius * options.bump_radius;
    std::vector<std::pair<int, double>> made; // (FAP, reference value)
    for (const int fap : options.faps)
    {
        made.emplace_back(fap, options.reference_value);
    }
    for (const int fap : options.negative_faps)
    {
        made.emplace_back(fap, -options.reference_value);
    }
    for (const auto& [fap, reference] : made)
    {
        MorphTarget t;
        t.fap = fap;
        t.name = target_name(fap, reference);
        t.reference_value = reference;
        const Eigen::Vector3f centre = Eigen::Vector3f(unit(rng) * 0.6f, unit(rng) * 0.6f, 1.0f).normalized();
        const Eigen::Vector3f push = (centre * 0.1f + Eigen::Vector3f(unit(rng), unit(rng), 0.0f) * 0.05f);
        t.position_deltas = Eigen::Matrix3Xf::Zero(3, v);
        if (options.with_normal_deltas)
        {
            t.normal_deltas = Eigen::Matrix3Xf::Zero(3, v);
        }
        for (int i = 0; i < v; ++i)
        {
            const float d2 = (mesh.positions.col(i) - centre).squaredNorm();
            if (d2 < radius2)
            {
                const float w = (1.0f - d2 / radius2) * (1.0f - d2 / radius2);
                t.position_deltas.col(i) = w * push;
                if (options.with_normal_deltas)
                {
                    t.normal_deltas.col(i) = w * 0.1f * Eigen::Vector3f(push.y(), -push.x(), 0.0f);
                }
            }
        }
        model.targets.push_back(std::move(t));
    }

    model.fapu = {{"ES0", 0.6}, {"IRISD0", 0.08}, {"ENS0", 0.45}, {"MNS0", 0.2}, {"MW0", 0.5}};
    model.fdp_positions = {{"2.1", {0.0f, -0.8f, 0.6f}},
                           {"3.5", {0.3f, 0.3f, 0.9f}},
                           {"3.6", {-0.3f, 0.3f, 0.9f}},
                           {"7.1", {0.0f, -0.9f, -0.2f}},
                           {"9.15", {0.0f, -0.15f, 0.98f}}};
    model.head_pivot = model.fdp_positions["7.1"];
    // Eyes: the vertices near the two pupil points.
    for (auto [eye, centre] : {std::pair{&model.left_eye, Eigen::Vector3f(0.3f, 0.3f, 0.9f)},
                               std::pair{&model.right_eye, Eigen::Vector3f(-0.3f, 0.3f, 0.9f)}})
    {
        eye->centre = centre * 0.8f;
        for (int i = 0; i < v; ++i)
        {
            if ((mesh.positions.col(i) - centre).norm() < 0.15f)
            {
                eye->vertices.push_back(static_cast<std::uint32_t>(i));
            }
        }
    }
    const int first = options.faps.empty() ? 3 : options.faps.front();
    const int last = options.faps.empty() ? 3 : options.faps.back();
    model.visemes = {{10, "aa", {{first, 400.0}}}, {1, "PP", {{last, 200.0}, {first, -100.0}}}};
    model.expressions = {{1, "joy", {{last, 300.0}}}, {3, "anger", {{first, 250.0}, {last, -80.0}}}};
    if (options.with_texture)
    {
        model.neutral.embedded_texture = tiny_png();
    }
    return model;
}

} // namespace facedrive::afm
