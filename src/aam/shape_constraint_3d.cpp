#include "aam/shape_constraint_3d.hpp"

#include "core/error.hpp"

namespace facedrive::aam
{
namespace
{

// Every vertex is its own landmark.
candide::LandmarkScheme vertex_scheme(int vertices)
{
    candide::LandmarkScheme scheme;
    scheme.name = "candide vertices";
    scheme.landmark_count = vertices;
    for (int v = 0; v < vertices; ++v)
    {
        scheme.points.emplace_back(candide::SurfacePoint::vertex(v));
        scheme.notes.emplace_back();
        scheme.weights.push_back(1.0f);
    }
    return scheme;
}

const candide::Model& checked(const candide::Model& model, int aam_vertices)
{
    if (model.vertex_count() != aam_vertices)
    {
        throw Error("3D shape constraint: the AAM has " + std::to_string(aam_vertices) + " vertices, " +
                    model.source.string() + " " + std::to_string(model.vertex_count()));
    }
    return model;
}

} // namespace

Shape3dConstraint::Shape3dConstraint(const candide::Model& model, int aam_vertices,
                                     Shape3dConstraintOptions options)
    : fitter_(checked(model, aam_vertices), vertex_scheme(aam_vertices), options.fit),
      options_(std::move(options))
{
}

Shape3dConstraint::~Shape3dConstraint() = default;
Shape3dConstraint::Shape3dConstraint(Shape3dConstraint&&) noexcept = default;
Shape3dConstraint& Shape3dConstraint::operator=(Shape3dConstraint&&) noexcept = default;

void Shape3dConstraint::apply(Eigen::Matrix2Xf& shape)
{
    if (options_.weight <= 0)
    {
        return;
    }
    const Eigen::Matrix2Xd& fitted = fitter_.fit_points(shape, pose_);
    shape += options_.weight * (fitted.cast<float>() - shape);
}

const candide::FitResult& Shape3dConstraint::fit(const Eigen::Matrix2Xf& shape)
{
    last_ = fitter_.fit(shape);
    pose_ = last_.pose;
    return last_;
}

} // namespace facedrive::aam
