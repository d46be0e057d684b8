// Module aam: person-specific Active Appearance Models on a triangulated 2D shape (the frontal Candide-3
// triangles), after Matthews & Baker 2004 "Active Appearance Models Revisited": training (Procrustes and
// shape PCA with the orthonormalised similarity basis, piecewise-affine warp tables, grey appearance PCA,
// one model per pyramid level, the Project-Out Inverse Compositional precomputation, the Viola-Jones box to
// shape relation), frame selection for training, the .aam file format, inspection pictures, and the POIC
// fitter the tracker runs per frame. Depends on core, candide (mesh, landmark schemes, fit to landmarks),
// Eigen and OpenCV; training from files and detectors is the pipeline module's (pipeline/pipeline.hpp).
#pragma once

#include "aam/appearance_model.hpp"
#include "aam/frame_selection.hpp"
#include "aam/image_pyramid.hpp"
#include "aam/inspect.hpp"
#include "aam/level_sampling.hpp"
#include "aam/model.hpp"
#include "aam/model_file.hpp"
#include "aam/poic_fitter.hpp"
#include "aam/poic_precompute.hpp"
#include "aam/shape_model.hpp"
#include "aam/similarity.hpp"
#include "aam/train.hpp"
#include "aam/warp_table.hpp"
