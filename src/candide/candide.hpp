// Module candide: the Candide-3 parametric face model (Ahlberg, LiTH-ISY-R-2326) and everything that
// turns it into geometry: the .wfm reader, evaluation g = g-bar + S sigma + A alpha with global pose and
// weak-perspective projection and their analytic Jacobians, the Candide vertex <-> MPEG-4 feature point
// table, which triangles face the camera, landmark schemes (iBUG-68, Cootes-58) mapped onto the mesh with
// a PTS reader, the regularised least-squares fit of pose, shape and animation units to landmarks, and
// overlay drawing. Depends on core, mpeg4, Eigen, nlohmann-json (in .cpp only) and OpenCV core/imgproc.
#pragma once

#include "candide/deformation.hpp"
#include "candide/fdp_map.hpp"
#include "candide/fit.hpp"
#include "candide/landmark_scheme.hpp"
#include "candide/model.hpp"
#include "candide/overlay.hpp"
#include "candide/pose.hpp"
#include "candide/surface_point.hpp"
#include "candide/visibility.hpp"
