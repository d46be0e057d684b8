// Reading data/anatomy/*.json into AnatomyConfig, with the left/right twins of mirrored records.
#include "anatomy/anatomy_config.hpp"

#include "core/error.hpp"
#include "core/json_file.hpp"
#include "mpeg4/fap_table.hpp"
#include "mpeg4/fdp_table.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

namespace facedrive::anatomy
{
namespace
{
using nlohmann::json;

struct Reader
{
    std::filesystem::path file;
    [[noreturn]] void fail(const std::string& entry, const std::string& what) const
    {
        throw Error(file.string() + ": " + entry + ": " + what);
    }
};

json read_json(const std::filesystem::path& path)
{
    return read_json_file(path, "anatomy data file");
}

double number(const Reader& r, const json& j, const std::string& entry, const char* key, double fallback)
{
    if (!j.contains(key))
    {
        return fallback;
    }
    if (!j.at(key).is_number())
    {
        r.fail(entry, std::string("'") + key + "' must be a number");
    }
    return j.at(key).get<double>();
}

void check_fdp(const Reader& r, const std::string& entry, const std::string& name)
{
    if (mpeg4::find_fdp(name) == nullptr)
    {
        r.fail(entry, "'" + name + "' is not an MPEG-4 feature point");
    }
}

PointSpec point_spec(const Reader& r, const json& j, const std::string& entry)
{
    PointSpec p;
    if (!j.is_object() || !j.contains("fdps") || !j.at("fdps").is_array() || j.at("fdps").empty())
    {
        r.fail(entry, "a point needs a non-empty 'fdps' list");
    }
    for (const auto& f : j.at("fdps"))
    {
        p.fdps.push_back(f.get<std::string>());
        check_fdp(r, entry, p.fdps.back());
    }
    if (j.contains("weights"))
    {
        p.weights = j.at("weights").get<std::vector<double>>();
        if (p.weights.size() != p.fdps.size())
        {
            r.fail(entry, "'weights' must have one entry per FDP");
        }
    }
    if (j.contains("offset_es0"))
    {
        const auto o = j.at("offset_es0").get<std::vector<double>>();
        if (o.size() != 3)
        {
            r.fail(entry, "'offset_es0' must have 3 numbers");
        }
        p.offset_es0 = Eigen::Vector3d(o[0], o[1], o[2]);
    }
    return p;
}

std::string mirror_fdp(const std::string& name)
{
    const mpeg4::FdpInfo* info = mpeg4::find_fdp(name);
    return (info != nullptr && !info->mirror.empty()) ? std::string(info->mirror) : name;
}

PointSpec mirrored(PointSpec p)
{
    for (auto& f : p.fdps)
    {
        f = mirror_fdp(f);
    }
    p.offset_es0.x() = -p.offset_es0.x();
    return p;
}

MuscleSpec mirrored(MuscleSpec m)
{
    m.origin = mirrored(m.origin);
    m.insertion = mirrored(m.insertion);
    m.centre = mirrored(m.centre);
    for (auto* axis : {&m.axis_x, &m.axis_y})
    {
        for (auto& f : *axis)
        {
            f = mirror_fdp(f);
        }
    }
    if (m.sector)
    {
        m.sector = mirrored(*m.sector);
    }
    if (m.direction)
    {
        m.direction->x() = -m.direction->x();
    }
    return m;
}

TissueSpec read_tissue(const std::filesystem::path& path)
{
    const Reader r{path};
    const json j = read_json(path);
    TissueSpec t;
    t.thickness_es0 = number(r, j, "top level", "thickness_es0", t.thickness_es0);
    t.active_radius_es0 = number(r, j, "top level", "active_radius_es0", t.active_radius_es0);
    t.muscle_surface_share = number(r, j, "top level", "muscle_surface_share", t.muscle_surface_share);
    if (j.contains("springs"))
    {
        const json& s = j.at("springs");
        auto& w = t.springs;
        w.surface_structural = number(r, s, "springs", "surface_structural", w.surface_structural);
        w.surface_bending = number(r, s, "springs", "surface_bending", w.surface_bending);
        w.intermediate_structural =
            number(r, s, "springs", "intermediate_structural", w.intermediate_structural);
        w.shear = number(r, s, "springs", "shear", w.shear);
        w.vertical = number(r, s, "springs", "vertical", w.vertical);
        w.attachment = number(r, s, "springs", "attachment", w.attachment);
        w.attachment_shear = number(r, s, "springs", "attachment_shear", w.attachment_shear);
        w.tension = number(r, s, "springs", "tension", w.tension);
        if (w.vertical <= 0 || w.attachment <= 0 || w.surface_structural <= 0)
        {
            r.fail("springs", "vertical, attachment and surface_structural must be positive");
        }
    }
    if (j.contains("refinement"))
    {
        const json& f = j.at("refinement");
        auto& spec = t.refinement;
        spec.fdps = f.value("fdps", std::vector<std::string>{});
        for (const auto& name : spec.fdps)
        {
            check_fdp(r, "refinement", name);
        }
        spec.radius_es0 = number(r, f, "refinement", "radius_es0", spec.radius_es0);
        spec.max_edge_es0 = number(r, f, "refinement", "max_edge_es0", spec.max_edge_es0);
        spec.max_rounds = f.value("max_rounds", spec.max_rounds);
        if (spec.radius_es0 <= 0 || spec.max_edge_es0 <= 0 || spec.max_rounds < 0 || spec.max_rounds > 4)
        {
            r.fail("refinement", "radius_es0 and max_edge_es0 must be positive, max_rounds 0..4");
        }
    }
    const json region_list = j.value("regions", json::array());
    for (const auto& reg : region_list)
    {
        TissueRegion region;
        region.name = reg.value("name", std::string("region"));
        const std::string entry = "region '" + region.name + "'";
        region.centre = point_spec(r, reg.at("centre"), entry);
        region.radius_es0 = number(r, reg, entry, "radius_es0", region.radius_es0);
        region.thickness_es0 = number(r, reg, entry, "thickness_es0", t.thickness_es0);
        region.attachment = number(r, reg, entry, "attachment", region.attachment);
        if (region.radius_es0 <= 0 || region.thickness_es0 <= 0 || region.attachment <= 0)
        {
            r.fail(entry, "radius, thickness and attachment must be positive");
        }
        const bool mirror = reg.value("mirror", false);
        if (mirror)
        {
            TissueRegion right = region;
            right.name += "_r";
            right.centre = mirrored(region.centre);
            region.name += "_l";
            t.regions.push_back(region);
            t.regions.push_back(right);
        }
        else
        {
            t.regions.push_back(region);
        }
    }
    if (j.contains("jaw"))
    {
        const json& jaw = j.at("jaw");
        const json condyles = jaw.value("condyle", json::array());
        for (const auto& c : condyles)
        {
            t.condyle.push_back(point_spec(r, c, "jaw condyle"));
            t.condyle_right.push_back(mirrored(t.condyle.back()));
        }
        t.jaw_band_es0 = number(r, jaw, "jaw", "band_es0", t.jaw_band_es0);
        if (jaw.contains("glide"))
        {
            const json& glide = jaw.at("glide");
            constexpr double degree = 3.14159265358979323846 / 180.0;
            t.jaw_glide_es0_per_rad = number(r, glide, "jaw glide", "es0_per_rad", t.jaw_glide_es0_per_rad);
            t.jaw_glide_onset_rad = degree * number(r, glide, "jaw glide", "onset_deg", 0.2 / degree);
            t.jaw_eminence_slope_rad =
                degree * number(r, glide, "jaw glide", "eminence_slope_deg", 0.6 / degree);
            if (t.jaw_glide_es0_per_rad < 0 || t.jaw_glide_onset_rad <= 0)
            {
                r.fail("jaw glide", "es0_per_rad must be >= 0 and onset_deg > 0");
            }
        }
    }
    for (const auto& c : j.value("head_pivot", json::array()))
    {
        t.head_pivot.push_back(point_spec(r, c, "head_pivot"));
    }
    if (t.condyle.empty())
    {
        r.fail("jaw", "needs at least one 'condyle' point");
    }
    if (j.contains("constraints"))
    {
        const json& c = j.at("constraints");
        t.skull_min_gap_surface =
            number(r, c, "constraints", "skull_min_gap_surface", t.skull_min_gap_surface);
        t.skull_min_gap_intermediate =
            number(r, c, "constraints", "skull_min_gap_intermediate", t.skull_min_gap_intermediate);
        t.teeth_contact_radius_es0 =
            number(r, c, "constraints", "teeth_contact_radius_es0", t.teeth_contact_radius_es0);
        t.eyeball_min_distance = number(r, c, "constraints", "eyeball_min_distance", t.eyeball_min_distance);
    }
    if (j.contains("solver"))
    {
        const json& s = j.at("solver");
        auto& v = t.solver;
        v.max_iterations = static_cast<int>(number(r, s, "solver", "max_iterations", v.max_iterations));
        v.residual_tolerance = number(r, s, "solver", "residual_tolerance", v.residual_tolerance);
        v.calibration_tolerance = number(r, s, "solver", "calibration_tolerance", v.calibration_tolerance);
        v.calibration_rounds =
            static_cast<int>(number(r, s, "solver", "calibration_rounds", v.calibration_rounds));
        v.threads = static_cast<int>(number(r, s, "solver", "threads", v.threads));
        v.contact_stiffness = number(r, s, "solver", "contact_stiffness", v.contact_stiffness);
        v.region_margin_es0 = number(r, s, "solver", "region_margin_es0", v.region_margin_es0);
        v.contact_refactor_after =
            static_cast<int>(number(r, s, "solver", "contact_refactor_after", v.contact_refactor_after));
        if (v.max_iterations < 1 || !(v.residual_tolerance > 0) || v.threads < 1)
        {
            r.fail("solver", "max_iterations and threads must be >= 1, residual_tolerance > 0");
        }
    }
    return t;
}

std::vector<MuscleSpec> read_muscles(const std::filesystem::path& path)
{
    const Reader r{path};
    const json j = read_json(path);
    std::vector<MuscleSpec> out;
    std::set<std::string> names;
    for (const auto& m : j.at("muscles"))
    {
        MuscleSpec s;
        s.name = m.at("name").get<std::string>();
        const std::string entry = "muscle '" + s.name + "'";
        const std::string kind = m.value("kind", std::string());
        if (kind == "linear")
        {
            s.kind = MuscleKind::Linear;
            s.origin = point_spec(r, m.at("origin"), entry + " origin");
            s.insertion = point_spec(r, m.at("insertion"), entry + " insertion");
        }
        else if (kind == "sphincter")
        {
            s.kind = MuscleKind::Sphincter;
            s.centre = point_spec(r, m.at("centre"), entry + " centre");
            s.axis_x = m.at("axis_x").get<std::vector<std::string>>();
            s.axis_y = m.at("axis_y").get<std::vector<std::string>>();
            if (s.axis_x.size() != 2 || s.axis_y.size() != 2)
            {
                r.fail(entry, "axis_x and axis_y need two FDPs each");
            }
            for (const auto& f : s.axis_x)
            {
                check_fdp(r, entry, f);
            }
            for (const auto& f : s.axis_y)
            {
                check_fdp(r, entry, f);
            }
            s.axis_scale = number(r, m, entry, "axis_scale", s.axis_scale);
            s.band_centre = number(r, m, entry, "band_centre", s.band_centre);
            s.band_width = number(r, m, entry, "band_width", s.band_width);
            if (m.contains("sector"))
            {
                s.sector = point_spec(r, m.at("sector"), entry + " sector");
            }
            s.sector_width_deg = number(r, m, entry, "sector_width_deg", s.sector_width_deg);
        }
        else if (kind == "pressure")
        {
            s.kind = MuscleKind::Pressure;
            s.centre = point_spec(r, m.at("centre"), entry + " centre");
            if (m.contains("direction"))
            {
                const auto d = m.at("direction").get<std::vector<double>>();
                if (d.size() != 3)
                {
                    r.fail(entry, "'direction' must have 3 numbers");
                }
                s.direction = Eigen::Vector3d(d[0], d[1], d[2]).normalized();
            }
        }
        else
        {
            r.fail(entry, "kind must be linear, sphincter or pressure (got '" + kind + "')");
        }
        s.influence_es0 = number(r, m, entry, "influence_es0", s.influence_es0);
        s.max_contraction = number(r, m, entry, "max_contraction", s.max_contraction);
        if (!(s.influence_es0 > 0) || !(s.band_width > 0) || !(s.axis_scale > 0))
        {
            r.fail(entry, "influence_es0, band_width and axis_scale must be positive");
        }
        std::vector<MuscleSpec> made;
        if (m.value("mirror", false))
        {
            MuscleSpec right = mirrored(s);
            s.name += "_l";
            right.name += "_r";
            made = {s, right};
        }
        else
        {
            made = {s};
        }
        for (auto& one : made)
        {
            if (!names.insert(one.name).second)
            {
                r.fail(entry, "duplicate muscle name '" + one.name + "'");
            }
            out.push_back(std::move(one));
        }
    }
    return out;
}

std::vector<FapTargetSpec> read_targets(const std::filesystem::path& path,
                                        const std::vector<MuscleSpec>& muscles)
{
    const Reader r{path};
    const json j = read_json(path);
    std::set<std::string> known;
    for (const auto& m : muscles)
    {
        known.insert(m.name);
    }
    std::vector<FapTargetSpec> out;
    std::set<std::pair<int, bool>> seen; // (FAP, negative direction)
    for (const auto& t : j.at("targets"))
    {
        FapTargetSpec s;
        s.fap = t.at("fap").get<int>();
        const std::string entry = "target for FAP " + std::to_string(s.fap);
        s.reference_value = number(r, t, entry, "reference_value", s.reference_value);
        if (s.reference_value == 0.0)
        {
            r.fail(entry, "reference_value must not be 0");
        }
        if (s.fap < 3 || s.fap > mpeg4::fap_count || !seen.insert({s.fap, s.reference_value < 0}).second)
        {
            r.fail(entry,
                   "FAP must be 3..68 and appear at most once per direction (sign of reference_value)");
        }
        if (t.contains("jaw"))
        {
            const auto jaw = t.at("jaw").get<std::string>();
            if (jaw != "rotation" && jaw != "translation")
            {
                r.fail(entry, "jaw must be 'rotation' or 'translation'");
            }
            s.kind = jaw == "rotation" ? GeneratorKind::JawRotation : GeneratorKind::JawTranslation;
        }
        else if (t.contains("eye"))
        {
            const auto eye = t.at("eye").get<std::string>();
            if (eye != "thrust" && eye != "pupil")
            {
                r.fail(entry, "eye must be 'thrust' or 'pupil'");
            }
            s.kind = eye == "thrust" ? GeneratorKind::EyeThrust : GeneratorKind::Pupil;
        }
        else
        {
            s.kind = GeneratorKind::Muscles;
            s.muscles = t.at("muscles").get<std::vector<std::string>>();
            s.tied = t.value("tied", false);
            if (s.muscles.empty())
            {
                r.fail(entry, "needs 'muscles', 'jaw' or 'eye'");
            }
            for (const auto& m : s.muscles)
            {
                if (!known.contains(m))
                {
                    r.fail(entry, "unknown muscle '" + m + "' (not in muscles.json)");
                }
            }
        }
        out.push_back(std::move(s));
    }
    return out;
}

std::vector<std::vector<int>> read_decoupled_groups(const std::filesystem::path& path)
{
    const Reader r{path};
    const json j = read_json(path);
    std::vector<std::vector<int>> out;
    std::set<int> seen;
    for (const auto& g : j.value("decoupled_groups", json::array()))
    {
        std::vector<int> group = g.get<std::vector<int>>();
        for (const int fap : group)
        {
            if (fap < 3 || fap > mpeg4::fap_count || !seen.insert(fap).second ||
                mpeg4::fap_info(mpeg4::FapId{fap}).is_rotation)
            {
                r.fail("decoupled_groups",
                       "FAP " + std::to_string(fap) + " must be a translation FAP 3..68 in one group only");
            }
        }
        out.push_back(std::move(group));
    }
    return out;
}

// fap_targets.json "held_points": [{"moved_by": [...], "hold": [...], "hold_smoothly": [...],
// "smooth_radius_mw0": r}, ...]: translation FAPs 3..68.
std::vector<AnatomyConfig::HeldPoints> read_held_points(const std::filesystem::path& path)
{
    const Reader r{path};
    const json j = read_json(path);
    std::vector<AnatomyConfig::HeldPoints> out;
    for (const auto& rule : j.value("held_points", json::array()))
    {
        AnatomyConfig::HeldPoints held{
            rule.at("moved_by").get<std::vector<int>>(), rule.value("hold", std::vector<int>{}),
            rule.value("hold_smoothly", std::vector<int>{}), rule.value("smooth_radius_mw0", 0.0)};
        if (!held.hold_smoothly.empty() && !(held.smooth_radius_mw0 > 0 && held.smooth_radius_mw0 <= 2))
        {
            r.fail("held_points", "smooth_radius_mw0 must be in (0, 2] mouth widths with hold_smoothly");
        }
        for (const auto* list : {&held.moved_by, &held.hold, &held.hold_smoothly})
        {
            for (const int fap : *list)
            {
                if (fap < 3 || fap > mpeg4::fap_count || mpeg4::fap_info(mpeg4::FapId{fap}).is_rotation)
                {
                    r.fail("held_points", "FAP " + std::to_string(fap) + " must be a translation FAP 3..68");
                }
            }
        }
        out.push_back(std::move(held));
    }
    return out;
}

std::vector<afm::FapCombination> read_combinations(const std::filesystem::path& path, const char* key,
                                                   int max_index)
{
    const Reader r{path};
    const json j = read_json(path);
    std::vector<afm::FapCombination> out;
    for (const auto& c : j.at(key))
    {
        afm::FapCombination combination;
        combination.index = c.at("index").get<int>();
        combination.name = c.at("name").get<std::string>();
        const std::string entry = std::string(key) + " '" + combination.name + "'";
        if (combination.index < 0 || combination.index > max_index)
        {
            r.fail(entry, "index must be 0.." + std::to_string(max_index));
        }
        const json faps = c.value("faps", json::object());
        for (const auto& [fap, value] : faps.items())
        {
            const int number = std::atoi(fap.c_str());
            if (number < 3 || number > mpeg4::fap_count || std::to_string(number) != fap)
            {
                r.fail(entry, "'" + fap + "' is not a FAP number 3..68");
            }
            combination.fap_values.emplace_back(number, value.get<double>());
        }
        std::sort(combination.fap_values.begin(), combination.fap_values.end());
        out.push_back(std::move(combination));
    }
    return out;
}
} // namespace

std::filesystem::path default_anatomy_data_dir()
{
    if (const char* env = std::getenv("FACEDRIVE_DATA"); env != nullptr && *env != '\0')
    {
        return std::filesystem::path(env) / "anatomy";
    }
    return std::filesystem::path(FACEDRIVE_DATA_DIR) / "anatomy";
}

AnatomyConfig load_anatomy_config(const std::filesystem::path& dir)
{
    AnatomyConfig config;
    std::filesystem::path current;
    try
    {
        current = dir / "tissue_layers.json";
        config.tissue = read_tissue(current);
        current = dir / "muscles.json";
        config.muscles = read_muscles(current);
        current = dir / "fap_targets.json";
        config.targets = read_targets(current, config.muscles);
        config.decoupled_groups = read_decoupled_groups(current);
        config.held_points = read_held_points(current);
        current = dir / "visemes.json";
        config.visemes = read_combinations(current, "visemes", 14);
        current = dir / "expressions.json";
        config.expressions = read_combinations(current, "expressions", 6);
    }
    catch (const nlohmann::json::exception& e)
    {
        // Missing keys and wrong types inside a record.
        throw Error(current.string() + ": " + e.what());
    }
    return config;
}

} // namespace facedrive::anatomy
