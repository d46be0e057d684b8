#include "candide/model.hpp"

#include "core/assets.hpp"
#include "core/error.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <istream>
#include <limits>
#include <string>
#include <vector>

namespace facedrive::candide
{
namespace
{

// Sanity limits so a corrupted count cannot make the reader allocate without bound.
constexpr long max_vertices = 100000;
constexpr long max_units = 10000;

std::string_view trim(std::string_view s)
{
    const auto first = s.find_first_not_of(" \t\r\n");
    if (first == std::string_view::npos)
    {
        return {};
    }
    const auto last = s.find_last_not_of(" \t\r\n");
    return s.substr(first, last - first + 1);
}

std::vector<std::string_view> split(std::string_view s)
{
    std::vector<std::string_view> tokens;
    std::size_t i = 0;
    while (i < s.size())
    {
        while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r'))
        {
            ++i;
        }
        const std::size_t start = i;
        while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r')
        {
            ++i;
        }
        if (i > start)
        {
            tokens.push_back(s.substr(start, i - start));
        }
    }
    return tokens;
}

// Line reader: data lines come back as tokens; the comment lines seen since the previous data line are
// kept (without '#') so section headers and unit names can be looked up.
class WfmReader
{
public:
    WfmReader(std::istream& in, std::filesystem::path source) : in_(in), source_(std::move(source)) {}

    // False at end of input.
    bool next()
    {
        comments_.clear();
        while (std::getline(in_, line_))
        {
            ++line_number_;
            const auto text = trim(line_);
            if (text.empty())
            {
                continue;
            }
            if (text.front() == '#')
            {
                comments_.emplace_back(trim(text.substr(1)));
                continue;
            }
            tokens_ = split(text);
            return true;
        }
        tokens_.clear();
        at_end_ = true;
        return false;
    }

    [[noreturn]] void fail(const std::string& message) const
    {
        throw Error(at_file_line(source_, at_end_ ? 0 : line_number_,
                                 at_end_ ? message + " (file ends early)" : message));
    }

    void require_next(const std::string& what)
    {
        if (!next())
        {
            fail("expected " + what);
        }
    }

    [[nodiscard]] bool saw_comment(std::string_view header) const
    {
        for (const auto& c : comments_)
        {
            if (c.find(header) != std::string::npos)
            {
                return true;
            }
        }
        return false;
    }

    void require_tokens(std::size_t n, const std::string& what) const
    {
        if (tokens_.size() != n)
        {
            fail("expected " + what + " (" + std::to_string(n) + " numbers), got " +
                 std::to_string(tokens_.size()) + " fields");
        }
    }

    [[nodiscard]] long integer(std::size_t i, long lo, long hi, const std::string& what) const
    {
        long value = 0;
        const auto t = tokens_.at(i);
        const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
        if (ec != std::errc() || end != t.data() + t.size())
        {
            fail("expected " + what + " (an integer), got '" + std::string(t) + "'");
        }
        if (value < lo || value > hi)
        {
            fail(what + " " + std::to_string(value) + " is out of range [" + std::to_string(lo) + ", " +
                 std::to_string(hi) + "]");
        }
        return value;
    }

    [[nodiscard]] float number(std::size_t i, const std::string& what) const
    {
        double value = 0;
        const auto t = tokens_.at(i);
        const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
        // Finite as a float too (a double beyond its range would become infinite).
        if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(value) ||
            std::abs(value) > std::numeric_limits<float>::max())
        {
            fail("expected " + what + " (a finite single-precision number), got '" + std::string(t) + "'");
        }
        return static_cast<float>(value);
    }

    // A line holding one count.
    long count(const std::string& what, long hi)
    {
        require_tokens(1, what);
        return integer(0, 0, hi, what);
    }

    [[nodiscard]] const std::vector<std::string>& comments() const noexcept { return comments_; }
    [[nodiscard]] std::size_t line_number() const noexcept { return line_number_; }

private:
    std::istream& in_;
    std::filesystem::path source_;
    std::string line_;
    std::size_t line_number_ = 0;
    std::vector<std::string> comments_;
    std::vector<std::string_view> tokens_;
    bool at_end_ = false;
};

std::optional<mpeg4::FapuKind> fapu_from_name(std::string_view name)
{
    using K = mpeg4::FapuKind;
    for (const K kind : {K::IRISD, K::ES, K::ENS, K::MNS, K::MW, K::AU})
    {
        if (name == mpeg4::fapu_name(kind))
        {
            return kind;
        }
    }
    return std::nullopt;
}

// Fills label/name/fap/fapu of a unit from the comment lines before its count.
void name_unit(Unit& unit, const std::vector<std::string>& comments, std::size_t index)
{
    for (const auto& comment : comments)
    {
        if (const auto kind = fapu_from_name(comment))
        {
            unit.fapu = kind;
            continue;
        }
        if (!unit.name.empty() || comment.empty())
        {
            continue;
        }
        const std::string_view text = comment;
        const bool is_auv = text.starts_with("AUV");
        const bool is_fap = text.starts_with("FAP") && !text.starts_with("FAPs");
        if (is_auv || is_fap)
        {
            std::size_t i = 3;
            while (i < text.size() && text[i] == ' ')
            {
                ++i;
            }
            int number = 0;
            const auto [end, ec] = std::from_chars(text.data() + i, text.data() + text.size(), number);
            if (ec == std::errc())
            {
                unit.label = std::string(text.substr(0, 3)) + std::to_string(number);
                unit.name = std::string(trim(std::string_view(end, text.data() + text.size() - end)));
                if (is_fap && number >= 1 && number <= mpeg4::fap_count)
                {
                    unit.fap = mpeg4::FapId{number};
                }
                continue;
            }
        }
        unit.name = comment;
    }
    if (unit.name.empty())
    {
        unit.name = unit.label.empty() ? "unit " + std::to_string(index) : unit.label;
    }
}

std::vector<Unit> read_units(WfmReader& reader, const char* header, int vertex_count)
{
    reader.require_next(std::string("'# ") + header + "' and a unit count");
    if (!reader.saw_comment(header))
    {
        reader.fail(std::string("expected the section header '# ") + header + "'");
    }
    const long unit_count = reader.count("number of units", max_units);
    std::vector<Unit> units;
    for (long u = 0; u < unit_count; ++u)
    {
        reader.require_next("the vertex count of unit " + std::to_string(u));
        Unit unit;
        name_unit(unit, reader.comments(), static_cast<std::size_t>(u));
        unit.line = reader.line_number();
        const long rows = reader.count("number of vertices in unit '" + unit.name + "'", max_vertices);
        unit.vertices.reserve(static_cast<std::size_t>(rows));
        unit.displacements.resize(3, rows);
        for (long r = 0; r < rows; ++r)
        {
            reader.require_next("row " + std::to_string(r) + " of unit '" + unit.name + "'");
            reader.require_tokens(4, "'vertex dx dy dz'");
            unit.vertices.push_back(static_cast<int>(reader.integer(0, 0, vertex_count - 1, "vertex id")));
            for (int k = 0; k < 3; ++k)
            {
                unit.displacements(k, r) = reader.number(static_cast<std::size_t>(k + 1), "displacement");
            }
        }
        units.push_back(std::move(unit));
    }
    return units;
}

std::optional<int> find_unit(const std::vector<Unit>& units, std::string_view key)
{
    for (std::size_t i = 0; i < units.size(); ++i)
    {
        if ((!units[i].label.empty() && units[i].label == key) || units[i].name == key)
        {
            return static_cast<int>(i);
        }
    }
    return std::nullopt;
}

} // namespace

std::optional<int> Model::find_animation_unit(std::string_view label_or_name) const
{
    return find_unit(animation_units, label_or_name);
}

std::optional<int> Model::find_shape_unit(std::string_view name) const
{
    return find_unit(shape_units, name);
}

std::optional<int> Model::find_fap_unit(mpeg4::FapId id) const
{
    for (std::size_t i = 0; i < animation_units.size(); ++i)
    {
        if (animation_units[i].fap == id)
        {
            return static_cast<int>(i);
        }
    }
    return std::nullopt;
}

Model parse_model(std::istream& in, const std::filesystem::path& source_name)
{
    WfmReader reader(in, source_name);
    Model model;
    model.source = source_name;

    reader.require_next("'# VERTEX LIST:' and a vertex count");
    if (!reader.saw_comment("VERTEX LIST"))
    {
        reader.fail("expected the section header '# VERTEX LIST:'");
    }
    const long n_vertices = reader.count("number of vertices", max_vertices);
    if (n_vertices < 3)
    {
        reader.fail("a model needs at least 3 vertices");
    }
    model.vertices.resize(3, n_vertices);
    for (long v = 0; v < n_vertices; ++v)
    {
        reader.require_next("vertex " + std::to_string(v) + " 'x y z'");
        reader.require_tokens(3, "vertex 'x y z'");
        for (int k = 0; k < 3; ++k)
        {
            model.vertices(k, v) = reader.number(static_cast<std::size_t>(k), "coordinate");
        }
    }
    const int vertex_count = static_cast<int>(n_vertices);

    reader.require_next("'# FACE LIST:' and a face count");
    if (!reader.saw_comment("FACE LIST"))
    {
        reader.fail("expected the section header '# FACE LIST:'");
    }
    const long n_faces = reader.count("number of faces", 4 * max_vertices);
    model.triangles.reserve(static_cast<std::size_t>(n_faces));
    for (long f = 0; f < n_faces; ++f)
    {
        reader.require_next("face " + std::to_string(f) + " 'v0 v1 v2'");
        reader.require_tokens(3, "face 'v0 v1 v2'");
        std::array<int, 3> t{};
        for (int k = 0; k < 3; ++k)
        {
            t[static_cast<std::size_t>(k)] = static_cast<int>(
                reader.integer(static_cast<std::size_t>(k), 0, vertex_count - 1, "vertex id"));
        }
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
        {
            reader.fail("face " + std::to_string(f) + " repeats a vertex");
        }
        model.triangles.push_back(t);
    }

    model.animation_units = read_units(reader, "ANIMATION UNITS LIST", vertex_count);
    model.shape_units = read_units(reader, "SHAPE UNITS LIST", vertex_count);

    // Optional trailing sections: parameter values (ignored, the model is neutral), texture coordinates,
    // global motion. They must be well-formed when present.
    while (reader.next())
    {
        if (reader.saw_comment("ANIMATION PARAMETERS") || reader.saw_comment("SHAPE PARAMETERS"))
        {
            const long n = reader.count("number of parameters", max_units);
            for (long i = 0; i < n; ++i)
            {
                reader.require_next("parameter 'index value'");
                reader.require_tokens(2, "parameter 'index value'");
                (void)reader.integer(0, 0, max_units, "parameter index");
                (void)reader.number(1, "parameter value");
            }
        }
        else if (reader.saw_comment("TEXTURE"))
        {
            const long n = reader.count("number of texture coordinates", max_vertices);
            if (n != 0 && n != n_vertices)
            {
                reader.fail("expected 0 or one texture coordinate per vertex (" + std::to_string(n_vertices) +
                            ")");
            }
            model.texture_coords.resize(2, n);
            for (long i = 0; i < n; ++i)
            {
                reader.require_next("texture coordinate 'u v'");
                reader.require_tokens(2, "texture coordinate 'u v'");
                model.texture_coords(0, i) = reader.number(0, "u");
                model.texture_coords(1, i) = reader.number(1, "v");
            }
        }
        else if (reader.saw_comment("GLOBAL MOTION"))
        {
            for (int row = 0; row < 3; ++row)
            {
                if (row > 0)
                {
                    reader.require_next("global motion row");
                }
                reader.require_tokens(3, "global motion row");
                for (std::size_t k = 0; k < 3; ++k)
                {
                    (void)reader.number(k, "global motion value");
                }
            }
        }
        else
        {
            reader.fail("unexpected data after the shape units (expected a '# ANIMATION PARAMETERS:', "
                        "'# SHAPE PARAMETERS:', '# TEXTURE:' or '# GLOBAL MOTION:' section)");
        }
    }
    return model;
}

Model load_model(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
    {
        throw Error(path.string() + ": cannot open the Candide model file");
    }
    return parse_model(in, path);
}

Model load_default_model()
{
    return load_model(asset_path("candide/candide3.wfm"));
}

} // namespace facedrive::candide
