#include "core/pts_file.hpp"

#include "core/atomic_output.hpp"
#include "core/error.hpp"

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace facedrive
{

Eigen::Matrix2Xf read_pts(const std::filesystem::path& file)
{
    std::ifstream in(file);
    if (!in)
    {
        throw Error("cannot open landmark file " + file.string());
    }
    return read_pts(in, file);
}

Eigen::Matrix2Xf read_pts(std::istream& in, const std::filesystem::path& file)
{
    std::string line;
    std::size_t line_no = 0;
    long declared = -1;
    bool in_points = false;
    std::vector<float> coords;
    while (std::getline(in, line))
    {
        ++line_no;
        if (!line.empty() && line.back() == '\r')
        {
            line.pop_back();
        }
        const auto first = line.find_first_not_of(" \t");
        if (first == std::string::npos)
        {
            continue;
        }
        const std::string text = line.substr(first);
        if (!in_points)
        {
            if (text[0] == '{')
            {
                in_points = true;
            }
            else if (text.rfind("n_points:", 0) == 0)
            {
                std::istringstream value(text.substr(9));
                if (!(value >> declared) || declared < 0)
                {
                    throw Error(at_file_line(file, line_no, "expected 'n_points: N' with N >= 0"));
                }
            }
            else if (text.find(':') == std::string::npos)
            {
                throw Error(at_file_line(file, line_no, "expected a 'key: value' header line or '{'"));
            }
            continue;
        }
        if (text[0] == '}')
        {
            if (declared < 0)
            {
                throw Error(at_file_line(file, line_no, "no 'n_points:' header before the points"));
            }
            if (static_cast<long>(coords.size() / 2) != declared)
            {
                throw Error(at_file_line(file, line_no,
                                         "n_points says " + std::to_string(declared) + " but " +
                                             std::to_string(coords.size() / 2) + " points were listed"));
            }
            Eigen::Matrix2Xf points(2, declared);
            for (long i = 0; i < declared; ++i)
            {
                points(0, i) = coords[2 * i];
                points(1, i) = coords[2 * i + 1];
            }
            return points;
        }
        std::istringstream row(text);
        float x = 0;
        float y = 0;
        if (!(row >> x >> y))
        {
            throw Error(at_file_line(file, line_no, "expected a point 'x y'"));
        }
        coords.push_back(x);
        coords.push_back(y);
    }
    throw Error(
        at_file_line(file, line_no, in_points ? "missing closing '}'" : "missing '{' before the points"));
}

void write_pts(const std::filesystem::path& file, const Eigen::Matrix2Xf& points)
{
    write_file_atomically(file,
                          [&](std::ostream& out)
                          {
                              out << "version: 1\nn_points: " << points.cols() << "\n{\n";
                              out.precision(9);
                              for (Eigen::Index i = 0; i < points.cols(); ++i)
                              {
                                  out << points(0, i) << ' ' << points(1, i) << '\n';
                              }
                              out << "}\n";
                          });
}

} // namespace facedrive
