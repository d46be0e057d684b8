#include "aam/detail/pca.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace facedrive::aam::detail
{

PcaModes gram_pca(const Eigen::MatrixXd& x, double retained_variance, int max_modes,
                  const Eigen::MatrixXd& exclude)
{
    const double samples = static_cast<double>(x.cols());
    const Eigen::MatrixXd gram = x.transpose() * x / samples;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
    const Eigen::VectorXd values = eig.eigenvalues().reverse();
    const Eigen::MatrixXd vectors = eig.eigenvectors().rowwise().reverse();
    const double total = std::max(values.sum(), 1e-30);
    int k = 0;
    double kept = 0;
    while (k < values.size() && k < max_modes && values(k) > 1e-9 * total && kept < retained_variance * total)
    {
        kept += values(k);
        ++k;
    }
    PcaModes out;
    out.modes = x * vectors.leftCols(k);
    for (int j = 0; j < k; ++j)
    {
        if (exclude.size() > 0)
        {
            out.modes.col(j) -= exclude * (exclude.transpose() * out.modes.col(j));
        }
        for (int i = 0; i < j; ++i)
        {
            out.modes.col(j) -= out.modes.col(i).dot(out.modes.col(j)) * out.modes.col(i);
        }
        out.modes.col(j).normalize();
    }
    out.variances = (out.modes.transpose() * x).array().square().rowwise().sum() / samples;
    out.retained = kept / total;
    return out;
}

} // namespace facedrive::aam::detail
