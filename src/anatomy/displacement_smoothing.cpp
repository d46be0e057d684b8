#include "anatomy/displacement_smoothing.hpp"

#include <algorithm>

namespace facedrive::anatomy
{

VertexGraph vertex_graph(const Eigen::Matrix<std::uint32_t, 3, Eigen::Dynamic>& triangles,
                         std::size_t vertex_count)
{
    std::vector<std::vector<std::uint32_t>> lists(vertex_count);
    for (Eigen::Index t = 0; t < triangles.cols(); ++t)
    {
        for (int k = 0; k < 3; ++k)
        {
            const std::uint32_t a = triangles(k, t);
            const std::uint32_t b = triangles((k + 1) % 3, t);
            lists[a].push_back(b);
            lists[b].push_back(a);
        }
    }
    VertexGraph graph;
    graph.offsets.reserve(vertex_count + 1);
    graph.offsets.push_back(0);
    for (auto& list : lists)
    {
        std::sort(list.begin(), list.end());
        list.erase(std::unique(list.begin(), list.end()), list.end());
        graph.neighbours.insert(graph.neighbours.end(), list.begin(), list.end());
        graph.offsets.push_back(static_cast<std::uint32_t>(graph.neighbours.size()));
    }
    return graph;
}

void smooth_displacements(const VertexGraph& graph, int iterations, Eigen::Matrix3Xf& deltas)
{
    constexpr float weight = 0.5f;
    Eigen::Matrix3Xf next = deltas;
    for (int i = 0; i < iterations; ++i)
    {
        for (Eigen::Index v = 0; v < deltas.cols(); ++v)
        {
            const auto begin = graph.offsets[static_cast<std::size_t>(v)];
            const auto end = graph.offsets[static_cast<std::size_t>(v) + 1];
            if (begin == end)
            {
                continue;
            }
            Eigen::Vector3f mean = Eigen::Vector3f::Zero();
            for (auto n = begin; n < end; ++n)
            {
                mean += deltas.col(graph.neighbours[n]);
            }
            mean /= static_cast<float>(end - begin);
            next.col(v) = (1.0f - weight) * deltas.col(v) + weight * mean;
        }
        deltas.swap(next);
    }
}

} // namespace facedrive::anatomy
