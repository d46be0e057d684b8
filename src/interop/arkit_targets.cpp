#include "interop/arkit_targets.hpp"

#include "afm/blend.hpp"

namespace facedrive::interop
{

ArkitTargetsReport add_arkit_targets(afm::FaceModel& model, const ArkitRetarget& retarget)
{
    model.named_targets.clear();
    afm::FapBlender blender(model); // pose() also records the FAPs the head cannot show
    const bool has_normals = model.neutral.normals.cols() == model.neutral.positions.cols();
    // The player's rest geometry (its normals renormalised), so untouched vertices get exactly zero deltas.
    Eigen::Matrix3Xf rest_positions, rest_normals, positions, normals;
    blender.apply(blender.pose(mpeg4::FapFrame{}), rest_positions, has_normals ? &rest_normals : nullptr);
    ArkitTargetsReport report;
    std::vector<afm::NamedTarget> shapes;
    for (int k = 0; k < arkit_shape_count; ++k)
    {
        ArkitFrame one;
        one.weights[static_cast<std::size_t>(k)] = 1.0f;
        mpeg4::FapFrame faps;
        retarget.to_faps(one, faps, false);
        const afm::FramePose pose = blender.pose(faps);
        blender.apply(pose, positions, has_normals ? &normals : nullptr);
        afm::NamedTarget target;
        target.name = std::string(arkit_shape_names()[static_cast<std::size_t>(k)]);
        target.position_deltas = positions - rest_positions;
        if (has_normals)
        {
            target.normal_deltas = normals - rest_normals;
        }
        if (target.position_deltas.cwiseAbs().maxCoeff() == 0.0f)
        {
            report.empty_shapes.push_back(target.name);
        }
        shapes.push_back(std::move(target));
    }
    report.missing_faps = blender.missing_faps();
    model.named_targets = std::move(shapes);
    return report;
}

} // namespace facedrive::interop
