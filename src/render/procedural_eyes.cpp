#include "render/procedural_eyes.hpp"

#include "core/error.hpp"

#include <cmath>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace facedrive::render
{

cv::Mat make_eye_texture(const ProceduralEyeOptions& options)
{
    const int n = std::max(options.texture_px, 16);
    const double pi = std::numbers::pi;
    const double iris = options.iris_angle_deg * pi / 180.0;
    const double pupil = iris * options.pupil_fraction;
    const double limbus = 0.12 * iris; // width of the darker limbal ring
    // Radial iris streaks: a fixed pattern (seeded), so every run writes the same texture.
    std::mt19937 random(22);
    std::uniform_real_distribution<double> phase(0.0, 2 * pi);
    const double p1 = phase(random), p2 = phase(random), p3 = phase(random);
    cv::Mat texture(n, n, CV_8UC3);
    for (int y = 0; y < n; ++y)
    {
        auto* row = texture.ptr<cv::Vec3b>(y);
        for (int x = 0; x < n; ++x)
        {
            // Image row 0 is the top, where v = 1 (Mesh::uvs has v = 0 at the bottom).
            const double u = (x + 0.5) / n - 0.5, v = 0.5 - (y + 0.5) / n;
            const double theta = std::min(2.0 * std::hypot(u, v), 1.0) * pi;
            const double phi = std::atan2(v, u);
            cv::Vec3d bgr;
            if (theta < pupil)
            {
                bgr = {12, 10, 10};
            }
            else if (theta < iris)
            {
                const double t = (theta - pupil) / (iris - pupil); // 0 at the pupil, 1 at the limbus
                const double streaks = 0.82 + 0.1 * std::sin(37 * phi + p1) + 0.06 * std::sin(61 * phi + p2) +
                                       0.05 * std::sin(13 * phi + 9 * t + p3);
                const double collarette =
                    t < 0.35 ? 1.15 - 0.4 * (0.35 - t) : 1.0; // lighter ring near the pupil
                const double rim = theta > iris - limbus ? 0.45 + 0.55 * (iris - theta) / limbus : 1.0;
                const double k = streaks * collarette * rim;
                bgr = {options.iris_bgr[0] * k, options.iris_bgr[1] * k, options.iris_bgr[2] * k};
            }
            else
            {
                // Sclera: off-white, slightly pinker and darker toward the back.
                const double t = std::clamp((theta - iris) / (0.5 * pi), 0.0, 1.0);
                bgr = {232 - 40 * t, 234 - 45 * t, 240 - 20 * t};
            }
            row[x] =
                cv::Vec3b(cv::saturate_cast<unsigned char>(bgr[0]), cv::saturate_cast<unsigned char>(bgr[1]),
                          cv::saturate_cast<unsigned char>(bgr[2]));
        }
    }
    cv::GaussianBlur(texture, texture, cv::Size(3, 3), 0.7); // no aliased pupil edge
    return texture;
}

Eigen::Vector2f eye_uv(const Eigen::Vector3f& offset)
{
    const float length = offset.norm();
    if (!(length > 0))
    {
        return {0.5f, 0.5f};
    }
    const float theta = std::acos(std::clamp(offset.z() / length, -1.0f, 1.0f));
    const float planar = std::hypot(offset.x(), offset.y());
    const float c = planar > 0 ? offset.x() / planar : 1.0f, s = planar > 0 ? offset.y() / planar : 0.0f;
    const float rho = 0.5f * theta / std::numbers::pi_v<float>;
    return {0.5f + rho * c, 0.5f + rho * s};
}

bool add_procedural_eyes(afm::FaceModel& model, const ProceduralEyeOptions& options)
{
    head::Mesh& mesh = model.neutral;
    const bool textured = !mesh.diffuse_texture.empty() || !mesh.embedded_texture.empty();
    if ((model.left_eye.vertices.empty() && model.right_eye.vertices.empty()) || textured ||
        !model.eye_texture.empty())
    {
        return false;
    }
    if (mesh.uvs.cols() != mesh.positions.cols())
    {
        mesh.uvs = Eigen::Matrix2Xf::Zero(2, mesh.positions.cols());
    }
    for (const afm::EyeRig* eye : {&model.left_eye, &model.right_eye})
    {
        for (const auto v : eye->vertices)
        {
            mesh.uvs.col(v) = eye_uv(mesh.positions.col(v) - eye->centre);
        }
    }
    if (!cv::imencode(".png", make_eye_texture(options), model.eye_texture))
    {
        throw Error("procedural eyes: cannot encode the eye texture as PNG");
    }
    return true;
}

} // namespace facedrive::render
