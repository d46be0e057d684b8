// Synthesising one morph target per FAP on a head (ANATOMY.md 1.4, 5.3): build the tissue model and the
// muscles once, factor the solver once, then per FAP (in parallel over a fixed partition) pick its generator
// (fap_targets.json: muscles, jaw rotation / translation, eyeball transform), find non-negative muscle
// activations by least squares on the linearised response of the FAP's feature point, and refine the
// overall activation by secant steps on full equilibrium solves until the point moves by the reference FAP
// value (FAPUs measured on the head) along the FAP's direction. The target is the equilibrium displacement
// of every vertex: skin from the tissue, lower teeth and tongue with the jaw, eyeballs rigidly, other parts
// (eyelashes, mouth socket) with their nearest skin or teeth vertex.
#pragma once

#include "anatomy/anatomy_config.hpp"
#include "anatomy/anatomy_input.hpp"
#include "anatomy/muscle.hpp"
#include "anatomy/tissue_model.hpp"
#include "core/progress.hpp"

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace facedrive::anatomy
{

struct TargetReport
{
    int fap = 0;
    std::string name;                                        // FAP name
    std::string generator;                                   // "muscles", "jaw rotation", ...
    std::vector<std::pair<std::string, double>> activations; // muscle -> activation; jaw: "angle_rad"/"shift"
    double reference_value = 0;
    double achieved_value = 0; // FAP units reached by the feature point along the FAP direction
    double off_axis = 0;       // |displacement off the FAP direction| / |displacement|
    double contraction = 0;    // largest muscle contraction used (fraction)
    int iterations = 0;        // solver iterations over all calibration rounds
    double residual = 0, residual_limit = 0;
    bool converged = true;
    std::string warning; // e.g. "contraction 0.55 beyond the muscle's range 0.4"
};

struct SynthesisedTarget
{
    int fap = 0;
    double reference_value = 0;
    Eigen::Matrix3Xd deltas; // 3 x V position displacement, face frame
    TargetReport report;
};

struct SynthesisOptions
{
    ProgressCallback progress;
    int threads = 0;       // 0: tissue_layers.json solver.threads
    std::vector<int> faps; // only these (empty: every FAP in fap_targets.json the head can show)
};

struct Synthesis
{
    TissueModel tissue;
    std::vector<Muscle> muscles;
    std::vector<SynthesisedTarget> targets; // in fap_targets.json order
    std::vector<std::string> skipped;       // "FAP 29 dilate_l_pupil: the head has no left eyeball"
};

[[nodiscard]] Synthesis synthesise_targets(const AnatomyInput& input, const AnatomyConfig& config,
                                           const SynthesisOptions& options = {});

} // namespace facedrive::anatomy
