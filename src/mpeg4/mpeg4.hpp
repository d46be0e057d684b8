// Module mpeg4: the facts of MPEG-4 Face and Body Animation (ISO/IEC 14496-2 Annex C) that the rest of
// facedrive speaks: the 68 Facial Animation Parameters (name, FAP unit, direction, feature point,
// quantiser) and the order in which the rotation FAPs compose; the 84 FDP feature points with their
// left/right pairs, the FAP groups, the 15 visemes and 6 expressions; FAP units (FAPU) measured on a
// neutral face; FAP frames and sequences; and the ASCII `.fap` file format that Xface and other players
// read. It depends only on core and Eigen.
#pragma once

#include "mpeg4/fap_file.hpp"
#include "mpeg4/fap_frame.hpp"
#include "mpeg4/fap_summary.hpp"
#include "mpeg4/fap_table.hpp"
#include "mpeg4/fapu.hpp"
#include "mpeg4/fdp_table.hpp"
#include "mpeg4/rotation_faps.hpp"
