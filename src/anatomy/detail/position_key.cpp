// Rounded positions as keys.
#include "anatomy/detail/position_key.hpp"

#include <algorithm>
#include <cmath>

namespace facedrive::anatomy::detail
{

std::vector<PositionKey> position_keys(const Eigen::Matrix3Xd& positions)
{
    if (positions.cols() == 0)
    {
        return {};
    }
    const double diag = (positions.rowwise().maxCoeff() - positions.rowwise().minCoeff()).norm();
    const double q = std::max(diag * 1e-7, 1e-12);
    std::vector<PositionKey> keys(static_cast<std::size_t>(positions.cols()));
    for (Eigen::Index v = 0; v < positions.cols(); ++v)
    {
        keys[static_cast<std::size_t>(v)] = {std::llround(positions(0, v) / q),
                                             std::llround(positions(1, v) / q),
                                             std::llround(positions(2, v) / q)};
    }
    return keys;
}

} // namespace facedrive::anatomy::detail
