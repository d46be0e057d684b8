#include "afm/blend.hpp"

#include "afm/playback_rules.hpp"
#include "mpeg4/fap_table.hpp"
#include "mpeg4/fapu.hpp"
#include "mpeg4/rotation_faps.hpp"

#include <algorithm>
#include <cstring>

namespace facedrive::afm
{

namespace
{

constexpr int viseme_fap = 1;
constexpr int expression_fap = 2;
constexpr int head_pitch = 48, head_yaw = 49, head_roll = 50;
constexpr int yaw_l_eyeball = 23, yaw_r_eyeball = 24, pitch_l_eyeball = 25, pitch_r_eyeball = 26;

// Vertices closer than this (in vertices) merge into one run: a few zeros cost less than a new run.
constexpr std::size_t run_merge_gap = 4;

const FapCombination* find_combination(const std::vector<FapCombination>& list, int index)
{
    for (const auto& c : list)
    {
        if (c.index == index)
        {
            return &c;
        }
    }
    return nullptr;
}

void add_combination(const std::vector<FapCombination>& list, int index, double scale,
                     std::vector<double>& values)
{
    if (index == 0 || scale == 0.0)
    {
        return; // 0 is neutral
    }
    if (const auto* c = find_combination(list, index))
    {
        for (const auto& [fap, value] : c->fap_values)
        {
            if (fap >= 3 && fap <= mpeg4::fap_count)
            {
                values[static_cast<std::size_t>(fap)] += scale * value;
            }
        }
    }
}

// The rotation of a rotation FAP's value in angle units (axis and sign from the FAP table).
Eigen::Quaternionf fap_rotation(int fap, double value_au)
{
    const double angle_rad = value_au * mpeg4::FapuSet{}.unit_size(mpeg4::FapuKind::AU);
    return Eigen::Quaternionf(mpeg4::fap_rotation(mpeg4::FapId{fap}, angle_rad).cast<float>());
}

void axpy(float* __restrict dst, const float* __restrict src, float w, std::uint32_t n)
{
    for (std::uint32_t i = 0; i < n; ++i)
    {
        dst[i] += w * src[i];
    }
}

// Columns [first, first + count) to unit length, in place (Eigen's colwise().normalize() would allocate
// the column norms).
void normalize_columns(Eigen::Matrix3Xf& m, Eigen::Index first, Eigen::Index count)
{
    for (Eigen::Index i = first; i < first + count; ++i)
    {
        m.col(i).normalize();
    }
}

} // namespace

Eigen::Quaternionf head_rotation(double pitch_au, double yaw_au, double roll_au)
{
    const double au_rad = mpeg4::FapuSet{}.unit_size(mpeg4::FapuKind::AU);
    return Eigen::Quaternionf(
        mpeg4::head_rotation(Eigen::Vector3d(pitch_au, yaw_au, roll_au) * au_rad).cast<float>());
}

FapBlender::FapBlender(const FaceModel& model, BlendOptions options)
    : model_(model), options_(options), target_of_fap_(mpeg4::fap_count + 1, -1),
      negative_target_of_fap_(mpeg4::fap_count + 1, -1), values_(mpeg4::fap_count + 1, 0.0)
{
    const auto v = static_cast<std::size_t>(model.neutral.positions.cols());
    const bool with_normals = model.neutral.normals.cols() != 0 &&
                              std::any_of(model.targets.begin(), model.targets.end(),
                                          [](const auto& t) { return t.normal_deltas.cols() != 0; });
    for (std::size_t t = 0; t < model.targets.size(); ++t)
    {
        const auto& target = model.targets[t];
        if (target.fap >= 1 && target.fap <= mpeg4::fap_count)
        {
            target_of_fap_[static_cast<std::size_t>(target.fap)] = model.find_target(target.fap, 1.0);
            negative_target_of_fap_[static_cast<std::size_t>(target.fap)] =
                model.find_target(target.fap, -1.0);
        }
        PackedTarget packed;
        packed.first_run = static_cast<std::uint32_t>(runs_.size());
        const bool has_normals = with_normals && target.normal_deltas.cols() != 0;
        auto moves = [&](std::size_t i)
        {
            const auto c = static_cast<Eigen::Index>(i);
            return target.position_deltas.col(c).cwiseAbs().maxCoeff() != 0.0f ||
                   (has_normals && target.normal_deltas.col(c).cwiseAbs().maxCoeff() != 0.0f);
        };
        for (std::size_t i = 0; i < v;)
        {
            if (!moves(i))
            {
                ++i;
                continue;
            }
            std::size_t end = i + 1; // one past the last moving vertex of this run
            for (std::size_t j = end; j < v && j < end + run_merge_gap; ++j)
            {
                if (moves(j))
                {
                    end = j + 1;
                }
            }
            Run run;
            run.first = static_cast<std::uint32_t>(3 * i);
            run.count = static_cast<std::uint32_t>(3 * (end - i));
            run.offset = static_cast<std::uint32_t>(position_pool_.size());
            const float* p = target.position_deltas.data() + 3 * i;
            position_pool_.insert(position_pool_.end(), p, p + run.count);
            if (with_normals)
            {
                if (has_normals)
                {
                    const float* n = target.normal_deltas.data() + 3 * i;
                    normal_pool_.insert(normal_pool_.end(), n, n + run.count);
                }
                else
                {
                    normal_pool_.insert(normal_pool_.end(), run.count, 0.0f);
                }
            }
            runs_.push_back(run);
            i = end;
        }
        packed.run_count = static_cast<std::uint32_t>(runs_.size()) - packed.first_run;
        packed_.push_back(packed);
    }
    moved_ranges_ = runs_;
    std::sort(moved_ranges_.begin(), moved_ranges_.end(),
              [](const Run& a, const Run& b) { return a.first < b.first; });
    std::size_t merged = 0;
    for (const Run& run : moved_ranges_)
    {
        Run& last = moved_ranges_[merged == 0 ? 0 : merged - 1];
        if (merged > 0 && run.first <= last.first + last.count)
        {
            last.count = std::max(last.count, run.first + run.count - last.first);
        }
        else
        {
            moved_ranges_[merged++] = run;
        }
    }
    moved_ranges_.resize(merged);
    constexpr float unit_tolerance = 1e-5f;
    neutral_normals_unit_ =
        model.neutral.normals.cols() == 0 ||
        ((model.neutral.normals.colwise().norm().array() - 1.0f).abs() <= unit_tolerance).all();
}

void FapBlender::pose(const mpeg4::FapFrame& frame, FramePose& pose)
{
    std::fill(values_.begin(), values_.end(), 0.0);
    for (int f = 3; f <= mpeg4::fap_count; ++f)
    {
        values_[static_cast<std::size_t>(f)] = frame.value(mpeg4::FapId{f});
    }
    if (options_.fill_lip_pairs)
    {
        for (const auto& [from, to] : lip_pair_fills())
        {
            if (frame.has(mpeg4::FapId{from}) && !frame.has(mpeg4::FapId{to}))
            {
                values_[static_cast<std::size_t>(to)] = values_[static_cast<std::size_t>(from)];
            }
        }
    }
    // FAP 1: viseme1 * (blend/63) + viseme2 * (1 - blend/63); FAP 2: e1 * i1/63 + e2 * i2/63 (additive).
    if (frame.has(mpeg4::FapId{viseme_fap}))
    {
        const double b = std::clamp(frame.viseme.blend, 0, 63) / 63.0;
        const int selects[] = {frame.viseme.select1, frame.viseme.select2};
        add_combination(model_.visemes, selects[0], b, values_);
        add_combination(model_.visemes, selects[1], 1.0 - b, values_);
        for (const int s : selects)
        {
            if (s != 0 && find_combination(model_.visemes, s) == nullptr)
            {
                missing_.set(static_cast<std::size_t>(viseme_fap));
            }
        }
    }
    if (frame.has(mpeg4::FapId{expression_fap}))
    {
        const auto& e = frame.expression;
        add_combination(model_.expressions, e.select1, std::clamp(e.intensity1, 0, 63) / 63.0, values_);
        add_combination(model_.expressions, e.select2, std::clamp(e.intensity2, 0, 63) / 63.0, values_);
        for (const auto& [s, i] : {std::pair{e.select1, e.intensity1}, std::pair{e.select2, e.intensity2}})
        {
            if (s != 0 && i != 0 && find_combination(model_.expressions, s) == nullptr)
            {
                missing_.set(static_cast<std::size_t>(expression_fap));
            }
        }
    }

    pose.weights.assign(model_.targets.size(), 0.0f);
    auto rotation_value = [&](int fap, bool rig_exists)
    {
        const double value = values_[static_cast<std::size_t>(fap)];
        if (value != 0.0 && target_of_fap_[static_cast<std::size_t>(fap)] < 0 && !rig_exists)
        {
            missing_.set(static_cast<std::size_t>(fap));
        }
        return target_of_fap_[static_cast<std::size_t>(fap)] < 0 && rig_exists ? value : 0.0;
    };
    const bool left_rig = !model_.left_eye.vertices.empty();
    const bool right_rig = !model_.right_eye.vertices.empty();
    for (const RigidRotation& rigid : rigid_rotations())
    {
        const bool rig_exists =
            rigid.part == RigidPart::Head || (rigid.part == RigidPart::LeftEye ? left_rig : right_rig);
        Eigen::Quaternionf q = Eigen::Quaternionf::Identity();
        for (const int fap : rigid.faps)
        {
            if (fap != 0)
            {
                q = q * fap_rotation(fap, rotation_value(fap, rig_exists));
            }
        }
        (rigid.part == RigidPart::Head      ? pose.head_rotation
         : rigid.part == RigidPart::LeftEye ? pose.left_eye_rotation
                                            : pose.right_eye_rotation) = q;
    }

    for (int f = 3; f <= mpeg4::fap_count; ++f)
    {
        const double value = values_[static_cast<std::size_t>(f)];
        const int t = (value < 0 ? negative_target_of_fap_ : target_of_fap_)[static_cast<std::size_t>(f)];
        if (value == 0.0 || (t < 0 && (f == head_pitch || f == head_yaw || f == head_roll ||
                                       (f >= yaw_l_eyeball && f <= pitch_r_eyeball))))
        {
            continue; // rotations are handled (or reported) above
        }
        if (t < 0)
        {
            missing_.set(static_cast<std::size_t>(f));
            continue;
        }
        pose.weights[static_cast<std::size_t>(t)] +=
            static_cast<float>(value / model_.targets[static_cast<std::size_t>(t)].reference_value);
    }
}

FramePose FapBlender::pose(const mpeg4::FapFrame& frame)
{
    FramePose p;
    pose(frame, p);
    return p;
}

void FapBlender::rigid(const Eigen::Quaternionf& q, const Eigen::Vector3f& centre,
                       const std::vector<std::uint32_t>* only, Eigen::Matrix3Xf& positions,
                       Eigen::Matrix3Xf* normals) const
{
    if (q.coeffs() == Eigen::Quaternionf::Identity().coeffs())
    {
        return;
    }
    const Eigen::Matrix3f r = q.toRotationMatrix();
    auto turn = [&](Eigen::Index i)
    {
        positions.col(i) = r * (positions.col(i) - centre) + centre;
        if (normals != nullptr)
        {
            normals->col(i) = r * normals->col(i);
        }
    };
    if (only == nullptr)
    {
        for (Eigen::Index i = 0; i < positions.cols(); ++i)
        {
            turn(i);
        }
        return;
    }
    for (const auto i : *only)
    {
        turn(static_cast<Eigen::Index>(i));
    }
}

void FapBlender::apply_local(const FramePose& pose, Eigen::Matrix3Xf& positions,
                             Eigen::Matrix3Xf* normals) const
{
    const auto& neutral = model_.neutral;
    if (positions.cols() != neutral.positions.cols())
    {
        positions.resize(3, neutral.positions.cols());
    }
    std::memcpy(positions.data(), neutral.positions.data(),
                sizeof(float) * static_cast<std::size_t>(positions.size()));
    const bool blend_normals = normals != nullptr && neutral.normals.cols() != 0;
    if (blend_normals)
    {
        if (normals->cols() != neutral.normals.cols())
        {
            normals->resize(3, neutral.normals.cols());
        }
        std::memcpy(normals->data(), neutral.normals.data(),
                    sizeof(float) * static_cast<std::size_t>(normals->size()));
    }
    const std::size_t n = std::min(pose.weights.size(), packed_.size());
    for (std::size_t t = 0; t < n; ++t)
    {
        const float w = pose.weights[t];
        if (w == 0.0f)
        {
            continue;
        }
        const auto& packed = packed_[t];
        for (std::uint32_t r = packed.first_run; r < packed.first_run + packed.run_count; ++r)
        {
            const Run& run = runs_[r];
            axpy(positions.data() + run.first, position_pool_.data() + run.offset, w, run.count);
            if (blend_normals && !normal_pool_.empty())
            {
                axpy(normals->data() + run.first, normal_pool_.data() + run.offset, w, run.count);
            }
        }
    }
    Eigen::Matrix3Xf* rotated_normals = blend_normals ? normals : nullptr;
    if (blend_normals && !neutral_normals_unit_)
    {
        normalize_columns(*normals, 0, normals->cols());
    }
    else if (blend_normals)
    {
        for (const Run& range : moved_ranges_)
        {
            normalize_columns(*normals, range.first / 3, range.count / 3);
        }
    }
    rigid(pose.left_eye_rotation, model_.left_eye.centre, &model_.left_eye.vertices, positions,
          rotated_normals);
    rigid(pose.right_eye_rotation, model_.right_eye.centre, &model_.right_eye.vertices, positions,
          rotated_normals);
}

std::vector<int> FapBlender::missing_faps() const
{
    std::vector<int> faps;
    for (int f = 1; f <= mpeg4::fap_count; ++f)
    {
        if (missing_.test(static_cast<std::size_t>(f)))
        {
            faps.push_back(f);
        }
    }
    return faps;
}

Eigen::Affine3f FapBlender::head_transform(const FramePose& pose) const
{
    const Eigen::Vector3f& pivot = model_.head_pivot;
    return Eigen::Translation3f(pivot) * pose.head_rotation * Eigen::Translation3f(-pivot);
}

void FapBlender::apply(const FramePose& pose, Eigen::Matrix3Xf& positions, Eigen::Matrix3Xf* normals) const
{
    apply_local(pose, positions, normals);
    rigid(pose.head_rotation, model_.head_pivot, nullptr, positions,
          normals != nullptr && model_.neutral.normals.cols() != 0 ? normals : nullptr);
}

void blend_all_targets(const FaceModel& model, const FramePose& pose, Eigen::Matrix3Xf& positions)
{
    positions = model.neutral.positions;
    for (std::size_t t = 0; t < model.targets.size() && t < pose.weights.size(); ++t)
    {
        const float w = pose.weights[t];
        const float* src = model.targets[t].position_deltas.data();
        float* dst = positions.data();
        const auto count = static_cast<std::size_t>(positions.size());
        for (std::size_t i = 0; i < count; ++i)
        {
            dst[i] += w * src[i];
        }
    }
}

} // namespace facedrive::afm
