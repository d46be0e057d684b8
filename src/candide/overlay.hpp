// Pictures of a Candide-3 fit for people to look at: the projected wireframe (frontal triangles and the
// rest in different colours) and the landmarks with their fitted counterparts, drawn on the image.
#pragma once

#include "candide/landmark_scheme.hpp"
#include "candide/model.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace facedrive::candide
{

struct OverlayOptions
{
    bool draw_vertex_ids = false;
    bool draw_landmark_ids = false;
    int line_thickness = 1;
};

// Draws onto `image` (8-bit BGR): the wireframe of shape_2d (2 x 113 pixels), the landmarks (green) and
// where the scheme places them on the fitted mesh (red), with a line between each pair.
void draw_fit_overlay(cv::Mat& image, const Model& model, const Eigen::Matrix2Xf& shape_2d,
                      const LandmarkScheme& scheme, const Eigen::Matrix2Xf& landmarks,
                      const OverlayOptions& options = {});

// Draws only the wireframe.
void draw_wireframe(cv::Mat& image, const Model& model, const Eigen::Matrix2Xf& shape_2d,
                    const cv::Scalar& colour, int thickness = 1);

} // namespace facedrive::candide
