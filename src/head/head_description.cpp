// Head description JSON (docs/head-format.md) reading, writing and evaluation on a mesh.
#include "head/head_description.hpp"

#include "core/assets.hpp"
#include "core/atomic_output.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"
#include "head/mesh_io.hpp"
#include "mpeg4/fdp_table.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace facedrive::head
{
namespace
{

using nlohmann::json;
constexpr const char* format_tag = "facedrive-head 1";

struct Reader
{
    const std::filesystem::path& file;
    [[noreturn]] void fail(const std::string& entry, const std::string& message) const
    {
        throw Error(file.string() + ": " + entry + ": " + message);
    }
    const json& need(const json& object, const std::string& key, const std::string& entry) const
    {
        if (!object.is_object() || !object.contains(key))
        {
            fail(entry, "missing \"" + key + "\"");
        }
        return object.at(key);
    }
    double number(const json& value, const std::string& entry) const
    {
        if (!value.is_number() || !std::isfinite(value.get<double>()))
        {
            fail(entry, "expected a finite number, got " + value.dump());
        }
        return value.get<double>();
    }
    std::uint32_t index(const json& value, const std::string& entry) const
    {
        if (!value.is_number_integer() || value.get<long long>() < 0 || value.get<long long>() > 0xFFFFFFFFll)
        {
            fail(entry, "expected a non-negative integer index, got " + value.dump());
        }
        return value.get<std::uint32_t>();
    }
    std::string text(const json& object, const std::string& key, const std::string& entry) const
    {
        if (!object.contains(key))
        {
            return {};
        }
        if (!object.at(key).is_string())
        {
            fail(entry + "." + key, "expected a string");
        }
        return object.at(key).get<std::string>();
    }
    template <int N>
    Eigen::Matrix<double, N, 1> vector(const json& value, const std::string& entry) const
    {
        if (!value.is_array() || value.size() != N)
        {
            fail(entry, "expected an array of " + std::to_string(N) + " numbers");
        }
        Eigen::Matrix<double, N, 1> v;
        for (int i = 0; i < N; ++i)
        {
            v[i] = number(value[static_cast<std::size_t>(i)], entry);
        }
        return v;
    }
};

// Vertex lists are written compactly: single indices and [first, last] inclusive ranges.
json compress_indices(const std::vector<std::uint32_t>& sorted)
{
    json out = json::array();
    std::size_t i = 0;
    while (i < sorted.size())
    {
        std::size_t j = i;
        while (j + 1 < sorted.size() && sorted[j + 1] == sorted[j] + 1)
        {
            ++j;
        }
        if (j - i >= 2)
        {
            out.push_back(json::array({sorted[i], sorted[j]}));
        }
        else
        {
            for (std::size_t k = i; k <= j; ++k)
            {
                out.push_back(sorted[k]);
            }
        }
        i = j + 1;
    }
    return out;
}

constexpr std::uint64_t max_listed_indices = std::uint64_t{1} << 24;

std::vector<std::uint32_t> expand_indices(const Reader& r, const json& value, const std::string& entry)
{
    if (!value.is_array())
    {
        r.fail(entry, "expected an array of indices and [first, last] ranges");
    }
    std::vector<std::uint32_t> out;
    for (const auto& item : value)
    {
        if (item.is_array())
        {
            if (item.size() != 2)
            {
                r.fail(entry, "a range must be [first, last], got " + item.dump());
            }
            const auto a = r.index(item[0], entry), b = r.index(item[1], entry);
            if (b < a)
            {
                r.fail(entry, "range " + item.dump() + " is reversed");
            }
            // A mesh has far fewer vertices than an index can name: a range is bounded before it is
            // expanded (and counted in 64 bits, so [0, 4294967295] cannot loop forever).
            if (out.size() + (static_cast<std::uint64_t>(b) - a + 1) > max_listed_indices)
            {
                r.fail(entry, "ranges list more than " + std::to_string(max_listed_indices) + " indices");
            }
            for (std::uint64_t k = a; k <= b; ++k)
            {
                out.push_back(static_cast<std::uint32_t>(k));
            }
        }
        else
        {
            out.push_back(r.index(item, entry));
        }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

json matrix_rows(const Eigen::Matrix3d& m)
{
    json rows = json::array();
    for (int r = 0; r < 3; ++r)
    {
        rows.push_back(json::array({m(r, 0), m(r, 1), m(r, 2)}));
    }
    return rows;
}

HeadDescription description_from_json(const json& root, const std::filesystem::path& path)
{
    const Reader r{path};
    if (!root.is_object())
    {
        r.fail("top level", "expected a JSON object");
    }
    if (const auto tag = r.text(root, "format", "top level"); !tag.empty() && tag != format_tag)
    {
        r.fail("format", "unsupported format '" + tag + "' (expected '" + format_tag + "')");
    }
    HeadDescription d;
    d.source_file = path;
    const json& mesh = r.need(root, "mesh", "top level");
    if (!mesh.is_string() || mesh.get<std::string>().empty())
    {
        r.fail("mesh", "expected the mesh path as a non-empty string");
    }
    d.mesh = mesh.get<std::string>();
    d.texture = r.text(root, "texture", "top level");
    if (root.contains("texture_flip_v"))
    {
        if (!root.at("texture_flip_v").is_boolean())
        {
            r.fail("texture_flip_v", "expected true or false");
        }
        d.texture_flip_v = root.at("texture_flip_v").get<bool>();
    }
    d.name = r.text(root, "name", "top level");
    d.note = r.text(root, "note", "top level");

    if (root.contains("frame"))
    {
        const json& frame = root.at("frame");
        if (frame.contains("rotation"))
        {
            const json& rows = frame.at("rotation");
            if (!rows.is_array() || rows.size() != 3)
            {
                r.fail("frame.rotation", "expected 3 rows of 3 numbers");
            }
            for (int i = 0; i < 3; ++i)
            {
                d.frame.rotation.row(i) =
                    r.vector<3>(rows[static_cast<std::size_t>(i)], "frame.rotation").transpose();
            }
            const Eigen::Matrix3d& R = d.frame.rotation;
            if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-4 || R.determinant() < 0.0)
            {
                r.fail("frame.rotation", "not a rotation (rows must be orthonormal with determinant +1)");
            }
        }
        if (frame.contains("origin"))
        {
            d.frame.origin = r.vector<3>(frame.at("origin"), "frame.origin");
        }
        if (frame.contains("metres_per_unit"))
        {
            d.frame.metres_per_unit = r.number(frame.at("metres_per_unit"), "frame.metres_per_unit");
            if (d.frame.metres_per_unit <= 0.0)
            {
                r.fail("frame.metres_per_unit", "must be positive");
            }
        }
    }

    if (root.contains("fdps"))
    {
        const json& fdps = root.at("fdps");
        if (!fdps.is_object())
        {
            r.fail("fdps", "expected an object \"group.index\" -> location");
        }
        for (const auto& [name, value] : fdps.items())
        {
            const std::string entry = "fdps." + name;
            if (mpeg4::find_fdp(name) == nullptr)
            {
                r.fail(entry, "not an MPEG-4 feature point name (expected \"group.index\", e.g. \"2.1\")");
            }
            FdpLocation loc;
            if (value.contains("vertex"))
            {
                loc.vertex = r.index(value.at("vertex"), entry + ".vertex");
            }
            else if (value.contains("triangle"))
            {
                loc.triangle = r.index(value.at("triangle"), entry + ".triangle");
                loc.barycentric = r.vector<3>(r.need(value, "barycentric", entry), entry + ".barycentric");
                if (std::abs(loc.barycentric.sum() - 1.0) > 1e-3 || loc.barycentric.minCoeff() < -1e-3)
                {
                    r.fail(entry + ".barycentric", "weights must be non-negative and sum to 1");
                }
            }
            else
            {
                r.fail(entry, "needs \"vertex\" or \"triangle\" + \"barycentric\"");
            }
            if (const auto method = r.text(value, "method", entry); !method.empty())
            {
                loc.method = method;
            }
            loc.note = r.text(value, "note", entry);
            d.fdps[name] = loc;
        }
    }

    if (root.contains("parts"))
    {
        const json& parts = root.at("parts");
        if (!parts.is_object())
        {
            r.fail("parts", "expected an object name -> {mesh_parts, vertices}");
        }
        for (const auto& [name, value] : parts.items())
        {
            const std::string entry = "parts." + name;
            PartSpec spec;
            if (value.contains("mesh_parts"))
            {
                for (const auto& p : value.at("mesh_parts"))
                {
                    if (!p.is_string())
                    {
                        r.fail(entry + ".mesh_parts", "expected part names");
                    }
                    spec.mesh_parts.push_back(p.get<std::string>());
                }
            }
            if (value.contains("vertices"))
            {
                spec.vertices = expand_indices(r, value.at("vertices"), entry + ".vertices");
            }
            spec.note = r.text(value, "note", entry);
            d.parts[name] = std::move(spec);
        }
    }
    if (root.contains("hidden_mesh_parts"))
    {
        for (const auto& p : root.at("hidden_mesh_parts"))
        {
            if (!p.is_string())
            {
                r.fail("hidden_mesh_parts", "expected mesh part names");
            }
            d.hidden_mesh_parts.push_back(p.get<std::string>());
        }
    }
    return d;
}

// Reads the description, turning a wrong JSON type met while walking it (an object where an array was
// expected, ...) into an Error naming the file.
HeadDescription checked_description(const json& root, const std::filesystem::path& path)
{
    try
    {
        return description_from_json(root, path);
    }
    catch (const json::exception& e)
    {
        throw Error(path.string() + ": unexpected JSON type: " + e.what());
    }
}

} // namespace

HeadDescription load_head_description(const std::filesystem::path& path)
{
    return checked_description(read_json_file(path, "head description"), path);
}

HeadDescription parse_head_description(std::string_view text, const std::filesystem::path& source)
{
    return checked_description(parse_json(text, source), source);
}

void save_head_description(const std::filesystem::path& path, const HeadDescription& d)
{
    json root;
    root["format"] = format_tag;
    if (!d.name.empty())
    {
        root["name"] = d.name;
    }
    root["mesh"] = d.mesh.generic_string();
    if (!d.texture.empty())
    {
        root["texture"] = d.texture.generic_string();
    }
    if (d.texture_flip_v)
    {
        root["texture_flip_v"] = true;
    }
    if (!d.note.empty())
    {
        root["note"] = d.note;
    }
    root["frame"] = {{"rotation", matrix_rows(d.frame.rotation)},
                     {"origin", {d.frame.origin.x(), d.frame.origin.y(), d.frame.origin.z()}},
                     {"metres_per_unit", d.frame.metres_per_unit}};
    json fdps = json::object();
    for (const auto& [name, loc] : d.fdps)
    {
        json item;
        if (loc.vertex)
        {
            item["vertex"] = *loc.vertex;
        }
        else
        {
            item["triangle"] = loc.triangle;
            item["barycentric"] = {loc.barycentric.x(), loc.barycentric.y(), loc.barycentric.z()};
        }
        item["method"] = loc.method;
        if (!loc.note.empty())
        {
            item["note"] = loc.note;
        }
        fdps[name] = item;
    }
    root["fdps"] = fdps;
    json parts = json::object();
    for (const auto& [name, spec] : d.parts)
    {
        json item = json::object();
        if (!spec.mesh_parts.empty())
        {
            item["mesh_parts"] = spec.mesh_parts;
        }
        if (!spec.vertices.empty())
        {
            item["vertices"] = compress_indices(spec.vertices);
        }
        if (!spec.note.empty())
        {
            item["note"] = spec.note;
        }
        parts[name] = item;
    }
    root["parts"] = parts;
    if (!d.hidden_mesh_parts.empty())
    {
        root["hidden_mesh_parts"] = d.hidden_mesh_parts;
    }
    write_file_atomically(path, [&](std::ostream& out) { out << root.dump(2) << '\n'; });
}

std::filesystem::path resolve_head_path(const HeadDescription& description, const std::filesystem::path& path)
{
    const std::string text = path.generic_string();
    if (text.rfind("assets:", 0) == 0)
    {
        return asset_path(text.substr(7));
    }
    if (path.is_absolute() || description.source_file.empty())
    {
        return path;
    }
    return description.source_file.parent_path() / path;
}

std::filesystem::path portable_path(const std::filesystem::path& file,
                                    const std::filesystem::path& description_path)
{
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path absolute = fs::weakly_canonical(fs::absolute(file), ec);
    const fs::path root = fs::weakly_canonical(fs::absolute(assets_root()), ec);
    const fs::path in_assets = absolute.lexically_relative(root);
    if (!in_assets.empty() && *in_assets.begin() != "..")
    {
        return "assets:" + in_assets.generic_string();
    }
    const fs::path base = fs::weakly_canonical(fs::absolute(description_path).parent_path(), ec);
    const fs::path relative = absolute.lexically_relative(base);
    return relative.empty() ? absolute : relative;
}

void check_description_fits(const HeadDescription& d, const Mesh& mesh)
{
    const std::string where =
        d.source_file.empty() ? std::string("head description") : d.source_file.string();
    for (const auto& [name, loc] : d.fdps)
    {
        if (loc.vertex ? *loc.vertex >= mesh.vertex_count() : loc.triangle >= mesh.triangle_count())
        {
            throw Error(where + ": fdps." + name + ": " + (loc.vertex ? "vertex " : "triangle ") +
                        std::to_string(loc.vertex ? *loc.vertex : loc.triangle) + " out of range (mesh has " +
                        std::to_string(loc.vertex ? mesh.vertex_count() : mesh.triangle_count()) + ")");
        }
    }
    for (const auto& [name, spec] : d.parts)
    {
        for (const auto& part : spec.mesh_parts)
        {
            if (std::none_of(mesh.parts.begin(), mesh.parts.end(),
                             [&](const MeshPart& p) { return p.name == part; }))
            {
                throw Error(where + ": parts." + name + ": the mesh has no part '" + part + "'");
            }
        }
        if (!spec.vertices.empty() && spec.vertices.back() >= mesh.vertex_count())
        {
            throw Error(where + ": parts." + name + ": vertex " + std::to_string(spec.vertices.back()) +
                        " out of range (mesh has " + std::to_string(mesh.vertex_count()) + ")");
        }
    }
}

Mesh load_head_mesh(const HeadDescription& d)
{
    Mesh mesh = load_mesh(resolve_head_path(d, d.mesh));
    if (!d.texture.empty())
    {
        mesh.diffuse_texture = resolve_head_path(d, d.texture);
        mesh.embedded_texture.clear();
    }
    if (d.texture_flip_v && mesh.uvs.cols() > 0)
    {
        mesh.uvs.row(1) = (1.f - mesh.uvs.row(1).array()).matrix();
    }
    check_description_fits(d, mesh);
    return mesh;
}

Eigen::Vector3d fdp_model_position(const FdpLocation& loc, const Mesh& mesh)
{
    if (loc.vertex)
    {
        return mesh.positions.col(*loc.vertex).cast<double>();
    }
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
    {
        p += loc.barycentric[k] * mesh.positions.col(mesh.triangles(k, loc.triangle)).cast<double>();
    }
    return p;
}

mpeg4::FdpPositions fdp_positions(const HeadDescription& d, const Mesh& mesh)
{
    check_description_fits(d, mesh);
    mpeg4::FdpPositions out;
    for (const auto& [name, loc] : d.fdps)
    {
        out[name] = d.frame.to_face(fdp_model_position(loc, mesh));
    }
    return out;
}

mpeg4::FapuSet measure_head_fapu(const HeadDescription& d, const Mesh& mesh)
{
    return mpeg4::measure_fapu(fdp_positions(d, mesh));
}

std::vector<std::uint32_t> part_vertices(const HeadDescription& d, const Mesh& mesh, const std::string& part)
{
    std::vector<std::uint32_t> out;
    const auto it = d.parts.find(part);
    if (it == d.parts.end())
    {
        return out;
    }
    out = it->second.vertices;
    for (const auto& name : it->second.mesh_parts)
    {
        for (const auto& p : mesh.parts)
        {
            if (p.name == name)
            {
                out.insert(out.end(), p.vertices.begin(), p.vertices.end());
            }
        }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

} // namespace facedrive::head
