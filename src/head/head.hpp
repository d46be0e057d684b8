// Module head: turning a 3D head mesh into a facedrive head. It owns the shared mesh type (head::Mesh)
// and its loading from OBJ and glTF 2.0 with validation, mesh geometry (normals, bounds, components), and
// the head description file: the mesh path, the transform of the model into the MPEG-4 face frame, the
// MPEG-4 feature points located on the mesh (with how each was obtained), and the vertex sets of the
// anatomical parts; from those it measures the head's FDP positions and FAPUs. It depends on core and
// mpeg4; it does not render (render) or animate (afm, anatomy).
#pragma once

#include "head/head_description.hpp"
#include "head/mesh.hpp"
#include "head/mesh_geometry.hpp"
#include "head/mesh_io.hpp"
