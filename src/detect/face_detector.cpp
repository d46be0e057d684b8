#include "detect/face_detector.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <opencv2/objdetect.hpp>

namespace facedrive::detect
{

struct FaceDetector::Impl
{
    mutable cv::CascadeClassifier cascade;
};

std::filesystem::path default_cascade_path()
{
    const std::filesystem::path dir = "/usr/share/opencv4/haarcascades";
    const auto alt2 = dir / "haarcascade_frontalface_alt2.xml";
    if (std::filesystem::exists(alt2))
    {
        return alt2;
    }
    return dir / "haarcascade_frontalface_default.xml";
}

FaceDetector::FaceDetector(const std::filesystem::path& cascade)
    : impl_(std::make_unique<Impl>()), path_(cascade)
{
    if (!std::filesystem::exists(cascade))
    {
        throw Error("face detector cascade " + cascade.string() +
                    " not found (install the Debian package opencv-data)");
    }
    bool loaded = false;
    try
    {
        loaded = impl_->cascade.load(cascade.string()) && !impl_->cascade.empty();
    }
    catch (const cv::Exception&)
    {
        loaded = false;
    }
    if (!loaded)
    {
        throw Error("face detector cascade " + cascade.string() + " is not a valid OpenCV cascade XML file");
    }
}

FaceDetector::~FaceDetector() = default;
FaceDetector::FaceDetector(FaceDetector&&) noexcept = default;
FaceDetector& FaceDetector::operator=(FaceDetector&&) noexcept = default;

std::vector<cv::Rect> FaceDetector::detect(const cv::Mat& gray_u8) const
{
    return detect(gray_u8, FaceDetectOptions{});
}

std::vector<cv::Rect> FaceDetector::detect(const cv::Mat& gray_u8, const FaceDetectOptions& options) const
{
    if (gray_u8.type() != CV_8UC1)
    {
        throw Error("FaceDetector::detect needs an 8-bit single-channel image");
    }
    cv::Rect region(0, 0, gray_u8.cols, gray_u8.rows);
    if (options.search_region)
    {
        region &= *options.search_region;
    }
    const int min_px = std::max(options.min_face_px, 1);
    if (region.width < min_px || region.height < min_px)
    {
        return {};
    }
    std::vector<cv::Rect> faces;
    const cv::Size max_size =
        options.max_face_px > 0 ? cv::Size(options.max_face_px, options.max_face_px) : cv::Size();
    impl_->cascade.detectMultiScale(gray_u8(region), faces, options.scale_step, options.min_neighbors, 0,
                                    cv::Size(min_px, min_px), max_size);
    for (auto& face : faces)
    {
        face.x += region.x;
        face.y += region.y;
    }
    std::stable_sort(faces.begin(), faces.end(),
                     [](const cv::Rect& a, const cv::Rect& b) { return a.area() > b.area(); });
    return faces;
}

std::vector<cv::Rect> FaceDetector::detect_near(const cv::Mat& gray_u8, const cv::Rect& last_box,
                                                double margin) const
{
    const int grow_x = static_cast<int>(last_box.width * margin);
    const int grow_y = static_cast<int>(last_box.height * margin);
    FaceDetectOptions options;
    options.search_region = cv::Rect(last_box.x - grow_x, last_box.y - grow_y, last_box.width + 2 * grow_x,
                                     last_box.height + 2 * grow_y);
    const int side = std::min(last_box.width, last_box.height);
    options.min_face_px = std::max(20, side / 2);
    options.max_face_px = side * 2;
    return detect(gray_u8, options);
}

} // namespace facedrive::detect
