#include "render/video_sink.hpp"

#include "core/atomic_output.hpp"
#include "core/error.hpp"

#include <opencv2/videoio.hpp>

namespace facedrive::render
{

struct VideoSink::Impl
{
    AtomicOutput output;
    cv::VideoWriter writer;
    cv::Size size;
    explicit Impl(const std::filesystem::path& path) : output(path) {}
};

VideoSink::VideoSink(const std::filesystem::path& path, cv::Size frame_size, const VideoSinkOptions& options)
    : impl_(std::make_unique<Impl>(path))
{
    impl_->size = frame_size;
    for (const auto& codec : options.codecs)
    {
        if (codec.size() != 4)
        {
            continue;
        }
        const int fourcc = cv::VideoWriter::fourcc(codec[0], codec[1], codec[2], codec[3]);
        try
        {
            if (impl_->writer.open(impl_->output.temp_path().string(), cv::CAP_FFMPEG, fourcc,
                                   options.frames_per_second, frame_size, true))
            {
                codec_ = codec;
                break;
            }
        }
        catch (const cv::Exception&)
        {
            // try the next codec
        }
    }
    if (codec_.empty())
    {
        throw Error("cannot open video " + path.string() +
                    " for writing (no FourCC of the list opened with "
                    "OpenCV's FFmpeg backend)");
    }
}

VideoSink::~VideoSink() = default; // AtomicOutput removes the temporary file unless committed

void VideoSink::write(const cv::Mat& frame_bgr)
{
    if (frame_bgr.type() != CV_8UC3 || frame_bgr.size() != impl_->size)
    {
        throw Error("video " + impl_->output.target_path().string() + ": frame " + std::to_string(frames_) +
                    " is " + std::to_string(frame_bgr.cols) + "x" + std::to_string(frame_bgr.rows) +
                    " (type " + std::to_string(frame_bgr.type()) + "), expected " +
                    std::to_string(impl_->size.width) + "x" + std::to_string(impl_->size.height) +
                    " BGR 8-bit");
    }
    impl_->writer.write(frame_bgr);
    ++frames_;
}

void VideoSink::finish()
{
    if (frames_ == 0)
    {
        throw Error("video " + impl_->output.target_path().string() + ": no frames were written");
    }
    impl_->writer.release();
    // OpenCV's writer does not report failed writes (a full disk, a file-size limit): a video whose
    // container cannot be read back is refused rather than renamed into place.
    cv::VideoCapture check(impl_->output.temp_path().string(), cv::CAP_FFMPEG);
    if (!check.isOpened() || check.get(cv::CAP_PROP_FRAME_COUNT) < 1)
    {
        throw Error("could not finish writing video " + impl_->output.target_path().string() +
                    " (it does not read back; disk full?)");
    }
    check.release();
    impl_->output.commit();
}

} // namespace facedrive::render
