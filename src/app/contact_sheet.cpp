// Labels and grids for contact sheets.
#include "app/contact_sheet.hpp"

#include <opencv2/imgproc.hpp>

namespace facedrive::app
{

void label(cv::Mat& image, const std::string& text, int line)
{
    const cv::Point at(6, 18 + 18 * line);
    cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

cv::Mat tile(const std::vector<cv::Mat>& cells, int columns)
{
    const int rows = (static_cast<int>(cells.size()) + columns - 1) / columns;
    cv::Mat sheet(rows * cells.front().rows, columns * cells.front().cols, CV_8UC3, cv::Scalar(20, 20, 20));
    for (std::size_t k = 0; k < cells.size(); ++k)
    {
        const int r = static_cast<int>(k) / columns, c = static_cast<int>(k) % columns;
        cells[k].copyTo(sheet(cv::Rect(c * cells[k].cols, r * cells[k].rows, cells[k].cols, cells[k].rows)));
    }
    return sheet;
}

} // namespace facedrive::app
