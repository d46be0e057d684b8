#include "track/iris_locator.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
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

float sample(const float* data, int w, int h, float x, float y)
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
    edge_x_.reserve(static_cast<std::size_t>(std::max(options.rays, 1)));
    edge_y_.reserve(static_cast<std::size_t>(std::max(options.rays, 1)));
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
    const auto in_opening = [&](float x, float y, float inset)
    {
        const int xi = static_cast<int>(std::lround(x));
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
        const float darkness = (hi - smooth_[static_cast<std::size_t>(cy * w_ + cx)]) / range;
        return darkness * acc / static_cast<float>(gradient_index_.size());
    };
    int best_x = -1, best_y = -1;
    float best = -1;
    const auto consider = [&](int x, int y)
    {
        if (x < 1 || y < 1 || x >= w_ - 1 || y >= h_ - 1 || mask_[static_cast<std::size_t>(y * w_ + x)] == 0)
        {
            return;
        }
        const float value = objective(x, y);
        if (value > best)
        {
            best = value;
            best_x = x;
            best_y = y;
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
        return out;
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
    if (best_x > 1 && best_x < w_ - 2)
    {
        cx += parabola_peak(objective(best_x - 1, best_y), best, objective(best_x + 1, best_y));
    }
    if (best_y > 1 && best_y < h_ - 2)
    {
        cy += parabola_peak(objective(best_x, best_y - 1), best, objective(best_x, best_y + 1));
    }
    out.found = true;

    // The limbus: the strongest dark-to-bright step along each ray, where the lids leave it visible.
    const float r_min = options_.min_radius * eye_width, r_max = options_.max_radius * eye_width;
    edge_x_.clear();
    edge_y_.clear();
    constexpr float step = 0.5f;
    constexpr int max_steps = 256;
    std::array<float, max_steps> profile{}; // intensity step at each radius along one ray
    int left_points = 0, right_points = 0;
    for (int k = 0; k < options_.rays; ++k)
    {
        const double angle = 2 * std::numbers::pi * k / options_.rays;
        const auto dx = static_cast<float>(std::cos(angle)), dy = static_cast<float>(std::sin(angle));
        int steps = 0;
        for (float r = r_min; r <= r_max && steps < max_steps; r += step)
        {
            const float x = cx + r * dx, y = cy + r * dy;
            if (!in_opening(x, y, 1.0f))
            {
                break; // under a lid: what follows is skin, not sclera
            }
            profile[static_cast<std::size_t>(steps++)] =
                sample(smooth_.data(), w_, h_, x + 0.5f * step * dx, y + 0.5f * step * dy) -
                sample(smooth_.data(), w_, h_, x - 0.5f * step * dx, y - 0.5f * step * dy);
        }
        int peak = -1;
        float peak_value = 0.1f * range;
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
        float r = r_min + step * static_cast<float>(peak);
        if (peak > 0 && peak + 1 < steps)
        {
            r += step * parabola_peak(profile[static_cast<std::size_t>(peak - 1)], peak_value,
                                      profile[static_cast<std::size_t>(peak + 1)]);
        }
        edge_x_.push_back(cx + r * dx);
        edge_y_.push_back(cy + r * dy);
        left_points += dx < -0.3f ? 1 : 0;
        right_points += dx > 0.3f ? 1 : 0;
    }

    // Algebraic circle fit (x^2 + y^2 + D x + E y + F = 0), once more without the outliers.
    float fx = cx, fy = cy, fr = 0;
    bool fitted = false;
    if (edge_x_.size() >= 6 && left_points >= 2 && right_points >= 2)
    {
        for (int pass = 0; pass < 2; ++pass)
        {
            Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
            Eigen::Vector3d atb = Eigen::Vector3d::Zero();
            int used = 0;
            for (std::size_t i = 0; i < edge_x_.size(); ++i)
            {
                const double x = edge_x_[i], y = edge_y_[i];
                if (pass == 1 && std::abs(std::hypot(x - fx, y - fy) - fr) > std::max(1.0f, 0.15f * fr))
                {
                    continue;
                }
                const Eigen::Vector3d row(x, y, 1.0);
                ata += row * row.transpose();
                atb -= row * (x * x + y * y);
                ++used;
            }
            if (used < 5)
            {
                fitted = false;
                break;
            }
            const Eigen::Vector3d s = ata.ldlt().solve(atb);
            const double ccx = -0.5 * s(0), ccy = -0.5 * s(1);
            const double rr = ccx * ccx + ccy * ccy - s(2);
            if (!(rr > 0) || !s.allFinite())
            {
                fitted = false;
                break;
            }
            fx = static_cast<float>(ccx);
            fy = static_cast<float>(ccy);
            fr = static_cast<float>(std::sqrt(rr));
            fitted = true;
        }
    }
    if (fitted && fr >= 0.8f * r_min && fr <= 1.1f * r_max &&
        std::hypot(fx - cx, fy - cy) <= options_.max_circle_shift * eye_width)
    {
        cx = fx;
        cy = fy;
        out.circle_fit = true;
        out.radius_px = fr / f.scale;
    }

    // How much darker the iris disc is than the rest of the opening.
    const float disc = out.circle_fit ? 0.8f * fr : 0.15f * eye_width;
    double inside = 0, outside = 0;
    int n_in = 0, n_out = 0;
    for (int y = 0; y < h_; ++y)
    {
        for (int x = 0; x < w_; ++x)
        {
            const auto i = static_cast<std::size_t>(y * w_ + x);
            if (mask_[i] == 0)
            {
                continue;
            }
            const float d = std::hypot(static_cast<float>(x) - cx, static_cast<float>(y) - cy);
            if (d <= disc)
            {
                inside += smooth_[i];
                ++n_in;
            }
            else if (d > 1.3f * disc)
            {
                outside += smooth_[i];
                ++n_out;
            }
        }
    }
    out.contrast =
        n_in > 0 && n_out > 0 ? static_cast<float>((outside / n_out - inside / n_in) / range) : 0.0f;
    out.centre_px = f.to_image(cx, cy);
    out.open = out.openness >= options_.min_openness && out.contrast >= options_.min_contrast;
    return out;
}

} // namespace facedrive::track
