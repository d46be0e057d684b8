// Wavefront OBJ + MTL reader (mesh_io.hpp). The file is read whole and parsed line by line with
// std::from_chars; every error names FILE:LINE.
#include "core/error.hpp"
#include "head/detail/mesh_builder.hpp"
#include "head/mesh_io.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <sstream>

namespace facedrive::head
{
namespace
{

bool is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\r';
}

// Splits a line into whitespace-separated tokens (no allocation beyond the vector, reused by the caller).
void tokenize(std::string_view line, std::vector<std::string_view>& tokens)
{
    tokens.clear();
    std::size_t i = 0;
    while (i < line.size())
    {
        while (i < line.size() && is_space(line[i]))
        {
            ++i;
        }
        const std::size_t start = i;
        while (i < line.size() && !is_space(line[i]))
        {
            ++i;
        }
        if (i > start)
        {
            tokens.push_back(line.substr(start, i - start));
        }
    }
}

// The rest of the line after the keyword (names and paths may contain spaces).
std::string rest_of_line(std::string_view line, std::string_view keyword)
{
    auto pos = line.find(keyword);
    std::string_view rest =
        pos == std::string_view::npos ? std::string_view{} : line.substr(pos + keyword.size());
    while (!rest.empty() && is_space(rest.front()))
    {
        rest.remove_prefix(1);
    }
    while (!rest.empty() && is_space(rest.back()))
    {
        rest.remove_suffix(1);
    }
    return std::string(rest);
}

struct LineContext
{
    const std::filesystem::path& file;
    std::size_t line;
    [[noreturn]] void fail(const std::string& message) const
    {
        throw Error(at_file_line(file, line, message));
    }
};

float parse_float(std::string_view token, const LineContext& where)
{
    float value = 0;
    auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || ptr != token.data() + token.size())
    {
        where.fail("expected a number, got '" + std::string(token) + "'");
    }
    if (!std::isfinite(value))
    {
        where.fail("non-finite coordinate '" + std::string(token) + "'");
    }
    return value;
}

// A 1-based (or negative, relative) OBJ index -> 0-based, checked against the count defined so far.
std::uint32_t parse_index(std::string_view token, std::size_t defined, const char* what,
                          const LineContext& where)
{
    long long value = 0;
    auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || ptr != token.data() + token.size() || value == 0)
    {
        where.fail(std::string("bad ") + what + " index '" + std::string(token) + "'");
    }
    const long long resolved = value > 0 ? value - 1 : static_cast<long long>(defined) + value;
    if (resolved < 0 || resolved >= static_cast<long long>(defined))
    {
        where.fail(std::string(what) + " index " + std::to_string(value) + " out of range (" +
                   std::to_string(defined) + " defined so far)");
    }
    return static_cast<std::uint32_t>(resolved);
}

struct Material
{
    Eigen::Vector3f kd = Eigen::Vector3f::Constant(0.7f);
    std::filesystem::path map_kd;
};

std::map<std::string, Material> read_mtl(const std::filesystem::path& path)
{
    std::map<std::string, Material> materials;
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
    {
        return materials; // a missing material library leaves default colours (the geometry is intact)
    }
    const std::string text = detail::read_mesh_file(path);
    std::istringstream in(text);
    std::string line;
    std::vector<std::string_view> tokens;
    Material* current = nullptr;
    std::size_t line_number = 0;
    while (std::getline(in, line))
    {
        ++line_number;
        tokenize(line, tokens);
        if (tokens.empty() || tokens[0].front() == '#')
        {
            continue;
        }
        const LineContext where{path, line_number};
        if (tokens[0] == "newmtl")
        {
            current = &materials[rest_of_line(line, "newmtl")];
        }
        else if (current != nullptr && tokens[0] == "Kd" && tokens.size() >= 4)
        {
            current->kd = {parse_float(tokens[1], where), parse_float(tokens[2], where),
                           parse_float(tokens[3], where)};
        }
        else if (current != nullptr && tokens[0] == "map_Kd" && tokens.size() >= 2)
        {
            // Options (-bm 1 ...) may precede the file name; the name is the last token.
            current->map_kd = path.parent_path() / std::string(tokens.back());
        }
    }
    return materials;
}

} // namespace

Mesh load_obj(const std::filesystem::path& path, const MeshLoadOptions& options)
{
    return parse_obj(detail::read_mesh_file(path), path, options);
}

Mesh parse_obj(std::string_view text, const std::filesystem::path& path, const MeshLoadOptions& options)
{
    detail::MeshBuilder builder;
    std::vector<Eigen::Vector2f> texcoords;
    std::vector<Eigen::Vector3f> file_normals;
    std::map<std::string, Material> materials;
    std::string group, material;
    bool all_faces_have_normals = true;
    std::vector<std::uint32_t> corners, sorted_corners;
    std::vector<std::string_view> tokens;

    std::size_t line_number = 0;
    std::size_t pos = 0;
    while (pos < text.size())
    {
        std::size_t end = text.find('\n', pos);
        if (end == std::string::npos)
        {
            end = text.size();
        }
        const std::string_view line(text.data() + pos, end - pos);
        pos = end + 1;
        ++line_number;
        tokenize(line, tokens);
        if (tokens.empty() || tokens[0].front() == '#')
        {
            continue;
        }
        const LineContext where{path, line_number};
        const std::string_view key = tokens[0];
        if (key == "v")
        {
            if (tokens.size() < 4)
            {
                where.fail("vertex needs 3 coordinates");
            }
            builder.add_vertex({parse_float(tokens[1], where), parse_float(tokens[2], where),
                                parse_float(tokens[3], where)});
        }
        else if (key == "vt")
        {
            if (tokens.size() < 3)
            {
                where.fail("texture coordinate needs u and v");
            }
            texcoords.emplace_back(parse_float(tokens[1], where), parse_float(tokens[2], where));
        }
        else if (key == "vn")
        {
            if (tokens.size() < 4)
            {
                where.fail("normal needs 3 components");
            }
            file_normals.emplace_back(parse_float(tokens[1], where), parse_float(tokens[2], where),
                                      parse_float(tokens[3], where));
        }
        else if (key == "f")
        {
            if (tokens.size() < 4)
            {
                where.fail("face needs at least 3 vertices");
            }
            corners.clear();
            for (std::size_t i = 1; i < tokens.size(); ++i)
            {
                const std::string_view token = tokens[i];
                const auto slash1 = token.find('/');
                const auto v = parse_index(token.substr(0, slash1), builder.vertex_count(), "vertex", where);
                corners.push_back(v);
                bool has_normal = false;
                if (slash1 != std::string_view::npos)
                {
                    const auto rest = token.substr(slash1 + 1);
                    const auto slash2 = rest.find('/');
                    const auto vt_token = rest.substr(0, slash2);
                    if (!vt_token.empty())
                    {
                        builder.set_uv_once(
                            v, texcoords[parse_index(vt_token, texcoords.size(), "texture", where)]);
                    }
                    if (slash2 != std::string_view::npos && slash2 + 1 < rest.size())
                    {
                        const auto n =
                            parse_index(rest.substr(slash2 + 1), file_normals.size(), "normal", where);
                        builder.set_normal_once(v, file_normals[n]);
                        has_normal = true;
                    }
                }
                all_faces_have_normals = all_faces_have_normals && has_normal;
            }
            // Sorted copy: a polygon of n corners is checked in n log n (a hostile face line may list
            // millions).
            sorted_corners.assign(corners.begin(), corners.end());
            std::sort(sorted_corners.begin(), sorted_corners.end());
            if (const auto twice = std::adjacent_find(sorted_corners.begin(), sorted_corners.end());
                twice != sorted_corners.end())
            {
                where.fail("face uses vertex " + std::to_string(*twice + 1) + " twice");
            }
            const std::string& part =
                group.empty() ? (material.empty() ? std::string("default") : material) : group;
            builder.add_polygon(corners, part, material);
        }
        else if (key == "g" || key == "o")
        {
            group = rest_of_line(line, key);
        }
        else if (key == "usemtl")
        {
            material = rest_of_line(line, "usemtl");
        }
        else if (key == "mtllib")
        {
            for (const auto& [name, m] : read_mtl(path.parent_path() / rest_of_line(line, "mtllib")))
            {
                materials[name] = m;
            }
        }
        // s, l, p and unknown statements carry nothing for a head mesh and are skipped.
    }

    Mesh mesh = builder.finish(!texcoords.empty(),
                               all_faces_have_normals && !file_normals.empty() && options.keep_file_normals);
    for (auto& part : mesh.parts)
    {
        if (const auto it = materials.find(part.material); it != materials.end())
        {
            part.diffuse_color = it->second.kd;
            if (mesh.diffuse_texture.empty() && !it->second.map_kd.empty())
            {
                mesh.diffuse_texture = it->second.map_kd;
            }
        }
    }
    detail::finish_mesh(mesh, path, options);
    return mesh;
}

} // namespace facedrive::head
