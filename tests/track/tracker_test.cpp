// The tracking state machine with a fake fitter and detector: a synthetic "face" is a bright square whose
// position the fakes read from the image, so the test controls when the face is there, where and when
// a fit from the previous shape fails.
#include "track/tracker.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <vector>

using namespace facedrive::track;

namespace
{
constexpr int face_px = 40;

// Where the bright square is (top-left), or nullopt for a blank image.
std::optional<cv::Point> find_square(const cv::Mat& gray)
{
    cv::Mat mask = gray > 128;
    const cv::Rect box = cv::boundingRect(mask);
    if (box.area() == 0)
    {
        return std::nullopt;
    }
    return box.tl();
}

// A 4-vertex "shape": the square's corners.
Eigen::Matrix2Xf square_shape(cv::Point2f tl)
{
    Eigen::Matrix2Xf s(2, 4);
    s << tl.x, tl.x + face_px, tl.x + face_px, tl.x, tl.y, tl.y, tl.y + face_px, tl.y + face_px;
    return s;
}

struct FakeFitter
{
    // A fit converges when the square is within `capture_px` of where it starts.
    float capture_px = 15;
    int calls_from_shape = 0;
    int calls_from_box = 0;

    FitOutcome fit_near(const cv::Mat& gray_f32, cv::Point2f start) const
    {
        cv::Mat u8;
        gray_f32.convertTo(u8, CV_8U);
        const auto square = find_square(u8);
        FitOutcome out;
        out.iterations = 3;
        if (!square)
        {
            // A fitter on a blank image still returns some shape; the quality must say it is bad.
            out.converged = true;
            out.quality = 0.1;
            out.shape = square_shape(start);
            return out;
        }
        const cv::Point2f found(static_cast<float>(square->x), static_cast<float>(square->y));
        const cv::Point2f d = found - start;
        const bool captured = std::hypot(d.x, d.y) <= capture_px;
        out.converged = captured;
        out.quality = captured ? 0.95 : 0.2;
        out.shape = square_shape(captured ? found : start);
        return out;
    }
    void fit_from_shape(const cv::Mat& gray_f32, const Eigen::Matrix2Xf& start, FitOutcome& out)
    {
        ++calls_from_shape;
        out = fit_near(gray_f32, {start(0, 0), start(1, 0)});
    }
    void fit_from_box(const cv::Mat& gray_f32, const cv::Rect& box, FitOutcome& out)
    {
        ++calls_from_box;
        out = fit_near(gray_f32, cv::Point2f(box.tl()));
    }
};

struct FakeDetector
{
    mutable int full_calls = 0;
    mutable int near_calls = 0;
    bool blind = false; // finds no face (a turned head for a frontal cascade)
    std::vector<cv::Rect> detect(const cv::Mat& gray) const
    {
        ++full_calls;
        if (blind)
        {
            return {};
        }
        const auto square = find_square(gray);
        return square ? std::vector<cv::Rect>{cv::Rect(*square + cv::Point(2, 1), cv::Size(face_px, face_px))}
                      : std::vector<cv::Rect>{};
    }
    std::vector<cv::Rect> detect_near(const cv::Mat& gray, const cv::Rect& last, double margin) const
    {
        ++near_calls;
        cv::Rect region(last.x - static_cast<int>(margin * last.width),
                        last.y - static_cast<int>(margin * last.height),
                        static_cast<int>((1 + 2 * margin) * last.width),
                        static_cast<int>((1 + 2 * margin) * last.height));
        auto boxes = detect(gray);
        --full_calls;
        std::erase_if(boxes, [&](const cv::Rect& b) { return !region.contains((b.tl() + b.br()) / 2); });
        return boxes;
    }
};

static_assert(ShapeFitter<FakeFitter>);
static_assert(FaceFinder<FakeDetector>);

struct Images
{
    cv::Mat u8, f32;
};

Images image_with(std::optional<cv::Point> square)
{
    Images im;
    im.u8 = cv::Mat(240, 320, CV_8UC1, cv::Scalar(30));
    if (square)
    {
        cv::rectangle(im.u8, cv::Rect(*square, cv::Size(face_px, face_px)), cv::Scalar(220), cv::FILLED);
    }
    im.u8.convertTo(im.f32, CV_32F);
    return im;
}
} // namespace

TEST(Tracker, DetectsTracksLosesOnBlankAndRecovers)
{
    FakeFitter fitter;
    FakeDetector detector;
    Tracker tracker(fitter, detector);
    EXPECT_EQ(tracker.state(), TrackState::Searching);

    const std::vector<std::optional<cv::Point>> path = {cv::Point(100, 80), cv::Point(105, 82),
                                                        std::nullopt,       std::nullopt,
                                                        cv::Point(110, 85), cv::Point(112, 86)};
    const std::vector<FrameStatus> expected = {FrameStatus::Redetected, FrameStatus::Tracked,
                                               FrameStatus::Lost,       FrameStatus::Lost,
                                               FrameStatus::Redetected, FrameStatus::Tracked};
    for (std::size_t i = 0; i < path.size(); ++i)
    {
        const Images im = image_with(path[i]);
        const TrackedFrame& r = tracker.process(im.u8, im.f32);
        EXPECT_EQ(r.status, expected[i]) << "frame " << i;
        if (r.status == FrameStatus::Lost)
        {
            EXPECT_EQ(r.shape.cols(), 0) << "a lost frame must not carry a shape";
            EXPECT_EQ(tracker.state(), TrackState::Lost);
        }
        else
        {
            ASSERT_EQ(r.shape.cols(), 4);
            EXPECT_FLOAT_EQ(r.shape(0, 0), static_cast<float>(path[i]->x)) << "frame " << i;
            EXPECT_EQ(tracker.state(), TrackState::Tracking);
        }
    }
    // Frame 4 was found by the search near the last position, without a whole-frame detection.
    EXPECT_GE(detector.near_calls, 3);
}

TEST(Tracker, FastJumpFallsBackToNearThenWholeFrame)
{
    FakeFitter fitter;
    FakeDetector detector;
    Tracker tracker(fitter, detector);
    Images a = image_with(cv::Point(20, 20));
    ASSERT_EQ(tracker.process(a.u8, a.f32).status, FrameStatus::Redetected);
    const int full_before = detector.full_calls;

    // A jump too far for the fitter but inside the near region: re-detected near, no whole-frame search.
    Images b = image_with(cv::Point(50, 40));
    EXPECT_EQ(tracker.process(b.u8, b.f32).status, FrameStatus::Redetected);
    EXPECT_EQ(detector.full_calls, full_before);

    // A jump across the image: the near search finds nothing, the whole-frame search does.
    Images c = image_with(cv::Point(260, 180));
    const TrackedFrame& r = tracker.process(c.u8, c.f32);
    EXPECT_EQ(r.status, FrameStatus::Redetected);
    EXPECT_EQ(detector.full_calls, full_before + 1);
    ASSERT_TRUE(r.detection.has_value());
    EXPECT_FLOAT_EQ(r.shape(0, 0), 260.0f);
}

TEST(Tracker, IndependentFramesAlwaysStartFromDetection)
{
    FakeFitter fitter;
    FakeDetector detector;
    Tracker tracker(fitter, detector);
    for (int i = 0; i < 3; ++i)
    {
        Images im = image_with(cv::Point(60 + i, 60));
        EXPECT_EQ(tracker.process(im.u8, im.f32, true).status, FrameStatus::Redetected);
    }
    EXPECT_EQ(fitter.calls_from_shape, 0);
    EXPECT_EQ(detector.near_calls, 0);
}

TEST(Tracker, RestartsFromDetectionEveryNFrames)
{
    FakeFitter fitter;
    FakeDetector detector;
    TrackerOptions options;
    options.redetect_every = 3;
    Tracker tracker(fitter, detector, options);
    std::vector<FrameStatus> got;
    for (int i = 0; i < 8; ++i)
    {
        Images im = image_with(cv::Point(60 + i, 60));
        got.push_back(tracker.process(im.u8, im.f32).status);
    }
    const auto R = FrameStatus::Redetected, T = FrameStatus::Tracked;
    EXPECT_EQ(got, (std::vector<FrameStatus>{R, T, T, T, R, T, T, T}));
}

TEST(Tracker, RejectsImplausibleShapes)
{
    TrackerOptions options;
    const cv::Size image(320, 240);
    EXPECT_TRUE(plausible_shape(square_shape({100, 100}), image, options));
    EXPECT_FALSE(plausible_shape(square_shape({400, 100}), image, options)) << "centre outside the image";
    Eigen::Matrix2Xf tiny = square_shape({100, 100});
    tiny.row(0) = tiny.row(0) * 0.01f;
    EXPECT_FALSE(plausible_shape(tiny, image, options)) << "collapsed";
    Eigen::Matrix2Xf nan = square_shape({100, 100});
    nan(0, 1) = std::numeric_limits<float>::quiet_NaN();
    EXPECT_FALSE(plausible_shape(nan, image, options));
    EXPECT_EQ(shape_bounds(square_shape({10.5f, 20})), cv::Rect(10, 20, 41, 40));
}

// The detector misses the face (a turned head for a frontal cascade): while lost, the fit from the last
// accepted shape finds it again where it was lost; with the option off the face stays lost.
TEST(Tracker, ResumesFromTheLastShapeWhenTheDetectorMissesTheFace)
{
    for (const bool resume : {true, false})
    {
        FakeFitter fitter;
        FakeDetector detector;
        TrackerOptions options;
        options.resume_from_last = resume;
        Tracker tracker(fitter, detector, options);
        Images a = image_with(cv::Point(100, 80));
        ASSERT_EQ(tracker.process(a.u8, a.f32).status, FrameStatus::Redetected);
        // The face is hidden for two frames, then comes back near where it was, but undetectable.
        Images blank = image_with(std::nullopt);
        EXPECT_EQ(tracker.process(blank.u8, blank.f32).status, FrameStatus::Lost);
        EXPECT_EQ(tracker.process(blank.u8, blank.f32).status, FrameStatus::Lost);
        Images back = image_with(cv::Point(108, 84));
        // The detector finds nothing: only the fit from the last shape can take the face again.
        const int from_shape = fitter.calls_from_shape;
        detector.blind = true;
        const TrackedFrame& r = tracker.process(back.u8, back.f32);
        if (resume)
        {
            EXPECT_EQ(r.status, FrameStatus::Tracked);
            ASSERT_EQ(r.shape.cols(), 4);
            EXPECT_FLOAT_EQ(r.shape(0, 0), 108.0f);
            EXPECT_EQ(fitter.calls_from_shape, from_shape + 1);
            EXPECT_EQ(tracker.state(), TrackState::Tracking);
        }
        else
        {
            EXPECT_EQ(r.status, FrameStatus::Lost);
            EXPECT_EQ(fitter.calls_from_shape, from_shape);
        }
    }
}

TEST(Tracker, StatusNames)
{
    EXPECT_EQ(to_string(FrameStatus::Tracked), "tracked");
    EXPECT_EQ(to_string(FrameStatus::Redetected), "redetected");
    EXPECT_EQ(to_string(FrameStatus::Lost), "lost");
}
