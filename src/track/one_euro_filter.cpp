#include "track/one_euro_filter.hpp"

#include <cmath>
#include <numbers>

namespace facedrive::track
{
namespace
{
// Smoothing factor of an exponential low-pass with this cutoff at this sampling interval.
float alpha(double cutoff_hz, double dt_s)
{
    const double tau = 1.0 / (2.0 * std::numbers::pi * cutoff_hz);
    return static_cast<float>(1.0 / (1.0 + tau / dt_s));
}
} // namespace

void OneEuroFilter::filter(Eigen::Ref<Eigen::ArrayXf> values, double time_s)
{
    if (!primed_ || value_.size() != values.size())
    {
        value_ = values;
        speed_.setZero(values.size());
        last_time_s_ = time_s;
        primed_ = true;
        return;
    }
    const double dt = time_s - last_time_s_;
    if (!(dt > 0))
    {
        values = value_;
        return;
    }
    last_time_s_ = time_s;
    const float a_d = alpha(options_.derivative_cutoff_hz, dt);
    const float inv_dt = static_cast<float>(1.0 / dt);
    const float two_pi = static_cast<float>(2.0 * std::numbers::pi);
    for (Eigen::Index i = 0; i < values.size(); ++i)
    {
        const float raw_speed = (values[i] - value_[i]) * inv_dt;
        speed_[i] += a_d * (raw_speed - speed_[i]);
        const float cutoff = static_cast<float>(options_.min_cutoff_hz + options_.beta * std::abs(speed_[i]));
        const float tau = 1.0f / (two_pi * cutoff);
        const float a = 1.0f / (1.0f + tau * inv_dt);
        value_[i] += a * (values[i] - value_[i]);
        values[i] = value_[i];
    }
}

} // namespace facedrive::track
