// Assembling the AFM from the synthesised targets: face-frame neutral, normal deltas, rigs and metadata.
#include "anatomy/face_model_builder.hpp"

#include "anatomy/anatomy_input.hpp"
#include "anatomy/displacement_smoothing.hpp"
#include "anatomy/local_refinement.hpp"
#include "anatomy/tissue_model.hpp"
#include "core/error.hpp"
#include "head/mesh_geometry.hpp"
#include "mpeg4/fap_table.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

namespace facedrive::anatomy
{
namespace
{
afm::EyeRig eye_rig(const std::vector<std::uint32_t>& vertices, const Eyeball& eye)
{
    afm::EyeRig rig;
    if (eye.present && !vertices.empty())
    {
        rig.vertices = vertices;
        rig.centre = eye.centre.cast<float>();
    }
    return rig;
}

// Zero the components below `epsilon` so that targets which move few vertices are stored sparse.
void clean(Eigen::Matrix3Xf& deltas, float epsilon)
{
    for (Eigen::Index v = 0; v < deltas.cols(); ++v)
    {
        if (deltas.col(v).cwiseAbs().maxCoeff() < epsilon)
        {
            deltas.col(v).setZero();
        }
    }
}
// The mesh vertex nearest to a feature point (where the target's reference motion is measured).
Eigen::Index nearest_vertex(const Eigen::Matrix3Xf& positions, const Eigen::Vector3f& point)
{
    Eigen::Index best = 0;
    (positions.colwise() - point).colwise().squaredNorm().minCoeff(&best);
    return best;
}

// Smooths the target, then scales it so the feature point's motion along the FAP direction is what the
// synthesis calibrated it to be (smoothing only shrinks a peak, so the scale is >= 1; it is capped so a
// point the smoothing nearly cancelled cannot blow the field up).
void smooth_target(const VertexGraph& graph, int iterations,
                   const std::map<int, FeaturePoint>& feature_points, int fap, Eigen::Matrix3Xf& deltas)
{
    const auto& info = mpeg4::fap_info(mpeg4::FapId{fap});
    const auto point = feature_points.find(fap);
    const Eigen::Vector3f direction = info.direction.cast<float>();
    float before = 0;
    Eigen::Index vertex = -1;
    if (!info.is_rotation && point != feature_points.end() && direction.squaredNorm() > 0)
    {
        vertex = point->second.vertex;
        before = deltas.col(vertex).dot(direction);
    }
    smooth_displacements(graph, iterations, deltas);
    if (vertex >= 0 && std::abs(before) > 0)
    {
        const float after = deltas.col(vertex).dot(direction);
        if (after * before > 0)
        {
            deltas *= std::clamp(before / after, 1.0f, 3.0f);
        }
    }
}
} // namespace

afm::FaceModel build_face_model(const head::HeadDescription& description, const head::Mesh& mesh,
                                const AnatomyConfig& config, const BuildOptions& options, BuildReport* report)
{
    const AnatomyInput input = anatomy_input(description, mesh);
    head::Mesh face_mesh = mesh;
    face_mesh.positions = input.positions.cast<float>();
    if (mesh.normals.cols() == mesh.positions.cols())
    {
        face_mesh.normals = description.frame.rotation.cast<float>() * mesh.normals;
    }
    afm::FaceModel model = build_face_model(input, std::move(face_mesh), config, options, report);
    model.hidden_parts = description.hidden_mesh_parts;
    if (const auto lashes = description.parts.find("eyelashes"); lashes != description.parts.end())
    {
        model.strand_parts = lashes->second.mesh_parts;
    }
    return model;
}

afm::FaceModel build_face_model(const AnatomyInput& input, head::Mesh face_mesh, const AnatomyConfig& config,
                                const BuildOptions& options, BuildReport* report)
{
    if (face_mesh.positions.cols() != input.positions.cols())
    {
        throw Error("anatomy: the face mesh and the anatomy input have different vertex counts");
    }
    SynthesisOptions synthesis_options;
    synthesis_options.progress = options.progress;
    synthesis_options.threads = options.threads;
    synthesis_options.faps = options.faps;
    const auto start = std::chrono::steady_clock::now();
    // The tissue is simulated on a locally refined copy of the skin; the targets are read back at the
    // original vertices, which keep their indices.
    RefinementReport refinement;
    const AnatomyInput simulated =
        refine_locally(input, config.tissue.refinement, mpeg4::measure_fapu(input.fdps).es0, &refinement);
    Synthesis synthesis = synthesise_targets(simulated, config, synthesis_options);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const TissueModel& tissue = synthesis.tissue;

    afm::FaceModel model;
    model.neutral = std::move(face_mesh);
    // The mesh's own normals (they keep its smoothing across UV seams) when it has them; the normal deltas
    // are differences of area-weighted normals of the moved and the neutral mesh.
    Eigen::Matrix3Xf computed_neutral;
    head::compute_normals(model.neutral.positions, model.neutral.triangles, computed_neutral);
    if (model.neutral.normals.cols() != model.neutral.positions.cols())
    {
        model.neutral.normals = computed_neutral;
    }

    const auto& f = tissue.fapu;
    model.fapu = {{"ES0", f.es0}, {"IRISD0", f.irisd0}, {"ENS0", f.ens0}, {"MNS0", f.mns0}, {"MW0", f.mw0}};
    for (const auto& [name, p] : input.fdps)
    {
        model.fdp_positions[name] = p.cast<float>();
    }
    model.left_eye = eye_rig(input.left_eyeball, tissue.left_eye);
    model.right_eye = eye_rig(input.right_eyeball, tissue.right_eye);
    model.visemes = config.visemes;
    model.expressions = config.expressions;

    std::string pivot_source;
    for (const auto& spec : config.tissue.head_pivot)
    {
        if (const auto p = evaluate_point(spec, input.fdps, tissue.es0))
        {
            model.head_pivot = p->cast<float>();
            for (const auto& fdp : spec.fdps)
            {
                pivot_source += (pivot_source.empty() ? "FDP " : " + ") + fdp;
            }
            if (!spec.offset_es0.isZero())
            {
                pivot_source += " (estimated, offset in ES0)";
            }
            break;
        }
    }
    if (pivot_source.empty())
    {
        // Last resort: between the jaw condyles, which lie just in front of the top of the spine.
        model.head_pivot = (0.5 * (tissue.condyle_left + tissue.condyle_right)).cast<float>();
        pivot_source = "midpoint of the jaw condyles (estimated)";
    }

    const float epsilon = static_cast<float>(1e-6 * tissue.es0);
    Eigen::Matrix3Xf moved, normals;
    const VertexGraph graph = vertex_graph(model.neutral.triangles, model.neutral.vertex_count());
    // Where each target's FAP value is read: the vertex nearest its feature point.
    std::map<int, FeaturePoint> feature_points;
    for (const auto& t : synthesis.targets)
    {
        const auto fdp =
            model.fdp_positions.find(std::string(mpeg4::fap_info(mpeg4::FapId{t.fap}).feature_point));
        if (fdp != model.fdp_positions.end() && !feature_points.contains(t.fap))
        {
            feature_points[t.fap] =
                FeaturePoint{fdp->second, nearest_vertex(model.neutral.positions, fdp->second)};
        }
    }
    for (auto& t : synthesis.targets)
    {
        afm::MorphTarget target;
        target.fap = t.fap;
        target.name = afm::target_name(t.fap, t.reference_value);
        target.reference_value = t.reference_value;
        target.position_deltas = t.deltas.leftCols(input.positions.cols()).cast<float>();
        if (options.smoothing_iterations > 0)
        {
            smooth_target(graph, options.smoothing_iterations, feature_points, t.fap, target.position_deltas);
        }
        model.targets.push_back(std::move(target));
        if (report != nullptr)
        {
            report->targets.push_back(t.report);
        }
    }
    std::vector<DecouplingReport> decoupling;
    std::vector<HeldPointsReport> held_points;
    if (options.decouple)
    {
        decoupling = decouple_targets(model.targets, config.decoupled_groups, model.neutral.positions,
                                      feature_points, tissue.fapu);
        for (const auto& rule : config.held_points)
        {
            auto held =
                hold_feature_points(model.targets, rule.moved_by, rule.hold, feature_points, tissue.fapu);
            held_points.insert(held_points.end(), held.begin(), held.end());
            held = hold_feature_points_smoothly(
                model.targets, rule.moved_by, rule.hold_smoothly, model.neutral.positions,
                static_cast<float>(rule.smooth_radius_mw0 * tissue.fapu.mw0), feature_points, tissue.fapu);
            held_points.insert(held_points.end(), held.begin(), held.end());
        }
    }
    for (auto& target : model.targets)
    {
        clean(target.position_deltas, epsilon);
        if (options.normal_deltas)
        {
            moved = model.neutral.positions + target.position_deltas;
            head::compute_normals(moved, model.neutral.triangles, normals);
            target.normal_deltas = normals - computed_neutral;
            clean(target.normal_deltas, 1e-5f);
        }
    }
    if (report != nullptr)
    {
        report->decoupling = std::move(decoupling);
        report->held_points = std::move(held_points);
        report->refinement = refinement;
        report->skipped = synthesis.skipped;
        report->head_pivot_source = pivot_source;
        report->condyle_left = tissue.condyle_left;
        report->condyle_right = tissue.condyle_right;
        report->tissue_nodes = tissue.node_count;
        report->unknowns = tissue.unknown_count();
        report->springs = tissue.springs.size();
        report->synthesis_seconds = seconds;
    }
    return model;
}

} // namespace facedrive::anatomy
