// Module annotate: head annotation, the automatic placement of MPEG-4 feature points on a head mesh. It
// renders the head (render), finds the face and dlib's 68 landmarks on the rendering (detect), lifts them
// onto the surface and derives the FDPs by the rules in data/heads/ibug68_to_fdp.json. It sits above
// render and detect, so the renderer itself needs no detector.
#pragma once

#include "annotate/auto_fdp.hpp"
