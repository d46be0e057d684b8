// How well one FAP stream follows another, FAP by FAP (the closed loop's measure, `facedrive roundtrip`):
// Pearson correlation over the frames at the lag that maximises its magnitude (an inverted stream keeps
// its negative r), the lag in frames, and the gain (the
// least-squares slope of the measured values on the reference values at that lag). Frames are paired by
// their position in the sequences (the streams of a round trip have one frame per video frame).
#pragma once

#include "mpeg4/fap_frame.hpp"

#include <vector>

namespace facedrive::mpeg4
{

struct FapComparisonOptions
{
    int max_lag = 5; // lags -max_lag..max_lag frames are tried (positive: the measured stream is late)
};

struct FapAgreement
{
    int fap = 0;
    int frames = 0;           // frame pairs at the chosen lag
    double reference_std = 0; // standard deviation of the reference values (FAP units)
    double measured_std = 0;  // of the measured values at the chosen lag
    double r_at_zero_lag = 0; // Pearson r without a lag (NaN when either side is constant)
    double r = 0;             // Pearson r at `lag` (NaN when either side is constant)
    int lag = 0;              // frames; measured frame i + lag pairs with reference frame i
    double gain = 0;          // slope of measured on reference at `lag` (NaN when the reference is constant)
};

// One entry per FAP 3..68 whose reference values are not all equal, in FAP order. A FAP the measured stream
// never sends reads as 0 in every frame (r NaN, gain 0). Throws Error when max_lag is negative.
[[nodiscard]] std::vector<FapAgreement> compare_fap_sequences(const FapSequence& reference,
                                                              const FapSequence& measured,
                                                              const FapComparisonOptions& options = {});

} // namespace facedrive::mpeg4
