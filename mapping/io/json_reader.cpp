#include "mapping/io/json_reader.h"

#include <fstream>
#include <sstream>

namespace changemon {

YAML::Node loadJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return YAML::Load(ss.str());
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ":" + std::to_string(e.mark.line + 1) + ": not valid JSON (" +
                             e.msg + ")");
  }
}

YAML::Node parseJson(const std::string& text) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("not valid JSON (" + e.msg + ")");
  }
}

}  // namespace changemon
