// Small picture helpers of the inspection commands: a two-tone text label on a picture and a grid of
// same-sized pictures.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace facedrive::app
{

// White text with a black outline at text line `line` from the top-left corner.
void label(cv::Mat& image, const std::string& text, int line);

// The pictures (all the size of the first) in rows of `columns`, on a dark background.
[[nodiscard]] cv::Mat tile(const std::vector<cv::Mat>& cells, int columns);

} // namespace facedrive::app
