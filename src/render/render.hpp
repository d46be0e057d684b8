// Module render: offscreen OpenGL (OSMesa) rendering of head meshes whose vertices move every frame, with a
// perspective camera, two-light shading, diffuse textures and anti-aliasing (supersampled, or edges smoothed
// afterwards); depth and triangle-id buffers and lifting image points back onto the surface; PNG output
// (MP4 through module video); drawing feature points. It depends on head, afm and video; it does not
// synthesise or blend animation, and it finds nothing in its images (module annotate does, above it).
#pragma once

#include "render/camera.hpp"
#include "render/edge_smoothing.hpp"
#include "render/fdp_overlay.hpp"
#include "render/head_view.hpp"
#include "render/mesh_renderer.hpp"
#include "render/surface_lift.hpp"
