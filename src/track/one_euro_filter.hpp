// The One Euro filter (Casiez, Roussel & Vogel, CHI 2012): a first-order low-pass whose cutoff rises with
// the signal's speed, so a still face stops jittering while fast motion keeps little lag. Applied per
// coordinate to the tracked vertices by `track --smooth` (off by default: analysis files keep raw fits).
#pragma once

#include <Eigen/Core>

namespace facedrive::track
{

struct OneEuroOptions
{
    double min_cutoff_hz = 1.0;        // cutoff when still: lower = smoother
    double beta = 0.05;                // cutoff increase per unit of speed (px/s): higher = less lag
    double derivative_cutoff_hz = 1.0; // low-pass on the speed estimate
};

class OneEuroFilter
{
public:
    explicit OneEuroFilter(OneEuroOptions options = {}) : options_(options) {}

    // Filters `values` in place (any fixed size per run); the first call after reset() passes through.
    // `time_s` must increase; equal times pass the values through unchanged.
    void filter(Eigen::Ref<Eigen::ArrayXf> values, double time_s);
    void reset() { primed_ = false; }

private:
    OneEuroOptions options_;
    bool primed_ = false;
    double last_time_s_ = 0;
    Eigen::ArrayXf value_;
    Eigen::ArrayXf speed_;
};

} // namespace facedrive::track
