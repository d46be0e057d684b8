// Module track: following one face through video with the person-specific AAM and turning it into data.
// It owns the frame sources (video file, image, folder of images, camera), the tracking state machine
// (Viola-Jones start, each frame fitted from the previous one by the POIC fitter of aam/, re-detection near
// the last position and then in the whole frame when the fit's quality says lost), the per-frame outputs
// (JSONL points with the MPEG-4 feature points, overlay video, the .fap stream through the FAP encoder), One
// Euro smoothing, the FAP plot, and accuracy against hand-placed markups. Depends on aam, candide, detect,
// mpeg4, core, Eigen and OpenCV.
#pragma once

#include "track/aam_fitter.hpp"
#include "track/fap_encoder.hpp"
#include "track/fap_plot.hpp"
#include "track/fap_stream.hpp"
#include "track/fdp_accuracy.hpp"
#include "track/frame_source.hpp"
#include "track/one_euro_filter.hpp"
#include "track/overlay_video.hpp"
#include "track/points_jsonl.hpp"
#include "track/track_outputs.hpp"
#include "track/track_run.hpp"
#include "track/tracker.hpp"
