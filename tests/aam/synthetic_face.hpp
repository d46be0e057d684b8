// Small synthetic AAM fixtures: a grid mesh, a smooth "face" texture defined in mesh coordinates, and
// rendering of that texture onto an image through any deformed shape (the inverse of the AAM warp).
#pragma once

#include "aam/shape_model.hpp"

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

namespace facedrive::aam::testing
{

// A cols x rows grid of vertices spaced `step` apart, centred on the origin, two triangles per cell.
struct GridMesh
{
    Eigen::Matrix2Xf vertices;
    std::vector<Triangle> triangles;
};

inline GridMesh grid_mesh(int cols, int rows, float step)
{
    GridMesh mesh;
    mesh.vertices.resize(2, cols * rows);
    for (int r = 0; r < rows; ++r)
    {
        for (int c = 0; c < cols; ++c)
        {
            mesh.vertices.col(r * cols + c) =
                Eigen::Vector2f((static_cast<float>(c) - 0.5f * static_cast<float>(cols - 1)) * step,
                                (static_cast<float>(r) - 0.5f * static_cast<float>(rows - 1)) * step);
        }
    }
    for (int r = 0; r + 1 < rows; ++r)
    {
        for (int c = 0; c + 1 < cols; ++c)
        {
            const int v = r * cols + c;
            mesh.triangles.push_back({v, v + 1, v + cols});
            mesh.triangles.push_back({v + 1, v + cols + 1, v + cols});
        }
    }
    return mesh;
}

// A smooth blob pattern in mesh coordinates (units of the grid's half-size), about 40..220 grey levels.
inline float face_texture(float u, float v)
{
    return 128.0f + 50.0f * std::sin(3.1f * u + 0.4f) * std::cos(2.3f * v - 0.2f) +
           35.0f * std::exp(-((u - 0.3f) * (u - 0.3f) + (v + 0.35f) * (v + 0.35f)) * 8.0f) -
           35.0f * std::exp(-((u + 0.35f) * (u + 0.35f) + (v + 0.3f) * (v + 0.3f)) * 8.0f) +
           25.0f * std::sin(5.0f * u * v);
}

// Renders texture(u, v) (u, v = mesh position / half_size) through the piecewise-affine map that takes
// `base` onto `shape`; pixels outside the mesh get `background`. `detail` scales an extra pattern (lets
// tests vary appearance per image).
inline cv::Mat render(const Eigen::Matrix2Xf& base, const Eigen::Matrix2Xf& shape,
                      const std::vector<Triangle>& tris, cv::Size size, float half_size, float detail = 0,
                      float background = 90)
{
    cv::Mat image(size, CV_32FC1, cv::Scalar(background));
    for (const Triangle& t : tris)
    {
        const Eigen::Vector2f a = shape.col(t[0]);
        const Eigen::Vector2f b = shape.col(t[1]);
        const Eigen::Vector2f c = shape.col(t[2]);
        const float det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
        if (std::abs(det) < 1e-6f)
        {
            continue;
        }
        const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
        const int x1 = std::min(size.width - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
        const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
        const int y1 =
            std::min(size.height - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
        for (int y = y0; y <= y1; ++y)
        {
            for (int x = x0; x <= x1; ++x)
            {
                const float px = static_cast<float>(x) - a.x();
                const float py = static_cast<float>(y) - a.y();
                const float wb = (px * (c.y() - a.y()) - (c.x() - a.x()) * py) / det;
                const float wc = ((b.x() - a.x()) * py - px * (b.y() - a.y())) / det;
                const float wa = 1 - wb - wc;
                if (wa < -1e-4f || wb < -1e-4f || wc < -1e-4f)
                {
                    continue;
                }
                const Eigen::Vector2f m =
                    (wa * base.col(t[0]) + wb * base.col(t[1]) + wc * base.col(t[2])) / half_size;
                image.at<float>(y, x) =
                    face_texture(m.x(), m.y()) + detail * 30.0f * std::cos(4.0f * m.x() + 3.0f * m.y());
            }
        }
    }
    return image;
}

// Deforms the grid: mode 1 stretches the bottom rows down ("jaw"), mode 2 shears the top rows sideways.
inline Eigen::Matrix2Xf deformed(const GridMesh& mesh, float jaw, float shear)
{
    Eigen::Matrix2Xf out = mesh.vertices;
    const float top = mesh.vertices.row(1).minCoeff();
    const float height = mesh.vertices.row(1).maxCoeff() - top;
    for (Eigen::Index i = 0; i < out.cols(); ++i)
    {
        const float t = (mesh.vertices(1, i) - top) / height; // 0 top .. 1 bottom
        out(1, i) += jaw * t * t;
        out(0, i) += shear * (1 - t) * (1 - t);
    }
    return out;
}

} // namespace facedrive::aam::testing
