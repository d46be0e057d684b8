// Per-FAP agreement of two FAP streams (fap_comparison.hpp).
#include "mpeg4/fap_comparison.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace facedrive::mpeg4
{
namespace
{

struct PairStats
{
    int n = 0;
    double reference_std = 0, measured_std = 0, r = std::numeric_limits<double>::quiet_NaN(), gain = 0;
};

// Statistics of reference[i] against measured[i + lag] over the frames where both exist.
PairStats pair_stats(const std::vector<double>& reference, const std::vector<double>& measured, int lag)
{
    PairStats s;
    double sum_a = 0, sum_b = 0;
    for (int i = 0; i < static_cast<int>(reference.size()); ++i)
    {
        const int j = i + lag;
        if (j < 0 || j >= static_cast<int>(measured.size()))
        {
            continue;
        }
        sum_a += reference[static_cast<std::size_t>(i)];
        sum_b += measured[static_cast<std::size_t>(j)];
        ++s.n;
    }
    if (s.n < 2)
    {
        return s;
    }
    const double mean_a = sum_a / s.n, mean_b = sum_b / s.n;
    double saa = 0, sbb = 0, sab = 0;
    for (int i = 0; i < static_cast<int>(reference.size()); ++i)
    {
        const int j = i + lag;
        if (j < 0 || j >= static_cast<int>(measured.size()))
        {
            continue;
        }
        const double a = reference[static_cast<std::size_t>(i)] - mean_a;
        const double b = measured[static_cast<std::size_t>(j)] - mean_b;
        saa += a * a;
        sbb += b * b;
        sab += a * b;
    }
    s.reference_std = std::sqrt(saa / s.n);
    s.measured_std = std::sqrt(sbb / s.n);
    s.gain = saa > 0 ? sab / saa : std::numeric_limits<double>::quiet_NaN();
    if (saa > 0 && sbb > 0)
    {
        s.r = sab / std::sqrt(saa * sbb);
    }
    return s;
}

std::vector<double> values_of(const FapSequence& sequence, int fap)
{
    std::vector<double> v;
    v.reserve(sequence.frames.size());
    for (const auto& frame : sequence.frames)
    {
        v.push_back(frame.has(FapId{fap}) ? frame.value(FapId{fap}) : 0.0);
    }
    return v;
}

} // namespace

std::vector<FapAgreement> compare_fap_sequences(const FapSequence& reference, const FapSequence& measured,
                                                const FapComparisonOptions& options)
{
    if (options.max_lag < 0)
    {
        throw Error("compare_fap_sequences: max_lag must not be negative");
    }
    std::vector<FapAgreement> out;
    for (int fap = 3; fap <= fap_count; ++fap)
    {
        const auto a = values_of(reference, fap);
        if (a.empty() || std::all_of(a.begin(), a.end(), [&](double x) { return x == a.front(); }))
        {
            continue;
        }
        const auto b = values_of(measured, fap);
        FapAgreement agreement;
        agreement.fap = fap;
        const auto at_zero = pair_stats(a, b, 0);
        agreement.r_at_zero_lag = at_zero.r;
        PairStats best = at_zero;
        for (int lag = -options.max_lag; lag <= options.max_lag; ++lag)
        {
            const auto s = pair_stats(a, b, lag);
            // The lag of the strongest correlation, either sign (a stream that comes back inverted keeps its
            // negative r); ties keep the smallest |lag|.
            if (!std::isnan(s.r) && (std::isnan(best.r) || std::abs(s.r) > std::abs(best.r) + 1e-12 ||
                                     (std::abs(std::abs(s.r) - std::abs(best.r)) <= 1e-12 &&
                                      std::abs(lag) < std::abs(agreement.lag))))
            {
                best = s;
                agreement.lag = lag;
            }
        }
        agreement.frames = best.n;
        agreement.reference_std = best.reference_std;
        agreement.measured_std = best.measured_std;
        agreement.r = best.r;
        agreement.gain = best.gain;
        out.push_back(agreement);
    }
    return out;
}

} // namespace facedrive::mpeg4
