#include "aam/level_sampling.hpp"

namespace facedrive::aam
{

int octave_for_shape(const Eigen::Matrix2Xf& frame_mean, const Eigen::Matrix2Xf& shape, int octave_count)
{
    return choose_octave(align_similarity(frame_mean, shape).scale(), octave_count);
}

WarpSums sample_level(const ImagePyramid& pyramid, int octave, const Eigen::Matrix2Xf& shape,
                      const WarpTable& table, Eigen::Matrix2Xf& scratch, float* out)
{
    const float f = std::ldexp(1.0f, -octave);
    const float shift = 0.5f * f - 0.5f;
    scratch.resize(2, shape.cols());
    scratch = (shape * f).array() + shift;
    return warp_image(pyramid.octave(octave), scratch, table, out);
}

} // namespace facedrive::aam
