#include "aam/train.hpp"

#include "aam/level_sampling.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <cmath>

namespace facedrive::aam
{

Similarity BoxToShape::pose_for_box(const cv::Rect& box) const
{
    const float w = static_cast<float>(box.width);
    const float cx = static_cast<float>(box.x) + 0.5f * w - 0.5f;
    const float cy = static_cast<float>(box.y) + 0.5f * static_cast<float>(box.height) - 0.5f;
    return Similarity::from_scale_angle(scale_per_box_px * w, angle_rad, cx + offset_x * w,
                                        cy + offset_y * w);
}

BoxToShape learn_box_to_shape(const Eigen::Matrix2Xf& mean, const std::vector<TrainingSample>& samples)
{
    BoxToShape out;
    double scale = 0;
    double angle = 0;
    double ox = 0;
    double oy = 0;
    int used = 0;
    const bool any_box =
        std::any_of(samples.begin(), samples.end(), [](const auto& s) { return s.face_box.has_value(); });
    for (const TrainingSample& sample : samples)
    {
        cv::Rect box;
        if (sample.face_box)
        {
            box = *sample.face_box;
        }
        else if (!any_box)
        {
            // No detections at all: use the shape's bounding square as the "box".
            const Eigen::Vector2f lo = sample.shape.rowwise().minCoeff();
            const Eigen::Vector2f hi = sample.shape.rowwise().maxCoeff();
            const float side = (hi - lo).maxCoeff();
            const Eigen::Vector2f c = 0.5f * (lo + hi);
            box = cv::Rect(static_cast<int>(c.x() - side / 2), static_cast<int>(c.y() - side / 2),
                           static_cast<int>(side), static_cast<int>(side));
        }
        else
        {
            continue;
        }
        const Similarity t = align_similarity(mean, sample.shape);
        const double w = box.width;
        const double cx = box.x + 0.5 * w - 0.5;
        const double cy = box.y + 0.5 * box.height - 0.5;
        scale += t.scale() / w;
        angle += t.angle_rad();
        ox += (t.tx - cx) / w;
        oy += (t.ty - cy) / w;
        ++used;
    }
    if (used > 0)
    {
        out.scale_per_box_px = static_cast<float>(scale / used);
        out.angle_rad = static_cast<float>(angle / used);
        out.offset_x = static_cast<float>(ox / used);
        out.offset_y = static_cast<float>(oy / used);
    }
    out.samples = any_box ? used : 0;
    return out;
}

Eigen::VectorXf level_texture(const AamLevel& level, const ImagePyramid& pyramid,
                              const Eigen::Matrix2Xf& shape)
{
    Eigen::VectorXf texture(level.warp.pixel_count());
    Eigen::Matrix2Xf scratch;
    const int octave = octave_for_shape(level.shape.mean, shape, pyramid.octave_count());
    sample_level(pyramid, octave, shape, level.warp, scratch, texture.data());
    normalise_texture(texture);
    return texture;
}

AamModel train_model(const std::vector<TrainingSample>& samples, const std::vector<Triangle>& triangles,
                     const TrainingOptions& options)
{
    if (samples.size() < 2)
    {
        throw Error("AAM training needs at least 2 training images, got " + std::to_string(samples.size()));
    }
    if (options.levels < 1 || options.levels > 8)
    {
        throw Error("AAM training: pyramid levels must be 1..8, got " + std::to_string(options.levels));
    }
    std::vector<Eigen::Matrix2Xf> shapes;
    shapes.reserve(samples.size());
    for (const auto& s : samples)
    {
        if (s.image.empty())
        {
            throw Error("AAM training: a training sample has no image");
        }
        shapes.push_back(s.shape);
    }
    shapes.insert(shapes.end(), options.shape_only_samples.begin(), options.shape_only_samples.end());
    report_progress(options.progress, "shape model", 0, 1);
    const ShapeModel base = build_shape_model(shapes, triangles, options.shape);
    report_progress(options.progress, "shape model", 1, 1);

    AamModel model;
    model.levels.resize(static_cast<std::size_t>(options.levels));
    for (int l = 0; l < options.levels; ++l)
    {
        AamLevel& level = model.levels[static_cast<std::size_t>(l)];
        level.frame_scale = std::ldexp(1.0f, -l);
        level.shape = base.scaled(level.frame_scale);
        level.warp = build_warp_table(level.shape.mean, triangles, options.frame_margin_px);
    }

    // Textures of every sample at every level (one pyramid per image at a time).
    std::vector<Eigen::MatrixXf> textures(model.levels.size());
    for (std::size_t l = 0; l < model.levels.size(); ++l)
    {
        textures[l].resize(model.levels[l].warp.pixel_count(), static_cast<Eigen::Index>(samples.size()));
    }
    ImagePyramid pyramid;
    for (std::size_t i = 0; i < samples.size(); ++i)
    {
        report_progress(options.progress, "textures", i, samples.size());
        pyramid.build(samples[i].image, octaves_for_size(samples[i].image.size()));
        for (std::size_t l = 0; l < model.levels.size(); ++l)
        {
            textures[l].col(static_cast<Eigen::Index>(i)) =
                level_texture(model.levels[l], pyramid, samples[i].shape);
        }
    }
    report_progress(options.progress, "textures", samples.size(), samples.size());

    for (std::size_t l = 0; l < model.levels.size(); ++l)
    {
        report_progress(options.progress, "appearance + POIC", l, model.levels.size());
        AamLevel& level = model.levels[l];
        level.appearance = build_appearance_model(textures[l], options.appearance);
        level.update = poic_update_matrix(level.shape, level.warp, level.appearance);
    }
    report_progress(options.progress, "appearance + POIC", model.levels.size(), model.levels.size());

    model.box_to_shape = learn_box_to_shape(base.mean, samples);
    model.source_vertex_count = static_cast<int>(base.mean.cols());
    TrainingSettings& s = model.settings;
    s.sample_count = static_cast<int>(samples.size());
    s.shape_variance = static_cast<float>(options.shape.retained_variance);
    s.appearance_variance = static_cast<float>(options.appearance.retained_variance);
    s.max_shape_modes = options.shape.max_modes;
    s.max_appearance_modes = options.appearance.max_modes;
    s.model_width_px = options.shape.mean_width_px;
    s.level_count = options.levels;
    return model;
}

} // namespace facedrive::aam
