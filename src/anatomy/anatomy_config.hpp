// The anatomy module's parameters, read from data/anatomy/*.json (data/README.md): soft-tissue layers and
// regions (tissue_layers.json), muscles placed from MPEG-4 feature points (muscles.json), the generator and
// reference value of each FAP's morph target (fap_targets.json), and visemes / expressions as FAP
// combinations (visemes.json, expressions.json). Lengths are in ES0 (pupil distance), so one parameter set
// fits heads of any scale. Left/right twins are created here from records marked "mirror".
#pragma once

#include "afm/face_model.hpp"

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace facedrive::anatomy
{

// A point derived from feature points: sum(weights[i] * fdp[i]) / sum(weights) + offset_es0 * ES0.
struct PointSpec
{
    std::vector<std::string> fdps;
    std::vector<double> weights; // empty: equal weights
    Eigen::Vector3d offset_es0 = Eigen::Vector3d::Zero();
};

struct TissueRegion
{
    std::string name;
    PointSpec centre;
    double radius_es0 = 0.3;
    double thickness_es0 = 0.08;
    double attachment = 1.0; // factor on the bone attachment weight
};

struct SpringWeights
{
    double surface_structural = 1.0, surface_bending = 0.25, intermediate_structural = 0.6, shear = 0.3;
    double vertical = 1.5, attachment = 0.25, attachment_shear = 0.1;
    // Skin pre-tension: every spring also resists the relative displacement of its ends isotropically with
    // tension x its weight, the transverse stiffness that stretched skin has and a bare spring at rest lacks.
    double tension = 0.05;
};

struct SolverSpec
{
    int max_iterations = 300;
    double residual_tolerance = 1e-4;    // relative to the residual force of the undeformed tissue
    double calibration_tolerance = 0.02; // relative error of the FAP value reached
    int calibration_rounds = 5;
    int threads = 2;
    double contact_stiffness = 20; // contact penalty, times the point's own stiffness
    int contact_refactor_after = 6;
    double region_margin_es0 = 0.35; // a muscle target simulates the skin this far around its force fields //
                                     // iterations before the stiffness of the active contacts is factored in
};

// Where the skin is refined before simulation (local_refinement.hpp).
struct RefinementSpec
{
    std::vector<std::string> fdps; // around these feature points (missing ones are skipped)
    double radius_es0 = 0.3;       // of the region around each
    double max_edge_es0 = 0.03;    // largest triangle there, as the edge of an equilateral one
    int max_rounds = 2;
};

struct TissueSpec
{
    double thickness_es0 = 0.08;
    double active_radius_es0 = 0.75; // skin farther than this from every face FDP is held fixed
    SpringWeights springs;
    std::vector<TissueRegion> regions;
    std::vector<PointSpec> condyle; // left condyle, first spec whose FDPs exist wins (right: mirrored)
    std::vector<PointSpec> condyle_right;
    std::vector<PointSpec> head_pivot; // top of the spine (FAPs 48-50), first spec whose FDPs exist wins
    double jaw_band_es0 = 0.05;
    // Jaw opening (Posselt): rotation about the condylar axis plus a forward-down glide of the condyles
    // along the articular eminence (slope below the horizontal), growing with the opening angle a as
    // glide_es0_per_rad * a^2 / (a + glide_onset_rad): a hinge for small openings, ~linear in wide ones.
    double jaw_glide_es0_per_rad = 0.0;
    double jaw_glide_onset_rad = 0.2;
    double jaw_eminence_slope_rad = 0.6;
    double skull_min_gap_surface = 0.3, skull_min_gap_intermediate = 0.1; // fractions of the thickness
    double teeth_contact_radius_es0 = 0.12;
    double eyeball_min_distance = 0.97; // fraction of the neutral distance to the eyeball centre
    double muscle_surface_share = 0.4;  // part of a muscle's force applied to the surface layer
    SolverSpec solver;
    RefinementSpec refinement;
};

enum class MuscleKind
{
    Linear,
    Sphincter,
    Pressure
};

struct MuscleSpec
{
    std::string name;
    MuscleKind kind = MuscleKind::Linear;
    PointSpec origin, insertion;  // linear
    double influence_es0 = 0.25;  // linear, pressure: radius of the influence area
    double max_contraction = 0.4; // shortening fraction (linear) or displacement / influence (others)
    PointSpec centre;             // sphincter, pressure
    std::vector<std::string> axis_x, axis_y; // sphincter: two FDPs each, semi-axis = half their distance
    double axis_scale = 1.0;
    double band_centre = 1.0, band_width = 0.6; // sphincter: elliptic-radius band of the fibres
    std::optional<PointSpec> sector;            // sphincter: only the part around this point
    double sector_width_deg = 60;
    std::optional<Eigen::Vector3d> direction; // pressure: fixed direction; none: along the skin normal
};

enum class GeneratorKind
{
    Muscles,
    JawRotation,
    JawTranslation,
    EyeThrust,
    Pupil
};

struct FapTargetSpec
{
    int fap = 0;
    GeneratorKind kind = GeneratorKind::Muscles;
    std::vector<std::string> muscles;
    bool tied = false;
    double reference_value = 512;
};

struct AnatomyConfig
{
    TissueSpec tissue;
    std::vector<MuscleSpec> muscles;
    std::vector<FapTargetSpec> targets;
    // FAPs whose targets overlap (the lower lip's six): decoupled so that each moves only its own feature
    // point (target_decoupling.hpp).
    std::vector<std::vector<int>> decoupled_groups;
    // Feature points held still in other FAPs' targets, rule by rule in this order (hold_feature_points,
    // then hold_feature_points_smoothly for `hold_smoothly`, with a support of `smooth_radius_mw0` mouth
    // widths).
    struct HeldPoints
    {
        std::vector<int> moved_by, hold, hold_smoothly;
        double smooth_radius_mw0 = 0;
    };
    std::vector<HeldPoints> held_points;
    std::vector<afm::FapCombination> visemes, expressions;
};

// data/anatomy of the source tree, or $FACEDRIVE_DATA/anatomy when that is set.
[[nodiscard]] std::filesystem::path default_anatomy_data_dir();

// Reads the five files from `dir`. Throws Error "FILE: entry: what is wrong" (unknown FDP, FAP, muscle or
// kind, missing field, bad value).
[[nodiscard]] AnatomyConfig
load_anatomy_config(const std::filesystem::path& dir = default_anatomy_data_dir());

} // namespace facedrive::anatomy
