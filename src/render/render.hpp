// Module render: offscreen OpenGL (OSMesa) rendering of head meshes whose vertices move every frame, with a
// perspective camera, two-light shading, diffuse textures and anti-aliasing (supersampled, or edges smoothed
// afterwards); depth and triangle-id buffers and lifting image points back onto the surface; PNG output
// (MP4 through module video); drawing feature points; and the automatic placement of MPEG-4 feature points
// on a head from dlib landmarks found on a frontal rendering. It depends on head, afm, detect and video; it
// does not synthesise or blend animation.
#pragma once

#include "render/auto_fdp.hpp"
#include "render/camera.hpp"
#include "render/edge_smoothing.hpp"
#include "render/fdp_overlay.hpp"
#include "render/head_view.hpp"
#include "render/mesh_renderer.hpp"
#include "render/surface_lift.hpp"
