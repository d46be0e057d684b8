// facedrive fdp: automatic MPEG-4 feature points for a head mesh -> a head description JSON.
#include "annotate/auto_fdp.hpp"
#include "app/progress_line.hpp"
#include "app/subcommand.hpp"
#include "head/head_description.hpp"
#include "head/mesh_io.hpp"
#include "render/mesh_renderer.hpp"

#include <iostream>
#include <opencv2/imgproc.hpp>

namespace facedrive::app
{
namespace
{
struct FdpArgs
{
    std::string mesh, texture, out, preview;
    double metres_per_unit = 0;
};

int run_fdp(const FdpArgs& args)
{
    const head::Mesh mesh = head::load_mesh(args.mesh);
    annotate::AutoFdpOptions options;
    if (args.metres_per_unit > 0)
    {
        options.metres_per_unit = args.metres_per_unit;
    }
    options.progress = stderr_progress();
    // The texture is read now, from where the user named it; the description stores a portable path.
    if (!args.texture.empty())
    {
        options.texture = args.texture;
    }
    auto result = annotate::auto_fdp(mesh, head::portable_path(args.mesh, args.out), options);
    if (!args.texture.empty())
    {
        result.description.texture = head::portable_path(args.texture, args.out);
    }
    head::save_head_description(args.out, result.description);
    std::cerr << "\n";
    std::cout << "orientation: " << result.orientation_evidence << "\n";
    for (const auto& line : result.report)
    {
        std::cout << "  " << line << "\n";
    }
    std::cout << result.description.fdps.size() << " feature points written to " << args.out << "\n";
    if (!args.preview.empty())
    {
        cv::Mat image = result.frontal_bgr.clone();
        for (Eigen::Index i = 0; i < result.landmarks_px.cols(); ++i)
        {
            cv::circle(image, cv::Point2f(result.landmarks_px(0, i), result.landmarks_px(1, i)), 3,
                       cv::Scalar(0, 255, 0), cv::FILLED, cv::LINE_AA);
        }
        render::write_image(args.preview, image);
    }
    return 0;
}

const Registration registration{Subcommand{
    "fdp", "Place MPEG-4 feature points on a head mesh automatically (writes a head description)",
    [](CLI::App& app)
    {
        auto args = std::make_shared<FdpArgs>();
        app.add_option("--mesh", args->mesh, "head mesh (.obj, .gltf, .glb)")
            ->required()
            ->check(CLI::ExistingFile);
        app.add_option("--texture", args->texture, "diffuse texture image (else the mesh's own, if any)")
            ->check(CLI::ExistingFile);
        app.add_option("--out", args->out, "head description to write (JSON)")->required();
        app.add_option("--preview", args->preview,
                       "also write the frontal rendering with the 68 landmarks (PNG)");
        app.add_option("--metres-per-unit", args->metres_per_unit,
                       "model unit in metres (default: estimated from the eye separation)");
        return std::function<int()>([args] { return run_fdp(*args); });
    },
    310}};
} // namespace
} // namespace facedrive::app
