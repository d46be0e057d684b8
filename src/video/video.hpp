// Module video: writing frames to video files through FFmpeg's libraries (H.264 with libx264 at a chosen
// preset and quality, atomically, checked by reading the file back). It depends on core only, so that
// tracking (the overlay video) and rendering (play, live) share one encoder.
#pragma once

#include "video/video_sink.hpp"
