#include "afm/gltf_io.hpp"

#include "afm/detail/gltf_builder.hpp"
#include "afm/playback_rules.hpp"
#include "core/error.hpp"
#include "head/gltf_accessors.hpp"
#include "mpeg4/fapu.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>

namespace facedrive::afm
{

namespace
{

using nlohmann::json;

constexpr int format_version = 3; // 2: a FAP may have a target per direction; 3: named targets
constexpr int format_version_without_named_targets = 2; // what a file without named targets says

tinygltf::Value to_value(const json& j)
{
    switch (j.type())
    {
    case json::value_t::boolean:
        return tinygltf::Value(j.get<bool>());
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
        return tinygltf::Value(j.get<int>());
    case json::value_t::number_float:
        return tinygltf::Value(j.get<double>());
    case json::value_t::string:
        return tinygltf::Value(j.get<std::string>());
    case json::value_t::array:
    {
        tinygltf::Value::Array a;
        a.reserve(j.size());
        for (const auto& e : j)
        {
            a.push_back(to_value(e));
        }
        return tinygltf::Value(std::move(a));
    }
    case json::value_t::object:
    {
        tinygltf::Value::Object o;
        for (const auto& [k, v] : j.items())
        {
            o.emplace(k, to_value(v));
        }
        return tinygltf::Value(std::move(o));
    }
    default:
        return {};
    }
}

json to_json(const tinygltf::Value& v)
{
    if (v.IsBool())
    {
        return v.Get<bool>();
    }
    if (v.IsInt())
    {
        return v.Get<int>();
    }
    if (v.IsNumber())
    {
        return v.GetNumberAsDouble();
    }
    if (v.IsString())
    {
        return v.Get<std::string>();
    }
    if (v.IsArray())
    {
        json a = json::array();
        for (std::size_t i = 0; i < v.ArrayLen(); ++i)
        {
            a.push_back(to_json(v.Get(static_cast<int>(i))));
        }
        return a;
    }
    if (v.IsObject())
    {
        json o = json::object();
        for (const auto& k : v.Keys())
        {
            o[k] = to_json(v.Get(k));
        }
        return o;
    }
    return nullptr;
}

// Index lists as runs [[first, count], ...] in their order (parts and eyes are mostly contiguous).
json encode_runs(const std::vector<std::uint32_t>& values)
{
    json runs = json::array();
    for (std::size_t i = 0; i < values.size();)
    {
        std::size_t j = i + 1;
        while (j < values.size() && values[j] == values[j - 1] + 1)
        {
            ++j;
        }
        runs.push_back({values[i], j - i});
        i = j;
    }
    return runs;
}

std::vector<std::uint32_t> decode_runs(const json& runs, std::size_t limit, const std::string& what)
{
    std::vector<std::uint32_t> out;
    for (const auto& r : runs)
    {
        const auto first = r.at(0).get<std::uint64_t>();
        const auto count = r.at(1).get<std::uint64_t>();
        if (first + count > limit)
        {
            throw Error(what + ": index run [" + std::to_string(first) + ", " + std::to_string(count) +
                        "] exceeds " + std::to_string(limit));
        }
        for (std::uint64_t k = 0; k < count; ++k)
        {
            out.push_back(static_cast<std::uint32_t>(first + k));
        }
    }
    return out;
}

json vec3(const Eigen::Vector3f& v)
{
    return json::array({v.x(), v.y(), v.z()});
}

Eigen::Vector3f vec3(const json& j)
{
    return {j.at(0).get<float>(), j.at(1).get<float>(), j.at(2).get<float>()};
}

// The playback rules (afm/playback_rules.hpp) as data for other players: lip pair fills, and per rigid
// part its rotation FAPs in product order with their axes (docs/afm-format.md).
json playback_json()
{
    json fills = json::array();
    for (const auto& fill : lip_pair_fills())
    {
        fills.push_back({fill.from_fap, fill.to_fap});
    }
    json rigid = json::array();
    for (const auto& rotation : rigid_rotations())
    {
        json faps = json::array();
        json axes = json::array();
        for (const int fap : rotation.faps)
        {
            if (fap != 0)
            {
                faps.push_back(fap);
                const Eigen::Vector3d axis = mpeg4::fap_info(mpeg4::FapId{fap}).direction;
                axes.push_back({axis.x(), axis.y(), axis.z()});
            }
        }
        rigid.push_back({{"part", rotation.name}, {"faps", faps}, {"axes", axes}});
    }
    return {{"weight", "value / reference_value of the target of the value's sign, else of the other one"},
            {"lip_pair_fills", fills},
            {"rigid", rigid},
            {"radians_per_unit", mpeg4::FapuSet{}.unit_size(mpeg4::FapuKind::AU)}};
}

json combinations_json(const std::vector<FapCombination>& list)
{
    json out = json::array();
    for (const auto& c : list)
    {
        json faps = json::array();
        for (const auto& [fap, value] : c.fap_values)
        {
            faps.push_back({fap, value});
        }
        out.push_back({{"index", c.index}, {"name", c.name}, {"faps", faps}});
    }
    return out;
}

std::vector<FapCombination> combinations_from(const json& j)
{
    std::vector<FapCombination> out;
    for (const auto& e : j)
    {
        FapCombination c;
        c.index = e.at("index").get<int>();
        c.name = e.value("name", "");
        const json faps = e.value("faps", json::array()); // tinygltf drops empty arrays from extras
        for (const auto& f : faps)
        {
            c.fap_values.emplace_back(f.at(0).get<int>(), f.at(1).get<double>());
        }
        out.push_back(std::move(c));
    }
    return out;
}

json eye_json(const EyeRig& eye)
{
    return {{"centre", vec3(eye.centre)}, {"vertices", encode_runs(eye.vertices)}};
}

// glTF embeds PNG and JPEG only; recognised by their signatures.
std::string mime_for(const std::vector<std::uint8_t>& bytes, const std::string& what)
{
    if (bytes.size() > 8 && bytes[0] == 0x89 && bytes[1] == 'P' && bytes[2] == 'N' && bytes[3] == 'G')
    {
        return "image/png";
    }
    if (bytes.size() > 3 && bytes[0] == 0xff && bytes[1] == 0xd8 && bytes[2] == 0xff)
    {
        return "image/jpeg";
    }
    throw Error(what + ": the diffuse texture must be PNG or JPEG to embed in glTF");
}

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& file)
{
    std::ifstream in(file, std::ios::binary);
    if (!in)
    {
        throw Error(file.string() + ": cannot read the diffuse texture");
    }
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Unit normals as the spec requires (degenerate ones become +Z).
Eigen::Matrix3Xf unit_normals(const Eigen::Matrix3Xf& normals)
{
    Eigen::Matrix3Xf out = normals;
    for (Eigen::Index i = 0; i < out.cols(); ++i)
    {
        const float n = out.col(i).norm();
        if (std::abs(n - 1.0f) > 1e-6f)
        {
            out.col(i) = n > 1e-12f ? Eigen::Vector3f(out.col(i) / n) : Eigen::Vector3f::UnitZ();
        }
    }
    return out;
}

// Embeds an image (PNG/JPEG bytes) with a mipmapping sampler; returns the glTF texture index.
int add_image_texture(detail::GltfBuilder& builder, const std::vector<std::uint8_t>& bytes, const char* name,
                      const std::string& what)
{
    auto& gltf = builder.model();
    tinygltf::Image image;
    image.name = name;
    image.mimeType = mime_for(bytes, what);
    image.bufferView = builder.add_view(bytes.data(), bytes.size(), 0);
    gltf.images.push_back(image);
    tinygltf::Sampler sampler;
    sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    gltf.samplers.push_back(sampler);
    tinygltf::Texture texture;
    texture.source = static_cast<int>(gltf.images.size()) - 1;
    texture.sampler = static_cast<int>(gltf.samplers.size()) - 1;
    gltf.textures.push_back(texture);
    return static_cast<int>(gltf.textures.size()) - 1;
}

// Embeds the diffuse texture (if any); returns the glTF texture index or -1.
int add_texture(detail::GltfBuilder& builder, const FaceModel& model)
{
    std::vector<std::uint8_t> bytes = model.neutral.embedded_texture;
    std::string what = "the embedded texture";
    if (bytes.empty() && !model.neutral.diffuse_texture.empty())
    {
        bytes = read_bytes(model.neutral.diffuse_texture);
        what = model.neutral.diffuse_texture.string();
    }
    if (bytes.empty() || model.neutral.uvs.cols() == 0)
    {
        return -1;
    }
    return add_image_texture(builder, bytes, "diffuse", what);
}

// True when every vertex of the part belongs to an eye rig (its material then takes the eye texture).
bool is_eye_part(const head::MeshPart& part, const FaceModel& model)
{
    const auto in = [](const std::vector<std::uint32_t>& sorted, std::uint32_t v)
    { return std::binary_search(sorted.begin(), sorted.end(), v); };
    return !part.vertices.empty() &&
           std::all_of(part.vertices.begin(), part.vertices.end(),
                       [&](std::uint32_t v)
                       { return in(model.left_eye.vertices, v) || in(model.right_eye.vertices, v); });
}

bool parts_partition_triangles(const head::Mesh& mesh)
{
    if (mesh.parts.empty())
    {
        return false;
    }
    std::vector<int> cover(static_cast<std::size_t>(mesh.triangles.cols()), 0);
    for (const auto& part : mesh.parts)
    {
        if (part.triangles.empty())
        {
            return false;
        }
        for (const auto t : part.triangles)
        {
            if (t >= cover.size() || ++cover[t] > 1)
            {
                return false;
            }
        }
    }
    return std::all_of(cover.begin(), cover.end(), [](int c) { return c == 1; });
}

} // namespace

void validate_face_model(const FaceModel& model, const std::string& what)
{
    const auto& mesh = model.neutral;
    const Eigen::Index v = mesh.positions.cols();
    if (v == 0 || mesh.triangles.cols() == 0)
    {
        throw Error(what + ": the neutral mesh has no vertices or no triangles");
    }
    if (!mesh.positions.allFinite())
    {
        throw Error(what + ": the neutral mesh has non-finite positions");
    }
    if (mesh.normals.cols() != 0 && mesh.normals.cols() != v)
    {
        throw Error(what + ": " + std::to_string(mesh.normals.cols()) + " normals for " + std::to_string(v) +
                    " vertices");
    }
    if (mesh.uvs.cols() != 0 && mesh.uvs.cols() != v)
    {
        throw Error(what + ": " + std::to_string(mesh.uvs.cols()) + " UVs for " + std::to_string(v) +
                    " vertices");
    }
    if (mesh.triangles.maxCoeff() >= static_cast<std::uint32_t>(v))
    {
        throw Error(what + ": a triangle index is out of range (" + std::to_string(v) + " vertices)");
    }
    std::set<std::pair<int, bool>> seen; // (FAP, negative direction)
    for (const auto& t : model.targets)
    {
        const std::string name = what + ": target " + std::to_string(t.fap) + " (" + t.name + ")";
        if (t.fap < 3 || t.fap > 68)
        {
            throw Error(name + ": FAP number must be 3..68 (FAP 1 and 2 are combinations)");
        }
        if (!std::isfinite(t.reference_value) || t.reference_value == 0.0)
        {
            throw Error(name + ": reference value must be finite and nonzero");
        }
        if (!seen.insert({t.fap, t.reference_value < 0}).second)
        {
            throw Error(name + ": more than one target for this FAP in this direction");
        }
        if (t.position_deltas.cols() != v || !t.position_deltas.allFinite())
        {
            throw Error(name + ": position deltas must be 3 x " + std::to_string(v) + " finite values");
        }
        if (t.normal_deltas.cols() != 0 && (t.normal_deltas.cols() != v || !t.normal_deltas.allFinite()))
        {
            throw Error(name + ": normal deltas must be empty or 3 x " + std::to_string(v) +
                        " finite values");
        }
    }
    std::set<std::string> named;
    for (const auto& t : model.named_targets)
    {
        const std::string name = what + ": named target '" + t.name + "'";
        if (t.name.empty() || !named.insert(t.name).second)
        {
            throw Error(name + ": names must be non-empty and unique");
        }
        if (t.position_deltas.cols() != v || !t.position_deltas.allFinite() ||
            (t.normal_deltas.cols() != 0 && (t.normal_deltas.cols() != v || !t.normal_deltas.allFinite())))
        {
            throw Error(name + ": deltas must be 3 x " + std::to_string(v) + " finite values");
        }
    }
    for (const auto* eye : {&model.left_eye, &model.right_eye})
    {
        for (const auto i : eye->vertices)
        {
            if (i >= static_cast<std::uint32_t>(v))
            {
                throw Error(what + ": an eye vertex index is out of range");
            }
        }
    }
}

namespace detail
{

int add_face_model_mesh(GltfBuilder& builder, const FaceModel& model)
{
    const auto& mesh = model.neutral;
    const auto v = static_cast<std::size_t>(mesh.positions.cols());
    auto& gltf = builder.model();

    tinygltf::Primitive primitive;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    primitive.attributes["POSITION"] =
        builder.add_float_accessor(mesh.positions.data(), v, 3, true, TINYGLTF_TARGET_ARRAY_BUFFER);
    const bool has_normals = mesh.normals.cols() != 0;
    if (has_normals)
    {
        const Eigen::Matrix3Xf normals = unit_normals(mesh.normals);
        primitive.attributes["NORMAL"] =
            builder.add_float_accessor(normals.data(), v, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    }
    if (mesh.uvs.cols() != 0)
    {
        Eigen::Matrix2Xf uv = mesh.uvs;
        uv.row(1) = (1.0f - uv.row(1).array()).matrix(); // glTF: v = 0 at the image top
        primitive.attributes["TEXCOORD_0"] =
            builder.add_float_accessor(uv.data(), v, 2, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    }
    // A target's displacement accessors, appended to the primitive's targets.
    auto add_target = [&](const Eigen::Matrix3Xf& position_deltas, const Eigen::Matrix3Xf& normal_deltas)
    {
        std::map<std::string, int> attributes;
        attributes["POSITION"] = builder.add_vec3_maybe_sparse(position_deltas, true);
        if (has_normals && normal_deltas.cols() != 0)
        {
            attributes["NORMAL"] = builder.add_vec3_maybe_sparse(normal_deltas, false);
        }
        primitive.targets.push_back(attributes);
    };
    json targets = json::array();
    json names = json::array();
    for (const auto& t : model.targets)
    {
        add_target(t.position_deltas, t.normal_deltas);
        targets.push_back({{"fap", t.fap}, {"name", t.name}, {"reference_value", t.reference_value}});
        names.push_back(t.name.empty() ? "fap_" + std::to_string(t.fap) : t.name);
    }
    json named = json::array();
    for (const auto& t : model.named_targets)
    {
        add_target(t.position_deltas, t.normal_deltas);
        named.push_back(t.name);
        names.push_back(t.name);
    }

    // One primitive per mesh part (sharing the vertex and target accessors) when the parts partition the
    // triangles, so each part keeps its material in glTF viewers; else one primitive.
    const int diffuse_texture = add_texture(builder, model);
    const int eye_texture = model.eye_texture.empty() || mesh.uvs.cols() == 0
                                ? -1
                                : add_image_texture(builder, model.eye_texture, "eyes", "the eye texture");
    const bool per_part = parts_partition_triangles(mesh);
    auto add_primitive = [&](const std::vector<std::uint32_t>& tris, const std::string& material_name,
                             const Eigen::Vector3f& colour, double opacity, int texture)
    {
        std::vector<std::uint32_t> indices;
        indices.reserve(tris.size() * 3);
        for (const auto t : tris)
        {
            for (int c = 0; c < 3; ++c)
            {
                indices.push_back(mesh.triangles(c, t));
            }
        }
        tinygltf::Primitive p = primitive;
        p.indices = builder.add_index_accessor(indices);
        tinygltf::Material material;
        material.name = material_name;
        material.pbrMetallicRoughness.baseColorFactor = {colour.x(), colour.y(), colour.z(), 1.0};
        if (texture >= 0)
        {
            material.pbrMetallicRoughness.baseColorTexture.index = texture;
            material.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
        }
        material.pbrMetallicRoughness.metallicFactor = 0.0;
        material.pbrMetallicRoughness.roughnessFactor = 0.7;
        if (opacity < 1) // hidden (0: not drawn by facedrive) or hair-strand cards (translucent)
        {
            material.alphaMode = "BLEND";
            material.pbrMetallicRoughness.baseColorFactor[3] = opacity;
        }
        gltf.materials.push_back(material);
        p.material = static_cast<int>(gltf.materials.size()) - 1;
        return p;
    };
    std::vector<tinygltf::Primitive> primitives;
    if (per_part)
    {
        for (const auto& part : mesh.parts)
        {
            const bool hidden = std::find(model.hidden_parts.begin(), model.hidden_parts.end(), part.name) !=
                                model.hidden_parts.end();
            const bool strands = std::find(model.strand_parts.begin(), model.strand_parts.end(), part.name) !=
                                 model.strand_parts.end();
            const bool eye = eye_texture >= 0 && is_eye_part(part, model);
            primitives.push_back(add_primitive(
                part.triangles, part.material.empty() ? part.name : part.material, part.diffuse_color,
                hidden    ? 0.0
                : strands ? static_cast<double>(afm::strand_part_opacity)
                          : 1.0,
                eye ? eye_texture : diffuse_texture));
        }
    }
    else
    {
        std::vector<std::uint32_t> all(static_cast<std::size_t>(mesh.triangles.cols()));
        std::iota(all.begin(), all.end(), 0u);
        primitives.push_back(
            add_primitive(all, "skin", Eigen::Vector3f(0.8f, 0.62f, 0.52f), 1.0, diffuse_texture));
    }

    json facedrive = {
        {"format", "facedrive-afm"},
        {"version", model.named_targets.empty() ? format_version_without_named_targets : format_version},
        {"targets", targets},
        {"primitive_per_part", per_part}};
    if (!named.empty())
    {
        facedrive["named_targets"] = named;
    }
    json fapu = json::object();
    for (const auto& [k, value] : model.fapu)
    {
        fapu[k] = value;
    }
    facedrive["fapu"] = fapu;
    json fdp = json::object();
    for (const auto& [k, p] : model.fdp_positions)
    {
        fdp[k] = vec3(p);
    }
    facedrive["fdp"] = fdp;
    facedrive["head_pivot"] = vec3(model.head_pivot);
    facedrive["visemes"] = combinations_json(model.visemes);
    facedrive["expressions"] = combinations_json(model.expressions);
    facedrive["eyes"] = {{"left", eye_json(model.left_eye)}, {"right", eye_json(model.right_eye)}};
    facedrive["playback"] = playback_json();
    if (eye_texture >= 0)
    {
        facedrive["eye_texture"] = gltf.textures[static_cast<std::size_t>(eye_texture)].source;
    }
    json parts = json::array();
    for (const auto& part : mesh.parts)
    {
        parts.push_back({{"name", part.name},
                         {"material", part.material},
                         {"diffuse_color", vec3(part.diffuse_color)},
                         {"triangles", encode_runs(part.triangles)},
                         {"vertices", encode_runs(part.vertices)}});
    }
    facedrive["parts"] = parts;
    facedrive["hidden_parts"] = model.hidden_parts;
    if (!model.strand_parts.empty())
    {
        facedrive["strand_parts"] = model.strand_parts;
    }

    tinygltf::Mesh gltf_mesh;
    gltf_mesh.name = "head";
    gltf_mesh.primitives = std::move(primitives);
    gltf_mesh.weights.assign(model.targets.size() + model.named_targets.size(), 0.0);
    gltf_mesh.extras = to_value({{"targetNames", names}, {"facedrive", facedrive}});
    gltf.meshes.push_back(gltf_mesh);
    return static_cast<int>(gltf.meshes.size()) - 1;
}

namespace
{
FaceModel parse_face_model_fields(const tinygltf::Model& gltf, const std::string& what)
{
    if (gltf.meshes.empty() || gltf.meshes[0].primitives.empty())
    {
        throw Error(what + ": the file has no mesh");
    }
    const auto& gltf_mesh = gltf.meshes[0];
    const json extras = to_json(gltf_mesh.extras);
    if (!extras.is_object() || !extras.contains("facedrive") ||
        extras["facedrive"].value("format", "") != "facedrive-afm")
    {
        throw Error(what + ": meshes[0].extras.facedrive is missing: not a facedrive AFM (build one with "
                           "`facedrive build-head`)");
    }
    const json& fd = extras["facedrive"];
    if (fd.value("version", 0) > format_version)
    {
        throw Error(what + ": AFM format version " + std::to_string(fd.value("version", 0)) +
                    " is newer than this reader (" + std::to_string(format_version) + ")");
    }
    const auto& primitive = gltf_mesh.primitives[0];
    auto attribute = [&](const char* name)
    {
        const auto it = primitive.attributes.find(name);
        return it == primitive.attributes.end() ? -1 : it->second;
    };

    FaceModel model;
    int eye_image = -1; // images[] index of the eye texture (extras.facedrive.eye_texture)
    try
    {
        auto& mesh = model.neutral;
        if (attribute("POSITION") < 0)
        {
            throw Error(what + ": the primitive has no POSITION");
        }
        auto positions = head::read_float_accessor(gltf, attribute("POSITION"), 3, what + " POSITION");
        const auto v = static_cast<Eigen::Index>(positions.size() / 3);
        mesh.positions = Eigen::Map<Eigen::Matrix3Xf>(positions.data(), 3, v);
        // Every per-vertex attribute must have one element per vertex before it is viewed as 3 x v (or
        // 2 x v): a shorter accessor was read past its end (found by the afm fuzz target).
        const auto per_vertex = [v](std::vector<float>& values, Eigen::Index rows, const std::string& context)
        {
            if (static_cast<Eigen::Index>(values.size()) != rows * v)
            {
                throw Error(context + ": " + std::to_string(values.size() / static_cast<std::size_t>(rows)) +
                            " elements for " + std::to_string(v) + " vertices");
            }
            return Eigen::Map<Eigen::MatrixXf>(values.data(), rows, v);
        };
        if (attribute("NORMAL") >= 0)
        {
            auto normals = head::read_float_accessor(gltf, attribute("NORMAL"), 3, what + " NORMAL");
            mesh.normals = per_vertex(normals, 3, what + " NORMAL");
        }
        if (attribute("TEXCOORD_0") >= 0)
        {
            auto uv = head::read_float_accessor(gltf, attribute("TEXCOORD_0"), 2, what + " TEXCOORD_0");
            mesh.uvs = per_vertex(uv, 2, what + " TEXCOORD_0");
            mesh.uvs.row(1) = (1.0f - mesh.uvs.row(1).array()).matrix();
        }
        std::vector<std::vector<std::uint32_t>> primitive_indices;
        std::size_t index_count = 0;
        for (const auto& p : gltf_mesh.primitives)
        {
            if (p.attributes != primitive.attributes || p.targets != primitive.targets)
            {
                throw Error(what + ": the primitives do not share their vertex and target accessors");
            }
            primitive_indices.push_back(head::read_index_accessor(gltf, p.indices, what + " indices"));
            if (primitive_indices.back().size() % 3 != 0)
            {
                throw Error(what + ": an index count is not a multiple of 3");
            }
            index_count += primitive_indices.back().size();
        }
        mesh.triangles.setZero(3, static_cast<Eigen::Index>(index_count / 3));

        const json targets = fd.value("targets", json::array()); // tinygltf drops empty arrays
        const json named = fd.value("named_targets", json::array());
        if (targets.size() + named.size() != primitive.targets.size())
        {
            throw Error(what + ": extras list " + std::to_string(targets.size()) + " FAP and " +
                        std::to_string(named.size()) + " named targets, the primitive has " +
                        std::to_string(primitive.targets.size()));
        }
        // A target's POSITION (and NORMAL) displacements, 3 x v each.
        auto read_deltas = [&](std::size_t i, const std::string& context, Eigen::Matrix3Xf& position_deltas,
                               Eigen::Matrix3Xf& normal_deltas)
        {
            const auto& attrs = primitive.targets[i];
            const auto pos = attrs.find("POSITION");
            if (pos == attrs.end())
            {
                throw Error(context + ": no POSITION displacement");
            }
            auto d = head::read_float_accessor(gltf, pos->second, 3, context);
            position_deltas = per_vertex(d, 3, context + " POSITION displacements");
            const auto nrm = attrs.find("NORMAL");
            if (nrm != attrs.end())
            {
                auto n = head::read_float_accessor(gltf, nrm->second, 3, context);
                normal_deltas = per_vertex(n, 3, context + " NORMAL displacements");
            }
        };
        for (std::size_t i = 0; i < targets.size(); ++i)
        {
            MorphTarget t;
            t.fap = targets[i].at("fap").get<int>();
            t.name = targets[i].value("name", "");
            t.reference_value = targets[i].at("reference_value").get<double>();
            const std::string context =
                what + " target " + std::to_string(i) + " (FAP " + std::to_string(t.fap) + ")";
            read_deltas(i, context, t.position_deltas, t.normal_deltas);
            model.targets.push_back(std::move(t));
        }
        for (std::size_t i = 0; i < named.size(); ++i)
        {
            NamedTarget t;
            t.name = named[i].get<std::string>();
            read_deltas(targets.size() + i, what + " named target " + t.name, t.position_deltas,
                        t.normal_deltas);
            model.named_targets.push_back(std::move(t));
        }
        const json fapu = fd.value("fapu", json::object());
        for (const auto& [k, value] : fapu.items())
        {
            model.fapu[k] = value.get<double>();
        }
        const json fdp = fd.value("fdp", json::object());
        for (const auto& [k, p] : fdp.items())
        {
            model.fdp_positions[k] = vec3(p);
        }
        model.head_pivot = vec3(fd.at("head_pivot"));
        model.visemes = combinations_from(fd.value("visemes", json::array()));
        model.expressions = combinations_from(fd.value("expressions", json::array()));
        eye_image = fd.value("eye_texture", -1);
        if (fd.contains("eyes"))
        {
            for (auto [key, eye] : {std::pair{"left", &model.left_eye}, std::pair{"right", &model.right_eye}})
            {
                const json& e = fd["eyes"].at(key);
                eye->centre = vec3(e.at("centre"));
                eye->vertices = decode_runs(e.value("vertices", json::array()), static_cast<std::size_t>(v),
                                            what + " eyes." + key);
            }
        }
        const json parts = fd.value("parts", json::array());
        for (const auto& p : parts)
        {
            head::MeshPart part;
            part.name = p.value("name", "");
            part.triangles =
                decode_runs(p.value("triangles", json::array()),
                            static_cast<std::size_t>(mesh.triangles.cols()), what + " part " + part.name);
            part.vertices = decode_runs(p.value("vertices", json::array()), static_cast<std::size_t>(v),
                                        what + " part " + part.name);
            part.material = p.value("material", "");
            if (p.contains("diffuse_color"))
            {
                part.diffuse_color = vec3(p["diffuse_color"]);
            }
            mesh.parts.push_back(std::move(part));
        }
        model.hidden_parts = fd.value("hidden_parts", std::vector<std::string>{});
        model.strand_parts = fd.value("strand_parts", std::vector<std::string>{});
        // Triangles: primitive k holds part k's triangles in order, or one primitive holds them all.
        const bool per_part = fd.value("primitive_per_part", false);
        if (per_part ? primitive_indices.size() != mesh.parts.size() : primitive_indices.size() != 1)
        {
            throw Error(what + ": " + std::to_string(primitive_indices.size()) +
                        " primitives do not match the " + std::to_string(mesh.parts.size()) +
                        " parts in extras");
        }
        for (std::size_t k = 0; k < primitive_indices.size(); ++k)
        {
            const auto& indices = primitive_indices[k];
            if (per_part && mesh.parts[k].triangles.size() != indices.size() / 3)
            {
                throw Error(what + ": primitive " + std::to_string(k) + " and part " + mesh.parts[k].name +
                            " differ in triangle count");
            }
            for (std::size_t t = 0; t < indices.size() / 3; ++t)
            {
                const std::size_t column = per_part ? mesh.parts[k].triangles[t] : t;
                for (int c = 0; c < 3; ++c)
                {
                    mesh.triangles(c, static_cast<Eigen::Index>(column)) =
                        indices[3 * t + static_cast<std::size_t>(c)];
                }
            }
        }
    }
    catch (const json::exception& e)
    {
        throw Error(what + ": malformed meshes[0].extras.facedrive: " + e.what());
    }

    const auto image_bytes = [&](int source, std::vector<std::uint8_t>& out)
    {
        if (source >= 0 && static_cast<std::size_t>(source) < gltf.images.size())
        {
            const auto& image = gltf.images[static_cast<std::size_t>(source)];
            if (image.bufferView >= 0)
            {
                const auto bytes = head::view_bytes(gltf, image.bufferView, what + " texture");
                out.assign(bytes.begin(), bytes.end());
            }
        }
    };
    // The embedded diffuse texture (not the eyes' own).
    if (primitive.material >= 0 && static_cast<std::size_t>(primitive.material) < gltf.materials.size())
    {
        const int tex = gltf.materials[static_cast<std::size_t>(primitive.material)]
                            .pbrMetallicRoughness.baseColorTexture.index;
        if (tex >= 0 && static_cast<std::size_t>(tex) < gltf.textures.size() &&
            gltf.textures[static_cast<std::size_t>(tex)].source != eye_image)
        {
            image_bytes(gltf.textures[static_cast<std::size_t>(tex)].source, model.neutral.embedded_texture);
        }
    }
    image_bytes(eye_image, model.eye_texture);
    validate_face_model(model, what);
    return model;
}
} // namespace

FaceModel parse_face_model(const tinygltf::Model& gltf, const std::string& what)
{
    try
    {
        return parse_face_model_fields(gltf, what);
    }
    catch (const json::exception& e)
    {
        // A wrong JSON type in the header fields read before the detailed checks (found by the afm fuzz
        // target: "version": [] escaped as nlohmann's type_error).
        throw Error(what + ": malformed meshes[0].extras.facedrive: " + e.what());
    }
}

} // namespace detail

void write_face_model_glb(const std::filesystem::path& path, const FaceModel& model)
{
    validate_face_model(model, path.string());
    detail::GltfBuilder builder;
    const int mesh = detail::add_face_model_mesh(builder, model);
    auto& gltf = builder.model();
    tinygltf::Node node;
    node.name = "head";
    node.mesh = mesh;
    gltf.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.name = "facedrive AFM";
    scene.nodes.push_back(0);
    gltf.scenes.push_back(scene);
    gltf.defaultScene = 0;
    builder.write_glb(path);
}

FaceModel read_face_model_glb(const std::filesystem::path& path)
{
    return detail::parse_face_model(detail::load_glb(path), path.string());
}

} // namespace facedrive::afm
