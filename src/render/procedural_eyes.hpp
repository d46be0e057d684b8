// Eyes a viewer can read on a head whose eyeballs have no texture (the ICT head's sclera and iris parts are
// two plain grey spheres, so its eyes render as dark holes): a procedural eye texture (white sclera
// reddening toward the back, a radially streaked iris with a dark limbal ring, a black pupil) mapped onto
// every eyeball vertex by the direction from the eye centre: polar angle theta from the eye's axis (+Z, the
// neutral gaze of the MPEG-4 face frame) and azimuth phi give uv = 0.5 + 0.5 (theta / pi) (cos phi, sin phi),
// so the front pole is the texture centre and the map has no seam except at the hidden back pole. The UVs
// move with the eyeball, so FAPs 23-26 turn the iris with it in the player and in glTF viewers alike.
// Anatomy (adult eye): iris diameter about 11.7 mm on a 24 mm eyeball, i.e. the limbus about 29 degrees
// from the axis seen from the centre of rotation; pupil a third of the iris diameter (the MPEG-4 neutral
// face, MPEG4_FBA.md 0).
#pragma once

#include "afm/face_model.hpp"

#include <opencv2/core.hpp>

namespace facedrive::render
{

struct ProceduralEyeOptions
{
    int texture_px = 512;
    double iris_angle_deg = 29.0;       // limbus, from the eye's axis
    double pupil_fraction = 1.0 / 3.0;  // pupil diameter / iris diameter
    cv::Vec3b iris_bgr = {70, 95, 110}; // a hazel-brown iris
};

// The texture (CV_8UC3 BGR, texture_px square) in the mapping above.
[[nodiscard]] cv::Mat make_eye_texture(const ProceduralEyeOptions& options = {});

// The texture coordinate (Mesh::uvs convention, v = 0 at the image bottom) of a point at `offset` from the
// eye centre.
[[nodiscard]] Eigen::Vector2f eye_uv(const Eigen::Vector3f& offset);

// When the model has eye rigs, no diffuse texture and no eye texture yet: sets the rigged vertices' UVs
// (creating zero UVs for the rest when the mesh has none) and stores the texture as PNG in
// model.eye_texture. Returns whether it did.
bool add_procedural_eyes(afm::FaceModel& model, const ProceduralEyeOptions& options = {});

} // namespace facedrive::render
