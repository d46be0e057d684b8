// The layered soft-tissue model built automatically from a head (ANATOMY.md 1.4, 2.3, 5.1): the skin
// surface (welded skin vertices = surface nodes), an intermediate layer (dermis / muscle interface) and a
// bone layer, both offset inward along the smoothed normals by the local tissue thickness; structural,
// shear and bending springs; the bone layer attached to the skull or, below the jaw line, to the mandible,
// which rotates about the axis through the estimated condyles. Skin far from every facial feature point is
// held fixed. Constraints: skin stays outside the bone, eyelids outside the eyeball, lips in front of the
// teeth.
#pragma once

#include "anatomy/anatomy_config.hpp"
#include "anatomy/anatomy_input.hpp"
#include "mpeg4/fapu.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace facedrive::anatomy
{

// A spring between two points (point ids, see TissueModel::points) with rest length and PD weight.
struct Spring
{
    std::uint32_t a = 0, b = 0;
    double rest = 0, weight = 0;
};

struct Eyeball
{
    bool present = false;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double radius = 0;
};

// A lip node that must stay in front of the teeth surface at one teeth vertex.
struct TeethContact
{
    std::uint32_t node = 0;
    std::uint32_t teeth_vertex = 0;                        // input vertex
    Eigen::Vector3d teeth_point = Eigen::Vector3d::Zero(); // its neutral position
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();     // outward teeth normal (neutral)
    bool lower = false;                                    // moves with the jaw
    double min_offset = 0;                                 // (x - teeth) . normal must stay >= this
};

struct TissueModel
{
    std::size_t node_count = 0;             // welded skin vertices
    std::vector<std::uint32_t> vertex_node; // input vertex -> node, or no_node
    std::vector<std::uint32_t> node_vertex; // node -> one input vertex
    static constexpr std::uint32_t no_node = 0xffffffffu;

    // Points: surface nodes [0, n), intermediate [n, 2n), bone [2n, 3n); neutral positions, face frame.
    Eigen::Matrix3Xd points;
    Eigen::Matrix3Xd normals;  // per node, smoothed outward skin normal
    Eigen::VectorXd thickness; // per node
    Eigen::VectorXd jaw_weight;
    std::vector<char> active;                   // per node: simulated (else its column is fixed)
    std::vector<std::int32_t> unknown_of_point; // -1: fixed point
    std::vector<std::uint32_t> point_of_unknown;
    std::vector<Spring> springs;
    // Bone attachment of the intermediate layer: a zero-rest-length spring of this weight per node to an
    // anchor that moves with the skull / jaw (its neutral position transformed by the jaw pose).
    Eigen::VectorXd anchor_weight;
    Eigen::Matrix<std::uint32_t, 3, Eigen::Dynamic> triangles; // surface triangles over nodes

    mpeg4::FapuSet fapu;
    double es0 = 0;
    double mean_edge = 0;
    Eigen::VectorXd area_factor;                   // node area / mean node area
    std::map<std::string, std::uint32_t> fdp_node; // FDP -> nearest surface node
    mpeg4::FdpPositions fdps;

    Eigen::Vector3d condyle_left = Eigen::Vector3d::Zero(), condyle_right = Eigen::Vector3d::Zero();
    Eyeball left_eye, right_eye;
    std::vector<std::uint32_t> eyeball_nodes; // nodes kept outside an eyeball
    std::vector<char> eyeball_side;           // per entry: 0 left, 1 right
    std::vector<TeethContact> teeth_contacts;

    double tension = 0.05; // skin pre-tension (SpringWeights::tension)
    double skull_gap_surface = 0.3, skull_gap_intermediate = 0.1, eyeball_min_distance = 0.97;

    [[nodiscard]] std::size_t unknown_count() const noexcept { return point_of_unknown.size(); }
};

// Evaluates a point spec on the FDPs; nullopt when one of its FDPs is missing.
[[nodiscard]] std::optional<Eigen::Vector3d> evaluate_point(const PointSpec& spec,
                                                            const mpeg4::FdpPositions& fdps, double es0);

// Throws Error when the FAPUs cannot be measured or no condyle can be estimated.
[[nodiscard]] TissueModel build_tissue_model(const AnatomyInput& input, const TissueSpec& spec);

} // namespace facedrive::anatomy
