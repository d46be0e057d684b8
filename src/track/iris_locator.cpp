#include "track/iris_locator.hpp"

#include "core/assets.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>

namespace facedrive::track
{

// Patch pixel (x, y) (centre at x + 0.5) <-> image point: image = centre + ((x + 0.5 - W/2) u + (y + 0.5 -
// H/2) v) / scale, with u along the corner line (image left to right) and v across it (image down).
struct IrisLocator::Frame2
{
    Eigen::Vector2f centre, u, v;
    float scale = 1; // patch pixels per image pixel
    float half_w = 0, half_h = 0;

    [[nodiscard]] Eigen::Vector2f to_patch(const Eigen::Vector2f& p) const
    {
        const Eigen::Vector2f d = p - centre;
        return {scale * d.dot(u) + half_w - 0.5f, scale * d.dot(v) + half_h - 0.5f};
    }
    [[nodiscard]] Eigen::Vector2f to_image(float x, float y) const
    {
        return centre + ((x + 0.5f - half_w) * u + (y + 0.5f - half_h) * v) / scale;
    }
};

namespace
{

// std::lround without the library call (it is on the search's innermost path, twice per limbus sample):
// the same result for every float in int range, since x - trunc(x) is exact there.
[[gnu::always_inline]] inline int round_half_away(float x)
{
    const float t = std::trunc(x);
    const int i = static_cast<int>(t);
    return i + static_cast<int>(x - t >= 0.5f) - static_cast<int>(t - x >= 0.5f);
}

[[gnu::always_inline]] inline float sample(const float* data, int w, int h, float x, float y)
{
    x = std::clamp(x, 0.0f, static_cast<float>(w - 1));
    y = std::clamp(y, 0.0f, static_cast<float>(h - 1));
    const int x0 = std::min(static_cast<int>(x), w - 2 < 0 ? 0 : w - 2);
    const int y0 = std::min(static_cast<int>(y), h - 2 < 0 ? 0 : h - 2);
    const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
    const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
    const float* r0 = data + static_cast<std::ptrdiff_t>(y0) * w;
    const float* r1 = data + static_cast<std::ptrdiff_t>(y1) * w;
    return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x1]);
}

float sample_image(const cv::Mat& image, float x, float y)
{
    return sample(image.ptr<float>(0), image.cols, image.rows, x, y);
}

// Piecewise-linear lid curve through up to 4 points sorted by x, evaluated at x (clamped at the ends).
struct LidCurve
{
    std::array<Eigen::Vector2f, 4> p;
    [[nodiscard]] float at(float x) const
    {
        if (x <= p[0].x())
        {
            return p[0].y();
        }
        for (int i = 1; i < 4; ++i)
        {
            if (x <= p[i].x())
            {
                const float span = p[i].x() - p[i - 1].x();
                const float t = span > 1e-6f ? (x - p[i - 1].x()) / span : 1.0f;
                return p[i - 1].y() + t * (p[i].y() - p[i - 1].y());
            }
        }
        return p[3].y();
    }
};

LidCurve lid_curve(const Eigen::Vector2f& a, const Eigen::Vector2f& b, const Eigen::Vector2f& c,
                   const Eigen::Vector2f& d)
{
    LidCurve curve{{a, b, c, d}};
    std::sort(curve.p.begin(), curve.p.end(), [](const auto& l, const auto& r) { return l.x() < r.x(); });
    return curve;
}

// One pass of the separable [1 2 1] / 4 filter (edges replicated), src -> dst.
void smooth_121(const std::vector<float>& src, std::vector<float>& tmp, std::vector<float>& dst, int w, int h)
{
    for (int y = 0; y < h; ++y)
    {
        const float* s = src.data() + static_cast<std::ptrdiff_t>(y) * w;
        float* t = tmp.data() + static_cast<std::ptrdiff_t>(y) * w;
        for (int x = 0; x < w; ++x)
        {
            t[x] = 0.25f * (s[std::max(x - 1, 0)] + 2 * s[x] + s[std::min(x + 1, w - 1)]);
        }
    }
    for (int y = 0; y < h; ++y)
    {
        const float* up = tmp.data() + static_cast<std::ptrdiff_t>(std::max(y - 1, 0)) * w;
        const float* mid = tmp.data() + static_cast<std::ptrdiff_t>(y) * w;
        const float* down = tmp.data() + static_cast<std::ptrdiff_t>(std::min(y + 1, h - 1)) * w;
        float* d = dst.data() + static_cast<std::ptrdiff_t>(y) * w;
        for (int x = 0; x < w; ++x)
        {
            d[x] = 0.25f * (up[x] + 2 * mid[x] + down[x]);
        }
    }
}

// Parabola vertex offset (-0.5 .. 0.5) through three samples around a maximum.
float parabola_peak(float left, float centre, float right)
{
    const float denominator = left - 2 * centre + right;
    if (!(denominator < 0))
    {
        return 0;
    }
    return std::clamp(0.5f * (left - right) / denominator, -0.5f, 0.5f);
}

} // namespace

IrisLocatorOptions load_iris_locator_options(const std::filesystem::path& path)
{
    const std::filesystem::path file = path.empty() ? data_path("track/iris_locator.json") : path;
    const nlohmann::json doc = read_json_file(file, "iris locator options");
    IrisLocatorOptions o;
    const auto check = [&](const char* key, double lo, double hi)
    { return number_in_range(doc, key, lo, hi, file); };
    const auto read = [&](const char* key, float& value, double lo, double hi)
    {
        if (const auto* j = check(key, lo, hi))
        {
            value = j->get<float>();
        }
    };
    const auto read_int = [&](const char* key, int& value, int lo, int hi)
    {
        if (const auto* j = check(key, lo, hi))
        {
            if (!j->is_number_integer())
            {
                throw Error(file.string() + ": \"" + key + "\" must be a whole number");
            }
            value = j->get<int>();
        }
    };
    read_int("patch_width_px", o.patch_width_px, 8, 512);
    read_int("patch_height_px", o.patch_height_px, 4, 512);
    read("margin", o.margin, 0, 1);
    read("gradient_sigma", o.gradient_sigma, -3, 3);
    read("iris_radius", o.iris_radius, 0.05, 0.5);
    read("radius_tolerance", o.radius_tolerance, 0, 0.5);
    read("limbus_band", o.limbus_band, 0.05, 0.9);
    read("arc_half_angle_deg", o.arc_half_angle_deg, 0, 89);
    read_int("arc_samples", o.arc_samples, 1, 64);
    read("ray_half_angle_deg", o.ray_half_angle_deg, 0, 89);
    read_int("rays", o.rays, 1, 128);
    read("lid_slack", o.lid_slack, 0, 0.5);
    read("centre_under_lid", o.centre_under_lid, 0, 2);
    read("min_edge_alignment", o.min_edge_alignment, 0, 1);
    read("radius_prior_weight", o.radius_prior_weight, 0, 100);
    read("min_openness", o.min_openness, 0, 1);
    read("min_contrast", o.min_contrast, 0, 1);
    read("max_circle_shift", o.max_circle_shift, 0, 1);
    return o;
}

IrisLocator::IrisLocator(const IrisLocatorOptions& options)
    : options_(options), w_(std::max(options.patch_width_px, 8)), h_(std::max(options.patch_height_px, 4))
{
    const auto n = static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
    patch_.assign(n, 0.0f);
    smooth_.assign(n, 0.0f);
    gx_.assign(n, 0.0f);
    gy_.assign(n, 0.0f);
    mask_.assign(n, 0);
    gradient_index_.reserve(n);
    for (std::vector<float>* v : {&strong_x_, &strong_y_, &strong_gx_, &strong_gy_, &strong_term_})
    {
        v->resize(n);
    }
    // Directions within arc_half_angle of the corner line on both sides, evenly spread.
    const auto lateral =
        [&](int per_side, float half_angle_deg, std::vector<float>& dx, std::vector<float>& dy)
    {
        const double half = half_angle_deg * std::numbers::pi / 180.0;
        for (int side = 0; side < 2; ++side)
        {
            for (int k = 0; k < per_side; ++k)
            {
                const double t = per_side > 1 ? -half + 2 * half * k / (per_side - 1) : 0.0;
                const double angle = (side == 0 ? std::numbers::pi : 0.0) + t;
                dx.push_back(static_cast<float>(std::cos(angle)));
                dy.push_back(static_cast<float>(std::sin(angle)));
            }
        }
    };
    lateral(std::max(options.arc_samples, 1), options.arc_half_angle_deg, arc_dx_, arc_dy_);
    lateral(std::max(options.rays, 1), options.ray_half_angle_deg, ray_dx_, ray_dy_);
    edge_x_.reserve(ray_dx_.size());
    edge_y_.reserve(ray_dx_.size());
    lid_top_.assign(static_cast<std::size_t>(w_), 0.0f);
    lid_bottom_.assign(static_cast<std::size_t>(w_), 0.0f);
}

IrisObservation IrisLocator::locate(const cv::Mat& gray_f32, const EyeOutline& eye)
{
    IrisObservation out;
    const float eye_width_img = (eye.inner_corner - eye.outer_corner).norm();
    if (gray_f32.empty() || gray_f32.type() != CV_32FC1 || !(eye_width_img > 2.0f) ||
        !eye.outer_corner.allFinite() || !eye.inner_corner.allFinite())
    {
        return out;
    }
    out.openness = (eye.lower_lid[0] - eye.upper_lid[0]).norm() / eye_width_img;
    out.corners_mid_px = 0.5f * (eye.outer_corner + eye.inner_corner);

    // The patch: corner line along x, image left to right.
    Frame2 f;
    const bool outer_left = eye.outer_corner.x() <= eye.inner_corner.x();
    const Eigen::Vector2f a = outer_left ? eye.outer_corner : eye.inner_corner;
    const Eigen::Vector2f b = outer_left ? eye.inner_corner : eye.outer_corner;
    f.u = (b - a) / eye_width_img;
    f.v = Eigen::Vector2f(-f.u.y(), f.u.x());
    f.centre = 0.5f * (a + b);
    f.scale = static_cast<float>(w_) / (eye_width_img * (1 + 2 * options_.margin));
    f.half_w = 0.5f * static_cast<float>(w_);
    f.half_h = 0.5f * static_cast<float>(h_);
    const float eye_width = f.scale * eye_width_img; // patch pixels

    float lo = std::numeric_limits<float>::max(), hi = std::numeric_limits<float>::lowest();
    for (int y = 0; y < h_; ++y)
    {
        for (int x = 0; x < w_; ++x)
        {
            const Eigen::Vector2f p = f.to_image(static_cast<float>(x), static_cast<float>(y));
            patch_[static_cast<std::size_t>(y * w_ + x)] = sample_image(gray_f32, p.x(), p.y());
        }
    }
    smooth_121(patch_, gx_, smooth_, w_, h_);

    // The lid opening, per column, in patch coordinates.
    const Eigen::Vector2f pa = f.to_patch(a), pb = f.to_patch(b);
    const LidCurve top = lid_curve(pa, f.to_patch(eye.upper_lid[0]), f.to_patch(eye.upper_lid[1]), pb);
    const LidCurve bottom = lid_curve(pa, f.to_patch(eye.lower_lid[0]), f.to_patch(eye.lower_lid[1]), pb);
    int mask_count = 0;
    double around_sum = 0;
    int around_count = 0;
    for (int x = 0; x < w_; ++x)
    {
        const auto xf = static_cast<float>(x);
        const bool inside = xf >= pa.x() && xf <= pb.x();
        float t = top.at(xf), bt = bottom.at(xf);
        if (t > bt)
        {
            std::swap(t, bt);
        }
        constexpr float outside = 1e6f; // no opening beyond the corners, whatever the inset
        lid_top_[static_cast<std::size_t>(x)] = inside ? t : outside;
        lid_bottom_[static_cast<std::size_t>(x)] = inside ? bt : -outside;
        for (int y = 0; y < h_; ++y)
        {
            const auto yf = static_cast<float>(y);
            const bool in = inside && yf >= t && yf <= bt;
            mask_[static_cast<std::size_t>(y * w_ + x)] = in ? 1 : 0;
            mask_count += in ? 1 : 0;
            if (!in)
            {
                around_sum += smooth_[static_cast<std::size_t>(y * w_ + x)];
                ++around_count;
            }
            if (in)
            {
                lo = std::min(lo, smooth_[static_cast<std::size_t>(y * w_ + x)]);
                hi = std::max(hi, smooth_[static_cast<std::size_t>(y * w_ + x)]);
            }
        }
    }
    if (mask_count < 8 || !(hi > lo))
    {
        // Lids (nearly) shut: no opening to search.
        out.found = false;
        return out;
    }
    const float range = hi - lo;
    const double around = around_count > 0 ? around_sum / around_count : 0.0;
    out.opening_range = around > 0 ? static_cast<float>(range / around) : 0.0f;
    const auto in_opening = [&](float x, float y, float inset)
    {
        const int xi = round_half_away(x);
        if (xi < 0 || xi >= w_)
        {
            return false;
        }
        return y >= lid_top_[static_cast<std::size_t>(xi)] + inset &&
               y <= lid_bottom_[static_cast<std::size_t>(xi)] - inset;
    };

    // Gradients inside the opening grown by 2 px (the limbus touches the lids), strong ones kept.
    gradient_index_.clear();
    double sum = 0, sum2 = 0;
    for (int y = 1; y < h_ - 1; ++y)
    {
        for (int x = 1; x < w_ - 1; ++x)
        {
            const auto i = static_cast<std::size_t>(y * w_ + x);
            if (!in_opening(static_cast<float>(x), static_cast<float>(y), -2.0f))
            {
                gx_[i] = gy_[i] = 0;
                continue;
            }
            gx_[i] = 0.5f * (smooth_[i + 1] - smooth_[i - 1]);
            gy_[i] = 0.5f *
                     (smooth_[i + static_cast<std::size_t>(w_)] - smooth_[i - static_cast<std::size_t>(w_)]);
            const float m = std::hypot(gx_[i], gy_[i]);
            sum += m;
            sum2 += static_cast<double>(m) * m;
            gradient_index_.push_back(static_cast<int>(i));
        }
    }
    if (gradient_index_.empty())
    {
        return out;
    }
    const double count = static_cast<double>(gradient_index_.size());
    const double mean = sum / count;
    const double sd = std::sqrt(std::max(0.0, sum2 / count - mean * mean));
    const auto threshold = static_cast<float>(mean + options_.gradient_sigma * sd);
    std::size_t kept = 0;
    for (const int i : gradient_index_)
    {
        const float m = std::hypot(gx_[static_cast<std::size_t>(i)], gy_[static_cast<std::size_t>(i)]);
        if (m > threshold && m > 1e-6f)
        {
            gx_[static_cast<std::size_t>(i)] /= m;
            gy_[static_cast<std::size_t>(i)] /= m;
            gradient_index_[kept++] = i;
        }
    }
    gradient_index_.resize(kept);
    if (kept < 4)
    {
        return out;
    }
    for (std::size_t k = 0; k < kept; ++k)
    {
        const auto i = static_cast<std::size_t>(gradient_index_[k]);
        strong_x_[k] = static_cast<float>(gradient_index_[k] % w_);
        strong_y_[k] = static_cast<float>(gradient_index_[k] / w_);
        strong_gx_[k] = gx_[i];
        strong_gy_[k] = gy_[i];
    }

    const auto darkness = [&](int cx, int cy)
    { return (hi - smooth_[static_cast<std::size_t>(cy * w_ + cx)]) / range; };
    // Timm & Barth objective at a candidate centre (patch pixel).
    const auto objective = [&](int cx, int cy)
    {
        // The terms max(0, d . g)^2 / |d|^2 in one vectorised pass, then summed in order: the same float
        // sum as adding only the positive terms (positions are whole pixels, so |d|^2 < 1 only at the
        // centre itself, where d . g = 0 too; adding 0 changes nothing).
        using Array = Eigen::Map<const Eigen::ArrayXf>;
        const auto n = static_cast<Eigen::Index>(kept);
        const auto dx = Array(strong_x_.data(), n) - static_cast<float>(cx);
        const auto dy = Array(strong_y_.data(), n) - static_cast<float>(cy);
        Eigen::Map<Eigen::ArrayXf>(strong_term_.data(), n) =
            (dx * Array(strong_gx_.data(), n) + dy * Array(strong_gy_.data(), n)).max(0.0f).square() /
            (dx * dx + dy * dy).max(1.0f);
        float acc = 0;
        for (std::size_t k = 0; k < kept; ++k)
        {
            acc += strong_term_[k];
        }
        return darkness(cx, cy) * acc / static_cast<float>(gradient_index_.size());
    };
    // Daugman's integro-differential idea on the lateral arcs only (the lids cover the top and bottom of
    // the limbus, and their edges are the strongest gradients near it): how much brighter the sclera
    // just outside a circle (x, y, r) is than the iris just inside, averaged per side over the arc samples
    // the lids leave visible; the weaker side counts (an iris has sclera on both sides; a dark lash line
    // or lid shadow, long and thin, has dark on both sides along it). An arc beyond a corner (the eye
    // turned fully toward it) leaves one side: that side counts, halved.
    // The tracked lids are a few pixels off on a real face (and the lid margin is not a sharp line): the
    // limbus may be looked for this far beyond them; the image decides what is sclera.
    const float slack = options_.lid_slack * eye_width;
    const auto limbus_contrast = [&](float x, float y, float r, bool both_sides)
    {
        std::array<float, 2> side_sum{0, 0};
        std::array<int, 2> n{0, 0};
        const float r_in = (1 - options_.limbus_band) * r, r_out = (1 + options_.limbus_band) * r;
        for (std::size_t k = 0; k < arc_dx_.size(); ++k)
        {
            const std::size_t side = arc_dx_[k] < 0 ? 0 : 1;
            const float xo = x + r_out * arc_dx_[k], yo = y + r_out * arc_dy_[k];
            const float xi = x + r_in * arc_dx_[k], yi = y + r_in * arc_dy_[k];
            if (!in_opening(xo, yo, -slack) || !in_opening(xi, yi, -slack))
            {
                continue;
            }
            side_sum[side] += sample(smooth_.data(), w_, h_, xo, yo) - sample(smooth_.data(), w_, h_, xi, yi);
            ++n[side];
        }
        constexpr int min_samples = 2;
        if (!both_sides)
        {
            return n[0] + n[1] >= min_samples ? (side_sum[0] + side_sum[1]) / static_cast<float>(n[0] + n[1])
                                              : 0.0f;
        }
        const bool left = n[0] >= min_samples, right = n[1] >= min_samples;
        // A side's arc reaches into the corner, where the lids meet (the eye turned toward it).
        const float corner_reach = (1 + options_.limbus_band) * r + 0.5f * r;
        const bool left_corner = x - pa.x() < corner_reach, right_corner = pb.x() - x < corner_reach;
        if (left && right)
        {
            return std::min(side_sum[0] / static_cast<float>(n[0]), side_sum[1] / static_cast<float>(n[1]));
        }
        // One side only where the other reaches into its corner.
        if (left && right_corner)
        {
            return 0.5f * side_sum[0] / static_cast<float>(n[0]);
        }
        if (right && left_corner)
        {
            return 0.5f * side_sum[1] / static_cast<float>(n[1]);
        }
        return 0.0f;
    };
    const float r_prior = options_.iris_radius * eye_width; // patch pixels
    const std::array<float, 3> radii = {(1 - options_.radius_tolerance) * r_prior, r_prior,
                                        (1 + options_.radius_tolerance) * r_prior};
    // Bounds that let the search skip a candidate which cannot beat the best so far, without changing what it
    // finds: each Timm & Barth term is at most 1 (unit gradients), so the objective is at most the darkness;
    // a limbus contrast, a mean of differences of patch samples, is at most the patch's range. The margin
    // covers the rounding of terms computed as 1.
    const auto [patch_min, patch_max] = std::minmax_element(smooth_.begin(), smooth_.end());
    const float patch_range = *patch_max - *patch_min;
    constexpr float bound_margin = 1.001f;
    // The candidate's score: Timm & Barth's objective times the lateral limbus contrast of its best radius;
    // 0 when it cannot exceed `to_beat`.
    const auto score = [&](int x, int y, float to_beat, float* radius)
    {
        const float dark = darkness(x, y);
        if (dark * patch_range * bound_margin <= to_beat)
        {
            return 0.0f;
        }
        float best_contrast = 0, best_r = r_prior;
        for (const float r : radii)
        {
            const float c = limbus_contrast(static_cast<float>(x), static_cast<float>(y), r, true);
            if (c > best_contrast)
            {
                best_contrast = c;
                best_r = r;
            }
        }
        if (radius != nullptr)
        {
            *radius = best_r;
        }
        if (best_contrast <= 0 || dark * best_contrast * bound_margin <= to_beat)
        {
            return 0.0f;
        }
        return objective(x, y) * best_contrast;
    };
    int best_x = -1, best_y = -1;
    float best = 0, best_r = r_prior;
    const auto consider = [&](int x, int y)
    {
        if (x < 1 || y < 1 || x >= w_ - 1 || y >= h_ - 1 ||
            !in_opening(static_cast<float>(x), static_cast<float>(y),
                        -slack - options_.centre_under_lid * r_prior))
        {
            return;
        }
        float r = r_prior;
        const float value = score(x, y, best, &r);
        if (value > best)
        {
            best = value;
            best_x = x;
            best_y = y;
            best_r = r;
        }
    };
    for (int y = 1; y < h_ - 1; y += 2)
    {
        for (int x = 1; x < w_ - 1; x += 2)
        {
            consider(x, y);
        }
    }
    if (best_x < 0)
    {
        return out; // no dark disc with sclera beside it anywhere in the opening
    }
    const int coarse_x = best_x, coarse_y = best_y;
    for (int dy = -1; dy <= 1; ++dy)
    {
        for (int dx = -1; dx <= 1; ++dx)
        {
            if (dx != 0 || dy != 0)
            {
                consider(coarse_x + dx, coarse_y + dy);
            }
        }
    }
    float cx = static_cast<float>(best_x), cy = static_cast<float>(best_y);
    out.found = true;

    // The limbus (after Starburst, Li, Winfield & Parkhurst 2005, restricted to the lateral sectors): along
    // rays from the centre, the strongest dark-to-bright step between 0.6 and 1.4 radii, where the lids
    // leave it visible and the image gradient there points along the ray (a lid edge's gradient is
    // across the lid, not radial); then a geometric circle fit with the radius held near the search's.
    const float r_lo = 0.6f * best_r, r_hi = 1.4f * best_r;
    edge_x_.clear();
    edge_y_.clear();
    constexpr float step = 0.5f;
    constexpr int max_steps = 256;
    std::array<float, max_steps> profile{}; // intensity step at each radius along one ray
    int left_points = 0, right_points = 0;
    for (std::size_t k = 0; k < ray_dx_.size(); ++k)
    {
        const float dx = ray_dx_[k], dy = ray_dy_[k];
        int steps = 0;
        for (float r = r_lo; r <= r_hi && steps < max_steps; r += step)
        {
            const float x = cx + r * dx, y = cy + r * dy;
            if (!in_opening(x, y, -slack))
            {
                break; // under a lid: what follows is skin, not sclera
            }
            profile[static_cast<std::size_t>(steps++)] =
                sample(smooth_.data(), w_, h_, x + 0.5f * step * dx, y + 0.5f * step * dy) -
                sample(smooth_.data(), w_, h_, x - 0.5f * step * dx, y - 0.5f * step * dy);
        }
        int peak = -1;
        float peak_value = 0.05f * range;
        for (int i = 0; i < steps; ++i)
        {
            if (profile[static_cast<std::size_t>(i)] > peak_value)
            {
                peak_value = profile[static_cast<std::size_t>(i)];
                peak = i;
            }
        }
        if (peak < 0)
        {
            continue;
        }
        float r = r_lo + step * static_cast<float>(peak);
        if (peak > 0 && peak + 1 < steps)
        {
            r += step * parabola_peak(profile[static_cast<std::size_t>(peak - 1)], peak_value,
                                      profile[static_cast<std::size_t>(peak + 1)]);
        }
        const float ex = cx + r * dx, ey = cy + r * dy;
        const float gx =
            sample(smooth_.data(), w_, h_, ex + 1, ey) - sample(smooth_.data(), w_, h_, ex - 1, ey);
        const float gy =
            sample(smooth_.data(), w_, h_, ex, ey + 1) - sample(smooth_.data(), w_, h_, ex, ey - 1);
        const float g = std::hypot(gx, gy);
        if (!(g > 0) || (gx * dx + gy * dy) < options_.min_edge_alignment * g)
        {
            continue;
        }
        edge_x_.push_back(ex);
        edge_y_.push_back(ey);
        left_points += dx < 0 ? 1 : 0;
        right_points += dx > 0 ? 1 : 0;
    }

    // Geometric circle fit (Gauss-Newton on |p - c| - r, with a prior pulling r toward the search radius:
    // arcs of +-50 degrees pin the centre well but the radius less so), then once more without outliers.
    float fx = cx, fy = cy, fr = best_r;
    bool fitted = false;
    if (static_cast<int>(edge_x_.size()) >= 5 && left_points >= 2 && right_points >= 2)
    {
        fitted = true;
        for (int iteration = 0; iteration < 6 && fitted; ++iteration)
        {
            const float reject =
                iteration >= 3 ? std::max(1.0f, 0.15f * fr) : std::numeric_limits<float>::max();
            Eigen::Matrix3f jtj = Eigen::Matrix3f::Zero();
            Eigen::Vector3f jtr = Eigen::Vector3f::Zero();
            int used = 0;
            for (std::size_t i = 0; i < edge_x_.size(); ++i)
            {
                const float ddx = edge_x_[i] - fx, ddy = edge_y_[i] - fy;
                const float d = std::hypot(ddx, ddy);
                const float residual = d - fr;
                if (!(d > 1e-3f) || std::abs(residual) > reject)
                {
                    continue;
                }
                const Eigen::Vector3f j(-ddx / d, -ddy / d, -1.0f);
                jtj += j * j.transpose();
                jtr += j * residual;
                ++used;
            }
            if (used < 5)
            {
                fitted = false;
                break;
            }
            const float prior = options_.radius_prior_weight * static_cast<float>(used);
            jtj(2, 2) += prior;
            jtr(2) += prior * (fr - r_prior);
            const Eigen::Vector3f delta = jtj.ldlt().solve(-jtr);
            if (!delta.allFinite())
            {
                fitted = false;
                break;
            }
            fx += delta.x();
            fy += delta.y();
            fr += delta.z();
        }
    }
    if (fitted && fr >= 0.7f * r_prior && fr <= 1.3f * r_prior &&
        std::hypot(fx - cx, fy - cy) <= options_.max_circle_shift * eye_width &&
        in_opening(fx, fy, -slack - options_.centre_under_lid * r_prior))
    {
        cx = fx;
        cy = fy;
        out.circle_fit = true;
        out.radius_px = fr / f.scale;
    }
    else
    {
        fr = best_r;
    }

    // How much brighter the sclera beside the iris is than the iris, at the limbus, over both sides (0..1
    // of the opening's range): no dark disc with sclera beside it is no visible iris. The search's own
    // circle counts too: a fit that slides the circle up under a lid (the eye looking up) leaves its
    // lateral arcs outside the opening, though the search saw the iris with sclera on both sides.
    const float fitted_contrast = limbus_contrast(cx, cy, fr, false);
    const float searched_contrast =
        limbus_contrast(static_cast<float>(best_x), static_cast<float>(best_y), best_r, false);
    out.contrast = std::max({0.0f, fitted_contrast, searched_contrast}) / range;
    out.centre_px = f.to_image(cx, cy);
    out.open = out.openness >= options_.min_openness && out.contrast >= options_.min_contrast;
    return out;
}

} // namespace facedrive::track
