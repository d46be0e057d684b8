// Module detect: finding a face and its landmarks in a single grey image without any model of the person.
// It owns the Viola-Jones face detector (OpenCV cascade from Debian's opencv-data), dlib's 68-point shape
// predictor (Kazemi & Sullivan 2014, iBUG-300W order, from libdlib-data) and reading landmark point files
// (.pts). The AAM module uses it to annotate training frames automatically and the tracker to
// (re)initialise; dlib is confined to this module's .cpp files.
#pragma once

#include "core/pts_file.hpp"
#include "detect/face_detector.hpp"
#include "detect/landmark_detector.hpp"
