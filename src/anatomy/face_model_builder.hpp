// From a head description to an animatable face model (afm::FaceModel, docs/afm-format.md): the neutral
// mesh mapped into the MPEG-4 face frame, one morph target per FAP the head can show (synthesis.hpp: muscles,
// jaw, eyeballs) with position deltas and the matching normal deltas, the head's FAPUs and FDPs, the eye
// rigs, the head-rotation pivot (FDP 7.1, else estimated from tissue_layers.json head_pivot) and the visemes
// and expressions of data/anatomy as FAP combinations. This is what `facedrive build-head` runs.
#pragma once

#include "afm/face_model.hpp"
#include "anatomy/anatomy_config.hpp"
#include "anatomy/anatomy_input.hpp"
#include "anatomy/local_refinement.hpp"
#include "anatomy/synthesis.hpp"
#include "anatomy/target_decoupling.hpp"
#include "core/progress.hpp"
#include "head/head_description.hpp"
#include "head/mesh.hpp"

#include <string>
#include <vector>

namespace facedrive::anatomy
{

struct BuildOptions
{
    ProgressCallback progress;
    int threads = 0;       // 0: tissue_layers.json solver.threads
    std::vector<int> faps; // only these FAPs (empty: all the head can show)
    bool normal_deltas = true;
    // Laplacian smoothing steps on each target's displacement (see displacement_smoothing.hpp); 0: off.
    int smoothing_iterations = 40;
    // Decouple the overlapping targets of fap_targets.json's decoupled_groups, and hold the lips still in
    // other FAPs' targets (its held_points; target_decoupling.hpp).
    bool decouple = true;
};

struct BuildReport
{
    std::vector<TargetReport> targets; // in model target order
    std::vector<std::string> skipped;  // FAPs / muscles the head cannot show, with the reason
    std::string head_pivot_source;     // "FDP 7.1" or the FDPs it was estimated from
    Eigen::Vector3d condyle_left = Eigen::Vector3d::Zero(),
                    condyle_right = Eigen::Vector3d::Zero(); // face frame
    std::size_t tissue_nodes = 0, unknowns = 0, springs = 0;
    double synthesis_seconds = 0;
    std::vector<DecouplingReport> decoupling;
    std::vector<HeldPointsReport> held_points;
    RefinementReport refinement;
};

// Throws Error when the head cannot be simulated (no skin, FAPUs not measurable, no condyle, ...).
[[nodiscard]] afm::FaceModel build_face_model(const head::HeadDescription& description,
                                              const head::Mesh& mesh, const AnatomyConfig& config,
                                              const BuildOptions& options = {},
                                              BuildReport* report = nullptr);

// The same from an anatomy input and its mesh already in the face frame (positions == input.positions;
// normals, UVs, parts and texture are kept), e.g. a synthetic head in tests.
[[nodiscard]] afm::FaceModel build_face_model(const AnatomyInput& input, head::Mesh face_mesh,
                                              const AnatomyConfig& config, const BuildOptions& options = {},
                                              BuildReport* report = nullptr);

} // namespace facedrive::anatomy
