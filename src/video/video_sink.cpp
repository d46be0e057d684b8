#include "video/video_sink.hpp"

#include "core/atomic_output.hpp"
#include "core/error.hpp"

#include <cmath>
#include <cstdio>

extern "C"
{
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

namespace facedrive::video
{
namespace
{

std::string av_message(int code)
{
    char text[AV_ERROR_MAX_STRING_SIZE] = {};
    av_strerror(code, text, sizeof text);
    return text;
}

// An input file opened by libavformat, closed on scope exit.
struct InputFile
{
    AVFormatContext* format = nullptr;
    ~InputFile() { avformat_close_input(&format); }
};

// FFmpeg's own log lines say again what the Error says: only fatal ones are printed. Set on every use, as
// OpenCV's FFmpeg back end sets its own level when it first opens a file.
void quiet_ffmpeg_log()
{
    av_log_set_level(AV_LOG_FATAL);
}

} // namespace

std::size_t count_video_frames(const std::filesystem::path& path)
{
    quiet_ffmpeg_log();
    InputFile input;
    int result = avformat_open_input(&input.format, path.c_str(), nullptr, nullptr);
    if (result < 0)
    {
        throw Error("cannot read video " + path.string() + ": " + av_message(result));
    }
    result = avformat_find_stream_info(input.format, nullptr);
    if (result < 0)
    {
        throw Error("cannot read video " + path.string() + ": " + av_message(result));
    }
    const int stream = av_find_best_stream(input.format, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
    if (stream < 0)
    {
        throw Error("video " + path.string() + " has no video stream");
    }
    AVPacket* packet = av_packet_alloc();
    std::size_t frames = 0;
    while ((result = av_read_frame(input.format, packet)) >= 0)
    {
        frames += packet->stream_index == stream ? 1 : 0;
        av_packet_unref(packet);
    }
    av_packet_free(&packet);
    if (result != AVERROR_EOF)
    {
        throw Error("cannot read video " + path.string() + " to its end: " + av_message(result));
    }
    return frames;
}

struct VideoSink::Impl
{
    AtomicOutput output;
    cv::Size size;
    AVFormatContext* format = nullptr;
    AVCodecContext* encoder = nullptr;
    AVStream* stream = nullptr;
    AVFrame* picture = nullptr;
    AVPacket* packet = nullptr;
    SwsContext* to_yuv = nullptr;
    bool file_open = false;

    explicit Impl(const std::filesystem::path& path) : output(path) {}
    Impl(const Impl&) = delete;
    Impl& operator=(const Impl&) = delete;
    ~Impl()
    {
        sws_freeContext(to_yuv);
        av_packet_free(&packet);
        av_frame_free(&picture);
        avcodec_free_context(&encoder);
        if (file_open)
        {
            avio_closep(&format->pb);
        }
        avformat_free_context(format);
    }

    [[noreturn]] void fail(const std::string& what, int code) const
    {
        throw Error("video " + output.target_path().string() + ": " + what + ": " + av_message(code));
    }

    // Opens encoder `name` for this size and rate; false when FFmpeg has no such encoder or it refuses.
    bool open_encoder(const std::string& name, const VideoSinkOptions& options)
    {
        const AVCodec* codec = avcodec_find_encoder_by_name(name.c_str());
        if (codec == nullptr)
        {
            return false;
        }
        avcodec_free_context(&encoder);
        encoder = avcodec_alloc_context3(codec);
        encoder->width = size.width;
        encoder->height = size.height;
        encoder->pix_fmt = AV_PIX_FMT_YUV420P;
        encoder->framerate = av_d2q(options.frames_per_second, 100000);
        encoder->time_base = av_inv_q(encoder->framerate);
        encoder->gop_size =
            std::max(1, static_cast<int>(options.keyframe_seconds * options.frames_per_second));
        encoder->thread_count = options.threads;
        // libswscale's default matrix for RGB to YUV is BT.601 in the limited range: say so in the stream.
        encoder->colorspace = AVCOL_SPC_SMPTE170M;
        encoder->color_range = AVCOL_RANGE_MPEG;
        if ((format->oformat->flags & AVFMT_GLOBALHEADER) != 0)
        {
            encoder->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
        }
        if (name == "libx264")
        {
            av_opt_set(encoder->priv_data, "preset", options.preset.c_str(), 0);
            av_opt_set_double(encoder->priv_data, "crf", options.crf, 0);
        }
        else
        {
            // Constant quantiser 3 of 31: no visible loss, as x264 at crf 18.
            encoder->flags |= AV_CODEC_FLAG_QSCALE;
            encoder->global_quality = FF_QP2LAMBDA * 3;
        }
        if (avcodec_open2(encoder, codec, nullptr) < 0)
        {
            avcodec_free_context(&encoder);
            return false;
        }
        return true;
    }

    // Hands every packet the encoder has ready to the muxer.
    void drain()
    {
        int result = 0;
        while ((result = avcodec_receive_packet(encoder, packet)) == 0)
        {
            av_packet_rescale_ts(packet, encoder->time_base, stream->time_base);
            packet->stream_index = stream->index;
            result = av_interleaved_write_frame(format, packet); // takes the packet's data
            if (result < 0)
            {
                fail("cannot write (disk full?)", result);
            }
        }
        if (result != AVERROR(EAGAIN) && result != AVERROR_EOF)
        {
            fail("the encoder failed", result);
        }
    }
};

VideoSink::VideoSink(const std::filesystem::path& path, cv::Size frame_size, const VideoSinkOptions& options)
    : impl_(std::make_unique<Impl>(path))
{
    quiet_ffmpeg_log();
    auto& s = *impl_;
    s.size = frame_size;
    if (frame_size.width <= 0 || frame_size.height <= 0 || frame_size.width % 2 != 0 ||
        frame_size.height % 2 != 0)
    {
        throw Error("video " + path.string() + ": frame size " + std::to_string(frame_size.width) + "x" +
                    std::to_string(frame_size.height) + " is not a positive even size (YUV 4:2:0 needs one)");
    }
    if (!(options.frames_per_second > 0.0) || !std::isfinite(options.frames_per_second))
    {
        throw Error("video " + path.string() + ": the frame rate must be positive");
    }
    // The temporary name keeps the target's extension, from which FFmpeg picks the container.
    const std::string temp = s.output.temp_path().string();
    int result = avformat_alloc_output_context2(&s.format, nullptr, nullptr, temp.c_str());
    if (result < 0 || s.format == nullptr)
    {
        throw Error("cannot write video " + path.string() +
                    ": FFmpeg knows no container for the extension '" + path.extension().string() +
                    "' (use .mp4, .mkv, .mov or .avi)");
    }
    for (const auto& name : options.codecs)
    {
        if (s.open_encoder(name, options))
        {
            codec_ = name == "libx264" ? name + " " + options.preset + " crf " +
                                             std::to_string(static_cast<int>(std::lround(options.crf)))
                                       : name;
            break;
        }
    }
    if (codec_.empty())
    {
        std::string names;
        for (const auto& name : options.codecs)
        {
            names += (names.empty() ? "" : ", ") + name;
        }
        throw Error("cannot write video " + path.string() + ": none of the encoders " + names +
                    " opened in this FFmpeg");
    }
    s.stream = avformat_new_stream(s.format, nullptr);
    if (s.stream == nullptr)
    {
        throw Error("cannot write video " + path.string() + ": out of memory");
    }
    s.stream->time_base = s.encoder->time_base;
    s.stream->avg_frame_rate = s.encoder->framerate;
    result = avcodec_parameters_from_context(s.stream->codecpar, s.encoder);
    if (result < 0)
    {
        s.fail("cannot set up the stream", result);
    }
    result = avio_open(&s.format->pb, temp.c_str(), AVIO_FLAG_WRITE);
    if (result < 0)
    {
        throw Error("cannot write video " + path.string() + ": " + av_message(result));
    }
    s.file_open = true;
    AVDictionary* muxer_options = nullptr;
    // MP4/MOV: the index goes to the front on finish, so a browser starts playing before the whole file.
    av_dict_set(&muxer_options, "movflags", "+faststart", 0);
    result = avformat_write_header(s.format, &muxer_options);
    av_dict_free(&muxer_options);
    if (result < 0)
    {
        s.fail("cannot write the header", result);
    }
    s.picture = av_frame_alloc();
    s.packet = av_packet_alloc();
    s.picture->format = s.encoder->pix_fmt;
    s.picture->width = frame_size.width;
    s.picture->height = frame_size.height;
    result = av_frame_get_buffer(s.picture, 0);
    if (result < 0)
    {
        s.fail("cannot allocate a frame", result);
    }
    s.to_yuv = sws_getContext(frame_size.width, frame_size.height, AV_PIX_FMT_BGR24, frame_size.width,
                              frame_size.height, s.encoder->pix_fmt, SWS_BILINEAR, nullptr, nullptr, nullptr);
    if (s.to_yuv == nullptr)
    {
        throw Error("cannot write video " + path.string() + ": no BGR to YUV conversion in libswscale");
    }
}

VideoSink::~VideoSink() = default; // AtomicOutput removes the temporary file unless committed

void VideoSink::write(const cv::Mat& frame_bgr)
{
    auto& s = *impl_;
    if (frame_bgr.type() != CV_8UC3 || frame_bgr.size() != s.size)
    {
        throw Error("video " + s.output.target_path().string() + ": frame " + std::to_string(frames_) +
                    " is " + std::to_string(frame_bgr.cols) + "x" + std::to_string(frame_bgr.rows) +
                    " (type " + std::to_string(frame_bgr.type()) + "), expected " +
                    std::to_string(s.size.width) + "x" + std::to_string(s.size.height) + " BGR 8-bit");
    }
    // The encoder may still hold the last picture (frame threads): then it gets a fresh buffer.
    int result = av_frame_make_writable(s.picture);
    if (result < 0)
    {
        s.fail("cannot allocate a frame", result);
    }
    const std::uint8_t* source[1] = {frame_bgr.data};
    const int source_stride[1] = {static_cast<int>(frame_bgr.step[0])};
    sws_scale(s.to_yuv, source, source_stride, 0, s.size.height, s.picture->data, s.picture->linesize);
    s.picture->pts = static_cast<std::int64_t>(frames_);
    result = avcodec_send_frame(s.encoder, s.picture);
    if (result < 0)
    {
        s.fail("the encoder refused frame " + std::to_string(frames_), result);
    }
    s.drain();
    ++frames_;
}

void VideoSink::finish()
{
    auto& s = *impl_;
    const std::string target = s.output.target_path().string();
    if (frames_ == 0)
    {
        throw Error("video " + target + ": no frames were written");
    }
    int result = avcodec_send_frame(s.encoder, nullptr); // flush
    if (result < 0)
    {
        s.fail("cannot flush the encoder", result);
    }
    s.drain();
    result = av_write_trailer(s.format);
    if (result < 0)
    {
        s.fail("cannot finish the file (disk full?)", result);
    }
    s.file_open = false;
    result = avio_closep(&s.format->pb);
    if (result < 0)
    {
        s.fail("cannot close the file (disk full?)", result);
    }
    // A write the muxer did not see fail (a full disk, a file-size limit) leaves a file that does not read
    // back whole: refused rather than renamed into place.
    std::size_t frames_read = 0;
    try
    {
        frames_read = count_video_frames(s.output.temp_path());
    }
    catch (const Error& e)
    {
        throw Error("could not finish writing video " + target + " (it does not read back: " + e.what() +
                    ")");
    }
    if (frames_read != frames_)
    {
        throw Error("could not finish writing video " + target + ": it reads back with " +
                    std::to_string(frames_read) + " of the " + std::to_string(frames_) +
                    " frames written (disk full?)");
    }
    s.output.commit();
}

} // namespace facedrive::video
