// Scoring synthesised targets against scanned blendshapes of the same mesh.
#include "anatomy/target_realism.hpp"

#include "anatomy/anatomy_config.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

namespace facedrive::anatomy
{
namespace
{
using nlohmann::json;

// min |C a - d|^2 over a >= 0 from the Gram matrix G = C^T C and b = C^T d, by enumerating the active sets
// (a handful of terms per scan).
Eigen::VectorXd nonnegative_least_squares(const Eigen::MatrixXd& gram, const Eigen::VectorXd& b)
{
    const auto k = gram.cols();
    Eigen::VectorXd best = Eigen::VectorXd::Zero(k);
    double best_cost = 0; // cost relative to |d|^2: a^T G a - 2 b^T a
    for (int mask = 1; mask < (1 << k); ++mask)
    {
        std::vector<Eigen::Index> cols;
        for (Eigen::Index c = 0; c < k; ++c)
        {
            if (((mask >> c) & 1) != 0)
            {
                cols.push_back(c);
            }
        }
        const auto n = static_cast<Eigen::Index>(cols.size());
        Eigen::MatrixXd g(n, n);
        Eigen::VectorXd r(n);
        for (Eigen::Index i = 0; i < n; ++i)
        {
            r[i] = b[cols[static_cast<std::size_t>(i)]];
            for (Eigen::Index j = 0; j < n; ++j)
            {
                g(i, j) = gram(cols[static_cast<std::size_t>(i)], cols[static_cast<std::size_t>(j)]);
            }
        }
        g.diagonal().array() += 1e-9 * std::max(g.trace(), 1e-30);
        const Eigen::VectorXd a = g.ldlt().solve(r);
        if (!a.allFinite() || (a.array() < 0).any())
        {
            continue;
        }
        const double cost = a.dot(g * a) - 2 * a.dot(r);
        if (cost < best_cost)
        {
            best_cost = cost;
            best.setZero();
            for (Eigen::Index i = 0; i < n; ++i)
            {
                best[cols[static_cast<std::size_t>(i)]] = a[i];
            }
        }
    }
    return best;
}

int count_above(const Eigen::Matrix3Xf& field, const std::vector<std::uint32_t>& vertices, double level)
{
    int n = 0;
    for (const auto v : vertices)
    {
        n += field.col(v).norm() > level ? 1 : 0;
    }
    return n;
}

double peak(const Eigen::Matrix3Xf& field, const std::vector<std::uint32_t>& vertices)
{
    double p = 0;
    for (const auto v : vertices)
    {
        p = std::max(p, static_cast<double>(field.col(v).norm()));
    }
    return p;
}
} // namespace

std::filesystem::path default_scan_correspondences_path()
{
    return default_anatomy_data_dir() / "scan_targets.json";
}

ScanCorrespondences load_scan_correspondences(const std::filesystem::path& path)
{
    const json root = read_json_file(path, "scan correspondences");
    const auto fail = [&](const std::string& entry, const std::string& what)
    { throw Error(path.string() + ": " + entry + ": " + what); };
    ScanCorrespondences out;
    if (!root.is_object() || !root.contains("scans") || !root.at("scans").is_array())
    {
        fail("top level", "must be an object with a 'scans' array");
    }
    if (root.contains("head"))
    {
        if (!root.at("head").is_string())
        {
            fail("head", "must be a string");
        }
        out.head = root.at("head").get<std::string>();
    }
    for (std::size_t i = 0; i < root.at("scans").size(); ++i)
    {
        const json& s = root.at("scans").at(i);
        const std::string entry = "scans[" + std::to_string(i) + "]";
        if (!s.is_object() || !s.contains("scan") || !s.at("scan").is_string() || !s.contains("terms") ||
            !s.at("terms").is_array() || s.at("terms").empty())
        {
            fail(entry, "needs 'scan' (a name) and a non-empty 'terms' array");
        }
        ScanCorrespondence c;
        c.scan = s.at("scan").get<std::string>();
        if (s.contains("note") && s.at("note").is_string())
        {
            c.note = s.at("note").get<std::string>();
        }
        if (s.at("terms").size() > 8)
        {
            fail(entry, "at most 8 terms");
        }
        for (const json& t : s.at("terms"))
        {
            if (!t.is_array() || t.size() != 2 || !t.at(0).is_number_integer() ||
                !t.at(1).is_number_integer())
            {
                fail(entry + " (" + c.scan + ")", "each term is [FAP number, sign]");
            }
            ScanTerm term{t.at(0).get<int>(), t.at(1).get<int>()};
            if (term.fap < 3 || term.fap > 68 || (term.sign != 1 && term.sign != -1))
            {
                fail(entry + " (" + c.scan + ")", "FAP must be 3..68 and sign +1 or -1");
            }
            c.terms.push_back(term);
        }
        out.scans.push_back(std::move(c));
    }
    return out;
}

RealismScore score_against_scan(const afm::FaceModel& model, const ScanCorrespondence& scan,
                                const Eigen::Matrix3Xf& scan_deltas,
                                const std::vector<std::uint32_t>& vertices)
{
    const auto v_count = static_cast<Eigen::Index>(model.neutral.vertex_count());
    if (scan_deltas.cols() != v_count)
    {
        throw Error("scan " + scan.scan + ": " + std::to_string(scan_deltas.cols()) +
                    " vertices, the model has " + std::to_string(v_count));
    }
    RealismScore out;
    out.scan = scan.scan;
    // One column per term: the displacement per FAP unit in the term's direction.
    std::vector<const afm::MorphTarget*> columns;
    std::vector<double> per_unit;
    std::vector<ScanTerm> used;
    for (const auto& term : scan.terms)
    {
        const int t = model.find_target(term.fap, term.sign);
        if (t < 0)
        {
            out.missing_faps.push_back(term.fap);
            continue;
        }
        const auto& target = model.targets[static_cast<std::size_t>(t)];
        columns.push_back(&target);
        per_unit.push_back(term.sign / target.reference_value); // value = sign * a  ->  weight a*sign/ref
        used.push_back(term);
    }
    const auto k = static_cast<Eigen::Index>(columns.size());
    Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(k, k);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(k);
    double scan_norm2 = 0;
    for (const auto v : vertices)
    {
        const Eigen::Vector3d d = scan_deltas.col(v).cast<double>();
        scan_norm2 += d.squaredNorm();
        for (Eigen::Index i = 0; i < k; ++i)
        {
            const Eigen::Vector3d ci =
                columns[static_cast<std::size_t>(i)]->position_deltas.col(v).cast<double>() *
                per_unit[static_cast<std::size_t>(i)];
            b[i] += ci.dot(d);
            for (Eigen::Index j = 0; j <= i; ++j)
            {
                const Eigen::Vector3d cj =
                    columns[static_cast<std::size_t>(j)]->position_deltas.col(v).cast<double>() *
                    per_unit[static_cast<std::size_t>(j)];
                gram(i, j) += ci.dot(cj);
            }
        }
    }
    gram = gram.selfadjointView<Eigen::Lower>();
    const Eigen::VectorXd a = k > 0 ? nonnegative_least_squares(gram, b) : Eigen::VectorXd();
    out.fitted = Eigen::Matrix3Xf::Zero(3, v_count);
    for (Eigen::Index i = 0; i < k; ++i)
    {
        out.fap_values.emplace_back(used[static_cast<std::size_t>(i)].fap,
                                    used[static_cast<std::size_t>(i)].sign * a[i]);
        if (a[i] == 0)
        {
            continue;
        }
        const float w = static_cast<float>(a[i] * per_unit[static_cast<std::size_t>(i)]);
        for (const auto v : vertices)
        {
            out.fitted.col(v) += w * columns[static_cast<std::size_t>(i)]->position_deltas.col(v);
        }
    }
    double dot = 0, fit_norm2 = 0;
    for (const auto v : vertices)
    {
        dot += out.fitted.col(v).cast<double>().dot(scan_deltas.col(v).cast<double>());
        fit_norm2 += out.fitted.col(v).cast<double>().squaredNorm();
    }
    out.cosine = (fit_norm2 > 0 && scan_norm2 > 0) ? dot / std::sqrt(fit_norm2 * scan_norm2) : 0.0;
    out.scan_peak = peak(scan_deltas, vertices);
    const double fit_peak = peak(out.fitted, vertices);
    out.peak_ratio = out.scan_peak > 0 ? fit_peak / out.scan_peak : 0.0;
    const int scan_extent = count_above(scan_deltas, vertices, 0.1 * out.scan_peak);
    out.extent_ratio =
        scan_extent > 0 ? static_cast<double>(count_above(out.fitted, vertices, 0.1 * fit_peak)) / scan_extent
                        : 0.0;
    return out;
}

} // namespace facedrive::anatomy
