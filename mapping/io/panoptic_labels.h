#pragma once
// COCO panoptic label files, the one reader and writer of them: an RGB PNG whose pixel is the
// segment id R + 256 G + 65536 B (0 = unlabelled), and a JSON
// {"segments_info": [{"id", "category_id", "category", "isthing", "score"}]} where "category"
// (default "") and "score" (default 1) may be missing. This is what Detectron2's panoptic output
// becomes with the panopticapi tools. Errors are ScanErrors naming the file.

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "mapping/core/frame.h"

namespace changemon {

// Largest id a 24-bit RGB panoptic PNG can hold.
constexpr int32_t kMaxPanopticId = (1 << 24) - 1;

// Reads the PNG into a CV_32SC1 image of segment ids.
cv::Mat readPanopticPng(const std::string& path);
std::vector<Segment> readPanopticSegments(const std::string& json_path);

// `ids` is CV_32SC1; every id must be in 0 .. kMaxPanopticId.
void writePanopticPng(const std::string& path, const cv::Mat& ids);
void writePanopticSegments(const std::string& json_path, const std::vector<Segment>& segments);

// A RawFrame's label bytes as a CV_32SC1 image (empty Mat when the frame has no labels);
// throws std::invalid_argument when the byte count is not label_width * label_height * 4.
cv::Mat labelImage(const RawFrame& frame);
// Sets label_width, label_height and labels of `frame` from a CV_32SC1 image.
void setLabelImage(const cv::Mat& ids, RawFrame* frame);

}  // namespace changemon
