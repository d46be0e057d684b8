// Converting a head description into the anatomy module's input (face frame, part vertex sets).
#include "anatomy/anatomy_input.hpp"

#include "core/error.hpp"

#include <algorithm>

namespace facedrive::anatomy
{

AnatomyInput anatomy_input(const head::HeadDescription& description, const head::Mesh& mesh)
{
    AnatomyInput in;
    in.positions.resize(3, mesh.positions.cols());
    for (Eigen::Index v = 0; v < mesh.positions.cols(); ++v)
    {
        in.positions.col(v) = description.frame.to_face(mesh.positions.col(v).cast<double>());
    }
    in.triangles = mesh.triangles;
    in.fdps = head::fdp_positions(description, mesh);
    in.upper_teeth = head::part_vertices(description, mesh, "upper_teeth");
    in.lower_teeth = head::part_vertices(description, mesh, "lower_teeth");
    in.tongue = head::part_vertices(description, mesh, "tongue");
    in.left_eyeball = head::part_vertices(description, mesh, "left_eyeball");
    in.right_eyeball = head::part_vertices(description, mesh, "right_eyeball");
    in.eyelashes = head::part_vertices(description, mesh, "eyelashes");
    in.skin = head::part_vertices(description, mesh, "skin");
    if (in.skin.empty())
    {
        std::vector<char> used(mesh.vertex_count(), 0);
        for (const auto* set : {&in.upper_teeth, &in.lower_teeth, &in.tongue, &in.left_eyeball,
                                &in.right_eyeball, &in.eyelashes})
        {
            for (const auto v : *set)
            {
                used[v] = 1;
            }
        }
        for (std::uint32_t v = 0; v < used.size(); ++v)
        {
            if (used[v] == 0)
            {
                in.skin.push_back(v);
            }
        }
    }
    if (in.skin.empty())
    {
        throw Error(description.source_file.string() + ": the head has no skin vertices to simulate");
    }
    return in;
}

} // namespace facedrive::anatomy
