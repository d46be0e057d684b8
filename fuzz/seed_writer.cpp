// facedrive_fuzz_seeds OUT_DIR: writes small valid inputs for the fuzz targets whose seeds cannot be
// taken from the repository or the shared assets as they are (binary formats, and inputs a target frames
// in its own way), so no seed is ever stored in the repository:
//   aam/      a tiny trained AAM, as a payload for the framing the aam target applies and as a whole file,
//             and as a payload with a small landmark refinement
//   afm/      a small synthetic animatable face model (.afm.glb), also a gltf seed
//   obj/      an OBJ with a material library after its "#MTL" line
//   anatomy/  each data/anatomy/*.json behind the selector byte the anatomy target reads
//   wfm/      the Candide-3 model cut down to a few vertices
//   live_link_csv/  the shared Live Link Face take cut down to its header and a few rows
//   fap_message/    stream messages of a few frames (one with every FAP, one with a few)
#include "aam/landmark_regressor.hpp"
#include "aam/model_file.hpp"
#include "aam/synthetic_face.hpp"
#include "aam/train.hpp"
#include "afm/gltf_io.hpp"
#include "afm/synthetic.hpp"
#include "core/assets.hpp"
#include "core/error.hpp"
#include "head/mesh_io.hpp"
#include "serve/fap_message.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

using namespace facedrive;
namespace fs = std::filesystem;

namespace
{
void write(const fs::path& file, std::string_view bytes)
{
    fs::create_directories(file.parent_path());
    std::ofstream(file, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string read(const fs::path& file)
{
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

aam::AamModel with_refinement(aam::AamModel model, const std::vector<aam::TrainingSample>& samples,
                              const std::vector<std::array<int, 3>>& triangles)
{
    const int landmarks = static_cast<int>(samples.front().shape.cols());
    std::vector<cv::Mat> images;
    std::vector<Eigen::Matrix2Xf> points;
    for (const aam::TrainingSample& sample : samples)
    {
        cv::Mat gray;
        sample.image.convertTo(gray, CV_32F);
        images.push_back(gray);
        // Only annotated columns are regressed: three of them keep the stage's matrix small.
        Eigen::Matrix2Xf annotated =
            Eigen::Matrix2Xf::Constant(2, landmarks, std::numeric_limits<float>::quiet_NaN());
        for (const int column : {0, 5, 10})
            annotated.col(column) = sample.shape.col(column);
        points.push_back(annotated);
    }
    aam::LandmarkRegressorOptions options;
    options.stages = 1;
    options.starts_per_image = 4;
    aam::LandmarkRefinement refinement;
    refinement.regressor = aam::train_landmark_regressor(images, points, options);
    refinement.landmark_count = landmarks;
    for (const int column : refinement.regressor.columns()) // one mesh point per regressed landmark
        refinement.points.push_back(candide::SurfacePoint::vertex(column));
    refinement.mesh = triangles;
    model.refinement = std::move(refinement);
    return model;
}

void write_aam(const fs::path& out)
{
    const auto mesh = aam::testing::grid_mesh(4, 4, 12.0f);
    std::vector<aam::TrainingSample> samples;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    for (int i = 0; i < 6; ++i)
    {
        aam::TrainingSample sample;
        sample.shape = aam::testing::deformed(mesh, 4 * unit(rng), 3 * unit(rng));
        sample.shape.colwise() += Eigen::Vector2f(40, 40);
        sample.image = aam::testing::render(mesh.vertices, sample.shape, mesh.triangles, cv::Size(80, 80),
                                            18.0f, 0.3f * unit(rng));
        samples.push_back(sample);
    }
    aam::TrainingOptions options;
    options.shape.mean_width_px = 16;
    options.levels = 1;
    const aam::AamModel model = aam::train_model(samples, mesh.triangles, options);
    const std::string file = aam::serialise_model(model);
    constexpr std::size_t header = 24, trailer = 8;
    write(out / "aam/payload.bin",
          std::string(1, '\0') + file.substr(header, file.size() - header - trailer));
    write(out / "aam/whole.aam", std::string(1, '\1') + file);
    // The same model with a landmark refinement (format version 3), kept small (three landmarks, one
    // stage) so the target also reaches the refinement section's parser.
    const std::string refined = aam::serialise_model(with_refinement(model, samples, mesh.triangles));
    static_cast<void>(aam::deserialise_model(refined, "refined seed")); // a seed must be valid
    write(out / "aam/refined_payload.bin",
          std::string(1, '\0') + refined.substr(header, refined.size() - header - trailer));
}

void write_afm(const fs::path& out)
{
    afm::SyntheticModelOptions options;
    options.rings = 5;
    options.segments = 6;
    options.faps = {3, 19, 53};
    options.negative_faps = {3};
    const auto model = afm::make_synthetic_face_model(options);
    afm::write_face_model_glb(out / "afm/small.afm.glb", model);
    fs::create_directories(out / "gltf");
    fs::copy_file(out / "afm/small.afm.glb", out / "gltf/small.glb", fs::copy_options::overwrite_existing);

    head::save_obj(out / "obj/small.obj", model.neutral);
    write(out / "obj/small.obj", "mtllib m.mtl\nusemtl skin\n" + read(out / "obj/small.obj") +
                                     "\n#MTL\nnewmtl skin\nKd 0.8 0.6 0.5\nmap_Kd -bm 1 skin.png\n");
}

void write_anatomy(const fs::path& out)
{
    const char* files[] = {"tissue_layers.json", "muscles.json", "fap_targets.json", "visemes.json",
                           "expressions.json"};
    for (char k = 0; k < 5; ++k)
    {
        write(out / "anatomy" / files[static_cast<int>(k)],
              std::string(1, k) + read(data_root() / "anatomy" / files[static_cast<int>(k)]));
    }
}

void write_wfm(const fs::path& out)
{
    write(out / "wfm/tiny.wfm",
          "# VERTEX LIST:\n4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n# FACE LIST:\n2\n0 1 2\n0 2 3\n"
          "# ANIMATION UNITS LIST:\n1\n# FAP 3 open_jaw\n# MNS\n1\n1 0 -0.1 0\n"
          "# SHAPE UNITS LIST:\n1\n# Head height\n1\n2 0 0.1 0\n"
          "# TEXTURE:\n4\n0 0\n1 0\n0 1\n1 1\n");
}
void write_live_link_csv(const fs::path& out)
{
    std::ifstream in(asset_path("arkit/livelinkface_rom.csv"));
    std::string line, head;
    for (int i = 0; i < 6 && std::getline(in, line); ++i)
    {
        head += line + "\n";
    }
    if (!head.empty())
    {
        write(out / "live_link_csv/rom_head.csv", head);
    }
}

void write_fap_messages(const fs::path& out)
{
    serve::StreamFrame frame;
    frame.sequence = 7;
    frame.capture_time_ms = 1.7e12;
    frame.faps.frame_number = 42;
    std::vector<std::uint8_t> bytes;
    for (const int set : {3, 68})
    {
        for (int f = 3; f <= set; ++f)
        {
            frame.faps.set(mpeg4::FapId{f}, 10.0 * f);
        }
        serve::encode_fap_message(frame, bytes);
        write(out / ("fap_message/frame_" + std::to_string(set) + ".bin"),
              std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    }
}
} // namespace

int main(int argc, char** argv)
{
    if (argc != 2)
    {
        std::fprintf(stderr, "usage: facedrive_fuzz_seeds OUT_DIR\n");
        return 2;
    }
    try
    {
        const fs::path out(argv[1]);
        write_aam(out);
        write_afm(out);
        write_anatomy(out);
        write_wfm(out);
        write_live_link_csv(out);
        write_fap_messages(out);
    }
    catch (const std::exception& e)
    {
        std::fprintf(stderr, "facedrive_fuzz_seeds: %s\n", e.what());
        return 1;
    }
    return 0;
}
