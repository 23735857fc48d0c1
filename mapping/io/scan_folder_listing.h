#pragma once
// Finding the frame numbers k in a scan folder: files named <prefix><digits><suffix>.

#include <cstdint>
#include <map>
#include <string>

namespace changemon {

// Regular files in `dir` named prefix + digits + suffix, by k = the digits' value: k -> file name
// (without the folder). An absent folder gives an empty map. Two names with the same k (e.g.
// "rgb_7.jpg" and "rgb_07.jpg") keep the first in name order.
std::map<int64_t, std::string> listNumberedFiles(const std::string& dir, const std::string& prefix,
                                                 const std::string& suffix);

bool isDirectory(const std::string& path);

}  // namespace changemon
