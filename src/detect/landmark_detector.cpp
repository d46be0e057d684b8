// The only translation unit that includes dlib (its headers are heavy).
#include "detect/landmark_detector.hpp"

#include "core/error.hpp"

#include <dlib/image_processing/shape_predictor.h>
#include <dlib/opencv/cv_image.h>
#include <dlib/serialize.h>

namespace facedrive::detect
{

struct LandmarkDetector::Impl
{
    dlib::shape_predictor predictor;
};

std::filesystem::path default_predictor_path()
{
    return "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
}

LandmarkDetector::LandmarkDetector(const std::filesystem::path& model) : impl_(std::make_unique<Impl>())
{
    if (!std::filesystem::exists(model))
    {
        throw Error("landmark model " + model.string() +
                    " not found (install the Debian package libdlib-data)");
    }
    try
    {
        dlib::deserialize(model.string()) >> impl_->predictor;
    }
    catch (const std::exception& e)
    {
        throw Error("landmark model " + model.string() + " is not a dlib shape predictor: " + e.what());
    }
    if (impl_->predictor.num_parts() == 0)
    {
        throw Error("landmark model " + model.string() + " has no landmark points");
    }
}

LandmarkDetector::~LandmarkDetector() = default;
LandmarkDetector::LandmarkDetector(LandmarkDetector&&) noexcept = default;
LandmarkDetector& LandmarkDetector::operator=(LandmarkDetector&&) noexcept = default;

int LandmarkDetector::point_count() const
{
    return static_cast<int>(impl_->predictor.num_parts());
}

Eigen::Matrix2Xf LandmarkDetector::landmarks(const cv::Mat& gray_u8, const cv::Rect& face) const
{
    if (gray_u8.type() != CV_8UC1)
    {
        throw Error("LandmarkDetector::landmarks needs an 8-bit single-channel image");
    }
    const dlib::cv_image<unsigned char> image(gray_u8);
    const dlib::rectangle box(face.x, face.y, face.x + face.width - 1, face.y + face.height - 1);
    const dlib::full_object_detection shape = impl_->predictor(image, box);
    Eigen::Matrix2Xf points(2, static_cast<Eigen::Index>(shape.num_parts()));
    for (unsigned long i = 0; i < shape.num_parts(); ++i)
    {
        points(0, static_cast<Eigen::Index>(i)) = static_cast<float>(shape.part(i).x());
        points(1, static_cast<Eigen::Index>(i)) = static_cast<float>(shape.part(i).y());
    }
    return points;
}

} // namespace facedrive::detect
