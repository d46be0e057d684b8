// Reading and writing an animatable face model as one glTF 2.0 binary file (.afm.glb): the neutral mesh
// (positions, normals, UVs, triangles, embedded diffuse texture), one morph target per FAP (POSITION and
// NORMAL displacements, sparse when a target moves few vertices), mesh.extras.targetNames, and the AFM
// facts in mesh.extras.facedrive (FAP number and reference value per target, FAPUs, FDP positions, head
// pivot, eye rigs, viseme/expression definitions, mesh parts). Layout: docs/afm-format.md. glTF 2.0 spec:
// https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html (morph targets, sparse accessors).
#pragma once

#include "afm/face_model.hpp"

#include <filesystem>

namespace facedrive::afm
{

// Writes atomically (temporary file, then rename). Throws Error when the model is inconsistent (target
// sizes differ from the vertex count, indices out of range, ...) or the file cannot be written.
void write_face_model_glb(const std::filesystem::path& path, const FaceModel& model);

// Throws Error naming the file and what is missing or malformed (e.g. not a facedrive AFM).
[[nodiscard]] FaceModel read_face_model_glb(const std::filesystem::path& path);

// Checks the model's internal consistency (sizes, indices, FAP numbers); throws Error with `what` (e.g. the
// file name) in front of the message.
void validate_face_model(const FaceModel& model, const std::string& what);

} // namespace facedrive::afm
