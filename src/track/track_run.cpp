#include "track/track_run.hpp"

#include "aam/model_file.hpp"
#include "candide/fdp_map.hpp"
#include "candide/model.hpp"
#include "core/error.hpp"
#include "detect/face_detector.hpp"
#include "mpeg4/fap_file.hpp"
#include "track/aam_fitter.hpp"
#include "track/fap_stream.hpp"
#include "track/frame_source.hpp"
#include "track/landmark_refinement.hpp"
#include "track/track_outputs.hpp"

namespace facedrive::track
{

static_assert(FaceFinder<detect::FaceDetector>);

TrackingModels load_tracking_models(const std::filesystem::path& aam_model)
{
    TrackingModels models{aam::load_model(aam_model), candide::load_default_model(),
                          candide::load_default_fdp_map()};
    if (models.aam.source_vertex_count != models.candide.vertex_count())
    {
        throw Error(aam_model.string() + ": the model is on a mesh of " +
                    std::to_string(models.aam.source_vertex_count) +
                    " vertices; tracking needs a Candide-3 model (" +
                    std::to_string(models.candide.vertex_count()) + ")");
    }
    return models;
}

TrackRunSummary run_track(const TrackRunOptions& options)
{
    check_neutral_option(options.neutral);
    if (!options.points && !options.overlay && !options.fap && !options.fap_sequence_sink)
    {
        throw Error("track: nothing to write: give --points, --fap, --arkit-csv or --overlay");
    }
    FrameSource source(options.input); // first: a bad input fails before the models load
    const TrackingModels models = load_tracking_models(options.model);
    const aam::AamModel& model = models.aam;
    const candide::Model& candide_model = models.candide;
    const candide::FdpMap& fdp_map = models.fdp_map;
    const detect::FaceDetector detector;
    std::optional<LandmarkRefiner> refiner;
    if (options.refine)
    {
        refiner.emplace(model, candide_model.triangles, options.model.string());
        refiner->set_stage_count(options.refine_stages);
    }
    AamShapeFitter fitter(model, options.fitter);
    Tracker tracker(fitter, detector, options.tracker);

    TrackOutputOptions output_options;
    output_options.points = options.points;
    output_options.overlay = options.overlay;
    output_options.frame_rate = source.frame_rate() > 0 ? source.frame_rate() : 2.0;
    output_options.smooth = options.smooth;
    output_options.irises = options.irises;
    ShapeSequenceSink fap_sink;
    if (options.fap || options.fap_sequence_sink)
    {
        FapStreamOptions fap_options;
        fap_options.neutral = options.neutral;
        fap_options.name = std::filesystem::path(options.input).stem().string();
        fap_options.comments.push_back("facedrive track --input " + options.input + " --model " +
                                       options.model.string());
        fap_sink = [&, fap_options](const std::vector<RecordedFrame>& frames, double frame_rate) mutable
        {
            fap_options.frame_rate = frame_rate;
            const mpeg4::FapSequence sequence =
                encode_fap_stream(frames, candide_model, fdp_map, fap_options);
            if (options.fap_sequence_sink)
            {
                options.fap_sequence_sink(sequence);
            }
            if (options.fap)
            {
                mpeg4::write_fap_file(*options.fap, sequence);
            }
        };
    }
    TrackOutputs outputs(output_options, candide_model, &fdp_map, fap_sink);
    const bool independent = source.independent_frames();
    TrackedFrame refined; // the tracker's frame with the refined shape; the tracker keeps its own fit
    const TrackStep step = [&](const Frame& frame) -> const TrackedFrame&
    {
        const TrackedFrame& fitted = tracker.process(frame.gray_u8, frame.gray_f32, independent);
        if (!refiner || fitted.shape.size() == 0)
        {
            return fitted;
        }
        refined = fitted;
        refiner->refine(frame.gray_f32, refined.shape);
        return refined;
    };
    TrackRunSummary summary = track_frames(source, step, outputs, options.max_frames, options.progress);
    if (refiner)
    {
        summary.refined = refiner->refined_frames();
        summary.refine_partial = refiner->partial_frames();
        summary.refine_rejected = refiner->rejected_frames();
    }
    return summary;
}

} // namespace facedrive::track
