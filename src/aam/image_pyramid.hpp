// Gaussian image pyramid (float grey) and the coordinate change between its octaves, shared by training
// and fitting so both sample the face at the density closest to the reference frame's. A fit samples only
// the face and one or two octaves, so the pyramid can also be built lazily over a region: octave 0 is the
// caller's float image itself (never copied), and octave o is computed, on first request, only over the
// region (pyrDown of the region of octave o - 1, into full-size buffers so coordinates do not change).
// Inside the region, away from its edges by guard_px(), the values equal those of the whole-image pyramid
// exactly; covers() says whether a shape's samples stay there.
#pragma once

#include "aam/similarity.hpp"

#include <opencv2/core.hpp>
#include <vector>

namespace facedrive::aam
{

class ImagePyramid
{
public:
    // Octave 0 = `gray` as CV_32FC1 (values as given, e.g. 0..255); octave o+1 = pyrDown(o), all built
    // now over the whole image. A CV_32FC1 `gray` is referenced, not copied: it must stay unchanged while
    // the pyramid is used. Reuses its buffers when the size does not change (no allocation per frame).
    void build(const cv::Mat& gray, int octaves);

    // Starts a lazy pyramid of up to `octaves` octaves over `region` (octave-0 pixels; clamped to the
    // image and widened to whole pixels of the coarsest octave). Nothing is computed until octave().
    void build_region(const cv::Mat& gray, int octaves, const cv::Rect& region);
    // Grows the region (and recomputes what was built) so that it covers `box` (octave-0 pixels) plus
    // `margin_px` on every side where the image allows. Returns true when it had to grow.
    bool cover(const cv::Rect2f& box, float margin_px);
    // True when a bilinear sample anywhere in `box` (octave-o pixels) reads only exact values of octave o.
    [[nodiscard]] bool covers(int o, const cv::Rect2f& box) const;

    // The octaves the whole-image pyramid would have (sizes permitting).
    [[nodiscard]] int octave_count() const { return count_; }
    // Octave o (0 <= o < octave_count()); computed over the region first if a lazy one lacks it.
    [[nodiscard]] const cv::Mat& octave(int o);
    // Octave o of a pyramid already computed up to o (build(), or octave(o) called since the region).
    [[nodiscard]] const cv::Mat& octave(int o) const { return octaves_[static_cast<std::size_t>(o)]; }

    // Pixels next to an inner region edge whose values may differ from the whole-image pyramid's.
    [[nodiscard]] static constexpr int guard_px() { return 4; }

private:
    void compute_up_to(int o);
    [[nodiscard]] cv::Rect region_at(int o) const;
    void set_region(const cv::Rect& region);

    std::vector<cv::Mat> octaves_; // [0]: header onto the input or onto converted_
    cv::Mat converted_;            // an 8-bit input as float, over the region
    std::vector<float> rows_;      // pyrDown's horizontally filtered rows (sized once)
    cv::Mat source_;               // the input (header)
    cv::Rect region_;              // octave-0 pixels, aligned to the coarsest octave
    int count_ = 0;
    int built_ = 0; // octaves 0 .. built_ - 1 are valid over region_
};

// OpenCV's pyrDown of a CV_32FC1 image or view into `dst` (already ((cols + 1) / 2, (rows + 1) / 2)):
// the 5-tap [1 4 6 4 1] / 16 filter in both directions, reflect-101 borders at the view's edges (equal to
// cv::pyrDown's values up to the order of float additions: 1 ulp); `rows` is its scratch (grown, never
// shrunk), so it allocates nothing once sized, unlike cv::pyrDown.
void pyr_down(const cv::Mat& src, cv::Mat& dst, std::vector<float>& rows);

// Maps octave-0 pixel coordinates (pixel centres at integers) into octave o's: x_o = (x + 0.5) / 2^o - 0.5.
[[nodiscard]] Similarity octave_transform(int octave);

// The octave whose sampling density best matches a warp that has `image_px_per_frame_px` octave-0 image
// pixels per reference-frame pixel (round(log2)), clamped to [0, octave_count - 1].
[[nodiscard]] int choose_octave(float image_px_per_frame_px, int octave_count);

// Octaves to build for images of this size (down to a shorter side of about 32 px, at most 6).
[[nodiscard]] int octaves_for_size(const cv::Size& size);

} // namespace facedrive::aam
